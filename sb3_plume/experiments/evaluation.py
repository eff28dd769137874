"""One evaluation protocol for every method: N seeded trials, in parallel, summarised as in Tables I-II.

Every method — hand-coded navigator or Stable-Baselines3 model — runs through :func:`run_trial` via the
:class:`~sb3_plume.experiments.policies.Policy` interface. Trial ``i`` of a run with seed ``K`` always uses
the same per-trial seed (a child of ``SeedSequence(K)``), so the numbers do not depend on how many worker
processes share the trials.

Search time is the env's ``info["time"]`` when the source is found: it counts from the robot's start and
includes the zigzag pre-search, as the paper's protocol does. Mean and std are over successful trials
only (std with ``ddof=0``).

A trial whose plume diverges (``PlumeInstabilityError``: the explicit wind scheme's rare failure near
zeta = 7, see docs/simulator.md) ends as outcome ``"diverged"`` and counts as a failure; the result says how
many there were. One such trial no longer ends a whole evaluation.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from sb3_plume.experiments.policies import Policy, PolicySpec

#: The paper's Table protocol (section V-B): start, source, mean wind, time limit, trials.
TABLE_START = (80.0, -40.0)
TABLE_SOURCE = (20.0, 0.0)
TABLE_MEAN_WIND = (1.0, 0.0)
TABLE_SECONDS = 400.0
TABLE_EPISODES = 100
#: Random sources keep this distance from the walls (m).
SOURCE_MARGIN = 5.0


@dataclass(frozen=True)
class WindCondition:
    """The wind a protocol's trials run in: the mean wind U0 (m/s) and, optionally, one turn of it during each trial.

    :param mean_wind: U0 (m/s) at the start of each trial
    :param wind_turn: None (a steady mean wind), or (seconds, degrees): U0 turns by ``degrees`` (counter-clockwise,
        keeping its speed) when the robot's clock reaches ``seconds``, the env's ``episodes.wind_turn``
    """

    mean_wind: tuple[float, float] = TABLE_MEAN_WIND
    wind_turn: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "mean_wind", tuple(float(v) for v in self.mean_wind))
        if self.wind_turn is not None:
            object.__setattr__(self, "wind_turn", tuple(float(v) for v in self.wind_turn))

    @classmethod
    def of(cls, config: EvaluationConfig) -> WindCondition:
        """The wind of ``config``: its mean wind and the turn its ``env_kwargs["episodes"]`` asks for."""
        episodes = config.env_kwargs.get("episodes")
        turn = episodes.get("wind_turn") if isinstance(episodes, dict) else getattr(episodes, "wind_turn", None)
        return cls(tuple(config.mean_wind), None if turn is None else tuple(turn))

    @property
    def is_table(self) -> bool:
        """Whether this is the wind of the paper's Table protocol: a steady U0 = (1, 0) m/s."""
        return self.mean_wind == TABLE_MEAN_WIND and self.wind_turn is None

    def check_mean_wind(self, calm: bool = True, zetas: tuple[float, ...] = ()) -> None:
        """``ValueError`` naming the mean wind unless each component is finite and in the simulator's range, and its
        wind scheme stays stable in it at each of ``zetas``; with ``calm`` False a zero mean wind (no downwind
        direction) is refused too."""
        from sb3_plume.simulator import PlumeConfig

        if len(self.mean_wind) != 2:
            raise ValueError(f"mean_wind={self.mean_wind!r} must be two numbers (UX, UY) in m/s")
        PlumeConfig(mean_wind=self.mean_wind)  # each component finite and in [-20, 20] m/s
        if not calm and math.hypot(*self.mean_wind) == 0.0:
            raise ValueError(f"mean_wind={self.mean_wind!r} has no direction: its speed must be above 0 m/s "
                             "(each component in [-20, 20] m/s)")
        for zeta in zetas:
            try:
                PlumeConfig(zeta=float(zeta), mean_wind=self.mean_wind)
            except ValueError as exc:
                try:
                    PlumeConfig(zeta=float(zeta))
                except ValueError:
                    continue  # the turbulence itself is out of range: its own check says so
                raise ValueError(f"mean_wind={self.mean_wind!r} is too strong for the simulator's wind scheme at "
                                 f"zeta={zeta:g} ({exc})") from exc

    def check_wind_turn(self) -> None:
        """``ValueError`` naming the turn and its accepted range (the env's rule) unless it is None or valid."""
        if self.wind_turn is None:
            return
        from sb3_plume.envs.config import EpisodeDistribution
        from sb3_plume.simulator import PlumeConfig

        EpisodeDistribution(wind_turn=self.wind_turn).validate(PlumeConfig())

    def settings(self) -> dict[str, Any]:
        """The :class:`EvaluationConfig` keywords of this wind: ``mean_wind``, and ``env_kwargs`` with the turn."""
        settings: dict[str, Any] = {"mean_wind": self.mean_wind}
        if self.wind_turn is not None:
            settings["env_kwargs"] = {"episodes": {"wind_turn": self.wind_turn}}
        return settings

    def describe(self) -> str:
        """In words: ``mean wind (0.7071, -0.7071) m/s, turned by +90 deg at 60 s`` or ``mean wind (1, 0) m/s,
        steady``."""
        text = f"mean wind ({self.mean_wind[0]:g}, {self.mean_wind[1]:g}) m/s"
        if self.wind_turn is None:
            return text + ", steady"
        return text + f", turned by {self.wind_turn[1]:+g} deg at {self.wind_turn[0]:g} s"

    def to_dict(self) -> dict[str, Any]:
        turn = None if self.wind_turn is None else list(self.wind_turn)
        return {"mean_wind": list(self.mean_wind), "wind_turn": turn}


