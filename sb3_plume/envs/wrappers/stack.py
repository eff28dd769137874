"""A wrapper stack as data, rl-zoo3's ``env_wrapper`` format, and the env keywords a policy needs.

An agent records the aids it was trained with as ``{"env_wrapper": [{"sb3_plume.envs.wrappers.Name": {kwargs}},
...], "env_kwargs": {...}}`` (innermost wrapper first); :func:`apply_wrappers` rebuilds that stack on a
:class:`~sb3_plume.envs.PlumeTrackingEnv` with the gymnasium wrappers, or on a
:class:`~sb3_plume.envs.PlumeTrackingVecEnv` with their vector twins. :func:`stack_from_observation_env_kwargs` maps
the record of earlier versions (``observation_env_kwargs``) onto this form.
"""

from __future__ import annotations

import importlib
import inspect
from typing import Any

#: The module whose classes a stack names.
MODULE = "sb3_plume.envs.wrappers"
#: Each aid's gymnasium wrapper and its vector twin, by class name (in the module :data:`MODULE`).
TWINS = {
    "ObservePosition": "VecObservePosition",
    "LogDelta": "VecLogDelta",
    "ObserveWindSpread": "VecObserveWindSpread",
    "WindFrameObservation": "VecWindFrameObservation",
    "ResidualControl": "VecResidualControl",
    "PrivilegedState": "VecPrivilegedState",
    "DistanceShaping": "VecDistanceShaping",
}
#: Env keywords a policy may need recorded beside its wrappers.
POLICY_ENV_KEYWORDS = ("zigzag_presearch", "sensor")


def _short_name(name: str) -> str:
    short = name[len(MODULE) + 1:] if name.startswith(MODULE + ".") else None
    if short not in TWINS:
        accepted = ", ".join(f"{MODULE}.{n}" for n in TWINS)
        raise ValueError(f"env_wrapper: unknown wrapper {name!r}; accepted: {accepted}")
    return short


def parse_wrapper_stack(spec: Any) -> list[dict[str, dict[str, Any]]]:
    """``spec`` (None, or a list of ``"module.Class"`` strings and ``{"module.Class": kwargs}`` mappings, as in an
    rl-zoo3 config) as ``[{"module.Class": kwargs}, ...]``, each name and its keywords checked (``ValueError``, one
    line, on a bad one)."""
    if spec is None:
        return []
    if isinstance(spec, (str, dict)):
        spec = [spec]
    if not isinstance(spec, (list, tuple)):
        raise ValueError(f"env_wrapper={spec!r} must be a list of 'module.Class' or {{'module.Class': kwargs}}")
    stack = []
    for entry in spec:
        if isinstance(entry, str):
            name, kwargs = entry, {}
        elif isinstance(entry, dict) and len(entry) == 1:
            (name, kwargs), = entry.items()
            kwargs = dict(kwargs or {})
        else:
            raise ValueError(f"env_wrapper entry {entry!r} must be 'module.Class' or {{'module.Class': kwargs}}")
        cls = wrapper_class(name, vector=False)
        try:
            inspect.signature(cls).bind(None, **kwargs)
        except TypeError as exc:
            accepted = [p for p in inspect.signature(cls).parameters if p != "env"]
            raise ValueError(f"env_wrapper {name}: {exc} (accepted keywords: {', '.join(accepted) or 'none'})") \
                from None
        stack.append({f"{MODULE}.{_short_name(name)}": kwargs})
    return stack


def wrapper_class(name: str, vector: bool) -> type:
    """The class a stack entry ``name`` stands for: the gymnasium wrapper, or its vector twin."""
    short = _short_name(name)
    return getattr(importlib.import_module(MODULE), TWINS[short] if vector else short)


def wrapper_names(stack: list[dict[str, dict[str, Any]]]) -> list[str]:
    """The short class names of a parsed stack, innermost first."""
    return [_short_name(next(iter(entry))) for entry in stack]


def apply_wrappers(env: Any, spec: Any) -> Any:
    """``env`` wrapped in the stack ``spec`` (innermost first): gymnasium wrappers on a gym env, their vector twins
    on a VecEnv."""
    from stable_baselines3.common.vec_env import VecEnv

    vector = isinstance(env, VecEnv)
    for entry in parse_wrapper_stack(spec):
        (name, kwargs), = entry.items()
        try:
            env = wrapper_class(name, vector)(env, **kwargs)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"env_wrapper {name}: {exc}") from exc
    return env


