"""Time to fission: exact walks against theta-star surrogate walks and a random-phase chain.

    python docs/studies/breakup_surrogate_times.py --case e0.9_s0.4_up --chains 2000 \
        [--fission DIR] [--out OUT_DIR]

(--case e0.95_s0.2_up, e0.9_s0.4_up or e0.9_s0.2_up; --fission: the folder holding
fission_<CASE>.json of docs/studies/breakup_fission_times.py and the exact_<CASE>_seed*/
of breakup_exact_more.py, default workflow/out/breakup_fission_times; OUT_DIR default
workflow/out/breakup_surrogate_times.)

For the case of docs/studies/breakup_fission_times.py (same e, sigma, start spin, fission
spin, orbit cap; start angles uniform in [0, pi)) this

1. builds a theta-star store over [omega_min, omega_max] (below the retrograde barrier up
   to the fission spin) with `spinmodel.grid.GridBuild` at OUT_DIR/ts_<CASE>.nc, the same as
   ``spinmodel grid --kind theta-star --e E --sigma S --omega-min .. --omega-max ..
   --omega-step .. --theta-points 31 --workers 1 -o OUT_DIR/ts_<CASE>.nc``, and checks it
   against the exact map at 200 random off-node points (`spinmodel.check.check_store`, i.e.
   ``spinmodel grid --check OUT_DIR/ts_<CASE>.nc``);
2. runs CHAINS theta-star walks to fission on it (`spinmodel.walk.run_ensemble`, method
   theta-star, bicubic, capture detector off: the same as ``spinmodel walk --method
   theta-star --surrogate OUT_DIR/ts_<CASE>.nc --e E --sigma S --omega0-min W0
   --omega0-max W0 --chains CHAINS --orbits CAP --n-stuck CAP+1`` with the fission spin);
   these keep the phase correlations of the exact map (to the store's accuracy);
3. runs CHAINS random-phase chains: omega' = omega + d_omega(theta*, omega) with theta*
   drawn uniform afresh every orbit from the same store: the discrete-kick Markov chain
   with the exact one-orbit kick distribution P(d | omega) and no phase memory;
4. pools the exact walks (OUT_DIR/fission_<CASE>.json, seed 1, and
   OUT_DIR/exact_<CASE>_seed*/ from docs/studies/breakup_exact_more.py) and compares every
   method pairwise: mean (bootstrap 95 %), quartiles (binomial order-statistic 95 %),
   the bootstrap 95 % interval of the ratio of means, and the two-sample Kolmogorov-Smirnov
   p-value. Writes OUT_DIR/surrogate_<CASE>.json; reruns reuse the store and the walks.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import _study
import numpy as np

NAME = "breakup_surrogate_times"

STORES = {
    # case: (omega_min, omega_max, omega_step) in n; below the retrograde barrier, up to
    # the fission spin (a chain evaluates the store only below it)
    "e0.95_s0.2_up": (-140.0, 320.0, 0.25),
    "e0.9_s0.4_up": (-45.0, 72.0, 0.1),
    "e0.9_s0.2_up": (-35.0, 67.0, 0.1),
}
THETA_POINTS = 31


def exact_times(out: Path, case: str, more: list[Path] = ()) -> tuple[np.ndarray, list[str]]:
    """Pooled exact first-passage times and where they came from."""
    first = json.loads((out / f"fission_{case}.json").read_text())
    parts = [np.array(first["walk_times"], dtype=float)]
    src = [f"fission_{case}.json (seed 1, {len(first['walk_times'])} chains)"]
    folders = sorted(out.glob(f"exact_{case}_seed*"))
    for m in more or ():
        folders += sorted(Path(m).glob(f"exact_{case}_seed*"))
    for folder in folders:
        p = json.loads((folder / "params.json").read_text())
        got = []
        for f in sorted(folder.glob("chunk_*.json")):
            got += json.loads(f.read_text())
        if got:
            parts.append(np.array(got, dtype=float))
            src.append(f"{folder.name} ({len(got)} of {p['n']} chains)")
    return np.concatenate(parts), src


def build_store(out: Path, case: str, e: float, sigma: float, coarse: bool = False) -> Path:
    """The case's theta-star store (``coarse``: 1 n x 9 angles, for the quick run)."""
    from spinmodel.executor import SerialExecutor
    from spinmodel.grid import GridBuild, GridSpec

    lo, hi, step = STORES[case]
    pts = THETA_POINTS
    if coarse:
        step, pts = 1.0, 9
    path = out / f"ts_{case}.nc"
    spec = GridSpec(
        kind="theta-star",
        e=e,
        sigma=sigma,
        omega_min=lo,
        omega_max=hi,
        omega_step=step,
        theta_points=pts,
    )
    GridBuild(spec, path, block_rows=64).run(SerialExecutor())
    return path


