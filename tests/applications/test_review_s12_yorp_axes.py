"""The two boundary datasets with YORP share their axes (review s12, item 1).

`yorp_fission.boundary_dataset` (one (e, sigma), over the coefficient) and
`yorp_boundary.boundary_grid_dataset` (over (e, sigma)) are built on one helper,
`yorp_fission.boundary_axes_dataset`: the host, radius and horizon coordinates and the
host variables must agree attribute for attribute, under their two names. q_max_yorp is
replaced by a cheap stand-in here (its own tests are in test_yorp_fission.py): what is
checked is the datasets' frame, not the numbers.
"""

from __future__ import annotations

import numpy as np

from spinmodel.breakup import yorp_boundary as yb
from spinmodel.breakup import yorp_fission as yf

HOSTS = (("Sun", 1.0, 1.0), ("white dwarf", 0.6, 1e-3))
RADII = (100.0, 1000.0)
YEARS = (1e6, 4.5e9)


def _cell(e, sigma):
    shape = (len(HOSTS), len(RADII), len(YEARS))
    q = np.linspace(0.01, 1.0, int(np.prod(shape))).reshape(shape)
    return {"e": e, "sigma": sigma, "coefficient": 0.01, "q_max": q.tolist(),
            "q_max_transit_law": (0.9 * q).tolist(), "q_max_gravity": [0.1, 0.05],
            "omega_barrier": 3.0, "omega_barrier_below": -2.0,
            "options": {"radii_m": list(RADII), "years": list(YEARS),
                        "hosts": [list(h) for h in HOSTS], "fission_hours": 3.0,
                        "n_cells": 400, "n_steps": 1500}}  # fmt: skip


def test_the_boundary_and_the_grid_dataset_have_the_same_axes_and_host_variables(monkeypatch):
    monkeypatch.setattr(yf, "q_max_yorp", lambda e, s, r, c, t, **kw: 1.0 / r)
    one = yf.boundary_dataset([0.01], radii_m=RADII, years=YEARS, hosts=HOSTS)
    grid = yb.boundary_grid_dataset([_cell(0.9684, 0.2), _cell(0.9, 0.4)])
    for name in ("host_name", "radius", "horizon"):
        assert one[name].identical(grid[name]), name
    assert one.host_mass_msun.identical(grid.host_mass.rename("host_mass_msun"))
    assert one.host_luminosity_lsun.identical(grid.host_luminosity.rename("host_luminosity_lsun"))
    assert list(one.coords) == ["host_name", "coefficient", "radius", "horizon"]
    assert list(grid.coords) == ["host_name", "e", "sigma", "radius", "horizon"]
    for ds in (one, grid):
        for name, v in ds.variables.items():
            assert "long_name" in v.attrs, name
            assert "units" in v.attrs or v.dtype.kind in "OU", name  # host_name: text
    np.testing.assert_array_equal(one.q_max.values[0, 0, :, 0], [1 / r for r in RADII])
