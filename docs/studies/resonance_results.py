"""The numbers of docs/resonance.md's "Results for 2006 HY51" (e = 0.9684, sigma = 0.2).

    python docs/studies/resonance_results.py [--quick]

The same library calls as the page's commands, in one run:

* ``spinmodel resonance find``: the paper's endpoint refined by the CasADi Newton (the
  fixed point, its monodromy, trace, eigenvalues, residue, rotation number, Omega, island
  half-width with N = 400); ``find --period 2`` from the same guess; the tr > 2 partner on
  theta = 0 from (0, 966.5 n);
* ``spinmodel resonance verify``: 400 CVODES orbits from the paper's start (band, largest
  theta offset, circulations);
* ``spinmodel resonance scan --omega-min 900 --omega-max 1100 --integrator engine --no-island``:
  counts, the lowest elliptic point, criterion agreement on the restoring roots, the rows
  of the table "Along the restoring roots", the largest residual and |det - 1|;
* ``spinmodel resonance scan`` (955-975 n, CasADi refinement, islands with N = 100): the
  same points against the fast scan, residuals, agreement, island half-widths, rotation
  numbers.

Wall times of each part are recorded (``seconds``). About 8 min of one quiet core (find
13 s, verify 93 s, the fast scan 228 s, the CasADi scan 150 s, docs/resonance.md).
``--quick``: the scans over 962.8-964.2 n and 40 verification orbits.
"""

from __future__ import annotations

import math
import time

import _study
import numpy as np

NAME = "resonance_results"
TABLE_OMEGAS = (900.5, 950.0, 963.0, 963.5, 1000.0, 1050.0, 1099.0)


def _point(fp) -> dict:
    st = fp.stability
    m = np.asarray(fp.monodromy, dtype=float)
    ev = np.linalg.eigvals(m)
    return {
        "theta": fp.theta,
        "omega": fp.omega,
        "half_turns": int(fp.half_turns),
        "period": int(fp.period),
        "iterations": int(fp.iterations),
        "residual": float(fp.residual),
        "monodromy": m.tolist(),
        "det_minus_1": float(abs(np.linalg.det(m) - 1.0)),
        "trace": float(st.trace),
        "eig_re": float(ev[0].real),
        "eig_im": float(abs(ev[0].imag)),
        "multiplier": float(np.max(np.abs(ev))),
        "residue": float(st.residue),
        "rotation_number": float(st.rotation_number),
        "kind": st.kind,
        "Omega": float(fp.Omega),
        "island": float(fp.island),
    }


def _restoring(points):
    return [p for p in points if p.restoring]


def _nearest(points, omega):
    return min(points, key=lambda p: abs(p.omega - omega))


def scan_summary(points) -> dict:
    """Counts, the lowest elliptic point and the criterion's agreement of a scan."""
    from spinmodel import resonance as res

    rest = _restoring(points)
    ell = [p for p in points if p.kind == "elliptic"]
    agree, total = res.criterion_agreement(points)
    mono = [np.asarray(p.monodromy, dtype=float) for p in points]
    return {
        "count": len(points),
        "restoring": len(rest),
        "other": len(points) - len(rest),
        "other_hyperbolic": sum(p.kind == "hyperbolic" for p in points if not p.restoring),
        "elliptic": len(ell),
        "lowest_elliptic": min(p.omega for p in ell) if ell else math.nan,
        "agreement": [int(agree), int(total)],
        "max_residual": max(float(p.residual) for p in points),
        "max_det_minus_1": max(float(abs(np.linalg.det(m) - 1.0)) for m in mono),
        "max_iterations": max(int(p.iterations) for p in points),
    }


