"""Time to fission with the YORP torque: drift-diffusion in the sea, transit above it, walks.

With YORP (`spinmodel.yorp`: d2 theta/dt2 gains Y (a/r)^2, a mean spin change
v = 2 pi Y / sqrt(1 - e^2) per orbit) the spin does two things:

* inside the chaotic sea, between the retrograde and the prograde barrier (`barrier`), the
  perihelion kicks diffuse it while the torque drifts it: the Fokker-Planck equation of
  `fission` (Hamiltonian form, flux -(1/2) D dP/domega from the exact mean-square kick D)
  gains the drift, flux v P - (1/2) D dP/domega;
* beyond a barrier, in the regular region, the gravity kicks no longer diffuse (the spin
  only oscillates on what was an invariant circle), and the torque carries the spin at the
  mean rate v: the transit from a barrier spin b to the fission spin omega_f takes
  (omega_f - |b|) / |v| orbits, deterministic (`yorp.transit` for one edge).

So the time to fission is the sea's exit time through the end the drift leaves by, plus
the transit from that end. An end of the sea is absorbing where it is the fission spin
itself (|b| > omega_f: exit is fission, transit 0) or where the drift points out of the sea
(the spin then never comes back: exit, then transit); else it reflects (gravity alone: the
invariant circle; or a drift pointing back into the sea). With v = 0 this is the existing
description (`fission.diffusion_survival`); `body_report` keeps its own code for v = 0.

Methods (same names, same statistics as without radiation, `times.MethodTimes`):

``diffusion``
    The drift-diffusion exit distribution by TR-BDF2 time stepping (L-stable, second
    order) of the Scharfetter-Gummel finite-volume generator (an M-matrix: positive at any Peclet
    number, where the symmetric eigen-solution of `fission.diffusion_survival` overflows),
    with the transit added per end. Mean and splitting probabilities from the backward
    equation solved exactly on the same cells. Interval: numerical (twice the cells and
    steps).
``kick_chain``
    The random-phase chain of exact kicks (`kick.KickTable`) plus v each orbit, to the
    sea's exit, plus the transit.
``split_walks``
    Exact zero-torque orbits (`spinmodel.fast.map_nodes`) with the torque's share of the
    orbit added in two parts around them, before and after the pericentre passage
    (`split_increment`: exact at sigma = 0, and the pericentre phase the kick sees is the
    torque's), walked all the way to fission (through the regular region too, so the transit is
    tested, not assumed). Justified against the exact map with the torque on by
    `split_error` (the one-orbit difference, which is second order: sigma times Y).
``walks``
    The exact map with the torque: `spinmodel.fast` with ``yorp=`` when the compiled
    engine has it, else the CasADi `yorp.YorpMap` (~30 ms per orbit: tiny runs only).

Spin-down (v < 0). The drift carries the spin down through the sea and out at the
retrograde barrier, then through the retrograde regular region to -omega_f: in this
model (fixed obliquity, constant torque through omega = 0, as in `yorp.YorpMap`) a
spin-down body ends at retrograde fission. On the way it crosses |omega| < f'_peri, where
the rotation-averaged torque is not valid (`yorp.check_averaging`): the body tumbles or its
obliquity evolves (Vokrouhlicky et al. 2007), which this model does not contain, so the
spin-down fission times are flagged as formal (``averaging_valid = False``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .. import yorp
from ..errors import ParameterError, check_count, check_real
from .barrier import Barrier
from .fission import WalkTimes
from .kick import KickTable, kick_table
from .start import Start
from .times import MethodTimes, from_chains
from .yorp_diffusion import (  # noqa: F401 (re-exported)
    Domain,
    ExitDistribution,
    domain,
    drift_diffusion,
    from_exit,
)
from .yorp_walks import (  # noqa: F401 (re-exported)
    _fast_has_yorp,
    split_error,
    split_increment,
    split_map,
    yorp_walk_times,
)

#: Method names with YORP, in the order of the dataset's ``method`` dimension.
YORP_METHODS = ("walks", "split_walks", "kick_chain", "diffusion")


# ---------------------------------------------------------------- random-phase chain
def kick_chain_yorp(
    table: KickTable,
    dom: Domain,
    *,
    n_chains: int = 4000,
    n_max: int = 200_000,
    seed: int = 1,
    omega0: float = 0.0,
    omega0_range: tuple[float, float] | None = None,
) -> WalkTimes:
    """First passage of the random-phase chain of exact kicks plus the drift each orbit
    (`fission.kick_chain_times` with the drift), to the sea's exit, plus the transit."""
    n_chains = check_count("n_chains", n_chains)
    n_max = check_count("n_max", n_max)
    w, d = np.asarray(table.omega), np.asarray(table.kick)
    n_th = d.shape[1]
    rng = np.random.default_rng(seed)
    if omega0_range is not None:
        starts = rng.uniform(float(omega0_range[0]), float(omega0_range[1]), n_chains)
    else:
        starts = np.full(n_chains, float(omega0))
    om = starts.copy()
    exit_t = np.full(n_chains, math.inf)
    tau = np.full(n_chains, math.inf)
    alive = np.arange(n_chains)
    v = dom.drift
    for k in range(1, n_max + 1):
        if alive.size == 0:
            break
        x = om[alive]
        i = np.clip(np.searchsorted(w, x) - 1, 0, w.size - 2)
        tw = np.clip((x - w[i]) / (w[i + 1] - w[i]), 0.0, 1.0)
        u = rng.uniform(0.0, n_th, x.size)
        j = np.minimum(u.astype(np.int64), n_th - 1)
        tu = u - j
        j1 = (j + 1) % n_th
        kick = (1 - tw) * ((1 - tu) * d[i, j] + tu * d[i, j1]) + tw * (
            (1 - tu) * d[i + 1, j] + tu * d[i + 1, j1]
        )
        x = x + kick + v
        hit_up = x >= dom.upper
        hit_lo = x <= dom.lower
        if not dom.upper_absorbing:
            x = np.where(hit_up, 2.0 * dom.upper - x, x)
            hit_up[:] = False
        if not dom.lower_absorbing:
            x = np.where(hit_lo, 2.0 * dom.lower - x, x)
            hit_lo[:] = False
        om[alive] = x
        hit = hit_up | hit_lo
        exit_t[alive[hit]] = k
        tau[alive[hit_up]] = dom.tau_upper
        tau[alive[hit_lo]] = dom.tau_lower
        alive = alive[~hit]
    total = exit_t + tau
    times = np.where(total <= n_max, total, math.inf)
    return WalkTimes(times, n_max, math.nan if omega0_range else float(omega0),
                     dom.omega_fission, seed, starts)  # fmt: skip


