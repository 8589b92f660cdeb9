"""The portrait in every regime (issue 29): the sea found without a bracket, the circles
bounding it, Greene's "unresolved" verdict, the p:q resonances.

Hyperion (Wisdom, Peale & Mignard 1984, Icarus 58, 137: e = 0.1, omega_0 = 0.89, i.e.
sigma = 0.264) is checked against direct exact orbits of the compiled engine, which the
barrier finder does not use: an orbit from the sea wanders over the sea and never crosses
the circles reported above and below it; orbits started beyond them stay beyond.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner
from spinmodel.cli.main import cli

from spinmodel import SpinModel, fast
from spinmodel.portrait import greene as G
from spinmodel.portrait import islands as I
from spinmodel.portrait import sea as S
from spinmodel.portrait.chaos import chaos_map, line_fractions

#: Wisdom, Peale & Mignard (1984): e = 0.1, sigma = omega_0^2 / 3 with omega_0 = 0.89.
HYPERION = (0.1, 0.89**2 / 3)


@pytest.fixture(scope="module")
def hyperion():
    """The survey of Hyperion's sea from the chaos lines of 0..4 n (as `portrait` does)."""
    model = SpinModel(*HYPERION)
    lines = np.linspace(0.0, 4.0, 21)
    frac = line_fractions(model.e, model.sigma, lines, 12, 300)
    return model, S.survey(model, lines, frac)


def _orbit(model, theta0, omega0, orbits):
    _, w, status = fast.iterate(theta0, omega0, model.e, model.sigma, orbits, tol=1e-10)
    assert status == fast.STATUS_OK
    return np.asarray(w)


@pytest.mark.slow
def test_hyperion_circles_found_without_a_bracket(hyperion):
    _, rep = hyperion
    up, low = rep.above, rep.below
    assert rep.method.startswith("self-found") and not rep.notes
    # the last circle above the sea lies between the 2:1 (nu = 4) and 5:2 (nu = 5)
    # resonances: nu = 4 + 1/phi broken, 4 + [0; 1, 2, 1, 1, ...] = 4.7236 a circle
    assert up.nu_sea == pytest.approx(4 + G.GOLDEN, abs=1e-9)
    assert up.nu_circle == pytest.approx(4 + G.noble([0, 1, 2]), abs=1e-9)
    assert 2.2 < up.omega < 2.5 and 0 < up.err < 0.15
    # the circle below the sea lies just below the 1:2 resonance (nu = 1)
    assert 0.7 < low.nu_circle < 1 < low.nu_sea < 1.3
    assert low.side == "below" and low.verdict == "exists"
    # the chaos lines' sea sits between the two circles
    assert low.circle_range[0] < rep.extent.omega_low < rep.extent.omega_high
    assert rep.extent.omega_high < up.circle_range[1]


def _cells(model, omega0, n_theta=12):
    """(theta, MEGNO after 300 orbits) of the cells of the spin line omega0 (n)."""
    ds = chaos_map(model.e, model.sigma, omega0, omega0 + 1e-3, 2, n_theta, 300)
    return list(zip(ds["theta"].values, ds["megno"].values[0], strict=True))


@pytest.mark.slow
def test_hyperion_sea_extent_pinned_by_direct_exact_orbits(hyperion):
    model, rep = hyperion
    up, low = rep.above, rep.below
    top = up.circle_range[1]  # the highest aphelion spin of the circle above the sea
    bottom = low.circle_range[0]  # the lowest of the circle below it
    # orbits from the chaotic cells (<Y> > 10) of the sea's top line (chaos lines): those
    # in the sea wander over all of it within 2e4 orbits, down to the circle below it, and
    # never cross either circle; the others are in the 5:2 layer above the circle and
    # never come down (a MEGNO cell cannot tell the two apart, the direct orbit can)
    in_sea = 0
    for theta0, y in _cells(model, rep.extent.omega_high):
        if y <= 10:
            continue
        w = _orbit(model, theta0, rep.extent.omega_high, 20_000)
        if w.min() < bottom + 0.05:
            in_sea += 1
            assert bottom <= w.min() and top - 0.15 < w.max() <= top, theta0
        else:
            assert w.min() > up.circle_range[0], theta0
    assert in_sea >= 2
    # the MEGNO-chaotic cells at 2.6 n are the 5:2 resonance's separatrix layer, above the
    # circle: they never come down into the sea (1e5 orbits)
    layer = [th for th, y in _cells(model, 2.6) if y > 5]
    assert layer
    for theta0 in layer[:3]:
        assert _orbit(model, theta0, 2.6, 50_000).min() > up.circle_range[0], theta0
    # orbits started above the circle's highest spin stay above its lowest for 5e4 orbits
    for theta0 in (0.3, 1.2, 2.5):
        w = _orbit(model, theta0, top + 0.05, 50_000)
        assert w.min() > up.circle_range[0], theta0
    # ... and below the lower circle's lowest spin, stay below its highest
    for theta0 in (0.3, 1.2, 2.5):
        w = _orbit(model, theta0, bottom - 0.05, 50_000)
        assert w.max() < low.circle_range[1], theta0


