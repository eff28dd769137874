"""Settings of the training command and the hyperparameter files it shares with rl-zoo3.

:class:`TrainSettings` is the one dataclass of settings of ``sb3_plume train`` (CleanRL style: each field
documented in one line); its defaults are the paper's protocol (section V-B). Hyperparameters live in
``zoo_configs/<algo>.yml``, in rl-zoo3's format, so that the same file trains through both
``sb3_plume train --config`` and ``python -m sb3_plume.zoo train``; :func:`load_hyperparams` reads and
validates one.
"""

from __future__ import annotations

import importlib
import inspect
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from sb3_plume.envs import PLUME_TRACKING_ID

#: Algorithms the training command knows: name -> "module:Class".
ALGORITHMS: dict[str, str] = {
    "rtd3": "sb3_plume.recurrent_td3:RecurrentTD3",
    "rdpg": "sb3_plume.recurrent_td3:RDPG",
    "td3": "stable_baselines3:TD3",
    "ppo_lstm": "sb3_contrib:RecurrentPPO",
}
#: Turbulence zeta of curriculum stages 1-4 (paper section V-B).
STAGE_ZETAS: tuple[float, ...] = (2.0, 3.0, 4.0, 5.0)
#: Episodes per stage in the paper.
PAPER_EPISODES_PER_STAGE = 10_000
#: The shipped configs: ``sb3_plume/zoo_configs`` (in a checkout a symlink to the top-level ``zoo_configs/``,
#: in a wheel a copy of it), so they are found from any working directory.
CONFIG_DIR = Path(__file__).resolve().parents[1] / "zoo_configs"

#: rl-zoo3 keys that are not constructor arguments of the algorithm and that this command understands.
ZOO_KEYS = frozenset({"n_timesteps", "policy", "policy_kwargs", "env_kwargs", "n_envs", "noise_type", "noise_std"})
#: Keys only ``sb3_plume train`` understands (rl-zoo3 would pass them to the constructor): the expert
#: episodes of :mod:`sb3_plume.experiments.demonstrations`, for algorithms with ``add_demonstrations``.
TRAIN_ONLY_KEYS = frozenset({"demonstrations"})
#: Constructor arguments that the command sets itself and a config must not.
RESERVED_ARGS = frozenset({"self", "env", "policy", "tensorboard_log", "verbose", "seed", "device",
                           "_init_setup_model", "action_noise", "kwargs", "args"})


