"""Each shipped agent keeps its behaviour on the published Table trials (trial seed 1, zeta 2 and 5, 400 s).

Trajectories depend on the CPU's fp32 kernels (the evaluation runs in fp32 everywhere; bf16 autocast is a training
option), and in the turbulent plume a trajectory moved by the arithmetic is a fresh draw. So each check is exact
where the CPU is the one that measured its reference, and a binomial bound elsewhere:

- default (fast): trials 0-9 of each agent and zeta against ``results/agent_trials_before.json`` (every shipped
  agent's 100 trials, measured on the CPU its ``cpu`` field names). On that CPU (the same model name and native bf16
  flags) every trial's outcome, search time and end time must be the recorded ones. Elsewhere the success count must
  be a plausible draw of the recorded success rate (two-sided binomial tail >= ``ALPHA``); times are not checked.
  Ten trials catch only a collapse that way (an agent that finds the source in most trials finding none): on
  another CPU, run the slow version.
- slow (``-m slow``): all 100 trials against the published rows of ``results/tables.json`` (the README's numbers),
  all measured by one command on ``TABLES_CPU`` (results/tables_notes.md). On that CPU each must come out exactly
  (successes, mean and std search time); on other CPUs the successes within the binomial bound and the mean search
  time within ``TIME_ERRORS`` combined standard errors. The agent that is in no Table
  (``rtd3_dagger_plume_zeta2to5``) is held to agent_trials_before.json's 100 trials by the same rule as the default.

A deliberate change of an agent or of the env re-measures agent_trials_before.json (scripts/agent_trials.py).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from sb3_plume import pretrained
from sb3_plume.experiments.evaluation import EvaluationConfig, EvaluationResult, evaluate
from sb3_plume.experiments.policies import PolicySpec
from sb3_plume.experiments.provenance import cpu_name
from sb3_plume.experiments.tables import METHOD_NAMES

RESULTS = Path(__file__).resolve().parent.parent / "results"
RECORD = json.loads((RESULTS / "agent_trials_before.json").read_text())
#: The published trial seed of the Tables.
TABLE_SEED = 1
#: The method that loads each shipped agent.
METHOD_OF = pretrained.AGENT_METHODS
#: Each agent's row in results/tables.json (its name in the Markdown table): its method's label.
PUBLISHED_ROW = {name: METHOD_NAMES[METHOD_OF[name]]
                 for name in ("rtd3_wind_frame_plume", "rtd3_residual_plume", "rtd3_dagger_plume", "rdpg_plume",
                              "td3_plume")}
#: rtd3_plume (the paper's task) is not the default rtd3 agent: its row is an --extra row of results/tables.md.
PUBLISHED_ROW["rtd3_plume"] = "Recurrent TD3 on the paper's task (rtd3_plume: wind along +x, compass frame)"
#: The CPU that measured every row of results/tables.json (its ``cpu``, as cpu_name() spells it).
TABLES_CPU = json.loads((RESULTS / "tables.json").read_text())["cpu"]
#: Two-sided binomial tail below which a success count is not a draw of the reference rate.
ALPHA = 1e-3
#: Combined standard errors within which a mean search time measured on another CPU must fall.
TIME_ERRORS = 3.0
FAST_TRIALS = 10
CELLS = [(name, zeta) for name in sorted(METHOD_OF) for zeta in (2.0, 5.0)]


def binomial_tails(successes: int, trials: int, rate: float) -> tuple[float, float]:
    """P(X <= successes) and P(X >= successes) for X ~ Binomial(trials, rate)."""
    pmf = [math.comb(trials, k) * rate**k * (1.0 - rate) ** (trials - k) for k in range(trials + 1)]
    return sum(pmf[:successes + 1]), sum(pmf[successes:])


def assert_plausible_count(successes: int, trials: int, reference: int, reference_trials: int, what: str) -> None:
    """``successes`` of ``trials`` is a plausible draw of the reference rate (shrunk off 0 and 1 by half a trial,
    so that 100/100 still allows a rare miss)."""
    rate = (reference + 0.5) / (reference_trials + 1.0)
    low, high = binomial_tails(successes, trials, rate)
    assert min(low, high) >= ALPHA / 2, (f"{what}: {successes}/{trials} is not a draw of the reference "
                                         f"{reference}/{reference_trials} (binomial tails {low:.2g}, {high:.2g})")


def run_agent(name: str, zeta: float, episodes: int) -> EvaluationResult:
    config = EvaluationConfig(episodes=episodes, zeta=zeta, seed=TABLE_SEED, workers=1, progress=False,
                              keep_trajectories=False)
    return evaluate(PolicySpec(METHOD_OF[name], model_path=f"pretrained:{name}"), config, method=METHOD_OF[name])


def recorded_trials(name: str, zeta: float) -> list[dict]:
    return RECORD["cells"][f"{name} zeta={zeta:g}"]


def assert_as_recorded(result: EvaluationResult, name: str, zeta: float) -> None:
    """Exact per-trial outcomes on the recording CPU, a plausible success count elsewhere."""
    recorded = recorded_trials(name, zeta)[:result.episodes]
    if cpu_name() == RECORD["cpu"]:
        got = [(t.index, t.outcome, t.search_time, t.end_time) for t in result.trials]
        assert got == [(r["trial"], r["outcome"], r["search_time"], r["end_time"]) for r in recorded], \
            f"{name} at zeta {zeta:g}: trials differ from results/agent_trials_before.json ({RECORD['cpu']})"
    else:
        full = recorded_trials(name, zeta)
        assert_plausible_count(result.successes, result.episodes, sum(r["outcome"] == "found" for r in full),
                               len(full), f"{name} at zeta {zeta:g} on {cpu_name()}")


def test_every_shipped_agent_is_recorded_on_the_published_trial_seed():
    assert set(METHOD_OF) == set(pretrained.available())
    assert RECORD["seed"] == TABLE_SEED
    assert {key for key in RECORD["cells"]} == {f"{name} zeta={zeta:g}" for name, zeta in CELLS}
    assert all(len(trials) == 100 for trials in RECORD["cells"].values())


def test_the_binomial_bound_tells_a_draw_from_a_change():
    assert_plausible_count(97, 100, 100, 100, "a rare miss")
    with pytest.raises(AssertionError, match="is not a draw"):
        assert_plausible_count(90, 100, 100, 100, "ten misses")
    with pytest.raises(AssertionError, match="is not a draw"):
        assert_plausible_count(0, 10, 61, 100, "td3_plume at zeta 5 collapsed")
    assert_plausible_count(3, 10, 61, 100, "ten trials tell only a collapse")  # elsewhere the fast check is weak


@pytest.mark.parametrize(("name", "zeta"), CELLS)
def test_shipped_agent_keeps_its_first_table_trials(name, zeta):
    assert_as_recorded(run_agent(name, zeta, FAST_TRIALS), name, zeta)


def published_rows() -> dict[tuple[str, float], EvaluationResult]:
    from sb3_plume.experiments.tables import load_table_runs

    return {(run.row_name, run.zeta): run.result for run in load_table_runs(RESULTS / "tables.json")
            if run.result is not None}


@pytest.mark.slow
@pytest.mark.parametrize(("name", "zeta"), CELLS)
def test_shipped_agent_reproduces_its_published_row(name, zeta):
    result = run_agent(name, zeta, 100)
    if name not in PUBLISHED_ROW:  # in no Table: its 100 recorded trials
        assert_as_recorded(result, name, zeta)
        return
    row_name = PUBLISHED_ROW[name]
    row = published_rows()[(row_name, zeta)]
    assert (row.seed, row.episodes) == (TABLE_SEED, 100)
    got = (result.successes, result.mean_search_time, result.std_search_time)
    if cpu_name() == TABLES_CPU:
        assert got == pytest.approx((row.successes, row.mean_search_time, row.std_search_time), abs=1e-9), \
            f"{name} at zeta {zeta:g} on {cpu_name()}: {got}, published {row_name!r} row measured on {TABLES_CPU}"
        return
    assert_plausible_count(result.successes, 100, row.successes, 100, f"{name} at zeta {zeta:g} on {cpu_name()}")
    error = math.hypot(result.std_search_time / math.sqrt(result.successes),
                       row.std_search_time / math.sqrt(row.successes))
    assert result.mean_search_time == pytest.approx(row.mean_search_time, abs=TIME_ERRORS * error), \
        f"{name} at zeta {zeta:g}: {result.mean_search_time:.2f} s, published {row.mean_search_time:.2f} s"
