"""Many seeds, many machines: the curriculum of ``sb3_plume train`` as Ray Tune trials.

A sweep is one ``Tuner`` whose trials each train one run folder with :func:`curriculum.train_stage`, the
code of ``sb3_plume train``: the (algorithm, seed) grid writes ``output/<algo>_seed<S>/`` (the layout of
``sb3_plume train``), and ``optimize=True`` lets Optuna (Tune's ``OptunaSearch``) choose hyperparameters
from a search space (:mod:`sb3_plume.experiments.search_space`) for ``output/<algo>_<trial id>/``. Layout
of ``output``::

    sweep.json              the settings, read again by resume=True
    tune/                   Tune's experiment state, trial results and checkpoints (RunConfig.storage_path)
    optuna.log              the Optuna study, a journal file (optimize=True; ``storage``)
    rtd3_seed0/stage1/...   run folders, as ``sb3_plume train --output`` writes them

Each trial reports once per stage (``tune.report`` with a small checkpoint naming the stage). A trial that
fails is restarted by Tune (``max_failures``) from its last checkpoint, so its finished stages are not
trained again, and the interrupted stage continues from its own last episode checkpoint (the stages run
with ``resume=True``). ``resume=True`` restores a killed sweep (``Tuner.restore``): finished trials stay
finished, the others continue. On a cluster, ``output`` must be a folder every node sees (shared storage:
Ray >= 2.7 no longer syncs trial folders between nodes), and sb3_plume must be installed on every node.

Ray and Optuna are the optional extra ``sweep``; this module imports them only inside functions.
"""

from __future__ import annotations

import functools
import json
import sys
import tempfile
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

from sb3_plume.experiments.settings import ALGORITHMS, STAGE_ZETAS, TrainSettings, load_hyperparams

_TRAIN = TrainSettings()
#: Optuna samplers by name (``--sampler``).
SAMPLERS = ("tpe", "random")
#: Tune schedulers that stop unpromising trials early, by Optuna's name for them (``--pruner``).
PRUNERS = ("median", "none")
#: What the trials report and Optuna maximises: the stage's final Table evaluation (success rate), or the
#: training success rate of its last 100 episodes when the sweep evaluates nothing (eval_episodes=0).
SCORE = "score"
EXTRA_MISSING = 'Ray Tune and Optuna are not installed; install them with: pip install "sb3_plume[sweep]"'

#: One curriculum stage: (settings, stage, hyperparams) -> its summary, as ``curriculum.train_stage``.
StageRunner = Callable[[TrainSettings, int, dict[str, Any]], dict[str, Any]]