# ---------------------------------------------------------------- one body
@functools.lru_cache(maxsize=32)
def sea(e: float, sigma: float) -> tuple[Barrier, KickTable]:
    """The sea's barriers and the exact kick table over the whole sea (cached)."""
    from .barrier import barrier

    br = barrier(e, sigma)
    return br, kick_table(e, sigma, br.omega_lower, br.omega_upper)


@dataclass(frozen=True)
class YorpTimes:
    """Time to fission with YORP from one start, by each method (orbits).

    Attributes
    ----------
    methods : dict of str to MethodTimes
    domain : Domain
    start : Start
    region : str
        Where the start lies: "chaotic_sea", "regular_region" (beyond a barrier) or
        "past_fission".
    y, drift : float
        Y (n^2) and the drift per orbit (n).
    exit : ExitDistribution or None
    p_upper, p_lower : float
        Fraction leaving the sea through each end (drift-diffusion).
    walks, split, chain : WalkTimes or None
    """

    methods: dict
    domain: Domain
    start: Start
    region: str
    y: float
    drift: float
    horizon: int
    exit: ExitDistribution | None = None
    p_upper: float = math.nan
    p_lower: float = math.nan
    walks: WalkTimes | None = None
    split: WalkTimes | None = None
    chain: WalkTimes | None = None


def _deterministic(method: str, horizon: int, t: float) -> MethodTimes:
    f = 1.0 if t <= horizon else 0.0
    v = [t] * 3
    capped = min(t, horizon)
    return MethodTimes(method, 0, horizon, f, f, f, *v, *v, *v, *v, capped, capped, capped, 0)


