# Memoryless TD3 with the settings of the RecurrentTD3 recipe (research/configs/rtd3_recipe.yml), so that the two
# compare at equal budget (`research/scripts/train_recipe.sh` stage budgets, 8,500 episodes): the same reward
# change, discount, exploration, batched collection and about 4 updates per collected episode, without the
# memory branch. Read by `sb3_plume train --algo td3 --config zoo_configs/td3_recipe.yml` and by rl-zoo3.
sb3_plume/PlumeTracking-v0:
  n_timesteps: !!float 1.5e6   # rl-zoo3 only
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=[128, 128])"   # td3.yml's networks
  env_kwargs:
    zeta: 2.0                  # stage 1; `sb3_plume train` sets 2, 3, 4, 5 per stage
    max_episode_seconds: 200
    timeout_is_terminal: true
    detection_reward: 0.1      # as the recipe (NOT the paper's +1): see rtd3_recipe.yml
  n_envs: 8                    # 8 robots stepped as one batch (PlumeTrackingVecEnv)
  train_freq: [16, "step"]     # every 16 batched steps = 128 transitions, about one episode ...
  gradient_steps: 4            # ... 4 gradient steps (the recipe's 4 per episode)
  batch_size: 1024             # transitions per update (the recipe: 64 windows x 48 loss steps = 3,072)
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  gamma: 0.95                  # as the recipe (NOT the paper's 0.9)
  tau: 0.01
  policy_delay: 1
  target_policy_noise: 0.111
  target_noise_clip: 0.111
  noise_type: normal
  noise_std: 0.111
  learning_starts: 145000      # rl-zoo3 only; `sb3_plume train` counts the warm-up in episodes
