"""sb3_plume: odour source localization with recurrent TD3 as a Stable-Baselines3 plugin.

Importing the package registers the Gymnasium env ``sb3_plume/PlumeTracking-v0``.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("sb3_plume")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0"

from sb3_plume.envs import register_envs

register_envs()

from sb3_plume.recurrent_td3 import (  # noqa: E402
    RDPG,
    EpisodicReplayBuffer,
    MlpLstmPolicy,
    RecurrentTD3,
    RecurrentTD3Policy,
    export_policy,
    load_exported_policy,
)

__all__ = [
    "RDPG",
    "EpisodicReplayBuffer",
    "MlpLstmPolicy",
    "RecurrentTD3",
    "RecurrentTD3Policy",
    "__version__",
    "export_policy",
    "load_exported_policy",
    "register_envs",
]
