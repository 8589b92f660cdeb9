"""The break-up boundary with YORP over the orbit's eccentricity and the body's triaxiality.

`yorp_fission.q_max_yorp` gives the largest pericentre at which a body of radius R and
YORP coefficient C reaches fission within a time t (drift-diffusion median from the default
start, plus the transit above the sea), for one (e, sigma); `yorp_fission.boundary_dataset`
tabulates it at one (e, sigma). This module tabulates it over a grid of (e, sigma), one
cell at a time so that a long run can keep every finished cell (`boundary_cell`), and puts
the cells together as one CF dataset (`boundary_grid_dataset`) with the transit law
(`yorp_fission.transit_law_q`), their ratio and the gravity-only boundary beside it.

`grid_summary` condenses a grid into the numbers docs/yorp.md quotes: the ratio of q_max to
the transit law by cell, where the time in the sea (the "sea correction") moves q_max by
more than 5 % above the law, and the radius at which q_max reaches a given pericentre (the
mean q* ~ 0.076 au of Granvik et al. 2016, Nature 530, 303) within a time, interpolated in
log R between the grid's radii.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from ..errors import ParameterError, check_real
from .yorp_fission import (
    BOUNDARY_RADII_M,
    BOUNDARY_YEARS,
    boundary_axes_dataset,
    q_max_yorp,
    sea,
    transit_law_q,
)

#: The grid of (e, sigma) and the hosts of the default boundary atlas with YORP.
GRID_E = (0.9, 0.95, 0.9684, 0.99)
GRID_SIGMA = (0.2, 0.4)
#: (name, mass M_sun, luminosity L_sun): the Sun, and a 0.6 M_sun white dwarf at 1e-3 L_sun.
GRID_HOSTS = (("Sun", 1.0, 1.0), ("white dwarf", 0.6, 1e-3))
#: Granvik et al. (2016): the mean perihelion distance below which near-Earth asteroids
#: are destroyed, au.
GRANVIK_Q_STAR_AU = 0.076
#: Ratio q_max / transit law above which the time in the sea is said to matter.
SEA_MATTERS = 1.05


def boundary_cell(
    e: float,
    sigma: float,
    coefficient: float,
    *,
    radii_m: Sequence[float] = BOUNDARY_RADII_M,
    years: Sequence[float] = BOUNDARY_YEARS,
    hosts=GRID_HOSTS,
    fission_hours: float = 3.0,
    n_cells: int = 400,
    n_steps: int = 1500,
    progress: Callable[[str], None] | None = None,
) -> dict:
    """q_max with YORP (au) over (host, radius, time) at one (e, sigma), as plain lists.

    Returns a dict with ``q_max`` and ``q_max_transit_law`` (nested lists host x radius x
    time), ``q_max_gravity`` (per host, no radiation), the sea's barriers (units of n) and
    the options, so that a finished cell can be stored as JSON and put in the grid later.
    """
    from ..radiation import density_from_fission_hours
    from .boundary import q_max as q_max_gravity

    e = check_real("e", e, lo=0.0, hi=1.0)
    sigma = check_real("sigma", sigma, lo=0.0, hi=1.0)
    c = check_real("coefficient", coefficient)
    if not c > 0:
        raise ParameterError(
            f"coefficient {coefficient!r} for the boundary; accepted: a spin-up coefficient > 0"
        )
    rho = density_from_fission_hours(fission_hours)
    br, _ = sea(float(e), float(sigma))
    reach = max(br.omega_upper, -br.omega_lower)
    qm, law = [], []
    for name, mass, lum in hosts:
        rows_q, rows_l = [], []
        for r in radii_m:
            row_q, row_l = [], []
            for t in years:
                q = q_max_yorp(e, sigma, float(r), c, float(t), host_mass_msun=mass,
                               luminosity_lsun=lum, fission_hours=fission_hours,
                               n_cells=n_cells, n_steps=n_steps)  # fmt: skip
                row_q.append(q)
                row_l.append(transit_law_q(e, float(r), c, float(t), rho, lum))
                if progress is not None:
                    progress(f"e={e:g} sigma={sigma:g} {name} R={r:g} m t={t:g} yr: "
                             f"q_max={q:.4g} au (law {row_l[-1]:.4g})")  # fmt: skip
            rows_q.append(row_q)
            rows_l.append(row_l)
        qm.append(rows_q)
        law.append(rows_l)
    return {
        "e": float(e),
        "sigma": float(sigma),
        "coefficient": c,
        "q_max": qm,
        "q_max_transit_law": law,
        "q_max_gravity": [q_max_gravity(e, reach, m, fission_hours) for _, m, _ in hosts],
        "omega_barrier": float(br.omega_upper),
        "omega_barrier_below": float(br.omega_lower),
        "options": {
            "radii_m": [float(r) for r in radii_m],
            "years": [float(t) for t in years],
            "hosts": [[str(n), float(m), float(lum)] for n, m, lum in hosts],
            "fission_hours": float(fission_hours),
            "n_cells": int(n_cells),
            "n_steps": int(n_steps),
        },
    }


def boundary_grid_dataset(cells: Sequence[dict], **attrs):
    """The cells of `boundary_cell` (one coefficient, the same options) as one Dataset over
    (host, e, sigma, radius, horizon), with the transit law, the ratio and the gravity-only
    boundary; every variable with CF units and a long_name, provenance in the attributes."""
    from ..provenance import cf_units, provenance

    if not cells:
        raise ParameterError("no boundary cells to put together; accepted: at least one")
    opts = cells[0]["options"]
    coef = cells[0]["coefficient"]
    for c in cells:
        if c["options"] != opts or c["coefficient"] != coef:
            raise ParameterError(
                f"boundary cell e={c['e']:g}, sigma={c['sigma']:g} was made with other "
                "options or another coefficient; accepted: cells of one run"
            )
    es = sorted({c["e"] for c in cells})
    ss = sorted({c["sigma"] for c in cells})
    hosts = opts["hosts"]
    shape = (len(hosts), len(es), len(ss), len(opts["radii_m"]), len(opts["years"]))
    qm = np.full(shape, math.nan)
    law = np.full(shape, math.nan)
    qg = np.full(shape[:3], math.nan)
    wb = np.full(shape[1:3], math.nan)
    wl = np.full(shape[1:3], math.nan)
    for c in cells:
        i, j = es.index(c["e"]), ss.index(c["sigma"])
        qm[:, i, j] = np.asarray(c["q_max"], float)
        law[:, i, j] = np.asarray(c["q_max_transit_law"], float)
        qg[:, i, j] = np.asarray(c["q_max_gravity"], float)
        wb[i, j] = c["omega_barrier"]
        wl[i, j] = c["omega_barrier_below"]
    dims = ("host", "e", "sigma", "radius", "horizon")
    n_units = cf_units("n")
    ds = boundary_axes_dataset(
        {
            "q_max": (dims, qm, {"units": "au", "long_name": "largest pericentre at which the "
                                 "median time to fission with YORP (drift-diffusion from the "
                                 "default start, plus the transit above the sea) is within "
                                 "the horizon"}),
            "q_max_transit_law": (dims, law, {"units": "au", "long_name": "the transit law "
                                              "q = [L G1 C t (1-e)^1.5 / (2 pi rho R^2 "
                                              "omega_f (1+e)^0.5)]^0.5"}),
            "q_max_law_ratio": (dims, qm / law, {"units": "1", "long_name": "q_max divided "
                                                 "by the transit law"}),
            "q_max_gravity": (dims[:3], qg, {"units": "au", "long_name": "largest break-up "
                                             "pericentre without radiation"}),
            "omega_barrier": (("e", "sigma"), wb, {**n_units, "long_name": "upper (prograde) "
                                                   "barrier of the chaotic sea"}),
            "omega_barrier_below": (("e", "sigma"), wl, {**n_units, "long_name": "lower "
                                                         "(retrograde) barrier of the sea"}),
        },
        hosts, opts["radii_m"], opts["years"], mass="host_mass", luminosity="host_luminosity",
        coords={
            "e": ("e", np.array(es), {"units": "1", "long_name": "orbital eccentricity"}),
            "sigma": ("sigma", np.array(ss), {"units": "1", "long_name":
                                              "triaxiality (B - A)/C"}),
        },
    )  # fmt: skip
    from ..radiation import density_from_fission_hours

    ds.attrs.update(
        provenance(
            title="spinmodel break-up boundary with YORP over (e, sigma)",
            yorp_coefficient=float(coef),
            yorp_normalisation="Scheeres 2007, Icarus 188, 430",
            fission_period_hours=float(opts["fission_hours"]),
            density_kg_m3=density_from_fission_hours(opts["fission_hours"]),
            drift_diffusion_cells=int(opts["n_cells"]),
            drift_diffusion_steps=int(opts["n_steps"]),
            **attrs,
        )
    )
    return ds


def radius_reaching(radii, q, target: float) -> float:
    """The radius (m) at which q_max(R) equals ``target``, interpolated linearly in
    (log R, log q) between the two grid radii that bracket it (q_max falls with R); NaN
    when the grid does not bracket it."""
    r = np.log(np.asarray(radii, float))
    lq = np.log(np.asarray(q, float))
    lt = math.log(check_real("target", target, lo=0.0))
    for k in range(len(r) - 1):
        a, b = lq[k], lq[k + 1]
        if np.isfinite(a) and np.isfinite(b) and (a - lt) * (b - lt) <= 0 and a != b:
            return float(math.exp(r[k] + (lt - a) * (r[k + 1] - r[k]) / (b - a)))
    return math.nan


def grid_summary(ds, q_star: float = GRANVIK_Q_STAR_AU, horizon_yr: float = 1e7) -> dict:
    """What docs/yorp.md quotes from a grid dataset, as plain numbers (JSON-ready).

    Per host, e and sigma (keys ``HOST.e0.9684.s0.2``): q_max and the ratio to the law over
    (radius, horizon), the gravity-only q_max, the radius whose q_max is ``q_star`` within
    ``horizon_yr``; per host: the largest ratio and where it is, the largest ratio among
    cells whose q_max exceeds 2.5 times the gravity-only boundary (where the law is meant to
    hold), the number of cells where the sea matters (ratio above `SEA_MATTERS`), and the
    largest change of q_max between the first and the last sigma, far from and near the
    gravity-only boundary.
    """
    out: dict = {"q_star_au": q_star, "horizon_for_q_star_yr": horizon_yr,
                 "sea_matters_ratio": SEA_MATTERS}  # fmt: skip
    k_t = int(np.argmin(np.abs(np.log(ds.horizon.values / horizon_yr))))
    for h, host in enumerate(ds.host_name.values):
        key = "sun" if str(host) == "Sun" else "white_dwarf"
        far_ratio, n_matter, n_all = [], 0, 0
        cells = {}
        for i, e in enumerate(ds.e.values):
            for j, s in enumerate(ds.sigma.values):
                q = ds.q_max.values[h, i, j]
                ratio = ds.q_max_law_ratio.values[h, i, j]
                qg = float(ds.q_max_gravity.values[h, i, j])
                far = q > 2.5 * qg
                far_ratio += list(ratio[far])
                n_matter += int(np.sum(ratio > SEA_MATTERS))
                n_all += int(np.sum(np.isfinite(ratio)))
                cells[f"e{e:g}_s{s:g}"] = {
                    "q_max_au": q.tolist(),
                    "ratio": ratio.tolist(),
                    "q_max_gravity_au": qg,
                    "omega_barrier_n": float(ds.omega_barrier.values[i, j]),
                    "radius_at_q_star_m": radius_reaching(ds.radius.values, q[:, k_t], q_star),
                }
        ratios = ds.q_max_law_ratio.values[h]
        at = np.unravel_index(int(np.nanargmax(ratios)), ratios.shape)
        out[key] = {
            "cells": cells,
            "max_ratio": float(ratios[at]),
            "max_ratio_at": {
                "e": float(ds.e.values[at[0]]),
                "sigma": float(ds.sigma.values[at[1]]),
                "radius_m": float(ds.radius.values[at[2]]),
                "horizon_yr": float(ds.horizon.values[at[3]]),
            },  # fmt: skip
            **_sigma_effect(ds, h),
            "max_ratio_far": float(max(far_ratio)) if far_ratio else math.nan,
            "cells_sea_matters": n_matter,
            "cells_total": n_all,
        }
    return out


def _sigma_effect(ds, h: int) -> dict:
    """The largest relative change of q_max between the grid's first and last sigma, where
    q_max is above 2.5 times the gravity-only boundary at both ("far") and elsewhere."""
    if ds.sizes["sigma"] < 2:
        return {}
    q = ds.q_max.values[h]
    far = q > 2.5 * ds.q_max_gravity.values[h][..., None, None]
    both = far[:, 0] & far[:, -1]
    d = np.abs(q[:, -1] / q[:, 0] - 1.0)
    return {
        "sigma_effect_far": float(d[both].max()) if both.any() else math.nan,
        "sigma_effect_near": float(d[~both].max()) if (~both).any() else math.nan,
    }


__all__ = [
    "GRANVIK_Q_STAR_AU",
    "GRID_E",
    "GRID_HOSTS",
    "GRID_SIGMA",
    "SEA_MATTERS",
    "boundary_cell",
    "boundary_grid_dataset",
    "grid_summary",
    "radius_reaching",
]
