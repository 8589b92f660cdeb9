"""The rows of the second hostile new-user trial (issue 26), one test (or more) per row.

Each test runs the trial's command (or its library equivalent) on small sizes and checks
that it is refused with one line naming the value and what is accepted, before any work
and before any output, ``.parts`` folder or lock exists, or that it now does the right thing.
"""

import errno
import math
import os
import socket
import stat
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner
from spinmodel.cli.main import cli

from spinmodel import bodies
from spinmodel.area import check_grid
from spinmodel.breakup.atlas import build_atlas
from spinmodel.breakup.report import body_report
from spinmodel.bundled import bundled_path
from spinmodel.errors import IntegrationError, ParameterError, StoreError, UnknownBodyError
from spinmodel.executor import SerialExecutor
from spinmodel.grid import GridBuild, GridSpec, content_checksum
from spinmodel.io import toolkit_data_folders, write_netcdf_atomic
from spinmodel.parts import PartStore
from spinmodel.surrogates import open_store, surrogate_for


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def one_line_exit_2(res, text):
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert text in lines[0], res.output
    assert "Traceback" not in res.output and "np.float64" not in res.output
    return lines[0]


def nothing_left(folder, keep=()):
    """No output, no .parts folder, no lock, no temporary in ``folder``."""
    left = sorted(p.name for p in folder.iterdir() if p.name not in keep)
    assert left == [], left


# ----------------------------------------------------------------------------- row 1
@pytest.mark.parametrize("name", ["", " ", "\t "])
def test_row01_empty_body_name_matches_nothing(name):
    with pytest.raises(UnknownBodyError, match="empty"):
        bodies.get(name)


def test_row01_trace_and_breakup_refuse_an_empty_body(tmp_path):
    out = tmp_path / "b2.nc"
    for name in ("", " "):
        args = ("--body", name, "--sigma", "0.2", "--orbits", 3, "--integrator", "fast")
        one_line_exit_2(run("trace", *args, "-o", out), "known bodies")
        one_line_exit_2(run("breakup", "--body", name), "known bodies")
    nothing_left(tmp_path)


# ----------------------------------------------------------------------------- row 12
def test_row12_seed_upper_bound_is_accepted(tmp_path):
    out = tmp_path / "w.nc"
    res = run("walk", "--seed", 2**64 - 1, "--chains", 1, "--orbits", 50, "--workers", 1,
              "-o", out)  # fmt: skip
    assert res.exit_code == 0, res.output
    one_line_exit_2(
        run("walk", "--seed", 2**64, "--chains", 1, "--orbits", 50, "-o", tmp_path / "x.nc"),
        "[0, 18446744073709551615]",
    )


# ----------------------------------------------------------------------------- row 14
def test_row14_walk_orbit_count_beyond_int64_refused_up_front(tmp_path):
    line = one_line_exit_2(
        run("walk", "--orbits", 10**20, "--chains", 2, "--workers", 1, "-o", tmp_path / "w.nc"),
        "orbits=100000000000000000000 is out of range",
    )
    assert "[1, 1000000000000000000]" in line
    nothing_left(tmp_path)


# ----------------------------------------------------------------------------- stores
def small_spec(**kw):
    base = dict(
        kind="random-theta",
        e=0.9684,
        sigma=0.2,
        omega_min=-1000.0,
        omega_max=2000.0,
        omega_step=100.0,
        theta_points=5,
        integrator="fast",
        tol=1e-10,
        body="2006 HY51",
    )
    base.update(kw)
    return GridSpec(**base)


def altered(src, dst, value, var="d_omega", count=1):
    """A copy of a store with ``count`` nodes set to ``value`` and a recomputed checksum."""
    with xr.open_dataset(src) as ds:
        ds = ds.load()
    a = ds[var].values.copy()
    a.flat[:count] = value
    ds[var] = (ds[var].dims, a, ds[var].attrs)
    ds.attrs["checksum"] = content_checksum(ds)
    write_netcdf_atomic(ds, dst)
    return dst


