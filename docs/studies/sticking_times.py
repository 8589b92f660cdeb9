"""Sticking times near the high-spin islands: exact map against the surrogates (issue 8).

    python docs/studies/sticking_times.py [--chains 32 --orbits 2e5] [--symplectic SYMPLECTIC.nc]

Runs --chains chains (default 32) started uniformly in 955..1000 n (seed 5, the starts of the
capture table in docs/validation.md) for ORBITS orbits (default 2e5) with every aphelion
spin recorded, through the exact engine, the bicubic theta-star surrogate and, if a
symplectic store is given, the symplectic surrogate; the capture detector is off. The
authors' detector is then replayed on each history (band 2 n around a tracker that follows
omega by 1e-4 rad/day per orbit): every quiet stretch is a sticking episode. Writes
OUT_DIR/walk_METHOD.nc (the histories), OUT_DIR/episodes.nc and prints, per map, the number
of episodes longer than 1e3, 3e3, 1e4 and 1e5 orbits, the longest episode that ended, and
the chains held for the whole run (a stretch from orbit 0 still running at the end); a
stretch still running at the end of the run is marked as censored.
"""

import time
from pathlib import Path

import _study
import numba as nb
import numpy as np
import xarray as xr

from spinmodel.bundled import bundled_path
from spinmodel.executor import ProcessExecutor
from spinmodel.surrogate import Surrogate
from spinmodel.walk import CaptureDetector, WalkSpec, run_ensemble

WIDTH = 2.0
DELTA = CaptureDetector().delta


@nb.njit(cache=True)
def episodes(omega, width, delta):
    """Quiet stretches of the authors' detector along one history.

    Returns (start orbit, length, mean spin, censored) for every stretch of >= 1 orbit;
    censored: still running at the end of the history. A NaN (the chain left its surrogate)
    ends the history; the stretch before it ends normally (the spin left the band).
    """
    n = omega.size
    out = np.empty((n, 4))
    m = 0
    track = omega[0]
    start = 0
    acc = 0.0
    for k in range(1, n):
        w = omega[k]
        if w != w or abs(w - track) > width:
            if k - 1 > start:
                out[m, 0] = start
                out[m, 1] = k - 1 - start
                out[m, 2] = acc / (k - 1 - start)
                out[m, 3] = 0.0
                m += 1
            if w != w:
                return out[:m]
            track += delta if w > track else -delta
            start = k
            acc = 0.0
        else:
            acc += w
    last = n - 1
    if last > start:
        out[m, 0] = start
        out[m, 1] = last - start
        out[m, 2] = acc / (last - start)
        out[m, 3] = 1.0
        m += 1
    return out[:m]


def run(method, sur, chains, orbits, ex):
    spec = WalkSpec(
        method=method,
        e=0.9684,
        sigma=0.2,
        chains=chains,
        orbits=orbits,
        seed=5,
        record_every=1,
        omega0_min=955.0,
        omega0_max=1000.0,
        detector=CaptureDetector(n_stuck=10**12),
        body="2006 HY51",
    )
    t = time.perf_counter()
    ds = run_ensemble(spec, sur, ex, chunk_chains=1 if method == "exact" else None)
    print(f"{method}: {chains} x {orbits:.3g} orbits in {time.perf_counter() - t:.0f} s")
    return ds


def study(*, out: Path, chains: int = 32, orbits: int = 200_000, symplectic=None) -> dict:
    """Histories, episodes (OUT/episodes.nc) and the episode table per map, returned as
    ``{map: {"over_1e3": .., "over_3e3": .., "over_1e4": .., "over_1e5": .., "longest_ended":
    .., "held": .., "censored": [{"omega": .., "length": ..}, ...]}}`` (the printed row)."""
    out.mkdir(parents=True, exist_ok=True)
    maps = {
        "exact": None,
        "theta-star": Surrogate(bundled_path("2006 HY51", 0.2, "theta-star"), outside="nan"),
    }
    if symplectic is not None:
        from spinmodel.symplectic import SymplecticSurrogate, open_symplectic

        maps["symplectic"] = SymplecticSurrogate(open_symplectic(symplectic))
    rows = []
    with ProcessExecutor(2) as ex:
        for method, sur in maps.items():
            path = out / f"walk_{method}.nc"
            if path.exists():
                ds = xr.open_dataset(path).load()
            else:
                ds = run(method, sur, chains, orbits, ex)
                _study.write_netcdf(ds, path)
            hist = ds.omega.values
            for c in range(hist.shape[0]):
                for s, length, wm, cens in episodes(hist[c], WIDTH, DELTA):
                    rows.append((method, c, int(s), int(length), wm, bool(cens)))
    ep = xr.Dataset(
        {
            "method": ("episode", [r[0] for r in rows]),
            "chain": ("episode", np.array([r[1] for r in rows])),
            "start": ("episode", np.array([r[2] for r in rows]), {"units": "orbit"}),
            "length": ("episode", np.array([r[3] for r in rows]), {"units": "orbit"}),
            "omega_mean": ("episode", np.array([r[4] for r in rows]), {"units": "n"}),
            "censored": ("episode", np.array([r[5] for r in rows])),
        },
        attrs={
            "width": WIDTH,
            "delta": DELTA,
            "chains": chains,
            "orbits": orbits,
            "seed": 5,
            "starts": "uniform 955..1000 n",
        },
    )
    _study.write_netcdf(ep, out / "episodes.nc")
    print(
        f"{'map':<12}{'> 1e3':>8}{'> 3e3':>8}{'> 1e4':>8}{'> 1e5':>8}{'longest ended':>15}"
        f"{'held':>6}  censored (spin)"
    )
    table = {}
    for method in maps:
        sel = ep.method.values == method
        L = ep.length.values[sel]
        cens_all = ep.censored.values[sel]
        ended = L[~cens_all]
        # held for the whole run: a censored stretch that began at orbit 0
        held = int((cens_all & (ep.start.values[sel] == 0)).sum())
        cens = cens_all & (L > 1000)
        cs = ", ".join(
            f"{w:.1f} n ({int(n)})"
            for w, n in zip(ep.omega_mean.values[sel][cens], L[cens], strict=True)
        )
        print(
            f"{method:<12}{(L > 1e3).sum():8d}{(L > 3e3).sum():8d}{(L > 1e4).sum():8d}"
            f"{(L > 1e5).sum():8d}{(ended.max() if ended.size else 0):15d}{held:6d}  {cs}"
        )
        table[method] = {
            **{f"over_{t}": int((L > float(t)).sum()) for t in ("1e3", "3e3", "1e4", "1e5")},
            "longest_ended": int(ended.max()) if ended.size else 0,
            "held": held,
            "censored": [
                {"omega": float(w), "length": int(n)}
                for w, n in zip(ep.omega_mean.values[sel][cens], L[cens], strict=True)
            ],
        }
    return table


NAME = "sticking_times"


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="2 chains x 1000 orbits")
    p.add_argument("--chains", type=_study.positive(), default=32)
    p.add_argument("--orbits", type=_study.positive(), default=200_000)
    p.add_argument("--symplectic", type=Path, default=None, help="symplectic store netCDF")
    a = _study.parse(p, argv)
    if a.symplectic is not None:
        _study.need(a.symplectic, "spinmodel grid --kind symplectic (rule symplectic_store)")
    c, o = (min(a.chains, 2), min(a.orbits, 1000)) if a.quick else (a.chains, a.orbits)
    with _study.Record(NAME, a) as rec:
        rec.value("maps", study(out=a.out, chains=c, orbits=o, symplectic=a.symplectic))


if __name__ == "__main__":
    main()
