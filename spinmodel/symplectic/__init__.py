"""A theta-star surrogate whose map is area-preserving by construction.

The interpolated theta-star map (`spinmodel.surrogates.ThetaStarSurrogate`) is not
area-preserving, and a small contraction near an elliptic point turns it into a spurious
attractor. Here the one-orbit map is written as drift, kick, drift in
``q = theta* = theta + pi omega``, and the kick comes from a generating function of the
second kind ``F2(q, P) = q P + V(q, P)`` (``P = omega'``)::

    omega  = omega' + V_q(q, omega')       (solved for omega' by Newton)
    Q      = q + V_P(q, omega')
    theta' = Q + pi omega'

which is exactly area-preserving (det J = 1) for any smooth V. Compared with a store,
``d_omega = omega' - omega = -V_q(theta*, omega')`` and ``d_phi = V_P(theta*, omega')``.

Modules: `kernels` (the compiled step, Jacobian and derivatives of V), `fit` (V fitted to
a theta-star store by linear least squares), `banded` (the block-banded Cholesky solver of
the fit's normal equations), `store` (files and `SymplecticSurrogate`, the registered kind
"symplectic") and `accuracy` (one-step errors against the exact map and cost per orbit).
For 2006 HY51 at sigma = 0.2 the twist condition the fit needs fails between ~0.2 n and
~190 n, and the default band starts above the highest failure.
"""

from __future__ import annotations

from .accuracy import _wrap_pi, accuracy_report, format_report
from .fit import (
    DEFAULT_MARGIN,
    DEFAULT_TWIST,
    KIND,
    LAYOUT_VERSION,
    RIDGES,
    TWIST_MIN,
    FitResult,
    default_band,
    fit_generating_function,
    make_symplectic_dataset,
    trig_resample,
    twist_minimum,
    zero_flux,
)
from .kernels import (
    KNOT_OFFSET,
    NEWTON_MAX_ITER,
    NEWTON_MIN_ITER,
    NEWTON_QUAD_STEP,
    NEWTON_RTOL,
    pad_coefficients,
    symplectic_derivatives,
    symplectic_step,
)
from .store import SymplecticSurrogate, open_symplectic, write_symplectic

__all__ = [
    "DEFAULT_MARGIN",
    "DEFAULT_TWIST",
    "KIND",
    "KNOT_OFFSET",
    "LAYOUT_VERSION",
    "NEWTON_MAX_ITER",
    "NEWTON_MIN_ITER",
    "NEWTON_QUAD_STEP",
    "NEWTON_RTOL",
    "RIDGES",
    "TWIST_MIN",
    "FitResult",
    "SymplecticSurrogate",
    "_wrap_pi",
    "accuracy_report",
    "default_band",
    "fit_generating_function",
    "format_report",
    "make_symplectic_dataset",
    "open_symplectic",
    "pad_coefficients",
    "symplectic_derivatives",
    "symplectic_step",
    "trig_resample",
    "twist_minimum",
    "write_symplectic",
    "zero_flux",
]
