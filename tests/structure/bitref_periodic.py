"""Bit-identity of issue 27's periodic-point family and SpinMap forms: a probe run once per
checkout, then a comparison (not a test; run by hand).

    git worktree add /tmp/ref-A f773741 && ln -sfn ../cli /tmp/ref-A/spinmodel/cli
    PYTHONPATH=/tmp/ref-A python -W ignore::DeprecationWarning \
        tests/structure/bitref_periodic.py probe OLD --portrait
    python -W ignore::DeprecationWarning tests/structure/bitref_periodic.py probe NEW --portrait
    python tests/structure/bitref_periodic.py compare OLD NEW

``probe`` writes the datasets made from the records (resonances: the paper's endpoint, a
period-1 and a period-2 point at 12.92 n, scans refined by CasADi and by the engine, walk
captures; the portrait of 12.5..13.3 n with its orbit table; a chaos map; planar traces
on the engine and on CVODES with checkpoints; a 3D trace) and a pickle of the records'
attributes that callers read (FixedPoint's, PeriodicPoint's, PeriodicOrbit's names) for
the standard map's and the spin map's orbits. ``compare`` prints, per file, the variables
that differ bit for bit (NaN equal) and the attributes that differ besides created,
history and command, and per record group whether the reprs are identical.
"""

import math
import pickle
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr


def probe(out: Path) -> None:
    import casadi as ca

    import spinmodel
    from spinmodel import SpinModel
    from spinmodel import resonance as res
    from spinmodel.aphelion import AphelionMap, run_trace
    from spinmodel.io import write_netcdf_atomic
    from spinmodel.portrait import chaos, periodic
    from spinmodel.portrait.islands import symmetric_orbits
    from spinmodel.spin3d import SpinModel3D, run_trace3d

    out.mkdir(parents=True, exist_ok=True)
    print("spinmodel from", spinmodel.__file__, flush=True)
    m = SpinModel(0.9684, 0.2)
    FP = (
        "theta",
        "omega",
        "period",
        "half_turns",
        "residual",
        "iterations",
        "monodromy",
        "stability",
        "Omega",
        "island",
        "method",
        "kind",
        "restoring",
        "paper_criterion",
    )
    PO = (
        "points",
        "period",
        "winding",
        "monodromy",
        "residual",
        "stability",
        "symmetric",
        "symmetry",
        "x",
        "rotation_number",
        "residue",
    )
    PP = ("x", "monodromy", "residual", "iterations", "stability")
    rec = {}

    def attrs(o, names):
        return {n: getattr(o, n) for n in names}

    def t(label, f):
        t0 = time.time()
        r = f()
        print(f"{label}: {time.time() - t0:.1f} s", flush=True)
        return r

    # resonances
    fp = t("find paper", lambda: res.find_fixed_point(m))
    write_netcdf_atomic(
        res.fixed_points_dataset([fp], m, body="2006 HY51", integrator="cvodes"),
        out / "find_paper.nc",
    )
    rec["find_paper"] = attrs(fp, FP)
    fp2 = t("find low", lambda: res.find_fixed_point(m, 1.5708, 12.92, island_orbits=50))
    rec["find_low"] = attrs(fp2, FP)
    fp3 = t(
        "find period 2",
        lambda: res.find_fixed_point(m, 1.5708, 12.92, period=2, amplitude=False, island=False),
    )
    rec["find_p2"] = attrs(fp3, FP)
    write_netcdf_atomic(res.fixed_points_dataset([fp2, fp3], m), out / "find_low.nc")
    pts = t(
        "scan casadi",
        lambda: res.scan_fixed_points(
            m, 966.3, 966.7, refine="casadi", island=True, island_orbits=20
        ),
    )
    write_netcdf_atomic(res.fixed_points_dataset(pts, m, body="2006 HY51"), out / "scan_casadi.nc")
    rec["scan_casadi"] = [attrs(p, FP) for p in pts]
    pts = t(
        "scan fast",
        lambda: res.scan_fixed_points(m, 966.2, 966.8, step=0.01, refine="fast", island=False),
    )
    write_netcdf_atomic(res.fixed_points_dataset(pts, m, integrator="fast"), out / "scan_fast.nc")
    rec["scan_fast"] = [attrs(p, FP) for p in pts]
    walk = xr.Dataset(
        {
            "theta_final": ("chain", [res.PAPER_THETA0, 1.0, 0.3]),
            "omega_final": ("chain", [res.PAPER_OMEGA0, 400.0, 12.0]),
            "captured": ("chain", [True, False, True]),
        },
        attrs={"kind": "walk", "e": 0.9684, "sigma": 0.2},
    )
    ds, fails = t(
        "refine walk", lambda: res.refine_walk_captures(m, walk, source="w.nc", island_orbits=20)
    )
    write_netcdf_atomic(ds, out / "refine_walk.nc")
    rec["refine_walk_failures"] = fails
    z = ca.SX.sym("z", 2)
    K = ca.SX.sym("K")
    p1 = z[1] + K * ca.sin(z[0])
    STD = ca.Function("standard_map", [z, K], [ca.vertcat(z[0] + p1, p1)], ["x", "K"], ["y"])
    rec["solve_std"] = [
        attrs(res.solve_periodic_point(STD, x0, period=k, shift=s, params=(Kv,)), PP)
        for x0, k, s, Kv in [
            ((3.0, 0.1), 1, None, 1.2),
            ((0.1, 0.05), 1, None, 0.5),
            ((math.pi - 0.1, math.pi), 2, (2 * math.pi, 0.0), 1.0),
        ]
    ]
    # portrait orbits
    sm = periodic.standard_map(1.2)

    def line(s):
        return np.column_stack([np.zeros_like(s), s])

    rec["std_sym"] = [
        attrs(o, PO)
        for k in (1, 2, 3)
        for o in periodic.find_symmetric_orbits(sm, line, np.linspace(-1.0, 7.0, 400), k)
    ]
    rec["std_box"] = [
        attrs(o, PO)
        for o in periodic.find_orbits_in_box(
            sm, 2, (0.0, 2 * math.pi), (0.0, 2 * math.pi), (24, 24), partners=True
        )
    ]
    rec["spin_sym"] = [
        attrs(o, PO)
        for o in t(
            "symmetric_orbits",
            lambda: symmetric_orbits(
                m, 12.8, 13.0, 1, lines=(math.pi / 2,), jacobian="variational"
            ),
        )
    ]
    # chaos maps and traces
    write_netcdf_atomic(
        t("chaos", lambda: chaos.chaos_map(0.9684, 0.2, 400.0, 403.0, 4, 6, 40)), out / "chaos.nc"
    )
    rec["line_fractions"] = chaos.line_fractions(0.9684, 0.2, [400.0, 963.0], 6, 40)
    run_trace(
        AphelionMap(m, "fast"), 0.3, 200.0, 300, output=out / "trace_fast.nc", checkpoint_every=70
    )
    run_trace(AphelionMap(m, "cvodes"), 0.3, 20.0, 4, output=out / "trace_cvodes.nc")
    run_trace3d(
        SpinModel3D(0.9684, 0.2, 0.5),
        0.3,
        20.0,
        12,
        obliquity_deg=10.0,
        record_every=2,
        output=out / "trace3d.nc",
    )
    with open(out / "records.pkl", "wb") as f:
        pickle.dump(rec, f)
    if "--portrait" in sys.argv:
        from spinmodel.portrait.portrait import portrait

        ds = t("portrait", lambda: portrait(0.9684, 0.2, 12.5, 13.3, 1, body="2006 HY51"))
        write_netcdf_atomic(ds, out / "portrait_low.nc")
    print("done", flush=True)


