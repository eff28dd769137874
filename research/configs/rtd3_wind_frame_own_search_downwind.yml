# Probe: the shipped direction-free recipe's search stage (rtd3_wind_frame_own_search_from_tracker.yml, from the
# same wind-frame tracker, same budget) with half its starts drawn downwind of their source (within 45 deg of the
# mean wind, the Table start's kind of place, drawn at random over every direction). Why: the recipe's agents are
# ahead of every navigator on the compass protocol but slower than the paper from the Table's downwind start
# (147 s against 101 s at zeta 2), where the paper's zigzag pre-search crosses the plume within a minute.
# Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_wind_frame_own_search_from_tracker.yml
  env_kwargs:
    episodes:
      downwind_start_probability: 0.5  # PROBE: half the starts downwind of the source
