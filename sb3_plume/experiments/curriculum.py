"""The paper's curriculum (section V-B): zeta = 2 -> 3 -> 4 -> 5, weights carried from stage to stage.

Layout of a run folder (``TrainSettings.output``)::

    run.json                   settings and hyperparameters of the last invocation
    stage1/model.zip           the stage's final model (stage 2 starts from it)
    stage1/summary.json        episodes, success rate, mean search time, wall time, evaluations
    stage1/checkpoints/        latest.json -> ep0000500/ (model.zip, replay_buffer.pkl, state.pkl)
    stage1/snapshots/          ep0000250.zip, ... with ``snapshot_every`` (kept after the stage ends)
    tensorboard/stage1/        TensorBoard event files (one folder per stage)

Stage ``k > 1`` builds a fresh model from the config, loads stage ``k - 1``'s weights and optimizer
states into it (``set_parameters``) and, as the paper does, starts with an empty replay buffer and random
warm-up actions: it carries the network parameters, not the data. That forgets the easy turbulence on the way;
the config's ``curriculum`` section (:class:`~sb3_plume.experiments.settings.CurriculumOptions`) can keep the
replay buffer across stages (``stage<k>/replay_buffer.pkl``), warm up with the loaded policy, and replay the
earlier stages' zetas. Step and episode counters continue, so TensorBoard curves of the stages line up one
after another. ``init_from`` (``--init-from``) replaces the previous stage's model
for the first stage of a call with any saved weights: fine-tuning a trained or shipped agent on other
conditions (for example the randomized ``episodes.zeta_range`` / ``episodes.wind_angle_range`` fields).

Resuming (``resume=True``) continues a stage from its last checkpoint. With one env and an off-policy
algorithm it reproduces the uninterrupted run exactly (weights, replay buffer and episode records;
checked by ``tests/test_train_resume.py``): the checkpoint is taken between episodes, after the update,
and holds every random state the run draws from. With several envs, the episodes that were running in
the other envs are restarted from their first step; RecurrentPPO restarts its current rollout. Either
way at most one checkpoint interval of work is lost.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import configure
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from sb3_plume.envs.config import merge_env_kwargs
from sb3_plume.envs.wrappers.stack import model_stack, parse_wrapper_stack, policy_stack
from sb3_plume.experiments.callbacks import (
    CurriculumStageCallback,
    EpisodeCheckpointCallback,
    ModelSnapshotCallback,
    TableEvalCallback,
)
from sb3_plume.experiments.settings import STAGE_ZETAS, CurriculumOptions, TrainSettings, load_hyperparams
from sb3_plume.experiments.training import (
    build_model,
    env_episode_counters,
    latest_checkpoint,
    load_checkpoint_model,
    load_checkpoint_state,
    make_training_env,
    parameters_digest,
    restore_rng_states,
    save_checkpoint,
    split_hyperparams,
    write_json,
)

#: A stage's replay buffer, saved at its end for the next stage (``curriculum.keep_replay_buffer``).
REPLAY_BUFFER_FILE = "replay_buffer.pkl"
#: ``learn`` runs until the stage callback stops it; this bound is never reached.
UNBOUNDED_STEPS = 2**40


def stage_dir(settings: TrainSettings, stage: int) -> Path:
    return settings.output_dir() / f"stage{stage}"


def stage_seed(settings: TrainSettings, stage: int) -> int:
    """Seed of stage ``stage``: distinct per stage so the stages do not replay the same episodes."""
    return int(settings.seed) * 10 + stage


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value


def stage_env_kwargs(settings: TrainSettings, stage: int, config_env_kwargs: dict[str, Any],
                     options: CurriculumOptions) -> dict[str, Any]:
    """The env keywords of stage ``stage`` (its zeta aside): the config's, the earlier zetas the curriculum
    replays, then the call's ``env_overrides``."""
    env_kwargs = dict(config_env_kwargs)
    if stage > 1 and options.replay_earlier_zetas > 0:
        env_kwargs = merge_env_kwargs(env_kwargs, {"episodes": {
            "replay_zetas": list(STAGE_ZETAS[:stage - 1]),
            "replay_zeta_probability": float(options.replay_earlier_zetas)}})
    return merge_env_kwargs(env_kwargs, settings.env_overrides)