def yorp_fission_times(
    e: float,
    sigma: float,
    y: float,
    omega_fission: float,
    start: Start,
    *,
    barrier: Barrier | None = None,
    table: KickTable | None = None,
    walks: int = 0,
    split_walks: int = 0,
    kick_chains: int = 4000,
    n_max: int = 200_000,
    seed: int = 0,
    executor=None,
    n_cells: int = 800,
    n_steps: int = 3000,
) -> YorpTimes:
    """Time to fission with the torque Y (units of n^2) from ``start``, by each method.

    The start is one spin or a band (`start.Start`); a single start beyond a barrier with
    the drift towards fission crosses the regular region deterministically, one with the
    drift into the sea enters it at the barrier first.
    """
    n_max = check_count("n_max", n_max)
    if barrier is None or table is None:
        barrier, table = sea(float(e), float(sigma))
    v = yorp.drift_per_orbit(y, e)
    dom = domain(barrier, omega_fission, v)
    wf = dom.omega_fission
    out: dict[str, MethodTimes] = {}
    lo0, hi0 = start.omega_min, start.omega_max
    if min(abs(lo0), abs(hi0)) >= wf:
        return YorpTimes({m: _deterministic(m, n_max, 0.0) for m in YORP_METHODS}, dom, start,
                         "past_fission", y, v, n_max)  # fmt: skip
    shift = 0.0
    region = "chaotic_sea"
    if start.single and not (barrier.omega_lower < lo0 < barrier.omega_upper):
        region = "regular_region"
        w0 = lo0
        if (w0 > 0 and v > 0) or (w0 < 0 and v < 0):  # straight to fission
            t = (wf - abs(w0)) / abs(v)
            return YorpTimes({m: _deterministic(m, n_max, t) for m in YORP_METHODS}, dom,
                             start, region, y, v, n_max)  # fmt: skip
        if v == 0:
            nan = MethodTimes("diffusion", 0, n_max, *([0.0] * 3), *([math.nan] * 15), 0)
            return YorpTimes({"diffusion": nan}, dom, start, region, y, v, n_max)
        edge = barrier.omega_upper if w0 > 0 else barrier.omega_lower
        shift = abs(w0 - edge) / abs(v)
        lo0 = hi0 = edge - math.copysign(1e-6 * max(1.0, abs(edge)), edge)
    lo0 = max(lo0, dom.lower)
    hi0 = min(hi0, dom.upper)
    band = None if lo0 == hi0 else (lo0, hi0)
    start_arg = lo0 if band is None else band
    dists = tuple(
        drift_diffusion(table.omega, table.msq, dom, start_arg, n_cells=c, n_steps=s)
        for c, s in ((n_cells, n_steps), (2 * n_cells, 2 * n_steps))
    )
    if shift:
        dists = tuple(
            ExitDistribution(
                x.t + shift,
                x.absorbed_lower,
                x.absorbed_upper,
                x.p_lower,
                x.p_upper,
                x.mean_exit + shift,
                x.domain,
            )  # fmt: skip
            for x in dists
        )
        dists = tuple(
            ExitDistribution(
                np.concatenate([[0.0], x.t]),
                np.concatenate([[0.0], x.absorbed_lower]),
                np.concatenate([[0.0], x.absorbed_upper]),
                x.p_lower,
                x.p_upper,
                x.mean_exit,
                x.domain,
            )  # fmt: skip
            for x in dists
        )
    out["diffusion"] = from_exit(dists, n_max)
    chain = wt = st = None
    if kick_chains:
        chain = kick_chain_yorp(table, dom, n_chains=kick_chains, n_max=n_max, seed=seed + 1,
                                omega0=lo0, omega0_range=band)  # fmt: skip
        if shift:
            chain = WalkTimes(np.where(chain.times + shift <= n_max, chain.times + shift,
                                       math.inf), n_max, chain.omega0, wf, chain.seed,
                              chain.starts)  # fmt: skip
        out["kick_chain"] = from_chains("kick_chain", chain)
    if split_walks:
        st = yorp_walk_times("split", e, sigma, y, wf, start, n_chains=split_walks,
                             n_max=n_max, seed=seed, executor=executor)  # fmt: skip
        out["split_walks"] = from_chains("split_walks", st)
    if walks:
        wt = yorp_walk_times("exact", e, sigma, y, wf, start, n_chains=walks, n_max=n_max,
                             seed=seed, executor=executor)  # fmt: skip
        out["walks"] = from_chains("walks", wt)
    ordered = {m: out[m] for m in YORP_METHODS if m in out}
    return YorpTimes(ordered, dom, start, region, y, v, n_max, dists[0], dists[0].p_upper,
                     dists[0].p_lower, wt, st, chain)  # fmt: skip


