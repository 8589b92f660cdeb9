"""The break-up boundary with YORP over (e, sigma) (`spinmodel.breakup.yorp_boundary`).

Checked against what the boundary code does not contain: far above the sea the time to
fission is the deterministic transit from rest, so q_max must approach the closed-form
transit law (`transit_law_q`, which q_max_yorp uses only as the first bracket of its root
search, not as an answer); inside the gravity-only boundary's reach the time in the sea
makes q_max exceed the law. The grid dataset passes the CF checker. (Slow: two cells of
four q_max each, ~17 s of CPU.)
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from spinmodel.breakup import yorp_boundary as yb
from spinmodel.errors import ParameterError

SUN = (("Sun", 1.0, 1.0),)


@pytest.fixture(scope="module")
def cells():
    kw = {"radii_m": (100.0, 3000.0), "years": (1e6, 4.5e9), "hosts": SUN}
    return [yb.boundary_cell(0.9684, 0.2, 0.01, **kw), yb.boundary_cell(0.9, 0.2, 0.01, **kw)]


@pytest.mark.slow
def test_far_above_the_sea_q_max_is_the_transit_law(cells):
    for c in cells:
        q = np.asarray(c["q_max"])[0]
        law = np.asarray(c["q_max_transit_law"])[0]
        # 100 m over 4.5 Gyr: q_max is 20-60 times the gravity-only boundary
        assert q[0, 1] > 20 * c["q_max_gravity"][0]
        assert q[0, 1] / law[0, 1] == pytest.approx(1.0, abs=2e-3)
        # 3 km within 1 Myr, at e = 0.9684 near the gravity boundary: the sea's time counts
    q0 = np.asarray(cells[0]["q_max"])[0]
    law0 = np.asarray(cells[0]["q_max_transit_law"])[0]
    assert q0[1, 0] / law0[1, 0] > 1.05


@pytest.mark.slow
def test_the_grid_dataset_puts_the_cells_together_and_passes_the_cf_checker(cells, tmp_path):
    from spinmodel.io import write_netcdf_atomic
    from tests.infrastructure.test_cf import cf_problems

    ds = yb.boundary_grid_dataset(cells)
    assert dict(ds.sizes) == {"host": 1, "e": 2, "sigma": 1, "radius": 2, "horizon": 2}
    assert list(ds.e.values) == [0.9, 0.9684]
    np.testing.assert_array_equal(ds.q_max.sel(e=0.9684).values[0, 0], cells[0]["q_max"][0])
    np.testing.assert_allclose(ds.q_max_law_ratio, ds.q_max / ds.q_max_transit_law)
    path = tmp_path / "grid.nc"
    write_netcdf_atomic(ds, path)
    msgs, score = cf_problems(path)
    assert not msgs, score + "\n" + "\n".join(msgs)
    s = yb.grid_summary(ds, horizon_yr=4.5e9)
    assert s["sun"]["cells_total"] == 8
    far = ds.q_max > 2.5 * ds.q_max_gravity
    assert s["sun"]["max_ratio_far"] == float(ds.q_max_law_ratio.where(far).max())
    assert s["sun"]["cells_sea_matters"] == int((ds.q_max_law_ratio > yb.SEA_MATTERS).sum())


@pytest.mark.slow
def test_cells_of_other_runs_are_refused(cells):
    other = dict(cells[1], coefficient=0.001)
    with pytest.raises(ParameterError, match="other options or another coefficient"):
        yb.boundary_grid_dataset([cells[0], other])
    with pytest.raises(ParameterError, match="spin-up coefficient"):
        yb.boundary_cell(0.9, 0.2, -0.01, radii_m=(100.0,), years=(1e6,), hosts=SUN)


def test_radius_reaching_inverts_a_power_law():
    radii = [100.0, 300.0, 1000.0, 3000.0]
    q = [7.6 / r for r in radii]  # q ~ 1/R, as the transit law
    assert yb.radius_reaching(radii, q, 7.6 / 550.0) == pytest.approx(550.0, rel=1e-12)
    assert math.isnan(yb.radius_reaching(radii, q, 1.0))  # beyond the grid


#: docs/yorp.md's sections whose numbers come from the yorp rules of this module's studies.
TAGGED_SECTIONS = (
    "The torque",
    "Measured YORP",
    "The break-up boundary with radiation",
    "When has 2006 HY51 been spared?",
)


def test_the_tagged_numbers_of_yorp_md_agree_with_the_record(tmp_path):
    """docs/yorp.md is not among docvalues' pages (PAGES), so its tags are checked here, in
    the sections whose numbers the yorp_* rules make: every tag's number is its value in
    workflow/record/values.json, and every decimal of a results table there is tagged."""
    import importlib.util
    import re
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location(
        "docvalues_yorp", root / "workflow" / "scripts" / "docvalues.py"
    )
    dv = importlib.util.module_from_spec(spec)
    sys.modules["docvalues_yorp"] = dv
    spec.loader.exec_module(dv)
    text = (root / "docs" / "yorp.md").read_text()
    parts = re.split(r"(?m)^## ", text)
    mine = [p for p in parts if p.split("\n", 1)[0].strip() in TAGGED_SECTIONS]
    assert len(mine) == len(TAGGED_SECTIONS)
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "yorp.md").write_text("\n".join("## " + p for p in mine))
    dv.PAGES = ("yorp.md",)
    problems, cover = dv.check(dv.load_record(), docs)
    assert not problems, "\n".join(problems)
    assert cover["yorp.md"][0] >= 150  # tags in these sections
