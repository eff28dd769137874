"""Building blocks of a training run: the seeded training env, the model from a config, checkpoints.

Checkpoints are what makes ``--resume`` reproduce an uninterrupted run: besides the model ``.zip``
(weights, optimizers, counters, action noise) and the replay buffer, they hold the stage's episode
counters and the Python, NumPy, torch and action-space random states. Episode ``k`` of env ``i`` is
always reset with a seed derived from ``(seed, i, k)`` (:class:`EpisodeSeeding`), so the plume and the
start position of every episode do not depend on where the run was interrupted.

The ``.zip`` and the replay buffer are pickles: load only checkpoints you wrote yourself.
"""

from __future__ import annotations

import json
import os
import pickle
import random
import shutil
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.envs.wrappers.privileged import PRIVILEGED_STATE_DIM
from sb3_plume.envs.wrappers.stack import parse_wrapper_stack, wrapper_names
from sb3_plume.experiments.settings import TRAIN_ONLY_KEYS, ZOO_KEYS, algorithm_class
from sb3_plume.seeding import episode_seed

CHECKPOINT_DIR = "checkpoints"
LATEST = "latest.json"


class EpisodeSeeding(gym.Wrapper):
    """Reset episode ``k`` of env ``index`` with a seed derived from ``(seed, index, k)``.

    Seeds passed to ``reset`` are ignored: the episode counter alone decides, which is what lets a
    resumed run meet the same plumes and start positions as an uninterrupted one.
    """

    def __init__(self, env: gym.Env, seed: int, index: int = 0, first_episode: int = 0) -> None:
        super().__init__(env)
        self.base_seed, self.index, self.episode = int(seed), int(index), int(first_episode)

    def episode_seed(self, episode: int) -> int:
        return episode_seed(self.base_seed, self.index, episode)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=self.episode_seed(self.episode), options=options)
        self.episode += 1
        return obs, info


def make_training_env(zeta: float, seed: int, env_kwargs: dict[str, Any] | None = None, n_envs: int = 1,
                      first_episodes: list[int] | None = None, env_wrapper: Any = None) -> VecEnv:
    """``n_envs`` seeded, monitored PlumeTracking envs at turbulence ``zeta``, in the wrapper stack ``env_wrapper``.

    One env runs in a ``DummyVecEnv`` (exactly resumable, see the module docstring) with the gymnasium wrappers of
    ``env_wrapper``; several run as one batched :class:`~sb3_plume.envs.PlumeTrackingVecEnv` (one compiled
    simulator loop, one batched policy forward pass per step) with their vector twins, under a ``VecMonitor``.
    Either way episode ``k`` of env ``i`` is reset with :func:`episode_seed` ``(seed, i, k)``.
    ``first_episodes[i]`` is the number of episodes env ``i`` has already run (when resuming).

    Episodes that the zigzag pre-search already ended inside ``reset`` are skipped (``skip_ended_presearch``,
    unless the env keywords turn it off): the evaluation scores such trials at reset, and an agent step taken
    in them would be stored and scored +-100 for nothing the agent did. An episode whose plume diverges (the wind
    scheme's rare failure near zeta 7) ends as truncated instead of stopping the run (``end_diverged_episodes``).
    """
    from sb3_plume.envs.config import merge_env_kwargs
    from sb3_plume.envs.wrappers import apply_wrappers

    kwargs = merge_env_kwargs({"episodes": {"skip_ended_presearch": True, "end_diverged_episodes": True}},
                              env_kwargs or {})
    kwargs["zeta"] = float(zeta)
    starts = first_episodes or [0] * n_envs
    if n_envs > 1:
        from stable_baselines3.common.vec_env import VecMonitor

        from sb3_plume.envs import PlumeTrackingVecEnv

        batched = PlumeTrackingVecEnv(n_envs, episode_seed=lambda i, k: episode_seed(seed, i, k),
                                      first_episodes=starts, **kwargs)
        return VecMonitor(apply_wrappers(batched, env_wrapper))

    def factory(i: int):
        return lambda: Monitor(EpisodeSeeding(apply_wrappers(gym.make(PLUME_TRACKING_ID, **kwargs), env_wrapper),
                                              seed, i, starts[i]))

    return DummyVecEnv([factory(i) for i in range(n_envs)])


