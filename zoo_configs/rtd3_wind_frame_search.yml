# End-to-end RecurrentTD3 for a wind from any direction, part 2 of 2: the tracker of rtd3_wind_frame.yml
# (--init-from RUN/stage4/model.zip, its weights and optimizer, a fresh replay buffer) trained on for 6000 episodes
# without the env's zigzag pre-search, so that it searches for the plume itself, in the compass protocol's
# conditions: 400-s episodes, zeta uniform in [2, 6] per episode, any wind direction. A potential-based distance
# shaping (+ gamma Phi(s') - Phi(s), Phi = -0.2 m^-1 x the distance to the source, read from the simulation by the
# reward only, never by the actor) pays progress at once without changing the best policy. No hand-coded navigator
# acts and nothing is imitated. Why: the tracker alone (part 1) stays behind tuned surge-cast on the compass
# protocol, and what it loses is the search: with its own search the same network gains 374 of 2400 trials
# (research/findings/wind_direction.md). The same settings as research/configs/rtd3_wind_frame_own_search_from_tracker.yml.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_wind_frame.yml
  env_kwargs:
    max_episode_seconds: 400   # T = 400 s, as the compass, validation and Table protocols
    zigzag_presearch: false    # the agent acts from the start and searches itself
    episodes:
      zeta_range: [2, 6]       # zeta uniform in [2, 6] per episode (the stage's zeta is not used)
  env_wrapper:
    - sb3_plume.envs.wrappers.WindFrameObservation
    - sb3_plume.envs.wrappers.PrivilegedState
    - sb3_plume.envs.wrappers.DistanceShaping:    # + 0.95 * Phi(s') - Phi(s), Phi = -0.2 * distance to the source (m)
        k: 0.2
        gamma: 0.95            # the agent's gamma, so that the best policy is unchanged
  curriculum:                  # `sb3_plume train` only; one stage is trained (--stage 1)
    episodes: [6000, 6000, 6000, 6000]
    stage_warmup: policy       # the warm-up episodes (--warmup-fraction 0.025: 150) act with the policy and the noise
