"""Verification of a fixed point by long exact orbits (normal form, libration).

Split from spinmodel.resonance (issue 27), which re-exports every name.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..aphelion import AphelionMap, check_backend
from ..constants import PAPER_OMEGA0, PAPER_ORBITS, PAPER_THETA0
from ..errors import (
    check_count,
)
from ..model import SpinModel
from ..provenance import provenance
from ..settings import IntegratorSettings
from .common import Resonance
from .fixed import _check_guess, find_fixed_point


# ---------------------------------------------------------------- verification
def _normal_form(fp: Resonance) -> np.ndarray:
    """P^-1 of M = P Rot P^-1 (elliptic point), to measure winding angles."""
    M = np.asarray(fp.monodromy)
    lam, vec = np.linalg.eig(M)
    i = int(np.argmax(lam.imag))
    v = vec[:, i]
    P = np.column_stack([v.real, v.imag])
    return np.linalg.inv(P)


def verify_orbit(
    model: SpinModel,
    theta0: float = PAPER_THETA0,
    omega0: float = PAPER_OMEGA0,
    orbits: int = PAPER_ORBITS,
    *,
    fixed_point: Resonance | None = None,
    backend: str = "cvodes",
    body: str | None = None,
    settings: IntegratorSettings | None = None,
) -> xr.Dataset:
    # long: 92 lines of code (under 120); the rest is the signature (11 lines) and
    # the numpydoc docstring (30 lines) of its parameters, which a split would not shorten
    """Integrate exact orbits from a start and measure its circulation around a resonance.

    Parameters
    ----------
    model : SpinModel
    theta0, omega0 : float
        Start at aphelion (rad, n); default the paper's Fig. 6 start.
    orbits : int
        Number of orbits (default 400, as in the paper).
    fixed_point : Resonance, optional
        The resonance to measure against; default: `find_fixed_point` from the start.
    backend : {"cvodes", "idas", "fast"}
        Integrator of the verification orbits.

    Returns
    -------
    xarray.Dataset
        Over ``orbit``: theta, omega, d_theta (theta offset from the resonance, wrapped to
        [-pi/2, pi/2)), d_omega (omega - omega_fp), winding (cumulative angle around the
        resonance in its linear normal-form coordinates, rad). Global attrs: omega_min,
        omega_max, circulations, mean_rotation (winding per cycle / 2 pi), the resonance
        (fp_theta, fp_omega, fp_stability, fp_rotation_number, fp_island) and
        inside_island.

    Notes
    -----
    In normal-form coordinates y = P^-1 (x - x_fp) the linearised cycle map is a rotation
    by 2 pi nu, so angle increments stay below pi for nu < 1/2 and unwrap unambiguously;
    mean_rotation should be close to the rotation number for a small circulation.
    """
    theta0, omega0 = _check_guess(theta0, omega0)
    orbits = check_count("orbits", orbits, minimum=1)
    check_backend(backend)
    if fixed_point is None:
        fixed_point = find_fixed_point(model, theta0, omega0, settings=settings)
    fp = fixed_point
    amap = AphelionMap(
        model,
        backend=backend,
        **({"settings": settings} if settings and backend == "cvodes" else {}),
    )
    theta, omega = amap.iterate(theta0, omega0, orbits)
    k = np.arange(orbits + 1)
    # Offsets are measured every orbit against the cycle's m pi/k per orbit (exact for k=1).
    ref = fp.theta + k * fp.half_turns * math.pi / fp.period
    d_theta = np.mod(theta - ref + math.pi / 2, math.pi) - math.pi / 2
    d_omega = omega - fp.omega
    winding = np.full(orbits + 1, np.nan)
    circ = math.nan
    if fp.kind == "elliptic":
        Pinv = _normal_form(fp)
        sel = slice(0, None, fp.period)
        y = Pinv @ np.vstack([d_theta[sel], d_omega[sel]])
        ang = np.unwrap(np.arctan2(y[1], y[0]))
        w = -(ang - ang[0])  # the cycle map turns clockwise in (y0, y1), see _normal_form
        winding[sel] = w
        circ = float(w[-1] / (2 * math.pi))
    cycles = orbits // fp.period
    inside = bool(np.nanmax(np.abs(d_omega)) <= fp.island) if np.isfinite(fp.island) else False
    ds = xr.Dataset(
        {
            "theta": (
                "orbit",
                theta,
                {"units": "rad", "long_name": "aphelion angle from pericentre, unwrapped"},
            ),
            "omega": (
                "orbit",
                omega,
                {"units": "1", "spinmodel_units": "n", "long_name": "aphelion spin rate"},
            ),
            "d_theta": (
                "orbit",
                d_theta,
                {
                    "units": "rad",
                    "long_name": "theta - theta_fp - orbit m pi/k, wrapped to [-pi/2, pi/2)",
                },
            ),
            "d_omega": (
                "orbit",
                d_omega,
                {"units": "1", "spinmodel_units": "n", "long_name": "omega - omega_fp"},
            ),
            "winding": (
                "orbit",
                winding,
                {
                    "units": "rad",
                    "long_name": "cumulative angle around the resonance in its "
                    "normal-form coordinates (every k-th orbit)",
                },
            ),
        },
        coords={"orbit": ("orbit", k, {"long_name": "aphelion passage (0 = start)"})},
        attrs=provenance(
            kind="resonance-verification",
            body=body,
            e=model.e,
            sigma=model.sigma,
            integrator=amap.describe(),
            theta0=theta0,
            omega0=omega0,
            orbits=orbits,
            omega_min=float(omega.min()),
            omega_max=float(omega.max()),
            d_theta_max=float(np.abs(d_theta).max()),
            circulations=circ,
            mean_rotation=circ / cycles if cycles else math.nan,
            fp_theta=fp.theta,
            fp_omega=fp.omega,
            fp_period=fp.period,
            fp_half_turns=fp.half_turns,
            fp_stability=fp.kind,
            fp_trace=fp.stability.trace,
            fp_rotation_number=fp.stability.rotation_number,
            fp_island=fp.island,
            fp_residual=fp.residual,
            inside_island=inside,
        ),
    )
    return ds
