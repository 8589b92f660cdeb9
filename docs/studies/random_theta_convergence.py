"""Grid-resolution and interpolation convergence of the paper's fast ensemble.

Runs the paper's fast-method ensemble (100 chains x 5e6 orbits, seed 0) on random-theta
stores of 20, 10, 5 and 2.5 n spacing (11, 21, 41, 81 angle nodes), with linear and
bicubic interpolation, and prints the pooled median and the maximum spin with their 95 %
bootstrap intervals, the fractions of all orbits spent below 20 n and retrograde, and how
many chains left the store.

    python docs/studies/random_theta_convergence.py --stores STORE_DIR --sigma 0.2 \
        [--chains 100 --orbits 5e6]

STORE_DIR (workflow rule random_theta_stores) holds rt_s{SIGMA}_{step}.nc built by
`spinmodel grid --sigma SIGMA --omega-step STEP --theta-points N -o ...` (see
docs/validation.md for the commands).
"""

from __future__ import annotations

import time
from pathlib import Path

import _study

NAME = "random_theta_convergence"
STEPS = ("20", "10", "5", "2.5")


def run(
    *,
    folder: Path,
    sigma: float,
    chains: int = 100,
    orbits: int = 5_000_000,
    steps=STEPS,
    workers: int = 2,
) -> dict:
    """Pooled median and maximum (n) per store spacing and interpolation."""
    from spinmodel.executor import ProcessExecutor
    from spinmodel.surrogate import Surrogate
    from spinmodel.walk import WalkSpec, run_ensemble

    res = {}
    print(f"sigma={sigma}, {chains} chains x {orbits:.3g} orbits, seed 0")
    print(
        f"{'step':>5} {'nodes':>9} {'interp':>8} {'median n':>22} {'max n':>22} "
        f"{'<20n':>6} {'<0n':>6} {'left':>5} {'s':>6}"
    )
    with ProcessExecutor(workers) as ex:
        for step in steps:
            path = folder / f"rt_s{sigma}_{step}.nc"
            for interp in ("linear", "bicubic"):
                sur = Surrogate(path, method=interp, outside="nan")
                spec = WalkSpec(
                    method="fast",
                    e=sur.e,
                    sigma=sigma,
                    chains=chains,
                    orbits=orbits,
                    seed=0,
                    record_every=orbits // 100,
                    interpolation=interp,
                    body="2006 HY51",
                )
                t = time.perf_counter()
                ds = run_ensemble(spec, sur, ex)
                dt = time.perf_counter() - t
                med, mx = ds.stat_median_omega, ds.stat_max_omega
                left = int((ds.stop_reason.values >= 3).sum())
                h = ds.omega_hist.values
                below20 = h[ds.omega_bin.values < 20].sum() / h.sum()
                retro = h[ds.omega_bin.values < 0].sum() / h.sum()
                nodes = f"{sur.ds.sizes['omega']}x{sur.ds.sizes['theta']}"
                print(
                    f"{step:>5} {nodes:>9} {interp:>8} "
                    f"{float(med):7.1f} [{med.ci95_low:6.1f},{med.ci95_high:6.1f}] "
                    f"{float(mx):7.1f} [{mx.ci95_low:6.1f},{mx.ci95_high:6.1f}] "
                    f"{below20:6.3f} {retro:6.3f} {left:>5} {dt:6.1f}",
                    flush=True,
                )
                # a key a tag can name (no "." inside a key): 20_linear, 2p5_bicubic
                res[f"{step}_{interp}".replace(".", "p")] = {
                    "median": float(med),
                    "median_ci": [float(med.ci95_low), float(med.ci95_high)],
                    "max": float(mx),
                    "max_ci": [float(mx.ci95_low), float(mx.ci95_high)],
                    "below_20": float(below20),
                    "retrograde": float(retro),
                    "left": left,
                    "seconds": dt,
                }
    return res


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="the 20 n store only, 4 chains x 2e4 orbits")
    p.add_argument("--stores", type=Path, required=True, help="folder of rt_s{SIGMA}_{step}.nc")
    p.add_argument("--sigma", type=float, required=True)
    p.add_argument("--chains", type=_study.positive(), default=100)
    p.add_argument("--orbits", type=_study.positive(), default=5_000_000)
    p.add_argument("--workers", type=_study.positive(), default=2)
    a = _study.parse(p, argv)
    steps = STEPS[:1] if a.quick else STEPS
    for st in steps:
        _study.need(a.stores / f"rt_s{a.sigma}_{st}.nc", "the workflow rule random_theta_stores")
    chains, orbits = (min(a.chains, 4), min(a.orbits, 20_000)) if a.quick else (a.chains, a.orbits)
    with _study.Record(NAME, a) as rec:
        for k, v in run(
            folder=a.stores,
            sigma=a.sigma,
            chains=chains,
            orbits=orbits,
            steps=steps,
            workers=a.workers,
        ).items():
            rec.value(k, v)


if __name__ == "__main__":
    main()
