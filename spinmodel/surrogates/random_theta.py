"""The random-theta kind (the paper's "fast method"): a fresh aphelion angle every orbit.

omega_{i+1} = omega_i + d_omega(theta_i, omega_i) with theta_i uniform in [0, pi) drawn
anew every orbit, from a grid store of d_omega(omega, theta).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..errors import ParameterError
from ..interp import padded_eval
from ..walkkernel import LEFT_ABOVE, LEFT_BELOW, RUNNING, uniform, walk_loop, walk_loop_torque
from .interpolated import Surrogate


@nb.njit(cache=True, inline="always")
def random_theta_update(P, n_w, n_p, w0, dw, method, theta, omega):
    """omega' of one orbit at aphelion angle theta in [0, pi), units of n (NaN outside)."""
    return omega + padded_eval(P, n_w, n_p, w0, dw, method, omega, theta)


@nb.njit(cache=True, inline="always")
def _walk_step(P1, P2, n_w, n_p, w0, dw, method, theta, omega, s):
    """The walk's step: omega' from the store, then a fresh angle from the chain's stream."""
    w1 = random_theta_update(P1, n_w, n_p, w0, dw, method, theta, omega)
    if w1 != w1:
        return theta, omega, LEFT_BELOW if omega < w0 else LEFT_ABOVE
    return math.pi * uniform(s), w1, RUNNING


@nb.njit(cache=True)
def walk_kernel(
    P1, P2, n_w, n_p, w0, dw, method, chains, seed, n_orbits, start_lo, start_hi, given, pf,
    pi_, out_f, out_i, rec, hist,
):  # fmt: skip
    """Chains of the random-theta map (`spinmodel.walkkernel.walk_loop`)."""
    walk_loop(
        _walk_step, P1, P2, n_w, n_p, w0, dw, method, chains, seed, n_orbits, start_lo,
        start_hi, given, pf, pi_, out_f, out_i, rec, hist,
    )  # fmt: skip


@nb.njit(cache=True)
def torque_kernel(
    P1, P2, n_w, n_p, w0, dw, method, pre_theta, pre_omega, post_theta, post_omega, chains,
    seed, n_orbits, start_lo, start_hi, given, pf, pi_, out_f, out_i, rec, hist,
):  # fmt: skip
    """`walk_kernel` with the YORP torque's per-orbit increment
    (`spinmodel.walkkernel.walk_loop_torque`, `spinmodel.walks.torque`)."""
    walk_loop_torque(
        _walk_step, P1, P2, n_w, n_p, w0, dw, method, pre_theta, pre_omega, post_theta,
        post_omega, chains, seed, n_orbits, start_lo, start_hi, given, pf, pi_, out_f, out_i,
        rec, hist,
    )  # fmt: skip


@nb.njit(cache=True)
def _update_many(P, n_w, n_p, w0, dw, method, theta, omega, w_out):
    for k in range(theta.size):
        w_out[k] = random_theta_update(P, n_w, n_p, w0, dw, method, theta[k], omega[k])


class RandomThetaSurrogate(Surrogate):
    """A random-theta store served to walks: the angle carries no memory between orbits."""

    kind = "random-theta"
    walk_kernel = staticmethod(walk_kernel)
    #: the walk kernel with the YORP torque's per-orbit increment (`spinmodel.walks.torque`)
    torque_kernel = staticmethod(torque_kernel)
    redraws_angle = True
    #: linear: the convergence study shows it robust at low spin (docs/validation.md)
    default_interpolation = "linear"

    def update(self, theta, omega, uniforms=None):
        """(pi u, omega + d_omega(theta, omega)); ``uniforms`` u in [0, 1) are required."""
        if uniforms is None:
            raise ParameterError(
                "the random-theta map draws the next angle; accepted: uniforms in [0, 1)"
            )
        omega = self._omega(omega)
        theta, omega, u = np.broadcast_arrays(
            np.asarray(theta, float), omega, np.asarray(uniforms, float)
        )
        t = self.kernel_tables()
        w1 = np.empty(omega.size)
        _update_many(
            t.P1,
            t.n_w,
            t.n_p,
            t.w0,
            t.dw,
            t.interpolation,
            np.ascontiguousarray(theta.ravel() % math.pi),
            np.ascontiguousarray(omega.ravel()),
            w1,
        )
        return math.pi * u, w1.reshape(omega.shape)
