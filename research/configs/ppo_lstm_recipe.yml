# sb3-contrib's RecurrentPPO with the RecurrentTD3 recipe's task settings (research/configs/rtd3_recipe.yml):
# 64 LSTM units, detection reward 0.1 and gamma 0.95 (the circling optimum of research/findings/rl_recipe.md), 8 batched
# envs; PPO's own settings are SB3's defaults except the rollout and epoch counts, sized so the recipe's
# 8,500-episode curriculum trains in well under an hour here. Read by `sb3_plume train --algo ppo_lstm
# --config research/configs/ppo_lstm_recipe.yml` and by rl-zoo3.
sb3_plume/PlumeTracking-v0:
  n_timesteps: !!float 1.5e6   # rl-zoo3 only: ~10K episodes x ~145 agent steps
  policy: MlpLstmPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64], vf=[64]), lstm_hidden_size=64)"
  env_kwargs:
    zeta: 2.0                  # stage 1; `sb3_plume train` sets 2, 3, 4, 5 per stage
    max_episode_seconds: 200   # T = 200 s in training
    timeout_is_terminal: true  # the time limit is a -100 failure, no bootstrap (the paper)
    detection_reward: 0.1      # NOT the paper (+1), as the recipe
  n_envs: 8                    # 8 robots stepped as one batch (PlumeTrackingVecEnv)
  gamma: 0.95                  # NOT the paper (0.9), as the recipe
  learning_rate: !!float 3e-4  # SB3 default
  n_steps: 256                 # per env: 2048 transitions (~14 episodes) per rollout
  batch_size: 512
  n_epochs: 4
  gae_lambda: 0.95
  ent_coef: 0.0
