"""Quarter turns of the square search area about its centre: the exact symmetries of the F02 physics."""

from __future__ import annotations

import numpy as np

from sb3_plume.simulator import PlumeConfig


def rotate_vector(vector, quarter_turns: int) -> tuple[float, float]:
    """``vector`` turned counter-clockwise by ``quarter_turns`` x 90 deg, exactly (no trigonometry)."""
    x, y = float(vector[0]), float(vector[1])
    for _ in range(quarter_turns % 4):
        x, y = -y, x
    return x, y


def rotate_point(point, quarter_turns: int, config: PlumeConfig | None = None) -> tuple[float, float]:
    """``point`` (m) turned counter-clockwise by ``quarter_turns`` x 90 deg about the area's centre."""
    config = config or PlumeConfig()
    centre = np.array([0.5 * sum(config.x_range), 0.5 * sum(config.y_range)])
    dx, dy = rotate_vector(np.asarray(point, dtype=float) - centre, quarter_turns)
    return float(centre[0] + dx), float(centre[1] + dy)
