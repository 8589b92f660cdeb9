"""Greene's test checked on the standard map: K at which R of F_{n-1}/F_n reaches 1/4.

    python docs/studies/portrait_standard_map.py [--q 13 34 89] [--xtol 1e-5]

For each convergent denominator q (Fibonacci numbers, p = round(q / phi)) the K of the
standard map x' = x + y', y' = y + K sin x at which the positive residue of the symmetric
p/q orbit equals 1/4 (``spinmodel.portrait.greene.critical_standard_map_K``, Brent's method
to XTOL in K). As q grows the sequence falls to the golden circle's K_c = 0.971635 (Greene
1979; MacKay 1983), the check of docs/portrait.md's "Greene's criterion".
"""

from __future__ import annotations

import time

import _study

NAME = "portrait_standard_map"
#: Greene (1979), MacKay (1983): the golden circle's critical K, for the printed difference.
K_C = 0.971635


def run(qs, xtol: float) -> dict:
    """{q: K_q} (as strings of q) for the denominators ``qs``."""
    from spinmodel.portrait.greene import critical_standard_map_K

    out = {}
    for q in qs:
        t = time.perf_counter()
        k = critical_standard_map_K(q, xtol=xtol)
        out[str(q)] = k
        print(
            f"q = {q}: K_q = {k:.7f} (K_q - K_c = {k - K_C:+.2e}) [{time.perf_counter() - t:.0f} s]"
        )
    return out


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__, quick="q = 13 and 34 only")
    p.add_argument("--q", type=_study.positive(), nargs="+", default=[13, 34, 89])
    p.add_argument("--xtol", type=_study.positive(float), default=1e-5)
    a = _study.parse(p, argv)
    qs = ([q for q in a.q if q <= 34] or a.q[:1]) if a.quick else a.q
    with _study.Record(NAME, a) as rec:
        ks = rec.value("K", run(qs, a.xtol))
        k = list(ks.values())
        rec.value("decreasing", all(x > y for x, y in zip(k, k[1:], strict=False)))


if __name__ == "__main__":
    main()
