"""The numbers docs/yorp.md quotes in "The torque", "Measured YORP" and "Options" (issue 30):
the radiation constant G1, the 3 h density, 2006 HY51's pericentre rate, barrier and fission
spin, the published detections' rates and implied coefficients, and the white dwarf's
luminosity law against a published cooling track.

    python docs/studies/yorp_constants.py [--out OUT]

Everything comes from the library (`spinmodel.yorp`, `spinmodel.radiation`,
`spinmodel.breakup.yorp_fission.sea`, data/yorp_detections.csv); the cooling track is
docs/studies/yorp_wd_track.csv (the Montreal 0.6 M_sun hydrogen-atmosphere sequence, with
its source in the file). Seconds. --quick is the same run.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import _study

NAME = "yorp_constants"
TRACK = Path(__file__).resolve().parent / "yorp_wd_track.csv"
#: M_bol of the Sun (IAU 2015 B2), for the track's log L = (4.74 - M_bol) / 2.5.
MBOL_SUN = 4.74


def read_track(path: Path = TRACK) -> list[tuple[float, float]]:
    """(age Myr, L / L_sun) of every row of the cooling-track file."""
    lines = [x for x in path.read_text().splitlines() if x and not x.startswith("#")]
    return [(float(r["age_yr"]) / 1e6, 10.0 ** ((MBOL_SUN - float(r["mbol"])) / 2.5))
            for r in csv.DictReader(lines)]  # fmt: skip


def track_age(track, lum: float) -> float:
    """The track's age (Myr) at luminosity ``lum``, log-log interpolation between rows."""
    for (t0, l0), (t1, l1) in zip(track, track[1:], strict=False):
        if (l0 - lum) * (l1 - lum) <= 0:
            f = math.log(lum / l0) / math.log(l1 / l0)
            return math.exp(math.log(t0) + f * math.log(t1 / t0))
    return math.nan


def mestel_against_track(track) -> dict:
    """The law's luminosity over the track's at every row, for 3.26 L_sun and for the
    prefactor BSE's own constants give (300 M Z^0.4 / A^1.18 at M = 0.6, Z = 0.02, A = 16)."""
    from spinmodel import radiation

    bse = 300.0 * 0.6 * 0.02**0.4 / 16.0**1.18
    ratios = [radiation.white_dwarf_luminosity(t) / lt for t, lt in track]
    dex = [math.log10(r) for r in ratios]
    return {
        "ages_myr": [t for t, _ in track],
        "ratio": ratios,
        "ratio_min": min(ratios),
        "ratio_max": max(ratios),
        "rms_dex": math.sqrt(sum(d * d for d in dex) / len(dex)),
        "bse_prefactor_lsun": bse,
        "bse_ratio_min": min(ratios) * bse / radiation.MESTEL_L0,
        "bse_ratio_max": max(ratios) * bse / radiation.MESTEL_L0,
        "track_age_at_1e-3_myr": track_age(track, 1e-3),
    }


def main(argv=None) -> None:
    a = _study.parse(_study.parser(NAME, __doc__), argv)
    from spinmodel import bodies, radiation, yorp
    from spinmodel.breakup import yorp_fission as yf

    with _study.Record(NAME, a) as rec:
        rec.value("g1_si", yorp.G1_SI, "kg m s-2")
        rho = rec.value("density_3h_kg_m3", radiation.density_from_fission_hours(3.0))
        hy = bodies.get("2006 HY51")
        br, _ = yf.sea(hy.e, 0.2)
        rec.value("hy51", {"fperi_n": yorp.pericentre_rate(hy.e),
                           "omega_barrier_n": br.omega_upper,
                           "omega_fission_n": hy.fission_omega,
                           "density_kg_m3": rho})  # fmt: skip
        dets = yorp.detections()
        rec.value("detections", [[d.name, d.rate_rad_per_day2, d.coefficient] for d in dets])
        cs = [d.coefficient for d in dets]
        rec.value("detections_c_min", min(cs))
        rec.value("detections_c_max", max(cs))
        track = read_track()
        m = rec.value("mestel", {"l_1gyr_lsun": radiation.white_dwarf_luminosity(1000.0),
                                 "age_at_1e-3_myr": radiation.white_dwarf_cooling_age(1e-3),
                                 **mestel_against_track(track)})  # fmt: skip
        for k, v in rec.values.items():
            print(k, v)
        print(f"Mestel / track: {m['ratio_min']:.3f}-{m['ratio_max']:.3f}, rms {m['rms_dex']:.3f}"
              f" dex; BSE prefactor {m['bse_prefactor_lsun']:.3f} L_sun")  # fmt: skip


if __name__ == "__main__":
    main()
