"""One meaning per word on the command line (issue 27, "Names"): the new spellings, and the
old ones kept as deprecated aliases for one release with the same result bit for bit."""

from __future__ import annotations

import re

import pytest
import xarray as xr
from click.testing import CliRunner
from spinmodel.cli.main import cli

#: Attributes that name the run rather than its result.
RUN_ATTRS = ("created", "history", "command")
DEPRECATED = re.compile(r"^DeprecationWarning: (\S+ \S+) is deprecated .*; use (\S+ \S+) ")


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def deprecations(res) -> list[tuple[str, str]]:
    """(old, new) of every deprecation line on standard error."""
    return [m.groups() for m in map(DEPRECATED.match, res.stderr.splitlines()) if m]


def result_of(path) -> xr.Dataset:
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    for key in RUN_ATTRS:
        ds.attrs.pop(key, None)
    return ds


def printed(res, out) -> str:
    """Standard output without the output's name and the wall times ("in 2.1 s")."""
    return re.sub(r"\bin [0-9.]+ s\b", "in T s", res.stdout.replace(str(out), "OUT"))


def same_run(tmp_path, old_args, new_args, old, new, *, out_option=("-o",)):
    """Run ``old_args`` and ``new_args``; the old prints one deprecation line naming
    ``new`` and writes the dataset the new one writes (beyond the run's attributes)."""
    a, b = tmp_path / "old.nc", tmp_path / "new.nc"
    res_old = run(*old_args, *out_option, a)
    res_new = run(*new_args, *out_option, b)
    assert res_old.exit_code == 0, res_old.output
    assert res_new.exit_code == 0, res_new.output
    assert deprecations(res_old) == [(old, new)], res_old.stderr
    assert deprecations(res_new) == [] and "DeprecationWarning" not in res_new.output
    da, db = result_of(a), result_of(b)
    assert da.identical(db), (da, db)
    assert printed(res_old, a) == printed(res_new, b)
    return da


# ------------------------------------------------------------------ the same result
def test_trace_integrator_fast_is_engine(tmp_path):
    args = ("trace", "--orbits", 3, "--omega0", 50, "--integrator")
    ds = same_run(tmp_path, (*args, "fast"), (*args, "engine"), "--integrator fast",
                  "--integrator engine")  # fmt: skip
    assert ds.attrs["integrator"].startswith("fast tol=")  # the library's provenance word
    res = run(*args, "engine", "-o", tmp_path / "shown.nc")
    assert " with engine tol=1e-10: " in res.stdout, res.stdout  # the CLI's word, printed


@pytest.mark.slow
def test_trace_3d_integrator_fast_is_engine(tmp_path):
    args = ("trace", "--model", "3d", "--obliquity", 20, "--omega0", 30, "--orbits", 2)
    same_run(tmp_path, (*args, "--integrator", "fast"), (*args, "--integrator", "engine"),
             "--integrator fast", "--integrator engine")  # fmt: skip


def test_walk_method_fast_is_random_theta_and_the_default(tmp_path):
    args = ("walk", "--chains", 2, "--orbits", 3000, "--seed", 5, "--workers", 1)
    ds = same_run(tmp_path, (*args, "--method", "fast"), (*args, "--method", "random-theta"),
                  "--method fast", "--method random-theta")  # fmt: skip
    assert ds.attrs["method"] == "random-theta"
    res = run(*args, "-o", tmp_path / "default.nc")  # no --method: random-theta
    assert res.exit_code == 0 and not deprecations(res), res.output
    assert result_of(tmp_path / "default.nc").identical(ds)


def test_walk_method_fast_with_a_resolution(tmp_path):
    args = ("walk", "--chains", 1, "--orbits", 1000, "--resolution", "paper", "--workers", 1)
    same_run(tmp_path, (*args, "--method", "fast"), (*args, "--method", "random-theta"),
             "--method fast", "--method random-theta")  # fmt: skip


@pytest.mark.slow
def test_scan_refine_is_integrator(tmp_path):
    band = ("resonance", "scan", "--omega-min", 966.3, "--omega-max", 966.7, "--no-island")
    for old_value, new_value in (("fast", "engine"), ("casadi", "cvodes")):
        (tmp_path / old_value).mkdir()
        ds = same_run(tmp_path / old_value, (*band, "--refine", old_value),
                      (*band, "--integrator", new_value), f"--refine {old_value}",
                      f"--integrator {new_value}")  # fmt: skip
        assert ds.sizes["point"] >= 1
    # and the integrator's own deprecated value
    (tmp_path / "alias").mkdir()
    same_run(tmp_path / "alias", (*band, "--integrator", "fast"), (*band, "--integrator", "engine"),
             "--integrator fast", "--integrator engine")  # fmt: skip


