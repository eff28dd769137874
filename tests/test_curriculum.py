"""The curriculum callbacks: turbulence set inside the env, episode counting, warm-up, stopping."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import TD3
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.experiments.callbacks import NEVER, CurriculumStageCallback
from sb3_plume.experiments.training import EpisodeSeeding, make_training_env


def inner_zeta(vec_env, i: int = 0) -> float:
    """The zeta the simulator really uses (not what ``get_attr`` says)."""
    if hasattr(vec_env, "envs"):
        return float(vec_env.envs[i].unwrapped.task.sim.configs[0].zeta)
    return float(vec_env.venv.task.sim.configs[i].zeta)  # the batched env under its VecMonitor


def tiny_td3(env, **kwargs) -> TD3:
    return TD3("MlpPolicy", env, policy_kwargs=dict(net_arch=[8]), batch_size=16, buffer_size=5000,
               train_freq=kwargs.pop("train_freq", (1, "episode")), seed=0, device="cpu", **kwargs)


def test_callback_sets_zeta_inside_the_wrapped_env() -> None:
    env = make_training_env(zeta=2.0, seed=0)  # Monitor(EpisodeSeeding(OrderEnforcing(...)))
    assert inner_zeta(env) == 2.0
    model = tiny_td3(env)
    stage = CurriculumStageCallback(stage=3, zeta=4.0, episodes=2, progress=False)
    model.learn(10**9, callback=stage)
    assert inner_zeta(env) == 4.0
    assert env.envs[0].unwrapped.zeta == 4.0
    assert stage.stage_episodes == 2 and model._episode_num == 2


class Spy(BaseCallback):
    """Record ``learning_starts`` and the number of updates at every step."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[tuple[int, int, int]] = []

    def _on_step(self) -> bool:
        self.rows.append((self.model._episode_num, self.model.learning_starts, self.model._n_updates))
        return True


def test_warmup_counts_episodes_even_after_a_loaded_model() -> None:
    env = make_training_env(zeta=2.0, seed=1)
    model = tiny_td3(env)
    model.num_timesteps = 123_456  # as in a stage that continues a previous one: far past any learning_starts
    stage, spy = CurriculumStageCallback(2, 3.0, episodes=5, warmup_episodes=3, progress=False), Spy()
    model.learn(10**9, callback=CallbackList([stage, spy]), reset_num_timesteps=False)
    # (episodes finished before this step, learning_starts, updates); the step that ends episode 3 ends the warm-up.
    warm = [row for row in spy.rows if row[0] < 3]
    assert warm and all(updates == 0 for _, _, updates in warm)  # no updates during the warm-up
    assert all(ls == NEVER for episodes, ls, _ in warm if episodes < 2)  # random actions
    after = [row for row in spy.rows if row[0] >= 4]
    assert after and all(ls == 0 for _, ls, _ in after) and after[-1][2] >= 1
    assert stage.stage_episodes == 5


def test_warmup_actions_are_uniform() -> None:
    env = make_training_env(zeta=2.0, seed=2)
    model = tiny_td3(env)
    stage = CurriculumStageCallback(1, 2.0, episodes=3, warmup_episodes=3, progress=False)
    model.learn(10**9, callback=stage)
    actions = model.replay_buffer.actions[: model.replay_buffer.size(), 0, 0]
    assert actions.min() < -0.8 and actions.max() > 0.8 and abs(actions.mean()) < 0.2


def test_episodes_are_counted_over_all_envs() -> None:
    env = make_training_env(zeta=2.0, seed=3, n_envs=2)
    model = tiny_td3(env, train_freq=(8, "step"))
    stage = CurriculumStageCallback(1, 5.0, episodes=4, progress=False)
    model.learn(10**9, callback=stage)
    assert stage.stage_episodes >= 4 and stage.stage_episodes <= 5
    assert inner_zeta(env, 0) == inner_zeta(env, 1) == 5.0
    assert len(stage.episodes_log) == stage.stage_episodes


def test_episode_seeding_depends_only_on_the_episode_index() -> None:
    def starts(first: int, n: int) -> list[tuple]:
        env = EpisodeSeeding(gym.make(PLUME_TRACKING_ID), seed=7, first_episode=first)
        return [tuple(np.round(env.reset(seed=999)[1]["position"], 6)) for _ in range(n)]

    assert starts(0, 3)[2] == starts(2, 1)[0]
    assert len(set(starts(0, 3))) == 3


def test_summary_statistics() -> None:
    stage = CurriculumStageCallback(1, 2.0, episodes=3, progress=False,
                                    episodes_log=[{"success": True, "time": 50.0, "reward": 100.0, "length": 5},
                                                  {"success": False, "time": 200.0, "reward": -100.0, "length": 9}])
    stage.stage_episodes = 2
    summary = stage.summary()
    assert summary["success_rate"] == 0.5 and summary["mean_search_time"] == 50.0 and summary["mean_reward"] == 0.0


@pytest.mark.parametrize("bad", [{"stage": "5"}, {"episodes": 0}, {"episodes": (10, 10)}, {"episodes": (5, 5, 0, 5)},
                                 {"warmup_fraction": 1.5}, {"algo": "sac"}])
def test_bad_settings_are_rejected(bad: dict) -> None:
    from sb3_plume.experiments.settings import TrainSettings

    with pytest.raises(ValueError, match=next(iter(bad))):
        TrainSettings(**bad).validate()


def test_training_env_is_a_dummy_vec_env() -> None:
    assert isinstance(make_training_env(2.0, 0), DummyVecEnv)


def test_several_training_envs_are_one_batched_env_seeded_per_episode() -> None:
    from stable_baselines3.common.vec_env import VecMonitor

    from sb3_plume.envs import PlumeTrackingVecEnv

    env = make_training_env(2.0, 7, n_envs=3)
    assert isinstance(env, VecMonitor) and isinstance(env.venv, PlumeTrackingVecEnv)
    first = env.reset()
    again = make_training_env(2.0, 7, n_envs=3).reset()
    np.testing.assert_array_equal(first, again)  # episode k of env i depends on (seed, i, k) only
    resumed = make_training_env(2.0, 7, n_envs=3, first_episodes=[4, 0, 2])
    resumed.reset()
    assert list(resumed.venv.episode_counts) == [5, 1, 3]


def test_episode_counts_per_stage() -> None:
    from sb3_plume.experiments.settings import TrainSettings

    settings = TrainSettings(episodes=(300, 100, 100, 200), warmup_fraction=0.1)
    settings.validate()
    assert [settings.stage_episodes(k) for k in (1, 2, 3, 4)] == [300, 100, 100, 200]
    assert settings.warmup_episodes(1) == 30 and settings.warmup_episodes(4) == 20
