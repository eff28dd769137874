"""The plume-tracking task for a batch of robots: motion, sensing, reward and episode end.

:class:`PlumeTask` holds ``n`` robots, each in its own plume of one :class:`PlumeSimulator`, with the
episode logic of the paper (section III-B, eq. 2-4) written once over arrays. The Gymnasium env uses it
with ``n = 1``; the batched vector env with ``n > 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sb3_plume.navigators.base import wrap_angle
from sb3_plume.navigators.zigzag import ZigzagNavigator
from sb3_plume.simulator import PlumeConfig, PlumeInstabilityError
from sb3_plume.simulator.config import ZETA_MAX

#: Rewards of the paper's eq. 4.
REWARD_DETECTION = 1.0
REWARD_FOUND = 100.0
REWARD_FAILURE = -100.0

RESET_OPTION_KEYS = frozenset({"start", "source", "heading"})
#: Components of ``info["privileged_state"]``: what decides the return but is hidden from the observation. For an
#: asymmetric critic (the actor never reads it). All dimensionless:
#: source_dx, source_dy: source minus robot position over the area's half width / half height (about [-2, 2]);
#: x, y: the robot's position scaled to [-1, 1] across the area; time_left: (T - t) / T in [0, 1], T the episode's
#: time limit and t the time since the start (pre-search included); zeta: the plume's turbulence over ZETA_MAX;
#: wall_distance: distance to the nearest wall over half the area's shorter side, in [0, 1].
PRIVILEGED_STATE_NAMES = ("source_dx", "source_dy", "x", "y", "time_left", "zeta", "wall_distance")
#: Sign of each component under the reflection y -> -y (for mirror augmentation of replayed sequences).
PRIVILEGED_STATE_MIRROR = (1.0, -1.0, 1.0, -1.0, 1.0, 1.0, 1.0)
#: A reset that skips this many ended pre-searches in a row gives up (the episodes are too short to act in).
MAX_SKIPPED_EPISODES = 1000
#: Observation size with ``observe_position`` (eq. 2's five components and the scaled position).
OBSERVATION_SIZE_WITH_POSITION = 7
#: Time constant (s) of the running average behind ``observe_wind_spread``: long enough that a minute of readings
#: tells zeta = 2 from zeta = 5 in most episodes (research/scripts/wind_spread_by_zeta.py: medians 0.10 and 0.42 rad at
#: 60 s, AUC 0.94), short enough to say something in the first half-minute.
WIND_SPREAD_SECONDS = 40.0
#: Half-angle (rad) of the cone around the mean wind, seen from the source, that a downwind start is drawn in
#: (``TaskConfig.downwind_start_probability``).
DOWNWIND_START_HALF_ANGLE = math.pi / 4
#: Tries at drawing a random start (and, for a downwind start with a random source, its source) before giving up.
START_TRIES = 1000
#: How delta (the time since the last detection) can be reported: see ``TaskConfig.delta_encoding``.
DELTA_ENCODINGS = ("linear", "log")
#: Task settings that change what an observation means (not its size alone): a policy trained with them needs
#: the same at test time, so they travel with the model (``observation_env_kwargs``).
#: ``residual_to`` adds the base navigator's action to the observation and to what the agent's action means;
#: ``zigzag_presearch`` False (set in training) makes the agent act from the start, searching for the plume itself;
#: ``residual_after_detection`` leaves that search to the base navigator alone, ``residual_wall_margin`` the walls,
#: ``residual_delay`` its first seconds.
OBSERVATION_KEYWORDS = ("observe_position", "observe_wind_spread", "delta_max", "delta_encoding", "wind_obs_max",
                        "residual_to", "zigzag_presearch", "residual_after_detection", "residual_wall_margin",
                        "residual_delay")


def observation_env_kwargs(env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The keywords of ``env_kwargs`` that shape the observation (:data:`OBSERVATION_KEYWORDS`), to store with a
    model trained on that env."""
    return {key: env_kwargs[key] for key in OBSERVATION_KEYWORDS if key in env_kwargs}


