# The compass-frame arm of the observation comparison, part 1 of 2: the end-to-end recipe
# (rtd3_asymmetric_position.yml: eq. 2 + position, o = (vx, vy, ux, uy, delta, x, y), in the area's compass frame)
# with the mean wind's direction drawn over the full circle per episode, after the env's zigzag pre-search. The same
# budget and settings as rtd3_wind_frame_full_circle.yml except the actor's observation (ObservePosition instead of
# WindFrameObservation). Part 2: rtd3_compass_frame_own_search_from_tracker.yml.
# Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: ../../zoo_configs/rtd3_asymmetric_position.yml
  env_kwargs:
    episodes:
      wind_angle_range: [-180, 180]   # the mean wind turned by a uniform angle per episode: any direction
