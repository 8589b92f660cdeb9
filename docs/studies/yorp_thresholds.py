"""The YORP coefficient of each sign above which a catalogue body spins apart within
10 Myr and within 2 Gyr (issue 30 item 4), against the transit lower bound.

    python docs/studies/yorp_thresholds.py [--body NAME ...] [--results JSON]

Assumed as in docs/yorp.md: the planar model (obliquity 0), sigma = 0.2, R = 609 m and
rho = 1211 kg m^-3 (the density whose spin barrier is 3 h) for every body, the Sun's
luminosity, the default start (spin uniform over the prograde sea below its barrier).
The threshold is where the drift-diffusion median time to fission (sea exit + transit,
`yorp_fission.threshold_coefficient`) equals the time; the transit-only lower bound
(`yorp.threshold_coefficient`) beside it. Spin-down (C < 0) reaches fission only through
retrograde rotation, after passing |omega| < f'_peri where the rotation average fails: its
thresholds are formal.

Writes OUT/yorp_thresholds.json (one row per body, resumable: a finished body whose options
match is kept and skipped on a rerun) and, when the run ends, a copy to --results (the
table docs/yorp.md cites is docs/studies/yorp_thresholds.json; a --quick run never writes
there). ~5 min for the seven asteroids (docs/yorp.md).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import _study

NAME = "yorp_thresholds"
SIGMA, R, RHO = 0.2, 609.0, 1211.0
YEARS = (1e7, 2e9)
QUICK_BODY = "2006 HY51"


def asteroids() -> list[str]:
    """The catalogue's asteroids (the comet and the satellites are not this model)."""
    from spinmodel import bodies

    return [n for n in bodies.names() if bodies.get(n).kind == "asteroid"]


def threshold_row(name: str, n_cells: int, n_steps: int) -> dict:
    """Thresholds of body ``name`` at 10 Myr and 2 Gyr, both signs, and the transit bound."""
    from spinmodel import bodies, yorp
    from spinmodel.breakup import yorp_fission as yf

    t0 = time.time()
    b = bodies.get(name)
    row = {"q_au": b.q, "e": b.e, "a_au": b.a}
    kw = {"n_cells": n_cells, "n_steps": n_steps}
    for yrs in YEARS:
        for sign in (1, -1):
            c = yf.threshold_coefficient(b, SIGMA, yrs, R, RHO, sign=sign, **kw)
            row[f"{'up' if sign > 0 else 'down'}_{yrs:.0e}"] = c
        row[f"transit_bound_{yrs:.0e}"] = yorp.threshold_coefficient(b, SIGMA, R, RHO, yrs)
    br, _ = yf.sea(b.e, SIGMA)
    row["barrier"] = [br.omega_lower, br.omega_upper]
    row["seconds"] = time.time() - t0
    return row


def run(names: list[str], progress: Path, n_cells: int = 400, n_steps: int = 1500) -> dict:
    """Rows of ``names``, kept in (and resumed from) the JSON ``progress`` body by body."""
    opts = {"n_cells": n_cells, "n_steps": n_steps}
    done = json.loads(progress.read_text()) if progress.exists() else {}
    out = {}
    for name in names:
        row = done.get(name)
        if row is not None and row.get("options", opts) == opts:
            print(f"{name}: kept from {progress}", flush=True)
        else:
            row = threshold_row(name, n_cells, n_steps) | {"options": opts}
            done[name] = row
            _study.write_json(progress, done)
        out[name] = row
        shown = {k: (f"{v:.3g}" if isinstance(v, float) else v) for k, v in row.items()}
        print(name, shown, flush=True)
    return out


def against_detections(row: dict, n_cells: int, n_steps: int, typical: float = 5e-3) -> dict:
    """HY51's spin-up thresholds against the measured coefficients (data/yorp_detections.csv):
    how many exceed each, by what factor, and the median time to fission (Myr) at the
    ``typical`` coefficient (same assumptions as the table)."""
    from spinmodel import bodies, yorp
    from spinmodel.breakup import yorp_fission as yf

    b = bodies.get(QUICK_BODY)
    cs = sorted(d.coefficient for d in yorp.detections())
    up10, up2g = row["up_1e+07"], row["up_2e+09"]
    y = yorp.dimensionless(yorp.rate_from_coefficient(typical, R, RHO, b.a, b.e),
                           b.n_rad_per_day, b.e)  # fmt: skip
    med = yf.median_years(b, SIGMA, y, n_cells=n_cells, n_steps=n_steps)
    return {
        "measured_c": cs,
        "above_10myr": sum(c > up10 for c in cs),
        "above_2gyr": sum(c > up2g for c in cs),
        "factor_2gyr_min": cs[0] / up2g,
        "factor_2gyr_max": cs[-1] / up2g,
        "typical_c": typical,
        "median_myr_at_typical": med / 1e6,
    }


def main(argv=None) -> None:
    p = _study.parser(
        NAME,
        __doc__,
        quick=f"{QUICK_BODY} only (unless --body is given), on 100 cells and 400 steps",
    )
    p.add_argument("--body", action="append", default=None, help="catalogue asteroid (repeatable)")
    p.add_argument(
        "--results",
        type=Path,
        default=None,
        help="copy of the table when the run ends (docs/yorp.md: docs/studies/"
        "yorp_thresholds.json; default OUT/yorp_thresholds.json only)",
    )
    p.add_argument(
        "--n-cells",
        type=_study.positive(),
        default=None,
        help="drift-diffusion cells (default 400; --quick 100)",
    )
    p.add_argument(
        "--n-steps",
        type=_study.positive(),
        default=None,
        help="drift-diffusion time steps (default 1500; --quick 400)",
    )
    a = _study.parse(p, argv)
    allowed = asteroids()
    names = a.body or ([QUICK_BODY] if a.quick else allowed)
    for n in names:
        if n not in allowed:
            _study.fail(f"--body {n!r} is not a catalogue asteroid ({', '.join(allowed)})")
    n_cells = a.n_cells or (100 if a.quick else 400)
    n_steps = a.n_steps or (400 if a.quick else 1500)
    with _study.Record(NAME, a) as rec:
        rows = run(names, rec.path(f"{NAME}.json"), n_cells, n_steps)
        for name, row in rows.items():
            rec.value(name.replace(" ", "_"), row)  # keys without spaces (docs' tags)
        for yrs in YEARS:
            extra = [r[f"up_{yrs:.0e}"] / r[f"transit_bound_{yrs:.0e}"] - 1 for r in rows.values()]
            rec.value(f"sea_adds_{yrs:.0e}", [min(extra), max(extra)])
        if QUICK_BODY in rows:
            rec.value("hy51_against_detections", against_detections(rows[QUICK_BODY], n_cells,
                                                                    n_steps))  # fmt: skip
        if a.results is not None:
            target = _study.artefact(a, a.results, f"{NAME}.json")
            if target != rec.path(f"{NAME}.json"):
                target.parent.mkdir(parents=True, exist_ok=True)
                _study.write_json(target, rows)
                print(f"wrote {target}")


if __name__ == "__main__":
    main()