def median_years(body, sigma: float, y: float, start: Start | None = None, **kw) -> float:
    """The drift-diffusion median time to fission of ``body`` with torque Y, years
    (default start: uniform over the prograde sea below the barrier and the fission spin)."""
    from .start import resolve_start

    br, tab = sea(float(body.e), float(sigma))
    wf = body.fission_omega
    st = start if start is not None else resolve_start(br, wf)
    v = yorp.drift_per_orbit(y, body.e)
    dom = domain(br, wf, v)
    lo0, hi0 = max(st.omega_min, dom.lower), min(st.omega_max, dom.upper)
    arg = lo0 if lo0 == hi0 else (lo0, hi0)
    x = drift_diffusion(tab.omega, tab.msq, dom, arg, **kw)
    return x.quantile(0.5) * body.period_yr


# ---------------------------------------------------------------- thresholds
def threshold_coefficient(
    body,
    sigma: float,
    years: float,
    radius_m: float,
    density_kg_m3: float,
    sign: int = 1,
    luminosity_lsun: float = 1.0,
    **kw,
) -> float:
    """The coefficient |C| (of sign ``sign``) above which the drift-diffusion median time
    to fission from the default start is within ``years`` (NaN if none up to |C| = 10)."""
    from scipy.optimize import brentq

    years = check_real("years", years, lo=0.0)

    def y_of(c):
        rate = yorp.rate_from_coefficient(sign * c, radius_m, density_kg_m3, body.a, body.e,
                                          luminosity_lsun)  # fmt: skip
        return yorp.dimensionless(rate, body.n_rad_per_day, body.e)

    def g(logc):
        t = median_years(body, sigma, y_of(10.0**logc), **kw)
        return (math.log(t) if math.isfinite(t) and t > 0 else 100.0) - math.log(years)

    lo, hi = -12.0, 1.0
    if g(hi) > 0:
        return math.nan
    if g(lo) <= 0:
        return 0.0
    return 10.0 ** brentq(g, lo, hi, xtol=1e-4)


# ---------------------------------------------------------------- the boundary
def transit_law_q(
    e: float, radius_m: float, coefficient: float, years: float, density_kg_m3: float,
    luminosity_lsun: float = 1.0,
) -> float:  # fmt: skip
    """The pericentre (au) whose YORP spin-up from rest to the fission spin takes ``years``:

        q = [L G1 C t (1 - e)^(3/2) / (2 pi rho R^2 omega_f (1 + e)^(1/2))]^(1/2),

    omega_f = sqrt(4 pi G rho / 3): from d omega/dt = L G1 C / (2 pi rho R^2 a^2 sqrt(1-e^2))
    and a^2 sqrt(1 - e^2) = q^2 (1 + e)^(1/2) (1 - e)^(-3/2). The law the boundary follows
    where the sea lies far below the fission spin (the barrier and the time in the sea are
    small corrections); q ~ R^-1 (C t L)^(1/2) rho^(-3/4).
    """
    from ..bodies import AU_M, G_SI, SECONDS_PER_DAY

    wf = math.sqrt(4.0 * math.pi * G_SI * density_kg_m3 / 3.0)
    t = years * 365.25 * SECONDS_PER_DAY
    q2 = (luminosity_lsun * yorp.G1_SI * coefficient * t * (1 - e) ** 1.5
          / (2 * math.pi * density_kg_m3 * radius_m**2 * wf * math.sqrt(1 + e)))  # fmt: skip
    return math.sqrt(q2) / AU_M


