"""Self-imitation for RecurrentTD3's actor: keep what the agent's own noisy rollouts did better than it.

DAgger (:mod:`sb3_plume.experiments.dagger`) makes a student as good as its teacher and no better. To go
beyond, the student needs a signal of what works, not of what the teacher would do. Here that signal is a
search over the student's own behaviour (best-of-K selection, as in self-imitation learning, Oh et al.
2018, and expert iteration): for each episode seed the student runs once deterministically and ``candidates``
times with Gaussian action noise, every run from the same reset seed, so from the same plume and the same
pre-search. The plume does not depend on the robot, so the runs differ only by the robot's actions. If
the fastest successful noisy run beats the deterministic one (it succeeded where the deterministic run
failed, or it reached the source at least ``min_gain`` steps sooner), its executed actions become the labels
of that episode; otherwise the deterministic run is labelled by the teacher, as in DAgger, so what the
student already does well stays anchored to the teacher. The actor is then fitted to all labelled episodes
so far (:func:`~sb3_plume.experiments.dagger.fit_actor`).

Selection conditions on the plume the run met, which the agent cannot see; averaged over many seeds the
fit moves the actor toward the actions that, given what it sensed, more often led to the source sooner.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import gymnasium as gym
import numpy as np

from sb3_plume.experiments.dagger import RelabelledEpisode, fit_actor, rollout_relabelled
from sb3_plume.experiments.settings import require_integer
from sb3_plume.experiments.training import episode_seed

#: Env index of the self-imitation rollouts' reset seeds (DAgger uses 2000 and up).
SELF_IMITATION_ENV_INDEX = 3000


@dataclass(frozen=True)
class SelfImitationSettings:
    """A self-imitation schedule.

    :param rounds: rollout-and-fit rounds
    :param episodes: episode seeds per round
    :param candidates: noisy runs per seed (besides the deterministic one)
    :param noise_std: std of the Gaussian action noise of the noisy runs (scaled action units; 0.111 is the
        recipe's 10 degrees of heading)
    :param min_gain: steps by which a successful noisy run must beat a successful deterministic one
    :param gradient_steps: actor steps per round, on all episodes so far
    :param batch_size: episodes per step
    """

    rounds: int = 3
    episodes: int = 300
    candidates: int = 4
    noise_std: float = 0.3
    min_gain: int = 5
    gradient_steps: int = 2000
    batch_size: int = 32

    def validate(self) -> None:
        for name, low in (("rounds", 1), ("episodes", 1), ("candidates", 1), ("min_gain", 0),
                          ("gradient_steps", 1), ("batch_size", 1)):
            require_integer(f"self-imitation {name}", getattr(self, name), low, 10**6)
        if not (0.0 < self.noise_std <= 2.0):
            raise ValueError(f"self-imitation noise_std={self.noise_std!r} must be in (0, 2] (scaled action units)")


def select_episode(deterministic: RelabelledEpisode, noisy: list[RelabelledEpisode],
                   min_gain: int) -> tuple[RelabelledEpisode, bool]:
    """The episode to learn from and whether it is a noisy run (labelled with its own executed actions).

    The fastest successful noisy run wins if the deterministic run failed, or if it is at least ``min_gain``
    steps shorter; otherwise the deterministic run with the teacher's labels.
    """
    winners = [e for e in noisy if e.success]
    if winners:
        best = min(winners, key=lambda e: len(e.actions))
        if not deterministic.success or len(best.actions) <= len(deterministic.actions) - min_gain:
            return replace(best, labels=best.actions), True
    return deterministic, False


class _NoLabels:
    """Stands in for the teacher in the noisy runs, whose labels are never used (a winner keeps its own
    actions): a navigator such as infotaxis would otherwise be asked K times per step for nothing."""

    def __init__(self, action_space: gym.spaces.Box) -> None:
        self.zeros = np.zeros(action_space.shape, dtype=np.float32)

    def reset(self, obs, info) -> None:
        pass

    def act(self, obs, info) -> np.ndarray:
        return self.zeros


def self_imitation(model, teacher, make_env: Callable[[], gym.Env], settings: SelfImitationSettings, seed: int,
                   log: Callable[[dict[str, Any]], None] | None = None) -> list[RelabelledEpisode]:
    """Rounds of best-of-K rollouts and fits; returns the dataset.

    Round r's seeds are ``episode_seed(seed, SELF_IMITATION_ENV_INDEX + r, k)``. ``log`` receives, per round:
    round, episodes, the deterministic runs' success rate and mean length of the successful ones (steps),
    the share of seeds a noisy run improved, dataset episodes and the fit's final loss.
    """
    settings.validate()
    rng = np.random.default_rng(seed)
    env = make_env()
    no_labels = _NoLabels(env.action_space)
    dataset: list[RelabelledEpisode] = []
    try:
        for r in range(settings.rounds):
            improved, successes, lengths = 0, 0, []
            for k in range(settings.episodes):
                reset_seed = episode_seed(seed, SELF_IMITATION_ENV_INDEX + r, k)
                deterministic = rollout_relabelled(model, teacher, env, [reset_seed], 0.0, rng)[0]
                noisy = rollout_relabelled(model, no_labels, env, [reset_seed] * settings.candidates, 0.0, rng,
                                           action_noise_std=settings.noise_std)
                episode, was_improved = select_episode(deterministic, noisy, settings.min_gain)
                if len(episode.actions):  # a pre-search that ended the trial leaves no steps to fit
                    dataset.append(episode)
                improved += was_improved
                successes += deterministic.success
                if deterministic.success:
                    lengths.append(len(deterministic.actions))
            loss = fit_actor(model, dataset, settings.gradient_steps, settings.batch_size, rng)
            if log is not None:
                log({"round": r, "episodes": settings.episodes, "success": successes / settings.episodes,
                     "mean_steps": float(np.mean(lengths)) if lengths else None,
                     "improved": improved / settings.episodes, "dataset_episodes": len(dataset), "loss": loss})
    finally:
        env.close()
    return dataset
