"""Gymnasium environments of sb3_plume.

``PlumeTrackingVecEnv`` (a Stable-Baselines3 ``VecEnv``) is imported on first use, so that the env
alone does not import Stable-Baselines3 and torch.
"""

from typing import Any

import gymnasium as gym

from sb3_plume.envs.config import EpisodeDistribution, RobotConfig, SensorConfig, TaskConfig
from sb3_plume.envs.plume_tracking import PlumeTrackingEnv
from sb3_plume.envs.task import PlumeTask

PLUME_TRACKING_ID = "sb3_plume/PlumeTracking-v0"


def register_envs() -> None:
    """Register the package's envs with Gymnasium (idempotent; called on ``import sb3_plume``)."""
    if PLUME_TRACKING_ID not in gym.registry:
        gym.register(id=PLUME_TRACKING_ID, entry_point="sb3_plume.envs.plume_tracking:PlumeTrackingEnv")


def __getattr__(name: str) -> Any:
    if name == "PlumeTrackingVecEnv":
        from sb3_plume.envs.vec_env import PlumeTrackingVecEnv

        return PlumeTrackingVecEnv
    raise AttributeError(f"module 'sb3_plume.envs' has no attribute {name!r}")


__all__ = ["PLUME_TRACKING_ID", "EpisodeDistribution", "PlumeTask", "PlumeTrackingEnv", "PlumeTrackingVecEnv",
           "RobotConfig", "SensorConfig", "TaskConfig", "register_envs"]
