"""C/1963 R1 (Pereyra): exact walks to fission (3 h) from omega = 0, sigma 0.2 and 0.4.

Run: python docs/studies/breakup_pereyra.py [CHAINS] [CAP]   (default 200 chains, 2000 orbits)
Prints the mean (bootstrap 95 % CI) and median (order-statistic 95 % CI) of the orbits to
fission and the same in years (903 yr per orbit), and the Fokker-Planck mean for comparison.
"""

from __future__ import annotations

import sys

from spinmodel import bodies, breakup


def main() -> None:
    chains = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    cap = int(sys.argv[2]) if len(sys.argv) > 2 else 2000
    body = bodies.get("C/1963 R1 (Pereyra)")
    wf = body.fission_omega
    print(
        f"Pereyra: e = {body.e:.8f}, f'_peri/n = {body.pericentre_rate:.4g}, "
        f"omega_f = {wf:.4g} n (x_f = {wf / body.pericentre_rate:.3f})",
        flush=True,
    )
    for sigma in (0.2, 0.4):
        wt = breakup.walk_times(body.e, sigma, wf, n_chains=chains, n_max=cap, seed=3)
        print(f"sigma {sigma}: {wt.censored} of {chains} censored at {cap} orbits", flush=True)
        m, lo, hi = wt.mean_ci()
        md, mlo, mhi = wt.median_ci()
        print(
            f"  walks: mean {m:.4g} orbits [{lo:.4g}, {hi:.4g}] = {body.years(m):.4g} yr "
            f"[{body.years(lo):.4g}, {body.years(hi):.4g}]; median {md:.4g} [{mlo:.4g}, "
            f"{mhi:.4g}] orbits",
            flush=True,
        )


if __name__ == "__main__":
    main()
