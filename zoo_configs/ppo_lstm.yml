# sb3-contrib RecurrentPPO (an on-policy recurrent baseline, as in plumetracknets; not in the paper's
# tables) on the plume-tracking env, in rl-zoo3's format. Read by `sb3_plume train --algo ppo_lstm` and
# `python -m sb3_plume.zoo train --algo ppo_lstm`. No random warm-up: on-policy data must come from the policy.
sb3_plume/PlumeTracking-v0:
  n_timesteps: !!float 1.5e6   # rl-zoo3 only: ~10K episodes x ~145 agent steps
  policy: MlpLstmPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[128], vf=[128]), lstm_hidden_size=128)"  # 128 units as rtd3
  env_kwargs:
    zeta: 2.0
    max_episode_seconds: 200
    timeout_is_terminal: true
  gamma: 0.9                   # the paper's discount
  learning_rate: !!float 3e-4  # SB3 default
  n_steps: 2048                # ~14 episodes per rollout
  batch_size: 256
  n_epochs: 10
  gae_lambda: 0.95
  ent_coef: 0.0
