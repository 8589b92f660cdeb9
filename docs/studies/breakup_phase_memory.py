"""Short-time spreading of the spin: exact map, theta-star surrogate, random phases.

Run: python docs/studies/breakup_phase_memory.py CASE [STARTS [ORBITS [OUT_DIR]]]
(defaults 400 starts, 16 orbits, OUT_DIR /work/runs/breakup; needs the store
OUT_DIR/ts_CASE.nc of docs/studies/breakup_surrogate_times.py).

From STARTS points at each spin omega_0 (aphelion angles uniform in [0, pi), the same
points for every method) it iterates ORBITS orbits with the exact map (`fast.map_nodes`),
with the theta-star store (`spinmodel.walk.run_ensemble`, explicit starts) and with the
random-phase chain (theta* drawn afresh each orbit from the same store), and prints
V(N) = <(omega_N - omega_0)^2> / N for N = 1, 2, 4, 8, 16 with its standard error. Random
phases give V(N) = the mean-square kick <d^2> for every N (up to the drift); phase
correlations make V(N) depart from it (for the standard map by the factor
1 - 2 J_2(K) + ..., Rechester and White 1980), and a surrogate that keeps them must follow
the exact V(N). Writes OUT_DIR/phase_memory_CASE.json.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

SPINS = {
    "e0.95_s0.2_up": (25.0, 75.0, 150.0, 225.0),
    "e0.9_s0.4_up": (10.0, 20.0, 35.0),
    "e0.9_s0.2_up": (10.0, 20.0, 35.0),
}
LAGS = (1, 2, 4, 8, 16)


def exact_paths(e, sigma, theta, omega, n):
    from spinmodel import fast

    out = np.empty((n + 1, omega.size))
    out[0] = omega
    th, w = theta.copy(), omega.copy()
    for k in range(1, n + 1):
        th, w, _ = fast.map_nodes(th, w, e, sigma, tol=1e-10)
        out[k] = w
    return out


def surrogate_paths(store, e, sigma, theta, omega, n):
    from spinmodel.surrogate import Surrogate
    from spinmodel.walk import CaptureDetector, WalkSpec, run_ensemble

    spec = WalkSpec(
        method="theta-star",
        e=e,
        sigma=sigma,
        chains=omega.size,
        orbits=n,
        record_every=1,
        threshold=1e9,
        detector=CaptureDetector(n_stuck=n + 1),
        starts=tuple(zip(theta.tolist(), omega.tolist(), strict=True)),
    )
    ds = run_ensemble(spec, Surrogate(store))
    return ds.omega.values.T  # (record, chain)


def random_phase_paths(store, omega, n, seed=5):
    from spinmodel.surrogate import Surrogate

    sur = Surrogate(store)
    rng = np.random.default_rng(seed)
    out = np.empty((n + 1, omega.size))
    out[0] = w = omega.copy()
    for k in range(1, n + 1):
        w = w + sur.d_omega(rng.uniform(0.0, math.pi, w.size), w)
        out[k] = w
    return out


def spread(paths):
    rows = []
    for lag in LAGS:
        d2 = (paths[lag] - paths[0]) ** 2 / lag
        rows.append([float(d2.mean()), float(d2.std(ddof=1) / math.sqrt(d2.size))])
    return rows


def main() -> None:
    case = sys.argv[1]
    starts = int(sys.argv[2]) if len(sys.argv) > 2 else 400
    orbits = int(sys.argv[3]) if len(sys.argv) > 3 else 16
    out = Path(sys.argv[4] if len(sys.argv) > 4 else "/work/runs/breakup")
    first = json.loads((out / f"fission_{case}.json").read_text())
    e, sigma = first["e"], first["sigma"]
    store = out / f"ts_{case}.nc"
    theta = np.random.default_rng(3).uniform(0.0, math.pi, starts)
    res = {"e": e, "sigma": sigma, "starts": starts, "lags": list(LAGS), "rows": {}}
    for w0 in SPINS[case]:
        omega = np.full(starts, w0)
        r = {
            "exact": spread(exact_paths(e, sigma, theta, omega, orbits)),
            "theta_star": spread(surrogate_paths(store, e, sigma, theta, omega, orbits)),
            "random_phase": spread(random_phase_paths(store, omega, orbits)),
        }
        res["rows"][str(w0)] = r
        print(f"omega0 = {w0:g} n: V(N) = <(omega_N - omega_0)^2>/N, n^2 (+- 1 s.e.)")
        for name, rows in r.items():
            print(
                f"  {name:13s} "
                + "  ".join(
                    f"N={n}: {m:.4g}+-{s:.2g}" for n, (m, s) in zip(LAGS, rows, strict=True)
                )
            )
    (out / f"phase_memory_{case}.json").write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
