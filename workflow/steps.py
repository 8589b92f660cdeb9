# ruff: noqa: E501  (the commands read best unbroken)
"""Every study, figure and quoted number of docs/ as one step of the workflow.

Each :class:`Step` is one rule of workflow/Snakefile: a command run from the repository
root with named options, writing under its own folder ``workflow/<mode>/<name>`` (mode
``out``: the full run the docs quote; ``quick``: the reduced run CI makes). Placeholders in
a command: ``{out}`` is the step's folder, ``{NAME}`` the folder of step NAME (which makes
that step an input of this one). ``quick`` is the reduced command (default: the command
with ``--quick``, which every study under docs/studies accepts). ``cost`` states what the
full command costs and whether that was measured (where and how) or estimated.
"""

from __future__ import annotations

import string
from dataclasses import dataclass

PY = "python"
S = f"{PY} docs/studies"
I3 = f"{S}/spin3d_island.py"
D3 = f"{S}/spin3d_diffusion.py"


@dataclass(frozen=True)
class Step:
    name: str
    cmd: str
    cost: str
    quick: str | None = None
    heavy: bool = False

    def command(self, mode: str) -> str:
        """The command of ``mode`` ('out': full, 'quick': reduced) with placeholders left."""
        if mode == "quick":
            return self.quick if self.quick is not None else self.cmd + " --quick"
        return self.cmd

    def needs(self, mode: str = "out") -> list[str]:
        """Names of the steps whose folders this command reads."""
        names = {f for _, f, _, _ in string.Formatter().parse(self.command(mode)) if f}
        return sorted(names - {"out"})


#: The surrogate walks of docs/validation.md section B: file stem, method options.
_SURROGATE_WALKS = (
    ("fast_5n_lin", "--method random-theta"),
    ("fast_20n_lin", "--method random-theta --resolution paper"),
    ("ts_bic", "--method theta-star --interpolation bicubic"),
    ("ts_lin", "--method theta-star --interpolation linear"),
)

#: The surrogate walks in the order docs/validation.md's same-start and surrogate tables
#: list them.
_SURROGATE_FILES = tuple(
    f"{{surrogate_walks}}/{f}.nc" for f in ("fast_5n_lin", "ts_bic", "ts_lin", "fast_20n_lin")
)


def _stationary(name, burn, walks, cost, *, quick_burn="100", chaos=True):
    """A rule of docs/studies/ensemble_stationary.py over ``walks`` with burn-in ``burn``
    (its quick form: ``quick_burn``), the HY51 sea -360.6..1113 n, and the prediction of
    chaos_map_s02's uniform measure unless ``chaos`` is false."""
    head = f"{S}/ensemble_stationary.py"
    if chaos:
        head += " --chaos {chaos_map_s02}/chaos.nc"
    head += " --omega-low -360.6 --omega-high 1113"
    w = " --walks " + " ".join(walks)
    return Step(
        name,
        f"{head} --burn-in {burn}{w} --out {{out}}",
        cost,
        quick=f"{head} --burn-in {quick_burn}{w} --out {{out}} --quick",
    )


def _greene(sigma, qmax, bands):
    return (
        f"{S}/portrait_band_greene.py --sigma {sigma} --qmax {qmax} --bands {bands} --out {{out}}"
    )


