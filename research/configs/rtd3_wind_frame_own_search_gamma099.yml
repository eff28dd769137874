# Probe: the shipped direction-free recipe's search stage (rtd3_wind_frame_own_search_from_tracker.yml, from the
# same wind-frame tracker) with a longer horizon still: gamma 0.99 instead of 0.95 (the shaping's gamma with it).
# Why: gamma 0.98 made the agents track straighter from the Table's start (121 s against 147 s at zeta 2, level in
# successes) while failing more from random downwind starts; at 0.99 the source's +100 is worth 55 from 60 steps
# away (0.98: 30, 0.95: 4.6) and the detection reward's ceiling (0.1 / (1 - gamma) = 10) stays below it.
# Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_wind_frame_own_search_from_tracker.yml
  gamma: 0.99                  # PROBE: the recipe's 0.95
  env_wrapper:
    - sb3_plume.envs.wrappers.WindFrameObservation
    - sb3_plume.envs.wrappers.PrivilegedState
    - sb3_plume.envs.wrappers.DistanceShaping:    # + 0.99 * Phi(s') - Phi(s), Phi = -0.2 * distance to the source (m)
        k: 0.2
        gamma: 0.99            # PROBE: the agent's gamma
