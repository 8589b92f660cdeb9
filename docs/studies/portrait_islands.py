# ruff: noqa: E501
"""Symmetric periodic orbits of periods 1..K and their island areas in a spin band.

    python docs/studies/portrait_islands.py --sigma 0.2 --omega-min 955.3 --omega-max 963.6 --periods 2

--periods K: the largest period (periods 1..K), or KMIN:KMAX for periods KMIN..KMAX only.

2006 HY51; finite-difference Jacobians (fast engine tol 1e-12); island areas from
`islands.island_area` (200 cycles, 6 bisections).
"""

from __future__ import annotations

import math
import time

import _study

NAME = "portrait_islands"


def periods(text: str) -> tuple[int, int]:
    """``K`` -> (1, K); ``KMIN:KMAX`` -> (KMIN, KMAX)."""
    lo, _, hi = text.rpartition(":")
    try:
        k = (int(lo or 1), int(hi))
    except ValueError:
        raise _study.argparse.ArgumentTypeError(f"{text!r}: K or KMIN:KMAX accepted") from None
    if k[0] < 1 or k[1] < k[0]:
        raise _study.argparse.ArgumentTypeError(f"{text!r}: 1 <= KMIN <= KMAX accepted")
    return k


def line_name(theta: float) -> str:
    """The symmetry line of a point: '0' (theta = 0 mod pi), 'pi2' (pi/2) or the angle."""
    r = math.remainder(theta, math.pi)
    if abs(r) < 1e-6:
        return "0"
    if abs(abs(r) - math.pi / 2) < 1e-6:
        return "pi2"
    return f"{theta:.4f}"


def class_name(row: dict) -> str:
    """'elliptic', 'reflection_hyperbolic' or 'hyperbolic' (the table's class column)."""
    if row["kind"] == "hyperbolic" and row["reflection"]:
        return "reflection_hyperbolic"
    return row["kind"]


def by_orbit(rows: list[dict]) -> dict:
    """The rows keyed ``K.M.LINE`` (period, half-turns, symmetry line of the first point;
    a second orbit with the same key gets ``.2``, in the order found): a tag can name one
    orbit, ``orbit.2.3822.pi2.trace``, whatever the order of the search."""
    out: dict = {}
    for r in rows:
        key = f"{r['k']}.{r['m']}.{line_name(r['theta'])}"
        n = 2
        while key in out:
            key, n = f"{r['k']}.{r['m']}.{line_name(r['theta'])}.{n}", n + 1
        out[key] = r
    return out


def summary(rows: list[dict]) -> dict:
    """Per period and class: count and the range of spin (of the first point), half-turns,
    resonance spin (m / 2k n: the restoring point a chain circles), trace, residue, and for
    elliptic orbits of area and half-width (``summary.1.hyperbolic.trace_min``); ``even``:
    the same for the orbits with an even number of half-turns."""
    out: dict = {}
    for r in rows:
        out.setdefault(str(r["k"]), {}).setdefault(class_name(r), []).append(r)
    keys = ["omega", "m", "resonance", "trace", "residue", "area", "halfwidth"]
    res: dict = {}
    for k, classes in out.items():
        for cls, group in classes.items():
            res.setdefault(k, {})[cls] = _ranges(group, keys)
            even = [g for g in group if g["m"] % 2 == 0]
            if even:
                res[k].setdefault("even", {})[cls] = _ranges(even, keys)
    return res


def _ranges(group: list[dict], keys) -> dict:
    d = {"count": len(group)}
    for key in keys:
        vals = [g["m"] / (2 * g["k"]) if key == "resonance" else g[key] for g in group]
        vals = [v for v in vals if math.isfinite(v)]
        if vals:
            d[f"{key}_min"], d[f"{key}_max"] = min(vals), max(vals)
    return d


