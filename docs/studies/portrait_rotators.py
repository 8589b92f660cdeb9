"""Hyperion's and Nereid's numbers that the portraits compute but do not store as variables.

    python docs/studies/portrait_rotators.py --hyperion workflow/out/hyperion_portrait/hyp.nc \
        --nereid workflow/out/nereid_portraits --regimes workflow/out/portrait_regimes

1. Hyperion (HYPERION: ``spinmodel portrait --e 0.1 --sigma 0.264``): the portrait's search
   for the circles bounding the sea, rerun on the file's own chaos lines (``sea.survey`` on
   its ``sea_fraction``, with its ``barrier_qmax``, ``barrier_refine``, ``sea_orbits`` and
   ``sea_grid``), for Greene's residues of every noble tested (the file keeps the circles,
   not the residues); the rerun's circles are checked against the file's (``agree``). Also
   the circles' aphelion ranges (the file's ``barrier_circle_range`` attributes) and the mean
   spins nu/2 of the rotation numbers.
2. Nereid (NEREID: the folder of ``nereid.nc`` and ``nereid_SIGMA.nc``): per file the rotation
   period at the circle above the sea, 2 pi / (omega_barrier n) with n the file's
   ``mean_motion_rad_per_day``, in days and hours; nu/2 of each rotation number; the
   period-1 resonances p:q from 1:2 to 12:1 whose orbit is elliptic (an island).
3. REGIMES: docs/studies/portrait_regimes.py records only its figure; the numbers it prints
   (sea orbits, circles and elliptic points at aphelion and pericentre) are read from its
   log (REGIMES/log.txt) into values here, as printed.
"""

from __future__ import annotations

import math
import re
from fractions import Fraction
from pathlib import Path

import _study

NAME = "portrait_rotators"


def _pq(p: int, q: int) -> str:
    return f"{p}:{q}"


def circle_tests(barrier) -> dict:
    """Greene's residues of the nobles a Barrier tested, keyed by nu (``%.4f``)."""
    out = {}
    for t in barrier.tests if barrier is not None else ():
        out[f"{t.nu:.4f}"] = {
            "nu": float(t.nu),
            "verdict": t.verdict,
            "q": [int(q) for q in t.q],
            "residue": {str(int(q)): float(r) for q, r in zip(t.q, t.residue, strict=True)},
            "residues": [float(r) for r in t.residue],
        }
    return out


def hyperion(path: Path, quick: bool = False) -> dict:
    """Part 1 for the portrait file ``path``."""
    import xarray as xr

    from spinmodel import SpinModel
    from spinmodel.portrait import sea

    with xr.open_dataset(path) as ds:
        ds = ds.load()
    e, sigma = float(ds.attrs["e"]), float(ds.attrs["sigma"])
    n_theta = int(str(ds.attrs.get("sea_grid", "21x12")).split("x")[1])
    out = {"e": e, "sigma": sigma}
    for side, key in (("above", "barrier"), ("below", "barrier_below")):
        rng = [float(x) for x in ds.attrs.get(f"{key}_circle_range", [math.nan] * 2)]
        nu = float(ds[f"{key}_rotation_number"])
        nu_sea = float(ds[f"{key}_rotation_number_sea"])
        out[side] = {
            "circle_range": rng,
            "nu": nu,
            "nu_sea": nu_sea,
            "mean_spin": nu / 2,
            "mean_spin_sea": nu_sea / 2,
        }
    rep = sea.survey(
        SpinModel(e, sigma),
        ds["omega_line"].values,
        ds["sea_fraction"].values,
        qmax=8 if quick else int(ds.attrs["barrier_qmax"]),
        refine=0 if quick else int(ds.attrs["barrier_refine"]),
        n_theta=n_theta,
        orbits=int(ds.attrs["sea_orbits"]),
    )
    for side, key in (("above", "omega_barrier"), ("below", "omega_barrier_below")):
        b = getattr(rep, side)
        out[side]["tests"] = circle_tests(b)
        got = math.nan if b is None else float(b.omega)
        out[side]["agree"] = bool(abs(got - float(ds[key])) < 1e-9)
        print(
            f"Hyperion, circle {side} the sea: file {float(ds[key]):.4f} n, rerun {got:.4f} n; "
            + "; ".join(
                f"nu {k} {t['verdict']} R = {', '.join(f'{r:+.3g}' for r in t['residues'])}"
                for k, t in out[side]["tests"].items()
            ),
            flush=True,
        )
    return out


