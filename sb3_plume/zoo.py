"""Train or replay sb3_plume agents with rl-zoo3 itself: ``python -m sb3_plume.zoo train|enjoy ...``.

rl-zoo3 keeps its algorithms in the plain dict ``rl_zoo3.utils.ALGOS``; this entry point adds
``rtd3`` (:class:`~sb3_plume.recurrent_td3.RecurrentTD3`) and ``rdpg`` (:class:`~sb3_plume.recurrent_td3.RDPG`)
to it and then calls rl-zoo3's own ``train()`` or ``enjoy()`` with the remaining arguments. Defaults
filled in when absent: ``--env sb3_plume/PlumeTracking-v0``, ``--gym-packages sb3_plume`` and
``--conf-file zoo_configs/<algo>.yml``. Example::

    python -m sb3_plume.zoo train --algo rtd3 -n 20000 --seed 0 -f logs/

rl-zoo3 trains one run at the ``zeta`` of the config's ``env_kwargs``; the curriculum is ``sb3_plume train``.
A config with ``n_envs > 1`` for the plume env gets the batched :class:`~sb3_plume.envs.PlumeTrackingVecEnv`
(under a ``VecMonitor``) instead of rl-zoo3's ``DummyVecEnv`` of single envs, as ``sb3_plume train`` does, with the
vector twins of the config's ``env_wrapper`` (rl-zoo3 applies the gymnasium wrappers to single envs itself).
rl-zoo3 reads its run folders with an unsafe YAML loader: never load run folders from strangers.
"""

from __future__ import annotations

import sys
from pathlib import Path

from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.experiments.settings import CONFIG_DIR

COMMANDS = ("train", "enjoy")


def register_algorithms() -> dict:
    """Add ``rtd3`` and ``rdpg`` to rl-zoo3's ``ALGOS`` (idempotent) and return the dict."""
    from rl_zoo3.utils import ALGOS

    from sb3_plume.recurrent_td3 import RDPG, RecurrentTD3

    ALGOS["rtd3"] = RecurrentTD3
    ALGOS["rdpg"] = RDPG
    _batch_plume_envs()
    _drop_train_only_keys()
    _search_spaces()
    return ALGOS


def _search_spaces() -> None:
    """Give rl-zoo3's ``--optimize`` a sampler for each added algorithm with a shipped search space.

    rl-zoo3 keeps its samplers in the dicts ``HYPERPARAMS_SAMPLER`` (trial -> constructor kwargs) and
    ``HYPERPARAMS_CONVERTER`` (a stored trial's params -> kwargs, for ``--trial-id``); the space is the
    same YAML ``sb3_plume sweep --optimize`` samples from, and its values are constructor arguments as they are.
    """
    import functools

    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER

    from sb3_plume.experiments.search_space import default_search_space, load_search_space

    for algo in ("rtd3", "rdpg"):
        if default_search_space(algo).is_file():
            space = load_search_space(default_search_space(algo), algo)
            HYPERPARAMS_SAMPLER[algo] = functools.partial(_sample, space=space)
            HYPERPARAMS_CONVERTER[algo] = dict


def _sample(trial, n_actions: int, n_envs: int, additional_args: dict, space: dict) -> dict:
    from sb3_plume.experiments.search_space import suggest

    return suggest(trial, space)


def _drop_train_only_keys() -> None:
    """Make rl-zoo3 read a config as ``sb3_plume train`` does: the configs a section extends (``defaults:``) below it,
    and without the keys only ``sb3_plume train`` reads (``curriculum``), which rl-zoo3 would pass to the algorithm's
    constructor (idempotent)."""
    from collections import OrderedDict
    from pathlib import Path

    import rl_zoo3.exp_manager as exp_manager

    from sb3_plume.experiments.settings import DEFAULTS_KEY, TRAIN_ONLY_KEYS, resolve_defaults

    manager = exp_manager.ExperimentManager
    if getattr(manager.read_hyperparameters, "_sb3_plume", False):
        return
    original = manager.read_hyperparameters

    def read_hyperparameters(self):
        hyperparams, saved = original(self)
        if DEFAULTS_KEY in hyperparams:
            # The section as rl-zoo3 read it (command-line overrides included) on top of the configs it extends.
            hyperparams = resolve_defaults(hyperparams, Path(self.config), self.env_name.gym_id)
            saved = OrderedDict((key, hyperparams[key]) for key in sorted(hyperparams))
        # rl-zoo3 turns env_wrapper into a wrapper of single envs; the batched env gets the vector twins from this.
        self._sb3_plume_env_wrapper = hyperparams.get("env_wrapper")
        return {k: v for k, v in hyperparams.items() if k not in TRAIN_ONLY_KEYS}, saved

    read_hyperparameters._sb3_plume = True  # type: ignore[attr-defined]
    manager.read_hyperparameters = read_hyperparameters


