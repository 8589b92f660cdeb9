"""The theta-star kind (the high-fidelity method of the authors' notebook).

theta*_i = (theta_ap,i + pi omega_i) mod pi, omega_{i+1} = omega_i + d_omega(omega_i, theta*_i),
theta_ap,i+1 = theta_ap,i + pi (omega_i + omega_{i+1}) + d_phi(omega_i, theta*_i), from a grid
store of d_omega and d_phi over (omega, theta*). `theta_star_update` is the one statement
of this step: the walk kernel, the vectorised `ThetaStarSurrogate.update` and the cost
measurement of `spinmodel.symplectic.accuracy_report` all run it.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..interp import padded_eval_pair
from .base import STEP_THETA_STAR
from .interpolated import Surrogate

_INV_PI = 1.0 / math.pi


@nb.njit(cache=True, inline="always")
def theta_star_update(P1, P2, n_w, n_p, w0, dw, method, theta, omega):
    """One orbit of the theta-star map: (theta' unwrapped, omega'); NaN outside the grid.

    ``theta`` is the aphelion angle (rad, any real value), ``omega`` the spin (n).
    """
    # multiplying by 1/pi instead of dividing changes floor() only within rounding of a
    # multiple of pi, and keeps the divider off the walk kernel's critical path
    ts = theta + math.pi * omega
    ts = ts - math.pi * math.floor(ts * _INV_PI)
    d, dphi = padded_eval_pair(P1, P2, n_w, n_p, w0, dw, method, omega, ts)
    new = omega + d
    return theta + math.pi * (omega + new) + dphi, new


@nb.njit(cache=True)
def _update_many(P1, P2, n_w, n_p, w0, dw, method, theta, omega, t_out, w_out):
    for k in range(theta.size):
        t_out[k], w_out[k] = theta_star_update(P1, P2, n_w, n_p, w0, dw, method, theta[k], omega[k])


class ThetaStarSurrogate(Surrogate):
    """A theta-star store served as a deterministic map of (theta_ap, omega)."""

    kind = "theta-star"
    step_code = STEP_THETA_STAR
    redraws_angle = False
    default_interpolation = "bicubic"

    def update(self, theta, omega, uniforms=None):
        """One orbit from (theta rad, omega n): (theta' unwrapped, omega'), NaN outside
        the grid (or raised / clamped, by the ``outside`` policy)."""
        omega = self._omega(omega)
        theta, omega = np.broadcast_arrays(np.asarray(theta, float), omega)
        t = self.kernel_tables()
        t1 = np.empty(omega.size)
        w1 = np.empty(omega.size)
        _update_many(
            *t,
            np.ascontiguousarray(theta.ravel()),
            np.ascontiguousarray(omega.ravel()),
            t1,
            w1,
        )
        return t1.reshape(omega.shape), w1.reshape(omega.shape)