@dataclass(frozen=True)
class TaskConfig:
    """Settings of the robot and the episode. Lengths in m, times in s, speeds in m/s.

    :param speed: robot speed v (m/s); the paper's robot moves at a constant 1 m/s
    :param step_seconds: duration of one env step (s), a whole multiple of the plume's ``filament_dt``
    :param max_turn: the turn (rad) that action +-1 commands; the paper's range is +-pi/2
    :param success_radius: the source counts as found within this distance (m)
    :param max_episode_seconds: time limit T (s): 200 in training, 400 in the paper's tests
    :param threshold: detection threshold tau on the sensor reading (molecules/cm^3)
    :param timeout_is_terminal: True (the paper): the time limit is a failure, ``terminated=True`` and
        -100; False (Gymnasium's time limit): ``truncated=True`` with the step's usual reward, so a learner that
        bootstraps through the truncation is not also charged the failure
    :param zigzag_presearch: drive the robot with the zigzag until the first detection inside ``reset``
        (the paper's protocol); the agent acts from the first detection on
    :param delta_max: the non-detection period delta is reported as min(delta, delta_max) / delta_max;
        before the first detection it is 1
    :param delta_encoding: ``"linear"`` (the paper): min(delta, delta_max) / delta_max; ``"log"``:
        log(1 + min(delta, delta_max) / 1 s) / log(1 + delta_max / 1 s), which spends as much of [0, 1] on the
        first seconds after a loss (where surge-and-cast decisions fall: 3 s is 0.03 linearly, 0.30 in log with
        delta_max = 100 s) as on minutes; 1 before the first detection either way
    :param wind_noise_std: std of Gaussian noise added to each measured wind component (m/s)
    :param wind_obs_max: measured wind components are clipped to +-wind_obs_max (m/s)
    :param sensor_time_constant: None for an instantaneous sensor, else 1/alpha (s) of the first-order
        filter dc/dt = alpha (C - c) of F02
    :param start: fixed start position (m), or None for a uniformly random start
    :param detection_reward: reward of a step with a detection (the paper's eq. 4: +1). With discount
        gamma, staying in the plume is worth about detection_reward / (1 - gamma) and reaching the
        source k steps away 100 gamma^k, so a large detection reward makes circling in the plume beat
        homing in; evaluation counts successes and search times, never this reward
    :param distance_shaping: k (reward per metre): potential-based shaping (Ng, Harada & Russell 1999) with
        the potential Phi = -k * (distance to the source, m) and Phi = 0 at episode end, i.e. every step
        adds shaping_gamma * Phi(after) - Phi(before). Over an episode the added rewards telescope to
        k * (start distance), the same for every policy, so with ``shaping_gamma`` equal to the agent's
        discount the best policy is unchanged, while moving toward the source pays off at once. Training
        only: it reads the source position, which the observation never holds. 0 (default): the paper
    :param shaping_gamma: the discount in the shaping term; set it to the agent's gamma
    :param observe_position: append the robot's position to the observation, scaled to [-1, 1] across the
        area ((x - x_centre) / half width, (y - y_centre) / half height): the paper's robot has a positioning
        sensor, but its eq. 2 leaves the position out. False (default): the paper's five components
    :param observe_wind_spread: append how much the measured wind direction has wandered: the circular standard
        deviation sqrt(-2 ln R) (rad, clipped to [0, pi]) of a running average of the unit wind vector with
        time constant :data:`WIND_SPREAD_SECONDS` (R its length), from the episode's first reading. Turbulence
        widens the plume by swinging the wind, so this says how wide a plume to search for before any odour is
        met; a recurrent policy could learn the same sum, but not over the hundred-odd seconds before a first
        detection from 48-step training windows. False (default): not observed
    :param random_source: draw the source uniformly in the area, ``source_margin`` m inside the walls, at
        every reset without a ``source`` option (the evaluation's random-source rule); False keeps the
        configured source (the paper)
    :param source_margin: random sources keep this distance from the area walls (m)
    :param start_margin: random starts keep this distance from the area walls (m)
    :param min_start_distance: random starts keep this distance from the source (m)
    :param downwind_start_probability: with this probability a random start is drawn downwind of the source
        instead of anywhere: within :data:`DOWNWIND_START_HALF_ANGLE` of the episode's mean wind direction
        seen from the source (the paper's Table start, (80, -40) m from a source at (20, 0) m, is 34 deg off
        it). With ``random_source`` the source is drawn again with the start until the pair fits in the area,
        so such episodes also hold fewer sources near the downwind wall. A search that starts downwind has its
        plume upwind; on uniform starts it is upwind only about half the time. 0 (default): starts anywhere
    :param zeta_range: None (the configured zeta), or (low, high): draw the turbulence zeta uniformly in
        [low, high] at every reset (domain randomization for training; it overrides ``set_zeta``)
    :param wind_angle_range: None (the configured mean wind), or (low, high) in degrees: at every reset turn
        the configured mean wind U0 by an angle drawn uniformly in [low, high] (counter-clockwise positive),
        keeping its speed (m/s)
    :param replay_zetas: turbulences of earlier curriculum stages; with probability ``replay_zeta_probability``
        a reset draws its zeta uniformly among them instead of the configured one (so a curriculum keeps
        practising what it learnt first). Empty (default): always the configured zeta
    :param replay_zeta_probability: that probability, in [0, 1]
    :param skip_ended_presearch: training: a reset whose zigzag pre-search already ended the episode (it reached
        the source, or ran out of time) starts the next episode instead, so the agent never takes a step in an
        episode that is over (the evaluation scores such trials at reset). ``info["presearch_skipped"]`` counts
        the episodes a reset skipped. False (default, the evaluation's env): the episode is handed over as it is
    :param end_diverged_episodes: training: when the explicit wind scheme diverges (a rare gust near zeta 7,
        ``PlumeInstabilityError``), end that robot's episode instead of raising: a step whose plume diverged is
        ``truncated`` (``info["plume_diverged"]``), and a reset whose plume diverged, while it warms up or
        during the pre-search, starts the next episode (``info["diverged_skipped"]`` counts them). The other
        robots of a batch go on undisturbed. False (default, the evaluation's env, which records such a trial
        as ``diverged``): the error is raised
    """

    speed: float = 1.0
    step_seconds: float = 1.0
    max_turn: float = math.pi / 2
    success_radius: float = 3.0
    max_episode_seconds: float = 200.0
    threshold: float = 100.0
    timeout_is_terminal: bool = True
    zigzag_presearch: bool = True
    delta_max: float = 100.0
    delta_encoding: str = "linear"
    wind_noise_std: float = 0.0
    wind_obs_max: float = 10.0
    sensor_time_constant: float | None = None
    start: tuple[float, float] | None = None
    start_margin: float = 5.0
    min_start_distance: float = 10.0
    downwind_start_probability: float = 0.0
    detection_reward: float = REWARD_DETECTION
    distance_shaping: float = 0.0
    shaping_gamma: float = 1.0
    observe_position: bool = False
    observe_wind_spread: bool = False
    random_source: bool = False
    source_margin: float = 5.0
    zeta_range: tuple[float, float] | None = None
    wind_angle_range: tuple[float, float] | None = None
    replay_zetas: tuple[float, ...] = ()
    replay_zeta_probability: float = 0.0
    skip_ended_presearch: bool = False
    end_diverged_episodes: bool = False

    def __post_init__(self) -> None:
        # YAML and the command line give lists; keep the frozen config hashable and printable as tuples.
        for name in ("zeta_range", "wind_angle_range", "replay_zetas"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, tuple):
                object.__setattr__(self, name, tuple(float(v) for v in value))

    def validate(self, plume: PlumeConfig) -> None:
        """Raise ``ValueError`` naming the first invalid setting and its accepted range."""
        checks = [
            ("speed", self.speed, 0.0, 20.0),
            ("step_seconds", self.step_seconds, 0.0, 60.0),
            ("max_turn", self.max_turn, 0.0, math.pi),
            ("success_radius", self.success_radius, 0.0, 50.0),
            ("max_episode_seconds", self.max_episode_seconds, 0.0, 1e6),
            ("threshold", self.threshold, 0.0, 1e12),
            ("delta_max", self.delta_max, 0.0, 1e6),
            ("wind_obs_max", self.wind_obs_max, 0.0, 1e3),
        ]
        for name, value, low, high in checks:
            if not (math.isfinite(value) and low < value <= high):
                raise ValueError(f"{name}={value!r} is outside the accepted range ({low}, {high}]")
        if self.delta_encoding not in DELTA_ENCODINGS:
            raise ValueError(f"delta_encoding={self.delta_encoding!r} must be one of {DELTA_ENCODINGS}")
        for name, value in (("wind_noise_std", self.wind_noise_std), ("start_margin", self.start_margin),
                            ("min_start_distance", self.min_start_distance), ("source_margin", self.source_margin),
                            ("detection_reward", self.detection_reward),
                            ("distance_shaping", self.distance_shaping)):
            if not (math.isfinite(value) and 0.0 <= value <= 1e3):
                raise ValueError(f"{name}={value!r} is outside the accepted range [0, 1000]")
        if not (math.isfinite(self.shaping_gamma) and 0.0 < self.shaping_gamma <= 1.0):
            raise ValueError(f"shaping_gamma={self.shaping_gamma!r} is outside the accepted range (0, 1]")
        if self.sensor_time_constant is not None and not (
            math.isfinite(self.sensor_time_constant) and 0.0 < self.sensor_time_constant <= 1e3
        ):
            raise ValueError(f"sensor_time_constant={self.sensor_time_constant!r} must be None or in (0, 1000] s")
        for name, value, low, high in (("zeta_range", self.zeta_range, 0.0, ZETA_MAX),
                                       ("wind_angle_range", self.wind_angle_range, -180.0, 180.0)):
            if value is None:
                continue
            if (len(value) != 2 or not all(math.isfinite(v) and low <= v <= high for v in value)
                    or value[0] > value[1]):
                raise ValueError(f"{name}={value!r} must be None or (low, high) with {low} <= low <= high <= {high}")
        if self.zeta_range is not None:
            plume.replace(zeta=float(self.zeta_range[1]))  # the wind scheme stays stable at the largest zeta
        if not all(math.isfinite(z) and 0.0 <= z <= ZETA_MAX for z in self.replay_zetas):
            raise ValueError(f"replay_zetas={list(self.replay_zetas)!r} must be turbulences in [0, {ZETA_MAX}]")
        if not (math.isfinite(self.downwind_start_probability) and 0.0 <= self.downwind_start_probability <= 1.0):
            raise ValueError(f"downwind_start_probability={self.downwind_start_probability!r} must be in [0, 1]")
        if not (math.isfinite(self.replay_zeta_probability) and 0.0 <= self.replay_zeta_probability <= 1.0):
            raise ValueError(f"replay_zeta_probability={self.replay_zeta_probability!r} must be in [0, 1]")
        if self.replay_zeta_probability > 0 and not self.replay_zetas:
            raise ValueError(f"replay_zeta_probability={self.replay_zeta_probability!r} needs replay_zetas")
        for zeta in self.replay_zetas:
            plume.replace(zeta=float(zeta))  # each must keep the wind scheme stable
        ratio = self.step_seconds / plume.filament_dt
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(
                f"step_seconds={self.step_seconds!r} must be a whole multiple of filament_dt={plume.filament_dt!r} s"
            )
        if self.start is not None:
            plume.check_inside("start", self.start)
        half_side = 0.5 * min(plume.x_range[1] - plume.x_range[0], plume.y_range[1] - plume.y_range[0])
        if self.start_margin >= half_side:
            raise ValueError(f"start_margin={self.start_margin!r} must be below half the area side ({half_side} m)")
        if self.source_margin >= half_side:
            raise ValueError(f"source_margin={self.source_margin!r} must be below half the area side ({half_side} m)")


