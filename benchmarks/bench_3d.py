"""Benchmark of one orbit of the 3D map: the compiled engine (spinmodel.spin3d.fast)
against CasADi CVODES (and IDAS) on the same model, side by side in one process.

Run:  python benchmarks/bench_3d.py [--repeats 5] [--json out.json]

Model: e = 0.9684, sigma = 0.2, rho = 0.6, start theta = 0.7 rad at aphelion, at several
spin rates and obliquities (tilt axis along the pericentre line) with a 2 deg wobble for the
tilted cases. The calls are interleaved (fast, CVODES, IDAS, fast, ...) so that the load
of the shared machine hits every method alike; medians and the CVODES/fast ratio are
printed. Accuracy: every method's end state against the compiled engine at tol 1e-13
(attitude matrix entries, and body rates relative to max(1, |w|)); that reference agrees
with itself at tol 1e-12 to 2e-10 at 200 n, 10 deg, while CVODES at abstol 1e-14 is 1e-7
away from it (CVODES at that tolerance reports steps below rounding of t), so CVODES's
error column is also the agreement of two independent integrators.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from spinmodel.spin3d import AphelionMap3D, SpinModel3D  # noqa: E402
from spinmodel.spin3d.model import quat_matrix  # noqa: E402

E, SIGMA, RHO = 0.9684, 0.2, 0.6
CASES = [(20.0, 0.0), (200.0, 0.0), (200.0, 10.0), (1000.0, 0.0), (1000.0, 10.0), (1000.0, 30.0)]


def attitude(x):
    Q = np.array(quat_matrix(np.asarray(x[1:5]) / np.linalg.norm(x[1:5])))
    c, s = math.cos(x[0]), math.sin(x[0])
    return Q @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def err(x, ref):
    scale = max(1.0, float(np.abs(ref[5:]).max()))
    return max(
        float(np.abs(attitude(x) - attitude(ref)).max()),
        float(np.abs(x[5:] - ref[5:]).max()) / scale,
    )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--no-idas", action="store_true")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    model = SpinModel3D(E, SIGMA, RHO)
    maps = {"fast": AphelionMap3D(model, "fast"), "cvodes": AphelionMap3D(model, "cvodes")}
    if not a.no_idas:
        maps["idas"] = AphelionMap3D(model, "idas")
    ref_map = AphelionMap3D(model, "fast", tol=1e-13)
    maps["fast"](model.state(0.7, 20.0))  # compile / load the kernels
    rows = []
    for omega, obl in CASES:
        x0 = model.state(
            0.7, omega, obliquity=math.radians(obl), wobble=math.radians(2.0) if obl else 0.0
        )
        ref = ref_map(x0)
        times = {k: [] for k in maps}
        out = {}
        for _ in range(a.repeats):
            for k, amap in maps.items():
                t0 = time.perf_counter()
                out[k] = amap(x0)
                times[k].append(time.perf_counter() - t0)
        row = {"omega": omega, "obliquity_deg": obl}
        for k in maps:
            row[f"{k}_ms"] = 1e3 * float(np.median(times[k]))
            row[f"{k}_err"] = err(out[k], ref)
        row["cvodes_over_fast"] = row["cvodes_ms"] / row["fast_ms"]
        rows.append(row)
        print(json.dumps(row), flush=True)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
