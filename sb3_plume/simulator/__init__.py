"""The Farrell et al. (2002) filament plume model: configuration, wind, filaments, batched simulator.

``PlumeSimulator`` (numba kernels) is imported on first use, so that configuring a plume does not
load numba.
"""

from typing import Any

from sb3_plume.simulator.config import ZETA_MAX, PlumeConfig, PlumeInstabilityError


def __getattr__(name: str) -> Any:
    if name == "PlumeSimulator":
        from sb3_plume.simulator import plume

        return getattr(plume, name)
    raise AttributeError(f"module 'sb3_plume.simulator' has no attribute {name!r}")


__all__ = ["ZETA_MAX", "PlumeConfig", "PlumeInstabilityError", "PlumeSimulator"]
