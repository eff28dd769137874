# The student and task of the shipped imitation agent (pretrained:rtd3_dagger_plume, `sb3_plume dagger`):
# RecurrentTD3's networks (64 LSTM units, shared critic LSTM) and the recipe's task settings, with two changes
# to the observation (research/findings/imitation.md):
# - the robot's position, scaled to [-1, 1] (the paper's robot has a positioning sensor that its eq. 2 leaves
#   out), so that a robot that lost the plume knows where the walls are; a random source per episode, so the
#   position cannot stand in for the odour;
# - delta, the time since the last detection, on a log scale up to 400 s (the whole trial) instead of linearly
#   up to 100 s: surge-cast's decisions fall 3, 7, 19, 43, 91 and 187 s after a loss, i.e. at 0.03 and 0.07
#   linearly (hard to tell apart for a network) and past the 100-s saturation; log(1 + delta) / log(1 + 400)
#   puts them at 0.23, 0.35, 0.50, 0.63, 0.75 and 0.87.
# `sb3_plume dagger` reads only the networks and the env settings; the RL keys are kept so that the same file
# trains the same student by RL (`sb3_plume train --config zoo_configs/rtd3_dagger.yml`).
sb3_plume/PlumeTracking-v0:
  n_timesteps: !!float 1.5e6   # rl-zoo3 only: ~10K episodes x ~145 agent steps
  policy: MlpLstmPolicy
  # max_grad_norm=None: no gradient clipping (an optimizer setting of the policy).
  policy_kwargs: "dict(net_arch=[64], features_dim=64, rnn_hidden_size=64, share_critic_rnn=True, max_grad_norm=None)"
  env_kwargs:
    zeta: 2.0                  # stage 1; `sb3_plume train` sets 2, 3, 4, 5 per stage
    max_episode_seconds: 200   # T = 200 s in training
    timeout_is_terminal: true  # the time limit is a -100 failure, no bootstrap (the paper)
    # NOT the paper (+1): with +1 per detection, staying in the plume (~1 / (1 - gamma)) outweighs the +100
    # of a source more than ~22 steps away at gamma 0.9; with 0.1 and gamma 0.95 homing wins up to ~76 steps.
    detection_reward: 0.1
    episodes:
      random_source: true      # a random source per episode (5 m inside the walls)
  env_wrapper:
    - sb3_plume.envs.wrappers.ObservePosition  # o = (vx, vy, ux, uy, delta, x, y), position scaled to [-1, 1]
    - sb3_plume.envs.wrappers.LogDelta:        # delta = log(1 + delta / 1 s) / log(1 + delta_max / 1 s)
        delta_max: 400                         # ... up to 400 s
  n_envs: 8                    # 8 robots stepped as one batch (PlumeTrackingVecEnv)
  train_freq: [16, "step"]     # learn every 16 batched steps (128 transitions, ~1 episode)
  gradient_steps: 1            # placeholder: gradient_steps_per_episode decides
  gradient_steps_per_episode: 4
  sequence_length: 48          # 48-step training windows ...
  burn_in: 16                  # ... after 16 memory warm-up steps
  batch_size: 64               # windows per update
  autocast: auto               # bf16 recurrent passes where native (AMX, AVX-512-BF16, GPU), else fp32; fp32 heads
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  gamma: 0.95                  # NOT the paper (0.9): see detection_reward
  tau: 0.01
  reuse_critic_memory: true
  actor_regularization: 0.001  # NOT in the paper: penalise squared pre-tanh actions
  policy_delay: 1
  target_policy_noise: 0.111
  target_noise_clip: 0.111
  noise_type: normal
  noise_std: 0.111
  learning_starts: 145000      # rl-zoo3 only; `sb3_plume train` counts the warm-up in episodes
# `sb3_plume dagger`'s defaults (read by the command; rl-zoo3 and `sb3_plume train` read only the section above).
# shipped: the recipe of pretrained:rtd3_dagger_plume: surge-cast with walls, overshoot casts, a first cast leaning
# 29 deg upwind and up to 8 casts as the teacher; this file's student and task; 8 rounds of 600 rollouts of 400 s
# with a random source and zeta drawn from [2, 7]; 2000 fitting steps a round; the last 30 steps of rollouts that
# left the area weighted 10 times.
dagger:
  shipped:
    method: surge-cast
    expert_kwargs: {wall_margin: 6, lost_time: 3, overshoot_cast: 0.35, first_cast_upwind: 0.5, max_casts: 8}
    config: zoo_configs/rtd3_dagger.yml
    zeta_range: [2.0, 7.0]
    random_source: true
    max_episode_seconds: 400.0
    iterations: 8
    episodes: 600
    steps: 2000
    exit_weight: 10.0
    exit_window: 30