@dataclass
class SweepSettings:
    """Settings of one ``sb3_plume sweep`` (training settings as in ``sb3_plume train``)."""

    algos: tuple[str, ...] = ("rtd3",)
    """algorithms of the grid (one with optimize=True)"""
    seeds: tuple[int, ...] = (0,)
    """training seeds of the grid (one with optimize=True: every sampled configuration trains it)"""
    output: Path = Path("runs/sweep")
    """sweep folder: run folders, Tune's state, the Optuna journal"""
    stage: str = _TRAIN.stage
    """"all" stages of the curriculum, or "1" (later stages start from an earlier stage's model)"""
    config: Path | None = None
    """config of the one algorithm, or a folder holding <algo>.yml per algorithm; None = zoo_configs/<algo>.yml"""
    episodes: int | tuple[int, ...] | None = _TRAIN.episodes
    """training episodes per stage, or one number per stage 1-4; None: each config's curriculum.episodes, else
    the paper's 10K"""
    warmup_fraction: float = _TRAIN.warmup_fraction
    """share of each stage's episodes with uniformly random actions"""
    checkpoint_every: int = _TRAIN.checkpoint_every
    """episodes between the run's own checkpoints (what a restarted trial continues from; 0 = none)"""
    eval_every: int = _TRAIN.eval_every
    """episodes between periodic evaluations (0 = none)"""
    eval_episodes: int = _TRAIN.eval_episodes
    """trials of the Table evaluation at the end of each stage (and of the periodic ones; 0 = none)"""
    device: str = _TRAIN.device
    """torch device of the trials"""
    cpus_per_run: int = 1
    """CPUs Tune reserves per trial; also its torch threads"""
    gpus_per_run: float = 0.0
    """GPUs Tune reserves per trial (fractions share one)"""
    max_concurrent: int | None = None
    """trials at once; None = as many as the CPUs allow"""
    max_failures: int = 2
    """restarts of a failed trial from its last checkpoint"""
    address: str | None = None
    """Ray cluster to join ("auto" or host:port); None = a local Ray instance sized to this machine"""
    resume: bool = False
    """continue the sweep in ``output`` with its saved settings"""
    optimize: bool = False
    """search hyperparameters with Optuna instead of running the (algorithm, seed) grid"""
    n_trials: int = 20
    """configurations Optuna samples (optimize=True)"""
    sampler: str = "tpe"
    """Optuna sampler: tpe or random"""
    pruner: str = "median"
    """stop trials early whose score after a stage is below the median of the others' (median), or never (none)"""
    storage: Path | None = None
    """Optuna journal file; None = output/optuna.log"""
    study_name: str | None = None
    """Optuna study; None = <algo>_plume"""
    search_space: Path | None = None
    """search space YAML; None = zoo_configs/search_spaces/<algo>.yml"""

    def experiment_dir(self) -> Path:
        return self.output / "tune"

    def storage_path(self) -> Path:
        return self.storage if self.storage is not None else self.output / "optuna.log"

    def study(self) -> str:
        return self.study_name or f"{self.algos[0]}_plume"

    def space_path(self) -> Path:
        from sb3_plume.experiments.search_space import default_search_space

        return self.search_space if self.search_space is not None else default_search_space(self.algos[0])

    def config_for(self, algo: str) -> Path | None:
        if self.config is not None and self.config.is_dir():
            return self.config / f"{algo}.yml"
        return self.config

    def train_settings(self, algo: str, seed: int, output: Path) -> TrainSettings:
        """The ``sb3_plume train`` settings of one trial (always resuming: a restarted trial skips finished work)."""
        return TrainSettings(
            algo=algo, stage=self.stage, config=self.config_for(algo), episodes=self.episodes,
            warmup_fraction=self.warmup_fraction, output=output, seed=seed, resume=True,
            checkpoint_every=self.checkpoint_every, eval_every=self.eval_every, eval_episodes=self.eval_episodes,
            device=self.device, torch_threads=self.cpus_per_run, progress=False)

    def run_dir(self, algo: str, seed: int) -> Path:
        return self.output / run_name({"algo": algo, "seed": seed}, "", optimize=False)

    def absolute(self) -> SweepSettings:
        """The same settings with absolute paths (trials run in other working directories, or on other nodes)."""
        paths = {name: getattr(self, name).resolve() for name in ("output", "config", "storage", "search_space")
                 if getattr(self, name) is not None}
        return replace(self, **paths)

    def validate(self) -> None:
        """Raise ``ValueError`` (or ``FileNotFoundError``) naming the first bad setting, before any trial starts."""
        if not self.algos or len(set(self.algos)) != len(self.algos):
            raise ValueError(f"algos={list(self.algos)!r} must name each algorithm once")
        if not self.seeds or len(set(self.seeds)) != len(self.seeds) or min(self.seeds) < 0:
            raise ValueError(f"seeds={list(self.seeds)!r} must be distinct numbers >= 0")
        for algo in self.algos:
            if algo not in ALGORITHMS:
                raise ValueError(f"unknown algorithm {algo!r}; accepted: {', '.join(ALGORITHMS)}")
        if self.stage not in {"1", "all"}:
            raise ValueError(f"stage={self.stage!r}: a sweep trains stage 1 or all stages (stage k > 1 starts "
                             f"from stage k-1's model, which a new run folder does not have)")
        if self.config is not None and not self.config.is_dir() and len(self.algos) > 1:
            raise ValueError(f"config={str(self.config)!r} is one algorithm's file; for {len(self.algos)} algorithms "
                             f"give a folder holding <algo>.yml for each")
        if self.cpus_per_run < 1 or self.gpus_per_run < 0:
            raise ValueError(f"cpus_per_run={self.cpus_per_run!r} must be >= 1 and gpus_per_run >= 0")
        if self.max_concurrent is not None and self.max_concurrent < 1:
            raise ValueError(f"max_concurrent={self.max_concurrent!r} must be >= 1")
        if self.device.startswith("cuda") and self.gpus_per_run <= 0:
            raise ValueError(f"device={self.device!r} needs gpus_per_run > 0 (Ray hides the GPUs from trials that "
                             f"reserve none)")
        if self.max_failures < 0:
            raise ValueError(f"max_failures={self.max_failures!r} must be >= 0")
        for algo in self.algos:
            train = self.train_settings(algo, self.seeds[0], self.run_dir(algo, self.seeds[0]))
            train.validate()
            load_hyperparams(train.config_path(), algo)
        if self.optimize:
            from sb3_plume.experiments.search_space import load_search_space

            if len(self.algos) != 1 or len(self.seeds) != 1:
                raise ValueError("optimize searches the hyperparameters of one algorithm at one seed; give one "
                                 "--algo and one --seeds value")
            if self.n_trials < 1:
                raise ValueError(f"n_trials={self.n_trials!r} must be >= 1")
            if self.sampler not in SAMPLERS or self.pruner not in PRUNERS:
                raise ValueError(f"sampler={self.sampler!r} / pruner={self.pruner!r}: accepted samplers "
                                 f"{', '.join(SAMPLERS)}, pruners {', '.join(PRUNERS)}")
            load_search_space(self.space_path(), self.algos[0])

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data["episodes"] = list(self.episodes) if isinstance(self.episodes, tuple) else self.episodes
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> SweepSettings:
        known = {f.name for f in fields(cls)}
        values = {k: v for k, v in data.items() if k in known}
        for name in ("output", "config", "storage", "search_space"):
            if values.get(name) is not None:
                values[name] = Path(values[name])
        values["algos"], values["seeds"] = tuple(values["algos"]), tuple(values["seeds"])
        if isinstance(values["episodes"], list):
            values["episodes"] = tuple(values["episodes"])
        return cls(**values)


