"""Time one RecurrentTD3 gradient update: N = 32 episodes × T = 200 steps, actor + twin critics + targets.

A script, not a test: ``python benchmarks/bench_rtd3_update.py``. One torch thread. It measures the
default configuration (separate RNNs for actor, Q1 and Q2; the actor loss recomputes Q1's memory
with the updated critic) and each speed lever alone and combined: ``reuse_critic_memory``,
``share_critic_rnn``, bf16 autocast of the recurrent passes (``autocast="bfloat16"``) and of the MLP
heads too (``autocast="bfloat16+heads"``), and
training windows (``sequence_length=48, burn_in=16``: 64-step sequences, batch 64 windows, i.e.
3,072 loss steps against 6,400 padded steps of whole episodes), at hidden sizes 128 and 64, and RDPG, and
``rtd3.yml`` with its memory tensors cast to fp32 between the RNNs and the bf16 heads (what the code before
commit 1a4efa4 ran) beside the bf16 ones it keeps now. The rows take turns, one update each per round.
Results go to ``results/benchmarks.md`` (section ``rtd3_update``).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.logger import configure

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # run as a plain script

from benchmarks.report import load_line, write_section  # noqa: E402
from sb3_plume.recurrent_td3 import RDPG, RecurrentTD3  # noqa: E402
from sb3_plume.recurrent_td3.precision import UpdatePrecision  # noqa: E402

N_EPISODES, T, TARGET_MS, FAST_TARGET_MS = 32, 200, 150.0, 80.0


class PlumeShapedEnv(gym.Env):
    """Spaces of PlumeTracking-v0 (obs Box(5,), action Box(1,)); never stepped, the buffer is filled directly."""

    observation_space = spaces.Box(-10, 10, (5,), np.float32)
    action_space = spaces.Box(-1, 1, (1,), np.float32)

    def reset(self, *, seed=None, options=None):
        return np.zeros(5, np.float32), {}

    def step(self, action):
        return np.zeros(5, np.float32), 0.0, False, False, {}


WINDOWS = dict(sequence_length=48, burn_in=16, batch_size=64)
BF16 = dict(autocast="bfloat16")
BF16_HEADS = dict(autocast="bfloat16+heads")  # the MLP heads in bf16 too


def build(algo: type[RecurrentTD3], hidden: int, share: bool, reuse: bool, **kwargs) -> RecurrentTD3:
    model = algo(
        "MlpLstmPolicy",
        PlumeShapedEnv(),
        batch_size=kwargs.pop("batch_size", N_EPISODES),
        buffer_size=50 * T,
        seed=0,
        policy_kwargs=dict(features_dim=hidden, rnn_hidden_size=hidden, net_arch=[hidden], share_critic_rnn=share),
        reuse_critic_memory=reuse,
        **kwargs,
    )
    model.policy_delay = 1  # time the full update: critics, actor and targets every call
    model.set_logger(configure(None, [""]))
    rng = np.random.default_rng(0)
    for _ in range(N_EPISODES + 8):  # full-length episodes: L = T in every batch
        for t in range(T):
            obs, next_obs, action = rng.standard_normal((1, 5)), rng.standard_normal((1, 5)), rng.uniform(-1, 1, (1, 1))
            model.replay_buffer.add(obs, next_obs, action, rng.standard_normal(1), np.array([t == T - 1]), [{}])
    return model


class FP32MemoryPrecision(UpdatePrecision):
    """Recurrent passes that return fp32 under bf16 heads too (the code before commit 1a4efa4)."""

    fp32_memory = True  # type: ignore[assignment]


class FP32MemoryTD3(RecurrentTD3):
    """RecurrentTD3 with :class:`FP32MemoryPrecision`, for the same-process comparison with the bf16 memory tensors
    that ``"+heads"`` now keeps."""

    def _setup_model(self) -> None:
        super()._setup_model()
        self.precision.__class__ = FP32MemoryPrecision


def time_updates(models: list[RecurrentTD3], repeats: int) -> list[tuple[float, float]]:
    """(min, median) milliseconds of one ``train(gradient_steps=1)`` call per model, sampling included.

    The models take turns, one update each per round, so a slow spell of the shared machine falls on
    every row alike instead of on whichever row ran at the time.
    """
    for model in models:  # warm-up (allocations, oneDNN primitives)
        model.train(gradient_steps=1, batch_size=model.batch_size)
    times: list[list[float]] = [[] for _ in models]
    for _ in range(repeats):
        for model, row in zip(models, times, strict=True):
            start = time.perf_counter()
            model.train(gradient_steps=1, batch_size=model.batch_size)
            row.append(time.perf_counter() - start)
    return [(1e3 * min(row), 1e3 * float(np.median(row))) for row in times]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--no-write", action="store_true", help="print only, do not update results/benchmarks.md")
    args = parser.parse_args()
    th.set_num_threads(1)

    configs = [
        ("RecurrentTD3", 128, False, False, {}, "paper, no levers: separate RNNs (actor, Q1, Q2), whole episodes"),
        ("RecurrentTD3", 128, False, True, {}, "+ reuse_critic_memory"),
        ("RecurrentTD3", 128, True, False, {}, "+ share_critic_rnn"),
        ("RecurrentTD3", 128, False, False, BF16, "+ bf16"),
        ("RecurrentTD3", 128, False, False, WINDOWS, "+ windows 48 + 16"),
        ("RecurrentTD3", 128, False, True, BF16, "+ bf16 + reuse_critic_memory (paper architecture)"),
        ("RecurrentTD3", 128, False, True, {**BF16, **WINDOWS}, "+ bf16 + reuse + windows (paper architecture)"),
        ("RecurrentTD3", 128, False, True, {**BF16_HEADS, **WINDOWS},
         "+ bf16 heads + reuse + windows (paper architecture, rtd3.yml)"),
        ("FP32MemoryTD3", 128, False, True, {**BF16_HEADS, **WINDOWS},
         "the same, memory tensors cast to fp32 between RNN and heads (the code before commit 1a4efa4)"),
        ("RecurrentTD3", 128, True, True, {}, "+ share_critic_rnn + reuse_critic_memory"),
        ("RecurrentTD3", 128, True, True, {**BF16, **WINDOWS}, "+ share + reuse + bf16 + windows"),
        ("RecurrentTD3", 64, False, False, {}, "default"),
        ("RecurrentTD3", 64, True, True, {}, "+ share_critic_rnn + reuse_critic_memory"),
        ("RecurrentTD3", 64, True, True, BF16, "+ share + reuse + bf16"),
        ("RecurrentTD3", 64, True, True, {**BF16, **WINDOWS}, "+ share + reuse + bf16 + windows (rtd3_recipe.yml)"),
        ("RecurrentTD3", 64, True, True, {**BF16_HEADS, **WINDOWS}, "+ share + reuse + bf16 heads + windows"),
        ("RDPG", 128, False, False, {}, "one critic, default"),
        ("RDPG", 128, False, True, {**BF16, **WINDOWS}, "one critic + reuse + bf16 + windows"),
        ("RDPG", 128, False, True, {**BF16_HEADS, **WINDOWS}, "one critic + reuse + bf16 heads + windows"),
    ]
    load_before = os.getloadavg()[0]
    rows, best_128 = [], float("inf")
    best_64 = float("inf")
    algos = {"RecurrentTD3": RecurrentTD3, "FP32MemoryTD3": FP32MemoryTD3, "RDPG": RDPG}
    models = [build(algos[name], hidden, share, reuse, **kwargs) for name, hidden, share, reuse, kwargs, _ in configs]
    timings = time_updates(models, args.repeats)
    for (name, hidden, share, _, _, label), (best, median) in zip(configs, timings, strict=True):
        rows.append(f"| {name} | {hidden} | {label} | {best:.0f} | {median:.0f} |")
        if name == "RecurrentTD3" and hidden == 128 and not share:
            best_128 = min(best_128, median)
        if name == "RecurrentTD3":
            best_64 = min(best_64, median)
        print(rows[-1], flush=True)
    load_after = os.getloadavg()[0]

    body = "\n".join(
        [
            f"One gradient update (sample + critic step + actor step + polyak) on N = {N_EPISODES} "
            f"full-length episodes of T = {T} steps, obs 5, action 1, one torch thread, "
            f"{args.repeats} rounds after a warm-up, the rows taking turns within each round (windows rows: 64 "
            f"windows of 48 loss steps after a 16-step "
            f"burn-in). Targets: ≤ {TARGET_MS:.0f} ms with the paper's architecture (hidden 128, separate "
            f"critic RNNs); ≤ {FAST_TARGET_MS:.0f} ms for the fastest recommended configuration.",
            "",
            "| algorithm | hidden | configuration | min ms | median ms |",
            "|---|---|---|---|---|",
            *rows,
            "",
            f"Paper architecture (hidden 128, separate critic RNNs), best median: {best_128:.0f} ms — target "
            f"≤ {TARGET_MS:.0f} ms {'met' if best_128 <= TARGET_MS else 'NOT met'}. Fastest configuration, "
            f"best median: {best_64:.0f} ms — target ≤ {FAST_TARGET_MS:.0f} ms "
            f"{'met' if best_64 <= FAST_TARGET_MS else 'NOT met'}.",
            "",
            load_line(load_before, load_after) + " (values above 1 mean other processes shared the CPU and "
            "the times are inflated; compare rows of one run with each other).",
        ]
    )
    if not args.no_write:
        write_section(name="rtd3_update", title="Recurrent TD3 gradient update", body=body,
                      command="python benchmarks/bench_rtd3_update.py")  # fmt: skip


if __name__ == "__main__":
    main()
