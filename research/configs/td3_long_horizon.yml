# TD3 as zoo_configs/td3.yml, with gamma = 0.99 instead of the paper's 0.9 (why: research/configs/rtd3_long_horizon.yml).
# SB3 TD3 (Fujimoto et al. 2018; the paper's memoryless baseline [10]) on the plume-tracking env, in
# rl-zoo3's format. Read by `sb3_plume train --algo td3` and `python -m sb3_plume.zoo train --algo td3`.
# Units: one agent step = 1 s (the paper's T = 200 s is 200 steps).
sb3_plume/PlumeTracking-v0:
  n_timesteps: !!float 1.5e6   # rl-zoo3 only: ~10K episodes x ~145 agent steps
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=[128, 128])"  # widths not in the paper; as rtd3's
  env_kwargs:
    zeta: 2.0
    max_episode_seconds: 200
    timeout_is_terminal: true
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  # The same update budget as Algorithm 1: one learning step per episode, on as many transitions as
  # rtd3's N = 32 episodes x T = 200 steps.
  batch_size: 6400
  train_freq: [1, "episode"]
  gradient_steps: 1
  gamma: 0.99                 # NOT the paper (0.9): see the header
  tau: 0.01                    # rho = 0.99 as polyak averaging
  policy_delay: 1
  target_policy_noise: 0.111   # sigma = 10 deg on +-90 deg -> 0.111 scaled
  target_noise_clip: 0.111     # c = 10 deg -> 0.111 scaled
  noise_type: normal
  noise_std: 0.111
  learning_starts: 145000      # rl-zoo3 only: ~1K random episodes; `sb3_plume train` counts episodes