def compare(old: Path, new: Path) -> None:
    IGNORE = {"created", "history", "command"}
    bad = 0
    for f in sorted(old.glob("*.nc")):
        a, b = xr.open_dataset(f), xr.open_dataset(new / f.name)
        va, vb = set(a.variables), set(b.variables)
        diff = []
        for v in sorted(va & vb):
            x, y = a[v].values, b[v].values
            eq = (
                np.array_equal(x, y, equal_nan=True)
                if x.dtype.kind in "fc"
                else x.shape == y.shape and bool(np.all(x == y))
            )
            if not eq or x.dtype != y.dtype:
                diff.append(v)
        attrs = sorted(
            k
            for k in set(a.attrs) | set(b.attrs)
            if k not in IGNORE and str(a.attrs.get(k)) != str(b.attrs.get(k))
        )
        bad += bool(diff or attrs or va != vb)
        print(
            f"{f.name}: {len(va)} variables, only old {sorted(va - vb)}, "
            f"only new {sorted(vb - va)}, "
            f"differ {diff}; attrs differ (besides created/history/command) {attrs}"
        )
    ra = pickle.load(open(old / "records.pkl", "rb")) if (old / "records.pkl").exists() else {}
    rb = pickle.load(open(new / "records.pkl", "rb")) if ra else {}
    for k in ra:
        same = repr(ra[k]) == repr(rb[k])
        bad += not same
        n = len(ra[k]) if isinstance(ra[k], list) else 1
        print(f"records {k}: {n} item(s), {'identical' if same else 'DIFFER'}")
    print("ALL IDENTICAL" if not bad else f"{bad} DIFFERENCES")


if __name__ == "__main__":
    if sys.argv[1] == "probe":
        probe(Path(sys.argv[2]))
    else:
        compare(Path(sys.argv[2]), Path(sys.argv[3]))
