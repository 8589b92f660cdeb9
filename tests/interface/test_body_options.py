"""The body options (--body, --a, --e, --q, --period-years, --host-mass, --host, --sigma,
--fission-hours, --density) on every subcommand that runs a model (issue 14): wired to
`spinmodel.bodyspec.BodySpec`, one-line errors with exit code 2 and no output file."""

from __future__ import annotations

import math

import pytest
import xarray as xr
from click.testing import CliRunner
from spinmodel.cli.main import cli

from spinmodel import bodyspec

#: Every subcommand that takes a body or an orbit (resonance: each of its subcommands).
MODEL_COMMANDS = [
    ["walk"],
    ["trace"],
    ["grid"],
    ["resonance", "find"],
    ["resonance", "scan"],
    ["resonance", "verify"],
    ["portrait"],
    ["area"],
    ["plot", "fig1"],
]
BODY_OPTIONS = (
    "--body",
    "--a",
    "--e",
    "--q",
    "--period-years",
    "--host-mass",
    "--host",
    "--sigma",
    "--fission-hours",
    "--density",
)
#: (a, q) = (2.6, 0.08) au and the same orbit as (a, e).
Q_FORM = ["--a", "2.6", "--q", "0.08", "--sigma", "0.2"]
E_FORM = ["--a", "2.6", "--e", repr(1 - 0.08 / 2.6), "--sigma", "0.2"]


def run(*args):
    return CliRunner().invoke(cli, list(args))


def _command(path):
    cmd = cli
    for name in path[:2] if path[0] == "resonance" else path[:1]:
        cmd = cmd.commands[name]
    return cmd


@pytest.mark.parametrize("path", MODEL_COMMANDS, ids=lambda p: " ".join(p))
def test_every_model_command_takes_the_body_options(path):
    opts = {o for p in _command(path).params for o in getattr(p, "opts", ())}
    assert set(BODY_OPTIONS) <= opts, sorted(set(BODY_OPTIONS) - opts)
    # one option each: merged with the commands' own --e/--sigma/--body/--fission-hours
    names = [p.name for p in _command(path).params]
    assert len(names) == len(set(names))


def _out(path, tmp_path):
    return tmp_path / ("out.png" if path[0] == "plot" else "out.nc")


BAD = [
    (["--a", "1", "--q", "2", "--sigma", "0.2"], "q=2.0 au is not below a=1.0 au"),
    (["--a", "1", "--e", "1.2", "--sigma", "0.2"], "e=1.2 is out of range"),
    (["--a", "1", "--e", "0.9", "--host-mass", "-2", "--sigma", "0.2"], "host_mass_msun=-2.0"),
    (["--a", "1", "--e", "0.9", "--q", "0.5", "--sigma", "0.2"], "q=0.5 au contradicts a=1 au"),
    ([*Q_FORM, "--fission-hours", "3", "--density", "2000"], "one fission criterion"),
    (["--e", "0.9", "--sigma", "0.2", "--fission-hours", "3"], "--fission-hours=3.0 needs a body"),
    (["--e", "0.9", "--sigma", "0.2", "--host", "white-dwarf"], "--host='white-dwarf' needs an"),
    (["--body", "2006 HY51", "--q", "0.08"], "not both"),
    (["--a", "2.6", "--q", "0.08"], "no assumed sigma"),
]


@pytest.mark.parametrize("path", MODEL_COMMANDS, ids=lambda p: " ".join(p))
def test_bad_or_contradictory_bodies_are_one_line_exit_2_no_output(path, tmp_path):
    out = _out(path, tmp_path)
    for args, fragment in BAD:
        res = run(*path, *args, "-o", str(out))
        assert res.exit_code == 2, (path, args, res.output)
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and fragment in lines[0], (path, args, res.output)
        assert "Traceback" not in res.output
        assert list(tmp_path.iterdir()) == [], (path, args)


def _walk(tmp_path, name, body_args):
    out = tmp_path / name
    res = run(
        "walk",
        *body_args,
        "--method",
        "exact",
        "--chains",
        "2",
        "--orbits",
        "20",
        "--omega0-min",
        "100",
        "--omega0-max",
        "200",
        "--workers",
        "1",
        "-o",
        str(out),
    )
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        return ds.attrs["e"], ds.attrs["fission_omega"], res.output


