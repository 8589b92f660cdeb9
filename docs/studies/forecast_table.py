"""The period after the next perihelion from a period observed now: forecast.md's two tables.

    python docs/studies/forecast_table.py [--samples 3600]

Table 1: 2006 HY51 and 2012 US68 at sigma = 0.2 from a 3.5 d (84 h) period, the quantiles
of the period after the passage in days (median, 25-75 %, 5-95 %) and the largest change
(days and hours), as ``spinmodel forecast --body NAME --sigma 0.2 --period-hours 84``
prints them. Table 2: HY51's largest change at 72, 84 and 96 h for sigma 0.2 and 0.4.
`spinmodel.forecast.next_perihelion` (one exact orbit of the compiled engine per
orientation, ``--samples`` orientations); under a minute.
"""

from __future__ import annotations

import _study

NAME = "forecast_table"
BODIES = (("hy51", "2006 HY51"), ("us68", "2012 US68"))
PERIODS = (72.0, 84.0, 96.0)
SIGMAS = ((0.2, "s02"), (0.4, "s04"))


def run(*, samples: int = 3600) -> dict:
    """Both tables as nested dicts (periods in days, the largest change also in hours)."""
    from spinmodel import bodies
    from spinmodel.forecast import next_perihelion

    res: dict = {}
    for key, name in BODIES:
        a = next_perihelion(bodies.get(name), 0.2, 84.0, samples=samples).attrs
        row = {q: a[f"period_after_q{q}"] / 24.0 for q in ("05", "25", "50", "75", "95")}
        row["largest_change_d"] = a["largest_change_hours"] / 24.0
        row["largest_change_h"] = a["largest_change_hours"]
        res[key] = row
        print(
            f"{name}: median {row['50']:.3f} d, 50 % {row['25']:.3f}-{row['75']:.3f} d, "
            f"90 % {row['05']:.3f}-{row['95']:.3f} d, largest change "
            f"{row['largest_change_d']:.3f} d ({row['largest_change_h']:.2f} h)"
        )
    hy51 = bodies.get("2006 HY51")
    res["largest"] = {}
    for p in PERIODS:
        for sigma, skey in SIGMAS:
            a = next_perihelion(hy51, sigma, p, samples=samples).attrs
            res["largest"][f"p{p:.0f}_{skey}"] = a["largest_change_hours"] / 24.0
            change = res["largest"][f"p{p:.0f}_{skey}"]
            print(f"HY51 {p:.0f} h, sigma {sigma}: largest change {change:.3f} d")
    return res


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="360 orientations")
    p.add_argument(
        "--samples",
        type=_study.positive(),
        default=3600,
        help="orientations of the long axis (the CLI's default 3600)",
    )
    a = _study.parse(p, argv)
    with _study.Record(NAME, a) as rec:
        for k, v in run(samples=360 if a.quick else a.samples).items():
            rec.value(k, v)


if __name__ == "__main__":
    main()
