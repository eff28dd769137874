"""The settings of the plume-tracking task, in three small frozen groups and the rules that join them.

:class:`RobotConfig` is the vehicle, :class:`SensorConfig` what it measures, :class:`EpisodeDistribution` which
episodes it meets (starts, sources, turbulence, wind direction); :class:`TaskConfig` adds the episode's rules (time
limit, reward, pre-search). Lengths in m, times in s, speeds in m/s. Each group checks itself and raises a
``ValueError`` naming the bad value and its accepted range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from sb3_plume.simulator import PlumeConfig
from sb3_plume.simulator.config import ZETA_MAX

#: Rewards of the paper's eq. 4.
REWARD_DETECTION = 1.0
REWARD_FOUND = 100.0
REWARD_FAILURE = -100.0
#: Half-angle (rad) of the cone around the mean wind, seen from the source, that a downwind start is drawn in
#: (``EpisodeDistribution.downwind_start_probability``).
DOWNWIND_START_HALF_ANGLE = math.pi / 4


def _check(name: str, value: float, low: float, high: float, low_open: bool = True) -> None:
    inside = low < value if low_open else low <= value
    if not (math.isfinite(value) and inside and value <= high):
        raise ValueError(f"{name}={value!r} is outside the accepted range {'(' if low_open else '['}{low}, {high}]")


def from_mapping(cls: type, value: Any, keyword: str) -> Any:
    """``value`` as a ``cls`` (a mapping from YAML or the command line gives its fields); ``TypeError`` naming
    ``keyword`` and the accepted fields on an unknown one."""
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if not isinstance(value, dict):
        raise TypeError(f"{keyword}={value!r} must be a {cls.__name__} or a mapping of its fields")
    accepted = [f.name for f in fields(cls)]
    unknown = sorted(set(value) - set(accepted))
    if unknown:
        raise TypeError(f"{keyword}: unknown field(s) {unknown}; {cls.__name__} accepts {accepted}")
    return cls(**value)


@dataclass(frozen=True)
class RobotConfig:
    """The vehicle.

    :param speed: robot speed v (m/s); the paper's robot moves at a constant 1 m/s
    :param step_seconds: duration of one env step (s), a whole multiple of the plume's ``filament_dt``
    :param max_turn: the turn (rad) that action +-1 commands; the paper's range is +-pi/2
    :param success_radius: the source counts as found within this distance (m)
    """

    speed: float = 1.0
    step_seconds: float = 1.0
    max_turn: float = math.pi / 2
    success_radius: float = 3.0

    def validate(self, plume: PlumeConfig) -> None:
        for name, high in (("speed", 20.0), ("step_seconds", 60.0), ("max_turn", math.pi), ("success_radius", 50.0)):
            _check(name, getattr(self, name), 0.0, high)
        ratio = self.step_seconds / plume.filament_dt
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(
                f"step_seconds={self.step_seconds!r} must be a whole multiple of filament_dt={plume.filament_dt!r} s")


@dataclass(frozen=True)
class SensorConfig:
    """What the robot measures (eq. 2-3).

    :param threshold: detection threshold tau on the sensor reading (molecules/cm^3)
    :param sensor_time_constant: None for an instantaneous sensor, else 1/alpha (s) of the first-order filter
        dc/dt = alpha (C - c) of F02
    :param wind_noise_std: std of Gaussian noise added to each measured wind component (m/s)
    :param wind_obs_max: measured wind components are clipped to +-wind_obs_max (m/s)
    :param delta_max: the non-detection period delta is observed as min(delta, delta_max) / delta_max (s); before
        the first detection it is 1
    """

    threshold: float = 100.0
    sensor_time_constant: float | None = None
    wind_noise_std: float = 0.0
    wind_obs_max: float = 10.0
    delta_max: float = 100.0

    def validate(self) -> None:
        _check("threshold", self.threshold, 0.0, 1e12)
        _check("wind_obs_max", self.wind_obs_max, 0.0, 1e3)
        _check("delta_max", self.delta_max, 0.0, 1e6)
        _check("wind_noise_std", self.wind_noise_std, 0.0, 1e3, low_open=False)
        if self.sensor_time_constant is not None:
            _check("sensor_time_constant", self.sensor_time_constant, 0.0, 1e3)


@dataclass(frozen=True)
class EpisodeDistribution:
    """Which episodes the robot meets: where it starts, where the source is, the turbulence and the wind direction.

    :param start: fixed start position (m), or None for a uniformly random start
    :param start_margin: random starts keep this distance from the area walls (m)
    :param min_start_distance: random starts keep this distance from the source (m)
    :param downwind_start_probability: with this probability a random start is drawn downwind of the source
        instead of anywhere: within :data:`DOWNWIND_START_HALF_ANGLE` of the episode's mean wind direction seen
        from the source (the paper's Table start, (80, -40) m from a source at (20, 0) m, is 34 deg off it). With
        ``random_source`` the source is drawn again with the start until the pair fits in the area. 0: anywhere
    :param random_source: draw the source uniformly in the area, ``source_margin`` m inside the walls, at every
        reset without a ``source`` option; False keeps the configured source (the paper)
    :param source_margin: random sources keep this distance from the area walls (m)
    :param zeta_range: None (the configured zeta), or (low, high): draw the turbulence zeta uniformly in
        [low, high] at every reset (domain randomization for training; it overrides ``set_zeta``)
    :param wind_angle_range: None (the configured mean wind), or (low, high) in degrees: at every reset turn the
        mean wind U0 by an angle drawn uniformly in [low, high] (counter-clockwise positive), keeping its speed
    :param wind_turn: None (a steady mean wind), or (seconds, degrees): the episode's mean wind turns by ``degrees``
        (counter-clockwise positive, keeping its speed) once the robot's clock, which starts at 0 with the robot and
        runs through the pre-search, reaches ``seconds``, as plumetracknets' switch-once wind. The boundary of the
        wind field turns at once; the interior follows by advection and diffusion
    :param replay_zetas: turbulences of earlier curriculum stages; with probability ``replay_zeta_probability`` a
        reset draws its zeta uniformly among them instead of the configured one. Empty: always the configured zeta
    :param replay_zeta_probability: that probability, in [0, 1]
    :param skip_ended_presearch: training: a reset whose zigzag pre-search already ended the episode (source
        reached, or time up) starts the next episode instead, so the agent never acts in an episode that is over
        (``info["presearch_skipped"]`` counts them). False (the evaluation's): handed over as it is
    :param end_diverged_episodes: training: when the explicit wind scheme diverges (a rare gust near zeta 7), end
        that robot's episode instead of raising: the step is ``truncated`` (``info["plume_diverged"]``), and a
        reset whose plume diverged starts the next episode (``info["diverged_skipped"]``). False (the
        evaluation's, which records such a trial as ``diverged``): ``PlumeInstabilityError`` is raised
    """

    start: tuple[float, float] | None = None
    start_margin: float = 5.0
    min_start_distance: float = 10.0
    downwind_start_probability: float = 0.0
    random_source: bool = False
    source_margin: float = 5.0
    zeta_range: tuple[float, float] | None = None
    wind_angle_range: tuple[float, float] | None = None
    wind_turn: tuple[float, float] | None = None
    replay_zetas: tuple[float, ...] = ()
    replay_zeta_probability: float = 0.0
    skip_ended_presearch: bool = False
    end_diverged_episodes: bool = False

    def __post_init__(self) -> None:
        # YAML and the command line give lists; keep the frozen config hashable and printable as tuples.
        for name in ("start", "zeta_range", "wind_angle_range", "wind_turn", "replay_zetas"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, tuple):
                object.__setattr__(self, name, tuple(float(v) for v in value))

    def validate(self, plume: PlumeConfig) -> None:
        for name in ("start_margin", "min_start_distance", "source_margin"):
            _check(name, getattr(self, name), 0.0, 1e3, low_open=False)
        for name, value, low, high in (("zeta_range", self.zeta_range, 0.0, ZETA_MAX),
                                       ("wind_angle_range", self.wind_angle_range, -180.0, 180.0)):
            if value is not None and (len(value) != 2 or value[0] > value[1]
                                      or not all(math.isfinite(v) and low <= v <= high for v in value)):
                raise ValueError(f"{name}={value!r} must be None or (low, high) with {low} <= low <= high <= {high}")
        if self.wind_turn is not None and (
                len(self.wind_turn) != 2 or not all(math.isfinite(v) for v in self.wind_turn)
                or not 0.0 < self.wind_turn[0] <= 1e6 or not -180.0 <= self.wind_turn[1] <= 180.0):
            raise ValueError(f"wind_turn={self.wind_turn!r} must be None or (seconds, degrees) with 0 < seconds <= "
                             "1000000 and -180 <= degrees <= 180")
        if self.zeta_range is not None:
            plume.replace(zeta=float(self.zeta_range[1]))  # the wind scheme stays stable at the largest zeta
        if not all(math.isfinite(z) and 0.0 <= z <= ZETA_MAX for z in self.replay_zetas):
            raise ValueError(f"replay_zetas={list(self.replay_zetas)!r} must be turbulences in [0, {ZETA_MAX}]")
        for name in ("downwind_start_probability", "replay_zeta_probability"):
            if not (math.isfinite(getattr(self, name)) and 0.0 <= getattr(self, name) <= 1.0):
                raise ValueError(f"{name}={getattr(self, name)!r} must be in [0, 1]")
        if self.replay_zeta_probability > 0 and not self.replay_zetas:
            raise ValueError(f"replay_zeta_probability={self.replay_zeta_probability!r} needs replay_zetas")
        for zeta in self.replay_zetas:
            plume.replace(zeta=float(zeta))  # each must keep the wind scheme stable
        if self.start is not None:
            plume.check_inside("start", self.start)
        half_side = 0.5 * min(plume.x_range[1] - plume.x_range[0], plume.y_range[1] - plume.y_range[0])
        for name in ("start_margin", "source_margin"):
            if getattr(self, name) >= half_side:
                raise ValueError(f"{name}={getattr(self, name)!r} must be below half the area side ({half_side} m)")


@dataclass(frozen=True)
class TaskConfig:
    """The task: the three groups and the episode's rules.

    :param robot: the vehicle
    :param sensor: its sensors
    :param episodes: the episode distribution
    :param max_episode_seconds: time limit T (s): 200 in training, 400 in the paper's tests
    :param timeout_is_terminal: True (the paper): the time limit is a failure, ``terminated=True`` and -100;
        False (Gymnasium's time limit): ``truncated=True`` with the step's usual reward, so a learner that
        bootstraps through the truncation is not also charged the failure
    :param zigzag_presearch: drive the robot with the zigzag until the first detection inside ``reset`` (the
        paper's protocol); the agent acts from the first detection on
    :param detection_reward: reward of a step with a detection (eq. 4: +1). With discount gamma, staying in the
        plume is worth about detection_reward / (1 - gamma) and reaching the source k steps away 100 gamma^k, so a
        large detection reward makes circling in the plume beat homing in; the evaluation never counts it
    """

    robot: RobotConfig = field(default_factory=RobotConfig)
    sensor: SensorConfig = field(default_factory=SensorConfig)
    episodes: EpisodeDistribution = field(default_factory=EpisodeDistribution)
    max_episode_seconds: float = 200.0
    timeout_is_terminal: bool = True
    zigzag_presearch: bool = True
    detection_reward: float = REWARD_DETECTION

    def validate(self, plume: PlumeConfig) -> None:
        """Raise ``ValueError`` naming the first invalid setting and its accepted range."""
        self.robot.validate(plume)
        self.sensor.validate()
        self.episodes.validate(plume)
        _check("max_episode_seconds", self.max_episode_seconds, 0.0, 1e6)
        _check("detection_reward", self.detection_reward, 0.0, 1e3, low_open=False)


#: Env keywords that hold one of the config groups above.
CONFIG_KEYWORDS = ("robot", "sensor", "episodes")


def merge_env_kwargs(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """``base`` updated by ``override``; the config groups (:data:`CONFIG_KEYWORDS`, given as mappings) merge field by
    field, so a protocol's ``episodes`` and a policy's ``episodes`` both count."""
    merged = dict(base)
    for key, value in override.items():
        if key in CONFIG_KEYWORDS and isinstance(merged.get(key), dict) and isinstance(value, dict):
            merged[key] = {**merged[key], **value}
        else:
            merged[key] = value
    return merged
