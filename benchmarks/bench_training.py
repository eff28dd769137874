"""How long a paper-scale curriculum stage (10K episodes) takes, and where the time goes, per speed lever.

Runs one short stage per variant (a shipped config plus overrides, see ``VARIANTS``) through the same
code as ``sb3_plume train``: ``--warmup`` random-action episodes (no updates), then ``--episodes``
training episodes, timing the simulation (env steps and resets, which include the plume spin-up and
the zigzag pre-search), acting (``_sample_action``: the policy forward pass and noise) and the
gradient updates (``train``). A 10K-episode stage is extrapolated as 1K warm-up + 9K training
episodes, the curriculum as four stages. Results go to ``results/benchmarks.md``.

    python benchmarks/bench_training.py                       # every variant of VARIANTS
    python benchmarks/bench_training.py --variants rtd3 td3   # some of them

Updates per episode differ between variants (``gradient_steps_per_episode``), so the table also gives
the time per gradient update.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import torch
import yaml
from stable_baselines3.common.callbacks import BaseCallback

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from benchmarks.report import write_section  # noqa: E402
from sb3_plume.experiments.curriculum import run_training  # noqa: E402
from sb3_plume.experiments.settings import (  # noqa: E402
    CONFIG_DIR,
    PAPER_EPISODES_PER_STAGE,
    STAGE_ZETAS,
    TrainSettings,
    load_hyperparams,
)

PAPER = "rtd3.yml"
#: rtd3.yml with every speed lever off: the paper as the previous release ran it (one env, whole episodes
#: of batch 32, fp32, Q1 memory recomputed, gradients clipped at 10).
NO_LEVERS = {"n_envs": 1, "train_freq": [1, "episode"], "gradient_steps_per_episode": None, "autocast": None,
             "reuse_critic_memory": False, "sequence_length": None, "burn_in": 0, "batch_size": 32,
             "policy_kwargs": "dict(net_arch=[128], features_dim=128, rnn_hidden_size=128, max_grad_norm=10.0)"}
BATCHED_8 = {"n_envs": 8, "train_freq": [16, "step"], "gradient_steps_per_episode": 1.0}
BATCHED_16 = {"n_envs": 16, "train_freq": [8, "step"], "gradient_steps_per_episode": 1.0}
WINDOWS = {"sequence_length": 48, "burn_in": 16, "batch_size": 64}
#: name -> (algorithm, shipped config, hyperparameter overrides): each lever alone on the paper config, then combined.
VARIANTS: dict[str, tuple[str, str, dict]] = {
    "paper, no levers": ("rtd3", PAPER, NO_LEVERS),
    "paper + reuse_critic_memory": ("rtd3", PAPER, {**NO_LEVERS, "reuse_critic_memory": True}),
    "paper + bf16": ("rtd3", PAPER, {**NO_LEVERS, "autocast": "bfloat16"}),
    "paper + windows 48+16": ("rtd3", PAPER, {**NO_LEVERS, **WINDOWS}),
    "paper + n_envs 8": ("rtd3", PAPER, {**NO_LEVERS, **BATCHED_8}),
    "paper + n_envs 16": ("rtd3", PAPER, {**NO_LEVERS, **BATCHED_16}),
    "rtd3.yml as shipped (all levers, fp32)": ("rtd3", PAPER, {"autocast": None}),
    "rtd3.yml as shipped (all levers, n_envs 16)": ("rtd3", PAPER, BATCHED_16),
    "rtd3.yml as shipped (all levers)": ("rtd3", PAPER, {}),
    "rtd3.yml, heads in fp32 (bf16 recurrent passes only)": ("rtd3", PAPER, {"autocast": "auto"}),
    "rtd3.yml, heads in fp32, n_envs 16": ("rtd3", PAPER, {"autocast": "auto", **BATCHED_16}),
    "rtd3_asymmetric_position.yml (64 units, shared and privileged critic, 4 updates/ep)":
        ("rtd3", "rtd3_asymmetric_position.yml", {}),
    "rdpg": ("rdpg", "rdpg.yml", {}),
    "td3": ("td3", "td3.yml", {}),
}


class Timer(BaseCallback):
    """Wrap the model's ``train`` and ``_sample_action`` and the envs' ``step``/``reset`` with timers."""

    def __init__(self, warmup: int) -> None:
        super().__init__()
        self.warmup = warmup
        self.seconds: dict[str, dict[str, float]] = {"warmup": defaultdict(float), "training": defaultdict(float)}
        self.episodes = {"warmup": 0, "training": 0}
        self.steps = {"warmup": 0, "training": 0}
        self._phase_started = None
        self._patched: list[tuple[object, str]] = []

    @property
    def phase(self) -> str:
        return "warmup" if self.model._episode_num < self.warmup else "training"

    def _wrap(self, owner, name: str, key: str) -> None:
        inner = getattr(owner, name)

        def timed(*args, **kwargs):
            t = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                self.seconds[self.phase][key] += time.perf_counter() - t

        setattr(owner, name, timed)
        self._patched.append((owner, name))

    def _on_training_start(self) -> None:
        self._wrap(self.model, "train", "updates")
        self._wrap(self.model, "_sample_action", "acting")
        envs = getattr(self.training_env, "envs", None)
        if envs is None:  # the batched PlumeTrackingVecEnv under a VecMonitor
            self._wrap(self.training_env.venv, "step_wait", "simulation")
            self._wrap(self.training_env.venv, "reset", "simulation")
        else:
            for env in envs:
                self._wrap(env, "step", "simulation")
                self._wrap(env, "reset", "simulation")
        self._phase, self._phase_started = self.phase, time.perf_counter()

    def _close_phase(self) -> None:
        self.seconds[self._phase]["total"] += time.perf_counter() - self._phase_started
        self._phase, self._phase_started = self.phase, time.perf_counter()

    def _on_step(self) -> bool:
        self.steps[self.phase] += len(self.locals["dones"])  # robot steps: one per env
        for done in self.locals["dones"]:
            if done:
                self.episodes[self.phase] += 1
        return True

    def _on_rollout_start(self) -> None:
        if self.phase != self._phase:
            self._close_phase()

    def _on_training_end(self) -> None:
        self._close_phase()
        for owner, name in self._patched:  # the model is saved next: drop the instance attributes
            delattr(owner, name)


def bench(algo: str, config: str, overrides: dict, warmup: int, episodes: int, seed: int) -> tuple[dict, Timer, int]:
    """(stage summary, timer, gradient updates) of one short stage of ``config`` with ``overrides``."""
    timer = Timer(warmup)
    hyperparams = {**load_hyperparams(CONFIG_DIR / config, algo), **overrides}
    with tempfile.TemporaryDirectory() as out:
        path = Path(out) / "config.yml"
        path.write_text(yaml.safe_dump({"sb3_plume/PlumeTracking-v0": hyperparams}))
        settings = TrainSettings(algo=algo, stage="1", config=path, episodes=warmup + episodes,
                                 warmup_fraction=warmup / (warmup + episodes), output=Path(out), seed=seed,
                                 checkpoint_every=0, eval_every=0, eval_episodes=0, progress=False)
        n_updates = []

        class CountUpdates(BaseCallback):
            def _on_step(self) -> bool:
                return True

            def _on_training_end(self) -> None:
                n_updates.append(int(getattr(self.model, "_n_updates", 0)))

        summary = run_training(settings, [timer, CountUpdates()])[0]
    return summary, timer, n_updates[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), help="names of VARIANTS")
    parser.add_argument("--warmup", type=int, default=40, help="random-action episodes timed")
    parser.add_argument("--episodes", type=int, default=40, help="training episodes timed")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-write", action="store_true", help="print only")
    args = parser.parse_args()
    torch.set_num_threads(1)

    rows, notes = [], [f"load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"]
    for name in args.variants:
        algo, config, overrides = VARIANTS[name]
        summary, timer, n_updates = bench(algo, config, overrides, args.warmup, args.episodes, args.seed)
        per_ep = {}
        for phase in ("warmup", "training"):
            n = max(timer.episodes[phase], 1)
            s = timer.seconds[phase]
            other = s["total"] - s["simulation"] - s["acting"] - s["updates"]
            per_ep[phase] = {"simulation": s["simulation"] / n, "acting": s["acting"] / n,
                             "updates": s["updates"] / n, "other": max(other, 0.0) / n, "total": s["total"] / n,
                             "steps": timer.steps[phase] / n}
        w, t = per_ep["warmup"], per_ep["training"]
        n_warm = round(0.1 * PAPER_EPISODES_PER_STAGE)
        stage_s = n_warm * w["total"] + (PAPER_EPISODES_PER_STAGE - n_warm) * t["total"]
        shares = {k: (n_warm * w[k] + (PAPER_EPISODES_PER_STAGE - n_warm) * t[k]) / stage_s
                  for k in ("simulation", "acting", "updates", "other")}
        per_update = timer.seconds["training"]["updates"] / max(n_updates, 1)
        rows.append(f"| {name} | {n_updates / max(timer.episodes['training'], 1):.1f} | {per_update * 1e3:.0f} | "
                    f"{w['total'] * 1e3:.0f} | {t['simulation'] * 1e3:.0f} | {t['acting'] * 1e3:.0f} | "
                    f"{t['updates'] * 1e3:.0f} | {t['other'] * 1e3:.0f} | {t['total'] * 1e3:.0f} | {t['steps']:.0f} | "
                    f"{stage_s / 3600:.2f} h | {len(STAGE_ZETAS) * stage_s / 3600:.2f} h | "
                    + " / ".join(f"{100 * shares[k]:.0f}" for k in ("simulation", "acting", "updates", "other"))
                    + " |")
        notes.append(f"{name}: {summary['timesteps']} steps in {summary['wall_seconds']:.1f} s wall")
        print(rows[-1], flush=True)

    notes.append(f"load average after: {os.getloadavg()[0]:.1f}")
    body = (
        f"One stage of `sb3_plume train` per variant: a shipped `zoo_configs/` file (`rtd3.yml`: the paper's "
        f"sizes, 128 units, separate critic LSTMs, whole episodes, batch 32) plus the overrides named in "
        f"`VARIANTS` of the script, one torch thread, timed over {args.warmup} warm-up (random actions, no "
        f"updates) and {args.episodes} training episodes at zeta=2; a 10K-episode stage is extrapolated as "
        f"1K warm-up + 9K training episodes, the curriculum as {len(STAGE_ZETAS)} stages (times per stage vary "
        f"with episode length, which shrinks as the agent learns to find the source: the estimate is for "
        f"early-training episodes). Times in ms per episode.\n\n"
        "| variant | updates/ep | ms/update | warm-up ep | sim | acting | updates | other | training ep | steps/ep | "
        "stage (10K) | curriculum (40K) | sim / act / update / other % |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows) + "\n\n"
        "`sim` = env steps and resets (the plume spin-up and zigzag pre-search happen in reset); `acting` = "
        "`_sample_action` (policy forward pass, noise, memory update; one batched call for all envs); "
        "`updates` = `train` (all gradient steps of the episode); `other` = SB3's loop, replay-buffer writes, "
        "logging.\n\n" + "; ".join(notes) + "."
    )
    if not args.no_write:
        write_section("training", "Training speed (one curriculum stage)", body,
                      command="python benchmarks/bench_training.py " + " ".join(sys.argv[1:]))
    print(body)


if __name__ == "__main__":
    main()
