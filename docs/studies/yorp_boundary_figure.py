"""The break-up boundary with YORP (issue 30 item 3): q_max over radius and time for the
Sun and a white dwarf, against the transit law, Granvik et al. (2016) and the paper.

    python docs/studies/yorp_boundary_figure.py [--boundary NC ...] [--figure PNG]

Reads the datasets of `spinmodel breakup --yorp C -o NC` (default: the two docs/yorp.md
cites, made by

    spinmodel breakup --yorp 0.01 -o docs/studies/yorp_boundary_c1e-2.nc
    spinmodel breakup --yorp 0.001 -o docs/studies/yorp_boundary_c1e-3.nc

and committed; the workflow's rules yorp_boundary_c1e2 and yorp_boundary_c1e3 make them
under workflow/out) and draws the figure (default OUT/yorp_boundary.png; docs/yorp.md's is
docs/studies/yorp_boundary.png; a --quick run writes into OUT only). values.json holds
each dataset's q_max, transit law and their ratio over (host, radius, time).
"""

from __future__ import annotations

import math
from pathlib import Path

import _study

NAME = "yorp_boundary_figure"
HERE = Path(__file__).resolve().parent
DEFAULT_BOUNDARY = [HERE / "yorp_boundary_c1e-2.nc", HERE / "yorp_boundary_c1e-3.nc"]
STYLES = ("-", "--", "-.")


def label(c: float) -> str:
    """'C = 1e-2' for 0.01, 'C = 3e-3' for 0.003."""
    k = math.floor(math.log10(c))
    m = c / 10.0**k
    return f"C = {m:.2g}e{k}" if not math.isclose(m, 1.0) else f"C = 1e{k}"


