"""The actor of a model averaged over snapshots of one training run (checkpoint averaging, as in SWA).

An off-policy actor's quality swings from update to update (the snapshot callback's docstring); the mean of the
actor's weights over the last snapshots of a stage is a policy that sits between those swings. The snapshots must
come from one run, so that their weights lie in one basin: averaging unrelated networks gives nonsense.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import torch as th
from stable_baselines3.common.save_util import load_from_zip_file, save_to_zip_file

#: The policy tensors that are averaged: the actor that ``predict`` and every evaluation run (the critics and
#: target networks are the last snapshot's; they only matter to training on from the averaged model).
AVERAGED_PREFIX = "actor."


def average_actor_snapshots(snapshots: Sequence[str | Path], out: str | Path) -> Path:
    """Write ``out`` (a model ``.zip``): the last snapshot with its actor replaced by the mean actor of all.

    :param snapshots: saved models (``.zip``) of one run, oldest first; the last one gives everything but the actor
    :param out: where the averaged model goes (``.zip`` added if missing)
    :return: the path written
    """
    if len(snapshots) < 2:
        raise ValueError(f"averaging needs at least 2 snapshots, got {len(snapshots)}")
    loaded = [load_from_zip_file(path, device="cpu") for path in snapshots]
    data, params, variables = loaded[-1]
    policy = dict(params["policy"])
    names = [name for name in policy if name.startswith(AVERAGED_PREFIX)]
    for path, (_, other, _) in zip(snapshots, loaded, strict=True):
        if set(other["policy"]) != set(policy) or any(other["policy"][n].shape != policy[n].shape for n in names):
            raise ValueError(f"{path} holds other networks than {snapshots[-1]}: snapshots of one run are needed")
    for name in names:
        if policy[name].is_floating_point():
            policy[name] = th.stack([other["policy"][name] for _, other, _ in loaded]).mean(dim=0)
    out = Path(out).with_suffix(".zip")
    out.parent.mkdir(parents=True, exist_ok=True)
    save_to_zip_file(out, data=data, params={**params, "policy": policy}, pytorch_variables=variables)
    return out
