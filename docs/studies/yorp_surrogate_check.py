"""Surrogate walks with the YORP torque against exact walks and the drift-diffusion (issue 30).

    python docs/studies/yorp_surrogate_check.py [--chains N] [--exact-walks N] [--results JSON]

The surrogate walks add the torque's share of each orbit before and after the surrogate's
zero-torque step (`spinmodel.walks.torque`: the split of `yorp_fission.split_increment`,
so that the pericentre state the kick sees is the torque's). Cases (e = 0.9, a drift of
~1 n per orbit, starts uniform over the prograde sea, angles uniform in [0, pi)):

* ``s0.2-up``, ``s0.2-down``: docs/yorp.md's case, sigma 0.2, Y = +-0.069 n^2, fission at
  200 n (sea -29.6 .. 160.8 n); spin-down goes to -200 n (formal below f'_peri = 43.6 n);
* ``s0.4-up``: another body, sigma 0.4, Y = +0.069 n^2, fission at 220 n (sea
  -40.5 .. 173.8 n).

Per (e, sigma) it builds a theta-star and a random-theta store over the sea and the regular
region up to fission (`spinmodel.grid.GridBuild`, 0.1 n x 31 angles, the same as
``spinmodel grid --kind theta-star --e 0.9 --sigma 0.2 --omega-min -205 --omega-max 205
--omega-step 0.1 --theta-points 31 -o OUT/ts_e0.9_s0.2.nc``) and checks it against the
exact map (`check.check_store`, 200 off-node points). Per case:

1. one orbit at 48 states in (32) and above (16) the sea: the surrogate + increment
   (`torque.one_orbit`) and the exact zero-torque map + increment (`split_map`) against the
   compiled engine with the torque (`fast.map_nodes(..., yorp=Y)`): rms, max and mean of
   the omega error over the drift v;
2. walks to fission: theta-star and random-theta + increment (`run_ensemble`, capture off,
   seed 7), the exact walks with the torque (`yorp_fission.yorp_walk_times("exact")`, the
   compiled engine; seed 0, the chains of docs/studies/yorp_methods_check.py for the sigma
   0.2 cases) and the drift-diffusion + transit: quartiles with 95 % intervals;
3. paired walks: the same surrogate walks and the split walks (exact zero-torque map +
   increment) from the exact walks' own start states (`exact_starts`), so that the start
   sample's noise (the time to leave the sea is mostly the start's distance to the
   barrier over the drift) cancels and a difference is the map's;
4. a resolution check for the sigma 0.2 cases: the surrogate walks (unpaired and paired)
   on stores of half the spin step and twice the angles (`FINE`).

Writes OUT/yorp_surrogate_check.json (resumable: each case's methods are kept as they
finish, with the options that made them) and values.json; --results copies the table
(docs/yorp.md quotes docs/studies/yorp_surrogate_check.json; a --quick run never writes
there). 16.5 min wall for the first run at load ~6 without items 3-4 (the exact walks:
107-339 s per case), ~8 min more for them (the fine stores: ~170 s each).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import _study
import numpy as np
from breakup_surrogate_times import check  # grid --check's errors at 200 off-node points
from yorp_methods_check import summary  # a MethodTimes as the tables' numbers

NAME = "yorp_surrogate_check"
#: case: (e, sigma, fission spin n, Y n^2)
CASES = {
    "s0.2-up": (0.9, 0.2, 200.0, 0.069),
    "s0.2-down": (0.9, 0.2, 200.0, -0.069),
    "s0.4-up": (0.9, 0.4, 220.0, 0.069),
}
#: (e, sigma): store spin range (n), below the lowest spin a case's walks reach, above fission
STORES = {(0.9, 0.2): (-205.0, 205.0), (0.9, 0.4): (-60.0, 225.0)}
#: (e, sigma): (omega step n, angles) of the resolution check's stores (half the step,
#: twice the angles): walks on them say how much of a difference is the store's
FINE = {(0.9, 0.2): (0.05, 61)}
KINDS = ("theta-star", "random-theta")
METHODS = ("walks", "theta_star_walks", "random_theta_walks", "diffusion")
#: the same surrogate walks from the exact walks' start states, and on the finer stores
EXTRA = ("split_walks", "theta_star_walks_paired", "random_theta_walks_paired",
         "theta_star_walks_fine", "random_theta_walks_fine", "theta_star_walks_fine_paired",
         "random_theta_walks_fine_paired")  # fmt: skip


def build_stores(out: Path, e: float, sigma: float, quick: bool, fine: bool = False) -> dict:
    """The case's stores (built once, reused on a rerun) and their check against the map;
    ``fine``: the resolution check's stores (`FINE`)."""
    from spinmodel.executor import SerialExecutor
    from spinmodel.grid import GridBuild, GridSpec

    lo, hi = STORES[(e, sigma)]
    step, pts = (1.0, 9) if quick else FINE[(e, sigma)] if fine else (0.1, 31)
    got = {}
    for kind in KINDS:
        stem = f"{'ts' if kind == 'theta-star' else 'rt'}_e{e:g}_s{sigma:g}"
        path = out / f"{stem}{'_fine' if fine else ''}.nc"
        if not path.exists():
            t0 = time.time()
            spec = GridSpec(kind=kind, e=e, sigma=sigma, omega_min=lo, omega_max=hi,
                            omega_step=step, theta_points=pts)  # fmt: skip
            GridBuild(spec, path, block_rows=64).run(SerialExecutor())
            print(f"  {path.name}: built in {time.time() - t0:.0f} s", flush=True)
        got[kind] = {"path": str(path), "omega": [lo, hi], "step": step, "theta_points": pts,
                     "check": check(path)}  # fmt: skip
    return got


