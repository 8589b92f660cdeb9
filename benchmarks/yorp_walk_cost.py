"""The surrogate walk kernels with and without the YORP torque, against a baseline tree.

    python benchmarks/yorp_walk_cost.py --baseline DIR --store-ts TS.nc --store-rt RT.nc \
        [--rounds 5] [--orbits 20000] [--chains 64]

DIR holds a ``spinmodel`` package of the commit before the torque entered the kernels
(e.g. ``git archive f773741 spinmodel | tar -x -C DIR``). Each round runs, in fresh
processes one after the other (side by side under the same load), the baseline's walk
kernel, this tree's walk kernel (Y = 0) and this tree's torque kernel (Y = 1e-5 n^2: the
chains drift 1.4e-4 n per orbit, so that they stay in the store for the whole run; the
kernel's cost does not depend on Y), for the theta-star and the random-theta kind on the
given stores (e 0.9, sigma 0.2, e.g. those of docs/studies/yorp_surrogate_check.py), each
timed after a warm-up call that loads the cached kernel. Reports orbits per second per
run, the medians over the rounds, the median over the rounds of each round's speed ratio
to the baseline (the load changes between rounds, not within one), and whether this
tree's Y = 0 chains equal the baseline's bit for bit (a hash of every recorded spin and
final angle).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

CHILD = r"""
import hashlib, json, sys, time
import numpy as np
from spinmodel.surrogates import load
from spinmodel.walk import WalkSpec
from spinmodel.walks.chains import walk_chunk
kind, path = sys.argv[1], sys.argv[2]
y, orbits, chains = float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
sur = load(path)
kw = dict(method=kind, e=0.9, sigma=0.2, chains=chains, orbits=orbits,
          record_every=orbits // 100, omega0_min=0.0, omega0_max=160.0, seed=3, capture="off")
if y:
    kw["yorp"] = y
spec = WalkSpec(**kw)
tables = sur.kernel_tables()
ch = np.arange(chains, dtype=np.int64)
walk_chunk(spec, tables, ch[:2])  # loads (or compiles) the cached kernel
t0 = time.perf_counter()
res = walk_chunk(spec, tables, ch)
dt = time.perf_counter() - t0
done = int(res["orbits_run"].sum())
if done < chains * orbits:  # a chain that left the store would time the call overhead
    raise SystemExit(f"only {done} of {chains * orbits} orbits run: chains left the store")
h = hashlib.sha256(res["rec"].tobytes() + res["theta_final"].tobytes()).hexdigest()[:16]
print(json.dumps({"orbits_per_s": done / dt, "orbits": done, "hash": h}))
"""


def run(pythonpath: str | None, kind: str, store: str, y: float, orbits: int, chains: int):
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    out = subprocess.run(
        [sys.executable, "-c", CHILD, kind, store, repr(y), str(orbits), str(chains)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--baseline", type=Path, required=True)
    p.add_argument("--store-ts", type=Path, required=True)
    p.add_argument("--store-rt", type=Path, required=True)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--orbits", type=int, default=20_000)
    p.add_argument("--chains", type=int, default=64)
    a = p.parse_args(argv)
    if not (a.baseline / "spinmodel" / "__init__.py").exists():
        print(f"error: --baseline {a.baseline} holds no spinmodel package", file=sys.stderr)
        return 2
    for opt, path in (("--store-ts", a.store_ts), ("--store-rt", a.store_rt)):
        if not path.exists():
            print(f"error: {opt} {path} does not exist", file=sys.stderr)
            return 2
    runs = {
        "baseline": (str(a.baseline), 0.0),
        "this_tree_y0": (None, 0.0),
        "this_tree_torque": (None, 1e-5),
    }
    report = {}
    for kind, store in (("theta-star", a.store_ts), ("random-theta", a.store_rt)):
        got = {k: [] for k in runs}
        hashes = {k: set() for k in runs}
        for r in range(a.rounds):
            for name, (pp, y) in runs.items():
                res = run(pp, kind, str(store), y, a.orbits, a.chains)
                got[name].append(res["orbits_per_s"])
                hashes[name].add(res["hash"])
                print(f"{kind} round {r} {name}: {res['orbits_per_s']:.4g} orbits/s", flush=True)
        med = {k: statistics.median(v) for k, v in got.items()}
        # the ratio within each round (the runs side by side), then the median over rounds
        ratio = {
            k: statistics.median(x / b for x, b in zip(got[k], got["baseline"], strict=True))
            for k in ("this_tree_y0", "this_tree_torque")
        }
        report[kind] = {
            "median_orbits_per_s": med,
            "ratio_y0_to_baseline": ratio["this_tree_y0"],
            "ratio_torque_to_baseline": ratio["this_tree_torque"],
            "y0_bit_identical_to_baseline": hashes["this_tree_y0"] == hashes["baseline"]
            and len(hashes["baseline"]) == 1,
            "runs": got,
        }
        print(json.dumps({kind: {k: v for k, v in report[kind].items() if k != "runs"}}))
    print(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
