# Probe: the shipped direction-free recipe's search stage (rtd3_wind_frame_own_search_from_tracker.yml) trained on
# for 3000 episodes more from its own weights (--init-from the search stage's model.zip: weights and optimizer, a
# fresh replay buffer), the same task and settings: 9000 search episodes in all. Why: the search stage's training
# success was still climbing at its end on one seed of three (0.58, 0.64, 0.74 over its last three 1000-episode
# blocks), and the recipe's agents lose time on the Table where they lose the plume and search again.
# Findings: research/findings/wind_direction.md.
sb3_plume/PlumeTracking-v0:
  defaults: rtd3_wind_frame_own_search_from_tracker.yml
  curriculum:
    episodes: [3000, 3000, 3000, 3000]
    stage_warmup: policy   # the warm-up episodes (--warmup-fraction 0.025: 75) act with the policy and the noise
