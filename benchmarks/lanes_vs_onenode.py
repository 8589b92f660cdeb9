"""The lane engine against the one-node engine on the same nodes: one method, two
orders of evaluation.

    python benchmarks/lanes_vs_onenode.py [--rev REV]

For e = 0.9, 0.9684, 0.99 and sigma = 0.2, 1000 random nodes (seed 3): 600 with omega in
[-400, 1500] n, 200 in [1500, 6000] n, 200 in [10, 80] n, theta in [0, pi).  Prints the
largest |theta'_lanes - theta'_one-node| (rad) and |omega'_lanes - omega'_one-node| (n),
and the share of nodes with the same Taylor step count.  The two engines take the same
steps; they differ by the order of the convolution sums and, since session 8, by the
lanes' own sin/cos and step-size logarithm (spinmodel/engine/lanes.py), i.e. at rounding
level, amplified by the pericentre passage (|J| grows with e).  With --rev, the same for
the engine of that git revision (loaded as benchmarks/bench_map.py --rev does).
"""

import argparse
import os
import sys

import numpy as np

from spinmodel import fast


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rev", default=None, help="git revision of the engine to measure")
    args = ap.parse_args(argv)
    mod = fast
    if args.rev:
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        from bench_map import load_revision

        mod, note = load_revision(args.rev)
        if mod is None or not hasattr(mod, "iterate_chains"):
            sys.exit(f"--rev {args.rev}: {note if mod is None else 'no lane engine'}")
        print(note)
    rng = np.random.default_rng(3)
    print("    e   max |d theta'| rad   max |d omega'| n   same step count")
    for e in (0.9, 0.9684, 0.99):
        w = np.concatenate(
            [rng.uniform(-400, 1500, 600), rng.uniform(1500, 6000, 200), rng.uniform(10, 80, 200)]
        )
        th = rng.uniform(0, np.pi, w.size)
        a, b, _, s = mod.map_nodes(th, w, e, 0.2, return_steps=True)
        a1, b1, _, s1 = mod.map_nodes(th, w, e, 0.2, lanes=False, return_steps=True)
        print(
            f"{e:6.4f}   {np.abs(a - a1).max():18.2e}   {np.abs(b - b1).max():16.2e}"
            f"   {np.mean(s == s1):15.3f}"
        )


if __name__ == "__main__":
    main()
