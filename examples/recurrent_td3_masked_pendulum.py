"""RecurrentTD3 on an env of your own: Pendulum with its angular velocity hidden (a POMDP).

Without memory the velocity cannot be known; the LSTM recovers it from the history of observations
and actions. Any Gymnasium env with a Box action works the same way.

    python examples/recurrent_td3_masked_pendulum.py --steps 20000
"""

import argparse

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_plume import RecurrentTD3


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
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)

    env = HideVelocity(gym.make("Pendulum-v1"))
    model = RecurrentTD3("MlpLstmPolicy", env, batch_size=16, learning_starts=2_000, seed=args.seed, verbose=1,
                         policy_kwargs=dict(rnn_hidden_size=64, net_arch=[64, 64]))
    model.learn(args.steps, progress_bar=True)
    mean, std = evaluate_policy(model, model.get_env(), n_eval_episodes=10)  # the LSTM state is threaded through
    print(f"mean return over 10 episodes: {mean:.1f} +- {std:.1f}")


if __name__ == "__main__":
    main()
