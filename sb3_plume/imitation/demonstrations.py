"""Demonstrations for RecurrentTD3: episodes of a hand-coded navigator in the training env.

A config's ``demonstrations`` key (``sb3_plume train`` only; rl-zoo3 has no such notion) names a navigator
and a number of episodes; at the start of each stage that navigator searches that many episodes in the
stage's env, with the stage's env settings (zigzag pre-search, time limit, detection reward), and the
episodes go to :meth:`~sb3_plume.recurrent_td3.RecurrentTD3.add_demonstrations`. The navigator reads only
what a robot senses (``info`` without the source, as in the evaluation); the stored observations and
rewards are the ones the agent itself would get, so demonstrations and the agent's own episodes are
replayed alike. Episode ``k`` is reset with :func:`~sb3_plume.experiments.training.episode_seed`
``(seed, DEMO_ENV_INDEX, k)``, so a resumed stage collects the same demonstrations again.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from sb3_plume.checks import require_integer
from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.experiments.policies import NAVIGATOR_METHODS, NavigatorPolicy, build_navigator
from sb3_plume.recurrent_td3.type_aliases import Demonstration
from sb3_plume.seeding import episode_seed

#: Env index of the demonstration episodes' seeds (training envs use 0 … n_envs - 1).
DEMO_ENV_INDEX = 1000


@dataclass(frozen=True)
class DemonstrationSettings:
    """The ``demonstrations`` key of a config.

    :param method: hand-coded navigator (one of ``NAVIGATOR_METHODS``; surge-cast's upwind surges and
        growing casts are a function of the observation the agent gets, so a policy can represent them;
        cloning them from episodes alone did not reproduce them on the Table protocol, research/findings/imitation.md)
    :param episodes: episodes collected at the start of every stage
    :param pretrain_steps: updates on demonstrations alone before the stage's first episode
        (:meth:`~sb3_plume.recurrent_td3.RecurrentTD3.pretrain_on_demonstrations`)
    :param successes_only: keep only the episodes in which the navigator found the source
    """

    method: str = "surge-cast"
    episodes: int = 500
    pretrain_steps: int = 0
    successes_only: bool = False

    @classmethod
    def from_config(cls, value: Any) -> DemonstrationSettings:
        """Parse a config value (a mapping); raise ``ValueError`` naming a bad key or value."""
        if not isinstance(value, dict):
            raise ValueError(f"demonstrations={value!r} must be a mapping such as "
                             "{method: surge-cast, episodes: 500}")
        known = {"method", "episodes", "pretrain_steps", "successes_only"}
        unknown = set(value) - known
        if unknown:
            raise ValueError(f"unknown demonstrations keys {sorted(unknown)!r}; accepted: {sorted(known)!r}")
        settings = cls(**value)
        settings.validate()
        return settings

    def validate(self) -> None:
        if self.method not in NAVIGATOR_METHODS:
            raise ValueError(f"demonstrations method={self.method!r}; choose one of {', '.join(NAVIGATOR_METHODS)}")
        for name in ("episodes", "pretrain_steps"):
            require_integer(f"demonstrations {name}", getattr(self, name), 0, 10**6)


def collect_demonstrations(method: str, episodes: int, seed: int, env_kwargs: dict[str, Any] | None = None,
                           successes_only: bool = False) -> tuple[list[Demonstration], dict[str, float]]:
    """``episodes`` episodes of navigator ``method`` in a PlumeTracking env built with ``env_kwargs``.

    :return: the demonstrations (all, or the successful ones) and statistics: episodes, successes, kept,
        transitions kept, mean search time of the successes (s)
    """
    env = gym.make(PLUME_TRACKING_ID, **(env_kwargs or {}))
    policy = NavigatorPolicy(build_navigator(method))
    demos: list[Demonstration] = []
    successes, times = 0, []
    for k in range(int(episodes)):
        obs, info = env.reset(seed=episode_seed(seed, DEMO_ENV_INDEX, k))
        policy.reset(obs, info)
        observations, actions, rewards = [obs], [], []
        terminated = truncated = False
        while not (terminated or truncated):
            action = policy.act(obs, info)
            obs, reward, terminated, truncated, info = env.step(action)
            observations.append(obs)
            actions.append(action)
            rewards.append(reward)
        found = bool(info.get("is_success", False))
        successes += found
        if found:
            times.append(float(info["time"]))
        if found or not successes_only:
            demos.append(Demonstration(np.array(observations), np.array(actions), np.array(rewards, dtype=np.float32),
                                       bool(terminated), bool(truncated)))
    env.close()
    stats = {"episodes": int(episodes), "successes": successes, "kept": len(demos),
             "transitions": int(sum(len(d.actions) for d in demos)),
             "mean_search_time": float(np.mean(times)) if times else float("nan")}
    return demos, stats
