"""Verdict and time scale for every catalogue body at sigma 0.2 and 0.4 (issue 14).

Run: python docs/studies/breakup_catalogue.py [NAME ...] > catalogue.txt
For each body: the sea's barrier omega_b+ (exact map, K_eff = 0.9716), the fission spin
(3 h), the verdict, q_max at the body's e, and where break-up is possible the
Fokker-Planck mean time to fission from omega = 0 (orbits and years, with 1 sd).
"""

from __future__ import annotations

from spinmodel import bodies, breakup


def main(only: list[str] | None = None) -> None:
    for name in only or bodies.names():
        body = bodies.get(name)
        for sigma in (0.2, 0.4):
            v = breakup.verdict(body, sigma)
            b = v.body
            wb = v.barrier.omega_upper
            p_b = b.spin_units(wb)["period_hours"]
            line = (
                f"{name} | sigma {sigma} | e {b.e:.6g} | f'_peri/n {b.pericentre_rate:.4g} | "
                f"omega_b+ {wb:.5g} n (P_rot {p_b:.4g} h) | "
                f"omega_b- {v.barrier.omega_lower:.5g} n | omega_f {v.omega_fission:.5g} n | "
                f"omega_f/omega_b {v.margin:.3g} | q_max {v.q_max_au:.4g} au | "
                f"{'BREAK-UP POSSIBLE' if v.possible else 'no break-up'}"
            )
            if v.possible:
                dt = breakup.diffusion_time(b.e, sigma, v.omega_fission, barrier=v.barrier)
                line += (
                    f" | FP mean {dt.mean:.3g} orbits = {b.years(dt.mean):.3g} yr, sd "
                    f"{b.years(dt.std):.3g} yr, K_eff_min {dt.k_eff_min:.3g}, "
                    f"measured-drift mean {b.years(dt.mean_drift):.3g} yr"
                )
            print(line, flush=True)


if __name__ == "__main__":
    import sys

    main(sys.argv[1:] or None)