def import_tune():
    """``ray.tune``, or a one-line ``ValueError`` naming the extra to install."""
    try:
        import optuna  # noqa: F401
        from ray import tune
    except ImportError:
        # A ValueError: the command line reports it as one line (exit code 2), not a traceback.
        raise ValueError(EXTRA_MISSING) from None
    return tune


def stage_metrics(summary: dict[str, Any]) -> dict[str, Any]:
    """What a trial reports after a stage: the training statistics and the stage's final evaluation."""
    final = summary.get("final_eval") or {}
    metrics = {key: summary.get(key) for key in ("stage", "zeta", "episodes", "total_episodes", "success_rate",
                                                 "success_rate_last100", "mean_search_time", "wall_seconds")}
    metrics["eval_success_rate"] = final.get("success_rate")
    metrics["eval_mean_search_time"] = final.get("mean_search_time")
    score = metrics["eval_success_rate"] if final else metrics["success_rate_last100"]
    metrics[SCORE] = float(score) if score is not None else 0.0
    return metrics


def curriculum_trial(config: dict[str, Any], sweep: SweepSettings, stage_runner: StageRunner) -> None:
    """Tune's function trainable: one run folder, one stage after another, a report after each.

    :param config: ``algo`` and ``seed``; any other key is a hyperparameter set on top of the config
        (what Optuna sampled)
    """
    import torch
    from ray import tune

    from sb3_plume.experiments.training import write_json

    algo, seed = config["algo"], int(config["seed"])
    overrides = {k: v for k, v in config.items() if k not in {"algo", "seed"}}
    output = sweep.output / run_name(config, tune.get_context().get_trial_id(), sweep.optimize)
    settings = sweep.train_settings(algo, seed, output)
    # Ray sets OMP_NUM_THREADS for the trial's CPUs, but torch's intra-op pool is sized at import.
    torch.set_num_threads(sweep.cpus_per_run)
    hyperparams = {**load_hyperparams(settings.config_path(), algo), **overrides}
    output.mkdir(parents=True, exist_ok=True)
    write_json(output / "run.json", {"settings": asdict(settings), "hyperparams": hyperparams,
                                     "config": str(settings.config_path()), "sweep": str(sweep.output)})
    done = 0
    checkpoint = tune.get_checkpoint()
    if checkpoint is not None:  # a restarted trial: skip the stages it has reported
        with checkpoint.as_directory() as folder:
            done = json.loads((Path(folder) / "progress.json").read_text())["stage"]
    for stage in (k for k in settings.stages() if k > done):
        summary = stage_runner(settings, stage, hyperparams)
        with tempfile.TemporaryDirectory() as folder:
            (Path(folder) / "progress.json").write_text(json.dumps({"stage": stage, "run": str(output)}))
            tune.report(stage_metrics(summary), checkpoint=tune.Checkpoint.from_directory(folder))


