"""The YORP options of the CLI (issue 30 Interface and item 5): the round trip of every
published detection's acceleration through its implied coefficient and every unit the CLI
accepts, the refusals (one line, exit code 2, nothing written), the parameters recorded in
the datasets, and a zero torque reproducing today's outputs bit for bit."""

import math

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner
from spinmodel.cli.main import cli

from spinmodel import bodies, yorp
from spinmodel.errors import ParameterError
from spinmodel.radiation import (
    Radiation,
    parse_rate,
    white_dwarf_cooling_age,
    white_dwarf_luminosity,
)

#: An explicit orbit whose sea (barrier 161 n) lies below a fission spin of ~200 n.
ORBIT = ("--a", "1", "--e", "0.9", "--sigma", "0.2")


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def _detection_body(d):
    return bodies.from_orbit(a_au=d.a_au, e=d.e, density_kg_m3=d.density_kg_m3)


@pytest.mark.parametrize("unit", sorted(yorp.RATE_UNITS))
def test_every_detection_round_trips_through_every_unit(unit):
    """rate -> implied C -> rate in ``unit`` -> the text the CLI parses -> C and rate again."""
    for d in yorp.detections():
        body = _detection_body(d)
        c = d.coefficient
        rate = yorp.rate_from_coefficient(c, d.radius_m, d.density_kg_m3, d.a_au, d.e)
        assert rate == pytest.approx(d.rate_rad_per_day2, rel=1e-12)
        text = f"{yorp.from_rad_per_day2(rate, unit)!r}{unit}"
        value, got_unit = parse_rate(text)
        assert got_unit == unit
        r = Radiation(
            rate=value, rate_unit=unit, radius_m=d.radius_m, density_kg_m3=d.density_kg_m3
        )
        assert r.rate_rad_per_day2(body) == pytest.approx(d.rate_rad_per_day2, rel=1e-12)
        assert r.coefficient_for(body) == pytest.approx(c, rel=1e-12)
        # and through Y, the number the equation of motion uses
        y = r.y(body)
        back = yorp.rate_from_dimensionless(y, body.n_rad_per_day, body.e)
        assert back == pytest.approx(d.rate_rad_per_day2, rel=1e-12)