@pytest.fixture(scope="module")
def rt_store(tmp_path_factory):
    out = tmp_path_factory.mktemp("rt") / "rt.nc"
    GridBuild(small_spec(), out).run(SerialExecutor())
    return out


@pytest.fixture(scope="module")
def ts_store(tmp_path_factory):
    out = tmp_path_factory.mktemp("ts") / "ts.nc"
    spec = small_spec(kind="theta-star", omega_min=195.0, omega_max=210.0, omega_step=1.0)
    GridBuild(spec, out).run(SerialExecutor())
    return out


# ----------------------------------------------------------------------------- row 2
@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_row02_store_with_non_finite_nodes_refused_for_a_walk(rt_store, tmp_path, value):
    bad = altered(rt_store, tmp_path / "s.nc", value)
    with pytest.raises(StoreError, match="non-finite"):
        open_store(bad)
    out = tmp_path / "x.nc"
    res = run("walk", "--surrogate", bad, "--chains", 4, "--orbits", 2000, "--omega0-min", 250,
              "--omega0-max", 350, "--workers", 1, "-o", out)  # fmt: skip
    one_line_exit_2(res, "d_omega holds 1 non-finite value(s)")
    nothing_left(tmp_path, keep=("s.nc",))
    # the clean store still walks
    res = run("walk", "--surrogate", rt_store, "--chains", 2, "--orbits", 200, "--omega0-min",
              250, "--omega0-max", 350, "--workers", 1, "-o", out)  # fmt: skip
    assert res.exit_code == 0, res.output


def test_row02_theta_star_and_symplectic_stores_are_checked_too(ts_store, tmp_path):
    bad = altered(ts_store, tmp_path / "ts.nc", np.nan, var="d_phi", count=3)
    with pytest.raises(StoreError, match="d_phi holds 3 non-finite"):
        open_store(bad)
    sym = altered(bundled_path("2006 HY51", 0.2, "symplectic"), tmp_path / "sy.nc", np.inf,
                  var="V_coef")  # fmt: skip
    with pytest.raises(StoreError, match="V_coef holds 1 non-finite"):
        open_store(sym)


# ----------------------------------------------------------------------------- row 7
def test_row07_area_on_a_store_with_nan_nodes_is_one_line(ts_store, tmp_path):
    bad = altered(ts_store, tmp_path / "nan_ts.nc", np.nan)
    out = tmp_path / "a.nc"
    res = run("area", "--surrogate", bad, "--omega-min", 200.5, "--omega-max", 203,
              "--omega-points", 3, "--theta-points", 2, "-o", out)  # fmt: skip
    one_line_exit_2(res, "non-finite")
    nothing_left(tmp_path, keep=("nan_ts.nc",))
    res = run("area", "--surrogate", ts_store, "--omega-min", 200.5, "--omega-max", 203,
              "--omega-points", 3, "--theta-points", 2, "-o", out)  # fmt: skip
    assert res.exit_code == 0, res.output


# ----------------------------------------------------------------------------- row 9
def test_row09_area_grid_has_a_size_cap(tmp_path):
    res = run("area", "--omega-points", 100_000_000, "--theta-points", 100_000, "-o",
              tmp_path / "a.nc")  # fmt: skip
    one_line_exit_2(res, "area grid points (omega x theta) = 1e+13 is more than this toolkit")
    nothing_left(tmp_path)
    with pytest.raises(ParameterError, match="fewer --omega-points"):
        check_grid(0.0, 1.0, 10**6, 10**3)


# ----------------------------------------------------------------------------- rows 3, 4
def _interrupted_grid(out, sigma, stop_after=2):
    build = GridBuild(small_spec(sigma=sigma), out, block_rows=4)
    done = []

    def stop(n):
        done.append(n)
        if len(done) == stop_after:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        build.run(SerialExecutor(), progress=stop)
    return build


