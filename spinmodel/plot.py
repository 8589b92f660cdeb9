"""Plots of spinmodel datasets (matplotlib: the optional ``plot`` extra)."""

from __future__ import annotations

import numpy as np

from .errors import ParameterError


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise ParameterError("plots need matplotlib: pip install 'spinmodel[plot]'") from exc
    return plt


def plot_dataset(ds, var=None, ax=None, **kwargs):
    """Surface of a store (``var`` over omega and angle) or omega against orbit for a trace."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4.5))
    kind = ds.attrs.get("kind")
    if kind in ("random-theta", "theta-star"):
        var = var or "d_omega"
        tdim = "theta" if kind == "random-theta" else "theta_star"
        da = ds[var]
        mesh = ax.pcolormesh(ds.omega.values, ds[tdim].values, da.values.T, shading="auto",
                             **kwargs)
        ax.figure.colorbar(mesh, ax=ax, label=f"{var} [{da.attrs.get('units', '')}]")
        ax.set_xlabel("aphelion spin rate omega [n]")
        ax.set_ylabel(f"{tdim} [rad]")
        ax.set_title(f"{kind} store, e={ds.attrs.get('e')}, sigma={ds.attrs.get('sigma')}")
    elif "orbit" in ds.dims and "omega" in ds:
        ax.plot(ds.orbit.values, ds.omega.values, ".", ms=3, **kwargs)
        ax.set_xlabel("orbit")
        ax.set_ylabel("aphelion spin rate omega [n]")
    elif "E" in ds.dims:
        ax.plot(ds.E.values, ds.omega.values, **kwargs)
        ax.set_xlabel("eccentric anomaly E [rad]")
        ax.set_ylabel("spin rate omega [n]")
    else:
        raise ParameterError(f"no default plot for a {kind!r} dataset")
    return ax


def plot_update_curve(ds, omega: float, var: str = "d_omega", ax=None, method="bicubic",
                      points: int = 361):
    """The store's update function at fixed omega over the angle (paper Fig. 3 style)."""
    from .surrogate import Surrogate

    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    sur = Surrogate(ds, method=method)
    angle = np.linspace(0, np.pi, points)
    ax.plot(angle, sur.evaluate(var, angle, np.full(points, float(omega))), label=method)
    tdim = "theta" if sur.kind == "random-theta" else "theta_star"
    sel = ds[var].sel(omega=omega, method="nearest")
    ax.plot(ds[tdim].values, sel.values, "o", label=f"nodes at {float(sel.omega):g} n")
    ax.set_xlabel(f"{tdim} [rad]")
    ax.set_ylabel(f"{var} [{ds[var].attrs.get('units', '')}]")
    ax.legend()
    return ax
