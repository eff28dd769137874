# Probe: the residual recipe (zoo_configs/rtd3_residual.yml, RL correcting tuned surge-cast) on the direction-free
# task: the mean wind from any direction, and the agent observing in the measured wind's frame
# (WindFrameObservation instead of the compass-frame eq. 2 + position), so that its correction can mean the same
# thing whatever way the wind blows. Everything else as the shipped residual recipe.
# Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: ../../zoo_configs/rtd3_residual.yml
  env_kwargs:
    episodes:
      wind_angle_range: [-180, 180]
  env_wrapper:
    - sb3_plume.envs.wrappers.LogDelta:
        delta_max: 400
    - sb3_plume.envs.wrappers.WindFrameObservation
    - sb3_plume.envs.wrappers.ObserveWindSpread
    - sb3_plume.envs.wrappers.ResidualControl:
        navigator:
          method: surge-cast
          kwargs: {wall_margin: 6, lost_time: 3, overshoot_cast: 0.35, first_cast_upwind: 0.5, max_casts: 8}
        wall_margin: 6
        delay: 60
    - sb3_plume.envs.wrappers.PrivilegedState
    - sb3_plume.envs.wrappers.DistanceShaping:
        k: 0.2
        gamma: 0.99