def one_orbit_errors(e, sigma, y, wf, stores) -> dict:
    """Surrogate + increment and the split map against the engine with the torque."""
    from spinmodel import fast, yorp
    from spinmodel.breakup import yorp_fission as yf
    from spinmodel.surrogates import load
    from spinmodel.walks import torque

    br, _ = yf.sea(e, sigma)
    rng = np.random.default_rng(3)
    th = rng.uniform(0, 2 * math.pi, 48)
    om = np.concatenate([rng.uniform(5, br.omega_upper, 32), rng.uniform(br.omega_upper, wf, 16)])
    t_ex, w_ex, st = fast.map_nodes(th, om, e, sigma, tol=1e-12, yorp=y, yorp_check=False)
    if np.any(st != fast.STATUS_OK):
        raise RuntimeError("the exact map with the torque failed on a check state")
    v = yorp.drift_per_orbit(y, e)
    maps = {"split_map": yf.split_map(th, om, e, sigma, y, tol=1e-12)[:2]}
    for kind in KINDS:
        maps[kind] = torque.one_orbit(load(stores[kind]["path"]), y, th, om)
    out = {"drift": v, "points": int(th.size)}
    for name, (_, w1) in maps.items():
        out[name] = _errors(w1 - w_ex, v)
    # what a random-angle chain sees: the mean spin change over the angle at each spin
    # (64 angles), surrogate + increment against the engine with the torque
    ang = (np.arange(64) + 0.5) * (2 * math.pi / 64)
    tt, ww = np.meshgrid(ang, om)
    _, w_ex2, _ = fast.map_nodes(tt.ravel(), ww.ravel(), e, sigma, tol=1e-12, yorp=y,
                                 yorp_check=False)  # fmt: skip
    for kind in KINDS:
        _, w1 = torque.one_orbit(load(stores[kind]["path"]), y, tt.ravel(), ww.ravel())
        d = (w1 - w_ex2).reshape(tt.shape).mean(axis=1)
        out[f"{kind}_angle_mean"] = _errors(d, v)
    return out


def _errors(d, v) -> dict:
    return {
        "domega_rms_over_drift": float(np.sqrt(np.mean(d**2)) / abs(v)),
        "domega_max_over_drift": float(np.max(np.abs(d)) / abs(v)),
        "domega_mean_over_drift": float(np.mean(d) / abs(v)),
    }


def exact_starts(chains: int, barrier: float, seed: int = 0) -> tuple:
    """The start states of `yorp_fission.yorp_walk_times` (angles, then spins, from one
    generator): the paired surrogate walks start where the exact walks do."""
    rng = np.random.default_rng(seed)
    thetas = rng.uniform(0.0, math.pi, chains)
    spins = rng.uniform(0.0, barrier, chains)
    return tuple(zip(thetas.tolist(), spins.tolist(), strict=True))


