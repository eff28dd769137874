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
import re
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
ZOO_KEYS = frozenset({"n_timesteps", "policy", "policy_kwargs", "env_kwargs", "env_wrapper", "n_envs", "noise_type",
                      "noise_std"})
#: Keys only ``sb3_plume train`` understands (rl-zoo3 would pass them to the constructor): the curriculum's own
#: settings (:class:`CurriculumOptions`), for every algorithm.
TRAIN_ONLY_KEYS = frozenset({"curriculum"})
#: Ways a stage k > 1 begins: "random" (the paper: uniformly random actions, no updates) or "policy" (the loaded
#: policy with its exploration noise, no updates, so the fresh data comes from what was learnt).
STAGE_WARMUPS = ("random", "policy")


@dataclass(frozen=True)
class CurriculumOptions:
    """The config's ``curriculum:`` section: how the stages follow one another (read by ``sb3_plume train``).

    The paper's curriculum (all defaults) starts every stage with an empty replay buffer and random actions, and
    forgets the easy turbulence on the way (research/findings/rl_recipe.md). These options keep it:

    :param episodes: episodes of stages 1-4, used when ``--episodes`` is not given (None: the paper's 10K each)
    :param keep_replay_buffer: stage k > 1 starts with stage k - 1's replay buffer (saved at its end) instead of
        an empty one
    :param stage_warmup: how the warm-up episodes of a stage that continues a trained policy (stage k > 1, the
        first stage of an ``--init-from`` call, or a residual actor that starts at zero, ``zero_initial_action``)
        act: "random" (the paper) or "policy" (recurrent algorithms only)
    :param replay_earlier_zetas: probability that an episode of stage k > 1 draws its zeta uniformly among the
        earlier stages' instead of the stage's own
    """

    episodes: tuple[int, ...] | None = None
    keep_replay_buffer: bool = False
    stage_warmup: str = "random"
    replay_earlier_zetas: float = 0.0

    @classmethod
    def from_config(cls, section: Any) -> CurriculumOptions:
        """The options of a config's ``curriculum`` mapping (None: defaults); ``ValueError`` naming a bad one."""
        if section is None:
            return cls()
        if not isinstance(section, dict):
            raise ValueError(f"curriculum must be a mapping of {sorted(cls.__dataclass_fields__)}, not {section!r}")
        unknown = set(section) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"curriculum: unknown keys {sorted(unknown)}; accepted: "
                             f"{sorted(cls.__dataclass_fields__)}")
        episodes = section.get("episodes")
        if episodes is not None:
            if (not isinstance(episodes, list | tuple) or len(episodes) != len(STAGE_ZETAS)
                    or not all(isinstance(e, int) and e >= 1 for e in episodes)):
                raise ValueError(f"curriculum.episodes={episodes!r} must be {len(STAGE_ZETAS)} whole numbers >= 1 "
                                 "(one per stage)")
            episodes = tuple(episodes)
        options = cls(episodes=episodes, **{k: v for k, v in section.items() if k != "episodes"})
        if not isinstance(options.keep_replay_buffer, bool):
            raise ValueError(f"curriculum.keep_replay_buffer={options.keep_replay_buffer!r} must be true or false")
        if options.stage_warmup not in STAGE_WARMUPS:
            raise ValueError(f"curriculum.stage_warmup={options.stage_warmup!r} must be one of {STAGE_WARMUPS}")
        p = options.replay_earlier_zetas
        if isinstance(p, bool) or not isinstance(p, int | float) or not 0.0 <= p <= 1.0:
            raise ValueError(f"curriculum.replay_earlier_zetas={p!r} must be a probability in [0, 1]")
        return options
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
    episodes: int | tuple[int, ...] | None = None
    """training episodes per stage, or one number per stage 1-4; None: the config's ``curriculum.episodes``,
    else the paper's 10K"""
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
        if self.episodes is None:
            return PAPER_EPISODES_PER_STAGE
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
        if self.episodes is not None and not isinstance(self.episodes, int):
            if len(self.episodes) != len(STAGE_ZETAS):
                raise ValueError(f"episodes={self.episodes!r} must be one number, or one per stage "
                                 f"({len(STAGE_ZETAS)} numbers)")
        counts = [] if self.episodes is None else [self.episodes] if isinstance(self.episodes, int) \
            else list(self.episodes)
        if any(int(n) != n or n < 1 for n in counts):
            raise ValueError(f"episodes={self.episodes!r} must be at least 1 (per stage)")
        for name in ("checkpoint_every", "snapshot_every", "eval_every", "eval_episodes"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be >= 0")
        if "zeta" in self.env_overrides:
            raise ValueError(stage_zeta_message(self.env_overrides["zeta"]))
        if self.env_overrides:
            from sb3_plume.envs import PlumeTrackingEnv
            from sb3_plume.envs.plume_tracking import unknown_keywords_message

            known = set(inspect.signature(PlumeTrackingEnv.__init__).parameters) - {"self", "unknown", "render_mode"}
            unknown = {key: None for key in set(self.env_overrides) - known}
            if unknown:
                raise ValueError(f"{unknown_keywords_message(unknown)}; accepted: {', '.join(sorted(known))}")
        if self.init_from is not None:
            from sb3_plume import pretrained

            source = Path(pretrained.resolve(self.init_from))
            if not source.exists():
                shipped = ", ".join(pretrained.available())
                raise ValueError(f"init_from={self.init_from!r}: {str(source)!r} does not exist; give a saved "
                                 f"model .zip, an export folder or pretrained:NAME ({shipped})")
        if not 0.0 <= self.warmup_fraction <= 1.0:
            raise ValueError(f"warmup_fraction={self.warmup_fraction!r} must be between 0 and 1")


def stage_zeta_message(zeta: Any) -> str:
    """Why an env keyword ``zeta`` cannot be set for ``sb3_plume train``: each curriculum stage sets its own."""
    from sb3_plume.simulator.config import ZETA_MAX

    stages = ", ".join(f"--stage {k}: zeta={z:g}" for k, z in enumerate(STAGE_ZETAS, start=1))
    valid = isinstance(zeta, int | float) and not isinstance(zeta, bool) and 0.0 <= zeta <= ZETA_MAX
    bad = "" if valid else f"not a turbulence in [0, {ZETA_MAX:g}], and "
    return (f"env keyword zeta={zeta!r} (--env-kwarg): {bad}the curriculum stage sets zeta ({stages}); choose "
            f"the stage with --stage, or draw zeta per episode with --env-kwarg episodes.zeta_range=[LOW,HIGH] "
            f"(0 <= LOW <= HIGH <= {ZETA_MAX:g})")


def algorithm_class(algo: str) -> type:
    """The SB3 class of an algorithm name (imported lazily: rtd3 and RecurrentPPO are heavy)."""
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algo!r}; accepted: {', '.join(ALGORITHMS)}")
    module, name = ALGORITHMS[algo].split(":")
    return getattr(importlib.import_module(module), name)


