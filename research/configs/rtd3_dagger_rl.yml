# RL fine-tuning of the imitation agent (pretrained:rtd3_dagger_plume, DAgger from surge-cast) with an asymmetric
# critic: `sb3_plume train --config zoo_configs/rtd3_dagger_rl.yml --stage 1 --init-from pretrained:rtd3_dagger_plume`
# (`sb3_plume finetune` runs DAgger and then this). The student's networks and observation (rtd3_dagger.yml) with:
# - fresh twin critics that also read the privileged state (source, position, time left, zeta, walls), trained
#   alone for the first updates on the student's own noisy rollouts (critic_warmup_steps);
# - an actor that then follows them at a tenth of their learning rate, kept near the student it started as by an
#   anchor term (TD3+BC's normalised loss) of constant weight (one that decays to zero lets the actor fall apart:
#   experiments/rtd3_dagger_rl_decaying_anchor.yml);
# - the validation protocol's conditions in training: random sources, zeta drawn from [2, 6], the mean wind turned
#   by up to 20 deg, 400-s episodes, and gamma 0.99 so that a timeout 100 steps ahead still counts (0.37 of it).
sb3_plume/PlumeTracking-v0:
  n_timesteps: !!float 1.5e6   # rl-zoo3 only: ~10K episodes x ~145 agent steps
  policy: MlpLstmPolicy
  policy_kwargs: "dict(net_arch=[64], features_dim=64, rnn_hidden_size=64, share_critic_rnn=True, privileged_state_dim=7)"
  env_kwargs:
    zeta: 2.0                  # stage 1; `sb3_plume train` sets 2, 3, 4, 5 per stage
    max_episode_seconds: 400   # T = 400 s, as the validation and DAgger's rollouts
    timeout_is_terminal: true  # the time limit is a -100 failure, no bootstrap (the paper)
    # NOT the paper (+1): with +1 per detection, staying in the plume (~1 / (1 - gamma)) outweighs the +100
    # of a source more than ~22 steps away at gamma 0.9; with 0.1 and gamma 0.95 homing wins up to ~76 steps.
    detection_reward: 0.1
    observe_position: true     # o = (vx, vy, ux, uy, delta, x, y), position scaled to [-1, 1] ...
    random_source: true        # ... and a random source per episode (5 m inside the walls)
    delta_encoding: log        # delta = log(1 + delta / 1 s) / log(1 + delta_max / 1 s) ...
    delta_max: 400             # ... up to 400 s
    # zeta uniform in [2, 6] per episode (the stage's zeta is not used): up to 6, the range the recorded runs used
    # (when they ran, a plume that diverged near 7 ended the run; now it ends only its episode, docs/simulator.md)
    zeta_range: [2, 6]
    wind_angle_range: [-20, 20]  # the mean wind turned uniformly by up to 20 deg per episode
  n_envs: 8                    # 8 robots stepped as one batch (PlumeTrackingVecEnv)
  train_freq: [16, "step"]     # learn every 16 batched steps (128 transitions, ~1 episode)
  gradient_steps: 1            # placeholder: gradient_steps_per_episode decides
  gradient_steps_per_episode: 4
  sequence_length: 48          # 48-step training windows ...
  burn_in: 16                  # ... after 16 memory warm-up steps
  batch_size: 64               # windows per update
  autocast_dtype: auto         # bf16 recurrent passes where native (AMX, AVX-512-BF16, GPU), else fp32; fp32 heads
  max_grad_norm: null          # no clipping
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  gamma: 0.99                  # NOT the paper (0.9): 400-s episodes, see the header
  tau: 0.01
  reuse_critic_memory: true
  actor_regularization: 0.001  # NOT in the paper: penalise squared pre-tanh actions
  policy_delay: 1
  target_policy_noise: 0.111
  target_noise_clip: 0.111
  noise_type: normal
  noise_std: 0.111
  learning_starts: 145000      # rl-zoo3 only; `sb3_plume train` counts the warm-up in episodes
  actor_lr_scale: 0.1          # actor lr 1e-4, critics 1e-3
  critic_warmup_steps: 2000    # the critics alone for the first 2000 updates (~500 episodes)
  anchor_weight: 1.0           # pull towards the DAgger student's actions, throughout
  anchor_decay_steps: 0
  curriculum:                  # `sb3_plume train` only
    episodes: [3000, 3000, 3000, 3000]  # one stage is trained (--stage 1)
    init_from_networks: actor  # --init-from brings the actor; the privileged critics start fresh
    stage_warmup: policy       # the warm-up episodes (--warmup-fraction) act with the student and its noise