def env_episode_counters(env: VecEnv) -> list[int]:
    """Episodes begun so far by each env (the counters of :class:`EpisodeSeeding` or of the batched env)."""
    inner = getattr(env, "venv", env)
    if hasattr(inner, "episode_counts"):
        return [int(c) for c in inner.episode_counts]
    return [int(w.episode) for w in _seeding_wrappers(env)]


def _seeding_wrappers(env: VecEnv) -> list[EpisodeSeeding]:
    found = []
    for e in env.envs:  # type: ignore[attr-defined]
        while not isinstance(e, EpisodeSeeding):
            e = e.env
        found.append(e)
    return found


def split_hyperparams(hyperparams: dict[str, Any], n_actions: int = 1) -> tuple[dict[str, Any], dict[str, Any], int]:
    """rl-zoo3 hyperparameters -> (constructor kwargs, env kwargs, n_envs), as rl-zoo3 preprocesses them."""
    hp = dict(hyperparams)
    env_kwargs = dict(hp.pop("env_kwargs", None) or {})
    n_envs = int(hp.pop("n_envs", 1))
    noise_type, noise_std = hp.pop("noise_type", None), hp.pop("noise_std", None)
    kwargs = {k: v for k, v in hp.items() if k not in ZOO_KEYS | TRAIN_ONLY_KEYS}
    kwargs["policy"] = hp["policy"]
    if isinstance(hp.get("policy_kwargs"), str):
        # The same eval rl-zoo3 does on this key; configs are trusted files, like rl-zoo3's.
        kwargs["policy_kwargs"] = eval(hp["policy_kwargs"], {"dict": dict, "nn": torch.nn, "th": torch})
    elif "policy_kwargs" in hp:
        kwargs["policy_kwargs"] = hp["policy_kwargs"]
    if isinstance(kwargs.get("train_freq"), list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    for key in ("learning_rate", "clip_range"):
        value = kwargs.get(key)
        if isinstance(value, str) and value.startswith("lin_"):
            start = float(value[4:])
            kwargs[key] = lambda progress, start=start: progress * start
    if noise_type is not None:
        sigma = float(noise_std) * np.ones(n_actions)
        if "normal" in noise_type:
            kwargs["action_noise"] = NormalActionNoise(np.zeros(n_actions), sigma)
        elif "ornstein-uhlenbeck" in noise_type:
            kwargs["action_noise"] = OrnsteinUhlenbeckActionNoise(np.zeros(n_actions), sigma)
        else:
            raise ValueError(f"unknown noise_type {noise_type!r}; accepted: normal, ornstein-uhlenbeck")
    wrappers = wrapper_names(parse_wrapper_stack(hp.get("env_wrapper")))
    check_privileged_state(kwargs.get("policy_kwargs") or {}, wrappers)
    return kwargs, env_kwargs, n_envs


def check_privileged_state(policy_kwargs: dict[str, Any], wrappers: list[str]) -> None:
    """An asymmetric critic (``privileged_state_dim`` > 0) reads ``info["privileged_state"]``, which only the wrapper
    ``PrivilegedState`` computes: the config lists it exactly when the policy reads it, with the size it gives."""
    dim = int(policy_kwargs.get("privileged_state_dim", 0) or 0)
    listed = "PrivilegedState" in wrappers
    if dim and not listed:
        raise ValueError(f"policy_kwargs privileged_state_dim={dim} needs the wrapper sb3_plume.envs.wrappers."
                         "PrivilegedState in env_wrapper (it computes info['privileged_state'])")
    if listed and dim != PRIVILEGED_STATE_DIM:
        raise ValueError(f"env_wrapper lists sb3_plume.envs.wrappers.PrivilegedState ({PRIVILEGED_STATE_DIM} "
                         f"values), but policy_kwargs privileged_state_dim={dim}: set it to {PRIVILEGED_STATE_DIM} "
                         "or drop the wrapper")


def build_model(algo: str, kwargs: dict[str, Any], env: VecEnv, seed: int, device: str = "cpu",
                verbose: int = 0) -> BaseAlgorithm:
    """A fresh model of ``algo`` on ``env`` from constructor kwargs (see :func:`split_hyperparams`)."""
    kwargs = dict(kwargs)
    policy = kwargs.pop("policy")
    return algorithm_class(algo)(policy, env, seed=seed, device=device, verbose=verbose, **kwargs)


def parameters_digest(model: BaseAlgorithm) -> str:
    """A short hash of the policy weights (to check that a stage started from the previous one's)."""
    import hashlib

    digest = hashlib.sha256()
    for name, tensor in sorted(model.policy.state_dict().items()):
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().numpy().tobytes())
    return digest.hexdigest()[:16]


