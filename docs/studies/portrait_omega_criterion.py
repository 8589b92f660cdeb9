# ruff: noqa: E501, B905
"""Omega < n/pi against the Jacobian where the standard-map reduction could fail.

    python docs/studies/portrait_omega_criterion.py

Symmetric period-1 points (resonance.scan_fixed_points, fast refinement) and the paper's
Omega at low spin (12-14.5 n), sigma = 0.4 (1032-1046 n), e = 0.9 (Omega scan, then
124-140 n) and e = 0.99 (Omega scan).
"""

import math
import time

import _study
import numpy as np

from spinmodel import SpinModel
from spinmodel import resonance as res


def run(e, sig, lo, hi, step=0.01):
    t = time.time()
    m = SpinModel(e, sig)
    pts = res.scan_fixed_points(m, lo, hi, refine="fast", island=False, step=step)
    ag = res.criterion_agreement(pts)
    rest = [p for p in pts if p.restoring]
    print(
        f"e={e} sigma={sig} band {lo}-{hi}: {len(pts)} points, {len(rest)} restoring, agreement {ag}",
        flush=True,
    )
    for p in rest:
        print(
            f"   omega={p.omega:.5f} theta={p.theta:.4f} tr={p.stability.trace:+.4f} {p.kind} Omega={p.Omega:.4f} 4piOmega={4 * math.pi * p.Omega:.4f} 2-4piOmega={2 - 4 * math.pi * p.Omega:+.4f} crit={p.paper_criterion}",
            flush=True,
        )
    print("  time", time.time() - t, flush=True)
    return summary(pts)


def summary(pts) -> dict:
    """Counts, agreement, tr - (2 - 4 pi Omega) over the restoring roots, the roots
    (omega order) and where tr and Omega cross their limits (adjacent roots, and the linear
    interpolation between them)."""
    rest = sorted((p for p in pts if p.restoring), key=lambda p: p.omega)
    red = [p.stability.trace - (2 - 4 * math.pi * p.Omega) for p in rest]
    out = {
        "count": len(pts),
        "restoring": len(rest),
        "agreement": list(res.criterion_agreement(pts)),
        "reduction_abs_min": float(min(abs(r) for r in red)) if red else math.nan,
        "reduction_abs_max": float(max(abs(r) for r in red)) if red else math.nan,
        "roots": [
            {
                "omega": p.omega,
                "theta": p.theta,
                "trace": float(p.stability.trace),
                "kind": p.kind,
                "Omega": float(p.Omega),
                "two_minus_4pi_Omega": float(2 - 4 * math.pi * p.Omega),
                "criterion": bool(p.paper_criterion),
            }
            for p in rest
        ],
    }
    for a, b in zip(rest, rest[1:]):
        ta, tb = a.stability.trace, b.stability.trace
        if (ta + 2) * (tb + 2) < 0:
            out["trace_limit"] = {
                "below": {"omega": a.omega, "trace": float(ta)},
                "above": {"omega": b.omega, "trace": float(tb)},
                "interpolated": a.omega + (b.omega - a.omega) * (-2 - ta) / (tb - ta),
            }
        c = 1 / math.pi
        if (a.Omega - c) * (b.Omega - c) < 0:
            out["Omega_limit"] = {
                "below": {"omega": a.omega, "Omega": float(a.Omega)},
                "above": {"omega": b.omega, "Omega": float(b.Omega)},
                "interpolated": a.omega + (b.omega - a.omega) * (c - a.Omega) / (b.Omega - a.Omega),
            }
    return out


def study(quick: bool = False) -> dict:
    """The four cases of the docstring (``quick``: the first band only); their summaries."""
    out = {"low_spin": run(0.9684, 0.2, 12.0, 14.5 if not quick else 12.5)}
    if quick:
        return out
    out["sigma04"] = run(0.9684, 0.4, 1032, 1046)
    m = SpinModel(0.9, 0.2)
    w = np.arange(20, 801, 20.0)
    A0 = res.update_amplitude(m, np.zeros_like(w), w)
    A1 = res.update_amplitude(m, np.full_like(w, math.pi / 2), w)
    print("e=0.9 Omega(theta=0):", dict(zip(w.tolist(), np.round(A0, 3).tolist())), flush=True)
    print("e=0.9 Omega(theta=pi/2):", dict(zip(w.tolist(), np.round(A1, 3).tolist())), flush=True)
    out.update(_other_e())
    return out


def _other_e() -> dict:
    import math

    import numpy as np

    from spinmodel import SpinModel
    from spinmodel import resonance as res

    out = {}
    for e, sig, lo, hi in ((0.9, 0.2, 124, 140), (0.99, 0.2, None, None)):
        m = SpinModel(e, sig)
        if lo is None:
            import numpy as np

            w = np.array([500.0, 1000, 2000, 3000, 4000, 5000, 6000])
            amp = res.update_amplitude(m, np.zeros_like(w), w)
            print("e=0.99 Omega:", dict(zip(w.tolist(), np.round(amp, 4).tolist())), flush=True)
            out["e099"] = {"omega": w.tolist(), "Omega": [float(x) for x in amp]}
            continue
        pts = res.scan_fixed_points(m, lo, hi, refine="fast", island=False)
        rest = [p for p in pts if p.restoring]
        print(
            f"e={e} sigma={sig} band {lo}-{hi}: {len(pts)} points, {len(rest)} restoring, agreement {res.criterion_agreement(pts)}",
            flush=True,
        )
        for p in rest:
            print(
                f"   omega={p.omega:.5f} theta={p.theta:.4f} tr={p.stability.trace:+.5f} {p.kind} Omega={p.Omega:.5f} 2-4piOmega={2 - 4 * math.pi * p.Omega:+.5f} crit={p.paper_criterion}",
                flush=True,
            )
        out["e09"] = summary(pts)
    return out


NAME = "portrait_omega_criterion"


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="the low-spin band 12-12.5 n only")
    a = _study.parse(p, argv)
    with _study.Record(NAME, a) as rec:
        for k, v in study(a.quick).items():
            rec.value(k, v)


if __name__ == "__main__":
    main()
