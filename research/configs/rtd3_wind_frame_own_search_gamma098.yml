# Probe: the shipped direction-free recipe's search stage (rtd3_wind_frame_own_search_from_tracker.yml, from the
# same wind-frame tracker) with a longer horizon: gamma 0.98 instead of 0.95 (the shaping's gamma with it, so that the
# best policy is still unchanged by the shaping). Why: on the Table the search stage's agents lose the plume on the
# way up and search again; at 0.95 the +100 of the source is worth 100 x 0.95^60 = 4.6 from 60 steps away and the
# -100 of a 400-s timeout almost nothing until its last minute, so the actor is paid mostly by the shaping's
# progress, not by reaching the source at all. At 0.98 the same source is worth 30 and the detection reward's
# ceiling (0.1 / (1 - gamma) = 5) stays below it. Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_wind_frame_own_search_from_tracker.yml
  gamma: 0.98                  # PROBE: the recipe's 0.95
  env_wrapper:
    - sb3_plume.envs.wrappers.WindFrameObservation
    - sb3_plume.envs.wrappers.PrivilegedState
    - sb3_plume.envs.wrappers.DistanceShaping:    # + 0.98 * Phi(s') - Phi(s), Phi = -0.2 * distance to the source (m)
        k: 0.2
        gamma: 0.98            # PROBE: the agent's gamma
