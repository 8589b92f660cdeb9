"""Time to fission with YORP (issue 30 item 2): the drift-diffusion against closed forms and
against the zero-torque solver it extends, the kick chain at zero torque against today's,
the split increment against the exact map with the torque, and the four methods against
each other for two exaggerated (body, coefficient) cases.

Cases: e = 0.9, sigma = 0.2 (sea barrier 161 n), fission spin 200 n, Y = +-0.069 n^2
(drift ~1 n per orbit, ~1000 times a measured coefficient's): exaggerated so that the
walks run to fission in a few hundred orbits.
"""

import math

import numpy as np
import pytest

from spinmodel import yorp
from spinmodel.breakup import yorp_fission as yf
from spinmodel.breakup.fission import diffusion_survival, kick_chain_times
from spinmodel.breakup.start import Start

E, SIGMA, WF, Y = 0.9, 0.2, 200.0, 0.069


@pytest.fixture(scope="module")
def sea():
    return yf.sea(E, SIGMA)


def _flat_domain(v, length=100.0):
    """Reflecting at 0, absorbing at ``length`` (fission there), drift v."""
    return yf.Domain(0.0, length, False, True, math.inf, 0.0, v, length, True)


@pytest.mark.parametrize("v", [0.05, 0.5, 2.0])
def test_constant_coefficients_match_the_closed_form(v):
    """D constant, drift v, reflecting at 0, absorbing at L: the mean first passage
    T(x) = (L - x)/v - (D / 2v^2)(exp(-2 v x / D) - exp(-2 v L / D)), and the mean of the
    time-stepped distribution (its survival integrated) is the same number."""
    d, L, x0 = 4.0, 100.0, 30.0
    dom = _flat_domain(v, L)
    x = yf.drift_diffusion([0.0, L], [d, d], dom, x0, n_cells=2000, n_steps=4000)
    exact = (L - x0) / v - d / (2 * v * v) * (math.exp(-2 * v * x0 / d) - math.exp(-2 * v * L / d))
    assert x.mean_exit == pytest.approx(exact, rel=2e-3)
    horizon = 60.0 * exact
    assert x.capped_mean(horizon) == pytest.approx(exact, rel=1e-2)
    assert x.p_upper == 1.0 and x.fraction_by(horizon)[0] == pytest.approx(1.0, abs=1e-6)


def test_pure_drift_is_the_transit():
    """Vanishing diffusion: the exit time is the deterministic (L - x0) / v (sigma = 0's
    closed form, the drift per orbit of `yorp`): the mean exactly, the median to 1e-3; the
    quartiles within the scheme's own spread, which at large Peclet number is upwind's:
    a Gamma law of N = (L - x0)/h cells, standard deviation sqrt(N) h / v (1.4 orbits here,
    1.8 % of the time), so they sit within 0.7 of it."""
    v = yorp.drift_per_orbit(Y, E)
    dom = _flat_domain(v)
    x = yf.drift_diffusion([0.0, 100.0], [1e-8, 1e-8], dom, 20.0, n_cells=4000)
    t = 80.0 / v
    assert x.mean_exit == pytest.approx(t, rel=1e-9)
    assert x.quantile(0.5) == pytest.approx(t, rel=1e-3)
    spread = math.sqrt(80.0 / 0.025) * 0.025 / v
    for p in (0.25, 0.75):
        assert abs(x.quantile(p) - t) < 0.75 * spread


def test_zero_drift_agrees_with_todays_eigenmode_solver(sea):
    """v = 0 on the sea with fission inside it: the time-stepped Scharfetter-Gummel solution
    against `fission.diffusion_survival` (symmetric eigen-decomposition), both from the exact
    kick table."""
    br, tab = sea
    wf = 120.0
    dom = yf.domain(br, wf, 0.0)
    assert dom.upper == wf and not dom.lower_absorbing
    x = yf.drift_diffusion(tab.omega, tab.msq, dom, (1.0, 119.0), n_cells=1200, n_steps=4000)
    s = diffusion_survival(tab.omega, tab.msq, (1.0, 119.0), wf, br.omega_lower, n_cells=1200)
    for p in (0.25, 0.5, 0.75):
        assert x.quantile(p) == pytest.approx(s.quantile(p), rel=1e-2)
    assert x.mean_exit == pytest.approx(s.mean, rel=1e-2)


def test_zero_torque_kick_chain_is_todays_bit_for_bit(sea):
    br, tab = sea
    wf = 120.0
    dom = yf.domain(br, wf, 0.0)
    new = yf.kick_chain_yorp(tab, dom, n_chains=300, n_max=3000, seed=5, omega0_range=(1, 119))
    old = kick_chain_times(tab, wf, 1.0, lower=br.omega_lower, n_chains=300, n_max=3000,
                           seed=5, omega0_range=(1, 119))  # fmt: skip
    np.testing.assert_array_equal(new.times, old.times)


def test_the_domain_follows_the_drift(sea):
    br, _ = sea
    up = yf.domain(br, WF, 1.0)
    assert up.upper_absorbing and not up.lower_absorbing
    assert up.tau_upper == pytest.approx(WF - br.omega_upper)
    down = yf.domain(br, WF, -2.0)
    assert down.lower_absorbing and not down.upper_absorbing and not down.averaging_valid
    assert down.tau_lower == pytest.approx((WF + br.omega_lower) / 2.0)
    none = yf.domain(br, WF, 0.0)
    assert not (none.lower_absorbing or none.upper_absorbing)


