# Probe: the gamma-0.98 search stage (rtd3_wind_frame_own_search_gamma098.yml) trained on for 3000 episodes from its
# own weights (--init-from its model.zip: weights and optimizer, a fresh replay buffer) at a tenth of the learning
# rate, 1e-4, as rtd3_wind_frame_own_search_polish.yml does for the recipe's gamma 0.95. Why: gamma 0.98 tracks
# straighter and faster from the Table's start but fails more from random downwind starts and on the compass
# conditions; the low-learning-rate polish made the recipe's agents more reliable searchers from random starts
# (+230 of 3600 on the compass conditions' validation). Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_wind_frame_own_search_gamma098.yml
  learning_rate: !!float 1e-4   # PROBE: a tenth of the recipe's
  curriculum:
    episodes: [3000, 3000, 3000, 3000]
    stage_warmup: policy   # the warm-up episodes (--warmup-fraction 0.025: 75) act with the policy and the noise
