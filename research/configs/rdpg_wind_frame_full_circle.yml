# RDPG on the direction-free task, part 1 of 2: zoo_configs/rdpg_asymmetric.yml (RDPG's best recipe: one critic, no
# target smoothing, an actor step after every critic step, the asymmetric critic and the keeping curriculum) with the
# changes that make rtd3_wind_frame_full_circle.yml out of the rtd3 recipe: a random source per episode, the mean
# wind's direction drawn over the full circle, the actor observing in the measured wind's frame
# (WindFrameObservation). The same budget as the rtd3 arm. Part 2: rdpg_wind_frame_own_search_from_tracker.yml.
# Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: ../../zoo_configs/rdpg_asymmetric.yml
  env_kwargs:
    episodes:
      random_source: true             # a random source per episode (5 m inside the walls)
      wind_angle_range: [-180, 180]   # the mean wind turned by a uniform angle per episode: any direction
  env_wrapper:
    - sb3_plume.envs.wrappers.WindFrameObservation
    - sb3_plume.envs.wrappers.PrivilegedState    # info["privileged_state"] for the critic (privileged_state_dim=7)
