# The recipe of the shipped rtd3 agent (pretrained:rtd3_residual_plume): RL on top of a hand-coded navigator.
# The wrapper ResidualControl runs the surge-cast navigator the DAgger agent copies and adds the agent's action to
# the navigator's as a correction; RecurrentTD3 learns the correction with critics that also read the privileged state
# (source, position, time left, zeta, walls) and targets that mix one-step TD with the episode's return. The
# correction is off within 6 m of a wall and in the first 60 s unless odour is detected sooner (the navigator's
# first upwind leg is kept); a potential-based distance shaping pays progress toward the source at once without changing
# the best policy. Training conditions are the validation protocol's: random sources, zeta in [2, 6], the mean wind
# turned by up to 20 deg, 400-s episodes. Findings and ablations: research/findings/rl_past_imitation.md.
# The shipped agent (seed 1 of 3, chosen on validation) was trained in two calls:
#   sb3_plume train --config zoo_configs/rtd3_residual.yml --stage 1 --warmup-fraction 0.025 --seed 1 --output RUN
#   sb3_plume train --config zoo_configs/rtd3_residual.yml --stage 1 --episodes 3000 --warmup-fraction 0.025 \
#       --init-from RUN/stage1/model.zip --seed 101 --output RUN_plus3000
# (the second from the first's weights and optimizer with a fresh replay buffer; a new seed draws new episodes).
sb3_plume/PlumeTracking-v0:
  n_timesteps: !!float 1.5e6   # rl-zoo3 only: ~10K episodes x ~145 agent steps
  policy: MlpLstmPolicy
  # Optimizer settings of the policy: actor_lr_scale=0.1 (actor lr 1e-4, critics 1e-3), max_grad_norm=None (no clip).
  policy_kwargs: "dict(net_arch=[64], features_dim=64, rnn_hidden_size=64, share_critic_rnn=True, privileged_state_dim=7, zero_initial_action=True, actor_lr_scale=0.1, max_grad_norm=None)"
  env_kwargs:
    zeta: 2.0                  # stage 1; `sb3_plume train` sets 2, 3, 4, 5 per stage
    max_episode_seconds: 400   # T = 400 s, as the validation and DAgger's rollouts
    timeout_is_terminal: true  # the time limit is a -100 failure, no bootstrap (the paper)
    # NOT the paper (+1): with +1 per detection, staying in the plume (~1 / (1 - gamma)) outweighs the +100
    # of a source more than ~22 steps away at gamma 0.9; with 0.1 and gamma 0.95 homing wins up to ~76 steps.
    detection_reward: 0.1
    zigzag_presearch: false    # no pre-search by the env; the agent (its base navigator) searches itself
    episodes:
      random_source: true      # a random source per episode (5 m inside the walls)
      zeta_range: [2, 6]       # zeta uniform in [2, 6] per episode (the stage's zeta is not used)
      wind_angle_range: [-20, 20]  # the mean wind turned uniformly by up to 20 deg per episode
  # o = (vx, vy, ux, uy, delta, x, y, spread, navigator's action), innermost wrapper first
  env_wrapper:
    - sb3_plume.envs.wrappers.ObservePosition     # (x, y) scaled to [-1, 1]
    - sb3_plume.envs.wrappers.ObserveWindSpread   # circular std (rad) of the wind direction over ~40 s
    - sb3_plume.envs.wrappers.LogDelta:           # delta = log(1 + delta / 1 s) / log(1 + 400 s / 1 s)
        delta_max: 400
    - sb3_plume.envs.wrappers.ResidualControl:    # the base navigator: the DAgger student's teacher
        navigator:
          method: surge-cast
          kwargs: {wall_margin: 6, lost_time: 3, overshoot_cast: 0.35, first_cast_upwind: 0.5, max_casts: 8}
        wall_margin: 6         # within 6 m of a wall the navigator acts alone
        delay: 60              # the navigator alone until the first detection or 60 s
    - sb3_plume.envs.wrappers.PrivilegedState     # info["privileged_state"] for the critics (privileged_state_dim=7)
    - sb3_plume.envs.wrappers.DistanceShaping:    # + 0.99 * Phi(s') - Phi(s), Phi = -0.2 * distance to the source (m)
        k: 0.2
        gamma: 0.99            # the agent's gamma, so that the best policy is unchanged
  n_envs: 8                    # 8 robots stepped as one batch (PlumeTrackingVecEnv)
  train_freq: [16, "step"]     # learn every 16 batched steps (128 transitions, ~1 episode)
  gradient_steps: 1            # placeholder: gradient_steps_per_episode decides
  gradient_steps_per_episode: 4
  sequence_length: 48          # 48-step training windows ...
  burn_in: 16                  # ... after 16 memory warm-up steps
  batch_size: 64               # windows per update
  autocast: auto               # bf16 recurrent passes where native (AMX, AVX-512-BF16, GPU), else fp32; fp32 heads
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  gamma: 0.99                  # NOT the paper (0.9): 400-s episodes
  tau: 0.01
  monte_carlo_weight: 0.5      # targets 0.5 TD + 0.5 Monte-Carlo return (terminal episodes)
  reuse_critic_memory: true
  actor_regularization: 1.0    # the pull towards the navigator: squared pre-tanh residual, weight 1.0
  policy_delay: 1
  target_policy_noise: 0.111
  target_noise_clip: 0.111
  noise_type: normal
  noise_std: 0.111
  learning_starts: 145000      # rl-zoo3 only; `sb3_plume train` counts the warm-up in episodes
  critic_warmup_steps: 2000    # the critics alone for the first 2000 updates (~500 episodes)
  curriculum:                  # `sb3_plume train` only
    episodes: [6000, 6000, 6000, 6000]  # one stage is trained (--stage 1); the shipped agent 3000 more
    stage_warmup: policy       # the warm-up episodes (--warmup-fraction) act with the navigator and the noise
