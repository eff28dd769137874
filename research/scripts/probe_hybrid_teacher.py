"""Experiment (not kept, research/findings/navigators.md): surge-cast with walls and overshoot casts, handing the
overshot robot to infotaxis.

    python research/scripts/probe_hybrid_teacher.py overshot 5 300 30000  # infotaxis while overshot, then surge-cast
    python research/scripts/probe_hybrid_teacher.py sticky 5 300 30000    # infotaxis for the rest once overshot

Arguments: mode, zeta, trials, trial seed. The Table's start and source (seeds other than the Table's). Infotaxis
updates its posterior from the first step, so it is current when it takes over. Prints the successes and the
mean search time; ``docs/training.md`` ("The overshoot, …") has the numbers it gave (294 and 292 of 300 against
291 for the overshoot casts alone).
"""

from __future__ import annotations

import sys

from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
from sb3_plume.experiments.policies import NavigatorPolicy
from sb3_plume.navigators import InfotaxisNavigator, SurgeCastNavigator
from sb3_plume.navigators.base import Navigator

TEACHER = {"wall_margin": 6, "lost_time": 3, "overshoot_cast": 0.35}


class OvershootToInfotaxis(Navigator):
    """Surge-cast's heading, or infotaxis' while surge-cast is overshot (``sticky``: from then on)."""

    def __init__(self, sticky: bool) -> None:
        super().__init__()
        self.surge_cast = SurgeCastNavigator(**TEACHER)
        self.infotaxis = InfotaxisNavigator()
        self.sticky = sticky
        self.handed_over = False

    def reset(self, info) -> None:
        self.surge_cast.reset(info)
        self.infotaxis.reset(info)
        self.handed_over = False

    def heading(self, info) -> float:
        infotaxis_heading = self.infotaxis.heading(info)  # every step: keeps the posterior current
        surge_cast_heading = self.surge_cast.heading(info)
        overshot = self.surge_cast._overshot
        self.handed_over = (self.handed_over or overshot) if self.sticky else overshot
        return infotaxis_heading if self.handed_over else surge_cast_heading


def main() -> int:
    mode, zeta, episodes, seed = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    if mode not in ("overshot", "sticky"):
        raise SystemExit(f"mode {mode!r} must be 'overshot' or 'sticky'")
    config = EvaluationConfig(episodes=episodes, zeta=zeta, seed=seed, workers=1, progress=False)
    result = evaluate(NavigatorPolicy(OvershootToInfotaxis(sticky=mode == "sticky")), config, method="hybrid")
    print(mode, zeta, seed, f"{result.successes}/{episodes}", round(result.mean_search_time, 1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
