# Recurrent TD3 (Algorithm 1 of the paper) on the plume-tracking env, in rl-zoo3's format: the paper's
# settings, run with the speed levers that research/findings/speed.md shows do not slow learning per episode
# (batched collection at one update per episode, bf16 recurrent passes, training windows).
# Read by `sb3_plume train --algo rtd3` (the curriculum) and by `python -m sb3_plume.zoo train --algo rtd3`
# (one run at the zeta of env_kwargs). Units: one agent step = 1 s (the paper's T = 200 s is 200 steps).
sb3_plume/PlumeTracking-v0:
  # rl-zoo3 only: one stage, ~10K episodes x ~145 agent steps (the pre-search zigzag is inside reset).
  # `sb3_plume train` counts episodes instead (--episodes, the paper's 10K per stage).
  n_timesteps: !!float 1.5e6
  policy: MlpLstmPolicy
  # Fig. 3: branch 1 (current obs) and branch 2 (Linear -> LSTM over the history) of 128 units, concat,
  # one hidden layer of 128, output. Widths are not in the paper: 128 as in LSTM-TD3 / pomdp-baselines.
  # No gradient clipping (the paper clips nothing): max_grad_norm, an optimizer setting of the policy.
  policy_kwargs: "dict(net_arch=[128], features_dim=128, rnn_hidden_size=128, max_grad_norm=None)"
  env_kwargs:
    zeta: 2.0                  # stage 1; `sb3_plume train` sets 2, 3, 4, 5 per stage
    max_episode_seconds: 200   # T = 200 s in training
    timeout_is_terminal: true  # the time limit is a -100 failure, no bootstrap (the paper)
  learning_rate: !!float 1e-3  # not in the paper (LSTM-TD3 uses 1e-3)
  buffer_size: 1000000         # transitions: ~6.9K episodes of ~145 steps (most of a stage)
  # Speed levers (results/benchmarks.md). Sampling: 64 windows of 48 loss steps after a 16-step memory
  # burn-in instead of N = 32 whole episodes zero-padded to the longest (~3,100 loss steps of ~4,600 real
  # ones, every transition equally likely); the paper gives no batch size.
  batch_size: 64
  sequence_length: 48
  burn_in: 16
  autocast: auto+heads         # bf16 recurrent passes where native (AMX, AVX-512-BF16, GPU), else fp32; +heads: the
                               # MLP heads of the update in bf16 too (14 % faster updates at 128 units)
  reuse_critic_memory: true    # the actor loss reuses Q1's memory of the critic pass (one RNN pass fewer)
  n_envs: 8                    # 8 robots stepped as one batch (PlumeTrackingVecEnv), one policy pass per step
  gamma: 0.9                   # the paper
  tau: 0.01                    # the paper's rho = 0.99 read as polyak averaging: theta' <- 0.99 theta' + 0.01 theta
  train_freq: [16, "step"]     # learn every 16 batched steps (128 transitions, ~1 episode) ...
  gradient_steps: 1            # (placeholder: gradient_steps_per_episode decides)
  gradient_steps_per_episode: 1  # ... with one learning step per collected episode (Algorithm 1)
  policy_delay: 1              # Algorithm 1 updates the actor at every learning step
  # sigma = c = 10: degrees of heading on the +-90 deg action range -> 10/90 = 0.111 in SB3's scaled [-1, 1]
  target_policy_noise: 0.111   # target smoothing noise std, sigma
  target_noise_clip: 0.111     # its clip, c
  noise_type: normal           # exploration noise N(0, sigma) on the scaled action
  noise_std: 0.111
  # rl-zoo3 only: ~1K episodes of random actions (10% of a stage); `sb3_plume train` counts the warm-up
  # in episodes (--warmup-fraction 0.1) and ignores this value.
  learning_starts: 145000

# rl-zoo3's velocity-masked memory tasks (rl_zoo3.import_envs: the velocity entries of the observation read 0).
# Trained with `python -m sb3_plume.zoo train --algo rtd3 --env <id>`; benchmarked beside the Zoo's ppo_lstm in
# results/zoo_memory_tasks.md; the search behind these values is research/findings/zoo_memory_tasks.md.
# The POMDP preset of examples/: one gradient step per env step, 32-step windows after an 8-step burn-in,
# one LSTM shared by the twin critics, no gradient clipping, bf16 recurrent passes where native.
PendulumNoVel-v1: &memory-task
  n_timesteps: !!float 2e4     # the Zoo's td3 budget on Pendulum-v1; its ppo_lstm gets 1e5 here
  policy: MlpLstmPolicy
  policy_kwargs: "dict(features_dim=64, rnn_hidden_size=64, net_arch=[64, 64], share_critic_rnn=True,
                       max_grad_norm=None)"
  learning_rate: !!float 1e-3
  gamma: 0.98                  # the Zoo's td3 on Pendulum-v1
  buffer_size: 200000
  batch_size: 64               # windows per update
  sequence_length: 32
  burn_in: 8
  train_freq: [1, "episode"]
  gradient_steps: -1           # as many gradient steps as env steps collected
  learning_starts: 1000
  reuse_critic_memory: true
  autocast: auto
  noise_type: normal
  noise_std: 0.1

# An exploration problem: a car that never reached the flag learns to stand still (return 0). Large
# Ornstein-Uhlenbeck noise (the Zoo's td3 on MountainCarContinuous-v0: sigma 0.5) carries it up the hill
# in the first episodes; one gradient step per 4 env steps keeps the 999-step episodes affordable.
MountainCarContinuousNoVel-v0:
  <<: *memory-task
  n_timesteps: !!float 3e5     # the Zoo's 3e5 for ppo_lstm
  gamma: 0.99
  buffer_size: 300000
  train_freq: [200, "step"]    # 50 gradient steps per 200 env steps: one update per 4 env steps, however long
  gradient_steps: 50           # the episodes (a car that reaches the flag ends its episode in ~100-200 steps)
  learning_starts: 1000         # one episode of uniform actions: the OU noise explores better than they do
  noise_type: ornstein-uhlenbeck
  noise_std: 0.5

# Lunar landing from positions and angles alone. The Zoo's td3 settings on the unmasked LunarLanderContinuous-v3
# (3e5 steps, gamma 0.98, 2e5 transitions, 1e4 random steps, N(0, 0.1) noise) with the preset's 64-unit heads
# (256 x 256 heads ran 30 env steps/s against 105 with 64 units at one update per 2 env steps, on one core beside a
# second job). Velocities are differences of two observations: 16-step windows after an 8-step burn-in hold the
# memory the task needs. One update per 4 env steps, as on the car, keeps a run near half an hour on one core.
LunarLanderContinuousNoVel-v3:
  <<: *memory-task
  n_timesteps: !!float 3e5     # the Zoo's td3 budget on LunarLanderContinuous-v3
  gamma: 0.98
  buffer_size: 200000
  learning_starts: 10000
  sequence_length: 16
  burn_in: 8
  train_freq: [200, "step"]    # 50 gradient steps per 200 env steps
  gradient_steps: 50
