"""The break-up boundary with YORP beyond one orbit (issue 30 item 4): q_max over
e in {0.9, 0.95, 0.9684, 0.99} and sigma in {0.2, 0.4}, for the Sun and a 0.6 M_sun white
dwarf at 1e-3 L_sun, at the radii (100 m - 3 km) and times (1 Myr - 4.5 Gyr) of
docs/yorp.md's table, for one coefficient (default C = 1e-2).

    python docs/studies/yorp_boundary_grid.py [--coefficient C] [--results NC] [--figure PNG]

Each (e, sigma) cell is `spinmodel.breakup.yorp_boundary.boundary_cell` (q_max_yorp at every
host, radius and time) and is kept in OUT/cells/ as soon as it is done: a rerun with the
same options skips the finished cells, so an interrupted run loses at most one cell. The
cells make OUT/yorp_boundary_grid.nc (CF, provenance; a copy to --results), the figure and
values.json (`yorp_boundary.grid_summary`: q_max and its ratio to the transit law by cell,
where the sea matters, the radius whose q_max is Granvik et al.'s q* = 0.076 au within
10 Myr). Cost: 8 cells x 32 q_max, ~1-3 s each on an idle core (docs/yorp.md gives the
measured time). --quick: e = 0.9684 and 0.99, sigma = 0.2, two radii and two times.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import _study

NAME = "yorp_boundary_grid"
QUICK = {"e": [0.9684, 0.99], "sigma": [0.2], "radius_m": [100.0, 1000.0],
         "years": [1e7, 4.5e9]}  # fmt: skip


def run_cells(out: Path, coefficient: float, es, sigmas, radii, years) -> list[dict]:
    """Every (e, sigma) cell, computed or kept from OUT/cells when its options match."""
    from spinmodel.breakup import yorp_boundary as yb

    folder = out / "cells"
    folder.mkdir(parents=True, exist_ok=True)
    cells = []
    total = len(es) * len(sigmas)
    t_run = time.time()
    for n, (e, s) in enumerate(((e, s) for e in es for s in sigmas), 1):
        path = folder / f"c{coefficient:g}_e{e:g}_s{s:g}.json"
        want = {"radii_m": [float(r) for r in radii], "years": [float(t) for t in years]}
        if path.exists():
            cell = json.loads(path.read_text())
            o = cell["options"]
            if (o["radii_m"], o["years"]) == (want["radii_m"], want["years"]):
                print(f"[{n}/{total}] e={e:g} sigma={s:g}: kept from {path}", flush=True)
                cells.append(cell)
                continue
        t0 = time.time()
        cell = yb.boundary_cell(e, s, coefficient, radii_m=radii, years=years,
                                progress=lambda m: print("   ", m, flush=True))  # fmt: skip
        cell["seconds"] = round(time.time() - t0, 1)
        _study.write_json(path, cell)
        print(f"[{n}/{total}] e={e:g} sigma={s:g}: {cell['seconds']} s "
              f"({time.time() - t_run:.0f} s so far)", flush=True)  # fmt: skip
        cells.append(cell)
    return cells


def draw(ds, figure: Path) -> Path:
    """q_max against radius, one panel per (host, sigma), one colour per e, at 10 Myr (solid)
    and 4.5 Gyr (dashed) where the grid has them; dotted: the transit law."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    nh, ns = ds.sizes["host"], ds.sizes["sigma"]
    fig, axes = plt.subplots(nh, ns, figsize=(4.8 * ns, 3.9 * nh), sharex=True, sharey=True,
                             squeeze=False)  # fmt: skip
    colours = plt.cm.plasma(np.linspace(0.05, 0.8, ds.sizes["e"]))
    times = [t for t in (1e7, 4.5e9) if t in ds.horizon.values] or [ds.horizon.values[0]]
    for h in range(nh):
        for j in range(ns):
            ax = axes[h][j]
            for i, e in enumerate(ds.e.values):
                for t, ls in zip(times, ("-", "--"), strict=False):
                    k = int(np.where(ds.horizon.values == t)[0][0])
                    q = ds.q_max.values[h, i, j, :, k]
                    lab = f"e = {e:g}, {t / 1e6:g} Myr" if (h, j) == (0, ns - 1) else None
                    ax.loglog(ds.radius.values, q, ls, marker="o", ms=3, color=colours[i],
                              label=lab)  # fmt: skip
                    ax.loglog(ds.radius.values, ds.q_max_transit_law.values[h, i, j, :, k],
                              ":", color=colours[i], lw=0.8)  # fmt: skip
                ax.axhline(float(ds.q_max_gravity.values[h, i, j]), color=colours[i], lw=0.6)
            if str(ds.host_name.values[h]) == "Sun":
                ax.axhline(0.076, color="tab:red", lw=1)
                ax.text(ds.radius.values[0], 0.076 * 1.1, "Granvik et al. 2016 q*", fontsize=7,
                        color="tab:red")  # fmt: skip
            ax.set_title(f"{ds.host_name.values[h]} ({float(ds.host_luminosity.values[h]):g} "
                         f"L_sun), sigma = {float(ds.sigma.values[j]):g}", fontsize=9)  # fmt: skip
            ax.grid(True, which="both", alpha=0.25)
            if h == nh - 1:
                ax.set_xlabel("radius (m)")
            if j == 0:
                ax.set_ylabel("q_max (au)")
    axes[0][ns - 1].legend(fontsize=6, ncol=2)
    fig.suptitle(f"Break-up boundary with YORP, C = {ds.attrs['yorp_coefficient']:g}, 3 h "
                 "fission; dotted: transit law; thin lines: no radiation", fontsize=9)  # fmt: skip
    fig.tight_layout()
    fig.savefig(figure, dpi=120, metadata={"Software": None})
    plt.close(fig)
    print(f"wrote {figure}")
    return figure


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="e 0.9684 and 0.99, sigma 0.2, radii 100 m and "
                      "1 km, times 10 Myr and 4.5 Gyr")  # fmt: skip
    p.add_argument("--coefficient", type=_study.positive(float), default=0.01,
                   help="YORP coefficient C (Scheeres 2007), > 0 (default 0.01)")  # fmt: skip
    p.add_argument("--e", type=float, nargs="+", default=None, help="eccentricities")
    p.add_argument("--sigma", type=float, nargs="+", default=None, help="triaxialities")
    p.add_argument("--results", type=Path, default=None,
                   help="copy of the dataset (docs/yorp.md: docs/studies/"
                   "yorp_boundary_grid_c1e-2.nc; a --quick run never writes there)")  # fmt: skip
    p.add_argument("--figure", type=Path, default=None,
                   help="PNG (default OUT/yorp_boundary_grid.png)")  # fmt: skip
    a = _study.parse(p, argv)
    from spinmodel.breakup import yorp_boundary as yb
    from spinmodel.breakup import yorp_fission as yf

    es = a.e or (QUICK["e"] if a.quick else list(yb.GRID_E))
    ss = a.sigma or (QUICK["sigma"] if a.quick else list(yb.GRID_SIGMA))
    for name, vals in (("--e", es), ("--sigma", ss)):
        for v in vals:
            if not 0.0 < v < 1.0:
                _study.fail(f"{name} {v!r} is not in (0, 1)")
    radii = QUICK["radius_m"] if a.quick else list(yf.BOUNDARY_RADII_M)
    years = QUICK["years"] if a.quick else list(yf.BOUNDARY_YEARS)
    with _study.Record(NAME, a) as rec:
        t0 = time.time()
        cells = run_cells(Path(a.out), a.coefficient, es, ss, radii, years)
        ds = yb.boundary_grid_dataset(cells)
        nc = _study.write_netcdf(ds, rec.path(f"{NAME}.nc"), a)
        print(f"wrote {nc}")
        if a.results is not None:
            target = _study.artefact(a, a.results, f"{NAME}.nc")
            if target != nc:
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(nc, target)
                print(f"wrote {target}")
        summary = yb.grid_summary(ds)
        for k, v in summary.items():
            rec.value(k, v)
        rec.value("coefficient", a.coefficient)
        rec.value("e", es)
        rec.value("sigma", ss)
        rec.value("radius_m", radii)
        rec.value("years", years)
        rec.value("cell_seconds", [c.get("seconds", "kept") for c in cells])
        rec.value("seconds", round(time.time() - t0, 1))
        rec.value("figure", str(draw(ds, _study.artefact(a, a.figure, f"{NAME}.png"))))


if __name__ == "__main__":
    main()
