"""Recurrent TD3 and RDPG as Stable-Baselines3 algorithms, with an episodic replay buffer."""

from sb3_plume.recurrent_td3.buffers import EpisodicReplayBuffer
from sb3_plume.recurrent_td3.export import export_policy, load_exported_policy
from sb3_plume.recurrent_td3.policies import MlpLstmPolicy, RecurrentTD3Policy
from sb3_plume.recurrent_td3.rdpg import RDPG
from sb3_plume.recurrent_td3.recurrent_td3 import RecurrentTD3

__all__ = [
    "RDPG",
    "EpisodicReplayBuffer",
    "MlpLstmPolicy",
    "RecurrentTD3",
    "RecurrentTD3Policy",
    "export_policy",
    "load_exported_policy",
]
