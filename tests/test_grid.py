"""C-grid layout, validity and finite-volume metrics (closure and area conservation)."""

import dataclasses
from functools import cache

import numpy as np
import pytest

from solver.airfoils import get_airfoil, polygon_area
from solver.errors import ConfigError
from solver.grid import GridError, GridSpec, StructuredGrid, check_cells, make_grid
from solver.metrics import compute_metrics

LEVELS = ("coarse", "medium", "fine")


@cache
def grid(level: str, airfoil: str = "naca651213") -> StructuredGrid:
    return make_grid(airfoil, level)


def outer_polygon(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Upper outflow line (up), far field (i = ni -> 0), lower outflow line (down): closed by
    the shared outflow node (0, 0) == (ni, 0)."""
    px = np.concatenate((x[-1, :], x[::-1, -1][1:], x[0, ::-1][1:-1]))
    py = np.concatenate((y[-1, :], y[::-1, -1][1:], y[0, ::-1][1:-1]))
    return px, py


def test_level_sizes_double() -> None:
    c, m, f = (GridSpec.level(n) for n in LEVELS)
    assert (c.n_wall, c.n_wake, c.n_normal) == (128, 24, 32)
    assert (f.n_wall, f.n_wake, f.n_normal) == (4 * c.n_wall, 4 * c.n_wake, 4 * c.n_normal)
    assert m.wall_spacing == pytest.approx(c.wall_spacing / 2)
    assert GridSpec.level("fine", wall_spacing=1e-6).wall_spacing == 1e-6


def test_bad_specs_raise() -> None:
    with pytest.raises(ConfigError, match=r"'huge'.*coarse.*medium.*fine"):
        GridSpec.level("huge")
    with pytest.raises(ConfigError, match="n_wall=129"):
        GridSpec(n_wall=129)
    with pytest.raises(ConfigError, match=r"wall_spacing=1\.0"):
        GridSpec(wall_spacing=1.0)


@pytest.mark.parametrize("level", LEVELS)
def test_layout_and_positive_areas(level: str) -> None:
    g = grid(level)
    s = g.spec
    assert g.x.shape == g.y.shape == (s.n_wall + 2 * s.n_wake + 1, s.n_normal + 1)
    assert g.x.flags.c_contiguous and g.x.dtype == np.float64
    assert (g.i_te_lower, g.i_te_upper, g.ni, g.nj) == (
        s.n_wake,
        s.n_wake + s.n_wall,
        s.n_wall + 2 * s.n_wake,
        s.n_normal,
    )
    # wake cut: (i, 0) == (ni - i, 0) exactly, TE node shared
    i = np.arange(g.i_te_lower + 1)
    assert np.array_equal(g.x[i, 0], g.x[g.ni - i, 0])
    assert np.array_equal(g.y[i, 0], g.y[g.ni - i, 0])
    assert (g.x[g.i_te_lower, 0], g.y[g.i_te_lower, 0]) == (1.0, 0.0)
    assert g.x[g.i_le, 0] == pytest.approx(0.0, abs=1e-12)
    # lower surface below the upper one; the j direction leaves the wall
    assert g.y[g.i_te_lower + 5, 0] < g.y[g.i_te_upper - 5, 0]
    assert g.y[0, -1] == pytest.approx(-s.farfield_radius)
    assert g.x[g.i_le, -1] == pytest.approx(-s.farfield_radius, rel=0.05)
    m = compute_metrics(g.x, g.y)
    assert m.area.min() > 0.0
    # first cell height = wall spacing (marching step along the normal)
    h = np.hypot(g.x[:, 1] - g.x[:, 0], g.y[:, 1] - g.y[:, 0])
    assert h == pytest.approx(s.wall_spacing, rel=0.02)


@pytest.mark.parametrize("level", LEVELS)
def test_area_sum_equals_domain_area(level: str) -> None:
    g = grid(level)
    m = compute_metrics(g.x, g.y)
    xw, yw = g.wall_nodes()
    airfoil_area = -polygon_area(xw[:-1], yw[:-1])  # wall nodes run clockwise
    domain = polygon_area(*outer_polygon(g.x, g.y)) - airfoil_area
    assert m.area.sum() == pytest.approx(domain, rel=1e-12)
    assert airfoil_area == pytest.approx(get_airfoil("naca651213").area, rel=3e-3)


def test_normals_close_every_cell_and_point_to_increasing_index() -> None:
    g = grid("coarse", "naca0012")
    m = compute_metrics(g.x, g.y)
    closure = m.normal_i[1:] - m.normal_i[:-1] + m.normal_j[:, 1:] - m.normal_j[:, :-1]
    assert np.abs(closure).max() < 1e-13
    # i-face normal points from cell (i-1, j) to cell (i, j); j-face from (i, j-1) to (i, j)
    di = m.centre[1:] - m.centre[:-1]
    assert np.all(np.sum(m.normal_i[1:-1] * di, axis=-1) > 0)
    dj = m.centre[:, 1:] - m.centre[:, :-1]
    assert np.all(np.sum(m.normal_j[:, 1:-1] * dj, axis=-1) > 0)
    # wall faces point out of the body: the lower surface normals point down near mid chord
    k = g.i_te_lower + g.spec.n_wall // 4
    assert m.normal_j[k, 0, 1] < 0 and m.normal_j[g.i_te_upper - g.spec.n_wall // 4, 0, 1] > 0
    # wake cut: cell (i, 0) and (ni - 1 - i, 0) share the face with opposite normals
    i = np.arange(g.i_te_lower)
    assert np.allclose(m.normal_j[i, 0], -m.normal_j[g.ni - 1 - i, 0], atol=0, rtol=0)


def test_metrics_match_numpy_reference_on_a_random_quad_grid() -> None:
    rng = np.random.default_rng(1)
    x, y = np.meshgrid(np.arange(6.0), np.arange(4.0), indexing="ij")
    x = x + 0.2 * rng.standard_normal(x.shape)
    y = y + 0.2 * rng.standard_normal(y.shape)
    m = compute_metrics(x, y)
    for i in range(5):
        for j in range(3):
            qx = [x[i, j], x[i + 1, j], x[i + 1, j + 1], x[i, j + 1]]
            qy = [y[i, j], y[i + 1, j], y[i + 1, j + 1], y[i, j + 1]]
            assert m.area[i, j] == pytest.approx(polygon_area(np.array(qx), np.array(qy)))
    # centroid of a unit square shifted by (2, 3)
    sq = compute_metrics(np.array([[2.0, 2.0], [3.0, 3.0]]), np.array([[3.0, 4.0], [3.0, 4.0]]))
    assert sq.centre[0, 0] == pytest.approx((2.5, 3.5))
    assert sq.normal_i[1, 0] == pytest.approx((1.0, 0.0))
    assert sq.normal_j[0, 1] == pytest.approx((0.0, 1.0))


def test_rans_wall_spacing_is_valid() -> None:
    g = make_grid("naca651213", GridSpec.level("coarse", wall_spacing=1e-6))
    assert g.quality()["min_area"] > 0.0
    assert np.hypot(g.x[:, 1] - g.x[:, 0], g.y[:, 1] - g.y[:, 0]) == pytest.approx(1e-6, rel=0.02)


def test_folded_cell_is_named() -> None:
    g = grid("coarse")
    x, y = g.x.copy(), g.y.copy()
    x[40, 5], y[40, 5] = g.x[40, 3], g.y[40, 3]  # pull a node below its wall-side neighbour
    with pytest.raises(GridError, match=r"cell \(i, j\) = \(39, 4\)"):
        check_cells(x, y)
    with pytest.raises(GridError, match="folded"):
        g.with_nodes(x, y)
    with pytest.raises(GridError, match="do not match"):
        StructuredGrid(x=g.x[:-1], y=g.y[:-1], spec=g.spec, airfoil=g.airfoil)


def test_quality_figures_are_sane() -> None:
    q = grid("medium").quality()
    assert q["min_area"] > 0.0
    assert 60.0 < q["min_angle_deg"] <= 90.0 <= q["max_angle_deg"] < 120.0
    assert q["max_growth_j"] < 1.2


def test_rans_levels_put_y_plus_one_at_the_wall_within_the_growth_limit() -> None:
    """GridSpec.rans_level: first cell of y+ = 1 in flat-plate wall units at x = c
    (cf = 0.026 Re^(-1/7), White 2006 eq. 6-70) halved per level, normal growth below the
    limit, and a clear error when too few normal cells would exceed it."""
    from solver.grid import MAX_NORMAL_GROWTH

    re = 20.7e6
    u_tau = np.sqrt(0.5 * 0.026 * re ** (-1.0 / 7.0))
    for name, k in GridSpec.LEVELS.items():
        spec = GridSpec.rans_level(name, re)
        assert spec.wall_spacing * re * u_tau == pytest.approx(0.5**k, rel=1e-12)
        assert spec.n_normal == 2 * GridSpec.level(name).n_normal
        assert 1.0 < spec.normal_growth <= MAX_NORMAL_GROWTH
    with pytest.raises(ConfigError, match="growth ratio"):
        GridSpec.rans_level("coarse", re, n_normal=32)


def test_wake_spacing_growth_relaxes_only_the_wake_cut_and_default_is_the_wall_spacing() -> None:
    """wake_spacing_growth q: the first wall-normal step of wake node k (counted from the TE) is
    wall_spacing q^k (up to the cap), the airfoil columns keep the wall spacing, both wake
    lines mirror each other (the cut stays one interface), every column still spans the far
    field radius, and q = 1 is the wall spacing everywhere; q < 1 is refused by name."""
    from solver.grid import normal_steps

    spec = GridSpec.rans_level("coarse", 20.7e6)
    base = normal_steps(spec)
    np.testing.assert_allclose(base[:, 0], spec.wall_spacing)
    q = 1.2
    ds = normal_steps(dataclasses.replace(spec, wake_spacing_growth=q))
    k = np.arange(spec.n_wake, 0, -1)
    cap = 0.25 * spec.farfield_radius / spec.n_normal
    np.testing.assert_allclose(ds[: spec.n_wake, 0], np.minimum(spec.wall_spacing * q**k, cap))
    np.testing.assert_array_equal(ds[: spec.n_wake, 0], ds[-spec.n_wake :, 0][::-1])
    np.testing.assert_allclose(ds[spec.n_wake : -spec.n_wake], base[spec.n_wake : -spec.n_wake])
    np.testing.assert_allclose(ds.sum(axis=1), spec.farfield_radius)
    ratios = ds[:, 1:] / ds[:, :-1]
    assert ratios.max() <= spec.normal_growth * (1.0 + 1e-9)  # the base growth ratio bounds all
    make_grid("naca651213", dataclasses.replace(spec, wake_spacing_growth=q))  # no folded cell
    with pytest.raises(ConfigError, match=r"wake_spacing_growth=0\.9"):
        dataclasses.replace(spec, wake_spacing_growth=0.9)
