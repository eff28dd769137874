# Experiment (research/findings/rl_recipe.md): rtd3_recipe_position.yml with 128 units (the paper's width) instead of 64, for DAgger
# students that may be short of capacity. The rest as there. Experiment (research/findings/rl_recipe.md): the recipe with the robot's position in the observation (scaled to
# [-1, 1]; the paper's robot has a positioning sensor that its eq. 2 leaves out), so that a robot that lost
# the plume can know where the walls are, and a random source per training episode, so that the position
# cannot stand in for the odour (with the fixed source (20, 0) it could learn to drive there blind).
sb3_plume/PlumeTracking-v0:
  n_timesteps: !!float 1.5e6   # rl-zoo3 only: ~10K episodes x ~145 agent steps
  policy: MlpLstmPolicy
  policy_kwargs: "dict(net_arch=[128], features_dim=128, rnn_hidden_size=128, share_critic_rnn=True)"
  env_kwargs:
    zeta: 2.0                  # stage 1; `sb3_plume train` sets 2, 3, 4, 5 per stage
    max_episode_seconds: 200   # T = 200 s in training
    timeout_is_terminal: true  # the time limit is a -100 failure, no bootstrap (the paper)
    # NOT the paper (+1): with +1 per detection, staying in the plume (~1 / (1 - gamma)) outweighs the +100
    # of a source more than ~22 steps away at gamma 0.9; with 0.1 and gamma 0.95 homing wins up to ~76 steps.
    detection_reward: 0.1
    observe_position: true     # PROBE: o = (vx, vy, ux, uy, delta, x, y), position scaled to [-1, 1] ...
    random_source: true        # ... and a random source per episode (5 m inside the walls)
  n_envs: 8                    # 8 robots stepped as one batch (PlumeTrackingVecEnv)
  train_freq: [16, "step"]     # learn every 16 batched steps (128 transitions, ~1 episode)
  gradient_steps: 1            # placeholder: gradient_steps_per_episode decides
  gradient_steps_per_episode: 4
  sequence_length: 48          # 48-step training windows ...
  burn_in: 16                  # ... after 16 memory warm-up steps
  batch_size: 64               # windows per update
  autocast_dtype: auto         # bf16 recurrent passes where native (AMX, AVX-512-BF16, GPU), else fp32; fp32 heads
  max_grad_norm: null          # no clipping
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  gamma: 0.95                  # NOT the paper (0.9): see detection_reward
  tau: 0.01
  reuse_critic_memory: true
  actor_regularization: 0.001  # NOT in the paper: penalise squared pre-tanh actions
  policy_delay: 1
  target_policy_noise: 0.111
  target_noise_clip: 0.111
  noise_type: normal
  noise_std: 0.111
  learning_starts: 145000      # rl-zoo3 only; `sb3_plume train` counts the warm-up in episodes
