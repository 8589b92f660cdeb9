"""Figure of a chaos map: MEGNO on (theta, omega) and the sea fraction per line.

python docs/studies/chaos_figure.py CHAOS.nc OUT.png [BARRIER]
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

if __name__ == "__main__":
    ds = xr.open_dataset(sys.argv[1])
    barrier = float(sys.argv[3]) if len(sys.argv) > 3 else None
    fig, (a, b) = plt.subplots(
        1, 2, figsize=(10, 5), sharey=True, gridspec_kw={"width_ratios": [2, 1]}
    )
    m = np.clip(ds.megno.values, 0.0, 20.0)
    im = a.pcolormesh(
        ds.theta.values, ds.omega.values, m, cmap="viridis", vmin=0, vmax=20, shading="nearest"
    )
    fig.colorbar(im, ax=a, label="<Y> (clipped at 20; > 5: chaotic)")
    a.set_xlabel("aphelion angle theta (rad, mod pi)")
    a.set_ylabel("aphelion spin omega (n)")
    a.set_title(f"MEGNO, sigma = {ds.attrs['sigma']}, up to {ds.attrs['orbits']} orbits")
    b.plot(ds.sea_fraction.values, ds.omega.values, "k-")
    b.set_xlabel("sea fraction of the line")
    if barrier is not None:
        for ax in (a, b):
            ax.axhline(barrier, color="r", lw=0.8, ls="--")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=90)
