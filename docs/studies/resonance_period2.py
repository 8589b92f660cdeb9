"""The symmetric period-2 orbits of 962.5-963.5 n (resonance.md, "Period-2 islands").

    python docs/studies/resonance_period2.py [--omega-min 962.5] [--omega-max 963.5]

`spinmodel.portrait.islands.symmetric_orbits(SpinModel(0.9684, 0.2), 962.5, 963.5, 2)`: for
each orbit (in order of its first point's spin) the aphelion spins and angles of its two
points, the half-turns m, tr M^2, the residue and the class. Under a minute.
"""

from __future__ import annotations

import math

import _study

NAME = "resonance_period2"


def run(*, omega_min: float = 962.5, omega_max: float = 963.5) -> dict:
    """{"orbits": [...], "count": n} of the band's symmetric period-2 orbits."""
    from spinmodel import SpinModel
    from spinmodel.portrait.islands import symmetric_orbits

    found = symmetric_orbits(SpinModel(0.9684, 0.2), omega_min, omega_max, 2)
    rows = []
    for orb in sorted(found, key=lambda o: o.points[0][1]):
        st = orb.stability
        rows.append(
            {
                "omega": [float(p[1]) for p in orb.points],
                "theta": [float(p[0]) % math.pi for p in orb.points],
                "half_turns": int(orb.winding),
                "trace": float(st.trace),
                "residue": float(st.residue),
                "kind": st.kind,
            }
        )
        print(rows[-1])
    return {"orbits": rows, "count": len(rows)}


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__)
    p.add_argument("--omega-min", type=float, default=962.5, help="band, n")
    p.add_argument("--omega-max", type=float, default=963.5, help="band, n")
    a = _study.parse(p, argv)
    if not a.omega_min < a.omega_max:
        _study.fail(f"--omega-min {a.omega_min} --omega-max {a.omega_max}: accepted: min < max")
    with _study.Record(NAME, a) as rec:
        for k, v in run(omega_min=a.omega_min, omega_max=a.omega_max).items():
            rec.value(k, v)


if __name__ == "__main__":
    main()
