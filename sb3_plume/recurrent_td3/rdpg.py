"""RDPG: recurrent DDPG, RecurrentTD3 without TD3's additions (as SB3 builds DDPG from TD3)."""

from __future__ import annotations

from typing import Any, ClassVar

from stable_baselines3.common.type_aliases import GymEnv

from sb3_plume.recurrent_td3.recurrent_policy import RecurrentTD3Policy
from sb3_plume.recurrent_td3.recurrent_td3 import RecurrentTD3


class RDPG(RecurrentTD3):
    """
    Recurrent Deterministic Policy Gradient: one recurrent critic, no target policy smoothing and an actor update
    after every critic update.

    Heess et al. 2015, "Memory-based control with recurrent neural networks", https://arxiv.org/abs/1512.04455,
    here with the two-branch networks of "Robotic Odor Source Localization via End-to-End Recurrent Deep
    Reinforcement Learning". Every keyword is RecurrentTD3's except those in ``fixed_keywords``.

    :param policy: The policy model to use (``"MlpLstmPolicy"`` or a ``RecurrentTD3Policy`` subclass)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param kwargs: RecurrentTD3's keyword arguments (``policy_kwargs`` gets ``n_critics=1`` unless it names one)
    """

    #: TD3's additions to DDPG, fixed off: no delay, no target policy smoothing.
    fixed_keywords: ClassVar[dict[str, Any]] = {"policy_delay": 1, "target_policy_noise": 0.0, "target_noise_clip": 0.0}

    def __init__(self, policy: str | type[RecurrentTD3Policy], env: GymEnv | str, **kwargs: Any):
        fixed = sorted(set(kwargs) & set(self.fixed_keywords))
        if fixed:
            raise ValueError(f"RDPG fixes {', '.join(f'{k}={self.fixed_keywords[k]!r}' for k in fixed)}; "
                             "use RecurrentTD3 to set them")
        init_setup_model = kwargs.pop("_init_setup_model", True)
        super().__init__(policy, env, **kwargs, **self.fixed_keywords, _init_setup_model=False)
        if "n_critics" not in self.policy_kwargs:
            # A copy: SB3 keeps the caller's dict, which may be shared with other models (e.g. a RecurrentTD3).
            self.policy_kwargs = {**self.policy_kwargs, "n_critics": 1}
        if init_setup_model:
            self._setup_model()