def check(path: Path) -> dict:
    from spinmodel.check import check_store

    res = check_store(path, samples=200, seed=0)
    out = {}
    for k in range(res.sizes["case"]):
        key = f"{str(res.variable.values[k])}/{str(res.method.values[k])}"
        out[key] = {
            "max": float(res.max_error.values[k]),
            "p99": float(res.p99_error.values[k]),
            "median": float(res.median_error.values[k]),
        }
    exact = res["exact_d_omega"].values
    out["rms_exact_d_omega"] = float(np.sqrt(np.mean(exact**2)))
    return out


def theta_star_walks(path, e, sigma, omega0, wf, chains, cap, seed=7):
    from spinmodel.surrogate import Surrogate
    from spinmodel.walk import CaptureDetector, WalkSpec, run_ensemble

    sur = Surrogate(path, method="bicubic")
    spec = WalkSpec(
        method="theta-star",
        e=e,
        sigma=sigma,
        chains=chains,
        orbits=cap,
        seed=seed,
        record_every=cap,
        omega0_min=omega0,
        omega0_max=omega0,
        threshold=1e9,
        fission_omega=wf,
        detector=CaptureDetector(n_stuck=cap + 1),
        interpolation="bicubic",
    )
    ds = run_ensemble(spec, sur)
    fo = ds.fission_orbit.values.astype(float)
    reason = ds.stop_reason.values
    t = np.where(fo >= 0, fo, math.inf)
    return t, {int(r): int(np.sum(reason == r)) for r in np.unique(reason)}


def random_phase_chain(path, omega0, wf, chains, cap, seed=11):
    """omega' = omega + d_omega(theta*, omega), theta* uniform afresh each orbit."""
    from spinmodel.surrogate import Surrogate

    sur = Surrogate(path, method="bicubic", outside="nan")
    rng = np.random.default_rng(seed)
    w = np.full(chains, float(omega0))
    t = np.full(chains, math.inf)
    alive = np.ones(chains, dtype=bool)
    left = 0
    for orbit in range(1, cap + 1):
        idx = np.flatnonzero(alive)
        if idx.size == 0:
            break
        d = sur.d_omega(rng.uniform(0.0, math.pi, idx.size), w[idx])
        bad = ~np.isfinite(d)
        if bad.any():  # left the store (below the retrograde barrier): not a fission
            left += int(bad.sum())
            alive[idx[bad]] = False
        w[idx] += np.where(bad, 0.0, d)
        hit = (~bad) & (np.abs(w[idx]) >= wf)
        t[idx[hit]] = orbit
        alive[idx[hit]] = False
    return t, left


def summary(t: np.ndarray, n_boot: int = 4000, seed: int = 1) -> dict:
    from scipy.stats import binom

    n = t.size
    out = {"n": int(n), "censored": int(np.sum(~np.isfinite(t)))}
    srt = np.sort(t)
    qs = []
    for q in (0.25, 0.5, 0.75):
        lo = int(binom.ppf(0.025, n, q)) - 1
        hi = int(binom.ppf(0.975, n, q))
        qs.append([float(np.quantile(srt, q)), float(srt[max(lo, 0)]), float(srt[min(hi, n - 1)])])
    out["quartiles"] = qs
    # mean of the chains that reached fission within the cap (all of them when none is
    # censored; the same cap for every method, so the same conditioning)
    f = t[np.isfinite(t)]
    rng = np.random.default_rng(seed)
    boots = rng.choice(f, size=(n_boot, f.size), replace=True).mean(axis=1)
    out["mean_finished"] = [float(f.mean()), *map(float, np.quantile(boots, [0.025, 0.975]))]
    if out["censored"] == 0:
        out["mean"] = out["mean_finished"]
    return out


def compare(a: np.ndarray, b: np.ndarray, n_boot: int = 4000, seed: int = 2) -> dict:
    """Ratio of means mean(a)/mean(b) with its bootstrap 95 % interval, and the KS test."""
    from scipy.stats import ks_2samp

    rng = np.random.default_rng(seed)
    ra = rng.choice(a, size=(n_boot, a.size)).mean(axis=1)
    rb = rng.choice(b, size=(n_boot, b.size)).mean(axis=1)
    r = ra / rb
    ks = ks_2samp(a, b)
    return {
        "ratio_of_means": [float(a.mean() / b.mean()), *map(float, np.quantile(r, [0.025, 0.975]))],
        "ks_statistic": float(ks.statistic),
        "ks_pvalue": float(ks.pvalue),
    }


