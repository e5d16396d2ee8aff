"""MUSCL reconstruction along grid lines with a limiter chosen by name.

For a face between cells c (left) and d (right) on one grid line b - c | d - e, each
primitive variable w is extrapolated to the face (van Leer 1979, index-space MUSCL):

    wL = w_c + 1/2 phi(w_c - w_b, w_d - w_c),     wR = w_d - 1/2 phi(w_e - w_d, w_d - w_c)

with a limited slope phi(a, b) from :data:`LIMITERS`:

    first_order   0                                            (first-order upwind)
    minmod        sign(a) min(|a|, |b|)  if a b > 0, else 0
    van_albada    (a (b^2 + e) + b (a^2 + e)) / (a^2 + b^2 + 2 e)  if a b > 0, else 0
    van_leer      (a |b| + |a| b) / (|a| + |b|)
    none          (a + b) / 2                                  (unlimited, Fromm)
    van_albada_smooth
                  (a (b^2 + E) + b (a^2 + E)) / (a^2 + b^2 + 2 E)   for all a, b

van_albada_smooth is van Albada's limiter in the differentiable form of Anderson, Thomas &
van Leer (AIAA J. 24(9), 1986, eq. 20): no switch to 0 where a b <= 0 (at an extremum it
gives the small slope a b (a + b) / (a^2 + b^2)), and a threshold E = 1e-6 (free-stream
units of the primitives squared: differences below ~1e-3 are reconstructed almost centrally)
in place of the round-off guard e = 1e-12. Both matter for the dual-time sub-iterations:
with van_albada the pseudo-time residual of the buzz case stalls near 1 order per physical
step however many sub-iterations (a limit cycle of the limiter's switches in nearly uniform
flow); with van_albada_smooth it falls 3.5-6 orders in 300 LU-SGS sub-iterations
(measured in docs/validation/rom_stability/converged/README.md).

Every phi is symmetric, phi(a, b) = phi(b, a), so the limited slope of a cell,
s_c = phi(w_c - w_b, w_d - w_c), serves both of its faces on the line:
wL = w_c + s_c / 2 and wR = w_d - s_d / 2 (bitwise the values above). :func:`slopes_row`
computes it once per cell and direction instead of twice per face.

Kernels receive the limiter as its integer id, :func:`limiter_id` maps a name to it.
"""

from __future__ import annotations

from numba import njit

from solver.errors import ConfigError
from solver.state import NG

LIMITERS: dict[str, int] = {
    "first_order": 0,
    "minmod": 1,
    "van_albada": 2,
    "van_leer": 3,
    "none": 4,
    "van_albada_smooth": 5,
}
VAN_ALBADA_EPS = 1e-12  # keeps van Albada smooth where both slopes vanish
SMOOTH_EPS = 1e-6  # threshold E of van_albada_smooth (module docstring)


def limiter_id(name: str) -> int:
    """The kernel id of a limiter name; an unknown name lists the known ones."""
    try:
        return LIMITERS[name]
    except KeyError:
        known = ", ".join(sorted(LIMITERS))
        raise ConfigError(f"limiter={name!r} is not known: choose one of {known}") from None


@njit(cache=True, inline="always")
def limited_slope(a: float, b: float, lim: int) -> float:
    """Limited slope phi(a, b) of two one-sided differences (module docstring). van Albada
    and minmod evaluate their formula and then select 0 where a b <= 0: a select, not a
    branch that noisy data mispredicts, so the slope loops vectorise."""
    if lim == 0:
        return 0.0
    if lim == 4:
        return 0.5 * (a + b)
    if lim == 5:
        return (a * (b * b + SMOOTH_EPS) + b * (a * a + SMOOTH_EPS)) / (
            a * a + b * b + 2.0 * SMOOTH_EPS
        )
    ab = a * b
    if lim == 2:
        s = (a * (b * b + VAN_ALBADA_EPS) + b * (a * a + VAN_ALBADA_EPS)) / (
            a * a + b * b + 2.0 * VAN_ALBADA_EPS
        )
    elif lim == 1:
        s = a if abs(a) < abs(b) else b
    elif ab > 0.0:
        s = 2.0 * ab / (a + b)  # van Leer: (a|b| + |a|b)/(|a|+|b|) for a b > 0 (a + b != 0)
    else:
        s = 0.0
    return s if ab > 0.0 else 0.0


@njit(cache=True, error_model="numpy")
def _slopes_line(wb, wc, wd, out, lim) -> None:
    """out[m] = phi(wc[m] - wb[m], wd[m] - wc[m]): one flat loop over contiguous memory with
    the limiter choice loop-invariant (so that LLVM vectorises it)."""
    for m in range(out.shape[0]):
        out[m] = limited_slope(wc[m] - wb[m], wd[m] - wc[m], lim)


@njit(cache=True)
def slopes_row(w, ii, lim, dwi, dwj) -> None:
    """Limited slopes s_c (module docstring) of the cells of padded row ii of the primitive
    array w (ni + 2 NG, nj + 2 NG, nvar): along i into dwi[ii] for the interior j, and, on an
    interior row, along j into dwj[ii] for j = -1..nj (the first ghost layer included, which
    the boundary faces need). Each direction is one flat loop over the row seen as a vector
    (variables innermost): neighbours along i are the rows ii -/+ 1, along j the entries
    nvar before and after."""
    ni = w.shape[0] - 2 * NG
    nj = w.shape[1] - 2 * NG
    nvar = w.shape[2]
    n = w.shape[1] * nvar
    row = w[ii].reshape(n)
    a, b = NG * nvar, (nj + NG) * nvar  # interior j
    _slopes_line(w[ii - 1].reshape(n)[a:b], row[a:b], w[ii + 1].reshape(n)[a:b],
                 dwi[ii].reshape(n)[a:b], lim)  # fmt: skip
    if NG <= ii < ni + NG:
        a, b = (NG - 1) * nvar, (nj + NG + 1) * nvar  # j = -1..nj
        _slopes_line(row[a - nvar : b - nvar], row[a:b], row[a + nvar : b + nvar],
                     dwj[ii].reshape(n)[a:b], lim)  # fmt: skip