def _batch_plume_envs() -> None:
    """Make rl-zoo3 build several plume envs as one PlumeTrackingVecEnv (idempotent)."""
    import os

    import rl_zoo3.exp_manager as exp_manager

    manager = exp_manager.ExperimentManager
    if getattr(manager.create_envs, "_sb3_plume", False):
        return
    original = manager.create_envs

    def create_envs(self, n_envs: int, eval_env: bool = False, no_log: bool = False):
        if self.env_name.gym_id != PLUME_TRACKING_ID or n_envs == 1:
            return original(self, n_envs, eval_env, no_log)
        from stable_baselines3.common.vec_env import VecMonitor

        from sb3_plume.envs import PlumeTrackingVecEnv
        from sb3_plume.envs.wrappers import apply_wrappers

        def batched(env_id, n_envs: int = 1, seed: int | None = None, env_kwargs=None, monitor_dir=None, **_):
            env = PlumeTrackingVecEnv(n_envs, **(env_kwargs or {}))
            env.seed(seed)
            # rl-zoo3's wrapper_class wraps single envs: the batched env gets the vector twins of env_wrapper.
            env = apply_wrappers(env, getattr(self, "_sb3_plume_env_wrapper", None))
            return VecMonitor(env, None if monitor_dir is None else os.path.join(monitor_dir, "batched"))

        make_vec_env = exp_manager.make_vec_env
        exp_manager.make_vec_env = batched  # rl-zoo3's create_envs calls it by this module-level name
        try:
            return original(self, n_envs, eval_env, no_log)
        finally:
            exp_manager.make_vec_env = make_vec_env

    create_envs._sb3_plume = True  # type: ignore[attr-defined]
    manager.create_envs = create_envs


def _has(args: list[str], *flags: str) -> bool:
    return any(a == f or a.startswith(f + "=") for a in args for f in flags)


def zoo_arguments(command: str, args: list[str]) -> list[str]:
    """``args`` with this package's defaults for env, gym packages and (for train) the config file."""
    args = list(args)
    if not _has(args, "--env"):
        args += ["--env", PLUME_TRACKING_ID]
    if not _has(args, "--gym-packages"):
        args += ["--gym-packages", "sb3_plume"]
    if command == "train" and not _has(args, "--conf-file", "-conf", "--conf"):
        algo = next((args[i + 1] for i, a in enumerate(args[:-1]) if a == "--algo"), "ppo")
        config = CONFIG_DIR / f"{algo}.yml"
        if config.is_file():
            args += ["--conf-file", str(config)]
    return args


def _option(args: list[str], *flags: str) -> str | None:
    """The value of the last of ``flags`` in ``args`` (``--flag VALUE`` or ``--flag=VALUE``), or None."""
    value = None
    for i, arg in enumerate(args):
        for flag in flags:
            if arg == flag and i + 1 < len(args):
                value = args[i + 1]
            elif arg.startswith(flag + "="):
                value = arg.split("=", 1)[1]
    return value


def missing_section(args: list[str]) -> str | None:
    """Why rl-zoo3 would fail to find the env's hyperparameters in the config it reads, in one line (None: it finds
    them). rl-zoo3 itself raises a traceback deep inside its experiment manager."""
    import yaml

    config, env_id = _option(args, "--conf-file", "-conf", "--conf"), _option(args, "--env")
    algo = _option(args, "--algo") or "ppo"
    if config is None or env_id is None or not config.endswith((".yml", ".yaml")) or not Path(config).is_file():
        return None
    sections = yaml.safe_load(Path(config).read_text()) or {}
    if env_id in sections or "default" in sections:
        return None
    return (f"{config} has no hyperparameters for {algo} on {env_id} (it has: {', '.join(sorted(sections))}); "
            f"add a section '{env_id}:' to it, or pass a config that has one with -conf FILE")


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in COMMANDS:
        print(f"usage: python -m sb3_plume.zoo {{{','.join(COMMANDS)}}} [rl-zoo3 arguments]", file=sys.stderr)
        return 2
    command, rest = argv[0], argv[1:]
    try:
        import rl_zoo3  # noqa: F401
    except ImportError as exc:
        raise ValueError("rl-zoo3 is not installed: pip install 'sb3_plume[zoo]'") from exc
    register_algorithms()
    args = zoo_arguments(command, rest)
    problem = missing_section(args) if command == "train" else None
    if problem is not None:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    saved = sys.argv
    sys.argv = [f"rl_zoo3 {command}", *args]
    try:
        if command == "train":
            from rl_zoo3.train import train

            train()
        else:
            from rl_zoo3.enjoy import enjoy

            enjoy()
    finally:
        sys.argv = saved
    return 0


if __name__ == "__main__":
    sys.exit(main())