def run(
    *,
    case: str,
    chains: int,
    fission: Path,
    out: Path,
    more: list[Path] = (),
    coarse: bool = False,
    seeds: int = 1,
) -> dict:
    """Steps 1-4 above for ``case``; returns (and writes OUT/surrogate_<CASE>.json) the record.

    ``seeds`` > 1: also the theta-star walks from seeds 8 .. 6 + seeds (``seed_spread``: each
    run's mean, their spread, and the pooled runs against the exact walks). The map is
    chaotic (K_eff > 100), so a change of the store at rounding level (e.g. an engine
    change of 1e-12 n) gives a new, independent sample of walks: one run's KS p is one
    draw, and the spread of the run means says how far the next draw may move.
    """
    out.mkdir(parents=True, exist_ok=True)
    first = json.loads((fission / f"fission_{case}.json").read_text())
    e, sigma = first["e"], first["sigma"]
    omega0, wf, cap = first["omega0"], first["omega_fission"], first["walk_cap"]
    res_path = out / f"surrogate_{case}.json"
    res = json.loads(res_path.read_text()) if res_path.exists() else {}
    store = build_store(out, case, e, sigma, coarse)
    if "check" not in res:
        res["check"] = check(store)
        res_path.write_text(json.dumps(res, indent=1))
    if res.get("chains") != chains:
        ts, reasons = theta_star_walks(store, e, sigma, omega0, wf, chains, cap)
        rp, left = random_phase_chain(store, omega0, wf, chains, cap)
        res.update(
            chains=chains,
            theta_star_times=[float(x) for x in ts],
            theta_star_stop_reasons=reasons,
            random_phase_times=[float(x) for x in rp],
            random_phase_left_store=left,
        )
    res.update(e=e, sigma=sigma, omega0=omega0, omega_fission=wf, cap=cap, store=str(store))
    ex, src = exact_times(fission, case, more)
    ts = np.array(res["theta_star_times"])
    rp = np.array(res["random_phase_times"])
    res["exact_sources"] = src
    res["summary"] = {"exact": summary(ex), "theta_star": summary(ts), "random_phase": summary(rp)}
    fin = {
        k: v[np.isfinite(v)] for k, v in (("exact", ex), ("theta_star", ts), ("random_phase", rp))
    }
    res["compare"] = {
        "theta_star/exact": compare(fin["theta_star"], fin["exact"]),
        "random_phase/exact": compare(fin["random_phase"], fin["exact"]),
        "random_phase/theta_star": compare(fin["random_phase"], fin["theta_star"]),
    }
    if seeds > 1:
        runs = res.setdefault("seed_runs", {})
        for sd in range(8, 7 + seeds):
            if str(sd) not in runs:
                t_sd, _ = theta_star_walks(store, e, sigma, omega0, wf, chains, cap, seed=sd)
                runs[str(sd)] = [float(x) for x in t_sd]
                res_path.write_text(json.dumps(res, indent=1))
        pooled = [ts] + [np.array(runs[str(sd)]) for sd in range(8, 7 + seeds)]
        means = [float(np.mean(t[np.isfinite(t)])) for t in pooled]
        allt = np.concatenate(pooled)
        res["seed_spread"] = {
            "runs": len(pooled),
            "chains_per_run": chains,
            "run_means": means,
            "run_mean_sd": float(np.std(means, ddof=1)),
            "pooled": summary(allt),
            "pooled/exact": compare(allt[np.isfinite(allt)], fin["exact"]),
        }
    res_path.write_text(json.dumps(res, indent=1))
    print(f"{case}: e {e}, sigma {sigma}, start {omega0} n, fission {wf:.4f} n, cap {cap}")
    print(
        "store check (|surrogate - exact|, n / rad): "
        + ", ".join(
            f"{k} max {v['max']:.2g} p99 {v['p99']:.2g}"
            for k, v in res["check"].items()
            if k.endswith("bicubic")
        )
        + f"; rms exact kick {res['check']['rms_exact_d_omega']:.3g} n"
    )
    print("exact from: " + "; ".join(src))
    for k, s in res["summary"].items():
        m = s["mean_finished"]
        mtxt = f"mean {m[0]:.4g} [{m[1]:.4g}, {m[2]:.4g}]" + (
            f" (of the {s['n'] - s['censored']} that reached fission)" if s["censored"] else ""
        )
        q = ", ".join(f"{v:.4g} [{a:.4g}, {b:.4g}]" for v, a, b in s["quartiles"])
        print(f"  {k:13s} n={s['n']:5d} censored {s['censored']}: {mtxt}; quartiles {q}")
    print(
        f"  theta-star stop reasons {res['theta_star_stop_reasons']}; random-phase chains "
        f"that left the store {res['random_phase_left_store']}"
    )
    # the diffusion from the store's exact nodes (uniform theta* grid): wall at 0 (as in
    # breakup_fission_times.py) and at the retrograde barrier
    import xarray as xr

    from spinmodel.breakup.fission import diffusion_survival, diffusion_time_from_stats

    with xr.open_dataset(store) as sds:
        w_nodes = sds.omega.values
        d_nodes = sds.d_omega.values[:, :-1]
    msq, mean_kick = (d_nodes**2).mean(axis=1), d_nodes.mean(axis=1)
    res["fokker_planck_from_store"] = {}
    for lower in (0.0, first["omega_lower"]):
        dt = diffusion_time_from_stats(w_nodes, msq, mean_kick, omega0, wf, lower)
        sv = diffusion_survival(w_nodes, msq, omega0, wf, lower, n_cells=2400)
        qs = [sv.quantile(p) for p in (0.25, 0.5, 0.75)]
        res["fokker_planck_from_store"][f"{lower:.4f}"] = {"mean": dt.mean, "quartiles": qs}
        print(
            f"  Fokker-Planck from the store's nodes, wall at {lower:.2f} n: mean {dt.mean:.4g}, "
            "quartiles " + ", ".join(f"{v:.4g}" for v in qs)
        )
    # the physical orbit: a body around the Sun whose 3 h fission spin is omega_f
    from spinmodel import bodies

    body = bodies.from_orbit(period_yr=wf * 3.0 / 24.0 / bodies.DAYS_PER_YEAR, e=e)
    assert math.isclose(body.fission_omega, wf, rel_tol=1e-9)
    res["orbit"] = {"a_au": body.a, "q_au": body.q, "period_yr": body.period_yr}
    print(
        f"  as an orbit (Sun, 3 h fission): a = {body.a:.4f} au, q = {body.q:.4f} au, "
        f"P = {body.period_yr:.5f} yr; in years:"
    )
    res["years"] = {}
    for k, s in res["summary"].items():
        m = s["mean_finished"]
        y = body.years
        res["years"][k] = {
            "mean": [y(v) for v in m],
            "quartiles": [[y(v) for v in vab] for vab in s["quartiles"]],
        }
        mtxt = f"mean {y(m[0]):.3g} [{y(m[1]):.3g}, {y(m[2]):.3g}]"
        q = ", ".join(f"{y(v):.3g} [{y(a):.3g}, {y(b):.3g}]" for v, a, b in s["quartiles"])
        print(f"  {k:13s} {mtxt}; quartiles {q} yr")
    res_path.write_text(json.dumps(res, indent=1))
    for k, c in res["compare"].items():
        r = c["ratio_of_means"]
        print(
            f"  {k}: ratio of means {r[0]:.3f} [{r[1]:.3f}, {r[2]:.3f}], KS p = "
            f"{c['ks_pvalue']:.3g} (D = {c['ks_statistic']:.3f})"
        )
    return res


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="40 chains on a 1 n x 9 store")
    p.add_argument("--case", choices=sorted(STORES), required=True)
    p.add_argument("--chains", type=_study.positive(), default=2000)
    p.add_argument(
        "--fission",
        type=Path,
        default=_study.DEFAULT_OUT / "breakup_fission_times",
        help="folder of fission_<CASE>.json (breakup_fission_times.py --out)",
    )
    p.add_argument(
        "--more",
        type=Path,
        nargs="*",
        default=None,
        help="folders of exact_<CASE>_seed*/ (breakup_exact_more.py --out; default: every "
        "workflow/out/breakup_exact_more*)",
    )
    p.add_argument(
        "--seeds",
        type=_study.positive(),
        default=1,
        help="theta-star runs from seeds 7, 8, ... (their spread and pooled times; quick: 2)",
    )
    a = _study.parse(p, argv)
    _study.need(
        a.fission / f"fission_{a.case}.json",
        f"breakup_fission_times.py --case {a.case} (workflow rule breakup_fission_times)",
    )
    with _study.Record(NAME, a) as rec:
        r = run(
            case=a.case,
            chains=min(a.chains, 40) if a.quick else a.chains,
            fission=a.fission,
            out=a.out,
            more=a.more if a.more is not None else _study.found("breakup_exact_more*", a.quick),
            coarse=a.quick,
            seeds=min(a.seeds, 2) if a.quick else a.seeds,
        )
        for k in ("summary", "compare", "orbit", "fokker_planck_from_store", "years"):
            rec.value(k, r[k])
        if "seed_spread" in r:
            rec.value("seed_spread", r["seed_spread"])


if __name__ == "__main__":
    main()
