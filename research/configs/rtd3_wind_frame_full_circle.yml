# Probe: the end-to-end RL recipe (zoo_configs/rtd3_asymmetric_position.yml) on the direction-free task, with the
# wind-relative observation instead of the compass-frame one. The mean wind's direction is drawn over the full circle
# per episode; the actor reads WindFrameObservation (velocity and wind in the mean-wind frame, delta, position in the
# wind frame, four range rays to the walls); the critics keep the world-frame privileged state.
# Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: ../../zoo_configs/rtd3_asymmetric_position.yml
  env_kwargs:
    episodes:
      wind_angle_range: [-180, 180]   # the mean wind turned by a uniform angle per episode: any direction
  env_wrapper:
    - sb3_plume.envs.wrappers.WindFrameObservation
    - sb3_plume.envs.wrappers.PrivilegedState    # info["privileged_state"] for the critics (privileged_state_dim=7)
