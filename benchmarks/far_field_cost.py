"""Cost of one orbit's scalar far-field work, side by side with a git revision's engine.

    python benchmarks/far_field_cost.py [--rev da195ce]

For e = 0.9684, sigma = 0.2, tol 1e-10 and omega = -200, 300, 1000 n: a compiled loop
over 2000 aphelion states (theta in [0, 3]) runs what the far field does for one orbit:
`far_in` (incoming arc and its E_c), `_choose` for the outgoing arc and `far_out` there
(from the mirrored state).  Median of 5 interleaved runs, microseconds per orbit.  The
revision's engine is loaded as benchmarks/bench_map.py --rev does (a package copy).
"""

import argparse
import importlib
import os
import sys
import time

import numpy as np
from numba import njit

from spinmodel.engine import farfield

E, SIGMA, TOL = 0.9684, 0.2, 1e-10


def make_loop(ff):
    @njit
    def loop(th, w, e, sig, sqe, tol, cand):
        acc = 0.0
        for i in range(th.size):
            j, th1, w1, ewa, eta, e2a = ff.far_in(th[i], w[i], e, sig, sqe, tol, cand)
            j2 = ff._choose(cand, w1, e, sig, sqe, tol, ewa, eta, e2a, 0, False)
            ok, a, b = ff.far_out(cand[j2], -th1, w1, e, sig, sqe, tol)
            acc += a + b
        return acc

    return loop


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rev", default="da195ce", help="git revision to compare with")
    args = ap.parse_args(argv)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from bench_map import load_revision

    loops = {"new": make_loop(farfield)}
    mod, note = load_revision(args.rev)
    if mod is not None and mod.__name__.endswith(".fast"):
        pkg = mod.__name__.rsplit(".", 1)[0]
        loops[args.rev] = make_loop(importlib.import_module(f"{pkg}.engine.farfield"))
    else:
        print(f"--rev {args.rev}: no engine package ({note}); new engine only")
    sqe = np.sqrt(1.0 - E * E)
    cand = farfield._candidates(E)
    th = np.linspace(0.0, 3.0, 2000)
    print("omega   " + "   ".join(f"{k:>10s}" for k in loops) + "   (us per orbit)")
    for w0 in (-200.0, 300.0, 1000.0):
        w = np.full(th.size, w0)
        t = {k: [] for k in loops}
        for f in loops.values():
            f(th, w, E, SIGMA, sqe, TOL, cand)
        for _ in range(5):
            for k, f in loops.items():
                t0 = time.perf_counter()
                f(th, w, E, SIGMA, sqe, TOL, cand)
                t[k].append(time.perf_counter() - t0)
        row = "   ".join(f"{np.median(v) / th.size * 1e6:10.2f}" for v in t.values())
        print(f"{w0:5.0f}   {row}")


if __name__ == "__main__":
    main()
