"""Figure for docs/validation.md section 6: the symplectic surrogate against the theta-star
surrogate in the high-spin band, and sticking times of the exact map.

    python docs/studies/symplectic_figure.py OUT.png BAND_DIR STICK_DIR

BAND_DIR: output of band_capture.py (band_*.nc); STICK_DIR: output of sticking_times.py
(episodes.nc). Left: in-band occupation (orbits per 5 n bin, normalised) of the three maps
on the same starts, with their capture counts. Right: survival function of the sticking
episodes longer than 100 orbits, per map, on the same 32 starts.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

LABELS = {
    "symplectic": "symplectic",
    "theta-star_bicubic": "theta-star bicubic",
    "theta-star_linear": "theta-star linear",
}

if __name__ == "__main__":
    out, band, stick = (Path(a) for a in sys.argv[1:4])
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    ax = axes[0]
    for key, label in LABELS.items():
        path = band / f"band_{key}.nc"
        if not path.exists():
            continue
        ds = xr.open_dataset(path)
        h = ds.omega_hist.values.astype(float)
        cap = ds.captured.values.astype(bool) & (ds.capture_orbit.values > 0)
        ax.step(
            ds.omega_bin.values,
            h / h.sum() / 5.0,
            where="mid",
            label=f"{label}: {int(cap.sum())} captures in {float(ds.orbits_run.sum()):.2g} orbits",
        )
    ax.set_xlim(450, 1400)
    ax.set_xlabel("aphelion spin omega (n)")
    ax.set_ylabel("fraction of in-band orbits per n")
    ax.set_title("same starts, chains stopped on leaving 472-1600 n")
    ax.legend(fontsize=8)
    ax = axes[1]
    ep = xr.open_dataset(stick / "episodes.nc")
    for method in dict.fromkeys(ep.method.values.tolist()):
        sel = ep.method.values == method
        L = np.sort(ep.length.values[sel])
        L = L[L > 100]
        if L.size == 0:
            continue
        surv = 1.0 - np.arange(L.size) / L.size
        ncens = int((ep.censored.values[sel] & (ep.length.values[sel] > 100)).sum())
        ax.loglog(
            L,
            surv,
            drawstyle="steps-post",
            label=f"{method} ({L.size} episodes, {ncens} still running at the end)",
        )
    ax.set_xlabel("sticking episode length (orbits, authors' detector, 2 n band)")
    ax.set_ylabel("fraction of episodes longer")
    ax.set_title(
        f"{ep.attrs['chains']} chains x {ep.attrs['orbits']:.0e} orbits from {ep.attrs['starts']}"
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