def check_stage_envs(settings: TrainSettings, hyperparams: dict[str, Any]) -> None:
    """Build the env of every stage of ``settings`` once, so that a bad env keyword fails before any stage trains
    (``ValueError`` naming the keywords and the env's reason), not after the stages before it."""
    options = CurriculumOptions.from_config(hyperparams.get("curriculum"))
    _, config_env_kwargs, n_envs = split_hyperparams(hyperparams)
    given = ", ".join(f"{key}={value!r}" for key, value in settings.env_overrides.items())
    for stage in settings.stages():
        env_kwargs = stage_env_kwargs(settings, stage, config_env_kwargs, options)
        try:
            make_training_env(STAGE_ZETAS[stage - 1], stage_seed(settings, stage), env_kwargs, n_envs,
                              env_wrapper=hyperparams.get("env_wrapper")).close()
        except (TypeError, ValueError) as exc:
            source = f"--env-kwarg {given} on the config's env_kwargs" if given else "the config's env_kwargs"
            raise ValueError(f"stage {stage}'s env does not accept its keywords ({source}): {exc}") from exc


def train_stage(settings: TrainSettings, stage: int, hyperparams: dict[str, Any],
                extra_callbacks: list[BaseCallback] | None = None) -> dict[str, Any]:
    """Train (or resume, or skip when finished) one curriculum stage; return its summary.

    :param extra_callbacks: further SB3 callbacks (tests use one to interrupt a run)
    """
    folder = stage_dir(settings, stage)
    summary_path = folder / "summary.json"
    zeta = STAGE_ZETAS[stage - 1]
    if summary_path.is_file():
        if settings.resume:
            print(f"stage {stage} already finished in {folder}; skipping", file=sys.stderr)
            return json.loads(summary_path.read_text())
        raise ValueError(f"stage {stage} in {folder} is already trained; pass --resume to skip it, "
                         f"or choose another --output")
    checkpoint = latest_checkpoint(folder)
    if checkpoint is not None and not settings.resume:
        raise ValueError(f"stage {stage} in {folder} has an interrupted run ({checkpoint.name}); pass --resume to "
                         f"continue it, or choose another --output")

    options = CurriculumOptions.from_config(hyperparams.get("curriculum"))
    kwargs, config_env_kwargs, n_envs = split_hyperparams(hyperparams)
    env_kwargs = stage_env_kwargs(settings, stage, config_env_kwargs, options)
    env_wrapper = hyperparams.get("env_wrapper")
    recorded = policy_stack(env_wrapper, env_kwargs)
    folder.mkdir(parents=True, exist_ok=True)
    seed = stage_seed(settings, stage)
    # The first stage of an --init-from call starts from those weights instead of the previous stage's model.
    from_init = settings.init_from is not None and stage == settings.stages()[0]
    state: dict[str, Any] = {}
    if settings.resume and checkpoint is not None:
        state = load_checkpoint_state(checkpoint)
        env = make_training_env(zeta, seed, env_kwargs, n_envs, state["first_episodes"], env_wrapper)
        model = load_checkpoint_model(settings.algo, checkpoint, env, settings.device)
        state.setdefault("resumed_at", []).append(state["stage_episodes"])
        print(f"stage {stage}: resuming from {checkpoint} ({state['stage_episodes']} episodes done)", file=sys.stderr)
    else:
        env = make_training_env(zeta, seed, env_kwargs, n_envs, env_wrapper=env_wrapper)
        model = build_model(settings.algo, kwargs, env, seed, settings.device, settings.verbose)
        state["initialized_from"] = None
        state["episodes_before"] = 0
        if from_init:
            state["initialized_from"] = init_from_weights(model, settings.init_from, settings.algo, settings.device,
                                                          recorded)
        elif stage > 1:
            previous = stage_dir(settings, stage - 1)
            if not (previous / "model.zip").is_file():
                raise FileNotFoundError(
                    f"stage {stage} starts from stage {stage - 1}'s model, but {previous / 'model.zip'} does not "
                    f"exist: train --stage {stage - 1} first with the same --output")
            model.set_parameters(str(previous / "model.zip"), exact_match=True, device=settings.device)
            before = json.loads((previous / "summary.json").read_text())
            model.num_timesteps = int(before["timesteps"])
            model._episode_num = int(before["total_episodes"])
            state["episodes_before"] = int(before["total_episodes"])
            state["initialized_from"] = str(previous / "model.zip")
            if options.keep_replay_buffer:
                kept = previous / REPLAY_BUFFER_FILE
                if not kept.is_file():
                    raise FileNotFoundError(f"curriculum.keep_replay_buffer: {kept} does not exist (stage {stage - 1} "
                                            "was trained without it); retrain that stage with this config")
                model.load_replay_buffer(str(kept))
                state["replay_buffer_from"] = str(kept)
        state["initial_parameters"] = parameters_digest(model)
    # Saved with the model, so evaluation and exports rebuild the wrappers and env keywords it was trained with.
    model.env_stack = recorded

    verbose_formats = ["stdout"] if settings.verbose else []
    model.set_logger(configure(str(settings.output_dir() / "tensorboard" / f"stage{stage}"),
                               ["tensorboard", *verbose_formats]))
    wall_before = float(state.get("wall_seconds", 0.0))
    started = time.perf_counter()
    # A zero-initialised residual actor is a policy too (its base navigator): its warm-up may act with it.
    continues_policy = stage > 1 or from_init or getattr(model.policy, "zero_initial_action", False)
    curriculum = CurriculumStageCallback(stage, zeta, settings.stage_episodes(stage),
                                         settings.warmup_episodes(stage), state.get("stage_episodes", 0),
                                         state.get("episodes_log"), progress=settings.progress,
                                         warmup_with_policy=continues_policy and options.stage_warmup == "policy")
    eval_zeta = zeta if settings.eval_zeta is None else settings.eval_zeta
    evaluation = TableEvalCallback(curriculum, settings.eval_every, settings.eval_episodes, eval_zeta,
                                   seed=settings.seed,
                                   last=state.get("eval_last", 0), history=state.get("eval_history"))

    def snapshot() -> None:
        save_checkpoint(model, folder, {
            **{k: v for k, v in state.items() if k not in {"rng"}},
            "stage": stage, "zeta": zeta, "algo": settings.algo,
            "stage_episodes": curriculum.stage_episodes, "episodes_log": curriculum.episodes_log,
            # The env has begun the episode after the last finished one; a resumed run restarts it.
            "first_episodes": [c - 1 for c in env_episode_counters(env)],
            "wall_seconds": wall_before + time.perf_counter() - started,
            "eval_last": evaluation.last, "eval_history": evaluation.history,
        })

    checkpoints = EpisodeCheckpointCallback(curriculum, settings.checkpoint_every, snapshot,
                                            last=state.get("stage_episodes", 0))
    # A resumed stage continues its snapshot schedule from its own episode count.
    snapshots = ModelSnapshotCallback(curriculum, settings.snapshot_every, folder / "snapshots",
                                      last=state.get("stage_episodes", 0))
    callbacks = CallbackList([curriculum, evaluation, checkpoints, snapshots, *(extra_callbacks or [])])
    if "rng" in state:
        restore_rng_states(model, state["rng"])
    log_interval = 10 if isinstance(model, OffPolicyAlgorithm) else 1
    model.learn(UNBOUNDED_STEPS, callback=callbacks, log_interval=log_interval, reset_num_timesteps=False)
    wall = wall_before + time.perf_counter() - started

    final_eval = evaluation.evaluate() if settings.eval_episodes > 0 else None
    model.logger.dump(model.num_timesteps)
    tmp_model = folder / "model.tmp.zip"
    model.save(tmp_model)
    os.replace(tmp_model, folder / "model.zip")
    if options.keep_replay_buffer and stage < len(STAGE_ZETAS):
        tmp_buffer = folder / "replay_buffer.tmp.pkl"
        model.save_replay_buffer(tmp_buffer)
        os.replace(tmp_buffer, folder / REPLAY_BUFFER_FILE)
    if state.get("replay_buffer_from"):
        Path(state["replay_buffer_from"]).unlink(missing_ok=True)  # now held by this stage's buffer file
    summary = {
        "stage": stage, "algo": settings.algo, "zeta": zeta, "seed": seed,
        **curriculum.summary(),
        "wall_seconds": wall,
        "timesteps": int(model.num_timesteps),
        "total_episodes": int(state.get("episodes_before", 0)) + curriculum.stage_episodes,
        "final_eval": final_eval, "eval_history": evaluation.history,
        "initialized_from": state.get("initialized_from"),
        "initial_parameters": state.get("initial_parameters"), "final_parameters": parameters_digest(model),
        "resumed_at": state.get("resumed_at", []),
        "replay_buffer_size": _buffer_size(model),
        "replay_buffer_from": state.get("replay_buffer_from"),
        "curriculum_options": {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(options).items()},
        "env_kwargs": env_kwargs,
        "env_wrapper": parse_wrapper_stack(env_wrapper),
    }
    write_json(summary_path, _json_safe(summary))
    write_json(folder / "episodes.json", _json_safe({"episodes": curriculum.episodes_log}))
    shutil.rmtree(folder / "checkpoints", ignore_errors=True)
    env.close()
    print(format_summary(summary))
    return summary