def test_greene_says_when_residues_are_meaningless():
    # no convergent orbit found: NaN residues are no evidence either way
    t = G.residue_sequence(lambda q, p: [], G.GOLDEN, 21, head=[0], qmin=3)
    assert t.verdict == "unresolved" and "no convergent orbit" in t.note
    # Hyperion's retrograde band -0.5..0 n: the map is near-integrable, every residue is
    # zero at the resolution of the monodromy (|R| < 1e-6), the orbits are not resolved
    pm = I.spin_map(SpinModel(*HYPERION), jacobian="fd")
    bt = I.band_circles(pm, -1, qmax=13)
    for t in bt.tests:
        assert t.verdict == "unresolved" and t.below_floor, t.residue
        assert "below 1e-06" in t.note
    # residues falling from resolved values to the floor: the circle exists
    assert G.circle_verdict([7.9e-3, 3.9e-4, 1.2e-5, 1.3e-8, 1.7e-7]) == "exists"
    # a residue beyond 1 and then no orbit (too unstable to find): broken
    assert G.circle_verdict([39.4, -1847.6, math.nan, math.nan]) == "broken"
    assert G.circle_verdict([0.2, 0.1, math.nan]) == "unresolved"


def test_spin_orbit_ratios_of_map_orbits():
    assert S.spin_orbit_ratio(2, 1) == 1  # synchronous: period 1, two half-turns
    assert str(S.spin_orbit_ratio(3, 1)) == "3/2"
    assert str(S.spin_orbit_ratio(5, 2)) == "5/4"
    nus = [m + G.noble(h) for m, h in S.noble_ladder(4.618, 5.382, 2)]
    assert nus == sorted(nus) and all(4.618 < v < 5.382 for v in nus)
    assert any(abs(v - 4.7236) < 1e-4 for v in nus) and any(abs(v - 5.2764) < 1e-4 for v in nus)


@pytest.mark.slow
def test_cli_hyperion_portrait_reports_the_regime(tmp_path):
    out = tmp_path / "hyp.nc"
    res = CliRunner().invoke(
        cli,
        [
            *("portrait", "--e", "0.1", "--sigma", "0.264", "--omega-min", "0"),
            *("--omega-max", "4", "--max-period", "1", "-o", str(out)),
        ],
    )
    assert res.exit_code == 0, res.output
    text = res.stdout if hasattr(res, "stdout") else res.output
    assert "barrier above the sea: 2.3" in text and "circle nu = 4.7236" in text
    assert "circle below the sea" in text and "5:2 at 2.4" in text and "1:1 at 1.36" in text
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert math.isfinite(float(ds["omega_barrier"]))
        assert float(ds["barrier_rotation_number"]) == pytest.approx(4.7236, abs=1e-4)
        assert ds["half_width"].attrs["spinmodel_units"] == "n"
        ell = ds.where(ds["stability"] == "elliptic", drop=True)
        pq = {
            (int(p), int(q))
            for p, q in zip(ell["spin_orbit_p"].values, ell["spin_orbit_q"].values, strict=True)
        }
        assert {(1, 1), (2, 1), (5, 2), (3, 1)} <= pq
        assert (3, 2) not in pq  # no 3:2 island in the sea (periods 1, symmetry lines)
        assert ds.attrs["barrier_search"].startswith("self-found")


@pytest.mark.slow
def test_hy51_bracket_found_from_the_chaos_lines():
    # 2006 HY51 at sigma = 0.2, reduced: 6 cells per line, 150 orbits, Greene to q <= 21
    model = SpinModel(0.9684, 0.2)
    ext = S.sea_extent(model, 965.0, sides=("above",), n_theta=6, orbits=150)
    # the bracket holds docs/portrait.md's barrier, 1116.50 +- 0.16 n (Greene to q = 55)
    assert ext.omega_high < 1116.34 and ext.regular_high > 1116.66
    assert ext.regular_high - ext.omega_high < 200
    bar = S.bounding_circle(model, ext.omega_high, ext.regular_high, qmax=21, stages=())
    assert abs(bar.omega - 1116.50) <= bar.err + 0.16
    assert bar.err < 0.3
