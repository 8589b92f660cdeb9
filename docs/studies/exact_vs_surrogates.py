"""The same starts through the exact engine and through every surrogate.

    python docs/studies/exact_vs_surrogates.py [--chains 16 --orbits 1e5 --n-stuck 1e4]

Defaults: 16 chains x 1e5 orbits, starts uniform in 20..970 n (seed 0), detector band 2 n
with N_stuck = 1e4 (short enough for the exact budget; the authors' 2e5 needs longer runs).
Prints, per method: pooled median, max, fraction of orbits below 20 n and retrograde,
quartiles of the final spin, chains captured, and the wall time (each recorded under the
method's name with "_" for spaces); writes the walks OUT/exact_vs_<method>.nc.
"""

from __future__ import annotations

import time
from pathlib import Path

import _study
import numpy as np

NAME = "exact_vs_surrogates"


def run(
    *, out: Path, chains: int = 16, orbits: int = 100_000, n_stuck: int = 10_000, workers: int = 2
) -> dict:
    """The same starts through every map; walks written to ``out``."""
    from spinmodel.bundled import bundled_path
    from spinmodel.executor import ProcessExecutor
    from spinmodel.surrogate import Surrogate
    from spinmodel.walk import CaptureDetector, WalkSpec, run_ensemble

    table = {}
    det = CaptureDetector(width=2.0, delta=CaptureDetector.delta, n_stuck=n_stuck)
    runs = [("exact", None, None)]
    for res, interp in (
        ("paper", "linear"),
        ("paper", "bicubic"),
        ("fine", "linear"),
        ("fine", "bicubic"),
    ):
        runs.append(
            (f"fast {res} {interp}", bundled_path("2006 HY51", 0.2, "random-theta", res), interp)
        )
    for interp in ("bicubic", "linear"):
        runs.append((f"theta-star {interp}", bundled_path("2006 HY51", 0.2, "theta-star"), interp))
    print(f"{chains} chains x {orbits:.3g} orbits, seed 0, N_stuck={n_stuck}")
    print(
        f"{'method':<22} {'median':>7} {'max':>7} {'<20n':>6} {'<0n':>6} "
        f"{'final q25/q50/q75':>22} {'capt':>4} {'s':>7}"
    )
    with ProcessExecutor(workers) as ex:
        for name, path, interp in runs:
            method = name.split()[0]
            sur = Surrogate(path, method=interp, outside="nan") if path else None
            spec = WalkSpec(
                method=method,
                e=0.9684,
                sigma=0.2,
                chains=chains,
                orbits=orbits,
                seed=0,
                record_every=max(1, orbits // 1000),
                detector=det,
                interpolation=interp or "bicubic",
                body="2006 HY51",
            )
            t = time.perf_counter()
            ds = run_ensemble(spec, sur, ex, chunk_chains=1)
            dt = time.perf_counter() - t
            h = ds.omega_hist.values
            b20 = h[ds.omega_bin.values < 20].sum() / h.sum()
            b0 = h[ds.omega_bin.values < 0].sum() / h.sum()
            q = np.percentile(ds.omega_final.values, [25, 50, 75])
            print(
                f"{name:<22} {float(ds.stat_median_omega):7.1f} {float(ds.stat_max_omega):7.1f} "
                f"{b20:6.3f} {b0:6.3f} {q[0]:7.1f}/{q[1]:6.1f}/{q[2]:6.1f} "
                f"{int(ds.captured.sum()):>4} {dt:7.1f}",
                flush=True,
            )
            _study.write_netcdf(ds, out / f"exact_vs_{name.replace(' ', '_')}.nc")
            # keys without spaces (a tag names a dotted path): "fast_paper_linear"
            table[name.replace(" ", "_")] = {
                "median": float(ds.stat_median_omega),
                "max": float(ds.stat_max_omega),
                "below_20": float(b20),
                "retrograde": float(b0),
                "final_q": [float(x) for x in q],
                "captured": int(ds.captured.sum()),
                "seconds": dt,
            }
    return table


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="2 chains x 2000 orbits, N_stuck 500")
    p.add_argument("--chains", type=_study.positive(), default=16)
    p.add_argument("--orbits", type=_study.positive(), default=100_000)
    p.add_argument("--n-stuck", type=_study.positive(), default=10_000)
    p.add_argument("--workers", type=_study.positive(), default=2)
    a = _study.parse(p, argv)
    c, o, n = (2, 2000, 500) if a.quick else (a.chains, a.orbits, a.n_stuck)
    with _study.Record(NAME, a) as rec:
        for k, v in run(out=a.out, chains=c, orbits=o, n_stuck=n, workers=a.workers).items():
            rec.value(k, v)


if __name__ == "__main__":
    main()
