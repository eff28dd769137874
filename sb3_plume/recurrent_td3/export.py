"""Share a trained policy safely: weights (``state_dict``) plus a JSON manifest, no pickle.

An SB3 ``.zip`` runs ``cloudpickle.loads`` on load, so it is only fit for resuming one's own runs.
``export_policy`` writes ``policy.pt`` (tensors only, read with ``torch.load(weights_only=True)``)
and ``manifest.json`` (policy class, constructor arguments, spaces, versions); the class and the
activation are looked up in allow-lists, so a manifest can name nothing else to import.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import stable_baselines3
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.torch_layers import FlattenExtractor
from stable_baselines3.td3.policies import TD3Policy
from torch import nn

from sb3_plume.envs.wrappers.stack import model_stack, recorded_stack
from sb3_plume.recurrent_td3.recurrent_policy import RecurrentTD3Policy

FORMAT = "sb3_plume.exported_policy"
FORMAT_VERSION = 1
WEIGHTS_FILE = "policy.pt"
MANIFEST_FILE = "manifest.json"

POLICY_CLASSES: dict[str, type[RecurrentTD3Policy] | type[TD3Policy]] = {
    "RecurrentTD3Policy": RecurrentTD3Policy,
    "TD3Policy": TD3Policy,  # SB3's TD3 / DDPG "MlpPolicy", with its default flatten extractor
}
ACTIVATIONS: dict[str, type[nn.Module]] = {
    cls.__name__: cls for cls in (nn.ReLU, nn.Tanh, nn.ELU, nn.LeakyReLU, nn.GELU, nn.SiLU)
}
# Constructor arguments that describe the networks, per policy class (optimizer settings do not travel).
NETWORK_KWARGS: dict[str, tuple[str, ...]] = {
    "RecurrentTD3Policy": ("net_arch", "features_dim", "rnn_hidden_size", "n_rnn_layers", "rnn_type", "n_critics",
                           "share_critic_rnn", "privileged_state_dim", "critic_memory"),
    "TD3Policy": ("net_arch", "n_critics", "share_features_extractor"),
}


def _box_to_json(space: spaces.Space) -> dict[str, Any]:
    if not isinstance(space, spaces.Box):
        raise ValueError(f"Only Box spaces can be exported, not {space}")
    return {
        "type": "Box",
        "low": space.low.tolist(),
        "high": space.high.tolist(),
        "shape": list(space.shape),
        "dtype": str(space.dtype),
    }


def _box_from_json(data: dict[str, Any]) -> spaces.Box:
    if data.get("type") != "Box":
        raise ValueError(f"Unsupported space in manifest: {data.get('type')!r}")
    dtype = np.dtype(data["dtype"])
    low = np.array(data["low"], dtype=dtype).reshape(data["shape"])
    high = np.array(data["high"], dtype=dtype).reshape(data["shape"])
    return spaces.Box(low=low, high=high, dtype=dtype)  # type: ignore[arg-type]


def export_policy(model: BaseAlgorithm | RecurrentTD3Policy, path: str | Path, env_id: str | None = None) -> Path:
    """
    Write a policy's weights and a JSON manifest into the folder ``path``.

    :param model: A trained ``RecurrentTD3`` / ``RDPG`` / SB3 ``TD3`` (``MlpPolicy``), or its policy; its
        ``env_stack`` attribute (``{"env_wrapper": [...], "env_kwargs": {...}}``: the wrappers and env keywords it was
        trained with, :mod:`sb3_plume.envs.wrappers.stack`), if set, goes into the manifest
    :param path: Folder to create (or overwrite the two files in)
    :param env_id: Gymnasium id of the env the policy was trained on, recorded in the manifest
    :return: The folder
    """
    import sb3_plume

    policy = model.policy if isinstance(model, BaseAlgorithm) else model
    name = type(policy).__name__
    if POLICY_CLASSES.get(name) is not type(policy):
        raise ValueError(f"Only {sorted(POLICY_CLASSES)} can be exported, not {name}")
    params = policy._get_constructor_parameters()
    if name == "TD3Policy" and params.get("features_extractor_class") is not FlattenExtractor:
        raise ValueError("Only TD3 MlpPolicy (FlattenExtractor) can be exported, "
                         f"not {params.get('features_extractor_class')}")
    activation = params["activation_fn"]
    if ACTIVATIONS.get(activation.__name__) is not activation:
        raise ValueError(f"Activation {activation} cannot be exported; use one of {sorted(ACTIVATIONS)}")
    # The wrapper stack and env keywords the policy was trained with, where the model recorded them: an agent
    # trained with, e.g., a log-scaled delta must see the same at test time.
    recorded = model_stack(model)
    manifest = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "policy_class": name,
        "policy_kwargs": {key: params[key] for key in NETWORK_KWARGS[name]} | {"activation_fn": activation.__name__},
        "observation_space": _box_to_json(policy.observation_space),
        "action_space": _box_to_json(policy.action_space),
        "env_id": env_id,
        **(recorded or {}),
        "versions": {
            "sb3_plume": sb3_plume.__version__,
            "stable_baselines3": stable_baselines3.__version__,
            "torch": th.__version__,
        },
    }
    folder = Path(path)
    folder.mkdir(parents=True, exist_ok=True)
    th.save({key: value.detach().cpu() for key, value in policy.state_dict().items()}, folder / WEIGHTS_FILE)
    (folder / MANIFEST_FILE).write_text(json.dumps(manifest, indent=2) + "\n")
    return folder


def load_exported_policy(path: str | Path, device: th.device | str = "cpu") -> RecurrentTD3Policy | TD3Policy:
    """
    Rebuild a policy written by ``export_policy``, without unpickling anything.

    :param path: The folder written by ``export_policy``
    :param device: Device to put the policy on
    :return: The policy, in evaluation mode; use ``policy.predict(obs, state, episode_start)`` (a
        ``TD3Policy`` ignores ``state``: it has none). Where the manifest records the wrapper stack and env keywords
        the policy was trained with (``env_wrapper``, ``env_kwargs``, or the ``observation_env_kwargs`` of earlier
        versions), they are its ``env_stack`` attribute, ``{"env_wrapper": [...], "env_kwargs": {...}}``
    """
    folder = Path(path)
    manifest = json.loads((folder / MANIFEST_FILE).read_text())
    if manifest.get("format") != FORMAT or manifest.get("format_version") != FORMAT_VERSION:
        raise ValueError(f"{folder} does not hold a {FORMAT} version {FORMAT_VERSION}")
    policy_class = POLICY_CLASSES.get(manifest["policy_class"])
    if policy_class is None:
        raise ValueError(f"Unknown policy class in manifest: {manifest['policy_class']!r}")
    kwargs = dict(manifest["policy_kwargs"])
    kwargs["activation_fn"] = ACTIVATIONS[kwargs["activation_fn"]]
    policy = policy_class(
        _box_from_json(manifest["observation_space"]),
        _box_from_json(manifest["action_space"]),
        lr_schedule=lambda _: 0.0,  # inference only: the optimizers are never stepped
        **kwargs,
    )
    state_dict = th.load(folder / WEIGHTS_FILE, map_location=device, weights_only=True)
    policy.load_state_dict(state_dict)
    policy.set_training_mode(False)
    if any(key in manifest for key in ("env_wrapper", "env_kwargs", "observation_env_kwargs")):
        policy.env_stack = recorded_stack(manifest)
    return policy.to(device)