def run_name(config: dict[str, Any], trial_id: str, optimize: bool) -> str:
    """Folder (and Tune trial name) of a trial: ``rtd3_seed0`` in the grid, ``rtd3_<trial id>`` in a search."""
    return f"{config['algo']}_{trial_id}" if optimize else f"{config['algo']}_seed{config['seed']}"


def _trial_name(trial, optimize: bool) -> str:
    return run_name(trial.config, trial.trial_id, optimize)


def start_ray(address: str | None) -> None:
    """Join ``address``, or start a local Ray instance sized to this machine; keep one already started."""
    import ray

    if ray.is_initialized():
        return
    if address is not None:
        ray.init(address=address)  # the cluster's own resources: no num_cpus
    else:
        # "local": a new instance, never a cluster that `ray start` left running on this machine.
        ray.init(address="local", include_dashboard=False)


def run_sweep(settings: SweepSettings, callbacks: list | None = None) -> dict[str, str]:
    """Run (or, with ``settings.resume``, continue) a sweep; return each trial's state by name.

    States: ``done`` (every stage trained), ``stopped`` (by the median rule of a search), ``error`` (failed
    more than ``max_failures`` times) or ``unfinished`` (the sweep was interrupted).

    :param callbacks: further ``tune.Callback`` objects (tests use one to interrupt a sweep)
    """
    from sb3_plume.experiments import curriculum

    settings = settings.absolute()
    saved = settings.output / "sweep.json"
    if settings.resume:
        if not saved.is_file():
            raise FileNotFoundError(f"no sweep to resume in {str(settings.output)!r} ({saved.name} is missing)")
        # The saved settings, in this folder (it may have moved) and with this call's cluster address.
        settings = replace(SweepSettings.from_json(json.loads(saved.read_text())), resume=True,
                           output=settings.output, address=settings.address)
    else:
        settings.validate()
        taken = [p for p in [saved, *(settings.run_dir(a, s) for a in settings.algos for s in settings.seeds)]
                 if p.exists()]
        if taken:
            raise ValueError(f"{str(taken[0])!r} exists: pass --resume to continue that sweep, or choose another "
                             f"--output")
    tune = import_tune()  # after the checks (a bad setting is named even without the extra), before any write
    if not settings.resume:
        settings.output.mkdir(parents=True, exist_ok=True)
        saved.write_text(json.dumps(settings.to_json(), indent=2, default=str) + "\n")
    start_ray(settings.address)
    # Tune pickles the trainable for its workers: the stage runner is looked up here, in this process, so
    # that tests can monkeypatch curriculum.train_stage with a fast one.
    trainable = tune.with_parameters(curriculum_trial, sweep=settings, stage_runner=curriculum.train_stage)
    trainable = tune.with_resources(trainable, {"cpu": settings.cpus_per_run, "gpu": settings.gpus_per_run})
    if settings.resume:
        tuner = tune.Tuner.restore(str(settings.experiment_dir()), trainable, resume_unfinished=True,
                                   resume_errored=True)
    else:
        tuner = tune.Tuner(trainable, param_space=_param_space(settings, tune),
                           tune_config=_tune_config(settings, tune), run_config=_run_config(settings, tune, callbacks))
    results = tuner.fit()
    states = trial_states(results, settings)
    print(format_results(results, states, settings), file=sys.stderr)
    return states


def _param_space(settings: SweepSettings, tune) -> dict[str, Any]:
    if settings.optimize:  # Optuna adds the sampled hyperparameters to these
        return {"algo": settings.algos[0], "seed": settings.seeds[0]}
    return {"algo": tune.grid_search(list(settings.algos)), "seed": tune.grid_search(list(settings.seeds))}


