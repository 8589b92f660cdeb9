"""Surrogate stores opened, checked and served as interpolators.

`open_store` reads a netCDF store and refuses a truncated file, a missing variable, a
store of another model or a changed content (checksum). `Surrogate` evaluates a store's
update functions by linear or bicubic interpolation, periodic in the angle; the same
tables feed the compiled walk kernels.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from .errors import ParameterError, StoreError
from .grid import KINDS, content_checksum, spec_from_attrs, theta_dim, variables
from .interp import METHODS, interp2_many, prepare_table

OUTSIDE = ("raise", "nan", "clamp")


def open_store(
    path, *, e: float | None = None, sigma: float | None = None, kind: str | None = None
) -> xr.Dataset:
    """Open a surrogate store and check it.

    Parameters
    ----------
    path : path
        netCDF store written by `spinmodel grid`.
    e, sigma : float, optional
        The model the caller runs; a store of another model is refused.
    kind : str, optional
        Required surrogate kind.

    Raises
    ------
    StoreError
        Naming the file and the problem.
    """
    from .io import open_checked

    ds = open_checked(path)
    where = repr(str(path))
    k = ds.attrs.get("kind")
    if k not in KINDS:
        raise StoreError(f"{where} is not a spinmodel surrogate store (kind={k!r})")
    missing = [v for v in (*variables(k), "omega", theta_dim(k)) if v not in ds.variables]
    if missing:
        raise StoreError(f"{where} lacks variable(s) {', '.join(missing)}")
    try:
        spec = spec_from_attrs(ds.attrs)
    except StoreError as exc:
        raise StoreError(f"{where}: {exc}") from None
    if ds.attrs.get("checksum") != content_checksum(ds):
        raise StoreError(f"{where}: content checksum does not match (file altered or corrupted)")
    if kind is not None and k != kind:
        raise StoreError(f"{where} is a {k!r} store; this method needs {kind!r}")
    for name, want in (("e", e), ("sigma", sigma)):
        if want is not None and not math.isclose(getattr(spec, name), want, rel_tol=1e-12):
            raise StoreError(
                f"{where} was built for {name}={getattr(spec, name)!r}, "
                f"not the requested {name}={want!r}; build one with "
                "`spinmodel grid` for this model"
            )
    return ds


class Surrogate:
    """Interpolated update functions of a store.

    Parameters
    ----------
    ds : xarray.Dataset or path
        A store (see `open_store`).
    method : {"bicubic", "linear"}
        Interpolation.
    outside : {"raise", "nan", "clamp"}
        Policy for omega outside the grid: raise `ParameterError`, return NaN, or clamp
        omega to the nearest edge (explicit; never the default).
    """

    def __init__(self, ds, method: str = "bicubic", outside: str = "raise") -> None:
        if not isinstance(ds, xr.Dataset):
            ds = open_store(Path(ds))
        if method not in METHODS:
            raise ParameterError(
                f"interpolation={method!r} is unknown; accepted: "
                + ", ".join(repr(m) for m in METHODS)
            )
        if outside not in OUTSIDE:
            raise ParameterError(
                f"outside={outside!r} is unknown; accepted: " + ", ".join(repr(o) for o in OUTSIDE)
            )
        self.ds = ds
        self.kind = ds.attrs["kind"]
        self.spec = spec_from_attrs(ds.attrs)
        self.method = method
        self.method_code = METHODS[method]
        self.outside = outside
        self.omega0 = float(ds.omega.values[0])
        self.d_omega_step = float(self.spec.omega_step)
        self.omega_max = float(ds.omega.values[-1])
        self.tables = {
            v: prepare_table(ds[v].values[:, :-1], self.method_code) for v in variables(self.kind)
        }

    @property
    def e(self) -> float:
        return self.spec.e

    @property
    def sigma(self) -> float:
        return self.spec.sigma

    def _omega(self, omega):
        omega = np.asarray(omega, dtype=float)
        out = (omega < self.omega0) | (omega > self.omega_max) | ~np.isfinite(omega)
        if np.any(out):
            if self.outside == "raise":
                bad = float(omega[out].flat[0])
                raise ParameterError(
                    f"omega={bad!r} is outside the surrogate; accepted: "
                    f"[{self.omega0:g}, {self.omega_max:g}] n"
                )
            if self.outside == "clamp":
                omega = np.clip(omega, self.omega0, self.omega_max)
        return omega

    def evaluate(self, var: str, angle, omega) -> np.ndarray:
        """Interpolate variable ``var`` at (angle, omega); angle in rad (period pi)."""
        if var not in self.tables:
            raise ParameterError(
                f"variable {var!r} is not in a {self.kind!r} store; accepted: "
                + ", ".join(self.tables)
            )
        omega = self._omega(omega)
        angle, omega = np.broadcast_arrays(np.asarray(angle, float), omega)
        out = np.empty(omega.size)
        interp2_many(
            self.tables[var],
            self.omega0,
            self.d_omega_step,
            self.method_code,
            np.ascontiguousarray(omega.ravel()),
            np.ascontiguousarray(angle.ravel()),
            out,
        )
        return out.reshape(omega.shape)

    def d_omega(self, angle, omega) -> np.ndarray:
        """Spin update at aphelion angle (random-theta) or theta* (theta-star), units of n."""
        return self.evaluate("d_omega", angle, omega)

    def d_phi(self, theta_star, omega) -> np.ndarray:
        """Phase update of the theta-star map, rad."""
        return self.evaluate("d_phi", theta_star, omega)