def test_walk_q_form_equals_e_form_and_has_the_orbits_fission_spin(tmp_path):
    e_q, f_q, text = _walk(tmp_path, "q.nc", Q_FORM)
    e_e, f_e, _ = _walk(tmp_path, "e.nc", E_FORM)
    body, _, _ = bodyspec.BodySpec(a_au=2.6, q_au=0.08, sigma=0.2).resolve()
    assert e_q == pytest.approx(1 - 0.08 / 2.6, rel=1e-12) and e_e == pytest.approx(e_q)
    assert f_q == pytest.approx(f_e, rel=1e-12) and f_q == pytest.approx(body.fission_omega)
    assert math.isfinite(f_q)
    # spins shown in rad/day and as rotation periods, times in years (a period is known)
    assert "rad/d" in text and "P_rot" in text and " yr" in text
    # another fission criterion changes the fission spin in n by the period ratio
    _, f_6h, _ = _walk(tmp_path, "f6.nc", [*Q_FORM, "--fission-hours", "6"])
    assert f_6h == pytest.approx(f_q / 2, rel=1e-12)
    # a white dwarf host: the same orbit is slower, n smaller, the fission spin larger in n
    _, f_wd, _ = _walk(tmp_path, "wd.nc", [*Q_FORM, "--host", "white-dwarf"])
    assert f_wd == pytest.approx(f_q / math.sqrt(0.6), rel=1e-9)


def test_walk_explicit_model_has_no_fission_spin_and_no_years(tmp_path):
    e, f, text = _walk(tmp_path, "x.nc", ["--e", "0.9684", "--sigma", "0.2"])
    assert e == 0.9684 and math.isinf(float(f))
    assert "rad/d" not in text and " yr" not in text


def test_trace_grid_area_portrait_plot_run_on_an_orbit(tmp_path):
    e = 1 - 0.08 / 2.6
    res = run(
        "trace", *Q_FORM, "--integrator", "fast", "--orbits", "3", "-o", str(tmp_path / "t.nc")
    )
    assert res.exit_code == 0, res.output
    assert "3 orbits = 12.6 yr" in res.output and "rad/d" in res.output
    with xr.open_dataset(tmp_path / "t.nc") as ds:
        assert ds.attrs["e"] == pytest.approx(e, rel=1e-12) and ds.attrs["sigma"] == 0.2
    grid = [
        "--omega-min",
        "0",
        "--omega-max",
        "40",
        "--omega-step",
        "20",
        "--theta-points",
        "3",
        "--workers",
        "1",
    ]
    res = run("grid", *Q_FORM, *grid, "-o", str(tmp_path / "g.nc"))
    assert res.exit_code == 0, res.output
    with xr.open_dataset(tmp_path / "g.nc") as ds:
        assert ds.attrs["e"] == pytest.approx(e, rel=1e-12)
    res = run(
        "area",
        *Q_FORM,
        "--exact",
        "--omega-points",
        "2",
        "--theta-points",
        "1",
        "-o",
        str(tmp_path / "a.nc"),
    )
    assert res.exit_code == 0 and "rad/d" in res.output, res.output
    with xr.open_dataset(tmp_path / "a.nc") as ds:
        assert ds.attrs["e"] == pytest.approx(e, rel=1e-12)
    # no theta-star store is bundled for this e: the library says so, nothing is written
    res = run("area", *Q_FORM, "-o", str(tmp_path / "a2.nc"))
    assert res.exit_code == 2 and "no bundled theta-star store" in res.output
    assert not (tmp_path / "a2.nc").exists()
    res = run(
        "portrait",
        *Q_FORM,
        "--omega-min",
        "960",
        "--omega-max",
        "961",
        "--max-period",
        "1",
        "--no-area",
        "--no-barrier",  # the barrier search (Greene, minutes) is not what is tested here
        "--sea-orbits",
        "10",
        "-o",
        str(tmp_path / "p.nc"),
    )
    assert res.exit_code == 0, res.output
    with xr.open_dataset(tmp_path / "p.nc") as ds:
        assert ds.attrs["e"] == pytest.approx(e, rel=1e-12)
    res = run("plot", "fig1", *Q_FORM, "--quick", "--orbits", "3", "-o", str(tmp_path / "f.png"))
    assert res.exit_code == 0 and (tmp_path / "f.png").exists(), res.output


def test_catalogue_body_with_its_own_e_via_an_orbit_uses_the_bundled_store(tmp_path):
    # (a, e) of 2006 HY51 describe a custom body with its e: the store is found by e
    out = tmp_path / "w.nc"
    args = ["--a", "2.59", "--e", "0.9684", "--sigma", "0.2", "--chains", "2", "--orbits", "200"]
    res = run("walk", *args, "--workers", "1", "-o", str(out))
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        assert "hy51" in ds.attrs["surrogate"] and math.isfinite(float(ds.attrs["fission_omega"]))
