# RecurrentTD3's best pure-RL recipe (research/findings/rl_recipe.md): rtd3_asymmetric.yml (asymmetric critic and a
# curriculum that keeps what it learnt) with two changes, measured on three seeds of the whole curriculum and chosen
# on the validation protocol:
# - the robot's position in the observation, o = (vx, vy, ux, uy, delta, x, y), x and y scaled to [-1, 1] (the
#   paper's robot has a positioning sensor that eq. 2 leaves out): the shipped agent's failures had been overshoots
#   past the source that end at the upwind wall, which a robot that does not know where it is cannot see coming;
# - a random source per training episode (5 m inside the walls), so that the position cannot stand in for the odour.
# The critics read the privileged state (the wrapper PrivilegedState) beside their history LSTM; the actor reads the observation alone, so
# predict and exports never need it. The shipped pretrained:rtd3_plume was trained with it; `./scripts/quickstart.sh`
# runs it. The same settings as research/configs/rtd3_asymmetric_position.yml, the file its recorded runs name.
sb3_plume/PlumeTracking-v0:
  n_timesteps: !!float 1.5e6   # rl-zoo3 only: ~10K episodes x ~145 agent steps
  policy: MlpLstmPolicy
  # max_grad_norm=None: no gradient clipping (an optimizer setting of the policy).
  policy_kwargs: "dict(net_arch=[64], features_dim=64, rnn_hidden_size=64, share_critic_rnn=True, privileged_state_dim=7, max_grad_norm=None)"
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
    - sb3_plume.envs.wrappers.ObservePosition  # o = (vx, vy, ux, uy, delta, x, y)
    - sb3_plume.envs.wrappers.PrivilegedState  # info["privileged_state"] for the critics (privileged_state_dim=7)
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
  curriculum:                  # `sb3_plume train` only (rl-zoo3 ignores it)
    episodes: [1500, 2000, 2000, 3000]
    keep_replay_buffer: true
    stage_warmup: policy
    replay_earlier_zetas: 0.2
