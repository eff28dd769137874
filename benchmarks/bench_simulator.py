"""Robot steps per second of the plume env, one env and a batch of 16, against pompy in the same process.

Setting: zeta = 5, source (20, 0), U0 = (1, 0) m/s, 400-s episodes, one core. The robot keeps inside
the area (it turns back toward the centre near the walls), so episodes last their full 400 s and the
figures include the cost of a reset (110 s of plume spin-up) every 400 steps.

The reference is pompy 0.1.1 (pure Python, one loop per filament), patched here only for NumPy 2, run
with the same grid, K, dt, release rate and dispersion; its cost is measured per simulated second in
steady state (~700 filaments) plus one concentration query, i.e. per robot step.

    python benchmarks/bench_simulator.py
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
import tracemalloc

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.report import write_section  # noqa: E402
from sb3_plume.envs import PlumeTrackingEnv, PlumeTrackingVecEnv  # noqa: E402
from sb3_plume.simulator import PlumeConfig, PlumeSimulator  # noqa: E402

SETTING = dict(zeta=5.0, source=(20.0, 0.0), max_episode_seconds=400.0, zigzag_presearch=False)


def stay_inside_actions(obs_heading: np.ndarray, x: np.ndarray, y: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Small random turns; near a wall, turn toward the area centre (vectorised, cheap)."""
    action = rng.uniform(-0.3, 0.3, size=x.shape)
    near = (x < 15) | (x > 85) | (y < -35) | (y > 35)
    to_centre = np.arctan2(-y, 50.0 - x)
    turn = np.mod(to_centre - obs_heading + math.pi, 2 * math.pi) - math.pi
    return np.where(near, np.clip(-turn / (math.pi / 2), -1, 1), action).astype(np.float32)


def bench_single(steps: int) -> float:
    env = PlumeTrackingEnv(**SETTING)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    env.step(np.zeros(1, dtype=np.float32))  # compile outside the timing
    env.reset(seed=1)
    task = env.task
    start = time.perf_counter()
    for _ in range(steps):
        a = stay_inside_actions(task.heading[:1], task.x[:1], task.y[:1], rng)
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def bench_batch(n_envs: int, batch_steps: int) -> float:
    venv = PlumeTrackingVecEnv(n_envs=n_envs, **SETTING)
    venv.seed(0)
    venv.reset()
    rng = np.random.default_rng(0)
    task = venv.task
    start = time.perf_counter()
    for _ in range(batch_steps):
        venv.step(stay_inside_actions(task.heading, task.x, task.y, rng)[:, None])
    return n_envs * batch_steps / (time.perf_counter() - start)


def bench_pompy(sim_seconds: int) -> tuple[float, int]:
    """pompy robot steps/s: 10 steps of 0.1 s of wind and plume plus one concentration query."""
    from pompy import models, processors

    # NumPy 2: pompy converts 1-element arrays with float(), which NumPy 2 rejects.
    def velocity_at_pos(self, x, y):
        if not self._interp_set:
            self._set_interpolators()
        return np.array([np.asarray(self._interp_u(x, y)).item(), np.asarray(self._interp_v(x, y)).item()])

    models.WindModel.velocity_at_pos = velocity_at_pos
    rng = np.random.RandomState(0)
    region = models.Rectangle(0.0, 100.0, -50.0, 50.0)
    wind = models.WindModel(region, 21, 21, k_x=20.0, k_y=20.0, rng=rng)
    plume = models.PlumeModel(region, (20.0, 0.0, 0.0), wind, model_z_disp=False, centre_rel_diff_scale=0.5,
                              puff_release_rate=10, max_num_puffs=100000, rng=rng)
    calc = processors.ConcentrationValueCalculator(8.3e8)
    for _ in range(800):  # 80 s: the plume fills the area
        wind.update(0.1)
        plume.update(0.1)
    start = time.perf_counter()
    for _ in range(sim_seconds):
        for _ in range(10):
            wind.update(0.1)
            plume.update(0.1)
        calc.calc_conc_point(plume.puff_array, 60.0, 0.0)
    return sim_seconds / (time.perf_counter() - start), len(plume.puffs)


def memory_per_env(n_envs: int = 16) -> float:
    """Peak traced memory (MB) of building and running a batch, per env."""
    tracemalloc.start()
    sim = PlumeSimulator(PlumeConfig(zeta=5.0), n_envs=n_envs)
    sim.reset([np.random.default_rng(i) for i in range(n_envs)])
    for _ in range(400):
        sim.advance(1.0)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / n_envs / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4000, help="robot steps of each single-env run")
    parser.add_argument("--pompy-seconds", type=int, default=10, help="simulated seconds of each pompy run")
    parser.add_argument("--repeats", type=int, default=3, help="interleaved repetitions; the median is reported")
    parser.add_argument("--no-write", action="store_true", help="print only; do not update results/benchmarks.md")
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass
    # Interleave the runs so that a slow spell of a shared machine hits all of them alike.
    single, batch, ref = [], [], []
    for _ in range(args.repeats):
        single.append(bench_single(args.steps))
        batch.append(bench_batch(16, max(args.steps // 16, 50)))
        sps, ref_filaments = bench_pompy(args.pompy_seconds)
        ref.append(sps)
    med = {name: float(np.median(v)) for name, v in (("single", single), ("batch", batch), ("ref", ref))}
    mem = memory_per_env()
    rows = [
        ("sb3_plume, one env (`PlumeTrackingEnv`)", single, med["single"] / med["ref"], ">= 2,000"),
        ("sb3_plume, batch of 16 (`PlumeTrackingVecEnv`), total", batch, med["batch"] / med["ref"], ">= 10,000"),
        (f"pompy 0.1.1 reference (~{ref_filaments} filaments)", ref, 1.0, "-"),
    ]
    body = "| run | robot steps/s, median | min - max | ratio to pompy (medians) | target |\n|---|---|---|---|---|\n"
    body += "\n".join(
        f"| {name} | {np.median(v):,.0f} | {min(v):,.0f} - {max(v):,.0f} | {ratio:,.1f}x | {target} |"
        for name, v, ratio, target in rows
    )
    body += (
        f"\n\nMemory: {mem:.2f} MB per env (peak traced allocations of a 16-env batch over 400 s; target: a few MB)."
        f"\n\nSetting: zeta = 5, source (20, 0), 400-s episodes with resets included, wind dt = 0.1 s, "
        f"filament dt = 0.5 s, one core, {args.repeats} interleaved repetitions. Load average before the run: "
        f"{load_before:.2f}. The machine is a shared VM: repeated runs of this script have varied by up "
        "to 1.8x; compare rows of one run, not runs."
    )
    print(body)
    if not args.no_write:
        write_section("simulator", "Simulator speed", body, command="python benchmarks/bench_simulator.py")


if __name__ == "__main__":
    main()
