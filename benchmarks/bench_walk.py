"""Walk-engine throughput on this machine (issue: Monte-Carlo engine).

    python benchmarks/bench_walk.py [--quick]

Times, in one run: (1) the paper's fast ensemble, 100 chains x 5e6 orbits on the bundled
paper-resolution random-theta store, on all cores; (2) theta-star walks in orbits per second
per core (one process, capture detector off so that no chain stops early); (3) a
side-by-side baseline: the same theta-star iteration in numpy-vectorised Python over chains
(scipy's RectBivariateSpline is too slow per orbit to be a fair baseline at this scale);
(4) the symplectic surrogate's walk against the theta-star walk, side by side in the same
process and interleaved, from the same starts (one inside the 966.5 n island, one in the
chaotic sea; 2e7 orbits each, so that the ~0.25 s of ensemble bookkeeping per run is a few
per cent), and an ensemble of sea chains run until they leave the symplectic band (the
theta-star store cut to the same band), on a symplectic store given with --symplectic or
fitted here to 900-1100 n.
Medians of repeated timings are quoted (the machine is noisy).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

import numpy as np

from spinmodel.bundled import bundled_path
from spinmodel.executor import ProcessExecutor, SerialExecutor
from spinmodel.surrogate import Surrogate
from spinmodel.walk import CaptureDetector, WalkSpec, run_ensemble


def timed(fn, repeats):
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return statistics.median(out), out


def numpy_theta_star(sur, chains, orbits, seed=0):
    rng = np.random.default_rng(seed)
    w = rng.uniform(20, 970, chains)
    th = rng.uniform(0, math.pi, chains)
    for _ in range(orbits):
        ts = np.mod(th + math.pi * w, math.pi)
        d = sur.d_omega(ts, w)
        dp = sur.d_phi(ts, w)
        w1 = w + d
        th = np.mod(th + math.pi * (w + w1) + dp, 2 * math.pi)
        w = w1
    return w


def symplectic_vs_theta_star(ts, sym_path, orbits, repeats):
    """Median walk rates (orbits/s, one core) of theta-star and symplectic from two starts."""
    from spinmodel.symplectic import SymplecticSurrogate, open_symplectic

    sy = SymplecticSurrogate(open_symplectic(sym_path))
    off = CaptureDetector(n_stuck=10**12)
    rows = []
    for label, start in (
        ("island 966.5 n", (1.5 * math.pi, 966.4998)),
        ("sea 1000 n", (0.3, 1000.0)),
    ):
        rates = {"theta-star": [], "symplectic": []}
        for m, s in (("theta-star", ts), ("symplectic", sy)):  # compile and warm up
            run_ensemble(
                WalkSpec(method=m, e=ts.e, sigma=0.2, chains=1, orbits=10, starts=(start,)), s
            )
        for _ in range(repeats):
            for m, s in (("theta-star", ts), ("symplectic", sy)):
                spec = WalkSpec(
                    method=m,
                    e=ts.e,
                    sigma=0.2,
                    chains=1,
                    orbits=orbits,
                    detector=off,
                    record_every=orbits,
                    starts=(start,),
                )
                t = time.perf_counter()
                ds = run_ensemble(spec, s, SerialExecutor())
                rates[m].append(int(ds.orbits_run.sum()) / (time.perf_counter() - t))
        a = statistics.median(rates["theta-star"])
        b = statistics.median(rates["symplectic"])
        rows.append((label, a, b))
        print(
            f"walk from {label}: theta-star {a:.3g} orbits/s, symplectic {b:.3g} orbits/s; "
            f"symplectic is {a / b:.2f}x slower (medians of {repeats}, interleaved)"
        )
    # an ensemble in the symplectic band: 1024 chains from the sea (600..970 n), each until
    # it leaves the band, on the symplectic surrogate and on the theta-star store cut to it
    from spinmodel.surrogate import open_store

    store = open_store(bundled_path("2006 HY51", 0.2, "theta-star"))
    band = store.isel(
        omega=(store.omega.values >= sy.omega_min) & (store.omega.values <= sy.omega_max)
    )
    cut = Surrogate(band, outside="nan")
    rates = {"theta-star": [], "symplectic": []}
    for _ in range(repeats):
        for m, s in (("theta-star", cut), ("symplectic", sy)):
            spec = WalkSpec(
                method=m,
                e=ts.e,
                sigma=0.2,
                chains=256 if orbits < 5e6 else 1024,
                orbits=20_000_000,
                seed=11,
                record_every=20_000_000,
                omega0_min=max(600.0, sy.omega_min),
                omega0_max=970.0,
                hist_min=0.0,
                hist_max=1700.0,
                hist_bin=5.0,
            )
            t = time.perf_counter()
            ds = run_ensemble(spec, s, SerialExecutor())
            rates[m].append(float(ds.orbits_run.sum()) / (time.perf_counter() - t))
    a = statistics.median(rates["theta-star"])
    b = statistics.median(rates["symplectic"])
    rows.append(("band ensemble", a, b))
    print(
        f"ensemble of {spec.chains} sea chains in the band {sy.omega_min:.0f}..{sy.omega_max:.0f} "
        f"n, one core: theta-star {a:.3g} orbits/s, symplectic {b:.3g} orbits/s; symplectic "
        f"is {a / b:.2f}x slower (medians of {repeats})"
    )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument(
        "--symplectic",
        default=None,
        help="symplectic store (default: fit one to 900-1100 n here, ~15 s)",
    )
    ap.add_argument("--only-symplectic", action="store_true")
    args = ap.parse_args()
    reps = 1 if args.quick else 3
    rt = Surrogate(bundled_path("2006 HY51", 0.2, "random-theta", "paper"), outside="nan")
    ts = Surrogate(bundled_path("2006 HY51", 0.2, "theta-star"), outside="nan")
    off = CaptureDetector(n_stuck=10**12)

    sym_path = args.symplectic
    if sym_path is None:
        import tempfile

        from spinmodel.surrogate import open_store
        from spinmodel.symplectic import fit_generating_function, write_symplectic

        sym_path = Path(tempfile.mkdtemp()) / "sym_900_1100.nc"
        store = open_store(bundled_path("2006 HY51", 0.2, "theta-star"))
        write_symplectic(fit_generating_function(store, 900, 1100), sym_path)
    symplectic_vs_theta_star(
        ts, sym_path, 5_000_000 if args.quick else 20_000_000, 3 if args.quick else 5
    )
    if args.only_symplectic:
        return

    chains, orbits = (20, 1_000_000) if args.quick else (100, 5_000_000)
    spec = WalkSpec(
        method="fast", e=rt.e, sigma=0.2, chains=chains, orbits=orbits, record_every=orbits // 100
    )
    with ProcessExecutor(2) as ex:
        run_ensemble(WalkSpec(method="fast", e=rt.e, sigma=0.2, chains=2, orbits=10), rt, ex)
        med, all_ = timed(lambda: run_ensemble(spec, rt, ex), reps)
    total = chains * orbits
    print(
        f"fast ensemble {chains} x {orbits:.0e} orbits on 2 workers: median {med:.2f} s "
        f"({total / med:.3g} orbits/s); runs {[round(x, 2) for x in all_]}"
    )

    n = 2_000_000 if args.quick else 20_000_000
    spec = WalkSpec(
        method="theta-star",
        e=ts.e,
        sigma=0.2,
        chains=1,
        orbits=n,
        detector=off,
        record_every=n,
        omega0_min=300,
        omega0_max=300,
    )
    run_ensemble(WalkSpec(method="theta-star", e=ts.e, sigma=0.2, chains=1, orbits=10), ts)
    med_ts, all_ts = timed(lambda: run_ensemble(spec, ts, SerialExecutor()), reps)
    ds = run_ensemble(spec, ts, SerialExecutor())
    done = int(ds.orbits_run.sum())
    rate = done / med_ts
    print(
        f"theta-star walk, one core: {done:.3g} orbits in median {med_ts:.2f} s -> "
        f"{rate:.3g} orbits/s/core (stop: {int(ds.stop_reason[0])})"
    )

    m = 20_000 if args.quick else 100_000
    med_np, _ = timed(lambda: numpy_theta_star(ts, 512, m // 512 + 1), 1)
    np_rate = 512 * (m // 512 + 1) / med_np
    print(
        f"baseline numpy-vectorised theta-star over 512 chains: {np_rate:.3g} orbits/s; "
        f"ratio {rate / np_rate:.1f}x"
    )
    print(
        f"paper's high-fidelity ensemble without capture (512 x 2.5e8 orbits) at 2 cores: "
        f"{512 * 2.5e8 / (2 * rate) / 60:.1f} min (upper bound; capture stops runs early)"
    )


if __name__ == "__main__":
    main()
