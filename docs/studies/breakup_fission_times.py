"""Time to fission from exact walks against the Fokker-Planck diffusion, two orbits.

Run: python docs/studies/breakup_fission_times.py [OUT_DIR]   (default /work/runs/breakup)
Each case writes OUT_DIR/fission_<name>.json (skipped when present: resumable) and prints:
the barrier, the Fokker-Planck mean (Hamiltonian form and measured drift), its quantiles,
and the walk mean (bootstrap 95 % CI) and quartiles (order-statistic 95 % CIs).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from spinmodel import breakup
from spinmodel.breakup.fission import diffusion_survival, diffusion_time_from_stats

CASES = {
    # name: (e, sigma, omega_f as a fraction of the barrier, chains, orbit cap)
    "e0.9_s0.4": (0.9, 0.4, 0.4, 128, 400_000),
    "e0.95_s0.2": (0.95, 0.2, 0.5, 128, 400_000),
}


def run_case(name, e, sigma, frac, chains, cap, out: Path) -> dict:
    path = out / f"fission_{name}.json"
    if path.exists():
        return json.loads(path.read_text())
    br = breakup.barrier(e, sigma, n_scan=64, n_retro=24, n_theta=32)
    p = br.profile
    wf = frac * br.omega_upper
    dt = diffusion_time_from_stats(p.omega, p.msq, p.mean, 0.0, wf, br.omega_lower, k_eff=p.k_eff)
    surv = diffusion_survival(p.omega, p.msq, 0.0, wf, br.omega_lower)
    wt = breakup.walk_times(e, sigma, wf, omega0=0.0, n_chains=chains, n_max=cap, seed=1)
    t = wt.times
    res = {
        "e": e,
        "sigma": sigma,
        "omega_upper": br.omega_upper,
        "omega_lower": br.omega_lower,
        "omega_fission": wf,
        "k_eff_min": dt.k_eff_min,
        "fp_mean": dt.mean,
        "fp_std": dt.std,
        "fp_mean_measured_drift": dt.mean_drift,
        "fp_eigen_mean": surv.mean,
        "fp_quartiles": [surv.quantile(p) for p in (0.25, 0.5, 0.75)],
        "walk_times": [float(x) for x in t],
        "walk_censored": wt.censored,
        "walk_cap": cap,
    }
    if not wt.censored:
        res["walk_mean_ci"] = list(wt.mean_ci())
        res["walk_median_ci"] = list(wt.median_ci())
        srt = np.sort(t)
        res["walk_quartiles"] = [float(np.quantile(srt, q)) for q in (0.25, 0.5, 0.75)]
        # distribution-free 95 % intervals of the quartiles from binomial order statistics
        from scipy.stats import binom

        n = srt.size
        cis = []
        for q in (0.25, 0.5, 0.75):
            lo = int(binom.ppf(0.025, n, q)) - 1
            hi = int(binom.ppf(0.975, n, q))
            cis.append([float(srt[max(lo, 0)]), float(srt[min(hi, n - 1)])])
        res["walk_quartile_ci"] = cis
    path.write_text(json.dumps(res, indent=1))
    return res


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "/work/runs/breakup")
    out.mkdir(parents=True, exist_ok=True)
    for name, (e, s, frac, chains, cap) in CASES.items():
        r = run_case(name, e, s, frac, chains, cap, out)
        print(
            f"{name}: barrier {r['omega_upper']:.2f} n (lower {r['omega_lower']:.2f}), "
            f"omega_f {r['omega_fission']:.2f} n, K_eff_min {r['k_eff_min']:.3g}"
        )
        print(
            f"  FP mean {r['fp_mean']:.4g} (eigen {r['fp_eigen_mean']:.4g}, measured drift "
            f"{r['fp_mean_measured_drift']:.4g}), sd {r['fp_std']:.4g}, quartiles "
            + ", ".join(f"{v:.4g}" for v in r["fp_quartiles"])
        )
        if r["walk_censored"]:
            print(f"  walks: {r['walk_censored']} censored at {r['walk_cap']}")
        else:
            m, lo, hi = r["walk_mean_ci"]
            print(
                f"  walks ({len(r['walk_times'])}): mean {m:.4g} [{lo:.4g}, {hi:.4g}], "
                "quartiles "
                + ", ".join(
                    f"{v:.4g} [{a:.4g}, {b:.4g}]"
                    for v, (a, b) in zip(r["walk_quartiles"], r["walk_quartile_ci"], strict=True)
                )
            )


if __name__ == "__main__":
    main()
