# RDPG with rtd3_fast.yml's sizes and stabiliser, so that the two recurrent methods compare at equal settings.
# RDPG (Heess et al. 2015; the paper's baseline [30]) on the plume-tracking env, in rl-zoo3's format.
# Read by `sb3_plume train --algo rdpg` (the curriculum) and by `python -m sb3_plume.zoo train --algo rdpg`
# (one run at the zeta of env_kwargs). Units: one agent step = 1 s (the paper's T = 200 s is 200 steps).
sb3_plume/PlumeTracking-v0:
  # rl-zoo3 only: one stage, ~10K episodes x ~145 agent steps (the pre-search zigzag is inside reset).
  # `sb3_plume train` counts episodes instead (--episodes, the paper's 10K per stage).
  n_timesteps: !!float 1.5e6
  policy: MlpLstmPolicy
  # Fig. 3: branch 1 (current obs) and branch 2 (Linear -> LSTM over the history) of 128 units, concat,
  # one hidden layer of 128, output. Widths are not in the paper: 128 as in LSTM-TD3 / pomdp-baselines.
  # Fast variant, as research/configs/rtd3_fast.yml: 64 units (RDPG has a single critic, so nothing to share).
  policy_kwargs: "dict(net_arch=[64], features_dim=64, rnn_hidden_size=64)"
  env_kwargs:
    zeta: 2.0                  # stage 1; `sb3_plume train` sets 2, 3, 4, 5 per stage
    max_episode_seconds: 200   # T = 200 s in training
    timeout_is_terminal: true  # the time limit is a -100 failure, no bootstrap (the paper)
  learning_rate: !!float 1e-3  # not in the paper (LSTM-TD3 uses 1e-3)
  buffer_size: 1000000         # transitions: ~6.9K episodes of ~145 steps (most of a stage)
  batch_size: 32               # N = 32 whole episodes per update, as rtd3
  gamma: 0.9                   # the paper
  tau: 0.01                    # the paper's rho = 0.99 read as polyak averaging: theta' <- 0.99 theta' + 0.01 theta
  train_freq: [1, "episode"]   # one learning step per episode; one critic, no target smoothing, no delay
  gradient_steps: 1
  # sigma = 10: degrees of heading on the +-90 deg action range -> 10/90 = 0.111 in scaled [-1, 1] units
  reuse_critic_memory: true    # as rtd3_fast
  actor_regularization: 0.001  # NOT in the paper: as rtd3_fast (penalise squared pre-tanh actions)
  noise_type: normal           # exploration noise N(0, sigma) on the scaled action
  noise_std: 0.111
  # rl-zoo3 only: ~1K episodes of random actions (10% of a stage); `sb3_plume train` counts the warm-up
  # in episodes (--warmup-fraction 0.1) and ignores this value.
  learning_starts: 145000