# ---------------------------------------------------------------------- checkpoints
def rng_states(model: BaseAlgorithm) -> dict[str, Any]:
    return {
        "python": random.getstate(),
        # SB3 draws replay-buffer indices and action noise from NumPy's global generator.
        "numpy": np.random.get_state(),  # noqa: NPY002
        "torch": torch.get_rng_state(),
        "action_space": model.action_space.np_random.bit_generator.state,
    }


def restore_rng_states(model: BaseAlgorithm, states: dict[str, Any]) -> None:
    random.setstate(states["python"])
    np.random.set_state(states["numpy"])  # noqa: NPY002
    torch.set_rng_state(states["torch"])
    model.action_space.np_random.bit_generator.state = states["action_space"]


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write JSON atomically: a temporary file in the same folder, then ``os.replace``."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, default=str) + "\n")
    os.replace(tmp, path)


def save_checkpoint(model: BaseAlgorithm, stage_dir: Path, state: dict[str, Any]) -> Path:
    """Save model, replay buffer and ``state`` (counters, RNG states) as ``checkpoints/ep<N>/``.

    The folder is written under a temporary name and renamed; then ``latest.json`` is replaced
    atomically to point at it, and older checkpoints are removed. An interruption at any point leaves
    the previous checkpoint usable.
    """
    root = stage_dir / CHECKPOINT_DIR
    root.mkdir(parents=True, exist_ok=True)
    name = f"ep{int(state['stage_episodes']):07d}"
    tmp, final = root / f"{name}.tmp", root / name
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    model.save(tmp / "model.zip")
    if isinstance(model, OffPolicyAlgorithm) and model.replay_buffer is not None:
        model.save_replay_buffer(tmp / "replay_buffer.pkl")
    with open(tmp / "state.pkl", "wb") as f:
        pickle.dump({**state, "rng": rng_states(model)}, f)
    (tmp / "state.json").write_text(json.dumps({k: v for k, v in state.items() if k != "episodes_log"},
                                               indent=2, default=str) + "\n")
    shutil.rmtree(final, ignore_errors=True)
    os.replace(tmp, final)
    write_json(root / LATEST, {"checkpoint": name, "stage_episodes": int(state["stage_episodes"])})
    for old in root.iterdir():
        if old.is_dir() and old.name != name:
            shutil.rmtree(old, ignore_errors=True)
    return final


def latest_checkpoint(stage_dir: Path) -> Path | None:
    """The folder of the stage's last complete checkpoint, or None."""
    pointer = stage_dir / CHECKPOINT_DIR / LATEST
    if not pointer.is_file():
        return None
    folder = stage_dir / CHECKPOINT_DIR / json.loads(pointer.read_text())["checkpoint"]
    return folder if (folder / "state.pkl").is_file() else None


def load_checkpoint_state(folder: Path) -> dict[str, Any]:
    """Counters, episode records and RNG states of a checkpoint."""
    with open(folder / "state.pkl", "rb") as f:
        return pickle.load(f)


def load_checkpoint_model(algo: str, folder: Path, env: VecEnv, device: str = "cpu") -> BaseAlgorithm:
    """The model of a checkpoint with its replay buffer; RNG states are restored by the caller."""
    model = algorithm_class(algo).load(folder / "model.zip", env=env, device=device)
    if (folder / "replay_buffer.pkl").is_file():
        buffer = folder / "replay_buffer.pkl"
        if hasattr(model, "replay_buffer") and env.num_envs > 1:
            # The episodes that were running restart from their first step: drop their stored part.
            model.load_replay_buffer(buffer, truncate_last_traj=False)
            if hasattr(model.replay_buffer, "discard_unfinished_episodes"):
                model.replay_buffer.discard_unfinished_episodes()
        else:
            model.load_replay_buffer(buffer)
    return model
