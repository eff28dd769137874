"""Agents trained with this package, shipped as weights-only exports (``policy.pt`` + ``manifest.json``).

Each agent is a folder next to this file with a ``README.md`` that names the command that trained it and
its evaluation. Load one without unpickling anything::

    from sb3_plume import pretrained
    policy = pretrained.load("rtd3_plume")          # a RecurrentTD3Policy (trained by RL)
    action, state = policy.predict(obs, state=None, episode_start=[True], deterministic=True)

On the command line, ``--model pretrained:rtd3_plume`` names the same folder.
"""

from __future__ import annotations

from pathlib import Path

PREFIX = "pretrained:"
_ROOT = Path(__file__).resolve().parent
#: The shipped agent each learned method uses when no model is named (``sb3_plume evaluate --method rtd3``):
#: ``rtd3`` is RecurrentTD3 trained end to end by RL (the paper's method) for a wind from any direction
#: (``rtd3_wind_frame_plume``; ``rtd3_plume`` is the paper's task, the wind along +x), ``rtd3-residual`` RecurrentTD3
#: trained by RL as a correction of a hand-coded surge-cast navigator, ``dagger`` the RecurrentTD3 actor taught by
#: DAgger (no RL).
DEFAULT_AGENTS: dict[str, str] = {"rtd3": "rtd3_wind_frame_plume", "rtd3-residual": "rtd3_residual_plume",
                                  "dagger": "rtd3_dagger_plume", "rdpg": "rdpg_plume", "td3": "td3_plume"}
#: The method that loads each shipped agent (and names its rows); each default agent's is the method it is the
#: default of (a test checks both maps against each other and against the folders).
AGENT_METHODS: dict[str, str] = {"rtd3_plume": "rtd3", "rtd3_wind_frame_plume": "rtd3",
                                 "rtd3_residual_plume": "rtd3-residual", "rtd3_dagger_plume": "dagger",
                                 "rtd3_dagger_plume_zeta2to5": "dagger", "rdpg_plume": "rdpg", "td3_plume": "td3"}


def available() -> list[str]:
    """Names of the shipped agents."""
    return sorted(p.name for p in _ROOT.iterdir() if (p / "manifest.json").is_file())


def path(name: str) -> Path:
    """Folder of the shipped agent ``name``."""
    if name not in available():
        raise ValueError(f"no pretrained agent {name!r}; available: {', '.join(available()) or 'none'}")
    return _ROOT / name


def default_for(method: str) -> str | None:
    """``pretrained:NAME`` of the shipped agent of ``method``, or None when none ships."""
    name = DEFAULT_AGENTS.get(method)
    return None if name is None or name not in available() else PREFIX + name


def resolve(model: str) -> str:
    """``model`` itself, or the folder it names when written ``pretrained:NAME``."""
    return str(path(model[len(PREFIX):])) if model.startswith(PREFIX) else model


def load(name: str, device: str = "cpu"):
    """The policy of the shipped agent ``name`` (``torch.load(weights_only=True)`` underneath)."""
    from sb3_plume.recurrent_td3.export import load_exported_policy

    return load_exported_policy(path(name), device=device)