def grouped(rows: list[dict], edges) -> dict:
    """``summary`` of the orbits whose first point's spin is in [edges[i], edges[i + 1]),
    keyed ``LO-HI`` (``groups.913-923.5.2.elliptic.residue_min``)."""
    out = {}
    for lo, hi in zip(edges, edges[1:], strict=False):
        key = f"{lo:g}-{hi:g}"
        out[key] = summary([r for r in rows if lo <= r["omega"] < hi])
    return out


def run(
    *,
    sigma: float,
    omega_min: float,
    omega_max: float,
    k_min: int,
    k_max: int,
    cycles: int = 200,
    bisections: int = 6,
) -> list[dict]:
    """Symmetric orbits of periods ``k_min..k_max`` between ``omega_min`` and ``omega_max`` (n)."""
    from spinmodel import SpinModel
    from spinmodel.portrait import islands as I

    pm = I.spin_map(SpinModel(0.9684, sigma), jacobian="fd")
    t = time.time()
    rows = []
    for k in range(k_min, k_max + 1):
        for o in I.symmetric_orbits(pm, omega_min, omega_max, k):
            a = hw = math.nan
            if o.stability.kind == "elliptic":
                a, hw = I.island_area(pm, o, cycles=cycles, bisections=bisections)
            rows.append(
                {
                    "k": k,
                    "theta": o.points[0][0],
                    "omega": o.points[0][1],
                    "m": o.winding,
                    "resonance": o.winding / (2 * k),  # the restoring point circled (n)
                    "trace": o.stability.trace,
                    "residue": o.residue,
                    "kind": o.stability.kind,
                    "reflection": bool(o.stability.reflection),
                    "area": a,
                    "halfwidth": hw,
                    "points": [[float(x), float(w)] for x, w in o.points],
                }
            )
            print(
                f"k={k} theta={o.points[0][0]:.4f} omega={o.points[0][1]:.5f} m={o.winding} tr={o.stability.trace:+.4f} R={o.residue:+.4f} {o.stability.kind}{' refl' if o.stability.reflection else ''} area={a:.4g} halfwidth={hw:.4g} pts={[round(p[1], 4) for p in o.points]} [{time.time() - t:.0f}s]",
                flush=True,
            )
    return rows


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="a 0.5 n band, periods up to 1, 20 cycles, 2 bisections")
    p.add_argument("--sigma", type=float, required=True)
    p.add_argument("--omega-min", type=float, required=True, help="n")
    p.add_argument("--omega-max", type=float, required=True, help="n")
    p.add_argument("--periods", type=periods, required=True, help="K or KMIN:KMAX")
    p.add_argument("--cycles", type=_study.positive(), default=200, help="island area cycles")
    p.add_argument("--bisections", type=_study.positive(), default=6)
    p.add_argument(
        "--groups",
        type=float,
        nargs="+",
        default=None,
        help="spin edges (n): also a summary of the orbits between each two (values' groups)",
    )
    a = _study.parse(p, argv)
    if a.groups is not None and (len(a.groups) < 2 or sorted(a.groups) != a.groups):
        _study.fail(f"--groups {a.groups}: two or more increasing spins (n) are accepted")
    kmin, kmax = a.periods
    hi, cyc, bis = a.omega_max, a.cycles, a.bisections
    if a.quick:
        hi, kmax, cyc, bis = min(hi, a.omega_min + 0.5), kmin, 20, 2
    with _study.Record(NAME, a) as rec:
        rows = run(
            sigma=a.sigma,
            omega_min=a.omega_min,
            omega_max=hi,
            k_min=kmin,
            k_max=kmax,
            cycles=cyc,
            bisections=bis,
        )
        rec.value("orbits", rows)
        rec.value("orbit", by_orbit(rows))
        rec.value("summary", summary(rows))
        if a.groups:
            rec.value("groups", grouped(rows, a.groups))
        rec.value("elliptic", sum(r["kind"] == "elliptic" for r in rows))
        rec.value("count", len(rows))


if __name__ == "__main__":
    main()