def test_row03_grid_resume_without_spec_json_is_refused(tmp_path):
    out = tmp_path / "s.nc"
    build = _interrupted_grid(out, 0.3)
    (build.parts / "spec.json").unlink()
    again = GridBuild(small_spec(sigma=0.2), out, block_rows=4)
    with pytest.raises(StoreError, match="no spec.json.*remove the folder to start over"):
        again.run(SerialExecutor())
    assert not out.exists()
    # the CLI too (before any work), and --overwrite discards the folder
    args = ("grid", "--omega-min", -1000, "--omega-max", 2000, "--omega-step", 100,
            "--theta-points", 5, "--block-rows", 4, "--workers", 1, "-o", out)  # fmt: skip
    one_line_exit_2(run(*args), "no spec.json")
    res = run(*args, "--overwrite")
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        assert ds.attrs["sigma"] == 0.2


def test_row03_trace_and_walk_resume_without_spec_json_are_refused(tmp_path):
    store = PartStore(tmp_path / "t.nc", {"kind": "trace"})
    store.open()
    store.save(0, {"omega": np.ones(3)})
    store.spec_file.unlink()
    with pytest.raises(StoreError, match="no spec.json"):
        PartStore(tmp_path / "t.nc", {"kind": "trace"}).resume("trace")
    one_line_exit_2(
        run("trace", "--orbits", 3, "--integrator", "fast", "-o", tmp_path / "t.nc"),
        "no spec.json",
    )
    parts = tmp_path / "w.nc.parts"
    parts.mkdir()
    np.savez(parts / "part_000000.npz", chains=np.arange(2))
    one_line_exit_2(
        run("walk", "--chains", 2, "--orbits", 100, "--workers", 1, "-o", tmp_path / "w.nc"),
        "no spec.json",
    )


def test_row04_grid_piece_holding_nan_is_refused(tmp_path):
    out = tmp_path / "s.nc"
    build = _interrupted_grid(out, 0.2)
    piece = build.parts / "part_000001.npz"
    with np.load(piece) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["d_omega"][:] = np.nan
    np.savez(piece, **arrays)
    with pytest.raises(StoreError, match=r"part_000001.npz.*non-finite value\(s\) in d_omega"):
        GridBuild(small_spec(), out, block_rows=4).run(SerialExecutor())
    assert not out.exists() and piece.exists()


def test_row04_trace_segment_holding_nan_is_refused(tmp_path):
    from spinmodel import AphelionMap, SpinModel
    from spinmodel.aphelion import run_trace

    out = tmp_path / "t.nc"
    amap = AphelionMap(SpinModel(0.9684, 0.2), backend="fast")

    def stop(n):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):  # one segment of three kept
        run_trace(amap, 0.0, 200.0, 6, output=out, checkpoint_every=2, progress=stop)
    seg = tmp_path / "t.nc.parts" / "part_000000.npz"
    with np.load(seg) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["omega"][1] = np.inf
    np.savez(seg, **arrays)
    with pytest.raises(StoreError, match="non-finite value"):
        run_trace(amap, 0.0, 200.0, 6, output=out, checkpoint_every=2)
    assert not out.exists()


def test_parts_check_finite_ignores_integer_and_listed_names_only(tmp_path):
    store = PartStore(tmp_path / "x.nc", {})
    store.check_finite(0, {"rec": np.array([np.nan]), "hist": np.array([1, 2])}, ("hist",))
    with pytest.raises(StoreError, match="in rec"):
        store.check_finite(0, {"rec": np.array([np.nan])}, ("rec",))


# ----------------------------------------------------------------------------- row 5
TRACE = ("trace", "--orbits", 3, "--integrator", "fast")


def test_row05_overwrite_never_replaces_the_toolkits_data_files(tmp_path):
    for name in ("bodies.csv", "hy51_sigma0.2_random-theta_20n.nc"):
        for folder in {Path(d) for d in toolkit_data_folders()}:
            target = folder / name
            before = target.read_bytes()
            one_line_exit_2(
                run(*TRACE, "-o", target, "--overwrite"), "one of the toolkit's own data files"
            )
            assert target.read_bytes() == before
            assert not (folder / f".{name}.lock").exists()
            assert not (folder / f"{name}.parts").exists()
    # also through a symlinked folder
    link = tmp_path / "d"
    link.symlink_to(toolkit_data_folders()[0])
    one_line_exit_2(run(*TRACE, "-o", link / "bodies.csv", "--overwrite"), "own data files")
    one_line_exit_2(
        run("breakup", "--body", "2006 HY51", "-o", link / "bodies.csv", "--overwrite"),
        "own data files",
    )
    assert run("bodies").exit_code == 0