def constructor_keywords(cls: type) -> set[str]:
    """The keyword arguments ``cls`` accepts, following ``**kwargs`` to the parent class's constructor (RDPG passes
    RecurrentTD3's on) less those the class fixes (its ``fixed_keywords``)."""
    names: set[str] = set()
    for klass in cls.__mro__:
        if "__init__" not in vars(klass):
            continue
        params = inspect.signature(klass.__init__).parameters.values()
        names |= {p.name for p in params if p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)}
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            break
    return names - set(getattr(cls, "fixed_keywords", {}))


def accepted_keys(algo: str) -> set[str]:
    """Keys a config for ``algo`` may hold: rl-zoo3's own plus the algorithm's constructor arguments."""
    return (constructor_keywords(algorithm_class(algo)) - RESERVED_ARGS) | ZOO_KEYS | TRAIN_ONLY_KEYS


#: A number in exponent notation without a dot (3e-4), which YAML 1.1 (PyYAML, rl-zoo3) leaves a string.
EXPONENT_NUMBER = re.compile(r"[+-]?\d+(\.\d*)?[eE][+-]?\d+")


#: The key of a config section that names the config it extends, a file beside it (``defaults: rtd3_recipe.yml``):
#: that file's section for the same env is the base, and this section's keys override it (``env_kwargs`` and its
#: config groups merge key by key, every other value, lists and ``curriculum`` included, is replaced whole).
DEFAULTS_KEY = "defaults"


