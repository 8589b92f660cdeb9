"""Compute a MEGNO chaos map of the exact aphelion map and write it to netCDF.

Usage: python docs/studies/chaos_map_run.py E SIGMA OMEGA_MIN OMEGA_MAX N_OMEGA N_THETA ORBITS
       OUT.nc [WORKERS]

Prints the sea fraction per omega line.  The grid's line spacing should not be a multiple
of 0.5 n (period-1 resonances repeat every half n of spin), so choose N_OMEGA accordingly.
"""

import sys
import time

from spinmodel.executor import make_executor
from spinmodel.io import write_netcdf_atomic
from spinmodel.portrait.chaos import chaos_map


def main(argv):
    e, sigma, wmin, wmax = map(float, argv[:4])
    n_omega, n_theta, orbits = map(int, argv[4:7])
    out = argv[7]
    workers = int(argv[8]) if len(argv) > 8 else 1
    done = [0]
    t0 = time.time()

    def progress(k):
        done[0] += k
        print(f"{done[0]}/{n_omega} lines, {time.time() - t0:.0f} s", flush=True)

    with make_executor(workers) as ex:
        ds = chaos_map(
            e, sigma, wmin, wmax, n_omega, n_theta, orbits, executor=ex, progress=progress
        )
    write_netcdf_atomic(ds, out)
    print(f"wall {time.time() - t0:.0f} s")
    for w, f in zip(ds.omega.values, ds.sea_fraction.values, strict=True):
        print(f"{w:9.2f} {f:5.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
