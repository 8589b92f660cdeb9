"""Capture as sticking episodes: the exact tail and what the exact budget can exclude.

    python docs/studies/sticking_power.py --walk EXACT_WALK.nc [--band-lo 472 --band-hi 1600]

EXACT_WALK.nc is a `spinmodel walk --method exact` ensemble with records every k orbits
(the long stationary ensemble of docs/validation.md).  The band (default 472-1600 n, the
band of the symplectic capture study, whose surrogate rates are quoted per 1e9 orbits in
it) defines where a capture is counted.

Prints
* exact orbits spent in the band (records in the band times k), the walk detector's
  captures (N_stuck of the file) and how many of them began at orbit 0 (starts inside an
  island, not captures from the sea);
* the 95 % upper bound on the exact capture rate per 1e9 in-band orbits (Poisson,
  -ln 0.05 = 3.00 expected events at the bound when none is seen, Garwood interval
  otherwise), and, for each surrogate rate of the band study, the probability that the
  exact budget would have seen at least one capture if the exact map captured at that
  rate (the power of the exact test against it);
* the tail of the sticking-time distribution: the authors' detector (band 2 n, tracker
  step 1e-4 rad/day per orbit) replayed on the decimated records (tracker moved k steps
  per record, so an excursion between records is missed and an episode is at most k
  orbits longer than the detector's), P(tau > t) for t = 1e3 .. 1e5 orbits, a power-law
  fit of the tail above 2e3 orbits, and the number of episodes longer than N_stuck that
  the fit predicts for this budget.
"""

import math

import _study
import numpy as np
import xarray as xr
from scipy.stats import chi2
from sticking_times import DELTA, WIDTH, episodes  # noqa: E402

#: The authors' detector length (orbits), for files whose walk ran no detector.
AUTHORS_N_STUCK = 200_000.0

#: Capture rates per 1e9 in-band orbits (472-1600 n) of the band study in docs/validation.md
#: (`python docs/studies/band_capture.py sym_450.nc OUT 8192 2e7`): (rate, lower, upper).
SURROGATE_RATES = {
    "symplectic": (8.6, 2.8, 20.1),
    "theta-star bicubic": (44.6, 29.1, 65.3),
    "theta-star linear": (169.0, 134.0, 209.0),
}


def poisson_upper(k: int, level: float = 0.95) -> float:
    """One-sided upper bound on a Poisson mean after k events."""
    return 0.5 * chi2.ppf(level, 2 * (k + 1))


