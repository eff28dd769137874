"""Where a DAgger student departs from its surge-cast teacher: imitation error by the teacher's state.

    python research/scripts/imitation_error.py MODEL --expert-kwargs JSON [--zeta 5] [--episodes 60] [--seed 90000]

Rolls the student out alone (random start and source, 400 s, the observation it was trained on), labels every
step with the teacher's action in the state the student reached (as a DAgger round does) and reports the mean
absolute difference of the scaled actions (1 = a quarter turn) and each state's share of the total, by what the
teacher is doing: surging (within ``lost_time`` of a detection), cast leg k after a loss, or zigzagging again
after its last cast (``max_casts`` spent). Used in ``research/findings/imitation.md``.
"""

from __future__ import annotations

import argparse
import json
from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import torch

from sb3_plume import pretrained
from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.experiments.policies import ModelPolicy, NavigatorPolicy, build_navigator, load_model
from sb3_plume.imitation.dagger import rollout_relabelled


class RecordingExpert(NavigatorPolicy):
    """A surge-cast teacher that notes its state at every step it labels."""

    def __init__(self, navigator) -> None:
        super().__init__(navigator)
        self.states: list[str] = []

    def act(self, obs, info):
        action = super().act(obs, info)
        nav = self.navigator
        if not nav.tracking:
            state = "zigzag after the last cast"  # the agent acts from the first detection on
        elif info["time_since_detection"] <= nav.lost_time:
            state = "surging (odour within lost_time)"
        else:
            state = f"cast leg {nav._cast}"
        self.states.append(state)
        return action


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model")
    parser.add_argument("--expert-kwargs", default="{}", help="surge-cast's constructor arguments (JSON)")
    parser.add_argument("--zeta", type=float, default=5.0)
    parser.add_argument("--episodes", type=int, default=60)
    parser.add_argument("--seed", type=int, default=90000, help="first reset seed (disjoint from validation's)")
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error(f"--episodes {args.episodes}: must be >= 1")
    try:
        expert = RecordingExpert(build_navigator("surge-cast", **json.loads(args.expert_kwargs)))
        model = load_model("rtd3", pretrained.resolve(args.model))
    except (ValueError, TypeError, FileNotFoundError, json.JSONDecodeError) as exc:
        parser.error(str(exc))
    torch.set_num_threads(1)
    observation = ModelPolicy(model).env_kwargs  # the observation it was trained on
    if not hasattr(model, "policy"):  # a weights-only export is the policy alone
        model = SimpleNamespace(policy=model, observation_space=model.observation_space,
                                action_space=model.action_space)
    env = gym.make(PLUME_TRACKING_ID, zeta=args.zeta, max_episode_seconds=400.0, random_source=True,
                   **observation)
    episodes = rollout_relabelled(model, expert, env, range(args.seed, args.seed + args.episodes), 0.0,
                                  np.random.default_rng(0))
    error = np.concatenate([np.abs(e.actions - e.labels)[:, 0] for e in episodes])
    states = np.array(expert.states)
    print(f"{args.model}: {sum(e.success for e in episodes)}/{len(episodes)} at the source, {len(error)} steps "
          f"after the first detection, mean |student - teacher| {error.mean():.3f}")
    print("| teacher's state | steps | mean error | share of the error |\n|---|---|---|---|")
    for state in sorted(set(states)):
        mask = states == state
        print(f"| {state} | {mask.sum()} | {error[mask].mean():.3f} | {error[mask].sum() / error.sum():.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
