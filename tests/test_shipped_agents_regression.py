"""Each shipped agent keeps its behaviour: ten seeded Table-protocol trials per turbulence, pinned.

The pins were measured with the weights and env of this commit. The success count must not fall, and the mean
search time stays within 10 % or two standard errors of the measured mean, whichever is wider. Trajectories move
between CPUs (fp32 kernels differ, e.g. AVX2 vs AVX-512 vs AMX), and in the turbulent plume a trajectory that has
moved is a fresh draw: one trial more or less solved shifts a mean over 7-8 successes by up to a standard error
(td3_plume at zeta 5: pinned 7/10 in 123.0 s, as an AMX Xeon gives it; 8/10 in 154.8 s, std 89 s, on an AVX-512
EPYC). A changed env or weights move it far more. A deliberate change of agent or env re-measures the pins.
"""

from __future__ import annotations

import math

import pytest

from sb3_plume import pretrained
from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
from sb3_plume.experiments.policies import PolicySpec

#: (agent, method, zeta) -> (successes of 10, mean search time s, or None without successes).
PINS: dict[tuple[str, str, float], tuple[int, float | None]] = {
    ("rtd3_residual_plume", "rtd3", 2.0): (10, 86.6),
    ("rtd3_residual_plume", "rtd3", 5.0): (10, 166.4),
    ("rtd3_plume", "rtd3", 2.0): (10, 82.7),
    ("rtd3_plume", "rtd3", 5.0): (8, 138.5),
    ("rtd3_dagger_plume", "dagger", 2.0): (10, 96.6),
    ("rtd3_dagger_plume", "dagger", 5.0): (10, 130.6),
    ("rtd3_dagger_plume_zeta2to5", "dagger", 2.0): (10, 94.8),
    ("rtd3_dagger_plume_zeta2to5", "dagger", 5.0): (10, 132.1),
    ("td3_plume", "td3", 2.0): (8, 118.2),
    ("td3_plume", "td3", 5.0): (7, 123.0),
    ("rdpg_plume", "rdpg", 2.0): (10, 82.2),
    ("rdpg_plume", "rdpg", 5.0): (10, 110.9),
}


def test_every_shipped_agent_is_pinned():
    assert {name for name, _, _ in PINS} == set(pretrained.available())


@pytest.mark.parametrize(("name", "method", "zeta"), sorted(PINS))
def test_shipped_agent_keeps_its_table_behaviour(name, method, zeta):
    successes, mean_time = PINS[(name, method, zeta)]
    config = EvaluationConfig(episodes=10, zeta=zeta, seed=0, workers=1, progress=False, keep_trajectories=False)
    result = evaluate(PolicySpec(method, model_path=f"pretrained:{name}"), config, method=method)
    assert result.successes >= successes, f"{name} at zeta {zeta}: {result.successes}/10, pinned {successes}/10"
    if mean_time is not None:
        standard_error = result.std_search_time / math.sqrt(result.successes)
        tolerance = max(0.10 * mean_time, 2.0 * standard_error)
        assert result.mean_search_time == pytest.approx(mean_time, abs=tolerance), \
            f"{name} at zeta {zeta}: {result.mean_search_time:.1f} s, pinned {mean_time} s +- {tolerance:.1f} s"