def run(walk, lo: float = 472.0, hi: float = 1600.0) -> dict:
    """Exact orbits in the band [lo, hi] (n), the capture-rate bound and the sticking tail;
    returns what it prints (the values of the workflow's record)."""
    argv = [str(walk)]
    ds = xr.open_dataset(walk)
    every = int(ds.attrs["record_every"])
    rec = ds.omega.values
    inband = np.isfinite(rec) & (rec >= lo) & (rec <= hi)
    n_band = int(inband.sum()) * every
    n_all = int(np.isfinite(rec).sum()) * every
    # sticking episodes of the authors' detector replayed on the decimated records
    lengths, cens, starts = [], [], []
    for c in range(rec.shape[0]):
        w = rec[c][np.isfinite(rec[c])]
        if w.size < 3:
            continue
        for first, length, wm, censored in episodes(w, WIDTH, DELTA * every):
            if lo <= wm <= hi:
                lengths.append(length * every)
                cens.append(bool(censored))
                starts.append(first * every)
    L = np.array(lengths, float)
    C = np.array(cens, bool)
    S = np.array(starts, float)
    # the walk's own detector length; files whose walk ran no detector (n_stuck 0, e.g.
    # docs/studies/ensemble_exact.py) are judged at the authors' N_stuck, with captures
    # counted from the replayed episodes (a replayed episode is at most one record
    # spacing longer than the detector's)
    n_stuck = float(ds.attrs["n_stuck"]) or AUTHORS_N_STUCK
    if ds.attrs["n_stuck"]:
        capt = ds.captured.values.astype(bool)
        at0 = capt & (ds.capture_orbit.values == 0)
        n_capt, n_at0, how = int(capt.sum()), int(at0.sum()), "the walk's detector"
    else:
        long_ = L >= n_stuck
        n_capt, n_at0 = int(long_.sum()), int((long_ & (S == 0)).sum())
        how = "replayed episodes"
    sea_capt = n_capt - n_at0
    print(
        f"{argv[0]}: {rec.shape[0]} chains, {n_all:.3g} exact orbits recorded, "
        f"{n_band:.3g} in {lo:g}..{hi:g} n; N_stuck = {n_stuck:.0f} ({how}): "
        f"{n_capt} captured, {n_at0} of them at orbit 0"
    )
    up = poisson_upper(sea_capt) / n_band * 1e9
    out = {
        "chains": int(rec.shape[0]),
        "orbits": n_all,
        "orbits_in_band": n_band,
        "n_stuck": n_stuck,
        "captured": n_capt,
        "captured_at_orbit_0": n_at0,
        "captures_from_sea": sea_capt,
        "rate_upper_per_1e9": up,
        "surrogates": {},
    }
    print(
        f"captures from the sea: {sea_capt}; 95 % upper bound on the exact rate: "
        f"{up:.1f} per 1e9 in-band orbits"
    )
    for name, (r, rlo, rhi) in SURROGATE_RATES.items():
        p = 1 - math.exp(-r * 1e-9 * n_band)
        plo = 1 - math.exp(-rlo * 1e-9 * n_band)
        need = -math.log(0.05) / (r * 1e-9)
        # a tag names a key by a dotted path without spaces: "theta-star_bicubic"
        out["surrogates"][name.replace(" ", "_")] = {
            "rate": [r, rlo, rhi],
            "p": p,
            "p_low": plo,
            "need": need,
        }
        print(
            f"  {name:<20} rate {r:6.1f} [{rlo}, {rhi}] per 1e9: P(>= 1 exact capture) = "
            f"{p:.3f} (at its lower bound {plo:.3f}); 95 % power needs {need:.3g} in-band "
            f"orbits"
        )
    print(
        f"\nsticking episodes in the band (decimated detector, {L.size} episodes, "
        f"{int(C.sum())} still running at the end):"
    )
    out |= {"episodes": int(L.size), "running_at_end": int(C.sum()), "longer": {}}
    out["longest"] = float(L.max()) if L.size else 0.0
    for t in (1e3, 2e3, 5e3, 1e4, 2e4, 5e4, 1e5, 2e5):
        print(f"  tau > {t:8.0f}: {int((L > t).sum()):6d}  P = {(L > t).mean():.3e}")
        out["longer"][f"{t:.0f}"] = int((L > t).sum())
    tail = L[(L > 2e3) & ~C]
    if tail.size >= 5:
        # maximum-likelihood power law P(tau > t) ~ (t / t0)^-gamma above t0 = 2e3
        gamma = tail.size / np.log(tail / 2e3).sum()
        gerr = gamma / math.sqrt(tail.size)
        expect = tail.size * (n_stuck / 2e3) ** (-gamma)
        out["tail"] = {
            "gamma": gamma,
            "gamma_err": gerr,
            "episodes": int(tail.size),
            "expected_longer_than_n_stuck": expect,
            "expected_range": [
                tail.size * (n_stuck / 2e3) ** (-(gamma + gerr)),
                tail.size * (n_stuck / 2e3) ** (-(gamma - gerr)),
            ],
        }
        print(
            f"power-law tail above 2e3 orbits: gamma = {gamma:.2f} +- {gerr:.2f} "
            f"({tail.size} episodes); episodes > {n_stuck:.0e} expected in this budget: "
            f"{expect:.3g} (gamma +- 1 sigma: "
            f"{tail.size * (n_stuck / 2e3) ** (-(gamma - gerr)):.3g} .. "
            f"{tail.size * (n_stuck / 2e3) ** (-(gamma + gerr)):.3g}); longest "
            f"{L.max():.0f} orbits"
        )
    return out


NAME = "sticking_power"


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__)
    p.add_argument("--walk", required=True, help="exact walk with records (ensemble_exact.py)")
    p.add_argument("--band-lo", type=float, default=472.0, help="n")
    p.add_argument("--band-hi", type=float, default=1600.0, help="n")
    a = _study.parse(p, argv)
    _study.need(a.walk, "docs/studies/ensemble_exact.py (workflow rule ensemble_exact)")
    with _study.Record(NAME, a) as rec:
        for k, v in run(a.walk, a.band_lo, a.band_hi).items():
            rec.value(k, v)


if __name__ == "__main__":
    main()
