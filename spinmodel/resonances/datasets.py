"""The resonance datasets (a scan's points with units and provenance) and the walk
captures refined to resonances.

Split from spinmodel.resonance (issue 27), which re-exports every name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import xarray as xr

from ..errors import (
    ParameterError,
    shown,
)
from ..model import SpinModel
from ..provenance import provenance
from .common import DEFAULT_ABSTOL, FixedPointError, Resonance
from .fixed import find_fixed_point


# ---------------------------------------------------------------- datasets
def refine_walk_captures(
    model: SpinModel,
    walk: xr.Dataset,
    *,
    source: str | None = None,
    body: str | None = None,
    progress=None,
    **find_kw,
) -> tuple[xr.Dataset, list[str]]:
    """Newton-refine the endpoint of every captured chain of a walk into a fixed point.

    Parameters
    ----------
    model : SpinModel
    walk : xarray.Dataset
        A walk dataset with ``theta_final`` (rad), ``omega_final`` (n) and ``captured``.
    source : str, optional
        Where the walk came from (recorded as the ``source`` attribute).
    body : str, optional
        Body name for the attributes.
    progress : callable, optional
        Called with 1 after each captured chain is tried.
    **find_kw
        Passed to `find_fixed_point` (``period``, ``abstol``, ``max_iter``,
        ``island_orbits``).

    Returns
    -------
    (xarray.Dataset, list of str)
        The refined points as `fixed_points_dataset` (with a ``chain`` coordinate naming the
        walk chain of each point), and one message per chain whose Newton did not converge.

    Raises
    ------
    ParameterError
        The walk has no captured chain.
    FixedPointError
        No captured endpoint converged.
    """
    where = repr(source) if source is not None else "the walk"
    for name, want in (("e", model.e), ("sigma", model.sigma)):
        have = walk.attrs.get(name)
        if have is None or not math.isclose(float(have), want, rel_tol=1e-12):
            raise ParameterError(
                f"{where} is a walk of {name}={shown(have)}, not of the model asked "
                f"({name}={want!r}): its endpoints are no guesses for this model; accepted: "
                f"the walk's model (e={shown(walk.attrs.get('e'))}, "
                f"sigma={shown(walk.attrs.get('sigma'))})"
            )
    cap = np.asarray(walk["captured"].values, dtype=bool).ravel()
    th = np.asarray(walk["theta_final"].values, dtype=float).ravel()
    om = np.asarray(walk["omega_final"].values, dtype=float).ravel()
    chains = np.flatnonzero(cap)
    if chains.size == 0:
        raise ParameterError(f"{where} has no captured chain; nothing to refine")
    points, used, failures = [], [], []
    for c in chains:
        try:
            points.append(find_fixed_point(model, th[c], om[c], **find_kw))
            used.append(int(c))
        except FixedPointError as exc:
            failures.append(f"chain {c}: {exc}")
        if progress is not None:
            progress(1)
    if not points:
        raise FixedPointError(f"no captured endpoint of {where} converged; first: {failures[0]}")
    extra = {"source": str(source)} if source is not None else {}
    ds = fixed_points_dataset(
        points,
        model,
        body=body,
        integrator="cvodes",
        extra_coords={
            "chain": (
                "point",
                np.asarray(used),
                {"units": "1", "long_name": "walk chain the point was refined from"},
            )
        },
        **extra,
    )
    return ds, failures


def fixed_points_dataset(
    points: Sequence[Resonance],
    model: SpinModel,
    *,
    body: str | None = None,
    integrator: str | None = None,
    extra_coords: dict | None = None,
    **attrs,
) -> xr.Dataset:
    """The resonances as a self-describing Dataset over dimension ``point``.

    Complex eigenvalues are stored as ``eigenvalue_real`` / ``eigenvalue_imag`` over a
    dimension ``eig`` (netCDF has no complex type).
    """
    # long: one block per output variable (21, each with units and a long name): the
    # dataset's schema reads top to bottom here, which splitting would scatter
    n = len(points)

    def col(fn, dtype=float):
        return np.array([fn(p) for p in points], dtype=dtype)

    ev = np.array([p.stability.eigenvalues for p in points], dtype=complex).reshape(n, 2)
    mono = np.array([p.monodromy for p in points], dtype=float).reshape(n, 2, 2)
    data = {
        "theta": (
            "point",
            col(lambda p: p.theta),
            {"units": "rad", "long_name": "aphelion angle of the long axis from pericentre"},
        ),
        "omega": (
            "point",
            col(lambda p: p.omega),
            {"units": "1", "spinmodel_units": "n", "long_name": "aphelion spin rate"},
        ),
        "half_turns": (
            "point",
            col(lambda p: p.half_turns, np.int64),
            {"units": "1", "long_name": "half-turns m per cycle: theta_k = theta + m pi"},
        ),
        "period": (
            "point",
            col(lambda p: p.period, np.int64),
            {"units": "1", "long_name": "orbits per cycle k"},
        ),
        "stability": (
            "point",
            np.array([p.stability.kind for p in points], dtype=object),
            {"long_name": "linear stability (elliptic / hyperbolic / parabolic)"},
        ),
        "trace": (
            "point",
            col(lambda p: p.stability.trace),
            {"units": "1", "long_name": "trace of the monodromy matrix"},
        ),
        "determinant": (
            "point",
            col(lambda p: p.stability.determinant),
            {"units": "1", "long_name": "determinant of the monodromy matrix"},
        ),
        "eigenvalue_real": (
            ("point", "eig"),
            ev.real,
            {"units": "1", "long_name": "real part of the monodromy eigenvalues"},
        ),
        "eigenvalue_imag": (
            ("point", "eig"),
            ev.imag,
            {"units": "1", "long_name": "imaginary part of the monodromy eigenvalues"},
        ),
        "monodromy": (
            ("point", "row", "col"),
            mono,
            {
                "units": "1",
                "long_name": "monodromy matrix d(theta_k, omega_k)/d(theta, omega) (theta in rad "
                "and omega in n, both dimensionless)",
            },
        ),
        "residue": (
            "point",
            col(lambda p: p.stability.residue),
            {"units": "1", "long_name": "Greene residue (2 - trace)/4"},
        ),
        "rotation_number": (
            "point",
            col(lambda p: p.stability.rotation_number),
            {
                "units": "1/cycle",
                "long_name": "arccos(trace/2)/(2 pi) of an elliptic point (NaN otherwise)",
            },
        ),
        # the paper's Omega, renamed: netCDF names may not differ only in case (CF 2.3)
        "update_amplitude": (
            "point",
            col(lambda p: p.Omega),
            {
                "units": "1",
                "spinmodel_units": "n",
                "long_name": "local update amplitude Omega: half the peak-to-peak of "
                "d_omega over omega +- 1/2 n at the point's theta",
            },
        ),
        "paper_criterion": (
            "point",
            col(lambda p: p.paper_criterion, np.int8),
            {
                "units": "1",
                "long_name": "Omega < n/pi (the paper's stability condition)",
                "flag_values": np.array([0, 1], np.int8),
                "flag_meanings": "false true",
            },
        ),
        "restoring": (
            "point",
            col(lambda p: p.restoring, np.int8),
            {
                "units": "1",
                "long_name": "trace < 2: the update opposes an omega "
                "offset (the paper's minus-sign root)",
                "flag_values": np.array([0, 1], np.int8),
                "flag_meanings": "false true",
            },
        ),
        "island": (
            "point",
            col(lambda p: p.island),
            {
                "units": "1",
                "spinmodel_units": "n",
                "long_name": "island half-width along omega at fixed theta "
                "(NaN when not elliptic or not estimated)",
            },
        ),
        "residual": (
            "point",
            col(lambda p: p.residual),
            {
                "units": "1",
                "long_name": "max |Phi^k(x) - x - (m pi, 0)| at the point (theta in rad and omega "
                "in n, both dimensionless)",
            },
        ),
        "iterations": (
            "point",
            col(lambda p: p.iterations, np.int64),
            {"units": "1", "long_name": "Newton iterations"},
        ),
        "method": (
            "point",
            np.array([p.method for p in points], dtype=object),
            {
                "long_name": "casadi: CVODES Newton and monodromy; fast: compiled engine "
                "root and variational Jacobian"
            },
        ),
    }
    coords = {
        "point": ("point", np.arange(n), {"units": "1", "long_name": "periodic point index"}),
        "eig": (
            "eig",
            np.arange(2),
            {"units": "1", "long_name": "eigenvalue index (largest modulus first)"},
        ),
    }
    if extra_coords:
        coords.update(extra_coords)
    return xr.Dataset(
        data,
        coords=coords,
        attrs=provenance(
            kind="resonances",
            body=body,
            e=model.e,
            sigma=model.sigma,
            integrator=integrator,
            abstol_newton=DEFAULT_ABSTOL,
            **attrs,
        ),
    )
