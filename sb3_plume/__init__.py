"""sb3_plume: odour source localization with recurrent TD3 as a Stable-Baselines3 plugin.

Importing the package registers the Gymnasium env ``sb3_plume/PlumeTracking-v0``. The learning side
(``RecurrentTD3``, ``RDPG``, policies, exports) is imported on first use (PEP 562), so that
``import sb3_plume`` and ``gym.make(...)`` do not import torch or Stable-Baselines3.
"""

from importlib import import_module
from importlib.metadata import PackageNotFoundError, version
from typing import Any

try:
    __version__ = version("sb3_plume")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0"

from sb3_plume.envs import register_envs

register_envs()

#: Public names served lazily: name -> module that defines it.
_LAZY = {
    "RDPG": "sb3_plume.recurrent_td3",
    "EpisodicReplayBuffer": "sb3_plume.recurrent_td3",
    "MlpLstmPolicy": "sb3_plume.recurrent_td3",
    "RecurrentTD3": "sb3_plume.recurrent_td3",
    "RecurrentTD3Policy": "sb3_plume.recurrent_td3",
    "export_policy": "sb3_plume.recurrent_td3",
    "load_exported_policy": "sb3_plume.recurrent_td3",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name]), name)
        globals()[name] = value  # later lookups skip this function
        return value
    raise AttributeError(f"module 'sb3_plume' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_LAZY])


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
