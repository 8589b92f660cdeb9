"""Grid-resolution and interpolation convergence of the paper's fast ensemble.

Runs the paper's fast-method ensemble (100 chains x 5e6 orbits, seed 0) on random-theta
stores of 20, 10, 5 and 2.5 n spacing (11, 21, 41, 81 angle nodes), with linear and
bicubic interpolation, and prints the pooled median and the maximum spin with their 95 %
bootstrap intervals, the fractions of all orbits spent below 20 n and retrograde, and how
many chains left the store.

    python docs/studies/random_theta_convergence.py STORE_DIR SIGMA [CHAINS ORBITS]

STORE_DIR holds rt_s{SIGMA}_{step}.nc built by `spinmodel grid --sigma SIGMA --omega-step
STEP --theta-points N -o ...` (see docs/validation.md for the commands).
"""

import sys
import time
from pathlib import Path

from spinmodel.executor import ProcessExecutor
from spinmodel.surrogate import Surrogate
from spinmodel.walk import WalkSpec, run_ensemble

if __name__ == "__main__":
    folder, sigma = Path(sys.argv[1]), float(sys.argv[2])
    chains = int(sys.argv[3]) if len(sys.argv) > 3 else 100
    orbits = int(sys.argv[4]) if len(sys.argv) > 4 else 5_000_000
    print(f"sigma={sigma}, {chains} chains x {orbits:.3g} orbits, seed 0")
    print(
        f"{'step':>5} {'nodes':>9} {'interp':>8} {'median n':>22} {'max n':>22} "
        f"{'<20n':>6} {'<0n':>6} {'left':>5} {'s':>6}"
    )
    with ProcessExecutor(2) as ex:
        for step in ("20", "10", "5", "2.5"):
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
