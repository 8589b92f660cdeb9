# ruff: noqa: E501
"""Periodic orbits off the symmetry lines theta = 0, pi/2: on Fix(Phi R) and asymmetric.

    python docs/studies/portrait_offline.py --sigma 0.2 --omega-min 900 --omega-max 915 --periods 2 \
        [--theta-points 33] [--omega-step STEP] [--cycles 0] [--bisections 6]

--periods K: the largest period (periods 1..K), or KMIN:KMAX. 2006 HY51 (e = 0.9684), fast engine tol
1e-12. For each period:

1. the symmetric orbits on theta = 0, pi/2 (`islands.symmetric_orbits`, as
   docs/studies/portrait_islands.py) and on Fix(Phi R), the orbits symmetric about
   pericentre (`islands.pericentre_orbits`);
2. the 2-D scan `islands.box_orbits` (theta in [-0.02, pi/2 + 0.02] on THETA_POINTS points,
   default 33; omega step OMEGA_STEP, default 1/(50 k) n; Newton with variational
   Jacobians), which finds symmetric and asymmetric orbits alike;
3. the check of the scan: every line orbit with a point in the band that the scan missed;
4. every orbit off theta = 0, pi/2 (symmetry "I1" or "asymmetric") printed, with
   `islands.island_area` (200 cycles, BISECTIONS bisections, default 6 as in
   portrait_islands.py: half-width resolved to 0.25/k/2^BISECTIONS n) for the elliptic ones (once per asymmetric pair: the partner R x has the same area);
5. with CYCLES > 0, for each island of nonzero area: the starts x_0 + (0, +-hw/2) (hw its
   half-width) iterated CYCLES times under Phi^k, and how many of the two stay trapped
   (within 0.25/k n and pi/2 rad of x_0, the test of `island_area`).

Each stage prints its wall time and number of map evaluations (one orbit of one start).
"""

import math
import time
from collections import Counter

import _study
import numpy as np

from spinmodel import SpinModel
from spinmodel.portrait import islands as I
from spinmodel.portrait.periodic import ReversibleMap, partner_orbit

NAME = "portrait_offline"


def study(sig, lo, hi, K_MIN, K_MAX, THETA_POINTS=33, OMEGA_STEP=None, CYCLES=0, BISECTIONS=6):
    """The five stages above for periods K_MIN..K_MAX in [lo, hi] n at sigma ``sig``."""
    model = SpinModel(0.9684, sig)
    count = [0]

    def counted(pm):
        def advance(X):
            count[0] += np.asarray(X).shape[0]
            return pm.advance(X)

        def step(X):
            count[0] += np.asarray(X).shape[0]
            return pm.step(X)

        return ReversibleMap(advance, step, pm.reversor, pm.angle_period, pm.name)

    fd = counted(I.spin_map(model, jacobian="fd"))
    var = counted(I.spin_map(model, jacobian="variational"))
    t_all = time.time()

    results: dict = {}

    def stage(name, f, into=None):
        count[0] = 0
        t = time.time()
        out = f()
        print(
            f"# {name}: {len(out)} orbits, {time.time() - t:.0f} s, {count[0]} map evaluations (Jacobian steps counted once)",
            flush=True,
        )
        if into is not None:
            into.update(orbits=len(out), seconds=round(time.time() - t, 1), evaluations=count[0])
        return out

    def row(o, extra=""):
        p = np.asarray(o.points)
        return f"k={o.period} {o.symmetry} theta={p[0, 0]:.5f} omega={p[0, 1]:.5f} m={o.winding} tr={o.stability.trace:+.4f} R={o.residue:+.4f} {o.stability.kind}{' refl' if o.stability.reflection else ''} pts={[(round(float(a), 4), round(float(b), 5)) for a, b in p]}{extra}"

    for k in range(K_MIN, K_MAX + 1):
        print(f"## period {k}, {lo}-{hi} n", flush=True)
        res = results[str(k)] = {"lines": {}, "fix_phi_r": {}, "box": {}, "offline": []}
        lines = stage(
            "symmetric_orbits (theta = 0, pi/2)",
            lambda k=k: I.symmetric_orbits(fd, lo, hi, k),
            res["lines"],
        )
        peri = stage(
            "pericentre_orbits (Fix(Phi R))",
            lambda k=k: I.pericentre_orbits(fd, lo, hi, k),
            res["fix_phi_r"],
        )
        box = stage(
            f"box_orbits (theta points {THETA_POINTS}, omega step {OMEGA_STEP or 1 / (50 * k):.4g} n)",
            lambda k=k: I.box_orbits(
                var, lo, hi, k, omega_step=OMEGA_STEP, theta_points=THETA_POINTS
            ),
            res["box"],
        )
        for o in box:
            d = res["box"].setdefault("by_symmetry", {}).setdefault(o.symmetry, {})
            d[o.stability.kind] = d.get(o.stability.kind, 0) + 1
        res["lines"]["summary"] = _summary(lines)
        res["fix_phi_r"]["summary"] = _summary(peri)
        print(
            "# box: "
            + ", ".join(
                f"{s} {kind}: {n}"
                for (s, kind), n in sorted(
                    Counter((o.symmetry, o.stability.kind) for o in box).items()
                )
            )
        )
        for name, ref in (("theta = 0, pi/2", lines), ("Fix(Phi R)", peri)):
            inband = [o for o in ref if any(lo <= w <= hi for _, w in o.points)]
            miss = [o for o in inband if not any(o.same_as(q, math.pi, 1e-5) for q in box)]
            key = "lines" if name.startswith("theta") else "fix_phi_r"
            res[key].update(
                in_band=len(inband), missed=len(miss), missed_orbits=[_row(o) for o in miss]
            )
            print(
                f"# line orbits on {name} with a point in the band: {len(inband)}, missed by the box scan: {len(miss)}"
            )
            for o in miss:
                print("#   missed " + row(o))
        extra = [o for o in peri if not any(o.same_as(q, math.pi, 1e-5) for q in box)]
        done = []
        count[0] = 0
        t = time.time()
        for o in sorted(box + extra, key=lambda o: o.points[0][1]):
            if o.symmetry not in ("I1", "asymmetric"):
                continue
            note = ""
            entry = _row(o)
            if o.stability.kind == "elliptic":
                partner = next(
                    (
                        q
                        for q in done
                        if o.symmetry == "asymmetric"
                        and partner_orbit(fd, q).same_as(o, math.pi, 1e-5)
                    ),
                    None,
                )
                if partner is None:
                    a, hw = I.island_area(fd, o, cycles=200, bisections=BISECTIONS)
                    note = f" area={a:.4g} halfwidth={hw:.4g}"
                    entry.update(area=a, halfwidth=hw)
                    if CYCLES > 0 and hw > 0:
                        x0, w0 = o.points[0]
                        alive, _ = I._trapped_cycles(
                            fd,
                            o,
                            [[x0, w0 + hw / 2], [x0, w0 - hw / 2]],
                            CYCLES,
                            0.25 / k,
                            math.pi / 2,
                        )
                        note += f" trapped {CYCLES} cycles from +-hw/2: {int(alive.sum())}/2"
                        entry["trapped"] = int(alive.sum())
                    done.append(o)
                else:
                    note = f" (R image of the orbit at omega={partner.points[0][1]:.5f}: same area)"
                    entry["partner_of"] = float(partner.points[0][1])
            res["offline"].append(entry)
            print(row(o, note), flush=True)
        res["offline_seconds"], res["offline_evaluations"] = round(time.time() - t, 1), count[0]
        res["offline_summary"] = _summary_rows(res["offline"])
        res["asymmetric_elliptic"] = {
            str(e["m"]): e
            for e in res["offline"]
            if e["symmetry"] == "asymmetric" and e["kind"] == "elliptic" and "area" in e
        }
        print(
            f"# off-line orbits and island areas: {time.time() - t:.0f} s, {count[0]} map evaluations",
            flush=True,
        )
    print(f"# total {time.time() - t_all:.0f} s", flush=True)
    return {"periods": results, "seconds": round(time.time() - t_all, 1)}


