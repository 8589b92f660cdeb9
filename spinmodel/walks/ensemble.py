"""Planning and running an ensemble: chunks on an executor, checkpoint pieces, resume
(split from spinmodel.walk, issue 27)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import xarray as xr

from .. import bodies
from ..errors import (
    ParameterError,
    StoreError,
    check_count,
)
from ..executor import Chunk, SerialExecutor
from ..io import write_netcdf_atomic
from ..parts import PartStore
from ..registry import EXACT
from ..surrogates import (
    canonical_kind,
    default_interpolation,
    surrogate_for,
)
from ..surrogates.base import KernelTables
from .chains import CHAIN_FIELDS, walk_chunk
from .dataset import assemble_dataset
from .spec import MAX_ORBITS, PARTS_LAYOUT, WalkSpec, capture_detector, start_range


# ----------------------------------------------------------------------------- the ensemble
def plan_walk(
    method: str,
    body: bodies.Body | None,
    e: float,
    sigma: float,
    chains: int,
    orbits: int,
    *,
    seed: int = 0,
    record_every: int | None = None,
    omega0_min: float | None = None,
    omega0_max: float = 970.0,
    threshold: float = 1000.0,
    capture_width: float = 2.0,
    capture_delta_rad_day: float | None = None,
    n_stuck: int = 200_000,
    surrogate=None,
    resolution: str = "fine",
    interpolation: str | None = None,
    tol: float = 1e-10,
    delta_option: str = "capture_delta",
    yorp: float = 0.0,
):
    """The ensemble a walk of ``method`` runs for a body (or an explicit model), and the
    surrogate it runs on: the decisions of ``spinmodel walk`` and of the walk figures.

    Parameters
    ----------
    method : str
        A walk method (`spinmodel.walk.METHOD_CHOICES`).
    body : Body or None
        Sets the fission spin (`bodies.fission_spin`; none for an explicit model), the
        capture detector's step (rad/day to n) and the bundled store (by catalogue name;
        a body given by its orbit uses the store of its e).
    e, sigma : float
        The model.
    chains, orbits : int
        Ensemble size and the most orbits per chain.
    record_every : int, optional
        Decimation of the stored spins; default ``orbits // 1000`` (at least 1).
    omega0_min, omega0_max : float
        Start-spin range, n (omega0_min None: the surrogate kind's default,
        `spinmodel.walk.start_range`).
    capture_width, capture_delta_rad_day, n_stuck
        The capture detector (`spinmodel.walk.capture_detector`; the step in rad/day).
    surrogate : path, optional
        A store file; default the bundled store (`spinmodel.surrogates.surrogate_for`).
    resolution, interpolation : str
        Which bundled random-theta store; the interpolation (default per kind).
    tol : float
        Tolerance of the exact method.
    delta_option : str
        The name the caller gives ``capture_delta_rad_day`` in error messages.
    yorp : float
        The YORP torque's Y, units of n^2 (`WalkSpec.yorp`; every method, the surrogate
        kinds with the per-orbit increment of `spinmodel.walks.torque`).

    Returns
    -------
    spec : WalkSpec
    surrogate : SurrogateMap or None
        None for the exact method.
    """
    chains = check_count("chains", chains, minimum=1)
    orbits = check_count("orbits", orbits, minimum=1, maximum=MAX_ORBITS)
    if record_every is None:
        record_every = max(1, orbits // 1000)
    record_every = check_count("record_every", record_every, minimum=1)
    detector = capture_detector(
        body,
        width=capture_width,
        delta_rad_day=capture_delta_rad_day,
        n_stuck=n_stuck,
        option=delta_option,
    )
    sur = surrogate_for(
        method,
        body=body.catalogue_name if body is not None else None,
        e=e,
        sigma=sigma,
        path=surrogate,
        resolution=resolution,
        interpolation=interpolation,
    )
    omega0_min, omega0_max = start_range(sur, omega0_min, omega0_max)
    spec = WalkSpec(
        method=method,
        e=e,
        sigma=sigma,
        chains=chains,
        orbits=orbits,
        seed=seed,
        record_every=record_every,
        omega0_min=omega0_min,
        omega0_max=omega0_max,
        threshold=threshold,
        fission_omega=bodies.fission_spin(body),
        detector=detector,
        interpolation=sur.interpolation if sur is not None else default_interpolation(method),
        body=body.name if body is not None else "",
        tol=tol,
        yorp=yorp,
    )
    spec.check_records()
    return spec, sur


def surrogate_tables(surrogate, method: str) -> KernelTables:
    """The kernel tables of ``surrogate`` after checking that it is of ``method``'s kind."""
    need = canonical_kind(method)
    if surrogate.kind != need:
        raise StoreError(f"method {method!r} needs a {need!r} surrogate, not {surrogate.kind!r}")
    return surrogate.kernel_tables()


def check_start_range(spec: WalkSpec, surrogate) -> None:
    if surrogate is None:
        return
    lo, hi = surrogate.omega_min, surrogate.omega_max
    for _theta, omega in spec.starts:
        if not lo <= omega <= hi:
            raise ParameterError(
                f"start omega={omega!r} is outside the surrogate; accepted: "
                f"within [{lo:g}, {hi:g}] n"
            )
    if not spec.starts and (spec.omega0_min < lo or spec.omega0_max > hi):
        raise ParameterError(
            f"start range [{spec.omega0_min:g}, {spec.omega0_max:g}] n is outside the "
            f"surrogate; accepted: within [{lo:g}, {hi:g}] n"
        )


