"""Where a generating function of the theta-star kick can exist, from exact Jacobians (issue 8).

    python docs/studies/generating_function_existence.py

The one-orbit map is M = D K D with the half-orbit drift D(theta, omega) = (theta + pi omega,
omega) and the pericentre kick K(theta*, omega) = (Q, omega'). From the exact Jacobian J of M
(`spinmodel.fast.map_nodes_jacobian`), DK = D^-1 J D^-1, so
    K22 = d omega'/d omega at fixed theta* = J11 - pi J10       (type 2, F2(theta*, omega'),
                                                                 needs K22 > 0)
    tr DK = J00 + J11 - 2 pi J10                                 (Poincare / midpoint, needs
                                                                 tr DK > -2)
Prints both at the points where they were found most negative, then scans 0.3..1.5 n
(step 0.05 n x 16 theta*) and 60..95 n (step 0.25 n x 16 theta*) for their minima.
"""

from __future__ import annotations

import math

import _study
import numpy as np

NAME = "generating_function_existence"
E, SIGMA = 0.9684, 0.2


def kick_quantities(omega, theta_star):
    """K22, tr DK and det J of the exact one-orbit map at (omega n, theta* rad)."""
    from spinmodel.fast import map_nodes_jacobian

    omega = np.asarray(omega, float).ravel()
    ts = np.asarray(theta_star, float).ravel()
    J = map_nodes_jacobian(ts - math.pi * omega, omega, E, SIGMA)[2]
    k22 = J[:, 1, 1] - math.pi * J[:, 1, 0]
    tr = J[:, 0, 0] + J[:, 1, 1] - 2 * math.pi * J[:, 1, 0]
    return k22, tr, np.linalg.det(J)


def run(scan_step_scale: float = 1.0) -> dict:
    """The three points and the two scans (step multiplied by ``scan_step_scale``)."""
    res = {}
    for w, q in ((0.606, 2.847), (77.2, 1.37), (966.5, 1.0)):
        k22, tr, det = kick_quantities([w], [q])
        res[f"point_{w:g}"] = {"K22": k22[0], "trDK": tr[0], "detJ": det[0]}
        print(
            f"omega = {w:7.3f} n, theta* = {q:.3f}: K22 = {k22[0]:+.3f}, tr DK = {tr[0]:+.3f}"
            f" (det J = {det[0]:.12f})"
        )
    for lo, hi, step in ((0.3, 1.5, 0.05), (60.0, 95.0, 0.25)):
        W, Q = np.meshgrid(
            np.arange(lo, hi + 1e-9, step * scan_step_scale),
            np.arange(16) * math.pi / 16,
            indexing="ij",
        )
        k22, tr, _ = kick_quantities(W, Q)
        i, k = np.argmin(k22), np.argmin(tr)
        res[f"scan_{lo:g}_{hi:g}"] = {
            "min_K22": k22[i],
            "at_K22": W.ravel()[i],
            "min_trDK": tr[k],
            "at_trDK": W.ravel()[k],
            "frac_K22_negative": float((k22 < 0).mean()),
            "frac_trDK_below_minus2": float((tr < -2).mean()),
        }
        print(
            f"scan {lo:g}..{hi:g} n: min K22 = {k22[i]:+.3f} at {W.ravel()[i]:.2f} n; "
            f"min tr DK = {tr[k]:+.3f} at {W.ravel()[k]:.2f} n; K22 < 0 at "
            f"{(k22 < 0).mean():.1%}, tr DK < -2 at {(tr < -2).mean():.1%} of the points"
        )
    return res


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="scan steps 4 times coarser")
    a = _study.parse(p, argv)
    with _study.Record(NAME, a) as rec:
        for k, v in run(4.0 if a.quick else 1.0).items():
            rec.value(k, v)


if __name__ == "__main__":
    main()