def test_row05_overwrite_replaces_only_a_netcdf_file(tmp_path):
    target = tmp_path / "notes.nc"
    target.write_text("my notes")
    one_line_exit_2(run(*TRACE, "-o", target, "--overwrite"), "is not a netCDF file")
    assert target.read_text() == "my notes"
    img = tmp_path / "x.png"
    img.write_text("text")
    one_line_exit_2(run("plot", "fig1", "--quick", "-o", img, "--overwrite"), "not a image")
    # an empty file and a netCDF file are replaced
    empty = tmp_path / "empty.nc"
    empty.touch()
    assert run(*TRACE, "-o", empty, "--overwrite").exit_code == 0
    assert run(*TRACE, "-o", empty, "--overwrite").exit_code == 0


# ----------------------------------------------------------------------------- row 6
def test_row06_overwrite_never_replaces_a_fifo_socket_or_device(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    nodes = [(fifo, "is a FIFO")]
    sock_path = tmp_path / "sock"
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(sock_path))
    nodes.append((sock_path, "is a socket"))
    if os.geteuid() == 0:
        dev = tmp_path / "null"
        os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        nodes.append((dev, "is a device node"))
    try:
        for node, text in nodes:
            for extra in ((), ("--overwrite",)):
                one_line_exit_2(run(*TRACE, "-o", node, *extra), text)
                one_line_exit_2(run("grid", "--omega-step", 500, "-o", node, *extra), text)
                one_line_exit_2(run("breakup", "--body", "2006 HY51", "-o", node, *extra), text)
            mode = os.lstat(node).st_mode
            assert not stat.S_ISREG(mode)
    finally:
        sock.close()
    nothing_left(tmp_path, keep=("fifo", "sock", "null"))


def test_row17_dangling_symlink_output_needs_overwrite(tmp_path):
    link = tmp_path / "t.nc"
    link.symlink_to(tmp_path / "missing.nc")
    one_line_exit_2(run(*TRACE, "-o", link), "symbolic link to the missing")
    one_line_exit_2(run("grid", "--omega-step", 500, "-o", link), "symbolic link")
    assert link.is_symlink() and not (tmp_path / "missing.nc").exists()
    assert run(*TRACE, "-o", link, "--overwrite").exit_code == 0
    assert link.is_file() and not link.is_symlink()


# ----------------------------------------------------------------------------- row 10
def test_row10_output_name_not_utf8_is_refused_up_front(tmp_path):
    bad = os.fsdecode(os.fsencode(str(tmp_path)) + b"/bad\xff.nc")
    one_line_exit_2(run(*TRACE, "-o", bad), "bad\\xff.nc' is not valid UTF-8")
    one_line_exit_2(run("walk", "--chains", 1, "--orbits", 10, "-o", bad), "not valid UTF-8")
    one_line_exit_2(run("breakup", "--body", "2006 HY51", "-o", bad), "not valid UTF-8")
    nothing_left(tmp_path)