def test_a_detection_through_the_cli_records_its_coefficient(tmp_path):
    """Itokawa's measured rate given to `spinmodel trace` in each unit: the dataset records
    the coefficient the detection implies (the CLI parses, converts and writes it)."""
    d = next(x for x in yorp.detections() if "Itokawa" in x.name)
    for unit in yorp.RATE_UNITS:
        out = tmp_path / f"t_{unit.replace('/', '_')}.nc"
        text = f"{yorp.from_rad_per_day2(d.rate_rad_per_day2, unit)!r}{unit}"
        res = run("trace", "--a", d.a_au, "--e", d.e, "--sigma", "0.2", "--density",
                  d.density_kg_m3, "--radius-m", d.radius_m, "--yorp-rate", text,
                  "--omega0", "3000", "--orbits", "1", "-o", out)  # fmt: skip
        assert res.exit_code == 0, res.output
        with xr.open_dataset(out) as ds:
            assert ds.attrs["yorp_rate_unit"] == unit
            assert ds.attrs["yorp_coefficient"] == pytest.approx(d.coefficient, rel=1e-12)
            assert ds.attrs["yorp_rate_rad_per_day2"] == pytest.approx(
                d.rate_rad_per_day2, rel=1e-12
            )
            assert "YORP" in ds.attrs["integrator"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("trace", "--yorp", "0.01", "--yorp-rate", "1e-8"), "both --yorp 0.01 and --yorp-rate"),
        (
            ("trace", "--yorp", "0.01", "--luminosity", "1", "--cooling-age", "100"),
            "both --luminosity 1 and --cooling-age 100",
        ),
        (("trace", "--yorp-rate", "1e-8", "--luminosity", "0.5"), "already contains the host"),
        (("trace", "--radius-m", "100"), "--radius-m without a torque"),
        (("trace", "--yorp-rate", "1e-8furlong/day2"), "'furlong/day2' is not a spin-acceleration"),
        (("trace", "--yorp-rate", "fast"), "is not VALUE[UNIT]"),
        (("trace", "--yorp", "nan"), "--yorp=nan is not finite"),
        (("trace", "--yorp", "0.01", "--host", "white-dwarf"), "needs its luminosity"),
        (("trace", "--yorp", "0.01", "--omega0", "100"), "slower than the orbital rate"),
        (("trace", "--e", "0.9", "--sigma", "0.2", "--yorp", "0.01"), "need the orbit"),
        (("portrait", "--yorp", "0.01"), "destroys every rotational circle"),
        (("walk", "--e", "0.9", "--sigma", "0.2", "--yorp", "0.1"), "need the orbit"),
        (
            ("resonance", "find", "--yorp", "0.01"),
            "--yorp with `spinmodel resonance find`: spin-orbit resonances",
        ),
        (
            ("breakup", "--body", "2006 HY51", "--split-walks", "4"),
            "--split-walks 4 without a torque",
        ),
        (("breakup", "--yorp-rate", "1e-8", "-o", "x.nc"), "a measured rate belongs to one orbit"),
        (
            ("breakup", "--yorp", "0.01", "--split-walks", "3", "-o", "x.nc"),
            "the boundary runs no walks",
        ),
        (
            ("breakup", "--yorp", "0.01", "--host-mass", "0.5", "-o", "x.nc"),
            "--host-mass with the YORP",
        ),
        (
            ("breakup", "--body", "2006 HY51", "--yorp", "0.01", "--radius-m", "-5"),
            "--radius-m=-5.0 is out of range",
        ),
    ],
)
def test_bad_yorp_options_are_refused_in_one_line(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    res = run(*args, *(() if "-o" in args or args[0] != "trace" else ("-o", "t.nc")))
    assert res.exit_code == 2, res.output
    line = res.output.strip().splitlines()[-1]
    assert message in line, res.output
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_yorp_options_are_documented_on_every_model_command():
    for cmd in (("trace",), ("breakup",), ("walk",), ("portrait",)):
        res = run(*cmd, "--help")
        assert res.exit_code == 0
        for opt in ("--radius-m", "--yorp", "--yorp-rate", "--luminosity", "--cooling-age"):
            assert opt in res.output, (cmd, opt)


def test_zero_torque_trace_is_todays_bit_for_bit(tmp_path):
    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    common = ("trace", "--body", "2006 HY51", "--omega0", "300", "--orbits", "3")
    assert run(*common, "-o", a).exit_code == 0
    res = run(*common, "--yorp", "0", "-o", b)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        for name in x.data_vars:
            np.testing.assert_array_equal(x[name].values, y[name].values)
        assert y.attrs["yorp_coefficient"] == 0.0 and "yorp_coefficient" not in x.attrs
        assert y.attrs["yorp_radius_m"] == 609.0


@pytest.mark.slow
def test_zero_torque_breakup_is_todays_bit_for_bit(tmp_path):
    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    common = ("breakup", *ORBIT, "--fission-hours", "100", "--max-orbits", "2000")
    assert run(*common, "-o", a).exit_code == 0
    res = run(*common, "--yorp", "0", "--radius-m", "50", "-o", b)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        assert set(x.data_vars) == set(y.data_vars)
        for name in x.data_vars:
            np.testing.assert_array_equal(x[name].values, y[name].values)
        assert y.attrs["yorp_coefficient"] == 0.0


def test_breakup_with_yorp_records_the_torque_and_the_times(tmp_path):
    out = tmp_path / "y.nc"
    res = run("breakup", *ORBIT, "--fission-hours", "43.8", "--yorp-rate", "4.6e-5rad/day2",
              "--max-orbits", "5000", "-o", out)  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "drift-diffusion + transit" in res.output and "leaving the sea" in res.output
    with xr.open_dataset(out) as ds:
        assert ds.attrs["yorp_rate"] == 4.6e-5 and ds.attrs["yorp_rate_unit"] == "rad/day2"
        assert ds.attrs["yorp_drift_n_per_orbit"] > 0
        names = list(ds.method_name.values)
        med = ds.fission_time_median.values[0, names.index("diffusion")]
        chain = ds.fission_time_median.values[0, names.index("kick_chain")]
        assert med > 0 and math.isfinite(chain)
        assert float(ds.fission_fraction.values[0, -1]) == pytest.approx(1.0, abs=1e-6)


def test_mestel_law():
    """L ~ t^-1.18 far from t = 0.1 Myr (Mestel's t^-7/5 softened as fitted), and the
    cooling age the inverse of the luminosity."""
    l1, l2 = white_dwarf_luminosity(1000.0), white_dwarf_luminosity(10000.0)
    assert math.log10(l1 / l2) == pytest.approx(1.18, rel=1e-3)
    assert 5e-4 < l1 < 2e-3  # log L ~ -3 at 1 Gyr for 0.6 M_sun
    for t in (1.0, 100.0, 4500.0):
        assert white_dwarf_cooling_age(white_dwarf_luminosity(t, 0.8), 0.8) == pytest.approx(t)
    with pytest.raises(ParameterError, match="cooling_age_myr"):
        white_dwarf_luminosity(-1.0)


def test_cooling_age_sets_the_luminosity(tmp_path):
    out = tmp_path / "t.nc"
    res = run("trace", "--a", "1", "--e", "0.9", "--sigma", "0.2", "--host", "white-dwarf",
              "--yorp", "0.01", "--radius-m", "100", "--cooling-age", "1000", "--omega0", "300",
              "--orbits", "1", "-o", out)  # fmt: skip
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        assert ds.attrs["yorp_luminosity_lsun"] == pytest.approx(white_dwarf_luminosity(1000, 0.6))
        assert ds.attrs["yorp_cooling_age_myr"] == 1000.0


@pytest.mark.slow
def test_the_boundary_follows_the_transit_law(tmp_path):
    """`spinmodel breakup --yorp C` without a body: q_max over time for one radius and the
    Sun, against the closed-form transit law q ~ (C t L)^(1/2) / R (within 1 % at 4.5 Gyr,
    where the sea is a small correction), growing with time, recorded with units."""
    out = tmp_path / "b.nc"
    res = run("breakup", "--yorp", "0.01", "--radius-m", "3000", "--host", "sun", "-o", out)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        q = ds.q_max.values[0, 0, 0]
        law = ds.q_max_transit_law.values[0, 0, 0]
        assert np.all(np.diff(q) > 0)
        assert q[-1] == pytest.approx(law[-1], rel=0.01)
        assert np.all(q >= law * 0.999)  # the transit starts at the barrier, not at rest
        assert ds.q_max.attrs["units"] == "au" and ds.horizon.attrs["units"] == "yr"
        assert list(ds.host_name.values) == ["Sun"]


def test_trace_stops_where_the_rotation_average_fails(tmp_path):
    """2006 HY51 from 300 n with C = 0.01 falls below f'_peri = 249.8 n after two orbits:
    both backends (CasADi's YorpMap and the compiled engine's yorp=, two independent
    integrations) trace two orbits alike and refuse the third in the same line."""
    common = ("trace", "--yorp", "0.01", "--omega0", "300")
    a, b = tmp_path / "c.nc", tmp_path / "f.nc"
    assert run(*common, "--orbits", "2", "-o", a).exit_code == 0
    assert run(*common, "--orbits", "2", "--integrator", "fast", "-o", b).exit_code == 0
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        np.testing.assert_allclose(x.omega.values, y.omega.values, atol=1e-4)
        assert x.omega.values[-1] < 249.8
    lines = set()
    for backend in ("cvodes", "fast"):
        out = tmp_path / f"{backend}3.nc"
        res = run(*common, "--orbits", "3", "--integrator", backend, "-o", out)
        assert res.exit_code == 2, res.output
        lines.add(res.output.strip().splitlines()[-1])
        assert not out.exists()
    [line] = lines
    assert "after orbit 2, below the orbital rate at pericentre" in line


def test_trace_3d_with_the_torque_is_the_planar_trace_at_zero_obliquity(tmp_path):
    """`trace --model 3d --yorp` at obliquity 0 (the 3D stepper with the torque's spin
    component) against the planar engine with the same torque: the same spins."""
    orbit = ("--a", "1", "--e", "0.5", "--sigma", "0.2")
    torque = ("--yorp", "0.01", "--radius-m", "50")
    common = ("trace", *orbit, *torque, "--omega0", "40", "--orbits", "3", "--integrator", "fast")
    a, b = tmp_path / "p.nc", tmp_path / "s.nc"
    assert run(*common, "-o", a).exit_code == 0
    res = run(*common, "--model", "3d", "-o", b)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        np.testing.assert_allclose(y.omega_z.values, x.omega.values, atol=1e-6)
        assert y.attrs["yorp_coefficient"] == 0.01 and y.attrs["yorp_y_n2"] == x.attrs["yorp_y_n2"]
        assert x.omega.values[-1] - x.omega.values[0] > 2.5 * x.attrs["yorp_drift_n_per_orbit"]
