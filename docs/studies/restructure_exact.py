"""The exact map's outputs with whichever spinmodel is first on sys.path (issues 13, 27).

    python docs/studies/restructure_exact.py OUT

Writes OUT/exact.nc: `spinmodel.fast.map_nodes` on the reference nodes of tests/exact/test_fast.py
(REFERENCE_TABLE, read from this checkout's file by `ast`, so both checkouts see the same
nodes) and on 3 x 1000 seeded random nodes (lanes and one-node engine), 300 Jacobians
(`map_nodes_jacobian`), a 3000-orbit `iterate`, and the CVODES / IDAS maps
(`AphelionMap`) on 8 nodes. Compare two checkouts with restructure_compare.py.
"""

import ast
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from spinmodel import fast
from spinmodel.aphelion import AphelionMap
from spinmodel.model import SpinModel

out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
tests = Path(__file__).resolve().parents[2] / "tests"  # test_fast.py moved to tests/exact/
src = next(p for p in (tests / "exact" / "test_fast.py", tests / "test_fast.py") if p.exists())
src = src.read_text()
table = next(
    ast.literal_eval(n.value)
    for n in ast.parse(src).body
    if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == "REFERENCE_TABLE"
)
ref = np.array(table, float)
v = {}
th = np.empty(len(ref))
w = np.empty(len(ref))
for e in np.unique(ref[:, 0]):
    m = ref[:, 0] == e
    th[m], w[m] = fast.map_nodes(ref[m, 2], ref[m, 1], e, 0.2)[:2]
v["ref_theta"], v["ref_omega"] = ("ref", th), ("ref", w)
rng = np.random.default_rng(27)
for k, e in enumerate((0.9, 0.9684, 0.99)):
    t0 = rng.uniform(0, np.pi, 1000)
    w0 = rng.uniform(-1000, 3000, 1000)
    for lanes in (True, False):
        a, b = fast.map_nodes(t0, w0, e, 0.2, lanes=lanes)[:2]
        v[f"rand{k}_lanes{int(lanes)}_theta"] = ("node", a)
        v[f"rand{k}_lanes{int(lanes)}_omega"] = ("node", b)
t0 = rng.uniform(0, np.pi, 300)
w0 = rng.uniform(20, 2000, 300)
a, b, jac = fast.map_nodes_jacobian(t0, w0, 0.9684, 0.2)[:3]
v["jac_theta"], v["jac_omega"] = ("jnode", a), ("jnode", b)
v["jac"] = (("jnode", "i", "j"), np.asarray(jac).reshape(300, 2, 2))
it = fast.iterate(0.3, 900.0, 0.9684, 0.2, 3000)
v["iterate_theta"] = ("orbit", np.asarray(it[0]))
v["iterate_omega"] = ("orbit", np.asarray(it[1]))
t8, w8 = rng.uniform(0, np.pi, 8), rng.uniform(20, 1500, 8)
for backend in ("cvodes", "idas"):
    a, b = AphelionMap(SpinModel(0.9684, 0.2), backend=backend)(t8, w8)
    v[f"{backend}_theta"], v[f"{backend}_omega"] = ("cnode", a), ("cnode", b)
xr.Dataset(v).to_netcdf(out / "exact.nc")
print("exact done", out / "exact.nc")
