# The recipe of the shipped rtd3-residual agent (pretrained:rtd3_residual_plume): RL on top of a hand-coded navigator.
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
# It extends the end-to-end recipe (`defaults:`, zoo_configs/rtd3_asymmetric_position.yml: networks, batching,
# windows, exploration); the keys below replace the recipe's, env_kwargs field by field.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_asymmetric_position.yml
  # Optimizer settings of the policy: actor_lr_scale=0.1 (actor lr 1e-4, critics 1e-3), max_grad_norm=None (no clip);
  # zero_initial_action: the actor starts at 0, so that before any update the agent is its navigator.
  policy_kwargs: "dict(net_arch=[64], features_dim=64, rnn_hidden_size=64, share_critic_rnn=True, privileged_state_dim=7, zero_initial_action=True, actor_lr_scale=0.1, max_grad_norm=None)"
  env_kwargs:
    max_episode_seconds: 400   # T = 400 s, as the validation and DAgger's rollouts
    zigzag_presearch: false    # no pre-search by the env; the agent (its base navigator) searches itself
    episodes:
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
  gamma: 0.99                  # 400-s episodes
  monte_carlo_weight: 0.5      # targets 0.5 TD + 0.5 Monte-Carlo return (terminal episodes)
  actor_regularization: 1.0    # the pull towards the navigator: squared pre-tanh residual, weight 1.0
  critic_warmup_steps: 2000    # the critics alone for the first 2000 updates (~500 episodes)
  curriculum:                  # `sb3_plume train` only
    episodes: [6000, 6000, 6000, 6000]  # one stage is trained (--stage 1); the shipped agent 3000 more
    stage_warmup: policy       # the warm-up episodes (--warmup-fraction) act with the navigator and the noise
