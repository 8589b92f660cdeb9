"""netCDF input and output: atomic writes, checked reads."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import xarray as xr

from .errors import StoreError


def encoding_for(ds: xr.Dataset, *, complevel: int = 4) -> dict:
    """zlib compression for every floating or integer data variable."""
    enc = {}
    for name, var in ds.data_vars.items():
        if var.dtype.kind in "fiu":
            enc[name] = {"zlib": True, "complevel": complevel}
    return enc


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_netcdf_atomic(ds: xr.Dataset, path, *, compress: bool = True) -> Path:
    """Write ``ds`` to ``path`` as netCDF4 through a temporary file and a rename.

    A reader never sees a half-written file: the data go to a temporary file in the same
    folder, which replaces ``path`` only once it is complete.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise StoreError(f"cannot write {str(path)!r}: folder {str(folder)!r} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4",
                     encoding=encoding_for(ds) if compress else None)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def open_checked(path, *, required: tuple[str, ...] = ()) -> xr.Dataset:
    """Open a netCDF file fully into memory, naming the file and the problem on failure."""
    path = Path(path)
    if not path.exists():
        raise StoreError(f"{str(path)!r} does not exist")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds = ds.load()
    except Exception as exc:  # netCDF4 raises OSError, RuntimeError or ValueError
        raise StoreError(f"{str(path)!r} is not a readable netCDF file "
                         f"(truncated or corrupted?): {exc}") from None
    missing = [v for v in required if v not in ds.variables]
    if missing:
        raise StoreError(f"{str(path)!r} lacks variable(s) {', '.join(missing)}")
    return ds
