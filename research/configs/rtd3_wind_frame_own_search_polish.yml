# Probe: rtd3_wind_frame_own_search_longer.yml (the shipped recipe's search stage trained on for 3000 episodes from
# its own weights, a fresh replay buffer) at a tenth of the learning rate, 1e-4 instead of 1e-3. Why: at 1e-3 those
# 3000 episodes made every seed measured worse on the downwind validation (-55 and -46 of 800 for seeds 0 and 1), as
# if a fresh buffer and full-size steps undid what the search stage had learnt; a smaller step should only polish.
# Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_wind_frame_own_search_longer.yml
  learning_rate: !!float 1e-4   # PROBE: a tenth of the recipe's
