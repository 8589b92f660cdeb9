"""The 3D trace of the library (`run_trace3d`, the library side of ``trace --model 3d``): a
checkpointed, resumable run of `AphelionMap3D.iterate` from planar-like start values.

The 3D map is not a `spinmodel.spinmap.SpinMap`: its state has 8 components (phi, a unit
quaternion, three body rates) and no (angle, spin) pair with a reversor (theta, omega) ->
(-theta, omega) and an angle period, which the protocol's tools (periodic orbits, residues,
island areas, chaos maps over a (theta, omega) grid) need. It has its own protocol,
`TraceMap3D`: what `run_trace3d` and `spinmodel.spin3d.aphelion.trace_dataset3d` read of
a map. `AphelionMap3D` implements it, and `run_trace3d` takes either a `SpinModel3D` (its
map built from ``backend``, ``tol`` and the torque, as always) or any `TraceMap3D`.

Split from spinmodel/spin3d/aphelion.py (the map and `trace_dataset3d`; issue 27), which does
not import this module: ``spinmodel.spin3d.run_trace3d`` is the name to use.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np
import xarray as xr

from ..aphelion import MAX_SEGMENTS
from ..errors import ParameterError, check_count, check_real, check_size
from ..io import write_netcdf_atomic
from ..parts import PartStore, run_chain
from ..provenance import set_history
from .aphelion import FAST_TOL, AphelionMap3D, trace_dataset3d
from .model import (
    NX,
    SpinModel3D,
)

#: Default orbits per checkpoint piece of `run_trace3d`. A piece costs ~10 ms to save, and
#: Ctrl-C reaches Python only between calls of the compiled engine, i.e. after a piece:
#: 20 orbits are 0.2 s at 200 n and 2-6 s at 0.1-0.3 s per orbit (a chaotic 1000 n orbit);
#: CVODES (~0.2 s per orbit at 200 n) and IDAS (~1.7 s) see Ctrl-C after each orbit.
CHECKPOINT_EVERY_3D = {"fast": 20, "cvodes": 10, "idas": 10}


@runtime_checkable
class TraceMap3D(Protocol):
    """What `run_trace3d` and `trace_dataset3d` read of a 3D map (`AphelionMap3D` has it).

    * ``model``: a `SpinModel3D` (``state(theta, omega, obliquity=, node=, wobble=)``,
      ``e``, ``sigma``, ``rho``, ``kappa``);
    * ``iterate(x, orbits, record_every=1) -> (states, info)``: states (n + 1, 8) from x
      (phi reduced), info ``turns``, ``quat_drift``, ``orbit`` of each recorded state;
      continuing from a recorded state must give the same states as one call;
    * ``check_start(x)``: refuse a start the map cannot run (before any work);
    * ``describe()`` (the provenance string) and ``yorp_attrs()`` (the torque's
      attributes, {} without one).

    Optional: ``checkpoint_every``, the default orbits per checkpoint piece (else
    `CHECKPOINT_EVERY_3D` of the map's ``backend``, 20 for an unknown one).
    """

    model: SpinModel3D

    def iterate(self, x, orbits: int, record_every: int = 1): ...

    def check_start(self, x) -> None: ...

    def describe(self) -> str: ...

    def yorp_attrs(self) -> dict: ...


def run_trace3d(
    model: SpinModel3D | TraceMap3D,
    theta0: float,
    omega0: float,
    orbits: int,
    *,
    obliquity_deg: float = 0.0,
    node_deg: float = 0.0,
    wobble_deg: float = 0.0,
    backend: str = "fast",
    tol: float = FAST_TOL,
    record_every: int = 1,
    body: str | None = None,
    output=None,
    checkpoint_every: int | None = None,
    progress: Callable[[int], None] | None = None,
    on_start: Callable[[int, int], None] | None = None,
    notice: Callable[[str], None] | None = None,
    overwrite: bool = False,
    yorp: float = 0.0,
    yorp_c2: float = 0.0,
    yorp_obliquity: float = 0.0,
    extra_attrs: dict | None = None,
) -> xr.Dataset:
    # long: ~50 of its lines are the docstring of its 20 keywords; the checkpoint plan and the
    # resume spec are in _pieces and _store_spec, the pieces' loop in spinmodel.parts.run_chain
    """A 3D trace from planar-like start values (the library side of ``trace --model 3d``).

    Runs in pieces of ``checkpoint_every`` orbits, each continuing from the last state of the
    one before (phi reduced, quaternion renormalised, as `AphelionMap3D.iterate` continues
    from orbit to orbit), so the result is bit-identical to one `AphelionMap3D.iterate` call.
    With ``output`` the finished pieces are kept in ``OUTPUT.parts/`` (a
    `spinmodel.parts.PartStore`) until the trace is complete, and a rerun resumes there.

    Parameters
    ----------
    model : SpinModel3D or TraceMap3D
        The model, whose `AphelionMap3D` is built from ``backend``, ``tol`` and the
        torque; or a 3D map itself (`AphelionMap3D` or any `TraceMap3D`: the same trace,
        bit for bit, as its model with its settings), with ``backend``, ``tol`` and the
        torque left at their defaults (the map has its own).
    theta0 : float
        Long-axis angle from pericentre, rad (before the tilt).
    omega0 : float
        Spin rate |w|, units of n.
    orbits : int
    obliquity_deg, node_deg, wobble_deg : float
        Tilt of the C axis from the orbit normal, azimuth of the tilt axis, angle between
        w and C, all in degrees (see `SpinModel3D.state`).
    backend : {"fast", "cvodes", "idas"}
    record_every : int
        Keep every ``record_every``-th aphelion.
    output : path, optional
        netCDF file, written atomically at the end.
    checkpoint_every : int, optional
        Orbits per piece, a multiple of ``record_every`` (default `CHECKPOINT_EVERY_3D`
        for the backend, rounded up to a multiple of ``record_every``).
    progress : callable, optional
        Receives the orbits of each finished piece.
    on_start : callable, optional
        ``on_start(orbits, resumed_orbits)`` before any work.
    notice : callable, optional
        Receives one-line notices (a damaged piece recomputed, a partial run discarded).
    overwrite : bool
        Discard a partial run of other settings in ``OUTPUT.parts/`` instead of refusing it.
    yorp, yorp_c2, yorp_obliquity : float
        The YORP torque, as `AphelionMap3D` (all 0: none).  A start where its rotation
        average is not valid is refused before any work; a trace that reaches such a
        state raises `IntegrationError` (the finished pieces stay in ``OUTPUT.parts/``).
    extra_attrs : dict, optional
        More dataset attributes (e.g. `spinmodel.radiation.Radiation.attrs`: how the
        torque was given), written with the rest.

    Returns
    -------
    xarray.Dataset
        As `trace_dataset3d`, with the start values (and the torque's parameters,
        `AphelionMap3D.yorp_attrs`) in the attributes.
    """
    obl = check_real("obliquity", obliquity_deg, lo=0.0, hi=180.0, lo_open=False, hi_open=False)
    node = check_real("node", node_deg)
    wob = check_real("wobble", wobble_deg, lo=0.0, hi=180.0, lo_open=False, hi_open=False)
    theta0 = check_real("theta0", theta0)
    omega0 = check_real("omega0", omega0)
    orbits = check_count("orbits", orbits)
    record_every = check_count("record_every", record_every)
    torque = {"yorp": yorp, "yorp_c2": yorp_c2, "yorp_obliquity": yorp_obliquity}
    amap = _trace_map(model, backend, tol, torque)
    x0 = amap.model.state(
        theta0,
        omega0,
        obliquity=math.radians(obl),
        node=math.radians(node),
        wobble=math.radians(wob),
    )
    amap.check_start(x0)
    every, sizes = _pieces(orbits, record_every, checkpoint_every, _default_every(amap))
    start = {
        "theta0": theta0,
        "omega0": omega0,
        "obliquity0_deg": obl,
        "node_deg": node,
        "wobble_deg": wob,
    }
    store = None
    if output is not None:
        spec = _store_spec(amap, start, orbits, record_every, every, body)
        store = PartStore(output, spec, notice=notice)
        store.resume("3D trace", discard_other=overwrite)

    def valid(k, arrays):
        n = sizes[k] // record_every
        shapes = {"state": (n, NX), "turns": (n,), "quat_drift": (n,), "orbit": (n,)}
        return all(name in arrays and arrays[name].shape == s for name, s in shapes.items())

    def piece(k, previous):
        # Pieces before the last end on a recorded state (every % record_every == 0): the
        # next continues from it exactly, with the turns and orbits counted on.
        if previous is None:
            x, turns, first = x0, 0.0, 0
        else:
            x, turns = previous["state"][-1], float(previous["turns"][-1])
            first = int(previous["orbit"][-1])
        states, info = amap.iterate(x, sizes[k], record_every=record_every)
        return {
            "state": states[1:],
            "turns": turns + info["turns"][1:],
            "quat_drift": info["quat_drift"][1:],
            "orbit": first + info["orbit"][1:],
        }

    pieces = run_chain(
        store,
        sizes,
        piece,
        validate=valid,
        progress=progress,
        on_start=on_start,
        finite=("state", "turns", "quat_drift"),
    )
    # record 0 is the start: no turns removed, no drift, orbit 0
    first = {"state": x0[None, :], "turns": [0.0], "quat_drift": [0.0], "orbit": [0]}
    cat = {name: np.concatenate([row] + [p[name] for p in pieces]) for name, row in first.items()}
    cat["orbit"] = cat["orbit"].astype(np.int64)
    states = cat.pop("state")
    info = cat
    ds = trace_dataset3d(
        states, info, amap, body=body, extra_attrs={**start, **(extra_attrs or {})}
    )
    if store is not None:
        set_history(ds.attrs, store.meta())
        write_netcdf_atomic(ds, output)
        store.remove()
    return ds


def _trace_map(model, backend, tol, torque) -> TraceMap3D:
    """The map of `run_trace3d`: built from a `SpinModel3D`, or the `TraceMap3D` given."""
    if isinstance(model, SpinModel3D):
        return AphelionMap3D(model, backend, tol=tol, **torque)
    if not isinstance(model, TraceMap3D):
        raise ParameterError(
            f"model={model!r} is neither a SpinModel3D nor a 3D map; accepted: a "
            "SpinModel3D, an AphelionMap3D or any spinmodel.spin3d.trace3d.TraceMap3D"
        )
    given = {"backend": (backend, "fast"), "tol": (tol, FAST_TOL)}
    given.update({k: (v, 0.0) for k, v in torque.items()})
    for name, (value, default) in given.items():
        if value != default:
            raise ParameterError(
                f"{name}={value!r} with a 3D map, which has its own; accepted: the map's "
                f"settings (AphelionMap3D(model, backend, tol=..., yorp=...)), or a SpinModel3D"
            )
    return model


def _default_every(amap) -> int:
    """Default orbits per piece: the map's ``checkpoint_every``, else its backend's."""
    own = getattr(amap, "checkpoint_every", None)
    if own is not None:
        return check_count("checkpoint_every", own)
    return CHECKPOINT_EVERY_3D.get(getattr(amap, "backend", None), 20)


def _pieces(orbits, record_every, checkpoint_every, default_every):
    """Orbits per checkpoint piece of `run_trace3d` and the pieces' sizes (the last shorter)."""
    if checkpoint_every is None:
        checkpoint_every = record_every * math.ceil(default_every / record_every)
    every = check_count("checkpoint_every", checkpoint_every)
    if every % record_every:
        raise ParameterError(
            f"checkpoint_every={every} with record_every={record_every}; accepted: "
            f"a multiple of record_every (a piece must end on a recorded state)"
        )
    n_pieces = math.ceil(orbits / every)
    check_size("checkpoint pieces", n_pieces, MAX_SEGMENTS, "a larger --checkpoint-every")
    return every, [min(every, orbits - k * every) for k in range(n_pieces)]


def _store_spec(amap, start, orbits, record_every, every, body):
    """The settings a resumed `run_trace3d` must match (`spinmodel.parts.PartStore`)."""
    m = amap.model
    return {
        "kind": "trace3d",
        "e": m.e,
        "sigma": m.sigma,
        "rho": m.rho,
        "kappa": m.kappa,
        "integrator": amap.describe(),
        **start,
        "orbits": orbits,
        "record_every": record_every,
        "checkpoint_every": every,
        "body": body or "",
        "parts_layout": 1,
    }