def init_from_weights(model: BaseAlgorithm, source: str, algo: str, device: str,
                      observation: dict[str, Any] | None = None) -> str:
    """Load the weights of ``source`` into ``model`` (fine-tuning); return where they came from.

    A saved model ``.zip`` brings its optimizer states as well; an export folder or ``pretrained:NAME``
    holds the policy alone, so the optimizers start fresh. The architectures must match the config, and so must
    the observation's env keywords (``observation``) where ``source`` recorded its own.
    """
    from stable_baselines3.common.save_util import load_from_zip_file

    from sb3_plume import pretrained
    from sb3_plume.experiments.policies import load_model

    path = pretrained.resolve(source)
    try:
        # The zip is read once: its data names the observation space, its params are what set_parameters loads.
        is_export = Path(path).is_dir()
        if is_export:
            source_policy = load_model(algo, path)
            observed, weights = source_policy.observation_space, source_policy.state_dict()
        else:
            data, weights, _ = load_from_zip_file(path, device=device)
            observed = data.get("observation_space")
        if observed is not None and observed.shape != model.observation_space.shape:
            # Name the cause: the wrappers the source recorded make its observation (e.g. ObservePosition's x, y).
            stack = model_stack(source_policy if is_export else data)
            raise ValueError(f"its observations have shape {observed.shape}, this config's env "
                             f"{model.observation_space.shape} (it was trained with {stack}; set the same env_wrapper)")
        recorded = model_stack(source_policy if is_export else data)
        # The wrappers make the observation and must match; env keywords may change the task on purpose (a tracker
        # trained after the zigzag pre-search fine-tuned to search itself, zigzag_presearch=False).
        if (observation is not None and recorded is not None
                and recorded["env_wrapper"] != observation["env_wrapper"]):
            raise ValueError(f"it was trained with the wrappers {recorded['env_wrapper']}, this config gives "
                             f"{observation['env_wrapper']} (set that env_wrapper in the config)")
        if is_export:
            model.policy.load_state_dict(weights)
        else:
            model.set_parameters(weights, exact_match=True, device=device)
    except (RuntimeError, KeyError, ValueError) as exc:
        # load_state_dict lists every mismatched tensor on its own line: the first one says enough.
        detail = "; ".join(str(exc).strip().splitlines()[:2])
        raise ValueError(f"init_from={source!r} does not fit the networks of this config: {detail}") from exc
    return str(source)


