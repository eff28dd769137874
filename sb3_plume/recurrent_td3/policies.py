"""Policy aliases of RecurrentTD3 / RDPG, as sb3-contrib names its recurrent policies."""

from sb3_plume.recurrent_td3.recurrent_policy import RecurrentTD3Policy

MlpLstmPolicy = RecurrentTD3Policy

__all__ = ["MlpLstmPolicy", "RecurrentTD3Policy"]
