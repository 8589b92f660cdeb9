"""Provenance attributes written into every dataset."""

from __future__ import annotations

import datetime as _dt
import os
import shlex
import sys
from importlib import metadata


def package_version() -> str:
    """The installed spinmodel version."""
    try:
        return metadata.version("spinmodel")
    except metadata.PackageNotFoundError:  # running from a source tree
        return "0+unknown"


def command_line() -> str:
    """The command that is running, with the program's path reduced to its name."""
    argv = list(sys.argv) or [""]
    argv[0] = os.path.basename(argv[0])
    return " ".join(shlex.quote(a) for a in argv)


def provenance(**extra) -> dict:
    """Global attributes: versions, creation time, command line, plus ``extra``.

    None values in ``extra`` are dropped (netCDF has no null attribute); booleans become ints.
    """
    import casadi
    import numpy

    attrs = {
        "spinmodel_version": package_version(),
        "casadi_version": casadi.__version__,
        "numpy_version": numpy.__version__,
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "command": command_line(),
        "conventions": "spinmodel-1: time in 1/n, spin in n, angles in rad from pericentre",
    }
    for key, value in extra.items():
        if value is None:
            continue
        attrs[key] = int(value) if isinstance(value, bool) else value
    return attrs
