"""Sea fraction by spin band, sea edges and the uniform-measure prediction from a chaos map.

    python docs/studies/chaos_bands.py --chaos CHAOS.nc --barrier 1113 --barrier-err 7 \
        [--lower LOWER --lower-err LOWER_ERR]

CHAOS.nc from docs/studies/chaos_map_run.py (workflow rule chaos_map_s02); --barrier and
--barrier-err the upper edge of the sea (n).  Prints, per band, the mean sea fraction of
its lines at MEGNO thresholds 3, 5 and 10 and the regular (non-chaotic) area
(1 - fraction) pi domega in rad n; the lines where the sea fraction first reaches 0 below
and above 500 n; then the predicted stationary quantiles for the sea between LOWER
(default: the lower zero line) and BARRIER, and for its prograde part between 0 n and
BARRIER.
"""

from __future__ import annotations

from pathlib import Path

import _study
import numpy as np

NAME = "chaos_bands"

BANDS = (
    -500,
    -400,
    -300,
    -200,
    -100,
    0,
    100,
    300,
    500,
    700,
    900,
    1000,
    1050,
    1100,
    1150,
    1200,
    1300,
)


def run(
    *,
    chaos: Path,
    barrier: float,
    barrier_err: float,
    lower: float | None = None,
    lower_err: float | None = None,
) -> dict:
    """Band table, sea edges and the uniform-measure predictions (n) of the map ``chaos``."""
    import xarray as xr

    from spinmodel.portrait.chaos import sea_fraction
    from spinmodel.portrait.measure import predict, sea_edges

    ds = xr.open_dataset(chaos)
    berr = barrier_err
    res = {}
    w = ds.omega.values
    dw = float(np.diff(w).mean())
    print(
        f"{chaos}: {w.size} lines {w[0]:g}..{w[-1]:g} n (step {dw:.3f} n), "
        f"{ds.sizes['theta']} theta cells, {ds.attrs['orbits']} orbits, "
        f"threshold {ds.attrs['megno_threshold']}, sigma {ds.attrs['sigma']}"
    )
    fr = {t: sea_fraction(ds.megno.values, t) for t in (3.0, 5.0, 10.0)}
    print(
        f"{'band (n)':>14} {'lines':>5} {'f(3)':>6} {'f(5)':>6} {'f(10)':>6} "
        f"{'regular area (rad n)':>21}"
    )
    res["bands"] = []  # the band table, one row per band with lines
    for a, b in zip(BANDS[:-1], BANDS[1:], strict=True):
        sel = (w >= a) & (w < b)
        if not sel.any():
            continue
        f = {t: float(np.nanmean(v[sel])) for t, v in fr.items()}
        area = (1 - f[5.0]) * np.pi * (b - a)
        res["bands"].append(
            {"lo": a, "hi": b, "lines": int(sel.sum()), "f3": f[3.0], "f5": f[5.0]}
            | {"f10": f[10.0], "regular_area": float(area)}
        )
        print(
            f"{a:6d}..{b:6d} {sel.sum():5d} {f[3.0]:6.3f} {f[5.0]:6.3f} {f[10.0]:6.3f} {area:21.1f}"
        )
    lo_edge, hi_edge = sea_edges(ds, 500.0)
    print(f"first line with no chaotic cell below 500 n: {lo_edge:.2f} n; above: {hi_edge:.2f} n")
    res["edge_below"], res["edge_above"] = float(lo_edge), float(hi_edge)
    lower = lo_edge if lower is None else lower
    lerr = dw if lower_err is None else lower_err
    for name, lo, le in (("whole sea", lower, lerr), ("prograde part", 0.0, 0.0)):
        p = predict(ds, lo, barrier, omega_low_err=le, omega_high_err=berr)
        res[name.replace(" ", "_")] = {
            "probs": list(p.probs),
            "values": list(p.values),
            "err_total": list(p.err_total),
        }
        if 0.5 in p.probs:
            k = list(p.probs).index(0.5)
            res[name.replace(" ", "_")].update(median=p.values[k], median_err=p.err_total[k])
        print(f"\nuniform measure on the {name}, {lo:g} (+-{le:g}) .. {barrier:g} (+-{berr:g}) n:")
        print(p.table())
        sel = (w >= lo) & (w <= barrier)
        f5 = fr[5.0]
        neg = np.trapezoid(f5[sel & (w <= 0)], w[sel & (w <= 0)])
        share = neg / np.trapezoid(f5[sel], w[sel])
        print(f"predicted fraction of orbits at retrograde spin: {share:.3f}")
        res[name.replace(" ", "_")]["share_retrograde"] = float(share)
    return res


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__)
    p.add_argument("--chaos", type=Path, required=True, help="chaos map netCDF")
    p.add_argument("--barrier", type=float, required=True, help="upper edge of the sea (n)")
    p.add_argument("--barrier-err", type=float, required=True, help="its uncertainty (n)")
    p.add_argument("--lower", type=float, default=None, help="lower edge (n; default: map's)")
    p.add_argument("--lower-err", type=float, default=None, help="its uncertainty (n)")
    a = _study.parse(p, argv)
    _study.need(a.chaos, "docs/studies/chaos_map_run.py (workflow rule chaos_map_s02)")
    with _study.Record(NAME, a) as rec:
        r = run(
            chaos=a.chaos,
            barrier=a.barrier,
            barrier_err=a.barrier_err,
            lower=a.lower,
            lower_err=a.lower_err,
        )
        for k, v in r.items():
            rec.value(k, v)


if __name__ == "__main__":
    main()
