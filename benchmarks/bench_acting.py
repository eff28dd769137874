"""Time one batched acting step of RecurrentTD3 (``_sample_action``: policy pass, noise, memory update).

A script, not a test: ``python benchmarks/bench_acting.py``. One torch thread, 8 plume envs in one
``PlumeTrackingVecEnv`` and ``rtd3.yml``'s network sizes (128 units). Two rows take turns in one process:
``set_training_mode`` as it is (it returns at once when actor and critic are already in eval mode) and the
earlier version that called ``nn.Module.train`` on both at every step. Results go to ``results/benchmarks.md``
(section ``acting``).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np
import torch as th
from stable_baselines3.common.noise import NormalActionNoise, VectorizedActionNoise

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # run as a plain script

from benchmarks.report import load_line, write_section  # noqa: E402
from sb3_plume.envs.vec_env import PlumeTrackingVecEnv  # noqa: E402
from sb3_plume.recurrent_td3 import RecurrentTD3  # noqa: E402
from sb3_plume.recurrent_td3.recurrent_policy import RecurrentTD3Policy  # noqa: E402

N_ENVS = 8


def always_switch(policy: RecurrentTD3Policy, mode: bool) -> None:
    """``set_training_mode`` before commit 1a4efa4: walk every submodule at every call."""
    policy.actor.train(mode)
    policy.critic.train(mode)
    policy.training = mode


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=400, help="acting calls per row and round")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--no-write", action="store_true", help="print only")
    args = parser.parse_args()
    th.set_num_threads(1)
    env = PlumeTrackingVecEnv(N_ENVS, zeta=2.0)
    model = RecurrentTD3("MlpLstmPolicy", env, train_freq=(16, "step"), learning_starts=0, seed=0,
                         policy_kwargs=dict(net_arch=[128], features_dim=128, rnn_hidden_size=128))
    model._setup_learn(10_000)
    noise = VectorizedActionNoise(NormalActionNoise(np.zeros(1), 0.111 * np.ones(1)), N_ENVS)
    shortcut = RecurrentTD3Policy.set_training_mode
    rows = {"set_training_mode as shipped": shortcut,
            "nn.Module.train at every step (before commit 1a4efa4)": always_switch}
    times: dict[str, list[float]] = {name: [] for name in rows}
    load_before = os.getloadavg()[0]
    for _ in range(args.rounds):
        for name, switch in rows.items():
            RecurrentTD3Policy.set_training_mode = switch
            for _ in range(20):  # warm-up
                model._sample_action(0, noise, N_ENVS)
            start = time.perf_counter()
            for _ in range(args.calls):
                model._sample_action(0, noise, N_ENVS)
            times[name].append(1e3 * (time.perf_counter() - start) / args.calls)
    RecurrentTD3Policy.set_training_mode = shortcut
    lines = [f"| {name} | {min(t):.3f} | {float(np.median(t)):.3f} |" for name, t in times.items()]
    body = "\n".join([
        f"One `_sample_action` call of RecurrentTD3 with {N_ENVS} batched plume envs (`rtd3.yml` sizes, 128 units, "
        f"one torch thread): the actor's pass, Gaussian noise and the memory update. {args.rounds} rounds of "
        f"{args.calls} calls per row, the rows taking turns. Milliseconds per call.", "",
        "| set_training_mode | min ms | median ms |", "|---|---|---|", *lines, "",
        load_line(load_before, os.getloadavg()[0]) + ".",
    ])
    print(body)
    if not args.no_write:
        write_section(name="acting", title="Recurrent TD3 acting step", body=body,
                      command="python benchmarks/bench_acting.py")


if __name__ == "__main__":
    main()