@pytest.mark.slow
def test_verify_integrator_fast_is_engine(tmp_path):
    args = ("resonance", "verify", "--orbits", 3, "--integrator")
    same_run(tmp_path, (*args, "fast"), (*args, "engine"), "--integrator fast",
             "--integrator engine")  # fmt: skip


def test_grid_and_its_check_integrator_fast_is_engine(tmp_path):
    args = ("grid", "--omega-min", 100, "--omega-max", 140, "--omega-step", 20,
            "--theta-points", 5, "--workers", 1, "--integrator")  # fmt: skip
    same_run(tmp_path, (*args, "fast"), (*args, "engine"), "--integrator fast",
             "--integrator engine")  # fmt: skip
    store = tmp_path / "new.nc"
    old = run("grid", "--check", store, "--samples", 3, "--integrator", "fast")
    new = run("grid", "--check", store, "--samples", 3, "--integrator", "engine")
    assert old.exit_code == 0 == new.exit_code, old.output + new.output
    assert deprecations(old) == [("--integrator fast", "--integrator engine")]
    assert old.stdout == new.stdout


# ------------------------------------------------------------------ --help
@pytest.mark.parametrize(
    ("command", "shown"),
    [
        (("walk",), "--method [random-theta|theta-star|symplectic|exact]"),
        (("trace",), "--integrator [cvodes|idas|engine]"),
        (("grid",), "--integrator [cvodes|idas|engine]"),
        (("resonance", "verify"), "--integrator [cvodes|idas|engine]"),
        (("resonance", "scan"), "--integrator [cvodes|engine]"),
    ],
)
def test_help_shows_the_new_spellings_only(command, shown):
    res = run(*command, "--help")
    assert res.exit_code == 0, res.output
    text = " ".join(res.output.split())
    assert shown in text
    assert "--refine" not in text  # the deprecated option is hidden
    assert not re.search(r"\[[^]]*\bfast\b[^]]*\]", text), text  # no `fast` among choices
    assert "fast engine" not in text and "[default: fast]" not in text


def test_no_command_help_calls_the_engine_fast():
    for command in ("area", "plot", "grid", "trace", "walk"):
        text = " ".join(run(command, "--help").output.split())
        assert "fast engine" not in text and "fast-engine" not in text, command


# ------------------------------------------------------------------ bad values
def one_line_exit_2(res, text):
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and text in lines[0], res.output
    assert "Traceback" not in res.output


@pytest.mark.parametrize(
    ("args", "text"),
    [
        (("trace", "--integrator", "rk4"), "'rk4' is not one of 'cvodes', 'idas', 'engine'"),
        (("walk", "--method", "slow"), "'slow' is not one of 'random-theta', 'theta-star'"),
        (("resonance", "scan", "--integrator", "idas"), "'idas' is not one of 'cvodes', 'engine'"),
        (("resonance", "scan", "--refine", "newton"), "'newton' is not one of 'casadi', 'fast'"),
        (
            ("resonance", "scan", "--refine", "fast", "--integrator", "engine"),
            "--integrator with --refine, its deprecated spelling; accepted: --integrator",
        ),
        # an old spelling with another bad value: the error alone, one line
        (("trace", "--integrator", "fast", "--orbits", 0), "orbits=0"),
        (("walk", "--method", "fast", "--chains", 0), "chains=0"),
        (
            ("walk", "--method", "theta-star", "--resolution", "paper"),
            "--resolution with --method theta-star",
        ),
    ],
)
def test_bad_values_one_line_exit_2_nothing_written(tmp_path, args, text):
    out = tmp_path / "o.nc"
    one_line_exit_2(run(*args, "-o", out), text)
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ the library's names
def test_the_engine_is_the_backend_engine_and_fast_its_alias():
    from spinmodel.exact import EngineBackend, backend_class, make_backend
    from spinmodel.registry import BACKEND_ALIASES, EXACT_BACKENDS, INTEGRATORS

    assert "engine" in EXACT_BACKENDS and "fast" not in EXACT_BACKENDS
    assert BACKEND_ALIASES == {"fast": "engine"}
    assert backend_class("fast") is backend_class("engine") is EngineBackend
    assert type(make_backend("fast")) is EngineBackend
    assert make_backend("fast", tol=1e-11).tol == make_backend("engine", tol=1e-11).tol
    assert INTEGRATORS == ("cvodes", "idas", "engine")
