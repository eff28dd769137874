"""Test-wide settings: one torch thread (two intra-op threads collapse when anything else runs)."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import torch  # noqa: E402

torch.set_num_threads(1)
