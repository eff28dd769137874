"""The plume-tracking task for a batch of robots: motion, sensing, reward and episode end.

:class:`PlumeTask` holds ``n`` robots, each in its own plume of one :class:`PlumeSimulator`, with the
episode logic of the paper (section III-B, eq. 2-4) written once over arrays. The Gymnasium env uses it
with ``n = 1``; the batched vector env with ``n > 1``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sb3_plume.envs.config import DOWNWIND_START_HALF_ANGLE, REWARD_FAILURE, REWARD_FOUND, TaskConfig
from sb3_plume.navigators.base import wrap_angle
from sb3_plume.navigators.zigzag import ZigzagNavigator
from sb3_plume.simulator import PlumeConfig, PlumeInstabilityError

RESET_OPTION_KEYS = frozenset({"start", "source", "heading"})
#: A reset that skips this many ended pre-searches in a row gives up (the episodes are too short to act in).
MAX_SKIPPED_EPISODES = 1000
#: Tries at drawing a random start (and, for a downwind start with a random source, its source) before giving up.
START_TRIES = 1000


def turned(wind, degrees: float) -> tuple[float, float]:
    """``wind`` (m/s) turned counter-clockwise by ``degrees``."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return c * wind[0] - s * wind[1], s * wind[0] + c * wind[1]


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
        self.presearch_seconds = np.zeros(n)
        self.presearch_skipped = np.zeros(n, dtype=np.int64)
        self.diverged = np.zeros(n, dtype=bool)  # this episode's plume diverged (end_diverged_episodes)
        self.diverged_skipped = np.zeros(n, dtype=np.int64)
        # The configured turbulence of each robot (set_zeta changes it), which replay_zetas draws stand in for.
        self.stage_zeta = np.full(n, float(plume.zeta))
        self.trajectories: list[list[tuple[float, float]]] = [[] for _ in range(n)]
        self._rngs: list[np.random.Generator] = [np.random.default_rng() for _ in range(n)]
        self._zigzag = ZigzagNavigator(plume.x_range, plume.y_range)
        tc = task.sensor.sensor_time_constant
        self._filter_gain = 1.0 if tc is None else 1.0 - math.exp(-task.robot.step_seconds / tc)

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
                                                f"{self.sim.configs[i].zeta!r}); lower zeta or episodes.zeta_range")
                continue
            if not (self.task.episodes.skip_ended_presearch and self.presearch_ended(i)):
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
        start = options.get("start", task.episodes.start)
        # The draw happens only with the option on, so other settings keep their random stream.
        downwind = (start is None and task.episodes.downwind_start_probability > 0
                    and rng.random() < task.episodes.downwind_start_probability)
        redraw_source = options.get("source") is None and task.episodes.random_source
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
            if not self.task.episodes.end_diverged_episodes:
                raise
            self.diverged[i] = True  # reset() draws the next episode
            return
        self.last_detection[i] = np.nan
        self.reading[i] = 0.0
        self._sense(np.array([i]))
        if task.zigzag_presearch:
            self._presearch(i)

    def _randomize_plume(self, i: int, rng: np.random.Generator) -> None:
        """Draw robot ``i``'s zeta and mean-wind direction when the task randomizes them (no draw otherwise)."""
        task = self.task
        if task.episodes.zeta_range is not None:
            self.sim.configure([i], zeta=float(rng.uniform(*task.episodes.zeta_range)))
        elif task.episodes.replay_zeta_probability > 0:
            # The draws happen only with replay on, so other settings keep their random stream.
            replay = rng.random() < task.episodes.replay_zeta_probability
            zeta = float(rng.choice(task.episodes.replay_zetas)) if replay else float(self.stage_zeta[i])
            self.sim.configure([i], zeta=zeta)
        if task.episodes.wind_angle_range is not None:
            angle = rng.uniform(*task.episodes.wind_angle_range)
            self.sim.configure([i], mean_wind=turned(self.plume_config.mean_wind, angle))
        elif task.episodes.wind_turn is not None:
            self.sim.configure([i], mean_wind=self.plume_config.mean_wind)  # the last episode's wind had turned

    def _random_source(self, rng: np.random.Generator) -> tuple[float, float]:
        (x0, x1), (y0, y1), m = self.plume_config.x_range, self.plume_config.y_range, self.task.episodes.source_margin
        x, y = rng.uniform([x0 + m, y0 + m], [x1 - m, y1 - m])
        return float(x), float(y)

    def _downwind_start(self, rng: np.random.Generator, i: int,
                        redraw_source: bool) -> tuple[tuple[float, float], tuple[float, float]]:
        """A source (robot ``i``'s, or a new random one with ``redraw_source``) and a random start downwind of it:
        within :data:`DOWNWIND_START_HALF_ANGLE` of the episode's mean wind and ``min_start_distance`` away."""
        (x0, x1), (y0, y1), m = self.plume_config.x_range, self.plume_config.y_range, self.task.episodes.start_margin
        wind = self.sim.mean_wind[i] / max(float(np.hypot(*self.sim.mean_wind[i])), 1e-12)
        cos_limit = math.cos(DOWNWIND_START_HALF_ANGLE)
        source = tuple(map(float, self.sim.source[i]))
        for _ in range(START_TRIES):
            if redraw_source:
                source = self._random_source(rng)
            p = rng.uniform([x0 + m, y0 + m], [x1 - m, y1 - m])
            offset = p - np.asarray(source)
            distance = float(np.hypot(*offset))
            if distance >= self.task.episodes.min_start_distance and offset @ wind >= cos_limit * distance:
                return source, (float(p[0]), float(p[1]))
        raise ValueError(
            f"no start downwind of the source {source} (within {math.degrees(DOWNWIND_START_HALF_ANGLE):g} deg of "
            f"the mean wind), at least min_start_distance={self.task.episodes.min_start_distance} m from it and "
            f"start_margin={m} m inside the walls: move the source upwind or set downwind_start_probability=0")

    def _random_start(self, rng: np.random.Generator, source: np.ndarray) -> tuple[float, float]:
        (x0, x1), (y0, y1), m = self.plume_config.x_range, self.plume_config.y_range, self.task.episodes.start_margin
        for _ in range(START_TRIES):
            p = rng.uniform([x0 + m, y0 + m], [x1 - m, y1 - m])
            if np.hypot(*(p - source)) >= self.task.episodes.min_start_distance:
                return float(p[0]), float(p[1])
        raise ValueError(
            f"no start position at least min_start_distance={self.task.episodes.min_start_distance} m from the source "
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
        # Positive action = clockwise turn (the paper's convention).
        self._move(ids, self.heading[ids] - a * self.task.robot.max_turn)
        distance_after = self._distance_to_source(ids)
        found = distance_after < self.task.robot.success_radius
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
        return reward, terminated, truncated, found

    def _move(self, ids: np.ndarray, new_heading: np.ndarray) -> None:
        task = self.task
        self.heading[ids] = wrap_angle(new_heading)
        step = task.robot.speed * task.robot.step_seconds
        self.x[ids] += step * np.cos(self.heading[ids])
        self.y[ids] += step * np.sin(self.heading[ids])
        try:
            self.sim.advance(task.robot.step_seconds, ids)
        except PlumeInstabilityError:
            if not task.episodes.end_diverged_episodes:
                raise
            self.diverged[ids[self.sim.unstable(ids)]] = True
        self.time[ids] += task.robot.step_seconds
        if task.episodes.wind_turn is not None:
            self._turn_wind(ids)
        for i in ids:
            self.trajectories[i].append((float(self.x[i]), float(self.y[i])))
        # A diverged plume's wind and odour are meaningless (NaN or tens of m/s): such a robot keeps its last
        # readings, so the observation that ends its episode stays finite for the learner's bootstrap.
        self._sense(ids[~self.diverged[ids]])

    def _turn_wind(self, ids: np.ndarray) -> None:
        """Turn the mean wind of the robots of ``ids`` whose clock has just reached the turn (``wind_turn``)."""
        seconds, degrees = self.task.episodes.wind_turn
        step = self.task.robot.step_seconds
        for i in ids[(self.time[ids] >= seconds - 1e-9) & (self.time[ids] - step < seconds - 1e-9)]:
            self.sim.configure([i], mean_wind=turned(self.sim.mean_wind[i], degrees))

    def _sense(self, ids: np.ndarray) -> None:
        task = self.task
        conc, wind = self.sim.sense(np.stack([self.x[ids], self.y[ids]], axis=1), ids)
        self.concentration[ids] = conc
        # First-order sensor (F02): c <- c + (1 - exp(-alpha dt)) (C - c), exact for C held over the step.
        self.reading[ids] += self._filter_gain * (conc - self.reading[ids])
        self.detected[ids] = self.reading[ids] > task.sensor.threshold
        self.last_detection[ids] = np.where(self.detected[ids], self.time[ids], self.last_detection[ids])
        self.wind[ids] = wind
        measured = wind
        if task.sensor.wind_noise_std > 0:
            measured = wind + np.stack([self._rngs[i].normal(0.0, task.sensor.wind_noise_std, 2) for i in ids])
        self.measured_wind[ids] = np.clip(measured, -task.sensor.wind_obs_max, task.sensor.wind_obs_max)

    def _distance_to_source(self, ids: np.ndarray) -> np.ndarray:
        """Distance (m) from each robot of ``ids`` to its source."""
        return np.hypot(self.x[ids] - self.sim.source[ids, 0], self.y[ids] - self.sim.source[ids, 1])

    def _at_source(self, ids: np.ndarray) -> np.ndarray:
        return self._distance_to_source(ids) < self.task.robot.success_radius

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

        (vx, vy) = v (cos psi, sin psi) in m/s; (ux, uy) the measured wind in m/s; delta = min(delta, delta_max) /
        delta_max (dimensionless, 1 before the first detection).
        """
        ids = np.arange(self.n) if ids is None else ids
        v, delta_max = self.task.robot.speed, self.task.sensor.delta_max
        delta = np.minimum(self.time_since_detection(ids), delta_max) / delta_max
        columns = [v * np.cos(self.heading[ids]), v * np.sin(self.heading[ids]),
                   self.measured_wind[ids, 0], self.measured_wind[ids, 1], delta]
        return np.stack(columns, axis=1).astype(np.float32)

    def info(self, i: int) -> dict[str, Any]:
        """What the navigators, the wrappers and the evaluation need; navigators must not read ``source`` nor
        ``distance_to_source``."""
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
            "wall_distance": float(self.wall_distance(i)),
        }