#: The wind of the paper's Table protocol: a steady U0 = (1, 0) m/s.
TABLE_WIND = WindCondition()


@dataclass(frozen=True)
class EvaluationConfig:
    """Settings of one evaluation run. Lengths in m, times in s.

    :param episodes: number of trials N
    :param zeta: turbulence of the plume
    :param mean_wind: U0 (m/s)
    :param start: fixed start (x, y) m, or None for a random start per trial (the env's rule)
    :param source: fixed source (x, y) m, or None for a random source per trial
    :param downwind_start: draw each trial's start downwind of its source, within 45 deg of the mean wind (the
        env's ``downwind_start_probability`` 1; the Table start's kind of place without the Table's own start);
        with ``source`` None the env draws the source with it. Needs ``start`` None
    :param max_seconds: time limit T per trial (s); 400 in the paper's tests
    :param seed: seed of the run; trial seeds are derived from it
    :param first_trial: run trials ``first_trial`` to ``first_trial + episodes - 1`` of that seed's sequence (0: from
        the first), so that a longer run can be completed later with the same trials as if run at once
    :param workers: worker processes; None = one per CPU core (at most N)
    :param progress: show a tqdm progress bar on stderr
    :param keep_trajectories: store each trial's path (m) in its record
    :param env_kwargs: further :class:`~sb3_plume.envs.PlumeTrackingEnv` keyword arguments
    """

    episodes: int = TABLE_EPISODES
    zeta: float = 2.0
    mean_wind: tuple[float, float] = TABLE_MEAN_WIND
    start: tuple[float, float] | None = TABLE_START
    source: tuple[float, float] | None = TABLE_SOURCE
    downwind_start: bool = False
    max_seconds: float = TABLE_SECONDS
    seed: int = 0
    first_trial: int = 0
    workers: int | None = None
    progress: bool = True
    keep_trajectories: bool = True
    env_kwargs: dict[str, Any] = field(default_factory=dict)

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad setting."""
        from sb3_plume.simulator import PlumeConfig

        if int(self.episodes) != self.episodes or self.episodes < 1:
            raise ValueError(f"episodes={self.episodes!r} must be a positive whole number")
        if int(self.first_trial) != self.first_trial or self.first_trial < 0:
            raise ValueError(f"first_trial={self.first_trial!r} must be a whole number >= 0")
        if not (math.isfinite(self.zeta) and self.zeta >= 0):
            raise ValueError(f"zeta={self.zeta!r} must be a number >= 0")
        if not (math.isfinite(self.max_seconds) and self.max_seconds > 0):
            raise ValueError(f"max_seconds={self.max_seconds!r} must be a positive number of seconds")
        if self.downwind_start and self.start is not None:
            raise ValueError(f"downwind_start=True draws the start: it needs start=None, not {self.start!r}")
        if self.workers is not None and self.workers < 1:
            raise ValueError(f"workers={self.workers!r} must be at least 1")
        # PlumeConfig checks zeta's upper bound, the mean wind and the source against the area.
        plume = PlumeConfig(zeta=float(self.zeta), mean_wind=tuple(self.mean_wind),
                            **({} if self.source is None else {"source": tuple(self.source)}))
        if self.start is not None:
            plume.check_inside("start", self.start)

    def n_workers(self) -> int:
        return max(1, min(self.workers or os.cpu_count() or 1, self.episodes))


@dataclass
class TrialRecord:
    """Outcome of one trial.

    :param index: trial number in the run
    :param seed: the env seed of this trial
    :param success: the source was found within the time limit
    :param outcome: ``"found"``, ``"timeout"``, ``"left_area"`` or ``"diverged"`` (the simulated plume
        diverged; a failure that is the simulator's, not the method's)
    :param search_time: ``info["time"]`` at success (s), pre-search included; None on failure
    :param end_time: time at the end of the trial (s)
    :param presearch_seconds: time spent in the env's zigzag pre-search (s); 0 for navigators
    :param first_detection_time: time of the first detection (s), None if none
    :param start: start position (m)
    :param source: source position (m)
    :param trajectory: robot positions (m), one per second, start included
    """

    index: int
    seed: int
    success: bool
    outcome: str
    search_time: float | None
    end_time: float
    presearch_seconds: float
    first_detection_time: float | None
    start: tuple[float, float]
    source: tuple[float, float]
    trajectory: list[tuple[float, float]] | None = None


@dataclass
class EvaluationResult:
    """Summary of a run, in the form of the paper's Tables I-II, with every trial's record."""

    method: str
    zeta: float
    seed: int
    episodes: int
    successes: int
    success_rate: float
    mean_search_time: float | None
    std_search_time: float | None
    seeds: list[int]
    start: tuple[float, float] | None
    source: tuple[float, float] | None
    mean_wind: tuple[float, float]
    max_seconds: float
    workers: int
    wall_seconds: float
    trials: list[TrialRecord]
    #: trials whose plume diverged (outcome ``"diverged"``, counted as failures)
    diverged: int = 0
    #: the turn of the mean wind in each trial, (seconds, degrees) (:class:`WindCondition`); None: a steady wind
    wind_turn: tuple[float, float] | None = None

    @property
    def condition(self) -> WindCondition:
        """The wind the trials ran in."""
        return WindCondition(self.mean_wind, self.wind_turn)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def summary(self) -> str:
        """One line like a table cell: ``moth zeta=5: 59/100 success, 287.4 +- 112.2 s``."""
        times = "n/a"
        if self.mean_search_time is not None:
            times = f"{self.mean_search_time:.1f} +- {self.std_search_time:.1f} s"
        diverged = f", {self.diverged} diverged" if self.diverged else ""
        return (f"{self.method} zeta={self.zeta:g}: {self.successes}/{self.episodes} success, {times}{diverged} "
                f"(seed {self.seed}, {self.wall_seconds:.1f} s wall on {self.workers} workers)")


def trial_seeds(seed: int, episodes: int, first: int = 0) -> list[int]:
    """Per-trial env seeds of trials ``first`` to ``first + episodes - 1``: trial i's seed depends only on (seed, i),
    never on the number of trials (the i-th child of ``SeedSequence(seed)``)."""
    return [int(np.random.SeedSequence(int(seed), spawn_key=(i,)).generate_state(1)[0])
            for i in range(int(first), int(first) + int(episodes))]


def make_env(config: EvaluationConfig, policy: Policy):
    """The env one worker reuses for all its trials: the plume env in the policy's wrapper stack.

    The policy decides the pre-search, the wrappers it reads through (``Policy.env_wrapper``, e.g. the position of
    ``ObservePosition``) and the env keywords it needs (``Policy.env_kwargs``); everything else comes from the
    protocol.
    """
    from sb3_plume.envs import PlumeTrackingEnv
    from sb3_plume.envs.config import merge_env_kwargs
    from sb3_plume.envs.wrappers import apply_wrappers

    kwargs = merge_env_kwargs(config.env_kwargs, getattr(policy, "env_kwargs", {}))
    if config.downwind_start:
        kwargs = merge_env_kwargs(kwargs, {"episodes": {"downwind_start_probability": 1.0,
                                                        "random_source": config.source is None}})
    env = PlumeTrackingEnv(zeta=config.zeta, mean_wind=config.mean_wind, max_episode_seconds=config.max_seconds,
                           zigzag_presearch=policy.zigzag_presearch, **kwargs)
    env = apply_wrappers(env, getattr(policy, "env_wrapper", []))
    expected = getattr(policy, "observation_shape", None)
    if expected is not None and tuple(env.observation_space.shape) != expected:
        raise ValueError(f"the model reads observations of shape {expected}, but its recorded wrapper stack "
                         f"{getattr(policy, 'env_wrapper', [])} gives {tuple(env.observation_space.shape)}: record its "
                         "env_wrapper (e.g. sb3_plume.envs.wrappers.ObservePosition) in its manifest")
    return env


def trial_positions(config: EvaluationConfig, seed: int
                    ) -> tuple[tuple[float, float] | None, tuple[float, float] | None]:
    """Start and source of a trial (None: the env draws it); random sources come from the trial seed, or with a
    downwind start from the env, which draws them together."""
    if config.source is not None:
        return config.start, (float(config.source[0]), float(config.source[1]))
    if config.downwind_start:
        return None, None
    from sb3_plume.simulator import PlumeConfig

    (x0, x1), (y0, y1) = PlumeConfig().x_range, PlumeConfig().y_range
    rng = np.random.default_rng([int(seed), 1])
    m = SOURCE_MARGIN
    x, y = rng.uniform([x0 + m, y0 + m], [x1 - m, y1 - m])
    return config.start, (float(x), float(y))


def presearch_outcome(env, info: dict[str, Any]) -> bool | None:
    """Whether the env's zigzag pre-search already ended the trial at reset: True at the source, False out of time,
    None when the agent has to act (also for envs that are not a plume env). The one rule for the evaluation and
    for DAgger's rollouts."""
    if "distance_to_source" not in info:
        return None
    return env.unwrapped.task.presearch_outcome(0)


