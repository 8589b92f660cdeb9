"""Stationary spin statistics of walk ensembles against the uniform-measure prediction.

    python docs/studies/ensemble_stationary.py [--chaos CHAOS.nc] --omega-low -360.6 \
        --omega-high 1113 --burn-in 1e5 --walks WALK.nc [WALK.nc ...]

--chaos is a chaos map (docs/studies/chaos_map_run.py; without it no prediction: docs/
validation.md A2 gives it with its own command); --omega-low and --omega-high the
sea's lower edge and upper barrier (n); --burn-in the orbits dropped at the start of every
chain, or BURN_IN:UNTIL to use only the records from BURN_IN to UNTIL orbits (to compare
ensembles of different lengths over the same horizon).  Each WALK.nc is a `spinmodel
walk` output with records (``--record-every``).

Prints, per walk: chains, orbits used after burn-in, pooled 5/25/50/75/95 % quantiles of
the recorded aphelion spin with 95 % intervals from resampling whole chains and from a
moving-block bootstrap (blocks of max(2e4 orbits, 5 times the integrated
autocorrelation time printed beside it)), the fraction of retrograde records and of records above
OMEGA_HIGH, the highest spin, and chains that stopped early (captured or left the
surrogate); then the prediction of the uniform measure on the sea with its threshold /
resolution / edge uncertainties. Recorded per walk file (values.json, key the file's name):
``q``, ``ci_chain`` and ``ci_block`` for every quantile, the median and its intervals again
under their own keys, chains, orbits, tau_orbits, block_orbits, retro, above, max and
stopped; and ``prediction`` (the five predicted quantiles) with a chaos map.
"""

from pathlib import Path

import _study
import numpy as np
import xarray as xr

from spinmodel.portrait.measure import predict, sample_statistics

NAME = "ensemble_stationary"
PROBS = (0.05, 0.25, 0.5, 0.75, 0.95)
BLOCK_ORBITS = 20_000


def autocorrelation_time(x: np.ndarray, max_lag: int) -> float:
    """Integrated autocorrelation time (records) of the chains x (chains, steps), pooled,
    with Sokal's window (first lag M with M >= 5 tau)."""
    x = x - np.nanmean(x, axis=1, keepdims=True)
    x = np.nan_to_num(x)
    var = np.mean(x * x)
    if var == 0:
        return 1.0
    tau = 1.0
    for lag in range(1, max_lag):
        rho = np.mean(x[:, lag:] * x[:, :-lag]) / var
        tau += 2.0 * rho
        if lag >= 5 * tau:
            break
    return float(tau)


