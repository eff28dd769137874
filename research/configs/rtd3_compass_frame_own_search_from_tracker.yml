# The compass-frame arm, part 2 of 2: the stage-4 model of rtd3_compass_frame_full_circle.yml (--init-from) trained
# on for 6000 episodes without the env's zigzag pre-search, in the compass protocol's conditions: the settings of
# rtd3_wind_frame_own_search_from_tracker.yml (400-s episodes, zeta uniform in [2, 6], the potential-based distance
# shaping) with the compass-frame observation (eq. 2 + position). Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_compass_frame_full_circle.yml
  env_kwargs:
    max_episode_seconds: 400
    zigzag_presearch: false
    episodes:
      zeta_range: [2, 6]
  env_wrapper:
    - sb3_plume.envs.wrappers.ObservePosition
    - sb3_plume.envs.wrappers.PrivilegedState
    - sb3_plume.envs.wrappers.DistanceShaping:    # + 0.95 * Phi(s') - Phi(s), Phi = -0.2 * distance to the source (m)
        k: 0.2
        gamma: 0.95
  curriculum:
    episodes: [6000, 6000, 6000, 6000]  # one stage is trained (--stage 1)
    stage_warmup: policy