# ----------------------------------------------------------------------------- row 11
def _enospc(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_row11_full_disk_on_the_final_write_names_the_path(tmp_path, monkeypatch):
    out = tmp_path / "t.nc"
    assert run(*TRACE, "-o", out).exit_code == 0
    before = out.read_bytes()
    monkeypatch.setattr(xr.Dataset, "to_netcdf", _enospc)
    line = one_line_exit_2(run(*TRACE, "-o", out, "--overwrite"), "No space left on device")
    assert str(out) in line and "previous file, if any, is unchanged" in line
    assert out.read_bytes() == before
    # the finished segments are kept for the rerun (not an empty folder), no lock
    assert [p.name for p in (tmp_path / "t.nc.parts").glob("part_*.npz")] == ["part_000000.npz"]
    nothing_left(tmp_path, keep=("t.nc", "t.nc.parts"))


def test_row11_full_disk_netcdf_hdf_error_says_so(tmp_path, monkeypatch):
    def hdf_error(*args, **kwargs):
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", hdf_error)
    monkeypatch.setattr("spinmodel.io.disk_full", lambda folder: True)
    out = tmp_path / "t.nc"
    line = one_line_exit_2(run(*TRACE, "-o", out), "HDF error (no space left on device)")
    assert str(out) in line
    nothing_left(tmp_path, keep=("t.nc.parts",))


@pytest.mark.parametrize("where", ["spec", "piece"])
def test_row11_full_disk_leaves_no_empty_parts_or_lock(tmp_path, monkeypatch, where):
    import spinmodel.parts as parts

    if where == "spec":
        monkeypatch.setattr(parts, "replace_durably", _enospc)
    else:
        monkeypatch.setattr(parts.np, "savez", _enospc)
    out = tmp_path / "t.nc"
    for args in (TRACE, ("grid", "--omega-step", 500, "--theta-points", 3, "--workers", 1)):
        line = one_line_exit_2(run(*args, "-o", out), "No space left on device")
        assert "cannot write" in line and "t.nc.parts" in line
        nothing_left(tmp_path)


def test_row11_full_disk_while_locking_leaves_no_lock(tmp_path, monkeypatch):
    monkeypatch.setattr(os, "pwrite", _enospc)  # the holder's pid cannot be written
    out = tmp_path / "t.nc"
    assert run(*TRACE, "-o", out).exit_code == 0
    nothing_left(tmp_path, keep=("t.nc",))


# ----------------------------------------------------------------------------- row 13
@pytest.mark.slow
def test_row13_casadi_diagnostics_are_not_printed_before_the_error(tmp_path, capfd):
    out = tmp_path / "r.nc"
    res = run("resonance", "verify", "--e", 0.999999, "--sigma", 0.5, "--orbits", 3, "-o", out)
    one_line_exit_2(res, "failed inside the map")
    assert "Input 0" not in res.output and "Function " not in res.output
    captured = capfd.readouterr()
    assert "Input 0" not in captured.out + captured.err
    nothing_left(tmp_path)


def test_row13_a_failed_casadi_orbit_prints_nothing(capsys):
    from spinmodel import AphelionMap, SpinModel
    from spinmodel.settings import default_settings

    amap = AphelionMap(
        SpinModel(0.9684, 0.2), settings=default_settings("cvodes").with_(max_num_steps=20)
    )
    with pytest.raises(IntegrationError, match="CV_TOO_MUCH_WORK"):
        amap(0.3, 200.0)
    with pytest.raises(IntegrationError, match=r"from theta=0\.3, omega=200\.0 "):
        amap.iterate(0.3, 200.0, 2)  # its states are numpy scalars: shown plainly
    assert capsys.readouterr() == ("", "")


# ----------------------------------------------------------------------------- row 17
def test_row17_cvodes_spin_beyond_what_it_resolves_is_refused(tmp_path):
    for integrator in ("cvodes", "idas"):
        res = run("trace", "--omega0", "1e12", "--orbits", 2, "--integrator", integrator,
                  "-o", tmp_path / "t.nc")  # fmt: skip
        line = one_line_exit_2(res, "omega0=1e+12 n is beyond what")
        assert "|omega0| <= 1e+06 n" in line
    nothing_left(tmp_path)


def test_row17_step_below_rounding_is_an_integration_error(monkeypatch, capsys):
    import spinmodel.aphelion as aph
    import spinmodel.exact.backends as backends

    # past the up-front refusal, which the CasADi backend classes make
    monkeypatch.setattr(backends, "MAX_CASADI_OMEGA", math.inf)
    amap = aph.AphelionMap(aph.SpinModel(0.9684, 0.2))
    with pytest.raises(IntegrationError, match=r"t \+ h = t"):
        amap(0.0, 1e12)
    assert capsys.readouterr() == ("", "")


def test_row17_numbers_in_engine_messages_are_plain():
    from spinmodel import fast

    with pytest.raises(IntegrationError) as err:
        fast.map_nodes(np.array([0.3]), np.array([1e11]), 0.9684, 0.2)
    assert "np.float64" not in str(err.value) and "omega=100000000000.0" in str(err.value)


# ----------------------------------------------------------------------------- row 16
@pytest.mark.parametrize(
    ("args", "text"),
    [
        (["--sea-orbits", 0], "--sea-orbits=0 is out of range"),
        (["--barrier-min", 1120, "--barrier-max", 1110], "--barrier-max=1110 is not above"),
        (["--barrier-min", 1100, "--barrier-max", 1120, "--barrier-qmax", 0],
         "--barrier-qmax=0 is out of range; accepted: an integer >= 3"),
    ],
)  # fmt: skip
def test_row16_portrait_options_checked_up_front_by_their_names(tmp_path, args, text):
    res = run("portrait", *args, "-o", tmp_path / "p.nc")
    line = one_line_exit_2(res, text)  # no progress line before it
    assert "orbits=0" not in line.replace("--sea-orbits=0", "")
    nothing_left(tmp_path)


# ----------------------------------------------------------------------------- row 15
def test_row15_trace_rho_and_node_with_the_planar_model_refused(tmp_path):
    for opt in ("--rho", "--node"):
        res = run(*TRACE, opt, 0.5, "-o", tmp_path / "t.nc")
        one_line_exit_2(res, f"{opt} with the planar model")
    nothing_left(tmp_path)


def test_row15_grid_options_that_cannot_act_are_refused(rt_store, ts_store, tmp_path):
    out = tmp_path / "g.nc"
    cases = [
        (["grid", "--from", ts_store, "-o", out], "--from with --kind random-theta"),
        (["grid", "--kind", "theta-star", "--from", ts_store, "-o", out], "--from with --kind"),
        (["grid", "--check", rt_store, "-o", out], "--output with --check"),
        (["grid", "--check", rt_store, "--kind", "theta-star"], "--kind with --check"),
        (["grid", "--check", rt_store, "--sigma", 0.3], "--sigma with --check"),
        (["grid", "--check", rt_store, "--from", ts_store], "--from with --check of"),
        (["grid", "--samples", 5, "-o", out], "--samples without --check"),
        (
            ["grid", "--kind", "symplectic", "--tol", 1e-9, "-o", out],
            "--tol with --kind symplectic",
        ),
    ]
    for args, text in cases:
        one_line_exit_2(run(*args), text)
    nothing_left(tmp_path)
    res = run("grid", "--help")
    assert ">= 10 for a symplectic store" in " ".join(res.output.split())


def test_row15_walk_options_that_cannot_act_are_refused(rt_store, tmp_path):
    out = tmp_path / "w.nc"
    base = ("walk", "--chains", 1, "--orbits", 10, "-o", out)
    cases = [
        (["--method", "exact", "--surrogate", rt_store], "--surrogate with --method exact"),
        (["--method", "exact", "--interpolation", "linear"], "--interpolation with --method"),
        (["--surrogate", rt_store, "--resolution", "paper"], "--resolution with a given"),
        (["--method", "theta-star", "--resolution", "fine"], "--resolution with --method"),
    ]
    for args, text in cases:
        one_line_exit_2(run(*base, *args), text)
    nothing_left(tmp_path)
    with pytest.raises(ParameterError, match="with the exact method"):
        surrogate_for("exact", body=None, e=0.9684, sigma=0.2, path=rt_store)


def test_row15_a_store_passed_to_plot_fig2_is_refused(rt_store, tmp_path):
    trace = tmp_path / "t.nc"
    assert run(*TRACE, "-o", trace).exit_code == 0
    one_line_exit_2(
        run("plot", "fig2", trace, rt_store, "-o", tmp_path / "f.png"),
        "is a 'random-theta' dataset, which it does not draw",
    )
    assert not (tmp_path / "f.png").exists()


def test_row15_breakup_walk_options_checked_without_a_break_up(tmp_path):
    body = ("breakup", "--body", "2006 HY51")  # HY51: no break-up, so no walk is ever run
    one_line_exit_2(run(*body, "--walks", -1), "--walks=-1 is out of range")
    one_line_exit_2(run(*body, "--max-orbits", 0), "--max-orbits=0 is out of range")
    one_line_exit_2(run("breakup", "--walks", 2, "-o", tmp_path / "a.nc"), "--walks without a body")
    with pytest.raises(ParameterError, match="walks=-1"):
        body_report(bodies.get("2006 HY51"), walks=-1)


def test_row15_repeated_sigma_is_used_once_and_said(tmp_path):
    res = run("breakup", "--body", "2006 HY51", "--sigma", 0.2, "--sigma", 0.2)
    assert res.exit_code == 0, res.output
    assert "--sigma 0.2 given more than once; using each once" in res.output
    assert res.output.count("verdict:") == 1
    with pytest.raises(ParameterError, match="sigma=0.2 is given twice"):
        body_report(bodies.get("2006 HY51"), [0.2, 0.2])
    with pytest.raises(ParameterError, match="given twice"):
        build_atlas([0.99], [0.2, 0.2])


def test_row15_resonance_find_from_walk_compares_the_model(tmp_path):
    walk = xr.Dataset(
        {
            "theta_final": ("chain", [4.71115727]),
            "omega_final": ("chain", [966.514171]),
            "captured": ("chain", [True]),
        },
        attrs={"kind": "walk", "e": 0.9684, "sigma": 0.4},
    )
    walk.to_netcdf(tmp_path / "walk.nc")
    res = run("resonance", "find", "--from-walk", tmp_path / "walk.nc", "-o", tmp_path / "f.nc")
    one_line_exit_2(res, "is a walk of sigma=0.4, not of the model asked (sigma=0.2)")
    assert not (tmp_path / "f.nc").exists()


# ----------------------------------------------------------------------------- row 8
def test_row08_plot_dpi_bounded_and_pixels_capped(tmp_path):
    trace = tmp_path / "t.nc"
    assert run(*TRACE, "-o", trace).exit_code == 0
    for dpi in (100000, 5):
        one_line_exit_2(
            run("plot", "fig1", trace, "--dpi", dpi, "-o", tmp_path / "f.png"),
            f"--dpi={dpi} is out of range; accepted: an integer in [10, 1200]",
        )
    from spinmodel import plot

    fig = plot._pyplot().figure(figsize=(100, 100))
    with pytest.raises(ParameterError, match="pixel image, more than"):
        plot.save_figure(fig, tmp_path / "big.png", dpi=200)
    assert not (tmp_path / "big.png").exists()


# ----------------------------------------------------------------------------- row 17
def test_row17_plot_fig1_says_the_real_orbit_count(tmp_path):
    trace = tmp_path / "t.nc"
    assert run("trace", "--orbits", 5, "--integrator", "fast", "-o", trace).exit_code == 0
    res = run("plot", "fig1", trace, "-o", tmp_path / "f.png")
    assert res.exit_code == 0, res.output
    assert "aphelion spin of 5 exact orbits" in res.output and "400 exact" not in res.output


def test_row17_accepted_orbit_pairs_include_e_and_period():
    with pytest.raises(ParameterError, match=r"\(e, period\)"):
        bodies.from_orbit(a_au=2.0)
    bodies.from_orbit(e=0.9, period_yr=4.0)  # the pair works


def test_row13_no_progress_line_before_a_refusal_of_the_symplectic_band(tmp_path):
    out = tmp_path / "s.nc"
    for args, text in (
        (["--omega-min", 5000], "--omega-min=5000.0 is out of range"),
        (["--omega-min", 1000, "--omega-max", 900], "--omega-max=900 is not above"),
    ):
        one_line_exit_2(run("grid", "--kind", "symplectic", *args, "-o", out), text)
    nothing_left(tmp_path)
