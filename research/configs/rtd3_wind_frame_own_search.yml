# Probe: end-to-end RL on the direction-free task that searches for the plume itself. The wind-frame probe
# (rtd3_wind_frame_full_circle.yml) acts only after the env's zigzag pre-search; on the compass protocol the residual
# agent's lead at its training direction came from its own search (upwind starts at zeta 2, wind 0 deg: 45 of 49
# found against 33-34 for every method behind the zigzag). This recipe keeps the end-to-end recipe's networks and
# exploration and takes the residual recipe's task and targets without its navigator: no pre-search, 400-s
# episodes, zeta uniform in [2, 6], the mean wind from any direction, gamma 0.99, half Monte-Carlo targets, a
# potential-based distance shaping, the critics alone for the first 2000 updates.
# Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: ../../zoo_configs/rtd3_asymmetric_position.yml
  env_kwargs:
    max_episode_seconds: 400   # T = 400 s, as the compass and validation protocols
    zigzag_presearch: false    # the agent acts from the start and searches itself
    episodes:
      zeta_range: [2, 6]       # zeta uniform in [2, 6] per episode (the stage's zeta is not used)
      wind_angle_range: [-180, 180]  # any direction
  env_wrapper:
    - sb3_plume.envs.wrappers.LogDelta:           # delta = log(1 + delta / 1 s) / log(1 + 400 s / 1 s)
        delta_max: 400
    - sb3_plume.envs.wrappers.WindFrameObservation
    - sb3_plume.envs.wrappers.ObserveWindSpread   # circular std (rad) of the wind direction over ~40 s
    - sb3_plume.envs.wrappers.PrivilegedState     # info["privileged_state"] for the critics (privileged_state_dim=7)
    - sb3_plume.envs.wrappers.DistanceShaping:    # + 0.99 * Phi(s') - Phi(s), Phi = -0.2 * distance to the source (m)
        k: 0.2
        gamma: 0.99
  gamma: 0.99
  monte_carlo_weight: 0.5
  critic_warmup_steps: 2000
  curriculum:
    episodes: [6000, 6000, 6000, 6000]  # one stage is trained (--stage 1)
    stage_warmup: policy
