"""Residual kernel: free-stream preservation, numba vs a plain NumPy/Python reference,
serial vs parallel, and conservation of the face fluxes."""

import math

import numpy as np
import pytest

from solver.flux import roe_flux
from solver.fvgeometry import CUT, WALL
from solver.residual import Residual
from solver.state import NG, Nondim, to_conserved
from tests.cfd_testgrids import box_geometry, distorted_box

FS = Nondim(mach=0.7, alpha_deg=3.0)


def random_flow(ni: int, nj: int, seed: int = 1) -> np.ndarray:
    """A smooth-plus-noise flow field around the free stream (conserved)."""
    rng = np.random.default_rng(seed)
    w = np.empty((ni, nj, 4))
    w[...] = FS.primitive()
    w += rng.uniform(-0.1, 0.1, w.shape) * np.array([1.0, 0.5, 0.5, 0.3])
    return to_conserved(w)


@pytest.mark.parametrize(
    "limiter", ["van_albada", "van_albada_smooth", "minmod", "none", "first_order"]
)
def test_free_stream_preserved_on_curvilinear_grid(limiter: str) -> None:
    x, y = distorted_box()
    geo = box_geometry(x, y)
    q = FS.uniform_state(*geo.shape)
    res = np.empty_like(q)
    Residual(geo.shape, FS.primitive(), limiter=limiter)(q, geo, res)
    assert np.max(np.abs(res)) < 1e-13


def _van_albada(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    eps = 1e-12
    out = (a * (b * b + eps) + b * (a * a + eps)) / (a * a + b * b + 2 * eps)
    return np.where(a * b > 0, out, 0.0)


def _van_albada_smooth(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Anderson, Thomas & van Leer (AIAA J. 24(9), 1986): differentiable van Albada, e = 1e-6."""
    eps = 1e-6
    return (a * (b * b + eps) + b * (a * a + eps)) / (a * a + b * b + 2 * eps)


def reference_residual(q, w, geo, p_wall, slope=_van_albada):
    """Plain Python/NumPy residual: loop over faces, MUSCL with the limited `slope` (van
    Albada), `roe_flux` on conserved states; ghosts are taken from the kernel's padded
    primitives w (boundary.py fills them)."""
    ni, nj = geo.shape
    res = np.zeros_like(q)

    def face(line, s, wf):  # line: 4 primitive states b, c, d, e
        b, c, d, e = line
        wl = c + 0.5 * slope(c - b, d - c)
        wr = d - 0.5 * slope(e - d, d - c)
        ds = math.hypot(*s)
        return roe_flux(to_conserved(wl), to_conserved(wr), s, wf / ds)

    for j in range(nj):
        for i in range(ni + 1):
            line = [w[i - 2 + NG + m, j + NG] for m in range(4)]
            f = face(line, np.array([geo.si[i, j, 0], geo.si[i, j, 1]]), geo.wi[i, j])
            if i > 0:
                res[i - 1, j] += f
            if i < ni:
                res[i, j] -= f
    for i in range(ni):
        for j in range(nj + 1):
            s = np.array([geo.sj[i, j, 0], geo.sj[i, j, 1]])
            if j == 0 and geo.j0_kind[i] == WALL:
                res[i, 0] -= p_wall[i] * np.array([0.0, s[0], s[1], geo.wj[i, 0]])
                continue
            line = [w[i + NG, j - 2 + NG + m] for m in range(4)]
            f = face(line, s, geo.wj[i, j])
            if j > 0:
                res[i, j - 1] += f
            if j < nj:
                res[i, j] -= f
    return res


def c_like_box(ni: int = 14, nj: int = 8):
    x, y = distorted_box(ni, nj, seed=4)
    kind = np.full(ni, WALL, dtype=np.int8)
    kind[:3] = CUT
    kind[-3:] = CUT
    geo = box_geometry(x, y, kind)
    rng = np.random.default_rng(5)
    geo.wi[...] = rng.uniform(-0.05, 0.05, geo.wi.shape)
    geo.wj[...] = rng.uniform(-0.05, 0.05, geo.wj.shape)
    return geo


@pytest.mark.parametrize(
    ("limiter", "slope"), [("van_albada", _van_albada), ("van_albada_smooth", _van_albada_smooth)]
)
def test_kernel_matches_reference_on_random_grid(limiter, slope) -> None:
    geo = c_like_box()
    q = random_flow(*geo.shape)
    op = Residual(geo.shape, FS.primitive(), limiter=limiter)
    res = np.empty_like(q)
    op(q, geo, res)
    ref = reference_residual(q, op.w, geo, op.wall_pressure(q, geo), slope)
    np.testing.assert_allclose(res, ref, rtol=1e-11, atol=1e-12)


def test_parallel_equals_serial() -> None:
    geo = c_like_box(30, 12)
    q = random_flow(*geo.shape, seed=7)
    r1, r2 = np.empty_like(q), np.empty_like(q)
    Residual(geo.shape, FS.primitive())(q, geo, r1)
    Residual(geo.shape, FS.primitive(), parallel=True)(q, geo, r2)
    np.testing.assert_array_equal(r1, r2)


def test_passive_scalar_is_transported_conservatively() -> None:
    """With a fifth (passive) variable, a uniform scalar per mass in a uniform flow stays
    uniform, and the Euler part of the residual is unchanged by it."""
    x, y = distorted_box()
    geo = box_geometry(x, y)
    q5 = np.zeros((*geo.shape, 5))
    q5[..., :4] = random_flow(*geo.shape)
    q5[..., 4] = 0.3 * q5[..., 0]
    w_inf = np.append(FS.primitive(), 0.3)
    r5 = np.empty_like(q5)
    Residual(geo.shape, w_inf, nvar=5)(q5, geo, r5)
    r4 = np.empty(q5[..., :4].shape)
    Residual(geo.shape, FS.primitive())(np.ascontiguousarray(q5[..., :4]), geo, r4)
    np.testing.assert_allclose(r5[..., :4], r4, rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(r5[..., 4], 0.3 * r5[..., 0], rtol=1e-9, atol=1e-12)


def test_unknown_limiter_lists_known_ones() -> None:
    from solver.errors import ConfigError

    with pytest.raises(ConfigError, match=r"superbee.*minmod.*van_albada"):
        Residual((4, 4), FS.primitive(), limiter="superbee")