def q_max_yorp(
    e: float,
    sigma: float,
    radius_m: float,
    coefficient: float,
    years: float,
    *,
    host_mass_msun: float = 1.0,
    luminosity_lsun: float = 1.0,
    fission_hours: float = 3.0,
    n_cells: int = 400,
    n_steps: int = 1500,
) -> float:
    """The largest pericentre (au) at which a body of this radius and coefficient reaches
    fission within ``years`` (drift-diffusion median from the default start, plus transit)."""
    from scipy.optimize import brentq

    from .. import bodies
    from .start import resolve_start

    rho = _density(fission_hours)
    br, tab = sea(float(e), float(sigma))

    def median_years_at(q):
        a = q / (1 - e)
        body = bodies.Body(name="q", e=e, period_yr=bodies.orbital_period_yr(a, host_mass_msun),
                           a_au=a, q_au=q, fission_period_hours=fission_hours,
                           host_mass_msun=host_mass_msun)  # fmt: skip
        rate = yorp.rate_from_coefficient(coefficient, radius_m, rho, a, e, luminosity_lsun)
        y = yorp.dimensionless(rate, body.n_rad_per_day, e)
        wf = body.fission_omega
        st = resolve_start(br, wf)
        dom = domain(br, wf, yorp.drift_per_orbit(y, e))
        lo0, hi0 = max(st.omega_min, dom.lower), min(st.omega_max, dom.upper)
        x = drift_diffusion(tab.omega, tab.msq, dom, (lo0, hi0), n_cells=n_cells,
                            n_steps=n_steps)  # fmt: skip
        return x.quantile(0.5) * body.period_yr

    def g(logq):
        t = median_years_at(10.0**logq)
        return (math.log(t) if math.isfinite(t) and t > 0 else 100.0) - math.log(years)

    guess = transit_law_q(e, radius_m, coefficient, years, rho, luminosity_lsun)
    lo, hi = math.log10(guess) - 1.5, math.log10(guess) + 0.5
    while g(lo) > 0 and lo > -6:
        lo -= 1.0
    while g(hi) < 0 and hi < 3:
        hi += 1.0
    return 10.0 ** brentq(g, lo, hi, xtol=1e-4)


def _density(fission_hours: float) -> float:
    from ..radiation import density_from_fission_hours

    return density_from_fission_hours(fission_hours)


#: Radii (m), times (yr) and coefficients of the default boundary table.
BOUNDARY_RADII_M = (100.0, 300.0, 1000.0, 3000.0)
BOUNDARY_YEARS = (1e6, 1e7, 1e8, 4.5e9)


def boundary_axes_dataset(data_vars, hosts, radii_m, years, *, mass: str, luminosity: str,
                          coords=None):  # fmt: skip
    """``data_vars`` as a Dataset on the axes of the boundary datasets with YORP.

    The coordinates ``host_name`` (dimension ``host``), then ``coords`` (the dataset's own:
    the coefficient, or e and sigma), then ``radius`` (m) and ``horizon`` (the time
    available, yr), and after ``data_vars`` the host variables named ``mass`` (M_sun) and
    ``luminosity`` (L_sun), every one with CF units and a long_name; ``hosts``: (name,
    mass M_sun, luminosity L_sun) triples. Shared by `boundary_dataset` and
    `yorp_boundary.boundary_grid_dataset`, whose host variables are named differently.
    """
    import xarray as xr

    from ..provenance import cf_units

    return xr.Dataset(
        {
            **data_vars,
            mass: ("host", np.array([float(h[1]) for h in hosts]),
                   {**cf_units("M_sun"), "long_name": "host mass in solar masses"}),
            luminosity: ("host", np.array([float(h[2]) for h in hosts]),
                         {"units": "1", "spinmodel_units": "L_sun",
                          "long_name": "host luminosity in solar luminosities"}),
        },
        coords={
            "host_name": ("host", [str(h[0]) for h in hosts], {"long_name": "host"}),
            **(coords or {}),
            "radius": ("radius", np.array(radii_m, float),
                       {"units": "m", "long_name": "mean radius of the body"}),
            "horizon": ("horizon", np.array(years, float),
                        {"units": "yr", "long_name": "time available for the spin-up"}),
        },
    )  # fmt: skip


