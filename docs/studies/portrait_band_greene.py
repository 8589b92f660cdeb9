"""Greene's residue test of single half-integer bands to a chosen period (no bisection).

    python docs/studies/portrait_band_greene.py --sigma 0.2 --qmax 34 --bands 1116.0 1116.5

2006 HY51 (e = 0.9684).  For each spin of --bands (units n) the band between the resonances
floor(2 OMEGA)/2 and that + 1/2 is tested with `spinmodel.portrait.islands.band_circles`
(both noble rotation numbers, convergent periods 3..QMAX, compiled engine, finite-difference
Jacobians): one line per noble with the residue of every convergent, the verdict, and the
spin range of the longest orbit found.  `find_barrier` bisects with the same test but
assumes the verdicts are monotonic in spin; this script tests the bands one by one, so a
circle that exists below a broken one shows up.  The last line, ``BARRIER sigma omega err
omega_low omega_high``, is `find_barrier`'s rule applied to the bands given: the lowest band
with an existing noble circle that lies above a band without one; omega_high is the lowest
spin on that circle's longest orbit, omega_low the highest spin on the orbits of the band
just below it (given in the list), omega their midpoint and err half their distance.
Recorded: ``barrier`` and ``barrier_err`` (n), and each band's verdicts.
"""

from __future__ import annotations

import math
import time

import _study

NAME = "portrait_band_greene"


def run(*, sigma: float, qmax: int, bands: list[float]) -> dict:
    """Greene's test of the half-integer bands containing ``bands`` (n) up to period ``qmax``.

    Returns
    -------
    dict with ``bands`` (per band: lower edge, verdicts per noble), ``nobles`` (per band and
    noble rotation number: verdict, residue per convergent period, spin range in n) and,
    when two adjacent bands of the list bracket it, ``barrier``, ``barrier_err``,
    ``omega_low`` and ``omega_high`` (n).
    """
    from spinmodel import SpinModel
    from spinmodel.portrait import islands as I

    pm = I.spin_map(SpinModel(0.9684, sigma), jacobian="fd")
    t0 = time.time()
    tested = {}
    res: dict = {"bands": {}}
    for w in bands:
        m = int(math.floor(2 * w))
        bt = I.band_circles(pm, m, qmax=qmax)
        tested[m] = bt
        res["bands"][f"{m / 2:g}"] = [t.verdict for t in bt.tests]
        nobles = res.setdefault("nobles", {}).setdefault(f"{m / 2:g}", {})
        for t in bt.tests:
            lo, hi = bt.omega_range(t)
            nobles[f"{t.nu:.4f}"] = {
                "verdict": t.verdict,
                "residue": {str(q): float(r) for q, r in zip(t.q, t.residue, strict=True)},
                "omega_low": float(lo),
                "omega_high": float(hi),
            }
            rs = ", ".join(f"{q}:{r:+.4f}" for q, r in zip(t.q, t.residue, strict=True))
            print(
                f"[{time.time() - t0:5.0f}s] sigma {sigma} band {m / 2:g}-{(m + 1) / 2:g} n "
                f"nu={t.nu:.4f} {t.verdict:9s} spin {lo:.3f}-{hi:.3f} n  R(q) = {rs}",
                flush=True,
            )
    ms = sorted(tested)
    for below, top in zip(ms[:-1], ms[1:], strict=True):
        if tested[top].exists and not tested[below].exists and top == below + 1:
            w_high = min(tested[top].omega_range(t)[0] for t in tested[top].tests if t.exists)
            highs = [tested[below].omega_range(t)[1] for t in tested[below].tests]
            w_low = max(h for h in highs if math.isfinite(h))
            res["barrier"], res["barrier_err"] = (w_low + w_high) / 2, (w_high - w_low) / 2
            res["omega_low"], res["omega_high"] = w_low, w_high
            print(
                f"BARRIER {sigma} {(w_low + w_high) / 2:.4f} {(w_high - w_low) / 2:.4f} "
                f"{w_low:.4f} {w_high:.4f}",
                flush=True,
            )
            break
    else:
        print("BARRIER not bracketed by two adjacent bands of the list", flush=True)
    return res


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="qmax 5, the first two bands")
    p.add_argument("--sigma", type=float, required=True)
    p.add_argument("--qmax", type=_study.positive(), required=True, help="largest period")
    p.add_argument("--bands", type=float, nargs="+", required=True, help="spins (n), one per band")
    a = _study.parse(p, argv)
    with _study.Record(NAME, a) as rec:
        r = run(
            sigma=a.sigma,
            qmax=min(a.qmax, 5) if a.quick else a.qmax,
            bands=a.bands[:2] if a.quick else a.bands,
        )
        rec.value("bands", r["bands"])
        if "barrier" in r:
            rec.value("barrier", r["barrier"], "n")
            rec.value("barrier_err", r["barrier_err"], "n")
            rec.value("omega_low", r["omega_low"], "n")
            rec.value("omega_high", r["omega_high"], "n")
        # per band and noble: verdict, Greene's residue at each convergent q, spin range (n)
        rec.value("nobles", r["nobles"])


if __name__ == "__main__":
    main()
