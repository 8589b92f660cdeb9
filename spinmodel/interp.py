"""Compiled interpolation kernels over uniform (omega, angle) grids, periodic in the angle.

The table is sampled at omega_k = omega0 + k d_omega (k = 0..n_omega-1) and at angles
phi_j = j pi / n_phi (j = 0..n_phi-1, period pi). Two methods:

* ``LINEAR`` (0): bilinear;
* ``BICUBIC`` (1): the interpolating tensor-product cubic B-spline. Coefficients come from
  `scipy.ndimage.spline_filter1d` (``grid-wrap`` along the angle, ``mirror`` along omega);
  evaluation sums 4 x 4 B-spline weights, which reproduces
  `scipy.ndimage.map_coordinates(order=3)` (a test checks it).

A query with omega outside [omega_0, omega_last] returns NaN: the caller chooses the policy
(raise, stop a chain with a recorded reason, or clamp explicitly).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

LINEAR = 0
BICUBIC = 1
METHODS = {"linear": LINEAR, "bicubic": BICUBIC}


@nb.njit(cache=True, inline="always")
def _mirror(k, n):
    if n == 1:
        return 0
    period = 2 * (n - 1)
    k = k % period
    if k < 0:
        k += period
    return k if k < n else period - k


@nb.njit(cache=True)
def interp2(table, omega0, d_omega, method, omega, phi):
    """Interpolate ``table[omega, phi]`` at one point; NaN outside the omega range."""
    n_w, n_p = table.shape
    u = (omega - omega0) / d_omega
    if not (u >= -1e-9 and u <= (n_w - 1) + 1e-9):
        return np.nan
    v = phi / (math.pi / n_p)
    v = v - n_p * math.floor(v / n_p)
    if method == LINEAR:
        i = int(math.floor(u))
        if i >= n_w - 1:
            i = n_w - 2
        if i < 0:
            i = 0
        fu = u - i
        j = int(math.floor(v))
        fv = v - j
        j0 = j % n_p
        j1 = (j + 1) % n_p
        a = table[i, j0] * (1 - fv) + table[i, j1] * fv
        b = table[i + 1, j0] * (1 - fv) + table[i + 1, j1] * fv
        return a * (1 - fu) + b * fu
    i = int(math.floor(u))
    j = int(math.floor(v))
    tu = u - i
    tv = v - j
    wu0 = (1 - tu) ** 3 / 6
    wu1 = (3 * tu**3 - 6 * tu**2 + 4) / 6
    wu2 = (-3 * tu**3 + 3 * tu**2 + 3 * tu + 1) / 6
    wu3 = tu**3 / 6
    wv0 = (1 - tv) ** 3 / 6
    wv1 = (3 * tv**3 - 6 * tv**2 + 4) / 6
    wv2 = (-3 * tv**3 + 3 * tv**2 + 3 * tv + 1) / 6
    wv3 = tv**3 / 6
    total = 0.0
    for a in range(4):
        wa = wu0 if a == 0 else (wu1 if a == 1 else (wu2 if a == 2 else wu3))
        ia = _mirror(i - 1 + a, n_w)
        row = 0.0
        for b in range(4):
            wb = wv0 if b == 0 else (wv1 if b == 1 else (wv2 if b == 2 else wv3))
            jb = (j - 1 + b) % n_p
            row += wb * table[ia, jb]
        total += wa * row
    return total


@nb.njit(cache=True)
def interp2_many(table, omega0, d_omega, method, omega, phi, out):
    for k in range(omega.size):
        out[k] = interp2(table, omega0, d_omega, method, omega[k], phi[k])
    return out


def prepare_table(values: np.ndarray, method: int) -> np.ndarray:
    """The table the kernels read: samples (linear) or B-spline coefficients (bicubic).

    Parameters
    ----------
    values : ndarray, shape (n_omega, n_phi)
        Samples over one period of the angle (the duplicate end point at pi excluded).
    """
    values = np.ascontiguousarray(values, dtype=np.float64)
    if method == LINEAR:
        return values
    from scipy.ndimage import spline_filter1d

    c = spline_filter1d(values, order=3, axis=1, mode="grid-wrap")
    if values.shape[0] > 1:
        c = spline_filter1d(c, order=3, axis=0, mode="mirror")
    return np.ascontiguousarray(c)