def surrogate_walks(kind, e, sigma, y, wf, path, chains, n_max, barrier, paired=False) -> dict:
    from spinmodel.breakup.fission import WalkTimes
    from spinmodel.breakup.times import from_chains
    from spinmodel.surrogates import load
    from spinmodel.walk import CaptureDetector, WalkSpec, run_ensemble

    spec = WalkSpec(method=kind, e=e, sigma=sigma, chains=chains, orbits=n_max,
                    record_every=n_max, omega0_min=0.0, omega0_max=float(barrier), seed=7,
                    fission_omega=wf, threshold=1e9, capture="off", yorp=y,
                    detector=CaptureDetector(n_stuck=n_max + 1),
                    starts=exact_starts(chains, barrier) if paired else ())  # fmt: skip
    ds = run_ensemble(spec, load(path))
    fo = ds.fission_orbit.values.astype(float)
    t = np.where(fo >= 0, fo, math.inf)
    reasons = ds.stop_reason.values
    wt = WalkTimes(t, n_max, math.nan, wf, 7, ds.omega_start.values)
    return summary(from_chains(kind, wt)) | {
        "stop_reasons": {str(int(r)): int(np.sum(reasons == r)) for r in np.unique(reasons)}
    }


def case_rows(name: str, opts: dict, done: dict, progress: Path, stores: dict, fine=None) -> dict:
    """Every method of case ``name``; each kept in ``done`` (and ``progress``) as it ends."""
    from spinmodel.breakup import yorp_fission as yf
    from spinmodel.breakup.start import Start
    from spinmodel.breakup.times import from_chains

    e, sigma, wf, y = CASES[name]
    row = done.setdefault(name, {})
    if row.get("options") != opts:
        row.clear()
        row["options"] = opts
    br, tab = yf.sea(e, sigma)
    st = Start("sea", 0.0, br.omega_upper)

    def keep(key, make):
        if key in row:
            print(f"  {key}: kept", flush=True)
            return
        t0 = time.time()
        row[key] = make()
        if isinstance(row[key], dict):
            row[key]["seconds"] = round(time.time() - t0, 1)
        _study.write_json(progress, done)
        print(f"  {key}: {time.time() - t0:.0f} s", flush=True)

    keep("one_orbit", lambda: one_orbit_errors(e, sigma, y, wf, stores))
    for kind in KINDS:
        keep(f"{kind.replace('-', '_')}_walks",
             lambda kind=kind: surrogate_walks(kind, e, sigma, y, wf, stores[kind]["path"],
                                               opts["chains"], opts["max_orbits"],
                                               br.omega_upper))  # fmt: skip
    for kind in KINDS:  # the exact walks' start states: the difference is the map's
        keep(f"{kind.replace('-', '_')}_walks_paired",
             lambda kind=kind: surrogate_walks(kind, e, sigma, y, wf, stores[kind]["path"],
                                               opts["exact_walks"], opts["max_orbits"],
                                               br.omega_upper, paired=True))  # fmt: skip
    for kind in KINDS if fine else ():
        keep(f"{kind.replace('-', '_')}_walks_fine",
             lambda kind=kind: surrogate_walks(kind, e, sigma, y, wf, fine[kind]["path"],
                                               opts["chains"], opts["max_orbits"],
                                               br.omega_upper))  # fmt: skip
        keep(f"{kind.replace('-', '_')}_walks_fine_paired",
             lambda kind=kind: surrogate_walks(kind, e, sigma, y, wf, fine[kind]["path"],
                                               opts["exact_walks"], opts["max_orbits"],
                                               br.omega_upper, paired=True))  # fmt: skip

    def split():  # the exact zero-torque map + increment, from the exact walks' starts
        wt = yf.yorp_walk_times("split", e, sigma, y, wf, st, n_chains=opts["exact_walks"],
                                n_max=opts["max_orbits"], seed=0, chunk_size=16)  # fmt: skip
        return summary(from_chains("split_walks", wt))

    keep("split_walks", split)

    def diffusion():
        res = yf.yorp_fission_times(e, sigma, y, wf, st, barrier=br, table=tab, kick_chains=0,
                                    n_max=opts["max_orbits"])  # fmt: skip
        return summary(res.methods["diffusion"]) | {
            "p_upper": res.p_upper, "p_lower": res.p_lower,
            "tau_upper": res.domain.tau_upper, "tau_lower": res.domain.tau_lower,
        }  # fmt: skip

    keep("diffusion", diffusion)

    def exact():
        wt = yf.yorp_walk_times("exact", e, sigma, y, wf, st, n_chains=opts["exact_walks"],
                                n_max=opts["max_orbits"], seed=0, chunk_size=16,
                                engine="fast")  # fmt: skip
        return summary(from_chains("walks", wt))

    keep("walks", exact)
    row |= {"e": e, "sigma": sigma, "y": y, "fission": wf}
    row["barrier"] = [br.omega_lower, br.omega_upper]
    return row


