"""Policy adapters: one interface through which the evaluation drives every method.

A :class:`Policy` is reset with the first ``(obs, info)`` of an episode and returns one env action per
step from the latest ``(obs, info)``. Hand-coded navigators read ``info`` (never ``info["source"]``);
Stable-Baselines3 models read ``obs`` and, when recurrent, carry their hidden state between steps.
:class:`PolicySpec` names a method in plain data, so worker processes can build their own copy.
"""

from __future__ import annotations

import inspect
import json
import pickle
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from sb3_plume import pretrained
from sb3_plume.envs.wrappers.stack import model_stack, recorded_stack
from sb3_plume.navigators import NAVIGATOR_CLASSES, build_navigator
from sb3_plume.navigators.base import sensed

#: Hand-coded navigators by CLI name.
NAVIGATOR_METHODS = tuple(NAVIGATOR_CLASSES)
#: Trained models by CLI name; they need ``--model`` unless an agent of the method ships
#: (:data:`sb3_plume.pretrained.DEFAULT_AGENTS`). ``rtd3``, ``rtd3-residual`` and ``dagger`` all load a RecurrentTD3
#: model and act alike; the name says how it was trained, and so which shipped agent is its default and how its
#: table row is labelled: ``rtd3`` end to end by RL, ``rtd3-residual`` by RL as a correction of a hand-coded
#: navigator that rides along (its env's ``ResidualControl`` wrapper), ``dagger`` by imitation
#: (:mod:`sb3_plume.imitation`), kept apart from the RL-trained ones.
MODEL_METHODS = ("rtd3", "rtd3-residual", "dagger", "td3", "rdpg", "ppo_lstm")
METHODS = NAVIGATOR_METHODS + MODEL_METHODS


class Policy(Protocol):
    """What the evaluation needs from a method."""

    #: Whether the env should zigzag until the first detection inside ``reset`` (the paper's protocol
    #: for learned policies); navigators run their own find-plume behaviour and see every step.
    zigzag_presearch: bool
    #: Optional attributes ``env_wrapper`` (the wrapper stack the policy needs, rl-zoo3 ``env_wrapper`` form) and
    #: ``env_kwargs`` (env keywords it needs, added to the protocol's).

    def reset(self, obs: np.ndarray, info: dict[str, Any]) -> None:
        """Start an episode."""

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        """Env action for the latest observation."""


class NavigatorPolicy:
    """A hand-coded :class:`~sb3_plume.navigators.Navigator` as a :class:`Policy`."""

    zigzag_presearch = False

    def __init__(self, navigator) -> None:
        self.navigator = navigator

    def reset(self, obs: np.ndarray, info: dict[str, Any]) -> None:
        self.navigator.reset(sensed(info))

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        return self.navigator.action(sensed(info))


class ModelPolicy:
    """A Stable-Baselines3 model as a :class:`Policy`, deterministic.

    If ``model.predict`` accepts ``state`` (sb3-contrib RecurrentPPO, RecurrentTD3), the hidden state and
    ``episode_start`` are threaded through as SB3's ``evaluate_policy`` does: ``state=None`` and
    ``episode_start=True`` on the first step of an episode.
    """

    zigzag_presearch = True

    def __init__(self, model) -> None:
        self.model = model
        self.recurrent = "state" in inspect.signature(model.predict).parameters
        # The wrappers and env keywords a model was trained with, recorded with it (env_stack: the sb3_plume
        # training commands and weights-only exports keep it; models of earlier versions their
        # observation_env_kwargs); a model without a record reads the bare env.
        stack = model_stack(model) or recorded_stack({})
        self.env_wrapper = stack["env_wrapper"]
        self.env_kwargs = dict(stack["env_kwargs"])
        # A model trained without the env's pre-search (zigzag_presearch False) searches for the plume itself.
        self.zigzag_presearch = bool(self.env_kwargs.pop("zigzag_presearch", True))
        space = getattr(model, "observation_space", None)
        self.observation_shape = None if space is None else tuple(space.shape)
        self._state = None
        self._episode_start = np.ones(1, dtype=bool)

    def reset(self, obs: np.ndarray, info: dict[str, Any]) -> None:
        self._state = None
        self._episode_start = np.ones(1, dtype=bool)

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        if self.recurrent:
            action, self._state = self.model.predict(obs, state=self._state, episode_start=self._episode_start,
                                                     deterministic=True)
            self._episode_start = np.zeros(1, dtype=bool)
        else:
            action, _ = self.model.predict(obs, deterministic=True)
        return np.asarray(action, dtype=np.float32).reshape(1)


