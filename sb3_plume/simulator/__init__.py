"""The Farrell et al. (2002) filament plume model: configuration, wind, filaments, batched simulator."""

from sb3_plume.simulator.config import ZETA_MAX, PlumeConfig
from sb3_plume.simulator.plume import PlumeInstabilityError, PlumeSimulator

__all__ = ["ZETA_MAX", "PlumeConfig", "PlumeInstabilityError", "PlumeSimulator"]