def run_trial(env, policy: Policy, config: EvaluationConfig, index: int, seed: int) -> TrialRecord:
    """Run one trial of ``policy`` on ``env`` to its end (outcome ``"diverged"`` if its plume diverges)."""
    from sb3_plume.simulator import PlumeInstabilityError

    start, source = trial_positions(config, seed)
    options: dict[str, Any] = {}
    if source is not None:
        options["source"] = source
    if start is not None:
        options["start"] = start
    first_detection: float | None = None
    in_reset = True
    try:
        obs, info = env.reset(seed=seed, options=options)
        in_reset = False
        first_detection = info["time"] if info["detected"] else None
        presearch = presearch_outcome(env, info)
        done, success = presearch is not None, bool(presearch)
        policy.reset(obs, info)
        while not done:
            obs, _, terminated, truncated, info = env.step(policy.act(obs, info))
            if first_detection is None and info["detected"]:
                first_detection = info["time"]
            success = bool(info["is_success"])
            done = terminated or truncated
    except PlumeInstabilityError:
        return _diverged_record(env, config, index, seed, first_detection, in_reset)
    if success:
        outcome = "found"
    elif info["time"] >= config.max_seconds - 1e-9:
        outcome = "timeout"
    else:
        outcome = "left_area"
    return TrialRecord(
        index=index, seed=seed, success=success, outcome=outcome,
        search_time=float(info["time"]) if success else None, end_time=float(info["time"]),
        presearch_seconds=float(info["presearch_seconds"]), first_detection_time=first_detection,
        start=_start_of(env), source=_source_of(env), trajectory=_path_of(env, config),
    )


