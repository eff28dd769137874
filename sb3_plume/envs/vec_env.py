"""A Stable-Baselines3 ``VecEnv`` of ``n`` plume-tracking robots stepped as one batch.

Equivalent to ``DummyVecEnv([PlumeTrackingEnv(...)] * n)`` in behaviour, but the ``n`` plumes advance in
one compiled loop and the robot logic runs over arrays, so a step costs far less than ``n`` env steps.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from sb3_plume.envs.plume_tracking import PlumeTrackingEnv
from sb3_plume.envs.task import PlumeTask


class PlumeTrackingVecEnv(VecEnv):
    """``n_envs`` independent :class:`PlumeTrackingEnv` episodes, auto-reset like SB3's ``DummyVecEnv``.

    Environment ``i`` seeded with ``seed + i`` behaves exactly like a ``PlumeTrackingEnv`` reset with that
    seed and given the same actions (each plume has its own random stream).

    :param n_envs: number of robots (>= 1)
    :param episode_seed: optional ``episode_seed(env_index, episode_index) -> int``: every episode of env
        ``i``, the first included, is then reset with ``np.random.default_rng(episode_seed(i, k))``
        (``seed()`` is ignored), so episode ``k`` meets the same plume whatever ran before it — what
        lets a resumed training run replay the same episodes
    :param first_episodes: episodes each env has already run (with ``episode_seed``, when resuming)
    :param env_kwargs: keyword arguments of :class:`PlumeTrackingEnv` (``render_mode`` excepted). The research aids
        of :mod:`sb3_plume.envs.wrappers` wrap this env with their ``Vec...`` twins, which read ``plume_config``,
        ``task_config`` and the infos (step infos and ``reset_infos``), never the robots' state arrays
    """

    def __init__(self, n_envs: int = 16, episode_seed: Callable[[int, int], int] | None = None,
                 first_episodes: Sequence[int] | None = None, **env_kwargs: Any) -> None:
        if int(n_envs) != n_envs or n_envs < 1:
            raise ValueError(f"n_envs={n_envs!r} must be an integer >= 1")
        if env_kwargs.get("render_mode") is not None:
            raise ValueError("PlumeTrackingVecEnv does not render; use PlumeTrackingEnv(render_mode=...)")
        # One template env validates the keywords and defines the spaces and configs.
        template = PlumeTrackingEnv(**env_kwargs)
        self.plume_config, self.task_config = template.plume_config, template.task_config
        self.task = PlumeTask(self.plume_config, self.task_config, n=int(n_envs))
        self._rngs = [np.random.default_rng() for _ in range(int(n_envs))]
        self._actions = np.zeros((int(n_envs), 1), dtype=np.float32)
        self._all = np.arange(int(n_envs))
        self.episode_seed = episode_seed
        counts = first_episodes if first_episodes is not None else [0] * int(n_envs)
        self.episode_counts = np.array(counts, dtype=np.int64)
        if self.episode_counts.shape != (int(n_envs),):
            raise ValueError(f"first_episodes has {self.episode_counts.size} entries; n_envs={n_envs}")
        self.render_mode = None
        self.metadata = template.metadata
        super().__init__(int(n_envs), template.observation_space, template.action_space)

    # ------------------------------------------------------------------ VecEnv API
    def reset(self) -> VecEnvObs:
        for i in range(self.num_envs):
            if self._seeds[i] is not None:
                self._rngs[i] = np.random.default_rng(self._seeds[i])
            self.task.reset(i, self._episode_rng(i), self._options[i] or None)
            self.reset_infos[i] = self._first_info(i)
        self._reset_seeds()
        self._reset_options()
        return self.task.observation()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, 1)

    def step_wait(self) -> VecEnvStepReturn:
        reward, terminated, truncated, found = self.task.step(self._actions[:, 0], self._all)
        obs = self.task.observation()
        dones = terminated | truncated
        infos: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            info = self.task.info(i)
            info["is_success"] = bool(found[i])
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            if dones[i]:
                info["terminal_observation"] = obs[i].copy()
                self.task.reset(i, self._episode_rng(i))
                self.reset_infos[i] = self._first_info(i)  # the next episode's first info, as DummyVecEnv keeps it
                obs[i] = self.task.observation(np.array([i]))[0]
            infos.append(info)
        return obs, reward.astype(np.float32), dones, infos

    def _first_info(self, i: int) -> dict[str, Any]:
        """Env ``i``'s first info of an episode."""
        info = self.task.info(i)
        info["is_success"] = False
        return info

    def _episode_rng(self, i: int) -> np.random.Generator:
        """The generator that resets env ``i``'s next episode (and counts the episode)."""
        if self.episode_seed is not None:
            self._rngs[i] = np.random.default_rng(self.episode_seed(i, int(self.episode_counts[i])))
        self.episode_counts[i] += 1
        return self._rngs[i]

    def close(self) -> None:
        pass

    def set_zeta(self, zeta: float, indices: VecEnvIndices = None) -> None:
        """Change the turbulence of the plumes ``indices`` (default all)."""
        self.task.set_zeta(list(self._get_indices(indices)), float(zeta))

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        if method_name != "set_zeta":
            raise AttributeError(f"PlumeTrackingVecEnv supports env_method('set_zeta', ...) only, not {method_name!r}")
        self.set_zeta(method_args[0] if method_args else method_kwargs["zeta"], indices)
        return [None] * len(list(self._get_indices(indices)))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        ids = self._get_indices(indices)
        if attr_name == "zeta":
            return [float(self.task.sim.configs[i].zeta) for i in ids]
        if attr_name in ("render_mode", "metadata", "observation_space", "action_space"):
            return [getattr(self, attr_name)] * len(list(ids))
        raise AttributeError(f"PlumeTrackingVecEnv has no attribute {attr_name!r} per env (try 'zeta')")

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError("set_attr is not supported: use env_method('set_zeta', value) for the turbulence")

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False] * len(list(self._get_indices(indices)))

    def _get_indices(self, indices: VecEnvIndices) -> Sequence[int] | Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices
