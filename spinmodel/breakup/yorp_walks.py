"""The exact walks with YORP: the torque's share of an orbit split around pericentre
(`split_increment`, `split_map`, `split_error`), the chunks of walks on the split map or
the engine with YORP built in, and `yorp_walk_times`.

Split from `spinmodel.breakup.yorp_fission` (issue 27), which re-exports every name here.
"""

from __future__ import annotations

import math

import numpy as np

from .. import fast, yorp
from ..errors import ParameterError, check_count
from ..walks.torque import orbit_increment
from .fission import WalkTimes
from .start import Start


# ---------------------------------------------------------------- walks
def split_increment(y: float, e: float) -> tuple[float, float, float, float]:
    """The torque's share of one orbit, split around the pericentre passage (sigma = 0 exact).

    Returns (pre_theta, pre_omega, post_theta, post_omega): added at aphelion before the
    zero-torque orbit and after it, so that the state the gravity kick sees at pericentre is
    the one the torque has made by then. With s the time from pericentre (1/n),
    J = int_0^pi (a/r)^2 ds = pi / sqrt(1 - e^2), I1 = int_0^pi s (a/r)^2 ds:

        pre  = (Y I1 - pi Y J, Y J),     post = (Y (pi J - I1), Y J),

    whose sum with the free rotation of the pre-increment is the whole orbit's
    (pi v, v), v = 2 Y J (`yorp.theta_shift_per_orbit`, `yorp.drift_per_orbit`). The
    closed form is `spinmodel.walks.torque.orbit_increment`, which the surrogate walks with
    the torque add around their steps.
    """
    return orbit_increment(y, e)


def split_map(theta, omega, e: float, sigma: float, y: float, tol: float = 1e-10):
    """One orbit of the split map: pre-increment, the zero-torque exact orbit
    (`spinmodel.fast.map_nodes`), post-increment. Returns (theta', omega', status)."""
    a, b, c, d = split_increment(y, e)
    th = np.asarray(theta, dtype=float) + a
    om = np.asarray(omega, dtype=float) + b
    t1, w1, st = fast.map_nodes(th, om, e, sigma, tol=tol)
    return t1 + c, w1 + d, st


def split_error(e: float, sigma: float, y: float, theta, omega, backend: str = "cvodes"):
    """The one-orbit difference between the exact map with the torque (`yorp.YorpMap`) and
    `split_map`: (d theta, d omega) arrays."""
    th = np.asarray(theta, dtype=float).ravel()
    om = np.asarray(omega, dtype=float).ravel()
    t1, w1 = yorp.YorpMap(e, sigma, y, backend)(th, om)
    t0, w0, _ = split_map(th, om, e, sigma, y, tol=1e-12)
    return t1 - t0, w1 - w0


def _split_chunk(e, sigma, y, omega_fission, thetas, starts, n_max, tol):
    th = np.array(thetas, dtype=float)
    om = np.array(starts, dtype=float)
    times = np.full(th.size, math.inf)
    alive = np.flatnonzero(np.abs(om) < omega_fission)
    times[np.abs(om) >= omega_fission] = 0.0
    for k in range(1, n_max + 1):
        if alive.size == 0:
            break
        t1, w1, st = split_map(th[alive], om[alive], e, sigma, y, tol=tol)
        if np.any(st != fast.STATUS_OK):
            bad = int(np.flatnonzero(st != fast.STATUS_OK)[0])
            raise ParameterError(
                f"the exact map failed at omega={om[alive][bad]:.6g} n: "
                f"{fast.STATUS_MESSAGES.get(int(st[bad]), st[bad])}"
            )
        th[alive] = np.mod(t1, 2.0 * math.pi)
        om[alive] = w1
        hit = np.abs(om[alive]) >= omega_fission
        times[alive[hit]] = k
        alive = alive[~hit]
    return times


def _fast_has_yorp() -> bool:
    import inspect

    try:
        return "yorp" in inspect.signature(fast.iterate).parameters
    except (TypeError, ValueError):
        return False


def _exact_chunk(e, sigma, y, omega_fission, thetas, starts, n_max, tol, engine="auto"):
    out = np.full(len(thetas), math.inf)
    if engine == "fast" or (engine == "auto" and _fast_has_yorp()):
        import inspect

        # the walks cross slow rotation in the sea: integrate the model as given there (the
        # averaging caveat is the dataset's ``averaging_valid`` and docs/yorp.md's)
        extra = {}
        if "yorp_check" in inspect.signature(fast.iterate).parameters:
            extra["yorp_check"] = False
        for i, (th, w0) in enumerate(zip(thetas, starts, strict=True)):
            _, _, status, info = fast.iterate(
                float(th), float(w0), e, sigma, n_max, tol=tol, record_every=n_max,
                stop_above=omega_fission, full_output=True, yorp=y, **extra,
            )  # fmt: skip
            if status == fast.STATUS_STOP_ABOVE:  # |omega| >= stop_above
                out[i] = info["orbits_done"]
        return out
    m = yorp.YorpMap(e, sigma, y)
    for i, (th, w0) in enumerate(zip(thetas, starts, strict=True)):
        t, w = float(th), float(w0)
        for k in range(1, n_max + 1):
            t1, w1 = m(t, w)
            t, w = float(t1) % (2 * math.pi), float(w1)
            if abs(w) >= omega_fission:
                out[i] = k
                break
    return out


def yorp_walk_times(
    kind: str,
    e: float,
    sigma: float,
    y: float,
    omega_fission: float,
    start: Start,
    *,
    n_chains: int,
    n_max: int,
    seed: int = 0,
    executor=None,
    chunk_size: int = 16,
    tol: float = 1e-10,
    engine: str = "auto",
) -> WalkTimes:
    """First passage of |omega| to ``omega_fission`` along walks with the torque.

    ``kind`` "exact": the exact map with the torque (`walks`); "split": the zero-torque
    exact map plus the per-orbit increment (`split_walks`). Starts as in
    `fission.walk_times` (angles uniform in [0, pi), spins uniform in the start band).
    ``engine`` (exact walks): "fast" (the compiled engine's ``yorp=``), "casadi"
    (`yorp.YorpMap`, ~50 ms per orbit) or "auto" (fast where the engine has the torque).
    """
    from ..executor import Chunk, SerialExecutor

    if kind not in ("exact", "split"):
        raise ParameterError(f"kind={kind!r}; accepted: 'exact', 'split'")
    n_chains = check_count("n_chains", n_chains)
    n_max = check_count("n_max", n_max)
    rng = np.random.default_rng(seed)
    thetas = rng.uniform(0.0, math.pi, n_chains)
    if start.single:
        starts = np.full(n_chains, start.omega_min)
    else:
        starts = rng.uniform(start.omega_min, start.omega_max, n_chains)
    func = _exact_chunk if kind == "exact" else _split_chunk
    chunks = [
        Chunk(
            key=i,
            func=func,
            args=(
                e,
                sigma,
                y,
                omega_fission,
                thetas[i : i + chunk_size],
                starts[i : i + chunk_size],
                n_max,
                tol,
            ),
            label=f"{kind} chains {i}-{min(i + chunk_size, n_chains) - 1}",
        )  # fmt: skip
        for i in range(0, n_chains, chunk_size)
    ]
    got: dict[int, np.ndarray] = {}
    ex = executor if executor is not None else SerialExecutor()
    ex.run(chunks, lambda k, r: got.__setitem__(k, r))
    times = np.concatenate([got[k] for k in sorted(got)])
    return WalkTimes(times, n_max, start.omega_min if start.single else math.nan,
                     float(omega_fission), seed, starts)  # fmt: skip
