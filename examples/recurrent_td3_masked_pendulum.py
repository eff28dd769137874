"""RecurrentTD3 on an env of your own: Pendulum with its angular velocity hidden (a POMDP).

Without memory the velocity cannot be known; the LSTM recovers it from the history of observations
and actions. Any Gymnasium env with a Box action works the same way: start from ``POMDP_PRESET``.

    python examples/recurrent_td3_masked_pendulum.py            # 16K steps, ~10-15 min on one core

What a solved run looks like: the mean return of 10 evaluation episodes climbs from about -1200 to
-1500 (random play) to about -150 to -250 (the pendulum swung up and held); a memoryless agent on the
same observations stays far below. Measured runs are in ``docs/training.md``.
"""

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.noise import NormalActionNoise

from sb3_plume import RecurrentTD3

#: A starting point for RecurrentTD3 on a new POMDP (the levers of docs/training.md): one gradient step
#: per env step, 32-step training windows after an 8-step memory burn-in, no gradient clipping, bf16
#: recurrent passes where the machine computes bf16 natively, one LSTM shared by the twin critics.
POMDP_PRESET = dict(
    learning_rate=1e-3,
    gamma=0.98,
    batch_size=64,              # windows per update
    sequence_length=32,
    burn_in=8,
    train_freq=(1, "episode"),
    gradient_steps=-1,          # as many gradient steps as env steps collected
    learning_starts=1_000,
    reuse_critic_memory=True,
    autocast="auto",            # bf16 where the CPU (AMX, AVX-512-BF16) or GPU computes it natively, else fp32
    policy_kwargs=dict(features_dim=64, rnn_hidden_size=64, net_arch=[64, 64], share_critic_rnn=True,
                       max_grad_norm=None),
)


class HideVelocity(gym.ObservationWrapper):
    """Keep (cos theta, sin theta), drop theta-dot."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        low, high = env.observation_space.low[:2], env.observation_space.high[:2]
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return observation[:2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=16_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--evals", type=int, default=4, help="evaluations during training (10 episodes each)")
    args = parser.parse_args()
    torch.set_num_threads(1)

    env = HideVelocity(gym.make("Pendulum-v1"))
    noise = NormalActionNoise(np.zeros(1), 0.1 * np.ones(1))
    model = RecurrentTD3("MlpLstmPolicy", env, action_noise=noise, seed=args.seed, **POMDP_PRESET)
    started = time.perf_counter()
    for k in range(1, args.evals + 1):
        model.learn(args.steps * k // args.evals - model.num_timesteps, reset_num_timesteps=False)
        # evaluate_policy threads the LSTM state through each episode.
        mean, std = evaluate_policy(model, model.get_env(), n_eval_episodes=10)
        print(f"{model.num_timesteps:6d} steps, {time.perf_counter() - started:5.0f} s: "
              f"mean return over 10 episodes {mean:.1f} +- {std:.1f}", flush=True)
    print("solved (>= -300)" if mean >= -300 else "not solved yet (a solved pendulum scores about -150 to -250)")


if __name__ == "__main__":
    main()
