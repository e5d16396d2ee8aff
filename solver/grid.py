"""Structured C-grids around an airfoil by explicit normal marching with smoothing.

DATA LAYOUT (agreed with the flow solver; do not change)
---------------------------------------------------------
``StructuredGrid.x, .y``: float64, C-contiguous NODE coordinates, shape (ni + 1, nj + 1),
ni = n_wall + 2 n_wake, nj = n_normal.

* i runs along the C line: i = 0 is the lower outflow end of the wake cut; the lower wake cut runs
  upstream to the trailing edge (TE) at i = i_te_lower = n_wake; the LOWER surface runs TE -> LE
  (the LE is node i_te_lower + n_wall/2), the UPPER surface LE -> TE up to i = i_te_upper =
  n_wake + n_wall; the upper wake cut runs downstream to the upper outflow end i = ni.
* j = 0 is the wall and the wake cut, j = nj the far field. The lines i = 0 and i = ni are the
  outflow boundaries.
* Wake cut: node (i, 0) coincides exactly with node (ni - i, 0) for 0 <= i <= i_te_lower (the TE
  node is shared by i_te_lower and i_te_upper). Cell (i, 0) with i < n_wake and cell
  (ni - 1 - i, 0) are neighbours across the cut: their j = 0 faces are the same segment with
  opposite orientation.
* Cell (i, j), 0 <= i < ni, 0 <= j < nj, has the nodes (i, j), (i+1, j), (i+1, j+1), (i, j+1)
  in this order, which is COUNTER-CLOCKWISE in the (x, y) plane: the (i, j) system is
  right-handed everywhere (on the lower wake i points upstream (-x) and j down (-y)), so every
  valid cell has a POSITIVE shoelace area (see solver.metrics).

Generation (`make_grid`)
------------------------
1. Wall nodes: ``Airfoil.surface_points`` (Vinokur clustering at LE and TE). Wake cut: the
   horizontal line y = 0 from the TE to x = 1 + farfield_radius, geometric cells starting at the
   TE surface spacing.
2. Normal marching (in the spirit of hyperbolic grid generation, Steger & Chaussee, SIAM J. Sci.
   Stat. Comput. 1, 1980, but explicit): layer j+1 = layer j + ds_j (cos theta_i, sin theta_i).
   ds_j is a geometric distribution from ``wall_spacing`` to a total distance
   ``farfield_radius`` (the same for every i). theta_i is the angle of the unit normal of layer
   j (left of the i direction, central differences), (a) smoothed by Jacobi averaging along i,
   1 + SMOOTHING_PER_STEP ds_j / (smallest node spacing) passes (at most
   NORMAL_SMOOTHING_PASSES_MAX), then (b) replaced by its least-squares NON-INCREASING fit
   along i (pool adjacent violators). (b) guarantees a positive area for every marched cell
   (the normal turns monotonically, as on a convex body), so the concave corners that the sharp
   TE forms with the wake cut cannot fold. The outflow end nodes march straight down (i = 0) and
   up (i = ni).
   After each step the nodes of the new layer slide along the layer toward the mid points of
   their neighbours (TANGENTIAL_PASSES (d / (d + TANGENTIAL_SCALE))^2 Jacobi passes at wall
   distance d, the slide softly capped at TANGENTIAL_SLIDE ds_j so a j line turns by less than
   ~9 deg per layer); this evens the spacing far from the body and leaves the first layers
   orthogonal to the wall. Generation takes milliseconds (numba).
3. Every cell is checked: a cell that is not a strictly convex counter-clockwise quadrilateral
   (area <= 0, or any corner triangle of area <= 0) raises `GridError` naming (i, j).

The far field is therefore a curve at distance farfield_radius from the C line: a half circle
ahead of the airfoil, straight lines y = +-R above and below the wake, and the outflow lines
x = 1 + R. Known look: the lines leaving the TE region (clustered surface and first wake
nodes, marched in parallel by step (b)) stay bunched in a narrow band out to the far field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from numbers import Integral
from typing import ClassVar

import numpy as np
from numba import njit
from scipy.optimize import brentq

from solver.airfoils import Airfoil, get_airfoil
from solver.errors import ConfigError

TANGENTIAL_PASSES = 20
TANGENTIAL_SCALE = 1.0
TANGENTIAL_SLIDE = 0.15
NORMAL_SMOOTHING_PASSES_MAX = 200
SMOOTHING_PER_STEP = 4.0
MAX_NORMAL_GROWTH = 1.3  # largest wall-normal growth ratio a RANS level accepts (rans_level)


def turbulent_wall_spacing(reynolds: float, yplus: float = 1.0) -> float:
    """First-cell height (chords) of y+ wall units at Re (on c_ref = 1), from the turbulent
    flat-plate friction at x = c_ref, cf = 0.026 Re^(-1/7) (White, Viscous Fluid Flow, 2006,
    eq. 6-70): dy = y+ / (Re u_tau), u_tau = sqrt(cf / 2). Re = 20.7e6 gives 1.41e-6; the
    cell centre then sits at y+ / 2 (the leading-edge region has higher friction)."""
    if not reynolds > 0.0:
        raise ConfigError(f"reynolds={reynolds!r} is not allowed: need > 0")
    cf = 0.026 * reynolds ** (-1.0 / 7.0)
    return yplus / (reynolds * math.sqrt(0.5 * cf))


class GridError(ConfigError):
    """A grid has a folded or degenerate cell (area <= 0)."""


def check_wake_spacing_growth(value: float) -> None:
    """Raise ConfigError naming `value` unless 1 <= value <= MAX_NORMAL_GROWTH (the growth of
    the first wall-normal step along the wake cut, `GridSpec`, `solver.stepper.CfdConfig`)."""
    if not 1.0 <= value <= MAX_NORMAL_GROWTH:
        raise ConfigError(
            f"wake_spacing_growth={value!r} is not allowed: need 1 <= growth <= {MAX_NORMAL_GROWTH}"
        )


@dataclass(frozen=True)
class GridSpec:
    """Sizes and spacings of a C-grid (lengths in chords).

    n_wall: cells around the airfoil (both sides, even); n_wake: cells on each wake cut line;
    n_normal: cells from the wall to the far field; farfield_radius: distance of the far field
    (and the wake length); wall_spacing: first-cell height at the wall (2e-3 suits Euler on the
    coarse level; ~1e-6 gives y+ ~ 1 at Re = 20.7e6); le_spacing, te_spacing: surface cell length
    at the LE and TE. The wake cells start at te_spacing and grow geometrically to the outflow
    (the growth ratio is reported by `StructuredGrid.quality`). wake_spacing_growth: factor per
    wake cell by which the first wall-normal step along the wake cut grows from the wall
    spacing at the TE (1 = the wall spacing along the whole cut, this class's default;
    `normal_steps`): the RANS grids otherwise carry y+ ~ 1 cells (aspect ratio 1e3 - 1e5) down
    the whole wake, where the implicit iteration stalls. `solver.stepper.CfdConfig` sets it per
    level from one coarse-level value (1.3 for rans-sa; docs/validation/rans/README.md, 8.2).
    """

    n_wall: int = 256
    n_wake: int = 48
    n_normal: int = 64
    farfield_radius: float = 20.0
    wall_spacing: float = 1e-3
    le_spacing: float = 2e-3
    te_spacing: float = 2e-3
    wake_spacing_growth: float = 1.0

    LEVELS: ClassVar[dict[str, int]] = {"coarse": 0, "medium": 1, "fine": 2}

    def __post_init__(self) -> None:
        if not (isinstance(self.n_wall, Integral) and self.n_wall >= 16 and self.n_wall % 2 == 0):
            raise ConfigError(f"n_wall={self.n_wall!r} is not allowed: need an even int >= 16")
        for name in ("n_wake", "n_normal"):
            value = getattr(self, name)
            if not (isinstance(value, Integral) and value >= 4):
                raise ConfigError(f"{name}={value!r} is not allowed: need an int >= 4")
        if not 2.0 <= self.farfield_radius <= 1000.0:
            raise ConfigError(
                f"farfield_radius={self.farfield_radius!r} is not allowed: need 2 <= R <= 1000"
            )
        if not 0.0 < self.wall_spacing < self.farfield_radius / self.n_normal:
            raise ConfigError(
                f"wall_spacing={self.wall_spacing!r} is not allowed: need 0 < wall_spacing < "
                f"farfield_radius / n_normal = {self.farfield_radius / self.n_normal:g}"
            )
        uniform = 2.0 / self.n_wall
        for name in ("le_spacing", "te_spacing"):
            value = getattr(self, name)
            if not 0.0 < value < uniform:
                raise ConfigError(
                    f"{name}={value!r} is not allowed: need 0 < {name} < 2 / n_wall = {uniform:g}"
                )
        check_wake_spacing_growth(self.wake_spacing_growth)

    @classmethod
    def level(cls, name: str, **overrides: float) -> GridSpec:
        """Named level: coarse 128/24/32 cells, medium 256/48/64, fine 512/96/128
        (n_wall/n_wake/n_normal); each level doubles the cells per direction and halves
        wall_spacing (2e-3, 1e-3, 5e-4) and the LE/TE spacings (4e-3, 2e-3, 1e-3).
        ``overrides`` replace single fields, e.g. ``GridSpec.level("fine", wall_spacing=1e-6)``.
        """
        if name not in cls.LEVELS:
            raise ConfigError(f"grid level {name!r} is not known: allowed are {list(cls.LEVELS)}")
        k = 2 ** cls.LEVELS[name]
        spec = cls(
            n_wall=128 * k,
            n_wake=24 * k,
            n_normal=32 * k,
            wall_spacing=2e-3 / k,
            le_spacing=4e-3 / k,
            te_spacing=4e-3 / k,
        )
        return replace(spec, **overrides)

    @classmethod
    def rans_level(
        cls, name: str, reynolds: float, *, yplus: float = 1.0, **overrides: float
    ) -> GridSpec:
        """Named level for RANS at Reynolds number `reynolds`: the Euler level with the wall
        spacing `turbulent_wall_spacing(reynolds, yplus)` halved per level (so y+ <= yplus on
        every level) and twice its wall-normal cells (64 / 128 / 256), giving wall-normal growth
        ratios 1.27 / 1.12 / 1.06 at Re = 20.7e6, R = 20. ``overrides`` replace single fields.
        Raises ConfigError if the growth ratio exceeds MAX_NORMAL_GROWTH."""
        base = cls.level(name)
        k = 2 ** cls.LEVELS[name]
        fields = {
            "wall_spacing": turbulent_wall_spacing(reynolds, yplus) / k,
            "n_normal": 2 * base.n_normal,
            **overrides,
        }
        spec = replace(base, **fields)
        if spec.normal_growth > MAX_NORMAL_GROWTH:
            raise ConfigError(
                f"RANS grid {name!r} at reynolds={reynolds:g}: wall-normal growth ratio "
                f"{spec.normal_growth:.3f} exceeds {MAX_NORMAL_GROWTH}: use more n_normal cells "
                "or a larger wall spacing"
            )
        return spec

    @property
    def normal_growth(self) -> float:
        """Ratio of consecutive wall-normal spacings (the geometric distribution's ratio)."""
        pts = geometric_distribution(self.n_normal, self.wall_spacing, self.farfield_radius)
        return float((pts[2] - pts[1]) / (pts[1] - pts[0]))


@dataclass(frozen=True, eq=False)
class StructuredGrid:
    """Node coordinates of a C-grid and its index bookkeeping (layout: module docstring)."""

    x: np.ndarray
    y: np.ndarray
    spec: GridSpec
    airfoil: str
    i_te_lower: int = field(init=False)
    i_te_upper: int = field(init=False)
    ni: int = field(init=False)
    nj: int = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", np.ascontiguousarray(self.x, dtype=np.float64))
        object.__setattr__(self, "y", np.ascontiguousarray(self.y, dtype=np.float64))
        ni = self.spec.n_wall + 2 * self.spec.n_wake
        nj = self.spec.n_normal
        if self.x.shape != (ni + 1, nj + 1) or self.y.shape != (ni + 1, nj + 1):
            raise GridError(
                f"node arrays of shape {self.x.shape}, {self.y.shape} do not match the spec: "
                f"need {(ni + 1, nj + 1)}"
            )
        object.__setattr__(self, "ni", ni)
        object.__setattr__(self, "nj", nj)
        object.__setattr__(self, "i_te_lower", self.spec.n_wake)
        object.__setattr__(self, "i_te_upper", self.spec.n_wake + self.spec.n_wall)

    @property
    def i_le(self) -> int:
        """Node index of the leading edge on j = 0."""
        return self.i_te_lower + self.spec.n_wall // 2

    def wall_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """Wall node coordinates (j = 0, i = i_te_lower..i_te_upper), n_wall + 1 each (copies)."""
        sl = slice(self.i_te_lower, self.i_te_upper + 1)
        return self.x[sl, 0].copy(), self.y[sl, 0].copy()

    def with_nodes(self, x: np.ndarray, y: np.ndarray) -> StructuredGrid:
        """The same grid with new node coordinates (e.g. deformed), checked for folded cells."""
        grid = StructuredGrid(x=x, y=y, spec=self.spec, airfoil=self.airfoil)
        check_cells(grid.x, grid.y)
        return grid

    def quality(self) -> dict[str, float]:
        """Quality figures: see `cell_quality`."""
        return cell_quality(self.x, self.y)


def make_grid(airfoil: str | Airfoil, spec: GridSpec | str = "medium") -> StructuredGrid:
    """Generate the C-grid of ``airfoil`` (a name for `get_airfoil` or an Airfoil) for ``spec``
    (a GridSpec or a level name). Raises GridError if a cell folds."""
    foil = get_airfoil(airfoil) if isinstance(airfoil, str) else airfoil
    if isinstance(spec, str):
        spec = GridSpec.level(spec)
    xw, yw = foil.surface_points(spec.n_wall, spec.le_spacing, spec.te_spacing)
    wake = 1.0 + geometric_distribution(spec.n_wake, spec.te_spacing, spec.farfield_radius)
    x0 = np.concatenate((wake[::-1], xw[1:-1], wake))
    y0 = np.concatenate((np.zeros(spec.n_wake + 1), yw[1:-1], np.zeros(spec.n_wake + 1)))
    x0[spec.n_wake] = x0[spec.n_wake + spec.n_wall] = xw[0]
    x, y = march(np.ascontiguousarray(x0), np.ascontiguousarray(y0), normal_steps(spec))
    check_cells(x, y)
    return StructuredGrid(x=x, y=y, spec=spec, airfoil=foil.name)


def normal_steps(spec: GridSpec) -> np.ndarray:
    """Wall-normal steps ds[i, j] of every node i of the C line. The airfoil nodes take the
    geometric distribution from the wall spacing over the far-field radius (`base`). Along each
    wake cut the first step grows by spec.wake_spacing_growth per wake cell from the trailing
    edge, h_k = wall_spacing q^k (capped at 1/4 of the uniform step), and wake node k takes
    ds = max(base, h_k): uniform steps h_k until the base distribution outgrows them (so the
    growth ratio stays the base one), then the base steps scaled down by the length added
    (a fraction 1e-4 - 1e-3) so that every column still spans the far-field radius. Beyond the
    first layers all columns so carry nearly the same steps and the layers stay parallel (a
    geometric distribution per column from its own first step made the medium and fine grids
    fold next to the trailing-edge column near the far field)."""
    n_nodes = 2 * spec.n_wake + spec.n_wall + 1
    base = np.diff(geometric_distribution(spec.n_normal, spec.wall_spacing, spec.farfield_radius))
    ds = np.tile(base, (n_nodes, 1))
    k = np.arange(spec.n_wake, 0, -1)  # wake nodes counted from the trailing edge
    cap = 0.25 * spec.farfield_radius / spec.n_normal
    grown = np.minimum(spec.wall_spacing * spec.wake_spacing_growth**k, cap)
    for i, h in enumerate(grown):
        steps = np.maximum(base, h)
        outer = base > h
        steps[outer] *= (spec.farfield_radius - h * np.count_nonzero(~outer)) / base[outer].sum()
        ds[i] = steps
        ds[n_nodes - 1 - i] = steps
    return ds


def geometric_distribution(n: int, first: float, length: float) -> np.ndarray:
    """n + 1 points from 0 to ``length`` with first interval ``first`` and a constant ratio r,
    first (r^n - 1) / (r - 1) = length."""
    if not 0.0 < first * n < length:
        raise ConfigError(
            f"first spacing {first!r} is not allowed for {n} cells over {length!r}: "
            f"need 0 < first < length / n = {length / n:g}"
        )
    ratio = brentq(lambda r: first * (r**n - 1.0) / (r - 1.0) - length, 1.0 + 1e-12, 10.0)
    pts = np.concatenate(([0.0], np.cumsum(first * ratio ** np.arange(n))))
    pts[-1] = length
    return pts


@njit(cache=True)
def _normal_angles(x: np.ndarray, y: np.ndarray, theta: np.ndarray) -> None:
    """Unwrapped angles of the unit normals left of the i direction, n = (-t_y, t_x) / |t| with
    t = X[i+1] - X[i-1]; the end nodes point straight down (i = 0, -pi/2) and up (-3 pi/2)."""
    n = x.shape[0]
    theta[0] = -0.5 * math.pi
    for i in range(1, n - 1):
        a = math.atan2(x[i + 1] - x[i - 1], -(y[i + 1] - y[i - 1]))
        d = a - theta[i - 1]
        d -= 2.0 * math.pi * math.floor((d + math.pi) / (2.0 * math.pi))
        theta[i] = theta[i - 1] + d
    theta[n - 1] = -1.5 * math.pi


@njit(cache=True)
def _decreasing_projection(theta: np.ndarray, value: np.ndarray, count: np.ndarray) -> None:
    """Replace theta in place by its least-squares non-increasing fit (pool adjacent violators).

    A non-increasing normal angle along i keeps every marched cell's area positive: for the
    step X + ds n the area of the cell on edge e is ds (e x n_i + e x n_i+1) / 2
    + ds^2 sin(theta_i - theta_i+1) / 2 > 0.
    """
    n = theta.shape[0]
    nb = 0
    for i in range(n):
        value[nb] = theta[i]
        count[nb] = 1
        nb += 1
        while nb > 1 and value[nb - 1] > value[nb - 2]:
            c = count[nb - 2] + count[nb - 1]
            value[nb - 2] = (value[nb - 2] * count[nb - 2] + value[nb - 1] * count[nb - 1]) / c
            count[nb - 2] = c
            nb -= 1
    i = 0
    for b in range(nb):
        for _ in range(count[b]):
            theta[i] = value[b]
            i += 1


@njit(cache=True)
def _relax_along_layer(
    x: np.ndarray, y: np.ndarray, passes: int, tmpx: np.ndarray, tmpy: np.ndarray
) -> None:
    """``passes`` Jacobi sweeps moving each inner node of the layer along the layer tangent
    t = (X[i+1] - X[i-1]) / |.| by half the tangential part of (X[i-1] + X[i+1]) / 2 - X[i]."""
    n = x.shape[0]
    for _ in range(passes):
        for i in range(1, n - 1):
            tx = x[i + 1] - x[i - 1]
            ty = y[i + 1] - y[i - 1]
            h = math.sqrt(tx * tx + ty * ty)
            tx /= h
            ty /= h
            dx = 0.5 * (x[i + 1] + x[i - 1]) - x[i]
            dy = 0.5 * (y[i + 1] + y[i - 1]) - y[i]
            a = 0.5 * (dx * tx + dy * ty)
            tmpx[i] = x[i] + a * tx
            tmpy[i] = y[i] + a * ty
        for i in range(1, n - 1):
            x[i] = tmpx[i]
            y[i] = tmpy[i]


@njit(cache=True)
def march(x0: np.ndarray, y0: np.ndarray, ds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """March the C line (x0, y0) outward by the steps ``ds`` (n, nj): ds[i, j] is node i's step
    from layer j to j + 1 (module docstring, step 2)."""
    n = x0.shape[0]
    nj = ds.shape[1]
    x = np.empty((n, nj + 1))
    y = np.empty((n, nj + 1))
    x[:, 0] = x0
    y[:, 0] = y0
    theta = np.empty(n)
    tmp = np.empty(n)
    tmpy = np.empty(n)
    xs = np.empty(n)
    ys = np.empty(n)
    count = np.empty(n, dtype=np.int64)
    total = 0.0
    for j in range(nj):
        dsj = ds[:, j]
        dmax = dsj.max()
        total += dmax
        xl = x[:, j]
        yl = y[:, j]
        _normal_angles(xl, yl, theta)
        # smoothing passes grow with the step relative to the smallest node spacing
        smin = 1e300
        for i in range(n - 1):
            smin = min(smin, math.hypot(xl[i + 1] - xl[i], yl[i + 1] - yl[i]))
        passes = min(NORMAL_SMOOTHING_PASSES_MAX, 1 + int(SMOOTHING_PER_STEP * dmax / smin))
        for _ in range(passes):
            for i in range(1, n - 1):
                tmp[i] = 0.5 * theta[i] + 0.25 * (theta[i - 1] + theta[i + 1])
            for i in range(1, n - 1):
                theta[i] = tmp[i]
        _decreasing_projection(theta, tmp, count)
        for i in range(n):
            x[i, j + 1] = xl[i] + dsj[i] * math.cos(theta[i])
            y[i, j + 1] = yl[i] + dsj[i] * math.sin(theta[i])
        # the outflow ends march exactly vertically
        x[0, j + 1] = xl[0]
        y[0, j + 1] = yl[0] - dsj[0]
        x[n - 1, j + 1] = xl[n - 1]
        y[n - 1, j + 1] = yl[n - 1] + dsj[n - 1]
        # tangential relaxation of the new layer, stronger far from the wall
        w = (total / (total + TANGENTIAL_SCALE)) ** 2
        xn = x[:, j + 1]
        yn = y[:, j + 1]
        for i in range(n):
            xs[i] = xn[i]
            ys[i] = yn[i]
        _relax_along_layer(xn, yn, int(TANGENTIAL_PASSES * w), tmp, tmpy)
        # soft cap of the slide h at c = TANGENTIAL_SLIDE * ds, h c / sqrt(h^2 + c^2), so a j line
        # turns by less than atan(TANGENTIAL_SLIDE) per layer
        for i in range(1, n - 1):
            cap = TANGENTIAL_SLIDE * dsj[i]
            dx = xn[i] - xs[i]
            dy = yn[i] - ys[i]
            f = cap / math.sqrt(dx * dx + dy * dy + cap * cap)
            xn[i] = xs[i] + dx * f
            yn[i] = ys[i] + dy * f
    return x, y


@njit(cache=True)
def _first_folded(x: np.ndarray, y: np.ndarray) -> tuple[int, int, float]:
    """First cell (i, j) in C order that is not a strictly convex counter-clockwise quad,
    with its smallest corner-triangle area (all four corner triangles must have area > 0; the
    cell area is the mean of the two triangle pairs, so a positive-area bow tie is caught)."""
    ni = x.shape[0] - 1
    nj = x.shape[1] - 1
    for i in range(ni):
        for j in range(nj):
            x1, y1 = x[i, j], y[i, j]
            x2, y2 = x[i + 1, j], y[i + 1, j]
            x3, y3 = x[i + 1, j + 1], y[i + 1, j + 1]
            x4, y4 = x[i, j + 1], y[i, j + 1]
            a1 = (x2 - x1) * (y4 - y1) - (x4 - x1) * (y2 - y1)
            a2 = (x3 - x2) * (y1 - y2) - (x1 - x2) * (y3 - y2)
            a3 = (x4 - x3) * (y2 - y3) - (x2 - x3) * (y4 - y3)
            a4 = (x1 - x4) * (y3 - y4) - (x3 - x4) * (y1 - y4)
            a = 0.5 * min(min(a1, a2), min(a3, a4))
            if not a > 0.0:
                return i, j, a
    return -1, -1, 0.0


def check_cells(x: np.ndarray, y: np.ndarray) -> None:
    """Raise GridError naming the first cell (lowest i, then j) that is folded: area <= 0 or
    NaN, or a corner triangle with area <= 0 (a non-convex or bow-tie quadrilateral)."""
    i, j, a = _first_folded(np.ascontiguousarray(x), np.ascontiguousarray(y))
    if i >= 0:
        raise GridError(
            f"folded grid: cell (i, j) = ({i}, {j}) has a corner triangle of area {a:.3e} <= 0 "
            f"(nodes ({i},{j})..({i + 1},{j + 1}) at x = {x[i, j]:.6g}, y = {y[i, j]:.6g})"
        )


def cell_quality(x: np.ndarray, y: np.ndarray) -> dict[str, float]:
    """Quality of the quadrilateral cells of node arrays x, y (shape (ni+1, nj+1)).

    min_area: smallest shoelace area; max_aspect_ratio: largest (longest edge / shortest
    edge); min_angle_deg / max_angle_deg: extreme interior angles; max_skewness: equiangle
    skewness max((theta_max - 90) / 90, (90 - theta_min) / 90) (0 = rectangle, 1 = degenerate);
    max_growth_i / max_growth_j: largest ratio of consecutive edge lengths along the i and j
    lines (either way round).
    """
    p = np.stack((x, y), axis=-1)
    corners = [p[:-1, :-1], p[1:, :-1], p[1:, 1:], p[:-1, 1:]]
    edges = [corners[(k + 1) % 4] - corners[k] for k in range(4)]
    lengths = np.stack([np.hypot(e[..., 0], e[..., 1]) for e in edges])
    area = 0.5 * (
        (x[1:, 1:] - x[:-1, :-1]) * (y[:-1, 1:] - y[1:, :-1])
        - (x[:-1, 1:] - x[1:, :-1]) * (y[1:, 1:] - y[:-1, :-1])
    )
    angles = []
    for k in range(4):
        a, b = -edges[k - 1], edges[k]
        cos = np.sum(a * b, axis=-1) / (lengths[k - 1] * lengths[k])
        angles.append(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))
    angles = np.stack(angles)
    skew = np.maximum((angles.max(0) - 90.0) / 90.0, (90.0 - angles.min(0)) / 90.0)
    hi = np.hypot(np.diff(x, axis=0), np.diff(y, axis=0))
    hj = np.hypot(np.diff(x, axis=1), np.diff(y, axis=1))
    gi = hi[1:, :] / hi[:-1, :]
    gj = hj[:, 1:] / hj[:, :-1]
    return {
        "min_area": float(area.min()),
        "max_aspect_ratio": float((lengths.max(0) / lengths.min(0)).max()),
        "min_angle_deg": float(angles.min()),
        "max_angle_deg": float(angles.max()),
        "max_skewness": float(skew.max()),
        "max_growth_i": float(np.maximum(gi, 1.0 / gi).max()),
        "max_growth_j": float(np.maximum(gj, 1.0 / gj).max()),
    }
