"""Time one DAgger fitting step (``fit_actor``) in fp32 and in bf16 autocast, on this machine's CPU.

A script, not a test: ``python benchmarks/bench_dagger_fit.py``. One torch thread; the network of
``zoo_configs/rtd3_dagger.yml`` (64 units, the shipped student's); batches of 32 random
episodes of 300 steps (a DAgger round's typical padded length). The rows take turns, one block of steps each
per round. ``autocast="auto"`` picks bf16 only where the CPU computes it natively (AMX or AVX-512-BF16):
where torch emulates bf16 (e.g. an AVX2-only CPU) the bf16 row is several times slower than fp32, which is what
``auto`` avoids. Results go to ``results/benchmarks.md`` (section ``dagger_fit``).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
import torch as th

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # run as a plain script

from benchmarks.report import load_line, write_section  # noqa: E402
from sb3_plume.experiments.settings import load_hyperparams  # noqa: E402
from sb3_plume.experiments.training import build_model, make_training_env, split_hyperparams  # noqa: E402
from sb3_plume.imitation.dagger import RelabelledEpisode, fit_actor  # noqa: E402
from sb3_plume.recurrent_td3.precision import native_bfloat16, resolve_autocast_dtype  # noqa: E402

CONFIG = Path(__file__).resolve().parents[1] / "zoo_configs" / "rtd3_dagger.yml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5, help="fitting steps per row and round")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--no-write", action="store_true", help="print only")
    args = parser.parse_args()
    th.set_num_threads(1)
    hyperparams = load_hyperparams(CONFIG, "rtd3")
    kwargs, env_kwargs, _ = split_hyperparams(hyperparams)
    rng = np.random.default_rng(0)
    episodes = [RelabelledEpisode(rng.normal(size=(301, 7)).astype(np.float32),
                                  rng.uniform(-1, 1, (300, 1)).astype(np.float32),
                                  rng.uniform(-1, 1, (300, 1)).astype(np.float32), False) for _ in range(64)]
    models = {}
    for dtype in (None, "bfloat16"):
        models[dtype] = build_model("rtd3", {**kwargs, "autocast": dtype},
                                    make_training_env(2.0, 0, env_kwargs, 1, env_wrapper=hyperparams["env_wrapper"]), 0)
        fit_actor(models[dtype], episodes, 1, 32, rng)  # warm-up
    times: dict[str | None, list[float]] = {dtype: [] for dtype in models}
    load_before = os.getloadavg()[0]
    for _ in range(args.rounds):
        for dtype, model in models.items():
            start = time.perf_counter()
            fit_actor(model, episodes, args.steps, 32, rng)
            times[dtype].append(1e3 * (time.perf_counter() - start) / args.steps)
    fp32 = float(np.median(times[None]))
    lines = [f"| {'fp32 (None)' if dtype is None else dtype} | {min(t):.0f} | {float(np.median(t)):.0f} | "
             f"{float(np.median(t)) / fp32:.2f} |" for dtype, t in times.items()]
    body = "\n".join([
        "One `fit_actor` step (batch of 32 episodes of 300 steps, the 64-unit student of "
        f"`{CONFIG}`, one torch thread), {args.rounds} rounds of {args.steps} steps per row, the rows taking "
        "turns. Milliseconds per step.", "",
        "| autocast | min ms | median ms | median / fp32 |", "|---|---|---|---|", *lines, "",
        f"This CPU computes bf16 natively: {native_bfloat16('cpu')} (torch capability "
        f"{th.backends.cpu.get_cpu_capability()}), so `autocast=\"auto\"` runs "
        f"{resolve_autocast_dtype('auto', 'cpu') or 'fp32'} here.",
        load_line(load_before, os.getloadavg()[0]) + ".",
    ])
    print(body)
    if not args.no_write:
        write_section(name="dagger_fit", title="DAgger fitting step: fp32 against bf16 autocast", body=body,
                      command="python benchmarks/bench_dagger_fit.py")


if __name__ == "__main__":
    main()