def run_ensemble(
    spec: WalkSpec,
    surrogate=None,
    executor=None,
    *,
    output=None,
    chunk_chains: int | None = None,
    progress: Callable[[int], None] | None = None,
    on_start: Callable[[int, int], None] | None = None,
    notice: Callable[[str], None] | None = None,
    overwrite: bool = False,
    extra_attrs: dict | None = None,
) -> xr.Dataset:
    """Run an ensemble of chains; checkpointed when ``output`` is given.

    Parameters
    ----------
    spec : WalkSpec
    surrogate : Surrogate, optional
        Required for the surrogate methods; its (e, sigma) must match the spec's.
    executor : Executor, optional
        Default serial.
    output : path, optional
        Final netCDF file; finished chunks of chains are kept in ``OUTPUT.parts/`` so that
        an interrupted run resumes without losing a finished chain.
    chunk_chains : int, optional
        Chains per chunk (default: about four chunks per worker; for the exact method
        rounded up to a multiple of `fast.LANES`, the chains its engine advances
        together). Each chain has its own
        random stream, so neither this nor the executor shapes the results: a run resumes
        with any number of workers, locally or on dask.
    overwrite : bool
        Discard a partial run of other settings in ``OUTPUT.parts/`` instead of refusing it.
    notice : callable, optional
        Receives one-line notices (a damaged checkpoint piece recomputed).
    extra_attrs : dict, optional
        Added to the dataset's attributes (the torque's parameters,
        `spinmodel.radiation.Radiation.attrs`).

    Returns
    -------
    xarray.Dataset
        Per-chain summaries on ``chain``, decimated ``omega`` on (chain, orbit), the pooled
        histogram on ``omega_bin``, and ensemble statistics in attrs and ``stat`` variables.
    """
    spec.check_records()
    executor = executor or SerialExecutor()
    tables = None
    if spec.method != EXACT:
        if surrogate is None:
            raise ParameterError(f"method {spec.method!r} needs a surrogate store")
        for name, have, want in (
            ("e", surrogate.e, spec.e),
            ("sigma", surrogate.sigma, spec.sigma),
        ):
            if not math.isclose(have, want, rel_tol=1e-12):
                raise StoreError(
                    f"surrogate was built for {name}={have!r}, not the requested {name}={want!r}"
                )
        check_start_range(spec, surrogate)
        tables = surrogate_tables(surrogate, spec.method)
    per = chunk_chains or max(1, math.ceil(spec.chains / (4 * max(1, executor.workers))))
    if spec.method == EXACT and not chunk_chains:
        from ..engine.lanes import LANES

        per = LANES * math.ceil(per / LANES)  # whole batches of lanes
    per = check_count("chunk_chains", per, minimum=1)
    store, results = _resume(spec, surrogate, output, notice, overwrite)
    done = np.zeros(spec.chains, dtype=bool)
    for k in sorted(results):
        if np.any(done[results[k]["chains"]]):  # pragma: no cover - pieces are disjoint
            raise StoreError(f"{str(store.folder)!r} holds overlapping pieces; remove it")
        done[results[k]["chains"]] = True
    todo = np.flatnonzero(~done)
    if on_start is not None:
        on_start(spec.chains, int(done.sum()))
    chunks = []
    for lo in range(0, todo.size, per):
        ch = todo[lo : lo + per]
        chunks.append(
            Chunk(
                key=int(ch[0]),
                func=walk_chunk,
                args=(spec, tables, ch),
                label=f"chains {ch[0]}..{ch[-1]}",
            )
        )

    def on_result(k, res):
        if store is not None:
            store.save(k, res)
        results[k] = res
        if progress is not None:
            progress(len(res["chains"]))

    try:
        executor.run(chunks, on_result)
    finally:
        if store is not None:
            store.discard_if_empty()
    keys = sorted(results)
    ds = assemble_dataset(
        spec,
        [results[k] for k in keys],
        surrogate,
        meta=store.meta() if store is not None else None,
    )
    ds.attrs.update(extra_attrs or {})
    if output is not None:
        write_netcdf_atomic(ds, output)
        store.remove()
    return ds


def _resume(spec: WalkSpec, surrogate, output, notice, overwrite):
    """The checkpoint store of ``output`` (None without one) and its finished pieces,
    keyed by a piece's first chain."""
    if output is None:
        return None, {}
    sd = spec.to_dict()
    sd["surrogate_checksum"] = surrogate.ds.attrs.get("checksum") if surrogate else ""
    sd["parts_layout"] = PARTS_LAYOUT
    store = PartStore(output, sd, notice=notice)
    store.resume("walk", discard_other=overwrite)
    # NaN is meaningful in the records (after a chain stops), never in its start or
    # in the histogram counts
    results = store.load_valid(
        store.keys(),
        lambda k, a: _valid_piece(spec, k, a),
        finite=("omega_start", "theta_start", "hist"),
    )
    return store, results


def _valid_piece(spec: WalkSpec, key: int, a: dict) -> bool:
    """A walk piece holds its chains (first = key) with arrays of the spec's shapes."""
    need = {name: () for name in CHAIN_FIELDS}
    need["rec"] = (spec.n_records,)
    need["hist"] = (spec.n_bins + 2,)
    ch = a.get("chains")
    if ch is None or ch.ndim != 1 or ch.size == 0 or int(ch[0]) != key:
        return False
    if ch.min() < 0 or ch.max() >= spec.chains or np.unique(ch).size != ch.size:
        return False
    return all(n in a and a[n].shape == (ch.size, *shape) for n, shape in need.items())
