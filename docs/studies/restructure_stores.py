"""Build one store of each kind with whichever spinmodel is first on sys.path (issue 13).

    python docs/studies/restructure_stores.py OUT

The bundled grids' settings (random-theta 5 n x 41 and 20 n x 11 angles over -1000..2000 n,
theta-star 0.26 n x 31 on 899.9..1000 n, its symplectic fit), serially; compare two
checkouts' outputs with docs/studies/restructure_compare.py.
"""

import sys
import time
from pathlib import Path

import spinmodel
from spinmodel.executor import SerialExecutor
from spinmodel.grid import GridBuild, GridSpec

out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
print("spinmodel from", spinmodel.__file__, flush=True)
specs = {
    "rt5_s02.nc": dict(
        kind="random-theta",
        e=0.9684,
        sigma=0.2,
        omega_min=-1000.0,
        omega_max=2000.0,
        omega_step=5.0,
        theta_points=41,
        body="2006 HY51",
    ),
    "rt20_s04.nc": dict(
        kind="random-theta",
        e=0.9684,
        sigma=0.4,
        omega_min=-1000.0,
        omega_max=2000.0,
        omega_step=20.0,
        theta_points=11,
        body="2006 HY51",
    ),
    "ts_s02_900.nc": dict(
        kind="theta-star",
        e=0.9684,
        sigma=0.2,
        omega_min=899.9,
        omega_max=1000.0,
        omega_step=0.26,
        theta_points=31,
        body="2006 HY51",
    ),
}
for name, kw in specs.items():
    t = time.time()
    GridBuild(GridSpec(**kw), out / name).run(SerialExecutor())
    print(name, f"{time.time() - t:.0f} s", flush=True)
try:
    import xarray as xr

    from spinmodel.symplectic import fit_generating_function, write_symplectic

    ds = xr.open_dataset(out / "ts_s02_900.nc").load()
    write_symplectic(fit_generating_function(ds), out / "sym_s02_900.nc")
    print("sym done", flush=True)
except Exception as exc:
    print("symplectic fit failed:", exc)