def boundary_dataset(
    coefficients,
    *,
    e: float = 0.9684,
    sigma: float = 0.2,
    radii_m=BOUNDARY_RADII_M,
    years=BOUNDARY_YEARS,
    hosts=(("Sun", 1.0, 1.0), ("white dwarf", 0.6, 1e-3)),
    fission_hours: float = 3.0,
    progress=None,
):
    """q_max over (host, coefficient, radius, horizon) with the transit law beside it.

    ``hosts``: (name, mass M_sun, luminosity L_sun) triples. ``horizon`` is the time
    available (yr), named as in `yorp_boundary.boundary_grid_dataset` (a coordinate named
    ``time`` reads as a CF time axis); every variable has CF units and a long_name.
    """
    from ..provenance import provenance
    from .boundary import q_max as q_max_gravity

    cs = [float(c) for c in coefficients]
    for c in cs:
        if not c > 0:
            raise ParameterError(
                f"--yorp {c!r} for the boundary; accepted: a spin-up coefficient > 0 "
                "(a spin-down one never spins a body up to fission in this model)"
            )
    shape = (len(hosts), len(cs), len(radii_m), len(years))
    qm = np.full(shape, math.nan)
    law = np.full(shape, math.nan)
    rho = _density(fission_hours)
    br, _ = sea(float(e), float(sigma))
    reach = max(br.omega_upper, -br.omega_lower)
    qg = [q_max_gravity(e, reach, m, fission_hours) for _, m, _ in hosts]
    total = int(np.prod(shape))
    done = 0
    for h, (_, mass, lum) in enumerate(hosts):
        for i, c in enumerate(cs):
            for j, r in enumerate(radii_m):
                for k, t in enumerate(years):
                    qm[h, i, j, k] = q_max_yorp(e, sigma, r, c, t, host_mass_msun=mass,
                                                luminosity_lsun=lum,
                                                fission_hours=fission_hours)  # fmt: skip
                    law[h, i, j, k] = transit_law_q(e, r, c, t, rho, lum)
                    done += 1
                    if progress is not None:
                        progress(done, total)
    dims = ("host", "coefficient", "radius", "horizon")
    ds = boundary_axes_dataset(
        {
            "q_max": (dims, qm, {"units": "au", "long_name": "largest pericentre at which the "
                                 "median time to fission (drift-diffusion from the default "
                                 "start, plus the transit above the sea) is within the horizon"}),
            "q_max_transit_law": (dims, law, {"units": "au", "long_name": "the transit law "
                                              "q = [L G1 C t (1-e)^1.5 / (2 pi rho R^2 omega_f "
                                              "(1+e)^0.5)]^0.5"}),
            "q_max_gravity": ("host", np.array(qg), {"units": "au", "long_name": "largest "
                                                      "break-up pericentre without radiation"}),
        },
        hosts, radii_m, years, mass="host_mass_msun", luminosity="host_luminosity_lsun",
        coords={"coefficient": ("coefficient", np.array(cs), {"units": "1", "long_name":
                                "YORP coefficient C (Scheeres 2007)"})},
    )  # fmt: skip
    ds.attrs.update(
        provenance(
            title="spinmodel break-up boundary with YORP",
            e=float(e),
            sigma=float(sigma),
            fission_period_hours=float(fission_hours),
            density_kg_m3=rho,
            yorp_normalisation="Scheeres 2007, Icarus 188, 430",
            omega_barrier_n=float(br.omega_upper),
        )
    )
    return ds


__all__ = [
    "BOUNDARY_RADII_M",
    "BOUNDARY_YEARS",
    "Domain",
    "ExitDistribution",
    "YORP_METHODS",
    "YorpTimes",
    "boundary_axes_dataset",
    "boundary_dataset",
    "domain",
    "drift_diffusion",
    "from_exit",
    "kick_chain_yorp",
    "median_years",
    "q_max_yorp",
    "sea",
    "split_error",
    "split_increment",
    "threshold_coefficient",
    "transit_law_q",
    "yorp_fission_times",
    "yorp_walk_times",
]
