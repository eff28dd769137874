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
  policy_kwargs: "dict(net_arch=[128], features_dim=128, rnn_hidden_size=128)"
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
  noise_type: normal           # exploration noise N(0, sigma) on the scaled action
  noise_std: 0.111
  # rl-zoo3 only: ~1K episodes of random actions (10% of a stage); `sb3_plume train` counts the warm-up
  # in episodes (--warmup-fraction 0.1) and ignores this value.
  learning_starts: 145000

# rl-zoo3's velocity-masked Pendulum (rl_zoo3.import_envs: the angular velocity reads 0), with the POMDP preset of
# zoo_configs/rtd3.yml's PendulumNoVel-v1 section: the same networks, windows, update ratio and budget, RDPG's one
# critic and no target smoothing. Trained with `python -m sb3_plume.zoo train --algo rdpg --env PendulumNoVel-v1`;
# benchmarked in results/zoo_memory_tasks.md (research/findings/zoo_memory_tasks.md).
PendulumNoVel-v1:
  n_timesteps: !!float 2e4     # rtd3's budget here (the Zoo's td3 budget on Pendulum-v1)
  policy: MlpLstmPolicy
  policy_kwargs: "dict(features_dim=64, rnn_hidden_size=64, net_arch=[64, 64], max_grad_norm=None)"
  learning_rate: !!float 1e-3
  gamma: 0.98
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
