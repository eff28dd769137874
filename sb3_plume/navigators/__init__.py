"""Hand-coded plume-tracing navigators, fed by what a robot senses (the env's ``info``)."""

from sb3_plume.navigators.base import Navigator, heading_to_action, wrap_angle
from sb3_plume.navigators.bayesian import BayesianNavigator, SourceMap
from sb3_plume.navigators.infotaxis import InfotaxisNavigator
from sb3_plume.navigators.moth import MothNavigator
from sb3_plume.navigators.surge_cast import SurgeCastNavigator
from sb3_plume.navigators.zigzag import ZigzagNavigator

__all__ = [
    "BayesianNavigator", "InfotaxisNavigator", "MothNavigator", "Navigator", "SourceMap", "SurgeCastNavigator",
    "ZigzagNavigator", "heading_to_action", "wrap_angle",
]