STEPS = [
    # --- docs/validation.md section 2, docs/resonance.md
    Step(
        "measure_paper_figures", f"{S}/measure_paper_figures.py --out {{out}}", "~20 s (estimate)"
    ),
    Step(
        "generating_function_existence",
        f"{S}/generating_function_existence.py --out {{out}}",
        "~30 s (estimate)",
    ),
    Step(
        "portrait_omega_criterion",
        f"{S}/portrait_omega_criterion.py --out {{out}}",
        "~5 min (estimate)",
    ),
    # --- docs/forecast.md, docs/method.md (issue 28: their numbers from a rule)
    Step(
        "forecast_table",
        f"{S}/forecast_table.py --out {{out}}",
        "77 s wall, 13 s CPU (measured, this session at load ~3: 8 forecasts of 3600 orbits)",
    ),
    Step(
        "method_tolerance",
        f"{S}/method_tolerance.py --out {{out}}",
        "28 s wall, 5 s CPU (measured, this session: 3 CVODES orbits, DOP853, one Jacobian)",
        quick=f"{S}/method_tolerance.py --out {{out}} --quick",
    ),
    Step(
        "resonance_results",
        f"{S}/resonance_results.py --out {{out}}",
        "20 min 48 s wall (measured, this session under load ~10: find 116 s, period 2"
        " 232 s, verify 520 s, the engine scan 41 s, the CasADi scan 281 s); ~8 min on a"
        " quiet core (estimate from the page's timings); the quick form measured 47 s CPU",
    ),
    Step(
        "resonance_period2",
        f"{S}/resonance_period2.py --out {{out}}",
        "6 s wall, 1.7 s CPU (measured, this session: the symmetric period-2 orbits of"
        " 962.5-963.5 n)",
        quick=f"{S}/resonance_period2.py --out {{out}} --quick",
    ),
    # --- the barrier (docs/portrait.md, docs/validation.md)
    Step(
        "greene_s02_q34",
        _greene(
            0.2,
            34,
            "1113.0 1113.5 1114.0 1114.5 1115.0 1115.5 1116.0 1116.5 1117.0 1117.5 1118.0 1118.5",
        ),
        "10 min 23 s (measured 2026-12-25, load 7-10, snakemake 0:10:22)",
    ),
    Step(
        "greene_s02_q55",
        _greene(0.2, 55, "1116.0 1116.5"),
        "3 min 11 s (measured 2026-12-25, load 7-10; session 6: 2443 s)",
    ),
    Step(
        "greene_s04_q34",
        _greene(0.4, 34, "1188.5 1189.0 1190.0 1190.5"),
        "2 min 04 s (measured 2026-12-25, load 5-7)",
    ),
    Step(
        "portrait_standard_map",
        f"{S}/portrait_standard_map.py --q 13 34 89 --xtol 1e-5 --out {{out}}",
        "28 s wall (measured 2026-12-25, load 1.8)",
    ),
    Step(
        "portrait_barrier_s02",
        f"{S}/portrait_barrier.py --sigma 0.2 --omega-low 1092 --omega-high 1120 --qmax 13 "
        "--out {out}",
        "13 s wall (measured 2026-12-25, load 1.2)",
    ),
    Step(
        "portrait_figure",
        f"{S}/portrait_figure.py --figure docs/studies/portrait_barrier_s02.png --out {{out}}",
        "~1 min (estimate: 41 x 400 exact orbits)",
    ),
    Step(
        "portrait_long_orbit_s02_below",
        f"{S}/portrait_long_orbit.py --sigma 0.2 --omega0 1113.49 --orbits 1e6 --theta0 0.1309"
        " --out {out}",
        "462 s / 451 s wall (measured 2026-12-25, two at once on 2 cores, load ~5)",
    ),
    Step(
        "portrait_long_orbit_s02_above",
        f"{S}/portrait_long_orbit.py --sigma 0.2 --omega0 1117.49 --orbits 1e6 --theta0 0.1309"
        " --out {out}",
        "462 s / 451 s wall (measured 2026-12-25, two at once on 2 cores, load ~5)",
    ),
    Step(
        "portrait_long_orbit_s04_below",
        f"{S}/portrait_long_orbit.py --sigma 0.4 --omega0 1183.24 --orbits 1e6 --theta0 0.1963"
        " --out {out}",
        "671 s / 673 s wall (measured 2026-12-25, two at once beside other jobs, load ~4)",
    ),
    Step(
        "portrait_long_orbit_s04_above",
        f"{S}/portrait_long_orbit.py --sigma 0.4 --omega0 1191.49 --orbits 1e6 --theta0 0.1963"
        " --out {out}",
        "671 s / 673 s wall (measured 2026-12-25, two at once beside other jobs, load ~4)",
    ),
    Step(
        "portrait_long_orbit_s02_sea",
        f"{S}/portrait_long_orbit.py --sigma 0.2 --omega0 1075.25 --orbits 3e5 --theta0 1.0"
        " --out {out}",
        "101 s wall (measured 2026-12-25, load 6.0)",
    ),
    Step(
        "portrait_long_orbit_s04_sea",
        f"{S}/portrait_long_orbit.py --sigma 0.4 --omega0 1150.25 --orbits 3.2e5 --theta0 1.0"
        " --out {out}",
        "54 s wall (measured 2026-12-25, load 4.4)",
    ),
    Step(
        "portrait_ladder_top",
        f"{S}/portrait_ladder.py --sigma 0.2 --omega-min 1100.49 --omega-max 1121.49 --step 1.0"
        " --theta0 0.1309 --orbits 2e4 --out {out}",
        "64 s wall (measured 2026-12-25, load 5.1)",
    ),
    Step(
        "portrait_ladder_low",
        f"{S}/portrait_ladder.py --sigma 0.2 --omega-min -2 --omega-max 2 --step 0.5"
        " --theta0 1.0 --orbits 5e4 --out {out}",
        "~3 min (estimate: 9 x 5e4 exact orbits)",
    ),
    Step(
        "portrait_confinement",
        f"{S}/portrait_confinement.py --sigma 0.2 --omega-from 1055 --omega-to 1090 "
        "--omega-step 2.5 --out {out}",
        "~1 min (estimate: 14 x 3000 exact orbits)",
    ),
    # --- islands (docs/portrait.md, docs/resonance.md)
    Step(
        "portrait_islands_955",
        f"{S}/portrait_islands.py --sigma 0.2 --omega-min 955.3 --omega-max 963.6 --periods 2"
        " --out {out}",
        "71 s wall (measured 2026-12-25, load 6.0)",
    ),
    Step(
        "portrait_islands_900_963",
        f"{S}/portrait_islands.py --sigma 0.2 --omega-min 900 --omega-max 963.5 --periods 2:2"
        " --groups 900 913 923.5 925.5 936.6 937.1 955.2 963.6 --out {out}",
        "87 s wall (measured 2026-12-25, load 3.2; session 6: 570 s)",
    ),
    Step(
        "islands_combined",
        "cat {portrait_islands_900}/log.txt {portrait_islands_900_963}/log.txt"
        " > {out}/islands_combined.txt",
        "< 1 s (estimate: concatenates the 900-1100 n table and the 900-963.5 n period-2"
        " table, the island list of docs/portrait.md's hf512 capture test)",
        quick="cat {portrait_islands_900}/log.txt {portrait_islands_900_963}/log.txt"
        " > {out}/islands_combined.txt",
    ),
    Step(
        "portrait_islands_900",
        f"{S}/portrait_islands.py --sigma 0.2 --omega-min 900 --omega-max 1100 --periods 2"
        " --out {out}",
        "390 s wall (measured 2026-12-25 at load ~2; session 5: 2513 s)",
    ),
    Step(
        "portrait_offline_900",
        f"{S}/portrait_offline.py --sigma 0.2 --omega-min 900 --omega-max 915 --periods 2"
        " --theta-points 33 --cycles 2000 --bisections 10 --out {out}",
        "389 s wall (measured 2026-12-25, load 2.4-3.9; session 6: 246 s)",
    ),
    Step(
        "portrait_offline_915",
        f"{S}/portrait_offline.py --sigma 0.2 --omega-min 915 --omega-max 1000 --periods 2"
        " --out {out}",
        "463 s wall (measured 2026-12-25, load 1.8-3.8; session 6: 715 s)",
    ),
    Step(
        "portrait_offline_900_fine",
        f"{S}/portrait_offline.py --sigma 0.2 --omega-min 900 --omega-max 915 --periods 2:2"
        " --theta-points 65 --omega-step 0.005 --out {out}",
        "420 s wall (measured 2026-12-25, load 2.9; session 6: 550 s; the 900-915 n scan at"
        " twice the resolution)",
    ),
    Step(
        "portrait_islands_955_970",
        f"{S}/portrait_islands.py --sigma 0.2 --omega-min 955 --omega-max 970 --periods 4"
        " --out {out}",
        "61 s wall (measured 2026-12-25, load 0.8; docs/portrait.md's first run of it was"
        " stopped in period 3)",
    ),
    Step(
        "portrait_islands_962",
        f"{S}/portrait_islands.py --sigma 0.2 --omega-min 962.4 --omega-max 963.2 --periods 4"
        " --out {out}",
        "5 s wall (measured 2026-12-25, load 3.1)",
    ),
    Step(
        "hyperion_portrait",
        "spinmodel portrait --e 0.1 --sigma 0.264 --omega-min 0 --omega-max 4 --overwrite -o {out}/hyp.nc",
        "23 s (measured, commit 8005001)",
        quick="spinmodel portrait --e 0.1 --sigma 0.264 --omega-min 0 --omega-max 4"
        " --overwrite -o {out}/hyp.nc",  # the full command: portrait_regimes needs its sea and circles
    ),
    Step(
        "hyperion_body_portrait",
        "spinmodel portrait --body Hyperion --omega-min 0 --omega-max 4 --overwrite"
        " -o {out}/hyp_body.nc",
        "20 s wall (measured, this session under load; docs/portrait.md: 14 s; the catalogue's"
        " Hyperion, e = 0.1230)",
        quick="spinmodel portrait --body Hyperion --omega-min 0 --omega-max 4 --overwrite"
        " -o {out}/hyp_body.nc",
    ),
    Step(
        "hy51_portrait",
        'spinmodel portrait --body "2006 HY51" --sigma 0.2 --overwrite -o {out}/p.nc',
        "6 min 21 s wall, 4 min 11 s CPU (measured, this session at load ~5; docs/portrait.md:"
        " 5 min 36 s wall; island table, chaos map, both circles)",
        quick='spinmodel portrait --body "2006 HY51" --sigma 0.2 --sea-orbits 50'
        " --omega-max 961 --barrier-qmax 8 --barrier-refine 0 --overwrite -o {out}/p.nc",
    ),
    Step(
        "nereid_portraits",
        "spinmodel portrait --body Nereid --omega-min 0 --omega-max 12 --max-period 1"
        " --overwrite -o {out}/nereid.nc && "
        + " && ".join(
            f"spinmodel portrait --body Nereid --sigma {sg} --omega-min 0 --omega-max 12"
            f" --max-period 1 --no-area --barrier-side above --overwrite -o {{out}}/nereid_{sg}.nc"
            for sg in ("0.01", "0.02", "0.05", "0.1", "0.2")
        ),
        "5 min 31 s wall, 3 min 47 s CPU (measured, this session at load ~5; docs/portrait.md:"
        " 52 s, then 22-36 s for each of the 5 sigmas)",
        quick="spinmodel portrait --body Nereid --omega-min 0 --omega-max 12 --max-period 1"
        " --overwrite -o {out}/nereid.nc",
    ),
    Step(
        "portrait_regimes",
        f"{S}/portrait_regimes.py --portrait {{hyperion_portrait}}/hyp.nc"
        " --figure docs/studies/portrait_hyperion.png --out {out}",
        "~5 min (estimate)",
    ),
    Step(
        "portrait_rotators",
        f"{S}/portrait_rotators.py --hyperion {{hyperion_portrait}}/hyp.nc --nereid"
        " {nereid_portraits} --regimes {portrait_regimes} --out {out}",
        "118 s wall (measured 2026-12-25, load 2.0-5.1, a fresh clone's cold compile cache;"
        " 10 s outside the workflow: Hyperion's circle search rerun for its residues)",
    ),
    # --- the chaotic sea and its stationary measure (docs/validation.md A, B)
    Step(
        "chaos_map_s02",
        f"{S}/chaos_map_run.py --e 0.9684 --sigma 0.2 --omega-min -500.3 --omega-max 1299.7"
        " --n-omega 233 --n-theta 12 --orbits 300 --workers 2 --out {out}",
        "~10 min (estimate: 2796 MEGNO cells x 300 orbits)",
    ),
    Step(
        "chaos_bands_s02",
        f"{S}/chaos_bands.py --chaos {{chaos_map_s02}}/chaos.nc --barrier 1113 --barrier-err 7"
        " --out {out}",
        "~10 s (estimate)",
        quick=f"{S}/chaos_bands.py --chaos {{chaos_map_s02}}/chaos.nc --barrier 1113"
        " --barrier-err 7 --out {out} --quick",
    ),
    Step(
        "chaos_figure_s02",
        f"{S}/chaos_figure.py --chaos {{chaos_map_s02}}/chaos.nc"
        " --figure docs/studies/chaos_map_s02.png --barrier 1113 --out {out}",
        "~5 s (estimate)",
    ),
    Step(
        "chaos_map_s04",
        f"{S}/chaos_map_run.py --e 0.9684 --sigma 0.4 --omega-min -500.3 --omega-max 1399.7"
        " --n-omega 80 --n-theta 8 --orbits 200 --workers 2 --out {out}",
        "116 s (measured, docs/validation.md)",
    ),
    Step(
        "chaos_bands_s04",
        f"{S}/chaos_bands.py --chaos {{chaos_map_s04}}/chaos.nc --barrier 1160 --barrier-err 20"
        " --out {out}",
        "~5 s (estimate)",
    ),
    Step(
        "ensemble_exact",
        f"{S}/ensemble_exact.py --chains 64 --orbits 781250 --record-every 10 --workers 2"
        " --seed 0 --out {out}",
        "3559 s wall on 2 workers (measured 2026-12-25 at load 0.3-2: 432 s to 5e4 orbits per"
        " chain, then 3127 s resumed to 781250; 5e7 exact orbits, ~16,000 orbits/s)",
        heavy=True,
    ),
    # the exact ensemble's statistics (docs/validation.md section B, its A2 row): one rule per
    # quoted command; the walks' horizon 7.8e5 orbits, burn-in 1e5, the same 64 starts
    _stationary(
        "ensemble_stationary",
        "100000:780000",
        [
            "{ensemble_exact}/ensemble.nc",
            "{surrogate_walks}/ts_bic.nc",
            "{surrogate_walks}/fast_5n_lin.nc",
        ],
        "13 s wall (measured 2026-12-25 at load ~1.5)",
    ),
    _stationary(
        "ensemble_stationary_start",
        "0:10000",
        ["{ensemble_exact}/ensemble.nc", *_SURROGATE_FILES],
        "12 s wall (measured 2026-12-25 at load ~1.5)",
        quick_burn="0:1000",
    ),
    _stationary(
        "ensemble_stationary_surrogates",
        "100000",
        list(_SURROGATE_FILES),
        "9 s wall (measured 2026-12-25 at load ~1.5)",
    ),
    *(
        _stationary(
            f"ensemble_stationary_{half}",
            window,
            ["{ensemble_exact}/ensemble.nc"],
            "6 s wall each (measured 2026-12-25 at load ~1.5)",
            chaos=False,
        )
        for half, window in (("half1", "100000:440000"), ("half2", "440000:780000"))
    ),
    Step(
        "sticking_power",
        f"{S}/sticking_power.py --walk {{ensemble_exact}}/ensemble.nc --out {{out}}",
        "5 s wall (measured 2026-12-25)",
    ),
    Step(
        "walk_1e8",
        "spinmodel walk --method exact --chains 64 --orbits 1600000 --workers 2"
        " --overwrite -o {out}/walk_1e8.nc",
        "33 min 36 s (measured, docs/validation.md: 1e8 exact orbits on 2 workers)",
        quick="spinmodel walk --method exact --chains 2 --orbits 2000 --workers 1"
        " --overwrite -o {out}/walk_1e8.nc",
        heavy=True,
    ),
    Step(
        "surrogate_walks",
        " && ".join(
            f"spinmodel walk {m} --chains 64 --orbits 781250 --seed 0 --record-every 10"
            f" --overwrite -o {{out}}/{f}.nc"
            for f, m in _SURROGATE_WALKS
        ),
        "38 s wall (measured 2026-12-25 at load 0.3: 4 walks of 64 x 781250 surrogate orbits)",
        quick=" && ".join(
            f"spinmodel walk {m} --chains 2 --orbits 781250 --seed 0 --record-every 10"
            f" --overwrite -o {{out}}/{f}.nc"
            for f, m in _SURROGATE_WALKS
        ),
    ),
    Step(
        "fast_walk_long",
        "spinmodel walk --method random-theta --chains 64 --orbits 20000000 --seed 0"
        " --record-every 1000 --overwrite -o {out}/fast_5n_lin_long.nc",
        "21 s wall (measured 2026-12-25 at load ~3: 1.28e9 random-theta orbits on 2 workers)",
        quick="spinmodel walk --method random-theta --chains 2 --orbits 1100000 --seed 0"
        " --record-every 1000 --overwrite -o {out}/fast_5n_lin_long.nc",
    ),
    # --- surrogates, capture (docs/validation.md sections 3-6, docs/portrait.md)
    _stationary(
        "ensemble_stationary_long",
        "1000000",
        ["{fast_walk_long}/fast_5n_lin_long.nc"],
        "3 s wall (measured 2026-12-25)",
        quick_burn="100000",
    ),
    Step(
        "exact_vs_surrogates",
        f"{S}/exact_vs_surrogates.py --chains 16 --orbits 1e5 --n-stuck 1e4 --out {{out}}",
        "219 s wall (measured 2026-12-25 at load ~4: 16 x 1e5 exact orbits, 213 s, and 6 surrogate runs)",
    ),
    Step(
        "random_theta_stores",
        " && ".join(
            f"spinmodel grid --sigma {sg} --omega-min -1000 --omega-max 2000 --omega-step {st}"
            f" --theta-points {n} --workers 2 --overwrite -o {{out}}/rt_s{sg}_{st}.nc"
            for sg in ("0.2", "0.4")
            for st, n in (("20", 11), ("10", 21), ("5", 41), ("2.5", 81))
        ),
        "104 s wall (measured 2026-12-25 at load ~3: eight stores on 2 workers)",
        quick=" && ".join(
            f"spinmodel grid --sigma {sg} --omega-min -1000 --omega-max 2000 --omega-step 20"
            f" --theta-points 11 --workers 1 --overwrite -o {{out}}/rt_s{sg}_20.nc"
            for sg in ("0.2", "0.4")
        ),
    ),
    *(
        Step(
            f"random_theta_convergence{suffix}",
            f"{S}/random_theta_convergence.py --stores {{random_theta_stores}} --sigma {sg}"
            " --out {out}",
            "140-247 s wall (measured 2026-12-25 at load 2-4, both sigmas: 8 ensembles of 5e8"
            " surrogate orbits)",
        )
        for sg, suffix in (("0.2", ""), ("0.4", "_s04"))
    ),
    Step(
        "symplectic_store",
        "spinmodel grid --kind symplectic --omega-min 450 --workers 1 --overwrite -o {out}/sym_450.nc",
        "129 s (measured, docs/portrait.md)",
        quick="spinmodel grid --kind symplectic --omega-min 450 --workers 1 --overwrite -o {out}/sym_450.nc",
    ),
    Step(
        "symplectic_default",
        "spinmodel grid --kind symplectic --workers 1 --overwrite -o {out}/sym.nc",
        "55-70 s (measured, docs/validation.md section 6; the quick form is the same fit, measured"
        " 398 s wall, 142 s CPU on the loaded 2-core machine)",
        quick="spinmodel grid --kind symplectic --workers 1 --overwrite -o {out}/sym.nc",
    ),
    Step(
        "symplectic_wide",
        "spinmodel grid --kind symplectic --omega-min 178.58 --workers 1 --overwrite"
        " -o {out}/sym_178.58.nc",
        "about 2 min on one core (measured, docs/validation.md's cost table: the whole twist"
        " band, 616k unknowns; the quick form is the same fit, not timed here)",
        quick="spinmodel grid --kind symplectic --omega-min 178.58 --workers 1 --overwrite"
        " -o {out}/sym_178.58.nc",
    ),
    Step(
        "symplectic_accuracy",
        f"{S}/symplectic_accuracy.py --symplectic {{symplectic_store}}/sym_450.nc --out {{out}}",
        "~10 s (estimate)",
    ),
    Step(
        "band_capture",
        f"{S}/band_capture.py --symplectic {{symplectic_store}}/sym_450.nc --chains 8192"
        " --orbits 2e7 --out {out}",
        "~1 day (estimate: 3 maps x 8192 chains up to 2e7 surrogate orbits)",
        heavy=True,
    ),
    Step(
        "sticking_times",
        f"{S}/sticking_times.py --chains 32 --orbits 2e5 --symplectic"
        " {symplectic_store}/sym_450.nc --out {out}",
        "~10 min (estimate: 32 x 2e5 exact orbits)",
    ),
    Step(
        "symplectic_figure",
        f"{S}/symplectic_figure.py --figure docs/studies/symplectic_band.png"
        " --band {band_capture} --stick {sticking_times} --out {out}",
        "~5 s (estimate)",
    ),
    Step(
        "capture_islands",
        f"{S}/capture_islands.py --symplectic {{symplectic_store}}/sym_450.nc --band"
        " {band_capture} --islands {portrait_islands_900}/log.txt --orbits 1e5"
        " --control-orbits 1e5 --above 3 --out {out}",
        "1076 s (measured, docs/portrait.md)",
    ),
    Step(
        "capture_islands_hf512",
        f"{S}/capture_islands.py --band {{band_capture}} --islands"
        " {islands_combined}/islands_combined.txt --walk {theta_star_walk}/hf512.nc --above 0"
        " --out {out}",
        "638 s (measured in session 6, docs/portrait.md)",
    ),
    Step(
        "theta_star_walk",
        "spinmodel walk --method theta-star --chains 512 --orbits 25000000 --seed 1"
        " --workers 2 --overwrite -o {out}/hf512.nc",
        "~2 h (estimate: 1.3e10 surrogate orbits)",
        quick="spinmodel walk --method theta-star --chains 8 --orbits 20000 --seed 1"
        " --workers 1 --overwrite -o {out}/hf512.nc",
        heavy=True,
    ),
    Step(
        "capture_verdict",
        f"{S}/capture_verdict.py --walk {{theta_star_walk}}/hf512.nc --max-chains 12"
        " --orbits 1e5 --out {out}",
        "~30 min (estimate)",
    ),
    Step(
        "theta_star_resolution",
        " && ".join(
            f"spinmodel grid --kind theta-star --omega-min -399.92 --omega-max 1600"
            f" --omega-step {st} --theta-points {n} --workers 2 --overwrite -o {{out}}/ts_{st}x{n}.nc"
            f" && spinmodel walk --method theta-star --surrogate {{out}}/ts_{st}x{n}.nc"
            f" --chains 128 --orbits 25000000 --seed 1 --workers 2 --overwrite -o {{out}}/hf128_{st}x{n}.nc"
            for st, n in (("0.52", 16), ("0.26", 61))
        ),
        "~6 h (estimate: 2 stores, ~3 min each, and 2 x 3.2e9 surrogate orbits)",
        quick="spinmodel grid --kind theta-star --omega-min -399.92 --omega-max 1600.08"
        " --omega-step 5 --theta-points 9 --workers 1 --overwrite -o {out}/ts_5x9.nc"
        " && spinmodel walk --method theta-star --surrogate {out}/ts_5x9.nc --chains 4"
        " --orbits 5000 --seed 1 --workers 1 --overwrite -o {out}/hf128_0.52x16.nc",
        heavy=True,
    ),
    Step(
        "capture_figure",
        f"{S}/capture_figure.py --figure docs/studies/capture_resolution.png"
        " --evs {exact_vs_surrogates} --tsres {theta_star_resolution} --cv {capture_verdict}"
        " --out {out}",
        "~10 s (estimate)",
    ),
    # --- break-up (docs/breakup.md, docs/validation.md section 1)
    Step("breakup_catalogue", f"{S}/breakup_catalogue.py --out {{out}}", "~2 min (estimate)"),
    Step(
        "breakup_pereyra",
        f"{S}/breakup_pereyra.py --chains 200 --cap 2000 --out {{out}}",
        "~2 h (estimate: ~0.09 s per exact orbit there, docs/validation.md)",
        heavy=True,
    ),
    Step(
        "breakup_barrier_check", f"{S}/breakup_barrier_check.py --out {{out}}", "~1 min (estimate)"
    ),
    Step(
        "breakup_fission_times",
        f"{S}/breakup_fission_times.py --out {{out}}",
        "~4 min (measured 2026-12-25, load 5-10: 190 s wall for five cases, the sixth,"
        " e0.9_s0.2_up, run just before in 33 s)",
    ),
    Step(
        "breakup_exact_more_e09_s02",
        f"{S}/breakup_exact_more.py --case e0.9_s0.2_up --chains 1000 --seed 2"
        " --fission {breakup_fission_times} --out {out}",
        "13 s wall, 12 s CPU (measured 2026-12-25)",
    ),
    Step(
        "breakup_exact_more_e09_s04",
        f"{S}/breakup_exact_more.py --case e0.9_s0.4_up --chains 2000 --seed 2"
        " --fission {breakup_fission_times} --out {out}",
        "45 s wall (measured 2026-12-25, load 5-10)",
    ),
    Step(
        "breakup_exact_more_e095_s02",
        f"{S}/breakup_exact_more.py --case e0.95_s0.2_up --chains 400 --seed 2"
        " --fission {breakup_fission_times} --out {out} && "
        f"{S}/breakup_exact_more.py --case e0.95_s0.2_up --chains 200 --seed 3"
        " --fission {breakup_fission_times} --out {out}",
        "6 min 54 s wall (measured 2026-12-25, load 5-10: 600 exact walks up to 2e4 orbits)",
        quick=f"{S}/breakup_exact_more.py --case e0.95_s0.2_up --chains 400 --seed 2"
        " --fission {breakup_fission_times} --out {out} --quick",
    ),
    Step(
        "breakup_surrogate_times_e09_s02",
        f"{S}/breakup_surrogate_times.py --case e0.9_s0.2_up --chains 2000 --seeds 8 --fission"
        " {breakup_fission_times} --more {breakup_exact_more_e09_s02} --out {out}",
        "~2 min (one seed: 16 s wall measured 2026-12-25; 8 theta-star seeds ~10 s each)",
    ),
    Step(
        "breakup_surrogate_times_e09_s04",
        f"{S}/breakup_surrogate_times.py --case e0.9_s0.4_up --chains 2000 --fission"
        " {breakup_fission_times} --more {breakup_exact_more_e09_s04} --out {out}",
        "25 s wall (measured 2026-12-25, load 5-10)",
    ),
    Step(
        "breakup_surrogate_times_e095_s02",
        f"{S}/breakup_surrogate_times.py --case e0.95_s0.2_up --chains 2000 --fission"
        " {breakup_fission_times} --more {breakup_exact_more_e095_s02} --out {out}",
        "14 s wall (measured 2026-12-25)",
    ),
    Step(
        "breakup_phase_memory",
        f"{S}/breakup_phase_memory.py --case e0.95_s0.2_up --starts 400 --orbits 16 --fission"
        " {breakup_fission_times} --stores {breakup_surrogate_times_e095_s02} --out {out}",
        "~2 min (estimate)",
    ),
    Step(
        "breakup_store_resolution",
        f"{S}/breakup_store_resolution.py --out {{out}}",
        "~15 s (stated in the script; not re-measured)",
    ),
    Step(
        "breakup_engine_accuracy",
        f"{S}/breakup_engine_accuracy.py --out {{out}}",
        "~10 min (estimate: heyoka at tol 1e-15 up to 1e6 n)",
    ),
    Step(
        "atlas",
        f"{PY} benchmarks/bench_breakup.py --workers 2 --out {{out}}/atlas.nc",
        "under 30 min on 2 cores (the issue 14 requirement; atlas.bench.json records it)",
        quick=f"{PY} benchmarks/bench_breakup.py --workers 1 --quick --out {{out}}/atlas.nc",
    ),
    Step(
        "breakup_atlas_figure",
        f"{S}/breakup_atlas_figure.py --atlas {{atlas}}/atlas.nc"
        " --figure docs/studies/breakup_atlas.png --out {out}",
        "~10 s (estimate)",
    ),
    Step(
        "breakup_start_A",
        "spinmodel breakup --a 1 --e 0.99 --sigma 0.2 --fission-hours 3 --walks 2000"
        " --max-orbits 20000 --overwrite -o {out}/start_default.nc",
        "4-5 min (measured, docs/breakup.md)",
        quick="spinmodel breakup --a 1 --e 0.99 --sigma 0.2 --fission-hours 3 --walks 8"
        " --max-orbits 100 --overwrite -o {out}/start_default.nc",
    ),
    Step(
        "breakup_start_B",
        "spinmodel breakup --a 1 --e 0.99 --sigma 0.2 --fission-hours 3 --walks 2000"
        " --max-orbits 20000 --seed 1 --overwrite -o {out}/start_default_seed1.nc",
        "4-5 min (measured, docs/breakup.md)",
        quick="spinmodel breakup --a 1 --e 0.99 --sigma 0.2 --fission-hours 3 --walks 8"
        " --max-orbits 100 --seed 1 --overwrite -o {out}/start_default_seed1.nc",
    ),
    Step(
        "breakup_start_zero",
        "spinmodel breakup --a 1 --e 0.99 --sigma 0.2 --fission-hours 3 --omega0 0 --walks 200"
        " --max-orbits 20000 --overwrite -o {out}/start_zero.nc",
        "8 min (measured, docs/breakup.md section 4.3; the quick form, 8 walks to 2000 orbits,"
        " measured 177 s wall on the loaded machine, enough fissions for the pool's tails)",
        quick="spinmodel breakup --a 1 --e 0.99 --sigma 0.2 --fission-hours 3 --omega0 0"
        " --walks 8 --max-orbits 2000 --overwrite -o {out}/start_zero.nc",
    ),
    Step(
        "breakup_start_pool",
        f"{S}/breakup_start_pool.py --walks {{breakup_start_A}}/start_default.nc"
        " {breakup_start_B}/start_default_seed1.nc --out {out}",
        "~5 s (estimate)",
    ),
    # --- 3D spin (docs/spin3d.md)
    Step(
        "spin3d_island",
        f"{I3} run --orbits 10000 --out {{out}} && {I3} summary --markdown --out {{out}}"
        f" && {I3} figure --figure docs/studies/spin3d_island.png --out {{out}}",
        "28 min 30 s wall (measured 2026-12-25, load 2-5: 14 cases up to 1e4 orbits of the 3D map)",
        quick=f"{I3} run --quick --out {{out}} && {I3} summary --markdown --quick --out {{out}}"
        f" && {I3} figure --quick --figure docs/studies/spin3d_island.png --out {{out}}",
        heavy=True,
    ),
    Step(
        "spin3d_diffusion",
        f"{D3} run --starts 64 --out {{out}} && {D3} summary --out {{out}}"
        f" && {D3} figure --figure docs/studies/spin3d_diffusion.png --out {{out}}",
        "1609 s wall (measured 2026-12-25, load 1.4-3: 64 starts x 5 obliquities x 100 orbits"
        " of the 3D map, 400 planar starts)",
        quick=f"{D3} run --quick --out {{out}} && {D3} summary --quick --out {{out}}"
        f" && {D3} figure --quick --figure docs/studies/spin3d_diffusion.png --out {{out}}",
    ),
    # --- YORP (docs/yorp.md, issue 30)
    Step(
        "yorp_methods_check",
        f"{S}/yorp_methods_check.py --results docs/studies/yorp_methods_check.json --out {{out}}",
        "~20 min (stated in docs/yorp.md: 2 cases x 1000 exact walks with the torque on the"
        " compiled engine, 1000 split walks, 8000 kick chains; not re-measured; the quick"
        " form measured 154 s wall, 53 s CPU at load 6, mostly the first case's setup)",
        heavy=True,
    ),
    Step(
        "yorp_surrogate_check",
        f"{S}/yorp_surrogate_check.py --results docs/studies/yorp_surrogate_check.json"
        " --out {out}",
        "~28 min wall at load ~6 (measured in four resumed parts: 16.5 min for the stores,"
        " exact walks (107-339 s per case), surrogate walks and drift-diffusion; 6.2 min for"
        " the two 0.05 n stores (~170 s each) and their walks; 4.3 min for the split walks;"
        " 1 min for the paired walks); the quick form measured ~20 s",
        heavy=True,
    ),
    Step(
        "yorp_thresholds",
        f"{S}/yorp_thresholds.py --results docs/studies/yorp_thresholds.json --out {{out}}",
        "278 s wall (measured 2026-12-25 at load ~10: 7 asteroids x 4 thresholds; the quick"
        " form, 1 body on 100 cells, measured 68 s wall, 33 s CPU)",
    ),
    Step(
        "yorp_boundary_c1e2",
        "spinmodel breakup --yorp 0.01 --overwrite -o {out}/yorp_boundary_c1e-2.nc",
        "530 s wall (measured 2026-12-25 at load ~10, docs/yorp.md: 2 hosts x 4 radii x 4"
        " times; quick, 1 radius: 14 s measured)",
        quick="spinmodel breakup --yorp 0.01 --radius-m 100 --overwrite"
        " -o {out}/yorp_boundary_c1e-2.nc",
    ),
    Step(
        "yorp_boundary_c1e3",
        "spinmodel breakup --yorp 0.001 --overwrite -o {out}/yorp_boundary_c1e-3.nc",
        "362 s wall (measured 2026-12-25 at load ~12, docs/yorp.md: 2 hosts x 4 radii x 4"
        " times; quick, 1 radius: 35 s wall, 15 s CPU measured)",
        quick="spinmodel breakup --yorp 0.001 --radius-m 100 --overwrite"
        " -o {out}/yorp_boundary_c1e-3.nc",
    ),
    Step(
        "yorp_boundary_figure",
        f"{S}/yorp_boundary_figure.py --boundary {{yorp_boundary_c1e2}}/yorp_boundary_c1e-2.nc"
        " {yorp_boundary_c1e3}/yorp_boundary_c1e-3.nc --figure docs/studies/yorp_boundary.png"
        " --out {out}",
        "~5 s (estimate: reads two datasets, draws one figure)",
    ),
    Step(
        "yorp_constants",
        f"{S}/yorp_constants.py --out {{out}}",
        "~10 s (measured: the quick form, the same run, 10 s wall at load ~7)",
    ),
    Step(
        "yorp_boundary_grid",
        f"{S}/yorp_boundary_grid.py --results docs/studies/yorp_boundary_grid_c1e-2.nc"
        " --figure docs/studies/yorp_boundary_grid.png --out {out}",
        "1919 s wall (measured 2026-12-25 at load 7-10: 8 (e, sigma) cells x 32 q_max, 108-446 s"
        " a cell; CPU not measured, ~15 min estimated from the quick form's 54 s CPU for 16"
        " q_max); a rerun keeps the finished cells (OUT/cells) and takes seconds",
    ),
]

BY_NAME = {s.name: s for s in STEPS}


def folder(mode: str, name: str) -> str:
    return f"workflow/{mode}/{name}"


def resolved(step: Step, mode: str) -> str:
    """The shell command of ``step`` in ``mode`` with every placeholder filled."""
    names = {n: folder(mode, n) for n in step.needs(mode)}
    return step.command(mode).format(out=folder(mode, step.name), **names)
