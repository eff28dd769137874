"""The odour plume tracking env of the paper (sections III-B and V-A) on the F02 filament simulator."""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_plume.envs.config import (
    REWARD_DETECTION,
    EpisodeDistribution,
    RobotConfig,
    SensorConfig,
    TaskConfig,
    from_mapping,
)
from sb3_plume.envs.task import PlumeTask
from sb3_plume.simulator import PlumeConfig

#: Keywords of earlier versions and where each now lives (for the error that meets an old config).
MOVED_KEYWORDS = {
    **{name: "robot" for name in ("speed", "step_seconds", "max_turn", "success_radius")},
    **{name: "sensor" for name in ("sensor_time_constant", "wind_noise_std", "wind_obs_max", "delta_max")},
    **{name: "episodes" for name in ("start_margin", "min_start_distance", "downwind_start_probability",
                                     "random_source", "source_margin", "zeta_range", "wind_angle_range",
                                     "wind_turn", "replay_zetas", "replay_zeta_probability", "skip_ended_presearch",
                                     "end_diverged_episodes")},
}
#: Research aids of earlier versions that are wrappers now (sb3_plume.envs.wrappers).
WRAPPER_KEYWORDS = {"observe_position": "ObservePosition", "delta_encoding": "LogDelta",
                    "observe_wind_spread": "ObserveWindSpread", "residual_to": "ResidualControl",
                    "residual_after_detection": "ResidualControl", "residual_wall_margin": "ResidualControl",
                    "residual_delay": "ResidualControl", "distance_shaping": "DistanceShaping",
                    "shaping_gamma": "DistanceShaping"}


def unknown_keywords_message(unknown: dict[str, Any]) -> str:
    """One line naming each unknown env keyword and, for one of an earlier version, where it lives now."""
    hints = []
    for name in sorted(unknown):
        if name in MOVED_KEYWORDS:
            hints.append(f"{name} (a field of {MOVED_KEYWORDS[name]}={{'{name}': ...}})")
        elif name in WRAPPER_KEYWORDS:
            hints.append(f"{name} (now the wrapper sb3_plume.envs.wrappers.{WRAPPER_KEYWORDS[name]})")
        elif name == "teacher":
            hints.append("teacher (removed: teacher labels are no longer part of the env)")
        else:
            hints.append(name)
    return f"PlumeTrackingEnv got unknown keyword(s): {', '.join(hints)}"


def observation_space(task: TaskConfig) -> spaces.Box:
    """The space of eq. 2's observation (vx, vy, ux, uy, delta) under ``task``'s robot and sensor."""
    v, w = task.robot.speed, task.sensor.wind_obs_max
    return spaces.Box(low=np.array([-v, -v, -w, -w, 0.0], dtype=np.float32),
                      high=np.array([v, v, w, w, 1.0], dtype=np.float32), dtype=np.float32)


