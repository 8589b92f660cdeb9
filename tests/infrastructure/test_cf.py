"""Every netCDF file the toolkit writes passes the CF checker (issue 26).

One output of every kind is written with small, fast parameters through the CLI, and each,
with the bundled stores of ``data/``, is run through the IOOS compliance checker with
``cf:1.10``. A file fails on any message at the checker's high priority (errors) or medium
priority (warnings, e.g. a missing ``title``); low-priority suggestions are allowed.
"""

from __future__ import annotations

import warnings
from importlib import resources
from pathlib import Path

import pytest
from click.testing import CliRunner
from spinmodel.cli.main import cli

from spinmodel import bundled
from spinmodel.provenance import NATURAL_UNITS, cf_units, units_of

#: The bundled stores, as installed (data/ of the checkout is the package spinmodel.data).
DATA = Path(str(resources.files("spinmodel.data")))
BUNDLED = [DATA / name for name in sorted(set(bundled.BUNDLED.values()))]

LOW_RESONANCE = ("--omega0", "14.03", "--theta0", "0")

#: Output kind -> CLI arguments (the output path is appended as ``-o PATH``).
OUTPUTS = {
    "trace_fast": ["trace", "--integrator", "fast", "--orbits", "3"],
    "trace_3d": ["trace", "--model", "3d", "--orbits", "2"],
    "grid_random_theta": [
        "grid",
        *("--omega-min", "0", "--omega-max", "40", "--omega-step", "20"),
        *("--theta-points", "3", "--workers", "1"),
    ],
    "grid_theta_star": [
        "grid",
        "--kind",
        "theta-star",
        *("--omega-min", "900", "--omega-max", "900.52", "--theta-points", "5"),
        *("--workers", "1"),
    ],
    "grid_symplectic": [
        "grid",
        *("--kind", "symplectic", "--omega-min", "960", "--omega-max", "980"),
    ],
    "walk": ["walk", "--chains", "2", "--orbits", "200", "--workers", "1"],
    # the elliptic period-1 point at 14.0322 n (theta 0): seconds, where 966.5 n takes ten
    "resonance_find": ["resonance", "find", *LOW_RESONANCE, "--island-orbits", "10"],
    "resonance_scan": [
        "resonance",
        "scan",
        *("--omega-min", "13.9", "--omega-max", "14.2", "--no-island"),
    ],
    "resonance_verify": [
        "resonance",
        "verify",
        *LOW_RESONANCE,
        *("--integrator", "fast", "--orbits", "3"),
    ],
    "portrait": [
        "portrait",
        *("--omega-min", "960", "--omega-max", "961", "--max-period", "1"),
        *("--no-area", "--sea-orbits", "10", "--no-barrier"),
    ],
    "area": ["area", "--omega-points", "5", "--theta-points", "4"],
    "breakup_verdict": ["breakup", "--body", "2006 HY51"],
    "breakup_atlas": ["breakup", "--e-count", "2", "--sigma", "0.2", "--workers", "1"],
    "forecast": ["forecast", "--body", "2006 HY51", "--period-hours", "84", "--samples", "10"],
    # with the YORP torque (issue 30): each command that runs it
    "trace_yorp": [
        "trace",
        *("--body", "2006 HY51", "--yorp", "0.01", "--omega0", "600"),
        *("--integrator", "engine", "--orbits", "3"),
    ],
    "trace_3d_yorp": [
        "trace",
        *("--model", "3d", "--body", "2006 HY51", "--yorp", "0.01", "--omega0", "600"),
        *("--orbits", "2"),
    ],
    "walk_yorp": [
        "walk",
        *("--method", "theta-star", "--body", "2006 HY51", "--yorp", "0.01"),
        *("--chains", "2", "--orbits", "50", "--workers", "1"),
    ],
    "breakup_yorp_body": ["breakup", "--body", "2006 HY51", "--yorp", "0.01"],
    "breakup_yorp_boundary": ["breakup", "--yorp", "0.01", "--radius-m", "1000"],
}


def cf_problems(path: Path) -> tuple[list[str], str]:
    """The checker's high- and medium-priority messages on ``path``, and its score.

    An exception inside a check (the checker cannot read something in the file) counts as
    a problem too: the check it stopped did not pass.
    """
    from compliance_checker.runner import CheckSuite

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the checker's own deprecation notices
        if not CheckSuite.checkers:
            CheckSuite.load_all_available_checkers()
        suite = CheckSuite()
        ds = suite.load_dataset(str(path))
        try:
            groups, errors = suite.run_all(ds, ["cf:1.10"], [], [])["cf:1.10"]
            result = suite.build_structure("cf:1.10", groups, str(path), limit=2)
        finally:
            ds.close()
    msgs = [
        f"{check.name}: {msg}"
        for level in ("high_priorities", "medium_priorities")
        for check in result[level]
        for msg in check.msgs
    ]
    msgs += [f"checker failed in {name}: {exc}" for name, (exc, _tb) in errors.items()]
    return msgs, f"{result['scored_points']}/{result['possible_points']}"


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cf")
    paths = {}
    for kind, args in OUTPUTS.items():
        path = folder / f"{kind}.nc"
        res = CliRunner().invoke(cli, [*args, "-o", str(path)])
        assert res.exit_code == 0, (kind, res.output)
        paths[kind] = path
    return paths


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(OUTPUTS))
def test_every_output_kind_passes_the_cf_checker(outputs, kind):
    msgs, score = cf_problems(outputs[kind])
    assert not msgs, f"{kind} ({score}):\n" + "\n".join(msgs)


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.name)
def test_every_bundled_store_passes_the_cf_checker(path):
    msgs, score = cf_problems(path)
    assert not msgs, f"{path.name} ({score}):\n" + "\n".join(msgs)


def test_the_toolkit_units_are_written_as_udunits_units_and_read_back():
    import cf_units as udunits  # installed with the checker

    for unit, cf in NATURAL_UNITS.items():
        udunits.Unit(cf)  # raises on a unit UDUNITS does not know
        assert cf_units(unit) == {"units": cf, "spinmodel_units": unit}
        assert units_of(cf_units(unit)) == unit
    assert cf_units("rad") == {"units": "rad"} and units_of({"units": "rad"}) == "rad"
    assert units_of({"units": "n"}) == "n"  # a file written before CF units


@pytest.mark.slow
def test_the_repair_script_brings_an_old_store_to_cf_and_keeps_its_checksum(outputs, tmp_path):
    import netCDF4
    from spinmodel.data import repair_cf

    from spinmodel.surrogates import open_store

    old = tmp_path / "old.nc"
    old.write_bytes(outputs["grid_random_theta"].read_bytes())
    with netCDF4.Dataset(old, "a") as nc:  # the attributes of a store built before CF units
        for key in ("Conventions", "title", "history", "units_note"):
            nc.delncattr(key)
        nc.renameAttribute("spinmodel_conventions", "conventions")
        for var in nc.variables.values():
            if var.getncattr("units") == "1" and "spinmodel_units" in var.ncattrs():
                var.setncattr("units", var.getncattr("spinmodel_units"))
                var.delncattr("spinmodel_units")
    assert cf_problems(old)[0]
    repair_cf.main([old])
    assert cf_problems(old)[0] == []
    assert units_of(open_store(old).omega.attrs) == "n"  # the checksum still holds
    before = old.read_bytes()
    repair_cf.main([old])  # a second run changes nothing
    assert old.read_bytes() == before
