"""More exact fission walks for a case of breakup_fission_times.py, resumable in chunks.

Run: python docs/studies/breakup_exact_more.py CASE N_CHAINS SEED [OUT_DIR]
(OUT_DIR default /work/runs/breakup). Start angles uniform in [0, pi) from
numpy.random.default_rng(SEED) (the study's first walks used seed 1, so another seed gives
an independent sample of the same start distribution); start spin, fission spin and cap as
the case in breakup_fission_times.py. Chunks of 8 chains are written to
OUT_DIR/exact_<CASE>_seed<SEED>/ as they finish (a rerun skips finished chunks); prints the
pooled times when all are done.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from spinmodel import breakup
from spinmodel.breakup.fission import _walk_chunk

sys.path.insert(0, str(Path(__file__).parent))
from breakup_fission_times import CASES  # noqa: E402

CHUNK = 8


def case_parameters(name: str) -> dict:
    """Start spin, fission spin and cap of a case, from its first study's JSON or anew."""
    e, sigma, frac, _chains, cap, *start = CASES[name]
    omega0 = start[0] if start else 0.0
    br = breakup.barrier(e, sigma, n_scan=64, n_retro=24, n_theta=32)
    wf = frac * br.omega_upper if frac > 0 else -frac
    return {"e": e, "sigma": sigma, "omega0": omega0, "omega_fission": wf, "cap": cap}


def main() -> None:
    name, n, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    out = Path(sys.argv[4] if len(sys.argv) > 4 else "/work/runs/breakup")
    first = out / f"fission_{name}.json"
    if first.exists():
        r = json.loads(first.read_text())
        p = {
            "e": r["e"],
            "sigma": r["sigma"],
            "omega0": r.get("omega0", 0.0),
            "omega_fission": r["omega_fission"],
            "cap": r["walk_cap"],
        }
    else:
        p = case_parameters(name)
    folder = out / f"exact_{name}_seed{seed}"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "params.json").write_text(json.dumps({**p, "n": n, "seed": seed}))
    thetas = np.random.default_rng(seed).uniform(0.0, math.pi, n)
    times = []
    for i in range(0, n, CHUNK):
        part = folder / f"chunk_{i:05d}.json"
        if part.exists():
            times += json.loads(part.read_text())
            continue
        t = _walk_chunk(
            p["e"],
            p["sigma"],
            p["omega0"],
            p["omega_fission"],
            thetas[i : i + CHUNK],
            p["cap"],
            1e-10,
        )
        tmp = part.with_suffix(".tmp")
        tmp.write_text(json.dumps([float(x) for x in t]))
        tmp.replace(part)
        times += [float(x) for x in t]
        print(f"chains {i}..{i + len(t) - 1}: {t}", flush=True)
    t = np.array(times)
    print(f"{name} seed {seed}: {t.size} chains, censored {np.sum(~np.isfinite(t))}")
    print(f"mean {np.mean(t):.5g}, quartiles {np.quantile(t, [0.25, 0.5, 0.75])}")


if __name__ == "__main__":
    main()