def _diverged_record(env, config: EvaluationConfig, index: int, seed: int, first_detection: float | None,
                     in_reset: bool) -> TrialRecord:
    """The record of a trial whose plume diverged, at reset or while the robot searched."""
    task = env.unwrapped.task
    # Inside reset the robot's clock only runs during the zigzag pre-search, which records its length at its end.
    presearch = float(task.time[0]) if in_reset else float(task.presearch_seconds[0])
    return TrialRecord(
        index=index, seed=seed, success=False, outcome="diverged", search_time=None,
        end_time=float(task.time[0]), presearch_seconds=presearch,
        first_detection_time=first_detection, start=_start_of(env), source=_source_of(env),
        trajectory=_path_of(env, config),
    )


def _start_of(env) -> tuple[float, float]:
    """Where robot 0 started (m): the first point of its trajectory."""
    x, y = env.unwrapped.task.trajectories[0][0]
    return float(x), float(y)


def _source_of(env) -> tuple[float, float]:
    """Robot 0's source (m) this trial: the protocol's, or the one the env drew."""
    x, y = env.unwrapped.task.sim.source[0]
    return float(x), float(y)


def _path_of(env, config: EvaluationConfig) -> list[tuple[float, float]] | None:
    """Robot 0's positions (m), one per second, when the protocol keeps trajectories."""
    if not config.keep_trajectories:
        return None
    return [(round(x, 3), round(y, 3)) for x, y in env.unwrapped.task.trajectories[0]]


