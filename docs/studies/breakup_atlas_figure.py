"""Figure docs/figures/breakup_atlas.png from the atlas dataset.

Run: python docs/studies/breakup_atlas_figure.py ATLAS.nc docs/figures/breakup_atlas.png
(ATLAS.nc from benchmarks/bench_breakup.py, default /work/runs/breakup/atlas.nc).
Left: q_max against 1 - e for the Sun and the 0.6 M_sun white dwarf, several sigma, with the
paper's 0.015 au (white dwarfs) and 0.082 au (2006 HY51) marked and the parabolic law
(dashed). Middle: the barrier x_b = omega_b / f'_peri against f'_peri / n, exact and
parabolic. Right: Fokker-Planck mean time to fission (yr) over (q, e) for the Sun at
sigma = 0.2 (blank where the sea never reaches the fission spin).
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from spinmodel import bodies  # noqa: E402
from spinmodel.breakup import barrier_parabolic  # noqa: E402
from spinmodel.breakup.boundary import fission_spin_si  # noqa: E402


def main(src: str, dst: str) -> None:
    ds = xr.open_dataset(src)
    e = ds.e.values
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6))
    hours = float(ds.attrs.get("fission_period_hours", 3.0))
    wf = fission_spin_si(hours)
    styles = {"sun": "-", "white-dwarf": "--"}
    for h in ds.host.values:
        m = float(ds.host_mass.sel(host=h))
        for k, s in enumerate(ds.sigma.values):
            c = f"C{k}"
            ax[0].plot(
                1 - e,
                ds.q_max.sel(host=h, sigma=s),
                styles.get(str(h), ":"),
                color=c,
                label=f"{h}, sigma {s:g}" if h == "sun" or k == 0 else None,
            )
            if k in (0, len(ds.sigma) - 1):
                xb = [barrier_parabolic(float(s), bodies.pericentre_rate(v)) for v in e]
                qp = (bodies.GM_SUN_SI * m * (1 + e) * np.square(xb) / wf**2) ** (1 / 3)
                ax[0].plot(1 - e, qp / bodies.AU_M, ":", color=c, lw=0.8)
    ax[0].axhline(0.015, color="k", lw=0.6)
    ax[0].text(2e-4, 0.0152, "0.015 au (Veras et al. 2020, white dwarfs)", fontsize=7)
    ax[0].axhline(0.082, color="r", lw=0.6)
    ax[0].text(2e-4, 0.0785, "2006 HY51 q = 0.082 au", fontsize=7, color="r")
    ax[0].set_xscale("log")
    ax[0].set_yscale("log")
    ax[0].invert_xaxis()
    ax[0].set_xlabel("1 - e")
    ax[0].set_ylabel(f"q_max (au), fission at {hours:g} h")
    ax[0].set_title(
        "largest break-up pericentre (solid Sun, dashed WD; dotted: parabolic law)", fontsize=8
    )
    ax[0].legend(fontsize=6)
    rate = ds.pericentre_rate.values
    for k, s in enumerate(ds.sigma.values):
        ax[1].plot(rate, ds.x_barrier.sel(sigma=s), "o-", ms=3, color=f"C{k}", label=f"sigma {s:g}")
        ax[1].plot(rate, [barrier_parabolic(float(s), r) for r in rate], ":", color=f"C{k}")
    ax[1].set_xscale("log")
    ax[1].set_xlabel("f'_peri / n")
    ax[1].set_ylabel("x_b = omega_b / f'_peri")
    ax[1].set_title("sea barrier: exact map (dots) and parabolic law (dotted)", fontsize=8)
    ax[1].legend(fontsize=6)
    sig = 0.2 if 0.2 in ds.sigma.values else float(ds.sigma.values[0])
    ft = (
        ds.fission_time.sel(host="sun", sigma=sig)
        if "sun" in ds.host.values
        else (ds.fission_time.isel(host=0).sel(sigma=sig))
    )
    im = ax[2].pcolormesh(
        ds.q.values, 1 - e, np.log10(ft.values), shading="nearest", cmap="viridis"
    )
    ax[2].set_xscale("log")
    ax[2].set_yscale("log")
    ax[2].invert_yaxis()
    ax[2].set_xlabel("q (au)")
    ax[2].set_ylabel("1 - e")
    ax[2].set_title(
        f"log10 mean time to fission (yr), Fokker-Planck, sigma {sig:g}, {ft.host.item()}",
        fontsize=8,
    )
    fig.colorbar(im, ax=ax[2])
    fig.tight_layout()
    fig.savefig(dst, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