def draw(sets: dict, figure: Path) -> Path:
    """Draw the boundary datasets ``sets`` (label -> dataset) into the PNG ``figure``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first = next(iter(sets.values()))
    hosts = list(first.host_name.values)
    fig, axes = plt.subplots(1, len(hosts), figsize=(5.2 * len(hosts), 4.4), sharey=True)
    axes = list(axes) if len(hosts) > 1 else [axes]
    colours = plt.cm.viridis([0.05, 0.35, 0.65, 0.9])
    for h, ax in enumerate(axes):
        for s, (lab, ds) in enumerate(sets.items()):
            for k, t in enumerate(ds.horizon.values):
                q = ds.q_max.isel(host=h, coefficient=0, horizon=k)
                tag = f"{t / 1e6:g} Myr, {lab}" if h == len(hosts) - 1 else None
                ax.loglog(ds.radius.values, q, STYLES[s % len(STYLES)], marker="o", ms=3,
                          color=colours[k % len(colours)], label=tag)  # fmt: skip
                law = ds.q_max_transit_law.isel(host=h, coefficient=0, horizon=k)
                ax.loglog(ds.radius.values, law, ":", color=colours[k % len(colours)], lw=0.8)
        qg = float(first.q_max_gravity.isel(host=h))
        ax.axhline(qg, color="k", lw=1.2)
        ax.text(110, qg * 1.08, f"no radiation: {qg:.3g} au", fontsize=8)
        if hosts[h] == "Sun":
            ax.axhline(0.076, color="tab:red", lw=1)
            ax.text(110, 0.076 * 0.72, "Granvik et al. 2016 q* = 0.076 au", fontsize=8,
                    color="tab:red")  # fmt: skip
            ax.axhline(0.082, color="tab:blue", lw=0.8, ls="-.")
            ax.text(1100, 0.082 * 1.25, "2006 HY51, q = 0.082 au", fontsize=8, color="tab:blue")
        lum = float(first.host_luminosity_lsun.isel(host=h))
        ax.set_title(f"{hosts[h]} ({float(first.host_mass_msun.isel(host=h)):g} M_sun, "
                     f"{lum:.3g} L_sun)")  # fmt: skip
        ax.set_xlabel("radius (m)")
        ax.set_ylim(5e-3, 60)
        ax.grid(True, which="both", alpha=0.25)
    axes[0].set_ylabel("largest break-up pericentre q_max (au)")
    axes[-1].legend(fontsize=7, loc="upper right", ncol=2)
    title = (
        f"Break-up within a time, with YORP (e = {first.attrs['e']:g}, sigma = "
        f"{first.attrs['sigma']:g}, 3 h fission); dotted: transit law"
    )
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(figure, dpi=130, metadata={"Software": None})
    plt.close(fig)
    print(f"wrote {figure}")
    return figure


def reaching(ds, years: float = 1e7) -> dict:
    """The radius (m) at which the Sun's q_max within ``years`` is Granvik et al.'s mean
    q* = 0.076 au and HY51's q = 0.082 au (log-log between the table's radii)."""
    from spinmodel.breakup.yorp_boundary import GRANVIK_Q_STAR_AU, radius_reaching

    h = [str(x) for x in ds.host_name.values].index("Sun")
    q = ds.q_max.isel(host=h, coefficient=0).sel(horizon=years).values
    r = ds.radius.values
    return {
        "radius_at_q_star_10myr_m": radius_reaching(r, q, GRANVIK_Q_STAR_AU),
        "radius_at_hy51_10myr_m": radius_reaching(r, q, 0.082),
    }


def load(paths: list[Path]) -> dict:
    """label -> loaded boundary dataset, one per file (one coefficient each)."""
    import xarray as xr

    sets = {}
    for p in paths:
        try:
            ds0 = xr.open_dataset(p)
        except (OSError, ValueError) as err:
            _study.fail(f"--boundary {p}: not a netCDF file ({type(err).__name__})")
        with ds0 as ds:
            if "q_max_transit_law" not in ds or ds.sizes.get("coefficient") != 1:
                _study.fail(
                    f"--boundary {p}: not a one-coefficient YORP boundary dataset "
                    "(accepted: the output of `spinmodel breakup --yorp C -o FILE`)"
                )
            ds = ds.load()
            if "time" in ds.dims:  # written before the axis was named horizon (2026-12-25)
                ds = ds.rename(time="horizon")
            sets[label(float(ds.coefficient.values[0]))] = ds
    return sets


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="same inputs; the figure goes to OUT")
    p.add_argument(
        "--boundary",
        type=Path,
        nargs="+",
        default=DEFAULT_BOUNDARY,
        help="boundary netCDF files (default: docs/studies/yorp_boundary_c1e-2.nc and "
        "yorp_boundary_c1e-3.nc)",
    )
    p.add_argument("--figure", type=Path, default=None, help="PNG (default OUT/yorp_boundary.png)")
    a = _study.parse(p, argv)
    for f in a.boundary:
        _study.need(f, "spinmodel breakup --yorp C -o FILE (workflow rules yorp_boundary_*)")
    sets = load(a.boundary)
    with _study.Record(NAME, a) as rec:
        for lab, ds in sets.items():
            rec.value(
                lab.replace("C = ", "c"),
                {
                    "host": [str(h) for h in ds.host_name.values],
                    "radius_m": ds.radius.values.tolist(),
                    "time_yr": ds.horizon.values.tolist(),
                    "q_max_au": ds.q_max.isel(coefficient=0).values.tolist(),
                    "q_max_transit_law_au": ds.q_max_transit_law.isel(
                        coefficient=0
                    ).values.tolist(),
                    "q_max_gravity_au": ds.q_max_gravity.values.tolist(),
                    "ratio": (ds.q_max / ds.q_max_transit_law).isel(coefficient=0).values.tolist(),
                    **reaching(ds),
                },
            )
        fig = draw(sets, _study.artefact(a, a.figure, "yorp_boundary.png"))
        rec.value("figure", str(fig))


if __name__ == "__main__":
    main()
