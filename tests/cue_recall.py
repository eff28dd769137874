"""CueRecall: the smallest task that needs memory (design notes §6), used to prove the LSTM learns.

A cue ±1 is visible only at t = 0 (obs = [cue, 1]); afterwards obs = [0, 0]. Each step's reward is
−(a_t − cue)², for T = 10 steps, and the episode then terminates (a fixed horizon, no bootstrap).
A memoryless policy can at best output 0 after the first step: return −9. A recurrent one reaches 0.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class CueRecallEnv(gym.Env[np.ndarray, np.ndarray]):
    """Recall a cue shown once. Observation Box(2,) = [cue, is_first_step]; action Box(−1, 1, (1,))."""

    metadata = {"render_modes": []}

    def __init__(self, horizon: int = 10):
        self.horizon = horizon
        self.observation_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self._cue = 1.0
        self._t = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._cue = float(self.np_random.choice([-1.0, 1.0]))
        self._t = 0
        return np.array([self._cue, 1.0], dtype=np.float32), {}

    def step(self, action: np.ndarray):
        reward = -float((float(np.asarray(action).reshape(-1)[0]) - self._cue) ** 2)
        self._t += 1
        terminated = self._t >= self.horizon
        return np.zeros(2, dtype=np.float32), reward, terminated, False, {}
