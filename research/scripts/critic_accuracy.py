"""How right a trained RecurrentTD3 critic is about the returns of its own policy, on fresh episodes.

    python research/scripts/critic_accuracy.py MODEL.zip --config CONFIG.yml [--episodes 400] [--seed 77]
        [--out FILE.md]

Runs the model's policy with the config's exploration noise in the config's training env (its env keywords, its
batch of robots; no updates), stores the episodes in a replay buffer that sums each step's Monte-Carlo return to the
episode's end, then replays training windows as the updates do (the config's window and burn-in) and compares the
first critic's Q(o_t, s_t, h_t, a_t) with the scaled return of the rest of the episode, G_t, over the steps of
episodes that ended in a terminal state. G_t is one sample of what Q estimates (the return of the noisy policy from
that step), so even a perfect critic leaves the outcome's own noise; the correlation and the bias say whether the
critic ranks and levels states as their outcomes do. Used in ``research/findings/rl_past_imitation.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch as th

from sb3_plume.experiments.settings import load_hyperparams
from sb3_plume.experiments.training import make_training_env, split_hyperparams
from sb3_plume.recurrent_td3 import EpisodicReplayBuffer, RecurrentTD3


def collect(model: RecurrentTD3, episodes: int) -> None:
    """Run the policy with its noise until ``episodes`` episodes are stored, without a single update."""
    model.learning_starts = 10**12  # every step is a warm-up step: no training ...
    model.warmup_acts_with_policy = True  # ... that acts with the policy and its noise
    while model.replay_buffer.n_episodes < episodes:
        model.learn(total_timesteps=2000, reset_num_timesteps=False)


def critic_values(model: RecurrentTD3, batches: int, batch_size: int) -> tuple[np.ndarray, np.ndarray]:
    """Q_1 and s G_t on the loss steps of terminal episodes of ``batches`` replayed batches of windows."""
    q_all, g_all = [], []
    with th.no_grad():
        for _ in range(batches):
            data = model._time_major(model.replay_buffer.sample(batch_size))
            memory = model.critic.first_memory_sequence(data.observations, data.actions, True)[:-1]
            q1 = model.critic.q1_forward(model._critic_input(data.observations, data.states), data.actions, memory)
            keep = (data.mask > 0) & (data.return_known > 0)
            q_all.append(q1.float().squeeze(-1)[keep].numpy())
            g_all.append((model.reward_scale * data.returns)[keep].numpy())
    return np.concatenate(q_all), np.concatenate(g_all)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("model")
    parser.add_argument("--config", required=True, help="the rtd3 config the model was trained with")
    parser.add_argument("--episodes", type=int, default=400)
    parser.add_argument("--seed", type=int, default=77, help="episode seeds (not those of training, 0-2)")
    parser.add_argument("--batches", type=int, default=200)
    parser.add_argument("--out", help="a Markdown file (and .json beside it) for the result")
    args = parser.parse_args(argv)
    th.set_num_threads(1)
    kwargs, env_kwargs, n_envs = split_hyperparams(load_hyperparams(args.config, "rtd3"))
    env = make_training_env(2.0, args.seed, env_kwargs, n_envs)  # zeta_range in the keywords draws zeta per episode
    model = RecurrentTD3.load(args.model, env=env, device="cpu")
    model.action_noise = kwargs.get("action_noise")
    # The model's own replay settings (windows, burn-in, privileged state), plus the returns to compare with.
    model.replay_buffer = EpisodicReplayBuffer(
        400 * n_envs * (args.episodes // n_envs + 2), model.observation_space, model.action_space, device="cpu",
        n_envs=n_envs, **{**model.replay_buffer_kwargs, "return_discount": model.gamma})
    collect(model, args.episodes)
    q, g = critic_values(model, args.batches, kwargs.get("batch_size", 64))
    result = {
        "model": args.model, "config": args.config, "episodes": int(model.replay_buffer.n_episodes),
        "episode_seed": args.seed, "steps_compared": int(q.size),
        "mean_q": float(q.mean()), "mean_return": float(g.mean()), "bias": float((q - g).mean()),
        "rmse": float(np.sqrt(((q - g) ** 2).mean())), "return_std": float(g.std()),
        "correlation": float(np.corrcoef(q, g)[0, 1]),
    }
    command = "python research/scripts/critic_accuracy.py " + " ".join(argv if argv is not None else sys.argv[1:])
    lines = [f"# Critic accuracy: `{args.model}`", "", f"Command: `{command}`", "",
             f"{result['episodes']} episodes of the policy with its exploration noise, episode seed {args.seed}; "
             f"{result['steps_compared']} replayed loss steps of terminal episodes. Q: the first critic; G: the "
             "scaled return of the rest of the episode (one sample of what Q estimates).", "",
             "| mean Q | mean G | bias (Q − G) | RMSE | std of G | correlation |", "|---|---|---|---|---|---|",
             f"| {result['mean_q']:.1f} | {result['mean_return']:.1f} | {result['bias']:+.1f} | {result['rmse']:.1f} "
             f"| {result['return_std']:.1f} | {result['correlation']:.3f} |", ""]
    text = "\n".join(lines)
    print(text)
    if args.out:
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text)
        out.with_suffix(".json").write_text(json.dumps({**result, "command": command}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
