"""Benchmark of one aphelion-to-aphelion orbit: spinmodel.fast against CasADi CVODES,
scipy DOP853 and REBOUND (BS, orbit + spin), plus map_nodes grid throughput.

Run:  python benchmarks/bench_map.py [--quick] [--no-rebound] [--no-grid]

Model: E-domain spin ODE (see spinmodel/fast.py), e = 0.9684, sigma = 0.2 (2006 HY51).
Accuracy of every method is measured against a tight reference: scipy DOP853 at
rtol = atol = 1e-13 in deviation variables (tolerances act on the deviation from uniform
rotation; same reference as tests/test_fast.py).  Timings are medians over repeats.
"""

from __future__ import annotations

import argparse
import ctypes
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from spinmodel import fast  # noqa: E402

E = 0.9684
SIGMA = 0.2
THETA0 = 0.7
OMEGAS = (20.0, 200.0, 1000.0, 5000.0)


# ----------------------------------------------------------------- reference
def reference(theta, omega, e=E, sigma=SIGMA, rtol=1e-13, atol=1e-13):
    sqe = math.sqrt(1.0 - e * e)

    def rhs(ecc, y):
        c, s = math.cos(ecc), math.sin(ecc)
        q = 1.0 - e * c
        cf, sf = (c - e) / q, sqe * s / q
        th = theta + omega * (ecc - e * s + math.pi) + y[0]
        s2 = math.sin(2 * th) * (cf * cf - sf * sf) - math.cos(2 * th) * (2 * sf * cf)
        return [y[1] * q, -1.5 * sigma * s2 / (q * q)]

    sol = solve_ivp(rhs, (-math.pi, math.pi), [0.0, 0.0], method="DOP853", rtol=rtol,
                    atol=atol)
    return theta + 2 * math.pi * omega + sol.y[0, -1], omega + sol.y[1, -1]


def median_time(fn, repeats, min_time=0.0):
    """Median wall time of fn() over `repeats` calls (at least until min_time spent)."""
    times = []
    t_start = time.perf_counter()
    while len(times) < repeats or time.perf_counter() - t_start < min_time:
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
        if len(times) > 10000:
            break
    return float(np.median(times)), out


# ----------------------------------------------------------------- methods
def make_fast(method="auto"):
    def run(theta, omega):
        th, w, _ = fast.map_nodes([theta], [omega], E, SIGMA, method=method)
        return th[0], w[0]
    return run


def make_casadi():
    try:
        import casadi as ca
    except ImportError:
        return None, "casadi not importable"
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 2)
    ecc = ca.SX.sym("E")
    e, sig = p[0], p[1]
    q = 1 - e * ca.cos(ecc)
    cf = (ca.cos(ecc) - e) / q
    sf = ca.sqrt(1 - e * e) * ca.sin(ecc) / q
    s2 = ca.sin(2 * x[0]) * (cf * cf - sf * sf) - ca.cos(2 * x[0]) * (2 * sf * cf)
    ode = ca.vertcat(x[1] * q, -1.5 * sig * s2 / q**2)
    F = ca.integrator("F", "cvodes", {"x": x, "p": p, "t": ecc, "ode": ode}, -math.pi,
                      math.pi, {"abstol": 1e-10, "reltol": 1e-10,
                                "linear_multistep_method": "adams",
                                "max_num_steps": 10**6})

    def run(theta, omega):
        xf = np.asarray(F(x0=[theta, omega], p=[E, SIGMA])["xf"]).ravel()
        return float(xf[0]), float(xf[1])
    return run, "CVODES Adams, abstol=reltol=1e-10 (built in this script)"


def make_scipy(tol=1e-10):
    sqe = math.sqrt(1.0 - E * E)

    def rhs(ecc, y):
        c, s = math.cos(ecc), math.sin(ecc)
        q = 1.0 - E * c
        cf, sf = (c - E) / q, sqe * s / q
        s2 = math.sin(2 * y[0]) * (cf * cf - sf * sf) - math.cos(2 * y[0]) * (2 * sf * cf)
        return [y[1] * q, -1.5 * SIGMA * s2 / (q * q)]

    def run(theta, omega):
        sol = solve_ivp(rhs, (-math.pi, math.pi), [theta, omega], method="DOP853",
                        rtol=tol, atol=tol)
        return sol.y[0, -1], sol.y[1, -1]
    return run, f"DOP853 rtol=atol={tol:g}, E-domain"