def _row(o) -> dict:
    """An orbit as a record row: symmetry, first point, points, winding, stability."""
    p = np.asarray(o.points, dtype=float)
    return {
        "k": int(o.period),
        "symmetry": str(o.symmetry),
        "theta": float(p[0, 0]),
        "omega": float(p[0, 1]),
        "points": p.tolist(),
        "m": int(o.winding),
        "resonance": int(o.winding) / (2 * int(o.period)),  # the restoring point circled (n)
        "trace": float(o.stability.trace),
        "residue": float(o.residue),
        "kind": str(o.stability.kind),
        "reflection": bool(o.stability.reflection),
    }


def _summary(orbits) -> dict:
    return _summary_rows([_row(o) for o in orbits])


def _summary_rows(rows) -> dict:
    """Per symmetry ('I0', 'I1', 'asymmetric', and 'all') and class: count and ranges, as
    ``portrait_islands.summary`` (``offline_summary.asymmetric.elliptic.trace_min``), and
    for the asymmetric orbits the number of pairs (x, R x)."""
    from portrait_islands import summary

    rows = [
        dict(r, area=r.get("area", math.nan), halfwidth=r.get("halfwidth", math.nan)) for r in rows
    ]
    groups = {"all": rows}
    for r in rows:
        groups.setdefault(r["symmetry"], []).append(r)
    out = {sym: next(iter(summary(g).values()), {}) for sym, g in groups.items()}
    for d in out.get("asymmetric", {}).values():
        if "count" in d:
            d["pairs"] = d["count"] // 2  # an asymmetric orbit comes with its R image
    return out


def main(argv=None) -> None:
    from portrait_islands import periods

    p = _study.parser(NAME, __doc__, quick="a 0.25 n band, the first period, 5 theta points")
    p.add_argument("--sigma", type=float, required=True)
    p.add_argument("--omega-min", type=float, required=True, help="n")
    p.add_argument("--omega-max", type=float, required=True, help="n")
    p.add_argument("--periods", type=periods, required=True, help="K or KMIN:KMAX")
    p.add_argument("--theta-points", type=_study.positive(), default=33)
    p.add_argument("--omega-step", type=_study.positive(float), default=None, help="n")
    p.add_argument("--cycles", type=int, default=0, help="trapping check cycles (0: none)")
    p.add_argument("--bisections", type=_study.positive(), default=6)
    a = _study.parse(p, argv)
    kmin, kmax = a.periods
    hi, tp = a.omega_max, a.theta_points
    if a.quick:
        hi, kmax, tp = min(hi, a.omega_min + 0.25), kmin, min(tp, 5)
    with _study.Record(NAME, a) as rec:
        res = study(
            a.sigma,
            a.omega_min,
            hi,
            kmin,
            kmax,
            tp,
            a.omega_step,
            min(a.cycles, 20) if a.quick else a.cycles,
            min(a.bisections, 2) if a.quick else a.bisections,
        )
        rec.value("periods", res["periods"])
        rec.value("seconds", res["seconds"], "s")


if __name__ == "__main__":
    main()