def _buffer_size(model) -> int | None:
    buffer = getattr(model, "replay_buffer", None)
    return None if buffer is None else int(buffer.size())


def format_summary(summary: dict[str, Any]) -> str:
    """One line per stage: episodes, success rate, mean search time, wall time."""
    def num(value, fmt):
        return "n/a" if value is None or (isinstance(value, float) and not math.isfinite(value)) else format(value, fmt)

    line = (f"stage {summary['stage']} (zeta={summary['zeta']:g}, {summary['algo']}): {summary['episodes']} episodes, "
            f"success {num(summary['success_rate'], '.1%')} (last 100: {num(summary['success_rate_last100'], '.1%')}), "
            f"mean search time {num(summary['mean_search_time'], '.1f')} s, wall {summary['wall_seconds']:.1f} s")
    if summary.get("presearch_skipped"):
        line += f"; {summary['presearch_skipped']} episodes skipped (their pre-search ended them)"
    diverged = summary.get("plume_diverged", 0) + summary.get("diverged_skipped", 0)
    if diverged:
        line += f"; {diverged} episodes ended or skipped because their plume diverged"
    if summary.get("final_eval"):
        ev = summary["final_eval"]
        line += (f"; eval x{ev['episodes']} at zeta={ev['zeta']:g}: success {num(ev['success_rate'], '.0%')}, "
                 f"search time {num(ev['mean_search_time'], '.1f')} s")
    return line


def run_training(settings: TrainSettings, extra_callbacks: list[BaseCallback] | None = None) -> list[dict[str, Any]]:
    """Train the stages of ``settings`` one after another (the whole curriculum for ``stage="all"``)."""
    settings.validate()
    torch.set_num_threads(settings.torch_threads)
    hyperparams = load_hyperparams(settings.config_path(), settings.algo)
    if settings.episodes is None:  # the config's curriculum gives the budget, else the paper's 10K per stage
        settings = replace(settings, episodes=CurriculumOptions.from_config(hyperparams.get("curriculum")).episodes)
    check_stage_envs(settings, hyperparams)
    out = settings.output_dir()
    if settings.resume and not any((stage_dir(settings, k) / "summary.json").is_file()
                                   or latest_checkpoint(stage_dir(settings, k)) is not None for k in settings.stages()):
        print(f"--resume: nothing to resume in {out} (no checkpoint and no finished stage of this call); "
              "training from the start", file=sys.stderr)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "run.json", _json_safe({"settings": asdict(settings), "hyperparams": hyperparams,
                                             "config": str(settings.config_path())}))
    return [train_stage(settings, stage, hyperparams, extra_callbacks) for stage in settings.stages()]