class PlumeTask:
    """``n`` robots searching ``n`` independent plumes.

    Action: a turn ``a * max_turn`` with a in [-1, 1]; positive turns clockwise (the paper's convention).
    The robot turns, then moves ``speed * step_seconds`` metres while the plume advances ``step_seconds``,
    then senses at its new position.
    """

    def __init__(self, plume: PlumeConfig, task: TaskConfig, n: int = 1) -> None:
        task.validate(plume)
        self.plume_config = plume
        self.task = task
        self.n = n
        from sb3_plume.simulator.plume import PlumeSimulator  # numba: loaded with the first task, not on import

        self.sim = PlumeSimulator(plume, n_envs=n)
        self.x = np.zeros(n)
        self.y = np.zeros(n)
        self.heading = np.zeros(n)
        self.time = np.zeros(n)
        self.last_detection = np.full(n, np.nan)
        self.reading = np.zeros(n)
        self.concentration = np.zeros(n)
        self.detected = np.zeros(n, dtype=bool)
        self.wind = np.zeros((n, 2))
        self.measured_wind = np.zeros((n, 2))
        # Running average of the unit measured-wind vector (observe_wind_spread); NaN until the episode's first reading.
        self.wind_direction_mean = np.full((n, 2), np.nan)
        self.presearch_seconds = np.zeros(n)
        self.presearch_skipped = np.zeros(n, dtype=np.int64)
        self.diverged = np.zeros(n, dtype=bool)  # this episode's plume diverged (end_diverged_episodes)
        self.diverged_skipped = np.zeros(n, dtype=np.int64)
        # The configured turbulence of each robot (set_zeta changes it), which replay_zetas draws stand in for.
        self.stage_zeta = np.full(n, float(plume.zeta))
        self.trajectories: list[list[tuple[float, float]]] = [[] for _ in range(n)]
        self._rngs: list[np.random.Generator] = [np.random.default_rng() for _ in range(n)]
        self._zigzag = ZigzagNavigator(plume.x_range, plume.y_range)
        tc = task.sensor_time_constant
        self._filter_gain = 1.0 if tc is None else 1.0 - math.exp(-task.step_seconds / tc)
        self._wind_spread_gain = 1.0 - math.exp(-task.step_seconds / WIND_SPREAD_SECONDS)

    # ------------------------------------------------------------------ episode start
    def reset(self, i: int, rng: np.random.Generator, options: dict[str, Any] | None = None) -> None:
        """Start a new episode for robot ``i`` with randomness from ``rng`` (the env's ``np_random``).

        ``options`` may hold ``start`` (x, y) m, ``source`` (x, y) m and ``heading`` (rad). With
        ``skip_ended_presearch`` an episode that the pre-search already ended is replaced by the next draw from
        ``rng`` (counted in ``presearch_skipped``).
        """
        options = dict(options or {})
        unknown = set(options) - RESET_OPTION_KEYS
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)!r}; accepted: {sorted(RESET_OPTION_KEYS)!r}")
        self._rngs[i] = rng
        self.presearch_skipped[i] = 0
        self.diverged_skipped[i] = 0
        while True:
            self._start_episode(i, rng, options)
            if self.diverged[i]:
                self.diverged_skipped[i] += 1
                if self.diverged_skipped[i] >= MAX_SKIPPED_EPISODES:
                    raise PlumeInstabilityError(f"{MAX_SKIPPED_EPISODES} plumes in a row diverged (zeta="
                                                f"{self.sim.configs[i].zeta!r}); lower zeta or zeta_range")
                continue
            if not (self.task.skip_ended_presearch and self.presearch_ended(i)):
                return
            self.presearch_skipped[i] += 1
            if self.presearch_skipped[i] >= MAX_SKIPPED_EPISODES:
                raise ValueError(
                    f"{MAX_SKIPPED_EPISODES} episodes in a row ended in the zigzag pre-search (max_episode_seconds="
                    f"{self.task.max_episode_seconds!r} s): lengthen the episodes or turn skip_ended_presearch off")

    def set_zeta(self, ids: list[int], zeta: float) -> None:
        """Configure the turbulence of robots ``ids`` (a curriculum stage): at once in the running plumes, and as
        the zeta their later resets start from."""
        self.stage_zeta[ids] = float(zeta)
        self.sim.configure(list(ids), zeta=float(zeta))

    def presearch_outcome(self, i: int) -> bool | None:
        """How robot ``i``'s pre-search ended its episode: True at the source, False out of time, None when the
        agent has to act. The one rule for training resets, the evaluation and DAgger's rollouts."""
        if self._at_source(np.array([i]))[0]:
            return True
        return False if self.time[i] >= self.task.max_episode_seconds - 1e-9 else None

    def presearch_ended(self, i: int) -> bool:
        """Whether robot ``i``'s pre-search ended its episode (see :meth:`presearch_outcome`)."""
        return self.presearch_outcome(i) is not None

    def _start_episode(self, i: int, rng: np.random.Generator, options: dict[str, Any]) -> None:
        cfg, task = self.plume_config, self.task
        self._randomize_plume(i, rng)
        start = options.get("start", task.start)
        # The draw happens only with the option on, so other settings keep their random stream.
        downwind = (start is None and task.downwind_start_probability > 0
                    and rng.random() < task.downwind_start_probability)
        redraw_source = options.get("source") is None and task.random_source
        if options.get("source") is not None:
            self.sim.configure([i], source=tuple(options["source"]))
        elif redraw_source and not downwind:
            self.sim.configure([i], source=self._random_source(rng))
        if start is not None:
            cfg.check_inside("start", start)
            sx, sy = float(start[0]), float(start[1])
        elif downwind:
            source, (sx, sy) = self._downwind_start(rng, i, redraw_source)
            self.sim.configure([i], source=source)
        else:
            sx, sy = self._random_start(rng, self.sim.source[i])
        heading = options.get("heading")
        if heading is not None and not math.isfinite(float(heading)):
            raise ValueError(f"heading={heading!r} must be a finite angle in rad")
        self.heading[i] = float(heading) if heading is not None else rng.uniform(-math.pi, math.pi)
        # The robot's start before the plume's warm-up: if the plume diverges there, the trial still has a start.
        self.x[i], self.y[i] = sx, sy
        self.time[i] = 0.0
        self.trajectories[i] = [(sx, sy)]
        self.presearch_seconds[i] = 0.0
        self.diverged[i] = False
        try:
            self.sim.reset([rng], [i])
        except PlumeInstabilityError:
            if not self.task.end_diverged_episodes:
                raise
            self.diverged[i] = True  # reset() draws the next episode
            return
        self.last_detection[i] = np.nan
        self.wind_direction_mean[i] = np.nan
        self.reading[i] = 0.0
        self._sense(np.array([i]))
        if task.zigzag_presearch:
            self._presearch(i)

    def _randomize_plume(self, i: int, rng: np.random.Generator) -> None:
        """Draw robot ``i``'s zeta and mean-wind direction when the task randomizes them (no draw otherwise)."""
        task = self.task
        if task.zeta_range is not None:
            self.sim.configure([i], zeta=float(rng.uniform(*task.zeta_range)))
        elif task.replay_zeta_probability > 0:
            # The draws happen only with replay on, so other settings keep their random stream.
            replay = rng.random() < task.replay_zeta_probability
            zeta = float(rng.choice(task.replay_zetas)) if replay else float(self.stage_zeta[i])
            self.sim.configure([i], zeta=zeta)
        if task.wind_angle_range is not None:
            angle = math.radians(rng.uniform(*task.wind_angle_range))
            ux, uy = self.plume_config.mean_wind
            c, s = math.cos(angle), math.sin(angle)
            self.sim.configure([i], mean_wind=(c * ux - s * uy, s * ux + c * uy))

    def _random_source(self, rng: np.random.Generator) -> tuple[float, float]:
        (x0, x1), (y0, y1), m = self.plume_config.x_range, self.plume_config.y_range, self.task.source_margin
        x, y = rng.uniform([x0 + m, y0 + m], [x1 - m, y1 - m])
        return float(x), float(y)

    def _downwind_start(self, rng: np.random.Generator, i: int,
                        redraw_source: bool) -> tuple[tuple[float, float], tuple[float, float]]:
        """A source (robot ``i``'s, or a new random one with ``redraw_source``) and a random start downwind of it:
        within :data:`DOWNWIND_START_HALF_ANGLE` of the episode's mean wind and ``min_start_distance`` away."""
        (x0, x1), (y0, y1), m = self.plume_config.x_range, self.plume_config.y_range, self.task.start_margin
        wind = self.sim.mean_wind[i] / max(float(np.hypot(*self.sim.mean_wind[i])), 1e-12)
        cos_limit = math.cos(DOWNWIND_START_HALF_ANGLE)
        source = tuple(map(float, self.sim.source[i]))
        for _ in range(START_TRIES):
            if redraw_source:
                source = self._random_source(rng)
            p = rng.uniform([x0 + m, y0 + m], [x1 - m, y1 - m])
            offset = p - np.asarray(source)
            distance = float(np.hypot(*offset))
            if distance >= self.task.min_start_distance and offset @ wind >= cos_limit * distance:
                return source, (float(p[0]), float(p[1]))
        raise ValueError(
            f"no start downwind of the source {source} (within {math.degrees(DOWNWIND_START_HALF_ANGLE):g} deg of "
            f"the mean wind), at least min_start_distance={self.task.min_start_distance} m from it and "
            f"start_margin={m} m inside the walls: move the source upwind or set downwind_start_probability=0")

    def _random_start(self, rng: np.random.Generator, source: np.ndarray) -> tuple[float, float]:
        (x0, x1), (y0, y1), m = self.plume_config.x_range, self.plume_config.y_range, self.task.start_margin
        for _ in range(START_TRIES):
            p = rng.uniform([x0 + m, y0 + m], [x1 - m, y1 - m])
            if np.hypot(*(p - source)) >= self.task.min_start_distance:
                return float(p[0]), float(p[1])
        raise ValueError(
            f"no start position at least min_start_distance={self.task.min_start_distance} m from the source "
            f"{tuple(source)} and start_margin={m} m inside the walls"
        )

    def _presearch(self, i: int) -> None:
        """Zigzag until the first detection, the source, or the time limit (paper section V-B)."""
        ids = np.array([i])
        self._zigzag.reset(self.info(i))
        limit = self.task.max_episode_seconds
        while (not self.detected[i] and self.time[i] < limit - 1e-9 and not self._at_source(ids)[0]
               and not self.diverged[i]):
            info = self.info(i)
            target = self._zigzag.heading(info)
            self._move(ids, np.array([target]))
        self.presearch_seconds[i] = self.time[i]

    # ------------------------------------------------------------------ stepping
    def step(self, actions: np.ndarray, ids: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
        """Apply one action per robot of ``ids`` (default all); return reward, terminated, truncated.

        Rewards (eq. 4): +100 source found, -100 out of the area or out of time, else +1 on a detection.
        """
        ids = np.arange(self.n) if ids is None else ids
        a = np.asarray(actions, dtype=np.float64).reshape(ids.size)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"actions={a.tolist()!r} must be finite numbers in [-1, 1]")
        a = np.clip(a, -1.0, 1.0)
        k = self.task.distance_shaping
        distance_before = self._distance_to_source(ids) if k > 0 else None  # only the shaping needs it
        # Positive action = clockwise turn (the paper's convention).
        self._move(ids, self.heading[ids] - a * self.task.max_turn)
        distance_after = self._distance_to_source(ids)
        found = distance_after < self.task.success_radius
        outside = ~self._inside(ids)
        timeout = (self.time[ids] >= self.task.max_episode_seconds - 1e-9) & ~found & ~outside
        reward = np.where(self.detected[ids], self.task.detection_reward, 0.0)
        reward = np.where(found, REWARD_FOUND, reward)
        # A timeout is a failure only when it ends the episode; a truncation bootstraps, so it pays nothing extra.
        failure = outside | timeout if self.task.timeout_is_terminal else outside
        reward = np.where(failure, REWARD_FAILURE, reward)
        if self.task.timeout_is_terminal:
            terminated, truncated = found | outside | timeout, np.zeros(ids.size, dtype=bool)
        else:
            terminated, truncated = found | outside, timeout
        # A diverged plume ends the episode without a verdict (end_diverged_episodes): nothing the agent did.
        truncated = truncated | (self.diverged[ids] & ~terminated)
        if distance_before is not None:
            # Phi = -k d, and Phi = 0 after a terminal step (a truncated episode bootstraps from Phi(after)).
            potential_after = np.where(terminated, 0.0, -k * distance_after)
            reward = reward + self.task.shaping_gamma * potential_after + k * distance_before
        return reward, terminated, truncated, found

    def _move(self, ids: np.ndarray, new_heading: np.ndarray) -> None:
        task = self.task
        self.heading[ids] = wrap_angle(new_heading)
        step = task.speed * task.step_seconds
        self.x[ids] += step * np.cos(self.heading[ids])
        self.y[ids] += step * np.sin(self.heading[ids])
        try:
            self.sim.advance(task.step_seconds, ids)
        except PlumeInstabilityError:
            if not task.end_diverged_episodes:
                raise
            self.diverged[ids[self.sim.unstable(ids)]] = True
        self.time[ids] += task.step_seconds
        for i in ids:
            self.trajectories[i].append((float(self.x[i]), float(self.y[i])))
        # A diverged plume's wind and odour are meaningless (NaN or tens of m/s): such a robot keeps its last
        # readings, so the observation that ends its episode stays finite for the learner's bootstrap.
        self._sense(ids[~self.diverged[ids]])

    def _sense(self, ids: np.ndarray) -> None:
        task = self.task
        conc, wind = self.sim.sense(np.stack([self.x[ids], self.y[ids]], axis=1), ids)
        self.concentration[ids] = conc
        # First-order sensor (F02): c <- c + (1 - exp(-alpha dt)) (C - c), exact for C held over the step.
        self.reading[ids] += self._filter_gain * (conc - self.reading[ids])
        self.detected[ids] = self.reading[ids] > task.threshold
        self.last_detection[ids] = np.where(self.detected[ids], self.time[ids], self.last_detection[ids])
        self.wind[ids] = wind
        measured = wind
        if task.wind_noise_std > 0:
            measured = wind + np.stack([self._rngs[i].normal(0.0, task.wind_noise_std, 2) for i in ids])
        self.measured_wind[ids] = np.clip(measured, -task.wind_obs_max, task.wind_obs_max)
        if task.observe_wind_spread:
            self._average_wind_direction(ids)

    def _average_wind_direction(self, ids: np.ndarray) -> None:
        wind = self.measured_wind[ids]
        unit = wind / np.maximum(np.linalg.norm(wind, axis=1, keepdims=True), 1e-9)
        mean = self.wind_direction_mean[ids]
        self.wind_direction_mean[ids] = np.where(np.isnan(mean), unit, mean + self._wind_spread_gain * (unit - mean))

    def wind_spread(self, ids: np.ndarray) -> np.ndarray:
        """Circular standard deviation (rad, in [0, pi]) of robots ``ids``' recent wind directions
        (``observe_wind_spread``)."""
        length = np.linalg.norm(self.wind_direction_mean[ids], axis=1)
        length = np.clip(np.nan_to_num(length, nan=1.0), 1e-12, 1.0)
        return np.minimum(np.sqrt(-2.0 * np.log(length)), math.pi)

    def _distance_to_source(self, ids: np.ndarray) -> np.ndarray:
        """Distance (m) from each robot of ``ids`` to its source."""
        return np.hypot(self.x[ids] - self.sim.source[ids, 0], self.y[ids] - self.sim.source[ids, 1])

    def _at_source(self, ids: np.ndarray) -> np.ndarray:
        return self._distance_to_source(ids) < self.task.success_radius

    def _inside(self, ids: np.ndarray) -> np.ndarray:
        (x0, x1), (y0, y1) = self.plume_config.x_range, self.plume_config.y_range
        return (self.x[ids] >= x0) & (self.x[ids] <= x1) & (self.y[ids] >= y0) & (self.y[ids] <= y1)

    # ------------------------------------------------------------------ what the robot senses
    def wall_distance(self, ids: np.ndarray | int) -> np.ndarray:
        """Distance (m) of robots ``ids`` (an array, or one index for a scalar) to the nearest wall of the area
        (negative outside it)."""
        (x0, x1), (y0, y1) = self.plume_config.x_range, self.plume_config.y_range
        x, y = self.x[ids], self.y[ids]
        return np.minimum(np.minimum(x - x0, x1 - x), np.minimum(y - y0, y1 - y))

    def time_since_detection(self, ids: np.ndarray) -> np.ndarray:
        """delta (s): time since the last detection, +inf before the first one."""
        delta = self.time[ids] - self.last_detection[ids]
        return np.where(np.isnan(delta), np.inf, delta)

    def observation(self, ids: np.ndarray | None = None) -> np.ndarray:
        """o = (vx, vy, ux, uy, delta) of the paper's eq. 2, float32, one row per robot.

        (vx, vy) = v (cos psi, sin psi) in m/s; (ux, uy) the measured wind in m/s; delta mapped to [0, 1] by
        ``delta_max`` and ``delta_encoding``; with ``observe_position`` also the position scaled to [-1, 1]
        (dimensionless); with ``observe_wind_spread`` then the spread of the wind direction (rad, see
        :meth:`wind_spread`).
        """
        ids = np.arange(self.n) if ids is None else ids
        v, delta_max = self.task.speed, self.task.delta_max
        delta = np.minimum(self.time_since_detection(ids), delta_max)
        if self.task.delta_encoding == "log":
            delta = np.log1p(delta) / math.log1p(delta_max)
        else:
            delta = delta / delta_max
        columns = [v * np.cos(self.heading[ids]), v * np.sin(self.heading[ids]),
                   self.measured_wind[ids, 0], self.measured_wind[ids, 1], delta]
        if self.task.observe_position:
            (x0, x1), (y0, y1) = self.plume_config.x_range, self.plume_config.y_range
            # Clipped: a robot that has just left the area reads the wall it crossed.
            columns += [np.clip((self.x[ids] - 0.5 * (x0 + x1)) / (0.5 * (x1 - x0)), -1.0, 1.0),
                        np.clip((self.y[ids] - 0.5 * (y0 + y1)) / (0.5 * (y1 - y0)), -1.0, 1.0)]
        if self.task.observe_wind_spread:
            columns.append(self.wind_spread(ids))
        return np.stack(columns, axis=1).astype(np.float32)

    def privileged_state(self, i: int) -> np.ndarray:
        """Robot ``i``'s :data:`PRIVILEGED_STATE_NAMES`, float32: for a critic in simulation, never for a policy."""
        (x0, x1), (y0, y1) = self.plume_config.x_range, self.plume_config.y_range
        half_w, half_h = 0.5 * (x1 - x0), 0.5 * (y1 - y0)
        x, y = self.x[i], self.y[i]
        source = self.sim.source[i]
        wall = float(self.wall_distance(i)) / min(half_w, half_h)  # an index, not an array: once per step
        limit = self.task.max_episode_seconds
        return np.array([(source[0] - x) / half_w, (source[1] - y) / half_h,
                         np.clip((x - 0.5 * (x0 + x1)) / half_w, -1.0, 1.0),
                         np.clip((y - 0.5 * (y0 + y1)) / half_h, -1.0, 1.0),
                         np.clip((limit - self.time[i]) / limit, 0.0, 1.0),
                         self.sim.configs[i].zeta / ZETA_MAX, np.clip(wall, 0.0, 1.0)], dtype=np.float32)

    def info(self, i: int) -> dict[str, Any]:
        """What the baselines and the evaluation need; navigators must not read ``source`` nor
        ``privileged_state``."""
        return {
            "position": np.array([self.x[i], self.y[i]]),
            "heading": float(self.heading[i]),
            "wind": self.measured_wind[i].copy(),
            "concentration": float(self.reading[i]),
            "detected": bool(self.detected[i]),
            "time": float(self.time[i]),
            "time_since_detection": float(self.time_since_detection(np.array([i]))[0]),
            "presearch_seconds": float(self.presearch_seconds[i]),
            "presearch_skipped": int(self.presearch_skipped[i]),
            "plume_diverged": bool(self.diverged[i]),
            "diverged_skipped": int(self.diverged_skipped[i]),
            "source": self.sim.source[i].copy(),
            "distance_to_source": float(np.hypot(self.x[i] - self.sim.source[i, 0], self.y[i] - self.sim.source[i, 1])),
            "zeta": float(self.sim.configs[i].zeta),
            "privileged_state": self.privileged_state(i),
        }