def analyse(
    path: str, burn_in: int, until: int | None = None, hi: float = np.inf, quick: bool = False
) -> dict:
    ds = xr.open_dataset(path)
    every = int(ds.attrs["record_every"])
    rec = ds.omega.values
    if until is not None:
        rec = rec[:, : until // every + 1]
    k0 = burn_in // every + 1
    if k0 >= rec.shape[1] - 1:
        if not quick:
            _study.fail(
                f"--burn-in {burn_in}: {path} holds {(rec.shape[1] - 1) * every} orbits per "
                "chain; accepted: a burn-in (and UNTIL) inside the walk"
            )
        # the quick run's walks are short: drop the first eighth instead (said in the log)
        k0 = max(1, (rec.shape[1] - 1) // 8)
        print(f"--quick: {path} is shorter than the burn-in; dropping its first {k0} records")
    # thin to at most ~2000 records per chain (every >= 1 orbit): the spin's correlation
    # time is far longer than the thinned spacing, so no information is lost
    thin = max(1, (rec.shape[1] - k0) // 2000)
    x = rec[:, k0::thin]
    every *= thin
    keep = np.isfinite(x).sum(axis=1) > 0
    x = x[keep]
    tau = autocorrelation_time(x, x.shape[1] // 2)
    # blocks of at least BLOCK_ORBITS and at least 5 autocorrelation times (Sokal's rule):
    # shorter blocks cut correlated stretches apart and understate the uncertainty
    block_orbits = max(BLOCK_ORBITS, 5 * tau * every)
    block = max(1, min(int(block_orbits // every), x.shape[1] // 4))
    st = sample_statistics(x, PROBS, block=block, n_boot=200)
    stopped = int((ds.stop_reason.values != 0).sum())
    return {
        "name": f"{ds.attrs['method']} {ds.attrs.get('interpolation', '')}".strip(),
        "chains": int(x.shape[0]),
        "orbits": int(np.isfinite(x).sum()) * every,
        "st": st,
        "tau_orbits": tau * every,
        "block_orbits": block * every,
        "retro": float(np.nanmean(x < 0)),
        "above": float(np.nanmean(x > hi)),
        "max": float(np.nanmax(rec)),
        "stopped": stopped,
    }


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__)
    p.add_argument("--chaos", type=Path, default=None, help="chaos map (for the prediction)")
    p.add_argument("--omega-low", type=float, required=True, help="sea's lower edge (n)")
    p.add_argument("--omega-high", type=float, required=True, help="sea's barrier (n)")
    p.add_argument("--burn-in", required=True, help="orbits dropped, or BURN_IN:UNTIL")
    p.add_argument("--walks", type=Path, nargs="+", required=True, help="walk files")
    a = _study.parse(p, argv)
    burn_s, _, until_s = a.burn_in.partition(":")
    try:
        burn = int(float(burn_s))
        until = int(float(until_s)) if until_s else None
    except ValueError:
        _study.fail(f"--burn-in {a.burn_in!r}: ORBITS or ORBITS:UNTIL accepted")
    for w in a.walks:
        _study.need(w, "spinmodel walk or ensemble_exact.py (workflow rule ensemble_exact)")
    if a.chaos is not None:
        _study.need(a.chaos, "docs/studies/chaos_map_run.py")
    with _study.Record(NAME, a) as rec:
        for k, v in run(
            chaos=a.chaos,
            lo=a.omega_low,
            hi=a.omega_high,
            burn=burn,
            until=until,
            walks=[str(w) for w in a.walks],
            quick=bool(getattr(a, "quick", False)),
        ).items():
            rec.value(k, v)


def run(
    *, chaos, lo: float, hi: float, burn: int, until: int | None, walks: list[str], quick=False
) -> dict:
    """Quantiles (n) of every walk after burn-in and, with ``chaos``, the prediction."""
    res = {}
    print(
        f"burn-in {burn} orbits, records up to {until or 'the end'}; quantiles {PROBS}; "
        f"95 % CI: chains | moving blocks (length per walk below)"
    )
    for path in walks:
        r = analyse(path, burn, until, hi, quick)
        st = r["st"]
        res[Path(path).name] = {
            "median": st["values"][PROBS.index(0.5)],
            "median_ci_chain": list(st["ci_chain"][PROBS.index(0.5)]),
            "median_ci_block": list(st["ci_block"][PROBS.index(0.5)]),
            # every quantile of PROBS, in order, with both intervals (the docs' tables)
            "q": [float(v) for v in st["values"]],
            "ci_chain": [[float(c) for c in ci] for ci in st["ci_chain"]],
            "ci_block": [
                [float(c) for c in ci]
                for ci in (st["ci_block"] if st["ci_block"] is not None else [])
            ],
            **{k: r[k] for k in ("chains", "orbits", "tau_orbits", "block_orbits")},
            **{k: r[k] for k in ("retro", "above", "max", "stopped")},
        }
        print(
            f"\n{path}: {r['name']}, {r['chains']} chains, {r['orbits']:.3g} orbits after "
            f"burn-in, tau_int ~ {r['tau_orbits']:.3g} orbits, retrograde {r['retro']:.3f}, "
            f"above {hi:g} n {r['above']:.4f}, max {r['max']:.1f} n, stopped early {r['stopped']}, "
            f"blocks of {r['block_orbits']:.3g} orbits"
        )
        for i, p in enumerate(PROBS):
            c, b = st["ci_chain"][i], st["ci_block"][i]
            print(
                f"  q{p:4.2f} {st['values'][i]:8.1f} n  [{c[0]:7.1f}, {c[1]:7.1f}] | "
                f"[{b[0]:7.1f}, {b[1]:7.1f}]"
            )
    if chaos is None:
        return res
    pred = predict(xr.open_dataset(chaos), lo, hi, probs=PROBS)
    print(f"\nuniform measure on the sea {lo:g}..{hi:g} n ({chaos}):")
    print(pred.table())
    res["prediction_median"] = pred.values[PROBS.index(0.5)]
    res["prediction"] = [float(v) for v in pred.values]
    return res


if __name__ == "__main__":
    main()