def _tune_config(settings: SweepSettings, tune):
    name = functools.partial(_trial_name, optimize=settings.optimize)
    # reuse_actors: a trial that starts in a finished trial's process skips importing torch and SB3 again.
    options: dict[str, Any] = {"num_samples": 1, "max_concurrent_trials": settings.max_concurrent,
                               "trial_name_creator": name, "trial_dirname_creator": name, "reuse_actors": True}
    if settings.optimize:
        import optuna
        from optuna.storages import JournalStorage
        from optuna.storages.journal import JournalFileBackend
        from ray.tune.schedulers import FIFOScheduler, MedianStoppingRule
        from ray.tune.search.optuna import OptunaSearch

        from sb3_plume.experiments.search_space import load_search_space, optuna_distributions

        space = optuna_distributions(load_search_space(settings.space_path(), settings.algos[0]))
        sampler_class = optuna.samplers.TPESampler if settings.sampler == "tpe" else optuna.samplers.RandomSampler
        settings.storage_path().parent.mkdir(parents=True, exist_ok=True)
        # A journal file, not SQLite: Optuna advises it for studies that several processes write at once.
        storage = JournalStorage(JournalFileBackend(str(settings.storage_path())))
        options["search_alg"] = OptunaSearch(space, metric=SCORE, mode="max",
                                             sampler=sampler_class(seed=settings.seeds[0]),
                                             study_name=settings.study(), storage=storage)
        options["num_samples"] = settings.n_trials
        # OptunaSearch leaves pruning to Tune's schedulers: the median rule compares trials stage by stage.
        options["scheduler"] = (MedianStoppingRule(time_attr="training_iteration", metric=SCORE, mode="max",
                                                   grace_period=1, min_samples_required=2)
                                if settings.pruner == "median" else FIFOScheduler())
    return tune.TuneConfig(**options)


def _run_config(settings: SweepSettings, tune, callbacks: list | None):
    return tune.RunConfig(
        name=settings.experiment_dir().name, storage_path=str(settings.experiment_dir().parent),
        failure_config=tune.FailureConfig(max_failures=settings.max_failures),
        # The run folders hold the models; Tune's checkpoints only name the last reported stage.
        checkpoint_config=tune.CheckpointConfig(num_to_keep=1), callbacks=callbacks,
        verbose=1)


def trial_states(results, settings: SweepSettings) -> dict[str, str]:
    """Each trial's state (see :func:`run_sweep`) by its name, from Tune's ``ResultGrid``."""
    last = len(STAGE_ZETAS) if settings.stage == "all" else int(settings.stage)
    states = {}
    for result in results:
        metrics = result.metrics or {}
        name = run_name(result.config, metrics.get("trial_id", "?"), settings.optimize)
        if result.error is not None:
            states[name] = "error"
        elif metrics.get("stage") != last:
            # A search's median rule stops trials on purpose; in the grid an early end is an interruption.
            states[name] = "stopped" if settings.optimize else "unfinished"
        else:
            states[name] = "done"
    return states


def format_results(results, states: dict[str, str], settings: SweepSettings) -> str:
    """One line per trial (its last stage and score), the best configuration of a search, what to do next."""
    lines = []
    for result, (name, state) in zip(results, states.items(), strict=True):
        metrics = result.metrics or {}
        score = metrics.get(SCORE)
        lines.append(f"{name}: stage {metrics.get('stage', '-')}, score {'-' if score is None else f'{score:.2f}'}"
                     + ("" if state == "done" else f" ({state})"))
    scored = [result for result in results if (result.metrics or {}).get(SCORE) is not None]
    if settings.optimize and scored:
        best = max(scored, key=lambda result: result.metrics[SCORE])
        picked = {k: v for k, v in best.config.items() if k not in {"algo", "seed"}}
        lines.append(f"best: score {best.metrics[SCORE]:.3f} with {picked}; study {settings.study()!r} in "
                     f"{settings.storage_path()}")
    unfinished = unfinished_trials(states)
    if unfinished:
        lines.append(f"{len(unfinished)} trial(s) did not finish: sb3_plume sweep --output {settings.output} --resume")
    return "\n".join(lines)


def unfinished_trials(states: dict[str, str]) -> list[str]:
    return [name for name, state in states.items() if state in {"error", "unfinished"}]