def merge_sections(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """A config section ``override`` on top of ``base`` (see :data:`DEFAULTS_KEY`)."""
    from sb3_plume.envs.config import merge_env_kwargs

    merged = {**base, **override}
    if isinstance(base.get("env_kwargs"), dict) and isinstance(override.get("env_kwargs"), dict):
        merged["env_kwargs"] = merge_env_kwargs(base["env_kwargs"], override["env_kwargs"])
    return merged


def resolve_defaults(section: dict[str, Any], path: Path | str, env_id: str,
                     chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """``section`` (of the config file ``path``) on top of the configs its :data:`DEFAULTS_KEY` chain names."""
    path = Path(path).resolve()
    section = dict(section)
    base_name = section.pop(DEFAULTS_KEY, None)
    if base_name is None:
        return section
    base_path = (path.parent / str(base_name)).resolve()
    if base_path in (*chain, path):
        names = " -> ".join(p.name for p in (*chain, path, base_path))
        raise ValueError(f"{path}: {DEFAULTS_KEY}: {base_name!r} makes a cycle ({names})")
    return merge_sections(read_section(base_path, env_id, (*chain, path)), section)


def read_section(path: Path | str, env_id: str, chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """The hyperparameters of ``env_id`` in the rl-zoo3 YAML file ``path``, its ``defaults`` resolved."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"config file {str(path)!r} not found")
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict) or env_id not in data:
        found = sorted(data) if isinstance(data, dict) else type(data).__name__
        raise ValueError(f"{path}: no section for env {env_id!r} (found: {found}); rl-zoo3 files are keyed by env id")
    section = data[env_id] or {}
    if not isinstance(section, dict):
        raise ValueError(f"{path}: the section of {env_id!r} must be a mapping of hyperparameters")
    return resolve_defaults(section, path, env_id, chain)


def load_hyperparams(path: Path | str, algo: str, env_id: str = PLUME_TRACKING_ID) -> dict[str, Any]:
    """Read the hyperparameters of ``env_id`` from an rl-zoo3 YAML file and check every key.

    A section may extend another config (:data:`DEFAULTS_KEY`). Raises ``FileNotFoundError`` for a missing file and
    ``ValueError`` naming an unknown env id or key together with the accepted ones.
    """
    path = Path(path)
    hyperparams = read_section(path, env_id)
    accepted = accepted_keys(algo)
    for key in hyperparams:
        if key not in accepted:
            raise ValueError(f"{path}: unknown key {key!r} for algorithm {algo!r}; "
                             f"accepted: {', '.join(sorted(accepted))}")
    if "policy" not in hyperparams:
        raise ValueError(f"{path}: missing key 'policy'")
    for key, value in hyperparams.items():
        # YAML 1.1 (PyYAML, rl-zoo3) reads 3e-4 as a string; SB3 would fail deep inside with an assertion.
        if isinstance(value, str) and EXPONENT_NUMBER.fullmatch(value.strip()):
            raise ValueError(f"{path}: {key}: {value!r} is read by YAML as a string, not a number; "
                             f"write {float(value)!r} or !!float {value}")
    if "env_wrapper" in hyperparams:
        from sb3_plume.envs.wrappers.stack import parse_wrapper_stack

        try:
            parse_wrapper_stack(hyperparams["env_wrapper"])
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from exc
    if ("noise_type" in hyperparams) != ("noise_std" in hyperparams):
        raise ValueError(f"{path}: 'noise_type' and 'noise_std' go together")
    try:
        options = CurriculumOptions.from_config(hyperparams.get("curriculum"))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: {exc}") from exc
    if options.stage_warmup == "policy" and algo not in ("rtd3", "rdpg"):
        raise ValueError(f"{path}: curriculum.stage_warmup 'policy' needs a recurrent off-policy algorithm (rtd3, "
                         f"rdpg), not {algo!r}")
    if options.keep_replay_buffer and algo == "ppo_lstm":
        raise ValueError(f"{path}: curriculum.keep_replay_buffer needs an off-policy algorithm, not {algo!r}")
    return hyperparams


def algo_from_config(path: Path | str) -> str | None:
    """The algorithm a config file is named after (``rtd3.yml`` -> ``"rtd3"``), or None."""
    stem = Path(path).stem
    return stem if stem in ALGORITHMS else None
