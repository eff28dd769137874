# Probe: rtd3_wind_frame_long_episodes.yml without the env's zigzag pre-search: the wind-frame tracker (the stage-4
# model of rtd3_wind_frame_full_circle.yml, --init-from) learns to search for the plume itself. Learning the search
# from scratch failed (rtd3_wind_frame_own_search.yml: 9 % training success over the last 100 of 4000 episodes).
# Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_wind_frame_long_episodes.yml
  env_kwargs:
    zigzag_presearch: false