def nereid(folder: Path) -> dict:
    """Part 2 for every portrait file of ``folder``."""
    import xarray as xr

    out = {}
    for nc in sorted(Path(folder).glob("nereid*.nc")):
        with xr.open_dataset(nc) as ds:
            ds = ds.load()
        n = float(ds.attrs["mean_motion_rad_per_day"])
        w = float(ds["omega_barrier"])
        days = 2 * math.pi / (w * n)
        d = {"rotation_period_days": days, "rotation_period_hours": 24 * days}
        for key in ("barrier_rotation_number", "barrier_rotation_number_sea"):
            for k in (key, key.replace("barrier", "barrier_below")):
                d[f"{k}_half"] = float(ds[k]) / 2
        pq = []
        for p, q, k, st in zip(
            ds["spin_orbit_p"].values,
            ds["spin_orbit_q"].values,
            ds["period"].values,
            ds["stability"].values,
            strict=True,
        ):
            if (
                int(k) == 1
                and str(st) == "elliptic"
                and Fraction(1, 2) <= Fraction(int(p), int(q)) <= 12
            ):
                pq.append((Fraction(int(p), int(q)), _pq(int(p), int(q))))
        pq = [s for _, s in sorted(set(pq))]
        d.update(islands=pq, islands_count=len(pq))
        if pq:
            d.update(islands_first=pq[0], islands_last=pq[-1])
        out[nc.stem] = d
        print(
            f"{nc.name}: circle {w:.3f} n = {days:.2f} d ({24 * days:.1f} h); period-1 islands "
            f"1:2..12:1: {len(pq)} {pq}",
            flush=True,
        )
    return out


NUM = r"([-+]?\d+(?:\.\d+)?)"
SEA = re.compile(
    rf"sea orbit from \({NUM} rad, {NUM} n\), (\d+) orbits: aphelion spin {NUM}\.\.{NUM} n; "
    rf"pericentre spin \(every 4th\) {NUM}\.\.{NUM} n"
)
CIRCLE = re.compile(
    rf"circle (above|below) the sea, nu = {NUM} \(start 0, {NUM} n; rotation number of the "
    rf"2000-orbit orbit {NUM}\): aphelion spin {NUM}\.\.{NUM} n, pericentre spin {NUM}\.\.{NUM} n"
)
POINT = re.compile(
    rf"elliptic (\d+):(\d+): aphelion \({NUM} rad, {NUM} n\), pericentre \({NUM} rad, {NUM} n\),"
    rf" island half-width {NUM} n"
)


def regimes(log: Path) -> dict:
    """Part 3: portrait_regimes.py's printed numbers from its log."""
    text = Path(log).read_text()
    orbits = [
        dict(
            zip(
                ("theta0", "omega0", "orbits", "aph_min", "aph_max", "peri_min", "peri_max"),
                map(float, m.groups()),
                strict=True,
            )
        )
        for m in SEA.finditer(text)
    ]
    out: dict = {"sea_orbits": orbits}
    if orbits:
        for key in ("aph_min", "aph_max", "peri_min", "peri_max"):
            vals = [o[key] for o in orbits]
            out[f"sea_{key}_lo"], out[f"sea_{key}_hi"] = min(vals), max(vals)
    for m in CIRCLE.finditer(text):
        keys = ("nu", "start", "rotation_number", "aph_min", "aph_max", "peri_min", "peri_max")
        out[f"circle_{m[1]}"] = dict(zip(keys, map(float, m.groups()[1:]), strict=True))
    for m in POINT.finditer(text):
        keys = ("aph_theta", "aph_omega", "peri_theta", "peri_omega", "half_width")
        out.setdefault("points", {})[f"{m[1]}_{m[2]}"] = dict(
            zip(keys, map(float, m.groups()[2:]), strict=True)
        )
    if not orbits or "points" not in out:
        _study.fail(f"{log}: no portrait_regimes.py output found in it")
    return out


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="Hyperion's circles with q <= 8 and no refinement")
    p.add_argument("--hyperion", type=Path, required=True, help="Hyperion's portrait netCDF")
    p.add_argument("--nereid", type=Path, required=True, help="folder of Nereid's portraits")
    p.add_argument("--regimes", type=Path, required=True, help="portrait_regimes.py's --out")
    a = _study.parse(p, argv)
    _study.need(a.hyperion, "spinmodel portrait --e 0.1 --sigma 0.264 (rule hyperion_portrait)")
    _study.need(a.nereid / "nereid.nc", "spinmodel portrait --body Nereid (rule nereid_portraits)")
    _study.need(a.regimes / "log.txt", "docs/studies/portrait_regimes.py (rule portrait_regimes)")
    with _study.Record(NAME, a) as rec:
        rec.value("regimes", regimes(a.regimes / "log.txt"))
        rec.value("nereid", nereid(a.nereid))
        rec.value("hyperion", hyperion(a.hyperion, a.quick))


if __name__ == "__main__":
    main()
