"""A steady workload of the lane engine, for a sampling profiler.

    perf record -F 1000 -o perf.data python benchmarks/perf_lanes.py
    perf report -i perf.data --no-children --sort dso      # or --sort sym

150 calls of `fast.map_nodes` on 2048 nodes at 600 n (e = 0.9684, sigma = 0.2); prints
the time per orbit.  The compiled kernels show as "[JIT]" (numba emits no symbols), libm's
functions by name: that is how the share of libm's pow, cos and sin in the lanes was found
(docs/architecture.md, "Exact engine").
"""

import time

import numpy as np

from spinmodel import fast


def main(calls=150):
    th = 0.7 + np.pi * np.arange(2048) / 2048
    w = np.full(th.size, 600.0)
    fast.map_nodes(th[:16], w[:16], 0.9684, 0.2)
    t0 = time.perf_counter()
    for _ in range(calls):
        fast.map_nodes(th, w, 0.9684, 0.2)
    print(f"{(time.perf_counter() - t0) / calls / th.size * 1e6:.1f} us per orbit")


if __name__ == "__main__":
    main()