@dataclass
class TrainSettings:
    """Settings of one ``sb3_plume train`` run (defaults: the paper's curriculum)."""

    algo: str = "rtd3"
    """algorithm: one of ALGORITHMS"""
    stage: str = "all"
    """curriculum stage to train, 1-4 (zeta 2, 3, 4, 5), or "all" for the whole curriculum"""
    config: Path | None = None
    """rl-zoo3 style hyperparameter YAML; None = zoo_configs/<algo>.yml"""
    episodes: int | tuple[int, ...] = PAPER_EPISODES_PER_STAGE
    """training episodes per stage (the paper: 10K), or one number per stage 1-4"""
    warmup_fraction: float = 0.1
    """share of each stage's episodes acted with uniformly random actions (the paper: 1K of 10K)"""
    output: Path | None = None
    """run folder holding one folder per stage; None = runs/<algo>_seed<seed>"""
    seed: int = 0
    """seed of the model, the action noise and the per-episode env seeds"""
    resume: bool = False
    """continue an interrupted stage from its last checkpoint; skip stages already finished"""
    checkpoint_every: int = 500
    """save model + replay buffer + counters every this many episodes (0 = never)"""
    snapshot_every: int = 0
    """keep the model every this many episodes in stage<k>/snapshots/ (0 = never), to choose among them on
    a validation protocol afterwards"""
    eval_every: int = 1000
    """evaluate on the Table protocol every this many episodes (0 = never)"""
    eval_episodes: int = 5
    """trials per periodic evaluation (the Tables use 100; a few keep training fast)"""
    eval_zeta: float | None = None
    """turbulence of the periodic evaluation; None = the stage's zeta"""
    init_from: str | None = None
    """start the first stage of this run from these weights (a saved model .zip, an export folder or
    pretrained:NAME) instead of the previous stage's model: fine-tuning"""
    env_overrides: dict[str, Any] = field(default_factory=dict)
    """env keyword arguments set on top of the config's env_kwargs for the stages of this invocation"""
    device: str = "cpu"
    """torch device"""
    torch_threads: int = 1
    """torch intra-op threads (1 is fastest for these small networks on a busy 2-core machine)"""
    progress: bool = True
    """show a progress bar of episodes"""
    verbose: int = 0
    """SB3 verbosity (1 also prints the logger's tables)"""

    def stages(self) -> list[int]:
        """Stage numbers (1-based) this run trains."""
        if self.stage == "all":
            return list(range(1, len(STAGE_ZETAS) + 1))
        if self.stage not in {str(k) for k in range(1, len(STAGE_ZETAS) + 1)}:
            raise ValueError(f"stage={self.stage!r} must be one of 1-{len(STAGE_ZETAS)} or 'all'")
        return [int(self.stage)]

    def output_dir(self) -> Path:
        return self.output if self.output is not None else Path("runs") / f"{self.algo}_seed{self.seed}"

    def config_path(self) -> Path:
        return self.config if self.config is not None else CONFIG_DIR / f"{self.algo}.yml"

    def stage_episodes(self, stage: int) -> int:
        """Training episodes of stage ``stage`` (1-based)."""
        if isinstance(self.episodes, int):
            return self.episodes
        return int(self.episodes[stage - 1])

    def warmup_episodes(self, stage: int = 1) -> int:
        return int(round(self.warmup_fraction * self.stage_episodes(stage)))

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad setting."""
        if self.algo not in ALGORITHMS:
            raise ValueError(f"unknown algorithm {self.algo!r}; accepted: {', '.join(ALGORITHMS)}")
        self.stages()
        if not isinstance(self.episodes, int):
            if len(self.episodes) != len(STAGE_ZETAS):
                raise ValueError(f"episodes={self.episodes!r} must be one number, or one per stage "
                                 f"({len(STAGE_ZETAS)} numbers)")
        counts = [self.episodes] if isinstance(self.episodes, int) else list(self.episodes)
        if any(int(n) != n or n < 1 for n in counts):
            raise ValueError(f"episodes={self.episodes!r} must be at least 1 (per stage)")
        for name in ("checkpoint_every", "snapshot_every", "eval_every", "eval_episodes"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be >= 0")
        if self.env_overrides:
            from sb3_plume.envs import PlumeTrackingEnv, TaskConfig

            known = set(inspect.signature(PlumeTrackingEnv.__init__).parameters) | set(TaskConfig.__dataclass_fields__)
            known -= {"self", "task_kwargs", "render_mode"}
            unknown = sorted(set(self.env_overrides) - known)
            if unknown:
                raise ValueError(f"unknown env keyword(s) {unknown}; accepted: {', '.join(sorted(known))}")
        if self.init_from is not None:
            from sb3_plume import pretrained

            source = Path(pretrained.resolve(self.init_from))
            if not source.exists():
                shipped = ", ".join(pretrained.available())
                raise ValueError(f"init_from={self.init_from!r}: {str(source)!r} does not exist; give a saved "
                                 f"model .zip, an export folder or pretrained:NAME ({shipped})")
        if not 0.0 <= self.warmup_fraction <= 1.0:
            raise ValueError(f"warmup_fraction={self.warmup_fraction!r} must be between 0 and 1")


def require_integer(label: str, value: Any, low: int, high: int) -> None:
    """Raise ``ValueError`` naming ``label`` unless ``value`` is a whole number in [low, high] (config checks)."""
    if int(value) != value or not (low <= value <= high):
        raise ValueError(f"{label}={value!r} must be an integer in [{low}, {high}]")


def algorithm_class(algo: str) -> type:
    """The SB3 class of an algorithm name (imported lazily: rtd3 and RecurrentPPO are heavy)."""
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algo!r}; accepted: {', '.join(ALGORITHMS)}")
    module, name = ALGORITHMS[algo].split(":")
    return getattr(importlib.import_module(module), name)


def accepted_keys(algo: str) -> set[str]:
    """Keys a config for ``algo`` may hold: rl-zoo3's own plus the algorithm's constructor arguments."""
    cls = algorithm_class(algo)
    params = set(inspect.signature(cls.__init__).parameters) - RESERVED_ARGS
    return params | ZOO_KEYS | (TRAIN_ONLY_KEYS if hasattr(cls, "add_demonstrations") else set())


def load_hyperparams(path: Path | str, algo: str, env_id: str = PLUME_TRACKING_ID) -> dict[str, Any]:
    """Read the hyperparameters of ``env_id`` from an rl-zoo3 YAML file and check every key.

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` naming an unknown env id or key
    together with the accepted ones.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"config file {str(path)!r} not found")
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict) or env_id not in data:
        found = sorted(data) if isinstance(data, dict) else type(data).__name__
        raise ValueError(f"{path}: no section for env {env_id!r} (found: {found}); rl-zoo3 files are keyed by env id")
    hyperparams = dict(data[env_id] or {})
    accepted = accepted_keys(algo)
    for key in hyperparams:
        if key not in accepted:
            raise ValueError(f"{path}: unknown key {key!r} for algorithm {algo!r}; "
                             f"accepted: {', '.join(sorted(accepted))}")
    if "policy" not in hyperparams:
        raise ValueError(f"{path}: missing key 'policy'")
    if ("noise_type" in hyperparams) != ("noise_std" in hyperparams):
        raise ValueError(f"{path}: 'noise_type' and 'noise_std' go together")
    if "demonstrations" in hyperparams:
        from sb3_plume.experiments.demonstrations import DemonstrationSettings

        try:
            DemonstrationSettings.from_config(hyperparams["demonstrations"])
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}: {exc}") from exc
    return hyperparams


def algo_from_config(path: Path | str) -> str | None:
    """The algorithm a config file is named after (``rtd3.yml`` -> ``"rtd3"``), or None."""
    stem = Path(path).stem
    return stem if stem in ALGORITHMS else None