@dataclass(frozen=True)
class PolicySpec:
    """A method in plain data.

    :param method: one of :data:`METHODS`
    :param model_path: saved model (``.zip``), weights-only export directory, or ``pretrained:NAME`` for a
        shipped agent, for model methods
    :param kwargs: constructor keyword arguments of the navigator (overriding its defaults)
    """

    method: str
    model_path: str | None = None
    kwargs: dict[str, Any] = field(default_factory=dict)

    def validate(self) -> None:
        """Raise ``ValueError``/``FileNotFoundError`` for an unknown method or a missing model."""
        if self.method not in METHODS:
            raise ValueError(f"unknown method {self.method!r}; choose one of {', '.join(METHODS)}")
        if self.method in MODEL_METHODS:
            if self.model_path is None:
                raise ValueError(f"method {self.method!r} needs --model PATH (a saved model); no shipped agent "
                                 f"of it is in sb3_plume.pretrained")
            path = pretrained.resolve(self.model_path)
            if not Path(path).exists() and not Path(path + ".zip").exists():
                raise FileNotFoundError(f"model file {self.model_path!r} does not exist")

    def check(self) -> None:
        """:meth:`validate`, then load the model once: a damaged model fails here (``ValueError`` naming it),
        before any trial or progress bar starts."""
        self.validate()
        if self.method in MODEL_METHODS:
            load_model(self.method, pretrained.resolve(str(self.model_path)))

    def build(self) -> Policy:
        """A fresh policy (loads the model, builds the navigator)."""
        self.validate()
        if self.method in MODEL_METHODS:
            return ModelPolicy(load_model(self.method, pretrained.resolve(str(self.model_path))))
        return NavigatorPolicy(build_navigator(self.method, **self.kwargs))


def _no_constant(name: str):
    raise ValueError(f"{name} is not an accepted value (numbers must be finite)")


def navigator_arguments(text: str, where: str, method: str) -> dict[str, Any]:
    """A hand-coded method's constructor arguments from a JSON object, checked by building it once.

    :param text: the JSON object, e.g. ``'{"wall_margin": 6}'`` (angles in rad)
    :param where: what to name in an error (the option or table row the text came from)
    :param method: one of :data:`NAVIGATOR_METHODS`
    """
    try:
        kwargs = json.loads(text, parse_constant=_no_constant)
    except ValueError as exc:  # JSONDecodeError is a ValueError, as is a NaN or Infinity
        raise ValueError(f"{where}: {text!r} is not a JSON object of {method} arguments ({exc})") from exc
    if not isinstance(kwargs, dict):
        raise ValueError(f"{where}: {text!r} is not a JSON object of {method} arguments")
    try:
        build_navigator(method, **kwargs)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{where}: {exc}") from exc
    return kwargs


def load_model(method: str, path: str):
    """Load a saved model with the class that matches ``method`` (imported lazily: torch is slow to import).

    A file that is not such a model (damaged, or of another kind) raises ``ValueError`` naming it.
    """
    import torch

    torch.set_num_threads(1)  # one process per core already; more threads only contend
    if method not in ("td3", "ppo_lstm") or Path(path).is_dir():
        try:
            import sb3_plume.recurrent_td3  # noqa: F401
        except ImportError as exc:
            raise ValueError(f"method {method!r} needs sb3_plume.recurrent_td3, which is not available: {exc}") from exc
    try:
        return _load_model(method, path)
    except (ValueError, OSError, RuntimeError, KeyError, TypeError, EOFError, pickle.UnpicklingError,
            zipfile.BadZipFile) as exc:
        # SB3 words a file that is no zip "Error: the file ... wasn't a zip-file": the CLI adds its own "error:".
        reason = str(exc).strip().splitlines()[0].removeprefix("Error: ") if str(exc).strip() else ""
        if isinstance(exc, pickle.UnpicklingError):  # torch's own words advise unpickling untrusted code
            reason = "its weights are damaged or not a torch state dict (torch.load: UnpicklingError)"
        elif not isinstance(exc, ValueError | OSError):
            reason = f"{type(exc).__name__}: {reason}".rstrip(": ")
        raise ValueError(f"model {path!r} cannot be loaded as a {method} model: {reason}") from exc


def _load_model(method: str, path: str):
    if method == "td3" and not Path(path).is_dir():
        from stable_baselines3 import TD3

        return TD3.load(path, device="cpu")
    if method == "ppo_lstm":
        from sb3_contrib import RecurrentPPO

        return RecurrentPPO.load(path, device="cpu")
    # A directory is a weights-only export (sb3_plume.recurrent_td3.export): the policy alone, no pickles.
    from sb3_plume.recurrent_td3 import RDPG, RecurrentTD3, load_exported_policy

    if Path(path).is_dir():
        return load_exported_policy(path, device="cpu")
    return (RDPG if method == "rdpg" else RecurrentTD3).load(path, device="cpu")