def run(*, band=(900.0, 1100.0), sub=(955.0, 975.0), orbits: int = 400) -> dict:
    """Every number of the results section; see the module docstring."""
    from spinmodel import SpinModel
    from spinmodel import resonance as res

    m = SpinModel(0.9684, 0.2)
    out: dict = {"seconds": {}}

    t0 = time.perf_counter()
    fp = res.find_fixed_point(m)
    out["seconds"]["find"] = time.perf_counter() - t0
    out["find"] = _point(fp)
    print(f"find: {out['find']}")
    t0 = time.perf_counter()
    out["find_period2"] = _point(res.find_fixed_point(m, period=2))
    out["seconds"]["find_period2"] = time.perf_counter() - t0
    print(f"find --period 2: {out['find_period2']}")
    out["partner"] = _point(res.find_fixed_point(m, 0.0, 966.5))
    print(f"partner on theta = 0: {out['partner']}")

    t0 = time.perf_counter()
    a = res.verify_orbit(m, orbits=orbits, fixed_point=fp).attrs
    out["seconds"]["verify"] = time.perf_counter() - t0
    out["verify"] = {
        k: float(a[k])
        for k in ("omega_min", "omega_max", "d_theta_max", "circulations", "mean_rotation")
    }
    out["verify"]["band"] = out["verify"]["omega_max"] - out["verify"]["omega_min"]
    print(f"verify: {out['verify']}")

    t0 = time.perf_counter()
    fast = res.scan_fixed_points(m, *band, refine="fast", island=False)
    out["seconds"]["scan_fast"] = time.perf_counter() - t0
    out["scan_fast"] = scan_summary(fast)
    rest = _restoring(fast)
    other = [p for p in fast if not p.restoring]
    rows = {}
    for w in TABLE_OMEGAS:
        if not band[0] <= w <= band[1]:
            continue
        p = _nearest(rest, w)
        q = _nearest(other, p.omega)
        rows[f"{w:g}".replace(".", "_")] = {
            "omega": p.omega,
            "trace": float(p.stability.trace),
            "Omega": float(p.Omega),
            "partner_trace": float(q.stability.trace),
            "reduction": float(p.stability.trace - (2.0 - 4.0 * math.pi * p.Omega)),
        }
    out["scan_fast"]["rows"] = rows
    print(f"scan {band} fast: {out['scan_fast']}")

    t0 = time.perf_counter()
    cas = res.scan_fixed_points(m, *sub)
    out["seconds"]["scan_casadi"] = time.perf_counter() - t0
    s = scan_summary(cas)
    in_sub = [p for p in fast if sub[0] <= p.omega <= sub[1]]
    pairs = [(p, _nearest(in_sub, p.omega)) for p in cas] if in_sub else []
    s["same_classes"] = bool(pairs) and all(p.kind == q.kind for p, q in pairs)
    s["fast_count"] = len(in_sub)
    s["max_omega_diff"] = max((abs(p.omega - q.omega) for p, q in pairs), default=math.nan)
    s["max_trace_diff"] = max(
        (abs(p.stability.trace - q.stability.trace) for p, q in pairs), default=math.nan
    )
    isl = [p.island for p in cas if p.kind == "elliptic" and np.isfinite(p.island)]
    s["island_min"], s["island_max"] = (min(isl), max(isl)) if isl else (math.nan, math.nan)
    ell = sorted((p for p in cas if p.kind == "elliptic" and p.restoring), key=lambda p: p.omega)
    s["rotation_first"] = float(ell[0].stability.rotation_number) if ell else math.nan
    s["rotation_last"] = float(ell[-1].stability.rotation_number) if ell else math.nan
    out["scan_casadi"] = s
    print(f"scan {sub} casadi: {s}")
    return out


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="scans over 962.8-964.2 n, 40 verification orbits")
    a = _study.parse(p, argv)
    kw = {"band": (962.8, 964.2), "sub": (962.8, 964.2), "orbits": 40} if a.quick else {}
    with _study.Record(NAME, a) as rec:
        for k, v in run(**kw).items():
            rec.value(k, v)


if __name__ == "__main__":
    main()
