"""Drawing of the search area like the paper's Fig. 4: filaments, wind arrows, source, robot path.

matplotlib is imported here only, when rendering is first asked for.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from sb3_plume.simulator import PlumeConfig

if TYPE_CHECKING:
    from sb3_plume.envs.task import PlumeTask

#: Rendered frame size in pixels (width = height).
FRAME_SIZE = 480


def style_area_axes(ax, config: PlumeConfig) -> None:
    """Limits, equal aspect and metre labels of a plot of the search area."""
    ax.set_xlim(*config.x_range)
    ax.set_ylim(*config.y_range)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


class PlumeRenderer:
    """Draws one robot of a :class:`PlumeTask` into an RGB array of ``FRAME_SIZE`` x ``FRAME_SIZE``."""

    def __init__(self, config: PlumeConfig, fps: int = 10, human: bool = False) -> None:
        import matplotlib

        if not human:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        self._plt = plt
        self.config = config
        self.fps = fps
        self.human = human
        dpi = 80
        self.fig = plt.figure(figsize=(FRAME_SIZE / dpi, FRAME_SIZE / dpi), dpi=dpi)
        self.ax = self.fig.add_axes((0.1, 0.08, 0.86, 0.86))
        if human:
            plt.ion()
            self.fig.show()

    def draw(self, task: PlumeTask, i: int) -> np.ndarray:
        ax, cfg = self.ax, self.config
        ax.clear()
        pos, _ = task.sim.filaments(i)
        ax.scatter(pos[:, 0], pos[:, 1], s=2, c="0.55", label="filaments")
        xs, ys = task.sim.node_coordinates()
        step = 2  # every other node keeps the arrows readable
        gx, gy = np.meshgrid(xs[::step], ys[::step])
        ax.quiver(gx, gy, task.sim.u[i, ::step, ::step], task.sim.v[i, ::step, ::step], color="tab:cyan",
                  width=0.003, scale=40)
        path = np.asarray(task.trajectories[i])
        ax.plot(path[:, 0], path[:, 1], color="tab:blue", lw=1.2, label="robot path")
        ax.plot(path[-1, 0], path[-1, 1], "o", color="tab:blue", ms=6)
        src = task.sim.source[i]
        ax.plot(src[0], src[1], "*", color="tab:red", ms=14, label="source")
        style_area_axes(ax, cfg)
        ax.set_title(f"t = {task.time[i]:.0f} s, zeta = {task.sim.configs[i].zeta:g}", fontsize=10)
        self.fig.canvas.draw()
        frame = np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()
        if self.human:
            self._plt.pause(1.0 / self.fps)
        return frame

    def close(self) -> None:
        self._plt.close(self.fig)
