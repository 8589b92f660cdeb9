"""Chaos indicator of an area-preserving map: MEGNO and finite-time Lyapunov exponents.

The indicator is computed for any map given as a vectorised callable ``step(x, y) ->
(x', y')`` (`megno`), and on a (theta, omega) grid for any `spinmodel.spinmap.SpinMap`
(`chaos_map(m, ...)`, `line_fractions(m, ...)`: an `exact.ExactMap`, a surrogate's
``spin_map()``, the standard map) or, as before, for the exact aphelion map of (e, sigma)
on the compiled engine (`chaos_map(e, sigma, ...)`). A map that has the optional
capability ``call_status`` (`spinmodel.spinmap`) reports failed cells itself; any other is
called through `spinmodel.spinmap.call_status`.

Method
------
Two-trajectory (Benettin) tangent estimate: a shadow orbit is kept at distance ``d0``
from the reference orbit along the unit tangent vector ``u``; after each step the
difference quotient ``v_k = (shadow' - ref') / d0`` approximates ``J u`` (J the one-step
Jacobian), its length ``g_k = |v_k|`` is the growth of that step, and the shadow is put
back at ``ref' + d0 v_k / |v_k|`` (renormalisation every step, so the difference stays in
the linear regime).  From ``delta_k = ln g_k``:

* finite-time Lyapunov exponent ``lambda_N = (1/N) sum_k delta_k`` (per iteration);
* MEGNO (Cincotta & Simo 2000, discrete form)
  ``Y_N = (2/N) sum_{k<=N} k delta_k`` and its running mean
  ``<Y>_N = (1/N) sum_{j<=N} Y_j``.

For a quasi-periodic orbit the tangent vector grows linearly, ``<Y>_N -> 2``; at a stable
periodic orbit it stays bounded, ``<Y>_N -> 0``; on a chaotic orbit with Lyapunov exponent
lambda, ``<Y>_N ~ lambda N / 2``.  An orbit is called chaotic when ``<Y>_N`` exceeds
`DEFAULT_THRESHOLD`: the regular values are 0 or 2 up to oscillations that decay like 1/N
(tests/structure/test_chaos.py measures them below 2.5 at N = 500 on the standard map), while a
chaotic orbit with lambda >= 0.04 per iteration passes 5 within 250 iterations.  Orbits
in the sea with smaller exponents (sticky orbits near island boundaries, for the length of
the run) are counted as regular; the threshold sensitivity of every derived figure is
reported by `spinmodel.portrait.measure`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import xarray as xr

from .. import fast
from ..errors import ParameterError, check_count, check_real
from ..executor import Chunk, SerialExecutor
from ..provenance import provenance
from ..spinmap import MapBase, SpinMap, call_status, map_attrs

__all__ = [
    "DEFAULT_THRESHOLD",
    "DEFAULT_D0",
    "megno",
    "chaos_map",
    "chaos_map_of",
    "classify",
    "EngineMap",
    "line_fractions",
    "line_fractions_of",
    "sea_fraction",
]

#: <Y> above which an orbit is called chaotic (see the module docstring).
DEFAULT_THRESHOLD = 5.0
#: Shadow-orbit distance of the two-trajectory estimate for the spin map (rad and n).
#: The one-orbit errors of nearby orbits of the compiled engine are correlated; difference
#: quotients at 1e-7..1e-5 agree with the variational Jacobian to <= 3e-3 relative
#: (tests/structure/test_chaos.py checks one step against `spinmodel.fast.map_nodes_jacobian`).
DEFAULT_D0 = 1e-6
#: `chaos_map` stops iterating a cell once <Y> exceeds this (chaotic at every threshold
#: tried, 3..10): in the sea this happens within ~10-30 orbits, which cuts the cost of a
#: map several times; a sticky sea orbit that would later look regular is then counted as
#: chaotic, which it is.
DEFAULT_STOP = 20.0


def megno(
    step: Callable,
    x0,
    y0,
    n_iter: int,
    *,
    d0: float = 1e-8,
    period_x: float | None = None,
    period_y: float | None = None,
    seed: int = 0,
    stop_above: float | None = None,
) -> dict:
    """MEGNO and finite-time Lyapunov exponent of many orbits of a 2-D map.

    Parameters
    ----------
    step : callable
        ``step(x, y) -> (x', y')`` on 1-D float arrays (vectorised over orbits); a third
        returned item, if any, is a per-orbit status array (0 = ok).
    x0, y0 : array_like
        Start states (same shape; flattened).
    n_iter : int
        Iterations (>= 1).
    d0 : float
        Distance of the shadow orbit, in the map's coordinates (Euclidean norm).
    period_x, period_y : float, optional
        Periods of a coordinate on which the map is periodic (a torus or cylinder).  With
        ``period_x``, ``x`` of the reference orbit is reduced modulo ``period_x`` after each
        step (long runs keep full precision).  Differences between shadow and reference are
        taken as the nearest periodic image in each periodic coordinate, so that a map that
        reduces its own output modulo the period gives the right tangent.
    seed : int
        Seed of the random initial tangent directions.
    stop_above : float, optional
        Stop iterating an orbit as soon as its <Y> exceeds this value (it is chaotic for any
        threshold below it); its indicators are then those at that iteration.

    Returns
    -------
    dict
        ``megno`` (<Y>), ``lyapunov`` (lambda, per iteration), ``iterations`` (per orbit:
        ``n_iter``, or fewer with ``stop_above``), ``x``, ``y`` (final reference states),
        ``ok`` (False where ``step`` reported a failure or a non-finite state; the
        indicators there are NaN).
    """
    n_iter = check_count("n_iter", n_iter, minimum=1)
    d0 = check_real("d0", d0, lo=0.0, lo_open=True)
    if stop_above is not None:
        stop_above = check_real("stop_above", stop_above, lo=2.0, lo_open=True)
    x = np.array(x0, dtype=float).ravel()
    y = np.array(y0, dtype=float).ravel()
    if x.shape != y.shape:
        raise ParameterError(f"x0 has {x.size} states and y0 {y.size}; accepted: equal sizes")
    n = x.size
    rng = np.random.default_rng(seed)
    phi = rng.uniform(0.0, 2.0 * math.pi, n)
    ux, uy = np.cos(phi), np.sin(phi)
    ok = np.isfinite(x) & np.isfinite(y)
    s_lin = np.zeros(n)  # sum delta_k
    s_w = np.zeros(n)  # sum k delta_k
    s_y = np.zeros(n)  # sum Y_j
    iters = np.zeros(n, dtype=np.int64)
    act = np.flatnonzero(ok)  # orbits still iterated
    for k in range(1, n_iter + 1):
        if act.size == 0:
            break
        m = act.size
        xs, ys = x[act], y[act]
        out = step(np.concatenate([xs, xs + d0 * ux[act]]), np.concatenate([ys, ys + d0 * uy[act]]))
        xa, ya = np.asarray(out[0], float), np.asarray(out[1], float)
        good = np.ones(m, dtype=bool)
        if len(out) > 2:
            st = np.asarray(out[2])
            good &= (st[:m] == 0) & (st[m:] == 0)
        vx = _image(xa[m:] - xa[:m], period_x) / d0
        vy = _image(ya[m:] - ya[:m], period_y) / d0
        g = np.hypot(vx, vy)
        good &= np.isfinite(g) & (g > 0.0) & np.isfinite(xa[:m]) & np.isfinite(ya[:m])
        g = np.where(good, g, 1.0)
        delta = np.log(g)
        s_lin[act] += delta
        s_w[act] += k * delta
        s_y[act] += 2.0 * s_w[act] / k
        iters[act] = k
        ux[act], uy[act] = np.where(good, vx / g, 1.0), np.where(good, vy / g, 0.0)
        xn = xa[:m]
        if period_x is not None:
            xn = xn - period_x * np.floor(xn / period_x)
        x[act] = np.where(good, xn, xs)
        y[act] = np.where(good, ya[:m], ys)
        ok[act] &= good
        keep = good
        if stop_above is not None:
            keep = keep & (s_y[act] / k <= stop_above)
        act = act[keep]
    it = np.maximum(iters, 1)
    mean_y = s_y / it
    lyap = s_lin / it
    mean_y[~ok] = np.nan
    lyap[~ok] = np.nan
    return {"megno": mean_y, "lyapunov": lyap, "x": x, "y": y, "ok": ok, "iterations": iters}


def _image(d, period):
    """Nearest periodic image of the difference ``d`` (no change without a period)."""
    if period is None:
        return d
    return d - period * np.round(d / period)


def classify(megno_values, threshold: float = DEFAULT_THRESHOLD) -> np.ndarray:
    """Chaotic (True) where <Y> exceeds ``threshold``; NaN (failed) cells are not chaotic."""
    threshold = check_real("threshold", threshold, lo=2.0, lo_open=True)
    m = np.asarray(megno_values, dtype=float)
    return np.where(np.isfinite(m), m > threshold, False)


def sea_fraction(megno_values, threshold: float = DEFAULT_THRESHOLD, axis: int = -1):
    """Fraction of chaotic cells along ``axis`` (the theta line), ignoring failed cells."""
    m = np.asarray(megno_values, dtype=float)
    valid = np.isfinite(m).sum(axis=axis)
    chaotic = classify(m, threshold).sum(axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(valid > 0, chaotic / np.maximum(valid, 1), np.nan)


# ----------------------------------------------------------------------------- spin map
class EngineMap(MapBase):
    """The exact aphelion map of (e, sigma) on the compiled engine, as `chaos_map(e, sigma,
    ...)` has always run it: a `SpinMap` (angle period pi) with the capabilities
    ``call_status`` (the engine's own per-node status, `spinmodel.fast.map_nodes` with
    ``raise_on_fail=False``) and ``map_attrs`` (e, sigma, tol, the chaos map's attributes).
    `spinmodel.exact.ExactMap` on the engine is the same map, bit for bit, with the same
    ``call_status`` (its attributes name the map by integrator instead of tol)."""

    angle_period = math.pi

    def __init__(self, e: float, sigma: float, tol: float = 1e-10) -> None:
        self.e, self.sigma, self.tol = e, sigma, tol
        self.name = f"aphelion map (fast tol={tol:g})"

    def call_status(self, X):
        X = np.asarray(X, dtype=float)
        th1, w1, st = fast.map_nodes(
            X[:, 0].copy(), X[:, 1].copy(), self.e, self.sigma, self.tol, raise_on_fail=False
        )
        return np.column_stack([th1, w1]), st

    def __call__(self, X):
        X = np.asarray(X, dtype=float)
        flat = X.reshape(-1, 2)
        th1, w1, _ = fast.map_nodes(
            flat[:, 0].copy(), flat[:, 1].copy(), self.e, self.sigma, self.tol
        )
        return np.column_stack([th1, w1]).reshape(X.shape)

    def map_attrs(self) -> dict:
        return {"e": self.e, "sigma": self.sigma, "tol": self.tol}


def _map_form(args, kwargs) -> bool:
    """The first argument (positional, or the keyword ``m``) is a SpinMap: the map form."""
    return isinstance(args[0] if args else kwargs.get("m"), SpinMap)


def _check_map(m):
    if not isinstance(m, SpinMap):
        raise ParameterError(
            f"map={m!r} does not implement SpinMap (spinmodel.spinmap); accepted: an "
            "exact.ExactMap, a surrogate's spin_map(), a portrait.periodic.ReversibleMap"
        )
    return m


def _spin_rows(
    m,
    theta: np.ndarray,
    omega: np.ndarray,
    orbits: int,
    d0: float,
    seed: int,
    stop_above: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """MEGNO and FTLE of the map ``m`` on the grid theta x omega (one executor chunk)."""

    def step(th, w):
        X1, st = call_status(m, np.column_stack([th, w]))
        return X1[:, 0], X1[:, 1], st

    tt, ww = np.meshgrid(theta, omega)
    res = megno(
        step,
        tt.ravel(),
        ww.ravel(),
        orbits,
        d0=d0,
        period_x=float(m.angle_period),
        seed=seed,
        stop_above=stop_above,
    )
    shape = (omega.size, theta.size)
    return (
        res["megno"].reshape(shape),
        res["lyapunov"].reshape(shape),
        res["iterations"].reshape(shape),
    )


def _cells(m, n_theta: int) -> np.ndarray:
    """The cell centres (j + 1/2) L / n_theta of [0, L), L the map's angle period."""
    return (np.arange(n_theta) + 0.5) * float(m.angle_period) / n_theta


def line_fractions(*args, **kwargs) -> np.ndarray:
    """Chaotic fraction of arbitrary spin lines (the cells of `chaos_map`).

    Two forms:

    * ``line_fractions(m, omega, n_theta, orbits, **kw)``: any `SpinMap` ``m``
      (`line_fractions_of`);
    * ``line_fractions(e, sigma, omega, n_theta, orbits, *, tol=1e-10, **kw)``: the exact
      map of (e, sigma) on the compiled engine (`EngineMap`).

    Parameters (both forms)
    -----------------------
    omega : array_like
        Aphelion spins of the lines, units of n (any order, any spacing).
    n_theta, orbits, tol, threshold, d0, seed, stop_above
        As in `chaos_map` (cells at theta = (j + 1/2) L / n_theta).

    Returns
    -------
    numpy.ndarray
        The fraction of each line's cells with <Y> above ``threshold`` (NaN where every
        cell failed).
    """
    if _map_form(args, kwargs):
        return line_fractions_of(*args, **kwargs)
    return _line_fractions_engine(*args, **kwargs)


def _line_fractions_engine(e, sigma, omega, n_theta, orbits, *, tol: float = 1e-10, **kw):
    return line_fractions_of(EngineMap(e, sigma, tol), omega, n_theta, orbits, **kw)


def line_fractions_of(
    m,
    omega,
    n_theta: int,
    orbits: int,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    d0: float = DEFAULT_D0,
    seed: int = 0,
    stop_above: float | None = DEFAULT_STOP,
) -> np.ndarray:
    """`line_fractions` of a `SpinMap` ``m``."""
    m = _check_map(m)
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    n_theta = check_count("n_theta", n_theta, minimum=1)
    orbits = check_count("orbits", orbits, minimum=1)
    mg, _, _ = _spin_rows(m, _cells(m, n_theta), omega, orbits, d0, seed, stop_above)
    return sea_fraction(mg, threshold)


def chaos_map(*args, **kwargs) -> xr.Dataset:
    """MEGNO chaos map of a `SpinMap`, or of the exact map of (e, sigma), on a grid.

    Two forms:

    * ``chaos_map(m, omega_min, omega_max, n_omega, n_theta, orbits, **kw)``: any
      `spinmodel.spinmap.SpinMap` ``m`` (`chaos_map_of`, whose parameters these are);
    * ``chaos_map(e, sigma, omega_min, omega_max, n_omega, n_theta, orbits, *, tol=1e-10,
      **kw)``: the exact aphelion map of eccentricity e in (0, 1) and triaxiality
      sigma = (B - A)/C in (0, 1) on the compiled engine (`EngineMap`; ``tol`` its
      tolerance, `spinmodel.fast.map_nodes`), the form of the portrait and of the CLI.

    The first argument (or the keyword ``m``) decides: a `SpinMap` is the map, anything
    else is e (keywords as named above work in both forms). Both give the
    same dataset for the same map (`ExactMap(SpinModel(e, sigma), "engine", tol=tol)` and
    the second form: the same bits); its attributes name the map (`spinmodel.spinmap.
    map_attrs`: e, sigma and tol in the second form).
    """
    if _map_form(args, kwargs):
        return chaos_map_of(*args, **kwargs)
    return _chaos_map_engine(*args, **kwargs)


def _chaos_map_engine(
    e, sigma, omega_min, omega_max, n_omega, n_theta, orbits, *, tol: float = 1e-10, **kw
) -> xr.Dataset:
    e = check_real("e", e, lo=0.0, hi=1.0, lo_open=True, hi_open=True)
    sigma = check_real("sigma", sigma, lo=0.0, hi=1.0, lo_open=True, hi_open=True)
    m = EngineMap(e, sigma, tol)
    return chaos_map_of(m, omega_min, omega_max, n_omega, n_theta, orbits, **kw)


def chaos_map_of(
    m,
    omega_min: float,
    omega_max: float,
    n_omega: int,
    n_theta: int,
    orbits: int,
    *,
    executor=None,
    progress: Callable[[int], None] | None = None,
    threshold: float = DEFAULT_THRESHOLD,
    d0: float = DEFAULT_D0,
    rows_per_chunk: int | None = None,
    seed: int = 0,
    stop_above: float | None = DEFAULT_STOP,
) -> xr.Dataset:
    """MEGNO chaos map of the `SpinMap` ``m`` on a (theta, omega) grid.

    Parameters
    ----------
    m : SpinMap
        The map (`spinmodel.exact.ExactMap`, a surrogate's ``spin_map()``, a
        `portrait.periodic.ReversibleMap`, `EngineMap`); with a process executor it is
        sent to the workers, so it must pickle.
    omega_min, omega_max : float
        Spin (action) range of the grid lines, units of n for the spin maps (inclusive;
        ``omega_max > omega_min``).
    n_omega, n_theta : int
        Grid lines in omega (>= 2) and cells per line in theta; theta takes the cell centres
        ``(j + 1/2) L / n_theta`` of [0, L), L = ``m.angle_period`` (pi for the spin map).
    orbits : int
        Applications of the map per cell (MEGNO horizon N).
    executor : spinmodel.executor.Executor, optional
        Default serial; rows of the grid are spread over it.
    progress : callable, optional
        Called with the number of omega lines finished, as chunks finish.
    threshold : float
        <Y> above which a cell is chaotic.
    d0 : float
        Shadow-orbit distance (rad, n).
    rows_per_chunk : int, optional
        Omega lines per chunk (default: about four chunks per worker).
    seed : int
        Seed of the initial tangent directions (chunk k uses ``seed + k``).
    stop_above : float or None
        A cell is no longer iterated once its <Y> exceeds this (must exceed ``threshold``;
        None: every cell runs ``orbits`` orbits).

    Returns
    -------
    xarray.Dataset
        ``megno``, ``lyapunov`` and ``iterations`` on (omega, theta), ``chaotic`` (int8
        flag), ``sea_fraction`` on omega, with units, long names and provenance (the map's
        `spinmodel.spinmap.map_attrs`).
    """
    m = _check_map(m)
    omega_min = check_real("omega_min", omega_min)
    omega_max = check_real("omega_max", omega_max)
    if omega_max <= omega_min:
        raise ParameterError(f"omega_max={omega_max!r} is not above omega_min={omega_min!r}")
    n_omega = check_count("n_omega", n_omega, minimum=2)
    n_theta = check_count("n_theta", n_theta, minimum=1)
    orbits = check_count("orbits", orbits, minimum=1)
    threshold = check_real("threshold", threshold, lo=2.0, lo_open=True)
    if stop_above is not None and not stop_above > threshold:
        raise ParameterError(f"stop_above={stop_above!r} is not above threshold={threshold!r}")
    executor = executor or SerialExecutor()
    omega = np.linspace(omega_min, omega_max, n_omega)
    theta = _cells(m, n_theta)
    per = rows_per_chunk or max(1, math.ceil(n_omega / (4 * max(1, executor.workers))))
    keys = list(range(math.ceil(n_omega / per)))
    rows = {k: np.arange(k * per, min((k + 1) * per, n_omega)) for k in keys}
    chunks = [
        Chunk(
            key=k,
            func=_spin_rows,
            args=(m, theta, omega[rows[k]], orbits, d0, seed + k, stop_above),
            label=f"omega {omega[rows[k][0]]:g}..{omega[rows[k][-1]]:g} n",
        )
        for k in keys
    ]
    mg = np.full((n_omega, n_theta), np.nan)
    ly = np.full((n_omega, n_theta), np.nan)
    it = np.zeros((n_omega, n_theta), np.int64)

    def on_result(k, res):
        mg[rows[k]], ly[rows[k]], it[rows[k]] = res
        if progress is not None:
            progress(len(rows[k]))

    executor.run(chunks, on_result)
    settings = {"orbits": orbits, "threshold": threshold, "d0": d0, "seed": seed}
    return _assemble(map_attrs(m), theta, omega, mg, ly, it, settings, stop_above)


def _assemble(attrs, theta, omega, mg, ly, it, settings, stop_above) -> xr.Dataset:
    orbits, threshold = settings["orbits"], settings["threshold"]
    chaotic = classify(mg, threshold)
    spin = "e" in attrs  # a spin map: (theta, omega) in rad and n
    ds = xr.Dataset(
        {
            "megno": (
                ("omega", "theta"),
                mg,
                {
                    "units": "1",
                    "long_name": f"mean MEGNO <Y> after {orbits} orbits "
                    "(2: quasi-periodic, 0: stable periodic, ~lambda N/2: chaotic; "
                    "NaN: integration failure)",
                },
            ),
            "lyapunov": (
                ("omega", "theta"),
                ly,
                {
                    "units": "1",
                    "spinmodel_units": "1/orbit",
                    "long_name": f"finite-time Lyapunov exponent over {orbits} orbits",
                },
            ),
            "iterations": (
                ("omega", "theta"),
                it,
                {
                    "units": "1",
                    "long_name": "orbits iterated (fewer than orbits: stopped "
                    "once <Y> exceeded stop_above)",
                },
            ),
            "chaotic": (
                ("omega", "theta"),
                chaotic.astype(np.int8),
                {
                    "long_name": f"chaotic cell (<Y> > {threshold:g})",
                    "flag_values": np.array([0, 1], np.int8),
                    "flag_meanings": "regular chaotic",
                },
            ),
            "sea_fraction": (
                "omega",
                sea_fraction(mg, threshold),
                {"units": "1", "long_name": "fraction of the theta line's cells that are chaotic"},
            ),
        },
        coords={
            "omega": ("omega", omega, _LINE_ATTRS[spin]),
            "theta": ("theta", theta, _CELL_ATTRS[spin]),
        },
    )
    first = {k: attrs.pop(k, None) for k in ("e", "sigma")}
    ds.attrs = provenance(
        kind="chaos_map",
        **first,
        orbits=orbits,
        tol=attrs.pop("tol", None),
        indicator="MEGNO (two-trajectory, renormalised every orbit)",
        megno_threshold=threshold,
        shadow_distance=settings["d0"],
        seed=settings["seed"],
        megno_stop_above=stop_above,
        **attrs,
    )
    return ds


#: The coordinates' attributes: a spin map's (rad, n), any other map's (its own units).
_LINE_ATTRS = {
    True: {"units": "1", "spinmodel_units": "n", "long_name": "aphelion spin of the line"},
    False: {"units": "1", "long_name": "action of the line (the map's second coordinate)"},
}
_CELL_ATTRS = {
    True: {"units": "rad", "long_name": "aphelion angle (cell centre, mod pi)"},
    False: {"units": "1", "long_name": "angle (cell centre, mod the map's angle period)"},
}