# ---------------------------------------------------------------------- worker processes
_WORKER: dict[str, Any] = {}


def _init_worker(spec: PolicySpec, config: EvaluationConfig) -> None:
    # A failing initializer makes Pool respawn workers forever: keep the error and raise it in a task.
    try:
        policy = spec.build()
        _WORKER.update(policy=policy, env=make_env(config, policy), config=config)
    except Exception as exc:  # noqa: BLE001 - re-raised in the parent by _run_in_worker
        _WORKER["error"] = exc


def _run_in_worker(job: tuple[int, int]) -> TrialRecord:
    if "error" in _WORKER:
        raise _WORKER["error"]
    index, seed = job
    return run_trial(_WORKER["env"], _WORKER["policy"], _WORKER["config"], index, seed)


def evaluate(spec: PolicySpec | Policy, config: EvaluationConfig, method: str | None = None) -> EvaluationResult:
    """Run ``config.episodes`` trials of a method and summarise them.

    :param spec: a :class:`PolicySpec` (any number of workers) or an already built :class:`Policy`
        (runs in this process)
    :param config: the protocol
    :param method: name recorded in the result; defaults to ``spec.method``
    """
    from tqdm.auto import tqdm

    config.validate()
    if isinstance(spec, PolicySpec):
        spec.validate()
    seeds = trial_seeds(config.seed, config.episodes, config.first_trial)
    jobs = list(enumerate(seeds))
    workers = config.n_workers() if isinstance(spec, PolicySpec) else 1
    name = method or getattr(spec, "method", type(spec).__name__)
    started = time.perf_counter()
    bar = tqdm(total=len(jobs), desc=f"{name} zeta={config.zeta:g}", disable=not config.progress, unit="trial")
    records: list[TrialRecord] = []
    if workers == 1:
        policy = spec.build() if isinstance(spec, PolicySpec) else spec
        env = make_env(config, policy)
        for index, seed in jobs:
            records.append(run_trial(env, policy, config, index, seed))
            bar.update()
    else:
        # spawn: safe with torch and numba threads in the parent; workers import the package once each.
        with mp.get_context("spawn").Pool(workers, initializer=_init_worker, initargs=(spec, config)) as pool:
            for record in pool.imap_unordered(_run_in_worker, jobs):
                records.append(record)
                bar.update()
    bar.close()
    records.sort(key=lambda r: r.index)
    return summarise(name, config, records, workers, time.perf_counter() - started)


def summarise(method: str, config: EvaluationConfig, records: list[TrialRecord], workers: int,
              wall_seconds: float) -> EvaluationResult:
    """Success rate and search-time statistics over the successful trials."""
    times = np.array([r.search_time for r in records if r.success], dtype=float)
    return EvaluationResult(
        method=method, zeta=float(config.zeta), seed=int(config.seed), episodes=len(records),
        successes=int(times.size), success_rate=times.size / len(records),
        mean_search_time=float(times.mean()) if times.size else None,
        std_search_time=float(times.std()) if times.size else None,
        seeds=[r.seed for r in records], start=config.start, source=config.source,
        mean_wind=tuple(config.mean_wind), max_seconds=float(config.max_seconds), workers=workers,
        wall_seconds=round(wall_seconds, 3), trials=records,
        diverged=sum(r.outcome == "diverged" for r in records), wind_turn=WindCondition.of(config).wind_turn,
    )
