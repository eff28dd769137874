# End-to-end RecurrentTD3 for a wind from any direction, part 1 of 2: the tracker. The end-to-end recipe
# (rtd3_asymmetric_position.yml: asymmetric critic, keeping curriculum zeta 2 -> 5, random sources, 8500 episodes)
# with the mean wind's direction drawn over the full circle per episode and the actor observing in the measured
# wind's frame (WindFrameObservation: velocity and wind in a 20-s mean-wind frame, delta, position in that frame,
# four range rays to the walls) instead of eq. 2 + position in the area's compass frame. The env's zigzag
# pre-search still finds the plume; the agent tracks it. Part 2, rtd3_wind_frame_search.yml, trains this model on to
# search for the plume itself. The shipped pretrained:rtd3_wind_frame_plume (the default rtd3 agent) is both parts:
#   sb3_plume train --config zoo_configs/rtd3_wind_frame.yml --stage all --seed S --output RUN
#   sb3_plume train --config zoo_configs/rtd3_wind_frame_search.yml --stage 1 --warmup-fraction 0.025 \
#       --init-from RUN/stage4/model.zip --seed 100+S --output RUN_search
# (./scripts/quickstart.sh runs them.) The same settings as research/configs/rtd3_wind_frame_full_circle.yml, the
# file the recorded runs name; findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_asymmetric_position.yml
  env_kwargs:
    episodes:
      wind_angle_range: [-180, 180]   # the mean wind turned by a uniform angle per episode: any direction
  env_wrapper:
    - sb3_plume.envs.wrappers.WindFrameObservation
    - sb3_plume.envs.wrappers.PrivilegedState    # info["privileged_state"] for the critics (privileged_state_dim=7)