_REBOUND_C = r"""
#include <math.h>
#include "rebound.h"
/* spin of a triaxial body on the orbit of particle 1 about particle 0 (a = 1, n = 1):
   theta'' = -(3/2) sigma (a/r)^3 sin 2(theta - f); ode->ref points at sigma. */
void derivatives(struct reb_ode* const ode, double* const yDot, const double* const y,
                 const double t){
    struct reb_particle* ps = ode->r->particles;
    double x = ps[1].x - ps[0].x, yy = ps[1].y - ps[0].y;
    double r2 = x * x + yy * yy, r = sqrt(r2);
    double c2f = (x * x - yy * yy) / r2, s2f = 2.0 * x * yy / r2;
    double sigma = *((double*)ode->ref);
    double s = sin(2.0 * y[0]) * c2f - cos(2.0 * y[0]) * s2f;
    yDot[0] = y[1];
    yDot[1] = -1.5 * sigma * s / (r2 * r);
}
"""


def make_rebound(tol=1e-10):
    try:
        import rebound
    except ImportError:
        return None, "rebound not installed (pip install rebound) - skipped"
    run_kind = "python callback"
    lib = None
    sigma_c = ctypes.c_double(SIGMA)
    inc = os.path.join(os.path.dirname(os.path.dirname(rebound.__file__)), "src")
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc and os.path.exists(os.path.join(inc, "rebound.h")):
        tmp = tempfile.mkdtemp(prefix="bench_rebound_")
        src = os.path.join(tmp, "rhs.c")
        so = os.path.join(tmp, "rhs.so")
        with open(src, "w") as fh:
            fh.write(_REBOUND_C)
        res = subprocess.run([cc, "-O3", "-shared", "-fPIC", "-I", inc, src, "-o", so, "-lm"],
                             capture_output=True, text=True)
        if res.returncode == 0:
            lib = ctypes.cdll.LoadLibrary(so)
            run_kind = "C right-hand side (gcc -O3)"

    def py_derivs(ode, yDot, y, t):
        ps = ode.contents.r.contents.particles
        x = ps[1].x - ps[0].x
        yy = ps[1].y - ps[0].y
        r2 = x * x + yy * yy
        r = math.sqrt(r2)
        s = math.sin(2 * y[0]) * (x * x - yy * yy) / r2 - math.cos(2 * y[0]) * 2 * x * yy / r2
        yDot[0] = y[1]
        yDot[1] = -1.5 * SIGMA * s / (r2 * r)

    def run(theta, omega):
        sim = rebound.Simulation()
        sim.G = 1.0
        sim.integrator = "BS"
        sim.integrator.eps_rel = tol
        sim.integrator.eps_abs = tol
        sim.add(m=1.0)
        sim.add(m=0.0, a=1.0, e=E, f=math.pi)      # aphelion, pericentre along +x
        sim.exact_finish_time = 1
        ode = sim.create_ode(length=2, needs_nbody=True)
        ode.y[0] = theta
        ode.y[1] = omega
        if lib is not None:
            ode.ref = ctypes.cast(ctypes.pointer(sigma_c), ctypes.c_void_p)
            ode.derivatives = lib.derivatives
        else:
            ode.derivatives = py_derivs
        sim.integrate(2 * math.pi)
        # one period later the body is back at aphelion (Kepler orbit to BS accuracy)
        return ode.y[0], ode.y[1]
    return run, f"BS eps_abs=eps_rel={tol:g}, orbit + spin, {run_kind}"