def test_the_split_increment_is_exact_without_gravity():
    """sigma = 0: the split map (increments around a torque-free orbit) is the exact map
    with the torque (CasADi), which contains no split."""
    th = np.array([0.3, 2.0, 5.0])
    om = np.array([60.0, 150.0, 180.0])
    dth, dw = yf.split_error(E, 0.0, Y, th, om)
    assert np.max(np.abs(dw)) < 1e-8 and np.max(np.abs(dth)) < 1e-8


def test_the_split_error_is_small_against_the_drift():
    """sigma = 0.2: the one-orbit difference from the exact map with the torque, on
    spins across the sea and above it, is a small fraction of the drift in rms (it is the
    torque's action during the pericentre passage, second order: sigma Y); measured
    0.038 of the drift at Y = 0.069 (docs/yorp.md)."""
    rng = np.random.default_rng(3)
    th = rng.uniform(0, 2 * math.pi, 16)
    om = np.concatenate([rng.uniform(5, 160, 10), rng.uniform(160, 200, 6)])
    v = yorp.drift_per_orbit(Y, E)
    _, dw = yf.split_error(E, SIGMA, Y, th, om)
    assert math.sqrt(np.mean(dw**2)) < 0.1 * abs(v)


@pytest.mark.slow
@pytest.mark.parametrize("y", [Y, -Y])
def test_the_methods_agree(sea, y):
    """Drift-diffusion + transit, the kick chain + drift and the split walks (walked to
    fission through the regular region too). The two random-phase descriptions agree to
    3 %; against the walks (the map's own phases) they are within 10 % on every quartile:
    with 1000 exact walks the spin-up medians are 127.0 [122, 133] orbits exact, 128.0
    split, 120.3 drift-diffusion (5 % fast, outside the exact interval: phase memory in
    the sea, as without the torque, docs/breakup.md 4.3), spin-down 280.0 [276, 285],
    278.5, 281.9 (docs/yorp.md)."""
    br, tab = sea
    st = Start("sea", 0.0, br.omega_upper)
    res = yf.yorp_fission_times(E, SIGMA, y, WF, st, barrier=br, table=tab, split_walks=300,
                                kick_chains=4000, n_max=20_000, seed=2)  # fmt: skip
    walks, chain, fp = (res.methods[m] for m in ("split_walks", "kick_chain", "diffusion"))
    assert walks.fraction == 1.0 and chain.fraction == 1.0
    for q in ("q25", "median", "q75"):
        assert getattr(chain, q) == pytest.approx(getattr(fp, q), rel=0.03)
        assert getattr(fp, q) == pytest.approx(getattr(walks, q), rel=0.10)
    side = res.p_upper if y > 0 else res.p_lower
    assert side == pytest.approx(1.0, abs=1e-6)


@pytest.mark.slow
@pytest.mark.skipif(not yf._fast_has_yorp(), reason="the compiled engine has no yorp= yet")
@pytest.mark.parametrize("y", [Y, -Y])
def test_split_walks_agree_with_exact_walks(sea, y):
    """The split walks against exact walks with the torque (the compiled engine's yorp=,
    itself checked orbit by orbit against CasADi's YorpMap in docs/studies), two
    independent samples of 300: their 95 % intervals overlap on every quartile (with 1000
    walks each the medians are 127.0 [122, 133] and 128.0 [121, 133], docs/yorp.md)."""
    br, _ = sea
    st = Start("sea", 0.0, br.omega_upper)
    from spinmodel.breakup.times import from_chains

    kw = {"n_chains": 300, "n_max": 20_000}
    a = from_chains("walks", yf.yorp_walk_times("exact", E, SIGMA, y, WF, st, seed=7, **kw))
    b = from_chains("split", yf.yorp_walk_times("split", E, SIGMA, y, WF, st, seed=8, **kw))
    for q in ("q25", "median", "q75"):
        assert getattr(a, q + "_low") <= getattr(b, q + "_high"), q
        assert getattr(b, q + "_low") <= getattr(a, q + "_high"), q


def test_threshold_above_the_transit_bound(sea):
    """The drift-diffusion threshold counts the time in the sea too: above the transit-only
    coefficient (`yorp.threshold_coefficient`), which is a lower bound."""
    from spinmodel import bodies

    b = bodies.from_orbit(a_au=1.0, e=E, fission_hours=43.8)
    b = b.with_sigma(SIGMA)
    c = yf.threshold_coefficient(b, SIGMA, 1000.0, 10.0, 5.0, n_cells=400, n_steps=1500)
    bound = yorp.threshold_coefficient(b, SIGMA, 10.0, 5.0, 1000.0)
    assert c > bound
    t = yf.median_years(b, SIGMA, yf_y(b, c), n_cells=400, n_steps=1500)
    assert t == pytest.approx(1000.0, rel=1e-3)


def yf_y(b, c):
    rate = yorp.rate_from_coefficient(c, 10.0, 5.0, b.a, b.e)
    return yorp.dimensionless(rate, b.n_rad_per_day, b.e)


def test_q_max_follows_the_transit_law_far_from_the_sea():
    """Where the fission spin lies far above the sea (a 3 km body, 4.5 Gyr), q_max is the
    transit law's q ~ R^-1 (C t L)^(1/2) within the sea's share; a quarter of the time
    gives half the pericentre."""
    kw = {"n_cells": 300, "n_steps": 800}
    q1 = yf.q_max_yorp(E, SIGMA, 3000.0, 1e-2, 4.5e9, **kw)
    q4 = yf.q_max_yorp(E, SIGMA, 3000.0, 1e-2, 4.5e9 / 4, **kw)
    law = yf.transit_law_q(E, 3000.0, 1e-2, 4.5e9, 1210.648)
    assert q1 == pytest.approx(law, rel=0.1)
    assert q1 / q4 == pytest.approx(2.0, rel=0.05)
