"""Provenance attributes written into every dataset."""

from __future__ import annotations

import datetime as _dt
import os
import platform
import shlex
import sys
from importlib import metadata

from . import bodies

#: The numeric libraries whose versions can change results (numba matters for bit-identity).
LIBRARIES = ("numpy", "scipy", "numba", "casadi", "xarray", "netCDF4")

#: CF version the datasets follow (names, units strings, flags, history).
CONVENTIONS = "CF-1.10"

#: How to read the units strings: the toolkit's natural units are not UDUNITS units.
UNITS_NOTE = (
    "spin rates in units 'n' are multiples of the orbital mean motion n, and times in '1/n' "
    "are in units of 1/n: n is not a UDUNITS unit (it depends on the orbit); where the body "
    "is known, n in rad/day is the global attribute mean_motion_rad_per_day. Angles are in "
    "rad from the pericentre direction; '1' is dimensionless."
)


def package_version() -> str:
    """The installed spinmodel version."""
    try:
        return metadata.version("spinmodel")
    except metadata.PackageNotFoundError:  # running from a source tree
        return "0+unknown"


def library_version(name: str) -> str:
    """Installed version of ``name`` ("not installed" when absent)."""
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        mod = sys.modules.get(name)
        return getattr(mod, "__version__", "not installed")


#: The command line a front end is running (`set_command`); None: ``sys.argv``.
_COMMAND: list[str] | None = None


def set_command(argv: list[str] | None) -> None:
    """Record the command a front end runs (e.g. the CLI invoked in-process); None resets."""
    global _COMMAND
    _COMMAND = None if argv is None else [str(a) for a in argv]


def command_line() -> str:
    """The command that is running, with the program's path reduced to its name."""
    argv = list(_COMMAND if _COMMAND is not None else sys.argv) or [""]
    argv[0] = os.path.basename(argv[0])
    return " ".join(shlex.quote(a) for a in argv)


def now() -> str:
    """The current UTC time, ISO 8601 to the second."""
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def history_line(created: str | None = None, command: str | None = None) -> str:
    """One line of the CF ``history`` attribute: ``TIME: COMMAND``."""
    return f"{created or now()}: {command or command_line()}"


def provenance(**extra) -> dict:
    """Global attributes: versions, creation time, command line, plus ``extra``.

    None values in ``extra`` are dropped (netCDF has no null attribute); booleans become ints.
    A ``body`` in ``extra`` that is in the catalogue adds its mean motion in rad/day
    (``mean_motion_rad_per_day``), the value of the unit n.
    """
    created = now()
    command = command_line()
    attrs = {
        "Conventions": CONVENTIONS,
        "spinmodel_version": package_version(),
        "python_version": platform.python_version(),
        **{f"{lib.lower()}_version": library_version(lib) for lib in LIBRARIES},
        "created": created,
        "command": command,
        "history": history_line(created, command),
        "spinmodel_conventions": "spinmodel-1: time in 1/n, spin in n, angles in rad from "
        "pericentre",
        "units_note": UNITS_NOTE,
    }
    body = extra.get("body")
    if body:
        try:
            attrs["mean_motion_rad_per_day"] = bodies.get(body).n_rad_per_day
        except Exception:  # noqa: BLE001 - an unknown label simply has no known n
            pass
    for key, value in extra.items():
        if value is None:
            continue
        attrs[key] = int(value) if isinstance(value, bool) else value
    return attrs


def set_history(attrs: dict, meta: dict) -> dict:
    """Give ``attrs`` the first start's ``created``/``command`` and every contributing command.

    ``meta`` is a checkpoint folder's record (`spinmodel.parts.PartStore.meta`): the first
    start's provenance plus ``history``, one line per run that contributed pieces.
    """
    attrs["created"] = meta["created"]
    attrs["command"] = meta["command"]
    lines = meta.get("history") or [history_line(meta["created"], meta["command"])]
    attrs["history"] = "\n".join(lines)
    return attrs
