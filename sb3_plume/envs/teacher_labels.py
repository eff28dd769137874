"""A hand-coded navigator's action at every state a robot visits, for RL anchored to a teacher.

DAgger labels the student's own states with the navigator's action; RL fine-tuning can use the same labels as its
anchor, so that the actor is pulled towards the teacher (which is better than the student) rather than towards the
student it started from. The navigator rides along with each robot: it is reset with the episode's first ``info``
(after the pre-search, as in DAgger's rollouts and the evaluation) and fed every ``info`` the robot senses, so its
state follows the trajectory the agent executed. Its action at each step is appended to ``info["privileged_state"]``
as the component ``teacher_action``: the critic may read it (it is hidden from the actor like the rest of the
privileged state), and ``RecurrentTD3(anchor_to="teacher")`` pulls the actor towards it. Under the reflection
y -> -y the label changes sign, as the turn does (mirror augmentation: ``mirror_state`` ends with -1).

The same riding navigators are the base of a residual agent (the env's ``residual_to``): there the navigator's
action is added to the agent's and shown in the observation instead (:meth:`TeacherLabels.begin`,
:meth:`TeacherLabels.action`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sb3_plume.navigators import NAVIGATOR_CLASSES, build_navigator
from sb3_plume.navigators.base import sensed


def check_teacher(teacher: Any) -> dict[str, Any]:
    """``teacher`` as ``{"method": NAME, "kwargs": {...}}``, checked by building its navigator once.

    :param teacher: a mapping with ``method`` (a hand-coded navigator's CLI name, e.g. ``"surge-cast"``) and
        optional ``kwargs`` (its constructor arguments, angles in rad)
    """
    if not isinstance(teacher, dict) or set(teacher) - {"method", "kwargs"} or "method" not in teacher:
        raise ValueError(f"teacher={teacher!r} must be a mapping {{'method': NAME, 'kwargs': {{...}}}} with NAME one "
                         f"of {', '.join(NAVIGATOR_CLASSES)}")
    kwargs = teacher.get("kwargs") or {}
    if not isinstance(kwargs, dict):
        raise ValueError(f"teacher kwargs={kwargs!r} must be a mapping of navigator arguments")
    try:
        build_navigator(str(teacher["method"]), **kwargs)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"teacher={teacher!r}: {exc}") from exc
    return {"method": str(teacher["method"]), "kwargs": dict(kwargs)}


def residual_gates(task: Any, ids: np.ndarray, after_detection: bool, wall_margin: float = 0.0,
                   delay: float = 0.0) -> np.ndarray:
    """Per robot of ``ids`` (a :class:`~sb3_plume.envs.task.PlumeTask`'s), 1.0 where a residual agent's correction
    counts in the current state and 0.0 where its base navigator acts alone: before the episode's first detection
    when ``after_detection``; before it and in the first ``delay`` s of the episode; within ``wall_margin`` m of a
    wall."""
    gates = np.ones(len(ids), dtype=np.float32)
    if after_detection or delay > 0:
        detected = np.isfinite(task.time_since_detection(ids))
        gates *= detected if after_detection else detected | (task.time[ids] >= delay - 1e-9)
    if wall_margin > 0:
        gates *= task.wall_distance(ids) > wall_margin
    return gates


class TeacherLabels:
    """One navigator per robot, labelling each robot's states with the navigator's env action (in [-1, 1]).

    :param n: number of robots
    :param teacher: see :func:`check_teacher`
    :param x_range: the search area along x (m), known to the navigator
    :param y_range: the search area along y (m)
    """

    def __init__(self, n: int, teacher: dict[str, Any], x_range: tuple[float, float],
                 y_range: tuple[float, float]) -> None:
        self.teacher = check_teacher(teacher)
        kwargs = {"x_range": tuple(x_range), "y_range": tuple(y_range), **self.teacher["kwargs"]}
        self.navigators = [build_navigator(self.teacher["method"], **kwargs) for _ in range(int(n))]

    def start(self, i: int, info: dict[str, Any]) -> dict[str, Any]:
        """Reset robot ``i``'s navigator on its episode's first ``info``; that info, labelled."""
        self.navigators[i].reset(sensed(info))
        return self.label(i, info)

    def label(self, i: int, info: dict[str, Any]) -> dict[str, Any]:
        """``info`` with robot ``i``'s navigator action appended to its privileged state (the navigator steps)."""
        info["privileged_state"] = np.concatenate([info["privileged_state"], self.action(i, info)])
        return info

    def begin(self, i: int, info: dict[str, Any]) -> np.ndarray:
        """Reset robot ``i``'s navigator on its episode's first ``info``; its action there."""
        self.navigators[i].reset(sensed(info))
        return self.action(i, info)

    def action(self, i: int, info: dict[str, Any]) -> np.ndarray:
        """Robot ``i``'s navigator action for the state ``info`` describes, clipped to [-1, 1] (the navigator steps)."""
        action = np.asarray(self.navigators[i].action(sensed(info)), dtype=np.float32).reshape(-1)
        return np.clip(action, -1.0, 1.0)
