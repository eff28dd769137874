"""The curriculum as Stable-Baselines3 callbacks: one stage, its warm-up, evaluations and checkpoints.

- :class:`CurriculumStageCallback` sets the stage's turbulence through ``env_method("set_zeta", z)``
  (never ``set_attr``: on a wrapped env it would set an attribute of the outer wrapper), counts
  episodes over all envs, stops the stage after its episodes, acts randomly during the warm-up, keeps
  one record per episode, shows the progress bar and logs ``curriculum/*`` and ``rollout/mean_search_time``.
- :class:`TableEvalCallback` evaluates the model every few episodes on the paper's Table protocol.
- :class:`EpisodeCheckpointCallback` saves model, replay buffer and counters every few episodes.
- :class:`ModelSnapshotCallback` keeps the model every few episodes, to choose among them afterwards.

Warm-up: SB3 off-policy algorithms act uniformly at random while ``num_timesteps < learning_starts``
and do no gradient step until ``num_timesteps > learning_starts``. A stage that continues a loaded
model has ``num_timesteps`` far past any step count, and episodes vary in length, so the callback sets
``model.learning_starts`` itself: to a huge number while the stage's first ``warmup_episodes``
episodes run, and to 0 once they are done. The warm-up is thus "random actions and no updates",
exactly SB3's (and Fujimoto's TD3's) meaning of learning starts, counted in episodes. RecurrentTD3 and
RDPG read the same attribute. On-policy RecurrentPPO gets no warm-up.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

#: ``learning_starts`` during a warm-up: larger than any step count.
NEVER = 2**62
#: Episodes over which the rolling rollout statistics are taken (SB3's stats window).
WINDOW = 100


def _mean(values: list[float]) -> float:
    return float(np.mean(values)) if values else math.nan


class CurriculumStageCallback(BaseCallback):
    """One curriculum stage: turbulence ``zeta`` for ``episodes`` episodes, the first ``warmup_episodes`` random.

    :param stage: stage number (1-based), logged as ``curriculum/stage``
    :param zeta: turbulence of the stage, set in every env at the start of training
    :param episodes: the stage stops after this many episodes (over all envs together)
    :param warmup_episodes: the stage's first episodes acted uniformly at random (off-policy only)
    :param stage_episodes: episodes of this stage already done (when resuming)
    :param episodes_log: their records (when resuming): dicts with ``success``, ``time`` (s), ``reward``
    :param progress: show a tqdm progress bar
    :param warmup_with_policy: the warm-up episodes are acted by the model's policy with its exploration noise
        instead of uniformly at random (still without updates); needs a model with ``warmup_acts_with_policy``
    """

    def __init__(self, stage: int, zeta: float, episodes: int, warmup_episodes: int = 0, stage_episodes: int = 0,
                 episodes_log: list[dict[str, Any]] | None = None, progress: bool = True, verbose: int = 0,
                 warmup_with_policy: bool = False) -> None:
        super().__init__(verbose)
        self.warmup_with_policy = warmup_with_policy
        self.stage, self.zeta, self.episodes, self.warmup_episodes = stage, float(zeta), episodes, warmup_episodes
        self.stage_episodes = stage_episodes
        self.episodes_log: list[dict[str, Any]] = list(episodes_log or [])
        self.progress = progress
        self._bar = None

    # ------------------------------------------------------------------ warm-up
    @property
    def in_warmup(self) -> bool:
        return self.stage_episodes < self.warmup_episodes

    def _apply_warmup(self) -> None:
        if isinstance(self.model, OffPolicyAlgorithm):
            self.model.learning_starts = NEVER if self.in_warmup else 0
        if self.warmup_with_policy:
            if not hasattr(self.model, "warmup_acts_with_policy"):
                raise ValueError(f"a policy warm-up needs RecurrentTD3 or RDPG, not {type(self.model).__name__}")
            self.model.warmup_acts_with_policy = self.in_warmup

    # ------------------------------------------------------------------ SB3 hooks
    def _on_training_start(self) -> None:
        self._started = time.perf_counter()
        self.training_env.env_method("set_zeta", self.zeta)
        self._apply_warmup()
        self._record()
        if self.progress:
            from tqdm.auto import tqdm

            self._bar = tqdm(total=self.episodes, initial=self.stage_episodes, unit="ep", dynamic_ncols=True,
                             desc=f"stage {self.stage} (zeta={self.zeta:g})")
            self._update_bar()

    def _on_step(self) -> bool:
        if self.stage_episodes >= self.episodes:
            # The step that ended the last episode has been stored and trained on; this one is dropped.
            return False
        for done, info in zip(self.locals["dones"], self.locals["infos"], strict=True):
            if not done:
                continue
            self.stage_episodes += 1
            episode = info.get("episode", {})
            self.episodes_log.append({"success": bool(info.get("is_success", False)),
                                      "time": float(info.get("time", math.nan)),
                                      "reward": float(episode.get("r", math.nan)),
                                      "length": int(episode.get("l", 0)),
                                      # Episodes the reset before this one skipped (their pre-search ended them).
                                      "presearch_skipped": int(info.get("presearch_skipped", 0)),
                                      # Ended by a diverged plume, and resets skipped for one (nothing the agent did).
                                      "plume_diverged": bool(info.get("plume_diverged", False)),
                                      "diverged_skipped": int(info.get("diverged_skipped", 0)),
                                      # Seconds since this invocation started the stage (not across a resume).
                                      "wall": round(time.perf_counter() - self._started, 3)})
            if self.stage_episodes == self.warmup_episodes:
                self._apply_warmup()
            if self._bar is not None:
                self._bar.update(1)
        if any(self.locals["dones"]):
            self._record()
            self._update_bar()
        return True

    def _on_training_end(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    # ------------------------------------------------------------------ statistics
    def recent(self) -> list[dict[str, Any]]:
        return self.episodes_log[-WINDOW:]

    def _record(self) -> None:
        recent = self.recent()
        self.logger.record("curriculum/stage", self.stage)
        self.logger.record("curriculum/zeta", self.zeta)
        self.logger.record("curriculum/stage_episodes", self.stage_episodes)
        self.logger.record("curriculum/warmup", int(self.in_warmup))
        if recent:
            self.logger.record("rollout/mean_search_time", _mean([e["time"] for e in recent if e["success"]]))
            self.logger.record("rollout/mean_end_time", _mean([e["time"] for e in recent]))

    def _update_bar(self) -> None:
        if self._bar is None:
            return
        recent = self.recent()
        if recent:
            self._bar.set_postfix(success=f"{_mean([e['success'] for e in recent]):.2f}",
                                  reward=f"{_mean([e['reward'] for e in recent]):.1f}",
                                  warmup="yes" if self.in_warmup else "no", refresh=False)

    def summary(self) -> dict[str, Any]:
        """Statistics of the stage so far: over all its episodes and over the last ``WINDOW``."""
        log, recent = self.episodes_log, self.recent()
        return {
            "episodes": self.stage_episodes,
            "warmup_episodes": self.warmup_episodes,
            "success_rate": _mean([e["success"] for e in log]),
            "success_rate_last100": _mean([e["success"] for e in recent]),
            "mean_search_time": _mean([e["time"] for e in log if e["success"]]),
            "mean_search_time_last100": _mean([e["time"] for e in recent if e["success"]]),
            "mean_reward": _mean([e["reward"] for e in log]),
            "mean_reward_last100": _mean([e["reward"] for e in recent]),
            "presearch_skipped": int(sum(e.get("presearch_skipped", 0) for e in log)),
            "plume_diverged": int(sum(e.get("plume_diverged", False) for e in log)),
            "diverged_skipped": int(sum(e.get("diverged_skipped", 0) for e in log)),
        }


class _EveryEpisodes(BaseCallback):
    """Base of callbacks that act every ``every`` stage episodes, between rollouts (after the update)."""

    def __init__(self, curriculum: CurriculumStageCallback, every: int, last: int = 0) -> None:
        super().__init__()
        self.curriculum, self.every, self.last = curriculum, every, last

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        # With train_freq=(1, "episode") a rollout starts right after an episode was stored and trained
        # on: a clean point to evaluate or snapshot.
        done = self.curriculum.stage_episodes
        if self.every > 0 and done >= self.last + self.every and done < self.curriculum.episodes:
            self.last = done - done % self.every
            self.fire()

    def fire(self) -> None:
        raise NotImplementedError


class TableEvalCallback(_EveryEpisodes):
    """Evaluate every ``every`` episodes on the Table protocol (start (80, -40), source (20, 0), 400 s).

    Uses :func:`sb3_plume.experiments.evaluation.evaluate` (one process, recurrent state threaded through)
    and logs ``eval/success_rate`` and ``eval/mean_search_time`` (NaN when no trial succeeded).
    """

    def __init__(self, curriculum: CurriculumStageCallback, every: int, episodes: int, zeta: float, seed: int,
                 last: int = 0, history: list[dict[str, Any]] | None = None) -> None:
        super().__init__(curriculum, every, last)
        self.episodes, self.zeta, self.seed = episodes, float(zeta), seed
        self.history: list[dict[str, Any]] = list(history or [])

    def evaluate(self) -> dict[str, Any]:
        from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
        from sb3_plume.experiments.policies import ModelPolicy

        config = EvaluationConfig(episodes=self.episodes, zeta=self.zeta, seed=self.seed, workers=1, progress=False,
                                  keep_trajectories=False)
        result = evaluate(ModelPolicy(self.model), config, method="training")
        row = {"stage_episodes": self.curriculum.stage_episodes, "zeta": self.zeta, "episodes": self.episodes,
               "success_rate": result.success_rate,
               "mean_search_time": math.nan if result.mean_search_time is None else result.mean_search_time}
        self.logger.record("eval/success_rate", row["success_rate"])
        self.logger.record("eval/mean_search_time", row["mean_search_time"])
        self.history.append(row)
        return row

    def fire(self) -> None:
        if self.episodes > 0:
            self.evaluate()


class EpisodeCheckpointCallback(_EveryEpisodes):
    """Save a checkpoint (model, replay buffer, counters, RNG states) every ``every`` episodes.

    :param save: called with no argument; writes the checkpoint (see ``curriculum.StageRun.checkpoint``)
    """

    def __init__(self, curriculum: CurriculumStageCallback, every: int, save, last: int = 0) -> None:
        super().__init__(curriculum, every, last)
        self.save = save
        self.saved_at: list[float] = []

    def fire(self) -> None:
        self.save()
        self.saved_at.append(time.time())


class ModelSnapshotCallback(_EveryEpisodes):
    """Keep the model (no replay buffer) every ``every`` episodes as ``folder/ep<episodes>.zip``.

    Checkpoints are overwritten and deleted when the stage ends; snapshots stay, so the policy can be chosen
    among them afterwards on a validation protocol (``sb3_plume validate``): an off-policy actor's
    quality swings between updates, and the last one is not always the best.

    :param folder: where the snapshots go (created on the first one)
    """

    def __init__(self, curriculum: CurriculumStageCallback, every: int, folder: Path, last: int = 0) -> None:
        super().__init__(curriculum, every, last)
        self.folder = Path(folder)

    def fire(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        self.model.save(self.folder / f"ep{self.curriculum.stage_episodes:07d}.zip")
