"""Stationary spin statistics of walk ensembles against the uniform-measure prediction.

    python docs/studies/ensemble_stationary.py CHAOS.nc OMEGA_LOW OMEGA_HIGH BURN_IN \
        WALK.nc [WALK.nc ...]

CHAOS.nc is a chaos map (docs/studies/chaos_map_run.py), or - to skip the prediction
(docs/validation.md A2 gives it with its own command); OMEGA_LOW and OMEGA_HIGH the
sea's lower edge and upper barrier (n); BURN_IN the orbits dropped at the start of every
chain, or BURN_IN:UNTIL to use only the records from BURN_IN to UNTIL orbits (to compare
ensembles of different lengths over the same horizon).  Each WALK.nc is a `spinmodel
walk` output with records (``--record-every``).

Prints, per walk: chains, orbits used after burn-in, pooled 5/25/50/75/95 % quantiles of
the recorded aphelion spin with 95 % intervals from resampling whole chains and from a
moving-block bootstrap (blocks of max(2e4 orbits, 5 times the integrated
autocorrelation time printed beside it)), the fraction of retrograde records and of records above
OMEGA_HIGH, the highest spin, and chains that stopped early (captured or left the
surrogate); then the prediction of the uniform measure on the sea with its threshold /
resolution / edge uncertainties.
"""

import sys

import numpy as np
import xarray as xr

from spinmodel.portrait.measure import predict, sample_statistics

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


def analyse(path: str, burn_in: int, until: int | None = None, hi: float = np.inf) -> dict:
    ds = xr.open_dataset(path)
    every = int(ds.attrs["record_every"])
    rec = ds.omega.values
    if until is not None:
        rec = rec[:, : until // every + 1]
    k0 = burn_in // every + 1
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


def main(argv):
    lo, hi = float(argv[1]), float(argv[2])
    burn_s, _, until_s = argv[3].partition(":")
    burn = int(float(burn_s))
    until = int(float(until_s)) if until_s else None
    print(
        f"burn-in {burn} orbits, records up to {until or 'the end'}; quantiles {PROBS}; "
        f"95 % CI: chains | moving blocks (length per walk below)"
    )
    for path in argv[4:]:
        r = analyse(path, burn, until, hi)
        st = r["st"]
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
    if argv[0] == "-":
        return
    pred = predict(xr.open_dataset(argv[0]), lo, hi, probs=PROBS)
    print(f"\nuniform measure on the sea {lo:g}..{hi:g} n ({argv[0]}):")
    print(pred.table())


if __name__ == "__main__":
    main(sys.argv[1:])
