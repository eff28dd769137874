"""A batch of independent F02 plume simulations stepped together in one compiled loop.

:class:`PlumeSimulator` owns the state of ``n_envs`` plumes (wind grid, boundary noise, filaments,
random stream). Its one time-stepping entry point is :meth:`PlumeSimulator.advance`; sensing is
:meth:`PlumeSimulator.sense`. Every environment may have its own turbulence, mean wind and source.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba import njit

from sb3_plume.simulator.config import PlumeConfig, PlumeInstabilityError
from sb3_plume.simulator.filaments import concentration_at, release_filaments, step_filaments
from sb3_plume.simulator.rng import seed_state
from sb3_plume.simulator.wind import apply_boundary, interpolate, step_corner_noise, step_interior


@njit(cache=True)
def _advance_batch(
    env_ids, n_steps, wind_substeps, release, u, v, u_new, v_new, noise, corners, fx, fy, fr2, count, rng,
    mean_wind, source, gain, white_std, coloured, a, b, x0, x1, y0, y1, dx, dy, diffusivity, dt,
    filament_dt, per_step, initial_radius_sq, dispersion, growth_rate, speed_max,
):
    # One filament step of `filament_dt` s holds `wind_substeps` wind steps of `dt` s.
    for e in env_ids:
        peak = 0.0
        for _ in range(n_steps):
            for _ in range(wind_substeps):
                step_corner_noise(noise[e], corners[e], rng[e], mean_wind[e], coloured, gain[e], a, b,
                                  white_std[e], dt)
                apply_boundary(u[e], v[e], corners[e])
                s = step_interior(u[e], v[e], u_new[e], v_new[e], dx, dy, diffusivity, dt)
                if s > peak:
                    peak = s
            n = step_filaments(fx[e], fy[e], fr2[e], count[e], u[e], v[e], rng[e], x0, x1, y0, y1, dx, dy,
                               dispersion, growth_rate, filament_dt)
            if release:
                n = release_filaments(fx[e], fy[e], fr2[e], n, u[e], v[e], rng[e], source[e, 0], source[e, 1],
                                      per_step, x0, y0, dx, dy, dispersion, growth_rate, initial_radius_sq,
                                      filament_dt)
            count[e] = n
        speed_max[e] = peak


@njit(cache=True)
def _sense(env_ids, px, py, u, v, fx, fy, fr2, count, q, x0, y0, dx, dy, out_c, out_u, out_v):
    for k in range(env_ids.shape[0]):
        e = env_ids[k]
        out_c[k] = concentration_at(fx[e], fy[e], fr2[e], count[e], q, px[k], py[k])
        out_u[k], out_v[k] = interpolate(u[e], v[e], px[k], py[k], x0, y0, dx, dy)


class PlumeSimulator:
    """``n_envs`` independent Farrell (2002) filament plumes.

    Wind: 2-D advection-diffusion PDE on a ``grid_shape`` grid driven by 8 boundary-corner noise
    processes. Filaments: released at ``release_rate`` (1/s) at the source, advected by the local wind,
    dispersed by a random walk of ``dispersion`` (m/sqrt(s)), growing at ``growth_rate`` (m^2/s).

    :param config: shared physical settings; ``zeta``, ``mean_wind`` and ``source`` are per-environment
        starting values that :meth:`configure` can change
    :param n_envs: number of independent plumes (>= 1)
    """

    def __init__(self, config: PlumeConfig | None = None, n_envs: int = 1) -> None:
        if int(n_envs) != n_envs or n_envs < 1:
            raise ValueError(f"n_envs={n_envs!r} must be an integer >= 1")
        self.config = config if config is not None else PlumeConfig()
        self.n_envs = n_envs = int(n_envs)
        nx, ny = self.config.grid_shape
        self.u = np.zeros((n_envs, ny, nx))
        self.v = np.zeros((n_envs, ny, nx))
        self._u_new = np.zeros_like(self.u)
        self._v_new = np.zeros_like(self.v)
        self.noise = np.zeros((n_envs, 4, 2, 2))
        self.corners = np.zeros((n_envs, 4, 2))
        self.count = np.zeros(n_envs, dtype=np.int64)
        self._rng = np.zeros((n_envs, 4), dtype=np.uint64)
        self._speed_max = np.zeros(n_envs)
        self.time = np.zeros(n_envs)  # simulated seconds since the robot could start (s)
        capacity = self._capacity_for(self.config.plume_warmup + 200.0)
        self.fx = np.zeros((n_envs, capacity))
        self.fy = np.zeros((n_envs, capacity))
        self.fr2 = np.zeros((n_envs, capacity))
        self.configs: list[PlumeConfig] = [self.config] * n_envs
        self.mean_wind = np.tile(np.asarray(self.config.mean_wind, dtype=np.float64), (n_envs, 1))
        self.source = np.tile(np.asarray(self.config.source, dtype=np.float64), (n_envs, 1))
        self.gain = np.full(n_envs, self.config.meander_gain())
        self.white_std = np.full(n_envs, math.sqrt(self.config.zeta))
        self._all = np.arange(n_envs, dtype=np.int64)

    # ------------------------------------------------------------------ configuration
    def configure(
        self, env_ids: Sequence[int] | np.ndarray | None = None, *, zeta: float | None = None,
        mean_wind: tuple[float, float] | None = None, source: tuple[float, float] | None = None,
    ) -> None:
        """Change turbulence ``zeta``, mean wind U0 (m/s) or source position (m) of some environments.

        Validated like :class:`PlumeConfig` (stability at the new zeta included); takes effect from the
        next :meth:`advance` (a new source from the next release; call :meth:`reset` for a fresh plume).
        """
        changes = {k: val for k, val in (("zeta", zeta), ("mean_wind", mean_wind), ("source", source))
                   if val is not None}
        if "mean_wind" in changes:
            changes["mean_wind"] = (float(changes["mean_wind"][0]), float(changes["mean_wind"][1]))
        if "source" in changes:
            changes["source"] = (float(changes["source"][0]), float(changes["source"][1]))
        for e in self._ids(env_ids):
            cfg = self.configs[e].replace(**changes)
            self.configs[e] = cfg
            self.mean_wind[e] = cfg.mean_wind
            self.source[e] = cfg.source
            self.gain[e] = cfg.meander_gain()
            self.white_std[e] = math.sqrt(cfg.zeta)

    # ------------------------------------------------------------------ time stepping
    def reset(self, rngs: Sequence[np.random.Generator], env_ids: Sequence[int] | np.ndarray | None = None,
              ) -> None:
        """Start fresh plumes: mean flow everywhere, corner noise drawn from its stationary law, then
        ``wind_spinup`` s of wind alone and ``plume_warmup`` s of release before time 0.

        :param rngs: one generator per environment in ``env_ids``; all randomness derives from them
        """
        ids = self._ids(env_ids)
        if len(rngs) != len(ids):
            raise ValueError(f"got {len(rngs)} generators for {len(ids)} environments")
        cfg = self.config
        for e, rng in zip(ids, rngs, strict=True):
            self._rng[e] = seed_state(rng)
            self.u[e] = self.mean_wind[e, 0]
            self.v[e] = self.mean_wind[e, 1]
            if cfg.boundary_noise == "coloured":
                # Stationary law of x'' + b x' + a x = G a n: Var[x] = G^2 a/(2b), Var[x'] = a Var[x].
                var_x = self.gain[e] ** 2 * cfg.meander_a / (2.0 * cfg.meander_b)
                self.noise[e, :, :, 0] = rng.normal(0.0, math.sqrt(var_x), size=(4, 2))
                self.noise[e, :, :, 1] = rng.normal(0.0, math.sqrt(cfg.meander_a * var_x), size=(4, 2))
            else:
                self.noise[e] = 0.0
            self.count[e] = 0
        self._run(ids, cfg.wind_spinup, release=False)
        self._run(ids, cfg.plume_warmup, release=True)
        self.time[ids] = 0.0

    def advance(self, seconds: float, env_ids: Sequence[int] | np.ndarray | None = None) -> None:
        """Advance the plumes of ``env_ids`` (default: all) by ``seconds`` (s), a multiple of ``filament_dt``."""
        ids = self._ids(env_ids)
        self._run(ids, seconds, release=True, check=False)
        # The clock moves before the check, so that a caller that catches the error and ends the diverged
        # episodes (see :meth:`unstable`) keeps every other plume consistent.
        self.time[ids] += seconds
        self._check_stable(ids)

    def _run(self, ids: np.ndarray, seconds: float, *, release: bool, check: bool = True) -> None:
        cfg = self.config
        n_steps = int(round(seconds / cfg.filament_dt))
        if abs(n_steps * cfg.filament_dt - seconds) > 1e-6 * max(1.0, seconds):
            raise ValueError(f"seconds={seconds!r} must be a whole multiple of filament_dt={cfg.filament_dt!r} s")
        if n_steps <= 0 or ids.size == 0:
            return
        self._ensure_capacity(int(self.count[ids].max()) + self._releases(n_steps) * release)
        (x0, x1), (y0, y1) = cfg.x_range, cfg.y_range
        dx, dy = cfg.spacing
        _advance_batch(
            ids, n_steps, cfg.wind_substeps, release, self.u, self.v, self._u_new, self._v_new, self.noise,
            self.corners, self.fx, self.fy, self.fr2, self.count, self._rng, self.mean_wind, self.source,
            self.gain, self.white_std, cfg.boundary_noise == "coloured", cfg.meander_a, cfg.meander_b,
            x0, x1, y0, y1, dx, dy, cfg.diffusivity, cfg.dt, cfg.filament_dt, cfg.releases_per_step,
            cfg.initial_radius_sq, cfg.dispersion, cfg.growth_rate, self._speed_max,
        )
        if check:
            self._check_stable(ids)

    def unstable(self, env_ids: Sequence[int] | np.ndarray | None = None) -> np.ndarray:
        """Which plumes of ``env_ids`` (default all) left the stable range in their last advance (bool per id).

        After a :class:`PlumeInstabilityError` every plume of the call has advanced; this names the diverged
        ones, whose wind field stays meaningless until they are :meth:`reset`.
        """
        ids = self._ids(env_ids)
        cfg = self.config
        return ~(self._speed_max[ids] <= min(cfg.spacing) / cfg.dt)

    def _check_stable(self, ids: np.ndarray) -> None:
        cfg = self.config
        limit = min(cfg.spacing) / cfg.dt
        peak = self._speed_max[ids]
        bad = self.unstable(ids)
        if bad.any():
            e = int(ids[np.argmax(bad)])
            raise PlumeInstabilityError(
                f"wind speed {peak[np.argmax(bad)]!r} m/s in environment {e} (zeta={self.configs[e].zeta}) "
                f"exceeds the stable limit min(dx, dy)/dt = {limit:.3g} m/s; lower dt or zeta"
            )

    def _releases(self, n_steps: int) -> int:
        return n_steps * self.config.releases_per_step

    def _capacity_for(self, seconds: float) -> int:
        return self._releases(int(round(seconds / self.config.filament_dt)))

    def _ensure_capacity(self, needed: int) -> None:
        capacity = self.fx.shape[1]
        if needed <= capacity:
            return
        new_capacity = max(needed, 2 * capacity)
        for name in ("fx", "fy", "fr2"):
            old = getattr(self, name)
            grown = np.zeros((self.n_envs, new_capacity))
            grown[:, :capacity] = old
            setattr(self, name, grown)

    # ------------------------------------------------------------------ sensing
    def sense(self, points: np.ndarray, env_ids: Sequence[int] | np.ndarray | None = None,
              ) -> tuple[np.ndarray, np.ndarray]:
        """Concentration (molecules/cm^3) and wind (m/s) at one point (m) per environment.

        :param points: (len(env_ids), 2) positions, one per environment
        :return: concentration (n,) and wind (n, 2)
        """
        ids = self._ids(env_ids)
        pts = np.asarray(points, dtype=np.float64).reshape(ids.size, 2)
        cfg = self.config
        conc = np.empty(ids.size)
        wind_u = np.empty(ids.size)
        wind_v = np.empty(ids.size)
        dx, dy = cfg.spacing
        _sense(ids, pts[:, 0].copy(), pts[:, 1].copy(), self.u, self.v, self.fx, self.fy, self.fr2,
               self.count, cfg.filament_strength, cfg.x_range[0], cfg.y_range[0], dx, dy, conc, wind_u, wind_v)
        return conc, np.stack([wind_u, wind_v], axis=1)

    def filaments(self, env_id: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Live filament centres (n, 2) in m and squared radii (n,) in m^2 of one environment (copies)."""
        n = int(self.count[env_id])
        return np.stack([self.fx[env_id, :n], self.fy[env_id, :n]], axis=1), self.fr2[env_id, :n].copy()

    def node_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """x (nx,) and y (ny,) coordinates (m) of the wind-grid nodes."""
        nx, ny = self.config.grid_shape
        return (np.linspace(*self.config.x_range, nx), np.linspace(*self.config.y_range, ny))

    def _ids(self, env_ids: Sequence[int] | np.ndarray | None) -> np.ndarray:
        if env_ids is None:
            return self._all
        ids = np.asarray(env_ids, dtype=np.int64).reshape(-1)
        if ids.size and (ids.min() < 0 or ids.max() >= self.n_envs):
            raise ValueError(f"env_ids={ids.tolist()!r} must lie in [0, {self.n_envs - 1}]")
        return ids
