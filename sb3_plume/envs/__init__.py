"""Gymnasium environments of sb3_plume."""

import gymnasium as gym

from sb3_plume.envs.plume_tracking import PlumeTrackingEnv
from sb3_plume.envs.task import PlumeTask, TaskConfig
from sb3_plume.envs.vec_env import PlumeTrackingVecEnv

PLUME_TRACKING_ID = "sb3_plume/PlumeTracking-v0"


def register_envs() -> None:
    """Register the package's envs with Gymnasium (idempotent; called on ``import sb3_plume``)."""
    if PLUME_TRACKING_ID not in gym.registry:
        gym.register(id=PLUME_TRACKING_ID, entry_point="sb3_plume.envs.plume_tracking:PlumeTrackingEnv")


__all__ = ["PLUME_TRACKING_ID", "PlumeTask", "PlumeTrackingEnv", "PlumeTrackingVecEnv", "TaskConfig", "register_envs"]