class PlumeTrackingEnv(gym.Env):
    """
    ## Description

    A mobile robot moving at 1 m/s in a 100 m x 100 m area must find an odour source from what it senses
    at its own position: the wind (anemometer), whether the odour concentration exceeds a threshold
    (chemical sensor) and its own heading. The plume is the filament model of Farrell et al. (2002): a
    time-varying wind field with noisy boundaries carries meandering, growing odour filaments released
    10 times per second at the source. The turbulence parameter ``zeta`` sets how much the plume
    meanders: 2 is the paper's "laminar" case, 5 its "turbulent" one. This is the environment of
    "Robotic Odor Source Localization via End-to-End Recurrent Deep Reinforcement Learning".

    By default (``zigzag_presearch=True``, the paper's protocol) ``reset`` drives the robot with a
    crosswind zigzag until its first detection, and the agent takes over from there.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``: the heading change, scaled to [-pi/2, pi/2] rad.

    | Num | Action | Min | Max |
    |-----|--------|-----|-----|
    | 0 | relative turn / (pi/2); positive turns clockwise (the paper's convention) | -1 | 1 |

    ## Observation Space

    ``Box((5,), float32)``, the paper's eq. 2:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0 | vx = v cos(psi), robot velocity | -v | v | m/s |
    | 1 | vy = v sin(psi) | -v | v | m/s |
    | 2 | ux, measured wind | -wind_obs_max | wind_obs_max | m/s |
    | 3 | uy, measured wind | -wind_obs_max | wind_obs_max | m/s |
    | 4 | delta, time since the last detection: min(delta, delta_max) / delta_max, 1 before any detection | 0 | 1 | - |

    Other observations (not the paper) are wrappers of :mod:`sb3_plume.envs.wrappers`: ``ObservePosition`` (the
    robot's position scaled to [-1, 1]), ``LogDelta`` (delta on a log scale), ``ObserveWindSpread`` (how far the
    measured wind direction has wandered over ~40 s) and ``ResidualControl`` (the agent corrects a riding
    navigator whose action ends the observation).

    ## Rewards

    The paper's eq. 4: +1 for a step that ends above the detection threshold, 0 below it, +100 when
    the source is found, -100 when the robot leaves the area or runs out of time. ``detection_reward``
    changes the +1 (a training choice: the evaluation counts successes and search times only). The wrapper
    ``DistanceShaping`` adds potential-based shaping for training.

    ## Starting State

    A fresh plume: 10 s of wind spin-up and 100 s of release before the robot starts. The robot starts at
    ``start`` (or uniformly at random, at least ``min_start_distance`` m from the source and ``start_margin`` m
    inside the walls, or downwind of it with ``downwind_start_probability``) with a uniformly random heading;
    ``reset(options=...)`` can fix ``start``, ``source`` and ``heading`` for one episode.
    :class:`~sb3_plume.envs.config.EpisodeDistribution` also draws the source (``random_source``), zeta
    (``zeta_range``, ``replay_zetas``) and the wind direction (``wind_angle_range``) per episode, and can turn the wind
    once during it (``wind_turn``).

    ## Episode End

    - Termination: the robot is within 3 m of the source (``info["is_success"] = True``), or it left the
      area.
    - Time limit ``max_episode_seconds`` (200 s in training, 400 s in the paper's tests): a terminal
      failure with -100 when ``timeout_is_terminal`` (the paper), a truncation with the usual reward otherwise.

    ## Arguments

    ```python
    >>> import gymnasium as gym
    >>> import sb3_plume
    >>> env = gym.make("sb3_plume/PlumeTracking-v0", zeta=5.0, start=(80.0, -40.0), max_episode_seconds=400)
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape
    (5,)

    ```

    - ``zeta``: turbulence, 0 to 10 (see :class:`sb3_plume.simulator.PlumeConfig` for the calibrated
      mapping to boundary noise); ``mean_wind``: U0 (m/s); ``source``: (x, y) m
    - ``start``: (x, y) m or None (random; shorthand for ``episodes.start``); ``max_episode_seconds`` (s);
      ``threshold`` (molecules/cm^3; shorthand for ``sensor.threshold``)
    - ``timeout_is_terminal``, ``zigzag_presearch``, ``detection_reward``: see
      :class:`sb3_plume.envs.config.TaskConfig`
    - ``robot``: :class:`~sb3_plume.envs.config.RobotConfig` (speed, step, turn range, success radius);
      ``sensor``: :class:`~sb3_plume.envs.config.SensorConfig` (threshold, filter, wind noise and clip, delta_max);
      ``episodes``: :class:`~sb3_plume.envs.config.EpisodeDistribution`. Each also as a mapping of its fields
      (YAML: ``episodes: {random_source: true}``)
    - ``plume_config``: a full :class:`PlumeConfig`; the keywords above override its fields
    - ``render_mode``: ``"rgb_array"`` or ``"human"``

    ## Info

    ``position`` (m), ``heading`` (rad), ``wind`` (measured, m/s), ``concentration`` (sensor reading,
    molecules/cm^3), ``detected``, ``time`` (s since the start, pre-search included),
    ``time_since_detection`` (s, inf before any), ``presearch_seconds``, ``distance_to_source`` (m),
    ``wall_distance`` (m to the nearest wall, negative outside), ``source`` (m; for evaluation and wrappers, not for
    navigators), ``zeta``, ``is_success``, ``presearch_skipped`` (episodes a reset skipped because their pre-search
    had ended them, with ``episodes.skip_ended_presearch``), ``plume_diverged`` and ``diverged_skipped`` (with
    ``episodes.end_diverged_episodes``). The wrapper ``PrivilegedState`` adds ``privileged_state`` for an asymmetric
    critic.

    ## Version History

    - v0: initial version (F02 model, coloured boundary noise with gain 0.2 zeta^1.5, threshold 100).
      Later additions keep v0's behaviour by default: ``detection_reward`` (default 1, the paper), the episode
      distribution's random sources, zetas, wind angles, wind turns and downwind starts, ``skip_ended_presearch`` and
      ``end_diverged_episodes`` (default off). With ``timeout_is_terminal=False`` a timeout is a plain truncation
      (no -100). Settings grouped into ``robot``, ``sensor`` and ``episodes``; the observation options, residual
      control, the privileged state and distance shaping became wrappers (:mod:`sb3_plume.envs.wrappers`); the
      teacher labels were removed.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        zeta: float = 2.0,
        mean_wind: tuple[float, float] = (1.0, 0.0),
        source: tuple[float, float] = (20.0, 0.0),
        start: tuple[float, float] | None = None,
        max_episode_seconds: float = 200.0,
        threshold: float | None = None,
        timeout_is_terminal: bool = True,
        zigzag_presearch: bool = True,
        detection_reward: float = REWARD_DETECTION,
        robot: RobotConfig | dict[str, Any] | None = None,
        sensor: SensorConfig | dict[str, Any] | None = None,
        episodes: EpisodeDistribution | dict[str, Any] | None = None,
        plume_config: PlumeConfig | None = None,
        render_mode: str | None = None,
        **unknown: Any,
    ) -> None:
        if unknown:
            raise TypeError(unknown_keywords_message(unknown))
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r} must be None or one of {self.metadata['render_modes']}")
        base = plume_config if plume_config is not None else PlumeConfig()
        plume = base.replace(zeta=float(zeta), mean_wind=tuple(map(float, mean_wind)),
                             source=tuple(map(float, source)))
        sensor = from_mapping(SensorConfig, sensor, "sensor")
        if threshold is not None:
            sensor = dataclasses.replace(sensor, threshold=float(threshold))
        episodes = from_mapping(EpisodeDistribution, episodes, "episodes")
        if start is not None:
            episodes = dataclasses.replace(episodes, start=(float(start[0]), float(start[1])))
        self.task_config = TaskConfig(
            robot=from_mapping(RobotConfig, robot, "robot"), sensor=sensor, episodes=episodes,
            max_episode_seconds=float(max_episode_seconds), timeout_is_terminal=bool(timeout_is_terminal),
            zigzag_presearch=bool(zigzag_presearch), detection_reward=float(detection_reward),
        )
        self.plume_config = plume
        self.task = PlumeTask(plume, self.task_config, n=1)
        self.render_mode = render_mode
        self.observation_space = observation_space(self.task_config)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self._ids = np.array([0])
        self._renderer = None
        self._episode_started = False

    # ------------------------------------------------------------------ public knobs
    @property
    def zeta(self) -> float:
        """Current turbulence parameter of the plume."""
        return float(self.task.sim.configs[0].zeta)

    def set_zeta(self, zeta: float) -> None:
        """Change the turbulence (for curricula: call through ``VecEnv.env_method("set_zeta", z)``).

        Takes effect at once in the running plume; the next ``reset`` starts a plume at the new value.
        """
        self.task.set_zeta([0], float(zeta))

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.task.reset(0, self.np_random, options)
        self._episode_started = True
        if self.render_mode == "human":
            self.render()
        return self._obs(), self._info(found=False)

    def step(self, action):
        if not self._episode_started:
            raise RuntimeError("call reset() before step()")
        reward, terminated, truncated, found = self.task.step(np.asarray(action, dtype=np.float32), self._ids)
        if terminated[0] or truncated[0]:
            self._episode_started = False
        if self.render_mode == "human":
            self.render()
        return self._obs(), float(reward[0]), bool(terminated[0]), bool(truncated[0]), self._info(bool(found[0]))

    def _obs(self) -> np.ndarray:
        return self.task.observation(self._ids)[0]

    def _info(self, found: bool) -> dict[str, Any]:
        info = self.task.info(0)
        info["is_success"] = found
        return info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self._renderer is None:
            from sb3_plume.envs.rendering import PlumeRenderer

            self._renderer = PlumeRenderer(self.task.plume_config, fps=self.metadata["render_fps"],
                                           human=self.render_mode == "human")
        frame = self._renderer.draw(self.task, 0)
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
