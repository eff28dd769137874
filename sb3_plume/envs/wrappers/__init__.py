"""Research aids around the paper's task, each a gymnasium wrapper with its vector twin for
:class:`~sb3_plume.envs.PlumeTrackingVecEnv`; the twins share one array function.

- observations: :class:`ObservePosition`, :class:`LogDelta`, :class:`ObserveWindSpread`,
  :class:`WindFrameObservation` (the observation in the measured mean wind's frame)
- control: :class:`ResidualControl` (a riding hand-coded navigator that the agent corrects, with its gates)
- critic: :class:`PrivilegedState` (``info["privileged_state"]`` for an asymmetric critic)
- reward: :class:`DistanceShaping` (potential-based)

A stack of them is data (:mod:`sb3_plume.envs.wrappers.stack`), recorded with each agent and rebuilt by the
evaluation.
"""

from sb3_plume.envs.wrappers.log_delta import LogDelta, VecLogDelta
from sb3_plume.envs.wrappers.position import ObservePosition, VecObservePosition
from sb3_plume.envs.wrappers.privileged import (
    PRIVILEGED_STATE_DIM,
    PRIVILEGED_STATE_NAMES,
    PrivilegedState,
    VecPrivilegedState,
)
from sb3_plume.envs.wrappers.residual import ResidualControl, VecResidualControl
from sb3_plume.envs.wrappers.shaping import DistanceShaping, VecDistanceShaping
from sb3_plume.envs.wrappers.stack import apply_wrappers, parse_wrapper_stack, recorded_stack
from sb3_plume.envs.wrappers.wind_frame import VecWindFrameObservation, WindFrameObservation
from sb3_plume.envs.wrappers.wind_spread import ObserveWindSpread, VecObserveWindSpread

__all__ = [
    "PRIVILEGED_STATE_DIM", "PRIVILEGED_STATE_NAMES", "DistanceShaping", "LogDelta",
    "ObservePosition", "ObserveWindSpread", "PrivilegedState", "ResidualControl", "VecDistanceShaping",
    "VecLogDelta", "VecObservePosition", "VecObserveWindSpread", "VecPrivilegedState", "VecResidualControl",
    "VecWindFrameObservation", "WindFrameObservation", "apply_wrappers", "parse_wrapper_stack", "recorded_stack",
]
