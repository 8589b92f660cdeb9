"""The exact map's verdict on theta-star captures (issue 8).

    python docs/studies/capture_verdict.py --walk WALK.nc [--max-chains 12 --orbits 1e5]

1. For up to MAX_CHAINS captured chains of a theta-star walk (a third each from the
   retrograde, low-spin and high-spin captures) (``spinmodel walk --method
   theta-star``), exact runs (compiled engine) of ORBITS orbits from the surrogate's state
   1,000 and 20,000 orbits before its capture orbit; outcome and sticking time per run.
2. Capture statistics near the high-spin resonances with a detector the exact budget
   allows (band 2 n, N_stuck = 1e4): 32 chains started uniformly in 955..1000 n, 1e5 orbits,
   for the exact map and the theta-star surrogate (bicubic and linear) on the same starts.
"""

import time

import _study
import numpy as np
import xarray as xr

from spinmodel.bundled import bundled_path
from spinmodel.capture import exact_verdict
from spinmodel.executor import ProcessExecutor
from spinmodel.surrogate import Surrogate
from spinmodel.walk import CaptureDetector, WalkSpec, run_ensemble, spec_from_walk


def study(
    *,
    walk_path,
    out,
    max_chains: int = 12,
    orbits: int = 100_000,
    near_chains: int = 32,
    near_orbits: int = 100_000,
) -> dict:
    """Both parts above; writes OUT/capture_verdict.nc and OUT/near_resonance_*.nc and
    returns the numbers: ``cases`` (one row per exact run of part 1), ``outcomes`` (count
    per lead and outcome), ``near`` (per ``METHOD_INTERP``: chains, captured, their spins,
    the largest spin)."""
    from pathlib import Path

    out = Path(out)
    res: dict = {"captured": 0, "chains": 0, "cases": [], "outcomes": {}, "near": {}}
    walk = xr.open_dataset(walk_path).load()
    spec = spec_from_walk(walk)
    sur = Surrogate(
        bundled_path("2006 HY51", spec.sigma, "theta-star"),
        method=spec.interpolation,
        outside="nan",
    )
    cap = walk.captured.values.astype(bool)
    res.update(captured=int(cap.sum()), chains=int(cap.size))
    print(
        f"walk: {int(cap.sum())} of {cap.size} chains captured; resonance spins of the "
        f"captured: {np.round(np.sort(walk.omega_final.values[cap]), 3).tolist()}"
    )
    with ProcessExecutor(2) as ex:
        t = time.perf_counter()
        w = walk.omega_final.values
        groups = [
            np.flatnonzero(cap & (w < 0)),
            np.flatnonzero(cap & (w >= 0) & (w < 100)),
            np.flatnonzero(cap & (w >= 100)),
        ]
        pick = np.concatenate([g[: max_chains // 3] for g in groups])
        if pick.size == 0:  # a short (quick) walk may capture nothing: part 2 still runs
            print("no captured chain in the walk: part 1 has nothing to check", flush=True)
        else:
            v = exact_verdict(
                walk, spec, sur, leads=(1000, 20_000), orbits=orbits, executor=ex, chains=pick
            )
            print(
                f"exact verdict on {v.sizes['case']} cases x {orbits:.3g} orbits: "
                f"{time.perf_counter() - t:.0f} s"
            )
            print(
                v[
                    [
                        "chain",
                        "lead",
                        "omega_start",
                        "omega_resonance",
                        "outcome",
                        "sticking_orbits",
                        "orbits_near",
                        "exact_omega_final",
                    ]
                ]
                .to_dataframe()
                .to_string()
            )
            _study.write_netcdf(v, out / "capture_verdict.nc")
            cols = ["chain", "lead", "omega_start", "omega_resonance", "outcome"]
            cols += ["sticking_orbits", "orbits_near", "exact_omega_final"]
            res["cases"] = v[cols].to_dataframe().to_dict("records")
            for c in res["cases"]:
                by = res["outcomes"].setdefault(str(int(c["lead"])), {})
                by[str(c["outcome"])] = by.get(str(c["outcome"]), 0) + 1
        det = CaptureDetector(width=2.0, delta=CaptureDetector.delta, n_stuck=10_000)
        print(
            f"\nstarts uniform in 955..1000 n, {near_chains} chains x {near_orbits:.3g} orbits,"
            " N_stuck = 1e4"
        )
        for method, interp in (
            ("exact", "bicubic"),
            ("theta-star", "bicubic"),
            ("theta-star", "linear"),
        ):
            s = WalkSpec(
                method=method,
                e=spec.e,
                sigma=spec.sigma,
                chains=near_chains,
                orbits=near_orbits,
                seed=5,
                record_every=100,
                omega0_min=955.0,
                omega0_max=1000.0,
                detector=det,
                interpolation=interp,
                body="2006 HY51",
            )
            t = time.perf_counter()
            ds = run_ensemble(
                s,
                None if method == "exact" else Surrogate(sur.ds, method=interp, outside="nan"),
                ex,
                chunk_chains=2,
            )
            capt = ds.captured.values.astype(bool)
            res["near"][f"{method}_{interp}"] = {
                "chains": int(capt.size),
                "captured": int(capt.sum()),
                "spins": ds.omega_final.values[capt].tolist(),
                "max_spin": float(ds.stat_max_omega),
            }
            print(
                f"{method:<11} {interp:<8} captured {int(capt.sum()):>2}/{capt.size} "
                f"(at {np.round(ds.omega_final.values[capt], 2).tolist()}); "
                f"max spin {float(ds.stat_max_omega):.1f} n; {time.perf_counter() - t:.0f} s",
                flush=True,
            )
            _study.write_netcdf(ds, out / f"near_resonance_{method}_{interp}.nc")
    return res


NAME = "capture_verdict"


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="3 chains x 2000 orbits; 4 near chains x 2000")
    p.add_argument("--walk", required=True, help="theta-star walk (spinmodel walk)")
    p.add_argument("--max-chains", type=_study.positive(), default=12)
    p.add_argument("--orbits", type=_study.positive(), default=100_000)
    a = _study.parse(p, argv)
    _study.need(a.walk, "spinmodel walk --method theta-star (workflow rule theta_star_walk)")
    kw = dict(max_chains=a.max_chains, orbits=a.orbits)
    if a.quick:
        kw = dict(max_chains=min(a.max_chains, 3), orbits=2000, near_chains=4, near_orbits=2000)
    with _study.Record(NAME, a) as rec:
        for key, v in study(walk_path=a.walk, out=a.out, **kw).items():
            rec.value(key, v)


if __name__ == "__main__":
    main()
