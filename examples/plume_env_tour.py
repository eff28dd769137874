"""A tour of the env: one moth-inspired search at zeta = 5, saved as a picture like the paper's Fig. 4.

    python examples/plume_env_tour.py --out plume.png
"""

import argparse

import gymnasium as gym
import matplotlib.image as mpimg

import sb3_plume  # noqa: F401  (registers sb3_plume/PlumeTracking-v0)
from sb3_plume.navigators import MothNavigator


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--zeta", type=float, default=5.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="plume.png")
    args = parser.parse_args()

    env = gym.make("sb3_plume/PlumeTracking-v0", zeta=args.zeta, start=(80.0, -40.0), max_episode_seconds=400,
                   render_mode="rgb_array")
    navigator = MothNavigator()
    obs, info = env.reset(seed=args.seed)
    navigator.reset(info)
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(navigator.action(info))
    outcome = "found the source" if info["is_success"] else "failed"
    print(f"moth-inspired at zeta={args.zeta:g}: {outcome} after {info['time']:.0f} s "
          f"(zigzag pre-search {info['presearch_seconds']:.0f} s)")
    mpimg.imsave(args.out, env.render())
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
