"""Moving mesh (ALE) with the discrete geometric conservation law (GCL) of BDF2 (or BDF1).

The face grid flux of a face is its swept area per time. A face moving from (a0, b0) to
(a1, b1) sweeps the signed area of the quadrilateral a0, a1, b1, b0, positive when it moves
along its normal (+i for i-faces, +j for j-faces):

    A_swept = 1/2 (b1 - a0) x (b0 - a1)      (i-faces; the opposite sign for j-faces,
                                                whose normal lies on the other side)

For every cell the swept areas of its four faces add up to its area change exactly,
V^{n+1} - V^n = A_{i+1} - A_i + A_{j+1} - A_j. With the BDF2 face grid flux

    w_f = (3 A_f^{n->n+1} - A_f^{n-1->n}) / (2 dt)

the discrete GCL of the BDF2 scheme, (3 V^{n+1} - 4 V^n + V^{n-1}) / (2 dt) = sum_f w_f, holds
to round-off, so a uniform flow stays uniform on a moving, deforming mesh (Thomas & Lombard,
AIAA J. 17(10), 1979; Koobus & Farhat, CMAME 170, 1999).

A static past (the start of an unsteady run from a steady solution) has A^{n-1->n} = 0.
With the BDF1 scheme (`solver.integrators.TIME_SCHEMES`) the face grid flux is
w_f = A_f^{n->n+1} / dt, and (V^{n+1} - V^n) / dt = sum_f w_f holds the same way.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solver.fvgeometry import FvGeometry
from solver.integrators import check_time_scheme


@njit(cache=True)
def swept_areas_into(x0, y0, x1, y1, ai, aj) -> None:
    """Signed areas swept by all i-faces (ai, (ni+1, nj)) and j-faces (aj, (ni, nj+1)) when
    the nodes move from (x0, y0) to (x1, y1) (module docstring)."""
    ni1, nj = ai.shape
    for i in range(ni1):
        for j in range(nj):
            # a = node (i, j), b = node (i, j+1)
            d1x = x1[i, j + 1] - x0[i, j]
            d1y = y1[i, j + 1] - y0[i, j]
            d2x = x0[i, j + 1] - x1[i, j]
            d2y = y0[i, j + 1] - y1[i, j]
            ai[i, j] = 0.5 * (d1x * d2y - d1y * d2x)
    ni, nj1 = aj.shape
    for i in range(ni):
        for j in range(nj1):
            # a = node (i, j), b = node (i+1, j); normal on the other side: swap a and b
            d1x = x1[i, j] - x0[i + 1, j]
            d1y = y1[i, j] - y0[i + 1, j]
            d2x = x0[i, j] - x1[i + 1, j]
            d2y = y0[i, j] - y1[i + 1, j]
            aj[i, j] = 0.5 * (d1x * d2y - d1y * d2x)


class MovingMesh:
    """Node positions at t^n and the swept areas of the last step, for BDF2 (BDF1) grid fluxes.

    Parameters
    ----------
    x, y : nodes at the current time level t^n (a static past is assumed).
    scheme : "bdf2" or "bdf1", the flow's time scheme (the GCL is that scheme's).
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, scheme: str = "bdf2") -> None:
        self.scheme = check_time_scheme(scheme)
        self.x_n = np.array(x, dtype=np.float64, order="C")
        self.y_n = np.array(y, dtype=np.float64, order="C")
        ni, nj = self.x_n.shape[0] - 1, self.x_n.shape[1] - 1
        self.ai_old = np.zeros((ni + 1, nj))  # A^{n-1 -> n}
        self.aj_old = np.zeros((ni, nj + 1))
        self.ai_new = np.zeros((ni + 1, nj))  # A^{n -> n+1} of the trial nodes
        self.aj_new = np.zeros((ni, nj + 1))

    def set_trial_nodes(self, x1: np.ndarray, y1: np.ndarray, dt: float, geo: FvGeometry) -> None:
        """Put the nodes of t^{n+1} into geo (metrics at t^{n+1}) with the scheme's face grid
        fluxes (module docstring)."""
        swept_areas_into(self.x_n, self.y_n, x1, y1, self.ai_new, self.aj_new)
        geo.update_nodes(x1, y1)
        if self.scheme == "bdf2":
            geo.wi[...] = (3.0 * self.ai_new - self.ai_old) / (2.0 * dt)
            geo.wj[...] = (3.0 * self.aj_new - self.aj_old) / (2.0 * dt)
        else:
            geo.wi[...] = self.ai_new / dt
            geo.wj[...] = self.aj_new / dt

    def accept(self, x1: np.ndarray, y1: np.ndarray) -> None:
        """The step to the trial nodes x1, y1 is done: they become t^n."""
        self.ai_old[...] = self.ai_new
        self.aj_old[...] = self.aj_new
        self.x_n[...] = x1
        self.y_n[...] = y1

    def get_state(self) -> dict[str, np.ndarray]:
        """Copies of the arrays that define the mesh history."""
        return {
            "x_n": self.x_n.copy(),
            "y_n": self.y_n.copy(),
            "ai_old": self.ai_old.copy(),
            "aj_old": self.aj_old.copy(),
        }

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore a `get_state` copy."""
        for name in ("x_n", "y_n", "ai_old", "aj_old"):
            getattr(self, name)[...] = state[name]
