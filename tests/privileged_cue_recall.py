"""CueRecall with a privileged state in ``info``: the cue and the time, which a critic may read in training."""

from __future__ import annotations

from typing import Any

import numpy as np
from cue_recall import CueRecallEnv


class PrivilegedCueRecallEnv(CueRecallEnv):
    """``info["privileged_state"]`` = [cue, t / horizon] at reset and at every step; the observation is as in
    CueRecall (the cue at t = 0 only)."""

    def _state(self) -> dict[str, Any]:
        return {"privileged_state": np.array([self._cue, self._t / self.horizon], dtype=np.float32)}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, _ = super().reset(seed=seed, options=options)
        return obs, self._state()

    def step(self, action: np.ndarray):
        obs, reward, terminated, truncated, _ = super().step(action)
        return obs, reward, terminated, truncated, self._state()
