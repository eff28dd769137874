# Probe: the wind-frame recipe (rtd3_wind_frame_full_circle.yml) trained on, from its stage-4 model, in the compass
# protocol's own conditions: 400-s episodes, zeta uniform in [2, 6], a potential-based distance shaping for the
# longer episodes. The env's zigzag pre-search still finds the plume (rtd3_wind_frame_own_search_from_tracker.yml is
# the same without it). Run with --stage 1 --init-from RUN/stage4/model.zip. Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_wind_frame_full_circle.yml
  env_kwargs:
    max_episode_seconds: 400
    episodes:
      zeta_range: [2, 6]
  env_wrapper:
    - sb3_plume.envs.wrappers.WindFrameObservation
    - sb3_plume.envs.wrappers.PrivilegedState
    - sb3_plume.envs.wrappers.DistanceShaping:    # + 0.95 * Phi(s') - Phi(s), Phi = -0.2 * distance to the source (m)
        k: 0.2
        gamma: 0.95
  curriculum:
    episodes: [6000, 6000, 6000, 6000]  # one stage is trained (--stage 1)
    stage_warmup: policy
