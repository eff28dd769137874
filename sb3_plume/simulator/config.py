"""Parameters of the Farrell et al. (2002) filament plume model, with their units and valid ranges.

Every parameter is checked in :meth:`PlumeConfig.validate`; a bad value raises a ``ValueError`` that
names the value and the accepted range, so the simulator never runs into NaN silently.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Literal

BoundaryNoise = Literal["coloured", "white"]

#: Highest turbulence parameter accepted. Above it the calibrated corner noise (std 0.14·ζ^1.5 m/s)
#: exceeds ~6 m/s and the explicit wind scheme leaves its stable range on a 5-m grid.
ZETA_MAX = 10.0


def _check_range(name: str, value: float, low: float, high: float, *, low_open: bool = False) -> None:
    """Raise a ValueError naming ``value`` unless it is finite and inside [low, high] (or (low, high])."""
    bracket = "(" if low_open else "["
    if not math.isfinite(value) or value < low or (low_open and value == low) or value > high:
        raise ValueError(f"{name}={value!r} is outside the accepted range {bracket}{low}, {high}]")


def _is_whole(value: float) -> bool:
    return abs(value - round(value)) < 1e-6 and round(value) >= 1


class PlumeInstabilityError(ValueError):
    """The explicit wind scheme left its stable range (a speed too high for the time step, or NaN)."""


@dataclass(frozen=True)
class PlumeConfig:
    """Settings of one plume simulation. Lengths in m, times in s, speeds in m/s.

    :param x_range: search-area extent along x (m); the paper's area is [0, 100]
    :param y_range: search-area extent along y (m); the paper's area is [-50, 50]
    :param grid_shape: wind-grid nodes (nx, ny), boundary ring included; 21 x 21 gives 5-m spacing
    :param diffusivity: K, the wind field's diffusivity (m^2/s); F02 uses 1-30, 20 is the default
    :param dt: time step (s) of the wind PDE and the corner noise
    :param filament_dt: time step (s) of the filaments (advection, random walk, growth, release); a
        whole multiple of ``dt``, and ``release_rate * filament_dt`` must be a whole number
    :param mean_wind: U0, the mean flow (m/s) added to the boundary noise
    :param zeta: the paper's turbulence parameter (dimensionless), 0 (steady) to ``ZETA_MAX``
    :param boundary_noise: ``"coloured"``: F02's large-meander filter on unit white noise with gain
        ``meander_gain_coefficient * zeta ** meander_gain_exponent`` (reading B, calibrated);
        ``"white"``: corner values ``U0 + N(0, zeta)`` drawn afresh every step (the paper's literal words)
    :param meander_a: a of F02's corner filter H(s) = G a / (s^2 + b s + a) (1/s^2)
    :param meander_b: b of that filter (1/s)
    :param meander_gain_coefficient: c in G(zeta) = c * zeta^p (m/s per unit noise)
    :param meander_gain_exponent: p in G(zeta) = c * zeta^p
    :param source: odour source position (m)
    :param release_rate: filaments released per second at the source (1/s); the paper uses 10
    :param source_strength: Q-bar, molecules released per second (molecules/s); each filament carries
        ``source_strength / release_rate`` molecules
    :param dispersion: sigma of the filaments' centre-line-relative random walk (m/sqrt(s))
    :param growth_rate: gamma in R^2(t) = R^2(0) + gamma t (m^2/s)
    :param initial_radius_sq: R^2(0) of a new filament (m^2)
    :param wind_spinup: time the wind runs before the first filament is released (s)
    :param plume_warmup: time the plume develops before the robot starts (s)
    """

    x_range: tuple[float, float] = (0.0, 100.0)
    y_range: tuple[float, float] = (-50.0, 50.0)
    grid_shape: tuple[int, int] = (21, 21)
    diffusivity: float = 20.0
    dt: float = 0.1
    filament_dt: float = 0.5
    mean_wind: tuple[float, float] = (1.0, 0.0)
    zeta: float = 2.0
    boundary_noise: BoundaryNoise = "coloured"
    meander_a: float = 0.04
    meander_b: float = 0.04
    meander_gain_coefficient: float = 0.2
    meander_gain_exponent: float = 1.5
    source: tuple[float, float] = (20.0, 0.0)
    release_rate: float = 10.0
    source_strength: float = 8.3e9
    dispersion: float = 0.5
    growth_rate: float = 0.001
    initial_radius_sq: float = 0.001
    wind_spinup: float = 10.0
    plume_warmup: float = 100.0

    def __post_init__(self) -> None:
        self.validate()

    # ----------------------------------------------------------------- derived quantities
    @property
    def spacing(self) -> tuple[float, float]:
        """Grid spacing (dx, dy) in m."""
        nx, ny = self.grid_shape
        return (
            (self.x_range[1] - self.x_range[0]) / (nx - 1),
            (self.y_range[1] - self.y_range[0]) / (ny - 1),
        )

    @property
    def wind_substeps(self) -> int:
        """Wind steps of ``dt`` per filament step of ``filament_dt``."""
        return int(round(self.filament_dt / self.dt))

    @property
    def releases_per_step(self) -> int:
        """Filaments released per filament step."""
        return int(round(self.release_rate * self.filament_dt))

    @property
    def filament_strength(self) -> float:
        """Molecules carried by one filament (molecules)."""
        return self.source_strength / self.release_rate

    def meander_gain(self, zeta: float | None = None) -> float:
        """Gain G of the coloured corner noise at turbulence ``zeta`` (m/s per unit white noise)."""
        z = self.zeta if zeta is None else zeta
        return self.meander_gain_coefficient * z**self.meander_gain_exponent

    def corner_noise_std(self, zeta: float | None = None) -> float:
        """Stationary standard deviation of one boundary-corner velocity component (m/s).

        Coloured: x'' + b x' + a x = G a n(t) has Var[x] = G^2 a / (2 b). White: sqrt(zeta).
        """
        z = self.zeta if zeta is None else zeta
        if self.boundary_noise == "white":
            return math.sqrt(z)
        return self.meander_gain(z) * math.sqrt(self.meander_a / (2.0 * self.meander_b))

    def stable_dt(self, zeta: float | None = None) -> float:
        """Largest stable time step (s) for the explicit wind scheme at turbulence ``zeta``.

        Diffusion (2-D, coefficient D = K/2): dt <= min(dx, dy)^2 / (4 D) = min(dx, dy)^2 / (2 K).
        Advection, with u_max = |U0| + 4 corner std: the CFL condition dt <= min(dx, dy) / u_max, and the
        von Neumann condition of centred differences with explicit Euler, u_max^2 dt <= 2 D = K.
        """
        d = min(self.spacing)
        u_max = math.hypot(*self.mean_wind) + 4.0 * self.corner_noise_std(zeta)
        limit = d * d / (2.0 * self.diffusivity)
        if u_max > 0:
            limit = min(limit, d / u_max, self.diffusivity / u_max**2)
        return limit

    # ------------------------------------------------------------------------ validation
    def validate(self) -> None:
        """Raise ``ValueError`` naming the first invalid setting and its accepted range."""
        for name in ("x_range", "y_range"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
                raise ValueError(f"{name}={(lo, hi)!r} must be two finite numbers with low < high")
        nx, ny = self.grid_shape
        if int(nx) != nx or int(ny) != ny or nx < 3 or ny < 3 or nx > 401 or ny > 401:
            raise ValueError(f"grid_shape={self.grid_shape!r} must be two integers in [3, 401]")
        _check_range("diffusivity", self.diffusivity, 0.0, 1e3, low_open=True)
        _check_range("zeta", self.zeta, 0.0, ZETA_MAX)
        if self.boundary_noise not in ("coloured", "white"):
            raise ValueError(f"boundary_noise={self.boundary_noise!r} must be 'coloured' or 'white'")
        _check_range("meander_a", self.meander_a, 0.0, 1e3, low_open=True)
        _check_range("meander_b", self.meander_b, 0.0, 1e3, low_open=True)
        _check_range("meander_gain_coefficient", self.meander_gain_coefficient, 0.0, 1e3)
        _check_range("meander_gain_exponent", self.meander_gain_exponent, 0.0, 4.0)
        for i, axis in enumerate("xy"):
            _check_range(f"mean_wind[{i}] (U0_{axis})", self.mean_wind[i], -20.0, 20.0)
        self.check_inside("source", self.source)
        _check_range("release_rate", self.release_rate, 0.0, 1e3, low_open=True)
        _check_range("source_strength", self.source_strength, 0.0, 1e20, low_open=True)
        _check_range("dispersion", self.dispersion, 0.0, 100.0)
        _check_range("growth_rate", self.growth_rate, 0.0, 100.0)
        _check_range("initial_radius_sq", self.initial_radius_sq, 0.0, 100.0, low_open=True)
        _check_range("wind_spinup", self.wind_spinup, 0.0, 1e5)
        _check_range("plume_warmup", self.plume_warmup, 0.0, 1e5)
        limit = self.stable_dt()
        _check_range("dt", self.dt, 0.0, limit, low_open=True)
        _check_range("filament_dt", self.filament_dt, 0.0, 10.0, low_open=True)
        if not _is_whole(self.filament_dt / self.dt):
            raise ValueError(f"filament_dt={self.filament_dt!r} must be a whole multiple of dt={self.dt!r} s")
        per_step = self.release_rate * self.filament_dt
        if not _is_whole(per_step) or not 1 <= round(per_step) <= 1000:
            raise ValueError(
                f"release_rate*filament_dt={per_step!r} must be a whole number of filaments in [1, 1000]"
            )

    def contains(self, point: tuple[float, float]) -> bool:
        """Whether ``point`` (m) lies inside the search area, walls included (False for NaN)."""
        x, y = float(point[0]), float(point[1])
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        return x0 <= x <= x1 and y0 <= y <= y1

    def check_inside(self, name: str, point: tuple[float, float]) -> None:
        """Raise ``ValueError`` unless ``point`` (m) lies inside the search area."""
        x, y = float(point[0]), float(point[1])
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        if not self.contains((x, y)):
            raise ValueError(
                f"{name}={(x, y)!r} is outside the search area x in [{x0}, {x1}], y in [{y0}, {y1}] (m)"
            )

    def replace(self, **changes: object) -> PlumeConfig:
        """A validated copy with ``changes`` applied."""
        return replace(self, **changes)  # type: ignore[arg-type]

    def to_dict(self) -> dict[str, object]:
        """Plain-data view, for manifests and logs."""
        return asdict(self)
