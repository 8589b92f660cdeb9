"""Figure docs/studies/breakup_atlas.png from the atlas dataset.

Run: python docs/studies/breakup_atlas_figure.py ATLAS.nc docs/studies/breakup_atlas.png
(ATLAS.nc from benchmarks/bench_breakup.py, default /work/runs/breakup/atlas.nc).
Draws `spinmodel.breakup.figure.plot_atlas`: q_max against 1 - e for the Sun and the
0.6 M_sun white dwarf, several sigma, with the paper's 0.015 au (white dwarfs) and 0.082 au
(2006 HY51) marked and the parabolic law (dotted); the barrier x_b = omega_b / f'_peri
against f'_peri / n, exact and parabolic; the Fokker-Planck mean time to fission (yr) over
(q, e) for the Sun at sigma = 0.2 (blank where the sea never reaches the fission spin).
"""

from __future__ import annotations

import sys

import xarray as xr

from spinmodel.breakup.figure import plot_atlas


def main(src: str, dst: str) -> None:
    with xr.open_dataset(src) as ds:
        fig = plot_atlas(ds.load())
    fig.savefig(dst, dpi=110, metadata={"Software": None})


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
