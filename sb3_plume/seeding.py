"""Reset seeds of episodes: one independent stream per (run seed, env index, episode), shared by RL training and
DAgger so that each job can be replayed bit for bit."""

from __future__ import annotations

import numpy as np


def episode_seed(seed: int, index: int, episode: int) -> int:
    """Reset seed of episode ``episode`` of env ``index`` in a run seeded ``seed``."""
    return int(np.random.SeedSequence([int(seed), int(index), int(episode)]).generate_state(1)[0])
