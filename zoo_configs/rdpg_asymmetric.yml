# RDPG's best pure-RL recipe: research/configs/rdpg_recipe.yml (RDPG with the Recurrent TD3 recipe's settings) with
# the two changes of research/configs/rtd3_asymmetric.yml, so the two recurrent methods compare at equal settings:
# - an asymmetric critic: the critic also reads the privileged state (info["privileged_state"], 7 values, from the
#   PrivilegedState wrapper) beside its history LSTM; the actor reads the observation alone;
# - a curriculum that keeps what it learnt: the replay buffer is kept across stages, later stages warm up with
#   the loaded policy, and a fifth of their episodes draw zeta from the earlier stages.
# RDPG itself: one critic, no target smoothing, an actor step after every critic step.
# Read by `sb3_plume train --algo rdpg --config zoo_configs/rdpg_asymmetric.yml` and by rl-zoo3 (which ignores
# the curriculum section).
sb3_plume/PlumeTracking-v0:
  n_timesteps: !!float 1.5e6   # rl-zoo3 only: ~10K episodes x ~145 agent steps
  policy: MlpLstmPolicy
  # max_grad_norm=None: no gradient clipping (an optimizer setting of the policy).
  policy_kwargs: "dict(net_arch=[64], features_dim=64, rnn_hidden_size=64, share_critic_rnn=False, privileged_state_dim=7, max_grad_norm=None)"
  env_kwargs:
    zeta: 2.0                  # stage 1; `sb3_plume train` sets 2, 3, 4, 5 per stage
    max_episode_seconds: 200   # T = 200 s in training
    timeout_is_terminal: true  # the time limit is a -100 failure, no bootstrap (the paper)
    # NOT the paper (+1): with +1 per detection, staying in the plume (~1 / (1 - gamma)) outweighs the +100
    # of a source more than ~22 steps away at gamma 0.9; with 0.1 and gamma 0.95 homing wins up to ~76 steps.
    detection_reward: 0.1
  env_wrapper:
    - sb3_plume.envs.wrappers.PrivilegedState  # info["privileged_state"] for the critic (privileged_state_dim=7)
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
  noise_type: normal
  noise_std: 0.111
  learning_starts: 145000      # rl-zoo3 only; `sb3_plume train` counts the warm-up in episodes
  curriculum:                  # `sb3_plume train` only (rl-zoo3 ignores it)
    episodes: [1500, 2000, 2000, 3000]
    keep_replay_buffer: true
    stage_warmup: policy
    replay_earlier_zetas: 0.2
