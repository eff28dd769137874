# The speed lead of 2026-12 (more updates per episode): rtd3_fast.yml with 4 learning steps per episode and no gradient clipping.
# Recurrent TD3 (Algorithm 1 of the paper) on the plume-tracking env, in rl-zoo3's format.
# Read by `sb3_plume train --algo rtd3` (the curriculum) and by `python -m sb3_plume.zoo train --algo rtd3`
# (one run at the zeta of env_kwargs). Units: one agent step = 1 s (the paper's T = 200 s is 200 steps).
sb3_plume/PlumeTracking-v0:
  # rl-zoo3 only: one stage, ~10K episodes x ~145 agent steps (the pre-search zigzag is inside reset).
  # `sb3_plume train` counts episodes instead (--episodes, the paper's 10K per stage).
  n_timesteps: !!float 1.5e6
  policy: MlpLstmPolicy
  # Fig. 3: branch 1 (current obs) and branch 2 (Linear -> LSTM over the history) of 128 units, concat,
  # one hidden layer of 128, output. Widths are not in the paper: 128 as in LSTM-TD3 / pomdp-baselines.
  # Fast variant: 64 units and one LSTM shared by the twin critics (separate heads): ~4x cheaper updates
  # (results/benchmarks.md, rtd3_update), so a 10K-episode stage takes ~0.5 h instead of ~1.3 h.
  policy_kwargs: "dict(net_arch=[64], features_dim=64, rnn_hidden_size=64, share_critic_rnn=True)"
  env_kwargs:
    zeta: 2.0                  # stage 1; `sb3_plume train` sets 2, 3, 4, 5 per stage
    max_episode_seconds: 200   # T = 200 s in training
    timeout_is_terminal: true  # the time limit is a -100 failure, no bootstrap (the paper)
  learning_rate: !!float 1e-3  # not in the paper (LSTM-TD3 uses 1e-3)
  buffer_size: 1000000         # transitions: ~6.9K episodes of ~145 steps (most of a stage)
  batch_size: 32               # N = 32 whole episodes per update (not in the paper)
  gamma: 0.9                   # the paper
  tau: 0.01                    # the paper's rho = 0.99 read as polyak averaging: theta' <- 0.99 theta' + 0.01 theta
  train_freq: [1, "episode"]   # one learning step after each collected episode (Algorithm 1)
  gradient_steps: 4             # four learning steps per episode
  reuse_critic_memory: true   # the actor loss reuses Q1's memory from the critic pass (one RNN pass fewer)
  max_grad_norm: null          # no clipping (the critic norm is ~1e3: clipping at 10 rescaled every step)
  actor_regularization: 0.001 # NOT in the paper: penalise squared pre-tanh actions (the paper-sized run saturated, circling)
  policy_delay: 1              # Algorithm 1 updates the actor at every learning step
  # sigma = c = 10: degrees of heading on the +-90 deg action range -> 10/90 = 0.111 in SB3's scaled [-1, 1]
  target_policy_noise: 0.111   # target smoothing noise std, sigma
  target_noise_clip: 0.111     # its clip, c
  noise_type: normal           # exploration noise N(0, sigma) on the scaled action
  noise_std: 0.111
  # rl-zoo3 only: ~1K episodes of random actions (10% of a stage); `sb3_plume train` counts the warm-up
  # in episodes (--warmup-fraction 0.1) and ignores this value.
  learning_starts: 145000