def agreement(row: dict) -> dict:
    """Per surrogate method and quartile: is its value inside the exact walks' interval,
    and do the two intervals overlap."""
    out = {}
    ex = row["walks"]
    for m in ("theta_star_walks", "random_theta_walks", "diffusion", *EXTRA):
        if m not in row:
            continue
        r = row[m]
        out[m] = {
            q: {
                "inside": bool(ex[f"{q}_low"] <= r[q] <= ex[f"{q}_high"]),
                "overlap": bool(
                    r[f"{q}_low"] <= ex[f"{q}_high"] and ex[f"{q}_low"] <= r[f"{q}_high"]
                ),
                "ratio": r[q] / ex[q],
            }
            for q in ("q25", "median", "q75")
        }  # fmt: skip
    return out


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__,
                      quick="one case (s0.2-up), coarse stores (1 n x 9 angles), 32 surrogate "
                      "and 8 exact walks")  # fmt: skip
    p.add_argument("--case", action="append", choices=list(CASES), default=None,
                   help="case (repeatable; default all)")  # fmt: skip
    p.add_argument("--chains", type=_study.positive(), default=None,
                   help="surrogate walks per kind and case (default 1000; quick 32)")  # fmt: skip
    p.add_argument("--exact-walks", type=_study.positive(), default=None,
                   help="exact walks with the torque per case (default 1000; quick 8)")  # fmt: skip
    p.add_argument("--max-orbits", type=_study.positive(), default=20_000,
                   help="orbit cap per walk")  # fmt: skip
    p.add_argument("--results", type=Path, default=None,
                   help="copy of the table when the run ends (docs/yorp.md: "
                   "docs/studies/yorp_surrogate_check.json)")  # fmt: skip
    a = _study.parse(p, argv)
    q = a.quick
    opts = {
        "chains": a.chains or (32 if q else 1000),
        "exact_walks": a.exact_walks or (8 if q else 1000),
        "max_orbits": a.max_orbits,
        "quick": bool(q),
    }
    cases = a.case or (["s0.2-up"] if q else list(CASES))
    with _study.Record(NAME, a) as rec:
        progress = rec.path(f"{NAME}.json")
        done = json.loads(progress.read_text()) if progress.exists() else {}
        rows = {}
        stores = {}
        for name in cases:
            e, sigma = CASES[name][:2]
            print(f"{name}: e {e}, sigma {sigma}, Y {CASES[name][3]:+g}", flush=True)
            if (e, sigma) not in stores:
                stores[(e, sigma)] = build_stores(rec.out, e, sigma, q)
                if (e, sigma) in FINE and not q:
                    stores[(e, sigma, "fine")] = build_stores(rec.out, e, sigma, q, fine=True)
            fine = stores.get((e, sigma, "fine"))
            rows[name] = case_rows(name, opts, done, progress, stores[(e, sigma)], fine)
            rows[name]["stores"] = stores[(e, sigma)]
            if fine:
                rows[name]["stores_fine"] = fine
            rows[name]["agreement"] = agreement(rows[name])
            _study.write_json(progress, done)
        for name, row in rows.items():
            errs = {k: v for k, v in row["one_orbit"].items() if isinstance(v, dict)}
            print(name, "one orbit:", json.dumps(errs))
            for m in (*METHODS, *EXTRA):
                if m not in row:
                    continue
                r = row[m]
                print(f"  {m:<20} chains {r['chains']:>5}  Q1 {r['q25']:.1f} "
                      f"[{r['q25_low']:.1f}, {r['q25_high']:.1f}]  median {r['median']:.1f} "
                      f"[{r['median_low']:.1f}, {r['median_high']:.1f}]  Q3 {r['q75']:.1f} "
                      f"[{r['q75_low']:.1f}, {r['q75_high']:.1f}]  "
                      f"fraction {r['fraction']:.3f}")  # fmt: skip
            rec.value(name, row)
        if a.results is not None:
            target = _study.artefact(a, a.results, f"{NAME}.json")
            if target != progress:
                target.parent.mkdir(parents=True, exist_ok=True)
                _study.write_json(target, rows)
                print(f"wrote {target}")


if __name__ == "__main__":
    main()
