sb3_plume/PlumeTracking-v0:
  n_timesteps: 1500000.0
  policy: MlpLstmPolicy
  policy_kwargs: dict(net_arch=[64], features_dim=64, rnn_hidden_size=64, share_critic_rnn=True,
    privileged_state_dim=7)
  env_kwargs:
    zeta: 2.0
    max_episode_seconds: 200
    timeout_is_terminal: true
    detection_reward: 0.1
  n_envs: 8
  train_freq:
  - 16
  - step
  gradient_steps: 1
  gradient_steps_per_episode: 4
  sequence_length: 48
  burn_in: 16
  batch_size: 64
  autocast_dtype: auto
  max_grad_norm: null
  learning_rate: 0.0003
  buffer_size: 1000000
  gamma: 0.95
  tau: 0.01
  reuse_critic_memory: true
  actor_regularization: 0.001
  policy_delay: 1
  target_policy_noise: 0.111
  target_noise_clip: 0.111
  noise_type: normal
  noise_std: 0.111
  learning_starts: 145000
  curriculum:
    episodes:
    - 1500
    - 2000
    - 2000
    - 3000
