"""Hand-coded plume-tracing navigators, fed by what a robot senses (the env's ``info``).

The navigators are imported on first use (PEP 562): infotaxis and the Bayesian map need SciPy, which
the env itself does not.
"""

from importlib import import_module
from typing import Any

from sb3_plume.navigators.base import Navigator, heading_to_action, wrap_angle

_LAZY = {
    "BayesianNavigator": "bayesian", "SourceMap": "bayesian", "InfotaxisNavigator": "infotaxis",
    "MothNavigator": "moth", "SurgeCastNavigator": "surge_cast", "ZigzagNavigator": "zigzag",
}


#: Class name of each navigator by its CLI name (``sb3_plume evaluate --method``).
NAVIGATOR_CLASSES = {"moth": "MothNavigator", "surge-cast": "SurgeCastNavigator", "bayesian": "BayesianNavigator",
                     "infotaxis": "InfotaxisNavigator", "zigzag": "ZigzagNavigator"}


def build_navigator(method: str, **kwargs: Any) -> Navigator:
    """The hand-coded navigator of ``method`` (a key of :data:`NAVIGATOR_CLASSES`), its defaults overridden by
    ``kwargs``."""
    if method not in NAVIGATOR_CLASSES:
        raise ValueError(f"unknown navigator {method!r}; choose one of {', '.join(NAVIGATOR_CLASSES)}")
    return __getattr__(NAVIGATOR_CLASSES[method])(**kwargs)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(f"sb3_plume.navigators.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'sb3_plume.navigators' has no attribute {name!r}")


__all__ = [
    "NAVIGATOR_CLASSES", "BayesianNavigator", "InfotaxisNavigator", "MothNavigator", "Navigator", "SourceMap",
    "SurgeCastNavigator", "ZigzagNavigator", "build_navigator", "heading_to_action", "wrap_angle",
]