# ----------------------------------------------------------------- main
def bench_orbits(args):
    repeats = 3 if args.quick else 7
    methods = [("fast (auto)", make_fast("auto"), "spinmodel.fast.map_nodes, tol=1e-10")]
    methods.append(("fast (plain RK)", make_fast("rk"), "spinmodel.fast method='rk'"))
    run, note = make_casadi()
    if run:
        methods.append(("CasADi CVODES", run, note))
    else:
        print("CasADi:", note)
    run, note = make_scipy()
    methods.append(("scipy DOP853", run, note))
    if not args.no_rebound:
        run, note = make_rebound()
        if run:
            methods.append(("REBOUND BS", run, note))
        else:
            print("REBOUND:", note)
    fast.warmup()
    print("\nOne orbit (aphelion -> aphelion), e=0.9684, sigma=0.2, theta0=0.7; "
          f"median of >= {repeats} runs")
    for name, _, note in methods:
        print(f"  {name:16s}: {note}")
    hdr = (f"{'omega0':>7s} {'method':16s} {'time/orbit':>11s} {'orbits/s':>10s} "
           f"{'fast speed-up':>13s} {'|d theta|':>10s} {'|d omega|/w':>11s}")
    print("\n" + hdr)
    print("-" * len(hdr))
    rows = []
    for omega in OMEGAS:
        ref = reference(THETA0, omega)
        t_fast = None
        for name, run, _ in methods:
            slow = name.startswith(("scipy", "REBOUND", "CasADi")) and omega >= 1000
            reps = max(1, repeats // 2) if slow else repeats
            mint = 0.0 if slow else (0.2 if args.quick else 1.0)
            t, out = median_time(lambda r=run: r(THETA0, omega), reps, mint)
            if t_fast is None:
                t_fast = t
            dth = abs(out[0] - ref[0])
            dw = abs(out[1] - ref[1]) / max(1.0, abs(omega))
            ratio = t / t_fast
            rows.append((omega, name, t, dth, dw))
            print(f"{omega:7.0f} {name:16s} {t * 1e3:9.3f} ms {1 / t:10.1f} {ratio:12.1f}x "
                  f"{dth:10.1e} {dw:11.1e}")
    return rows


def bench_grid(args):
    n_w = 101 if args.quick else 401
    n_t = 16 if args.quick else 31
    w = np.linspace(-1000.0, 1600.0, n_w)
    ts = np.linspace(0.0, np.pi, n_t)
    W, TS = np.meshgrid(w, ts, indexing="ij")
    theta_ap = (TS - np.pi * W).ravel()          # theta* re-parameterisation
    omega = W.ravel()
    fast.map_nodes(theta_ap[:4], omega[:4], E, SIGMA)
    fast.map_nodes(theta_ap[:4], omega[:4], E, SIGMA, parallel=True)
    print(f"\nGrid throughput: theta*-block omega -1000..1600 ({n_w}) x theta* 0..pi ({n_t})"
          f" = {omega.size} nodes")
    out = {}
    for label, par in (("1 thread", False), ("parallel (numba threads)", True)):
        t, _ = median_time(lambda p=par: fast.map_nodes(theta_ap, omega, E, SIGMA,
                                                        parallel=p), 1 if not args.quick else 1)
        out[label] = omega.size / t
        print(f"  {label:26s}: {t:7.2f} s, {omega.size / t:8.0f} nodes/s")
    full = 10001 * 151
    per_core = out["1 thread"]
    print(f"  paper grid 10001 x 151 = {full} nodes: {full / per_core / 60:.1f} min on 1 core,"
          f" {full / (2 * per_core) / 60:.1f} min ideal on 2 cores,"
          f" {full / out['parallel (numba threads)'] / 60:.1f} min measured-parallel rate")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, smaller grid")
    ap.add_argument("--no-rebound", action="store_true")
    ap.add_argument("--no-grid", action="store_true")
    args = ap.parse_args(argv)
    import numba
    print(f"numba threads: {numba.get_num_threads()}, cpus: {os.cpu_count()}")
    bench_orbits(args)
    if not args.no_grid:
        bench_grid(args)


if __name__ == "__main__":
    main()
