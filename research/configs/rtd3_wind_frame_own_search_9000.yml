# Probe: the shipped direction-free recipe's search stage (rtd3_wind_frame_own_search_from_tracker.yml, from the
# same wind-frame tracker) at 9000 episodes instead of 6000, in one run, so that its replay buffer is kept
# throughout. Why: 3000 episodes more in a second run from the stage's weights, with a fresh buffer, made the agents
# worse at the recipe's learning rate and no better at a tenth of it (rtd3_wind_frame_own_search_longer.yml,
# rtd3_wind_frame_own_search_polish.yml). Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_wind_frame_own_search_from_tracker.yml
  curriculum:
    episodes: [9000, 9000, 9000, 9000]   # PROBE: the recipe's 6000
    stage_warmup: policy   # the warm-up episodes (--warmup-fraction 0.025: 225) act with the policy and the noise