def stack_from_observation_env_kwargs(recorded: dict[str, Any]) -> dict[str, Any]:
    """The record of earlier versions (``observation_env_kwargs``: env keywords that shaped the observation) as
    ``{"env_wrapper": [...], "env_kwargs": {...}}``: the one place that knows the old keywords.

    In the old env the observation appended the position, then the wind spread, then the residual's navigator action,
    and ``delta_encoding="log"`` used the env's ``delta_max``: the stack is built in that order.
    """
    old = dict(recorded)
    wrappers: list[dict[str, dict[str, Any]]] = []
    env_kwargs: dict[str, Any] = {}
    sensor = {key: old.pop(key) for key in ("wind_obs_max",) if key in old}
    delta_max = old.pop("delta_max", None)
    encoding = old.pop("delta_encoding", "linear")
    if old.pop("observe_position", False):
        wrappers.append({f"{MODULE}.ObservePosition": {}})
    if old.pop("observe_wind_spread", False):
        wrappers.append({f"{MODULE}.ObserveWindSpread": {}})
    if encoding == "log":
        wrappers.append({f"{MODULE}.LogDelta": {} if delta_max is None else {"delta_max": delta_max}})
    elif delta_max is not None:
        sensor["delta_max"] = delta_max
    residual = {"navigator": old.pop("residual_to", None),
                "after_detection": old.pop("residual_after_detection", False),
                "wall_margin": old.pop("residual_wall_margin", 0.0), "delay": old.pop("residual_delay", 0.0)}
    if residual["navigator"] is not None:
        wrappers.append({f"{MODULE}.ResidualControl": {k: v for k, v in residual.items() if v or k == "navigator"}})
    if "zigzag_presearch" in old:
        env_kwargs["zigzag_presearch"] = bool(old.pop("zigzag_presearch"))
    if sensor:
        env_kwargs["sensor"] = sensor
    if old:
        raise ValueError(f"observation_env_kwargs: unknown keyword(s) {sorted(old)}")
    return {"env_wrapper": wrappers, "env_kwargs": env_kwargs}


def recorded_stack(record: dict[str, Any]) -> dict[str, Any]:
    """A model's or manifest's record (``env_wrapper``/``env_kwargs``, or the old ``observation_env_kwargs``) as
    ``{"env_wrapper": [...], "env_kwargs": {...}}``, checked."""
    if "observation_env_kwargs" in record:
        return stack_from_observation_env_kwargs(record["observation_env_kwargs"] or {})
    env_kwargs = dict(record.get("env_kwargs") or {})
    unknown = sorted(set(env_kwargs) - set(POLICY_ENV_KEYWORDS))
    if unknown:
        raise ValueError(f"env_kwargs of a policy: unknown keyword(s) {unknown}; accepted: {list(POLICY_ENV_KEYWORDS)}")
    return {"env_wrapper": parse_wrapper_stack(record.get("env_wrapper")), "env_kwargs": env_kwargs}


#: Wrappers that change what the policy observes or what its action means: they travel with a trained agent. The
#: others (privileged state, shaping) only change what a learner is given in training.
POLICY_WRAPPERS = ("ObservePosition", "LogDelta", "ObserveWindSpread", "WindFrameObservation", "ResidualControl")
#: Sensor fields that change what an observation means.
POLICY_SENSOR_FIELDS = ("delta_max", "wind_obs_max")


def policy_stack(env_wrapper: Any, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """What a policy trained on ``env_wrapper`` around an env of ``env_kwargs`` needs at test time, as
    ``{"env_wrapper": [...], "env_kwargs": {...}}``: its observation and control wrappers, the pre-search setting
    and the sensor fields that scale the observation."""
    wrappers = [entry for entry in parse_wrapper_stack(env_wrapper)
                if _short_name(next(iter(entry))) in POLICY_WRAPPERS]
    kept: dict[str, Any] = {}
    if "zigzag_presearch" in env_kwargs:
        kept["zigzag_presearch"] = bool(env_kwargs["zigzag_presearch"])
    sensor = env_kwargs.get("sensor") or {}
    sensor = {k: getattr(sensor, k) for k in POLICY_SENSOR_FIELDS} if not isinstance(sensor, dict) else \
        {k: sensor[k] for k in POLICY_SENSOR_FIELDS if k in sensor}
    if sensor:
        kept["sensor"] = sensor
    return {"env_wrapper": wrappers, "env_kwargs": kept}


def model_stack(source: Any) -> dict[str, Any] | None:
    """What a model recorded (its ``env_stack``, or the ``observation_env_kwargs`` of earlier versions), as
    ``{"env_wrapper": [...], "env_kwargs": {...}}``; ``source`` is the model (or policy) or a saved model's data
    dict. None when it recorded nothing."""
    get = source.get if isinstance(source, dict) else lambda key: getattr(source, key, None)
    if get("env_stack") is not None:
        return recorded_stack(get("env_stack"))
    if get("observation_env_kwargs") is not None:
        return stack_from_observation_env_kwargs(get("observation_env_kwargs"))
    return None
