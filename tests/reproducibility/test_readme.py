"""The README's tour, executed: a documented command cannot fail.

Every line of the tour is run, in order, in one folder (so that default output names
collide as they would for a reader who types them), with the README's own arguments. Where
the README's sizes would take minutes, size options are appended (click takes the last
value of an option), and the README's own values are checked separately for what they could
break (a grid step that must divide the range, a start range inside the surrogate's band).
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
from click.testing import CliRunner
from spinmodel.cli.main import cli

README = Path(__file__).resolve().parents[2] / "README.md"

#: Appended to a tour line (by its first words) to make it cheap; None: run as written.
CHEAP = {
    "bodies": None,
    "trace --omega0 200 --orbits 400": ["--orbits", "4"],
    "trace --e 0.99 --sigma 0.1 --integrator idas": ["--orbits", "2"],
    "trace --integrator engine --orbits 1000000": ["--orbits", "20000"],  # 2 checkpoints
    "grid --kind theta-star": ["--omega-max", "901.56"],  # 7 of the 771 rows
    "grid --check ts.nc": ["--samples", "4"],
    "walk": ["--chains", "3", "--orbits", "20000"],
    "walk --method theta-star": ["--chains", "2", "--orbits", "20000"],
    "resonance verify": ["--orbits", "3"],
    "resonance scan": ["--omega-min", "966.2", "--omega-max", "966.8", "--no-island"],
    "area": ["--omega-points", "11", "--theta-points", "8"],
    "grid --kind symplectic": ["--omega-min", "960", "--omega-max", "980"],
    "grid --check sym.nc": ["--samples", "10"],
    "walk --method symplectic --surrogate sym.nc": [
        "--omega0-min",
        "965",
        "--omega0-max",
        "975",
        "--chains",
        "2",
        "--orbits",
        "300",
    ],
    "walk --method symplectic --chains 64": ["--chains", "2", "--orbits", "300"],
    "plot fig2": ["--quick"],
    "portrait": ["--sea-orbits", "50"],
    "breakup --body": None,
    "breakup -o atlas.nc": ["--e-count", "2", "--sigma", "0.2", "--workers", "1"],
    "trace --model 3d": ["--orbits", "3"],
    "forecast --body": ["--samples", "40"],
    "bodies --checks": None,
}


def tour_lines() -> list[list[str]]:
    text = README.read_text()
    block = text.split("## A short tour", 1)[1].split("From Python", 1)[0]
    lines = []
    for raw in block.splitlines():
        if raw.strip().startswith("spinmodel "):
            lines.append(shlex.split(raw.split("#", 1)[0])[1:])
    return lines


def key_of(args: list[str]) -> str:
    joined = " ".join(args)
    best = max(
        (k for k in CHEAP if joined == k or joined.startswith(k + " ")), key=len, default=None
    )
    assert best is not None, f"tour line without a test entry: spinmodel {joined}"
    return best


def test_every_tour_line_has_an_entry_and_the_readme_values_are_valid():
    lines = tour_lines()
    assert len(lines) == 22, lines
    assert {key_of(a) for a in lines} == set(CHEAP)
    # the values the cheap runs replace: the README's grid is a valid grid ...
    from spinmodel.grid import DEFAULTS, GridSpec

    for args in lines:
        if args[:3] == ["grid", "--kind", "theta-star"]:
            opt = dict(zip(args[3::2], args[4::2], strict=False))
            d = DEFAULTS["theta-star"]
            spec = GridSpec(
                kind="theta-star",
                e=0.9684,
                sigma=0.2,
                omega_min=float(opt["--omega-min"]),
                omega_max=float(opt["--omega-max"]),
                omega_step=d["omega_step"],
                theta_points=d["theta_points"],
            )
            assert spec.n_omega == 771
    # ... and the symplectic walk's start range lies inside the band its sym.nc is fitted to
    sym = next(a for a in lines if a[:3] == ["grid", "--kind", "symplectic"])
    walk = next(a for a in lines if "--surrogate" in a and "sym.nc" in a)
    band = (float(sym[sym.index("--omega-min") + 1]), float(sym[sym.index("--omega-max") + 1]))
    start = (
        float(walk[walk.index("--omega0-min") + 1]),
        float(walk[walk.index("--omega0-max") + 1]),
    )
    assert band[0] < start[0] < start[1] < band[1]


@pytest.mark.slow
def test_the_tour_runs_in_order(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)
    for args in tour_lines():
        extra = CHEAP[key_of(args)] or []
        if args[0] in ("walk", "grid") and "--check" not in args:
            extra = extra + ["--workers", "1"]
        res = CliRunner().invoke(cli, args + extra)
        assert res.exit_code == 0, (args, res.output)
        assert "Traceback" not in res.output
        m = re.search(r"-o (\S+)", " ".join(args))
        if m:
            assert (tmp_path / m.group(1)).exists(), args
    for name in ("trace.nc", "walk.nc", "resonance_verify.nc", "resonance_scan.nc", "area.nc"):
        assert (tmp_path / name).exists(), name
