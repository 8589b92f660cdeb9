"""Why the CVODES tolerance is absolute: one orbit at e = 0.99, 1000 n against DOP853 (method.md).

    python docs/studies/method_tolerance.py [--theta0 0.3] [--omega0 1000] [--e 0.99]

One aphelion-to-aphelion orbit (sigma = 0.2) with CVODES at reltol = abstol = 1e-12 and at
abstol = 1e-12 with reltol = 1e-15 (the default), against scipy's DOP853 at
rtol = 2.3e-14 (its floor), atol = 1e-14 on the same equation written here with the true
anomaly by atan2 (no code shared with the package): the error in omega' and the wall time
of each. Then the Jacobian of the map (CVODES sensitivities): its largest entry |J| and
det J - 1, whose floor is ~|J|^2 1e-16. A few seconds.
"""

from __future__ import annotations

import time

import _study
import numpy as np

NAME = "method_tolerance"
SIGMA = 0.2


def dop853(theta: float, omega: float, e: float, sigma: float) -> tuple[float, float]:
    """One orbit E = -pi .. pi of the E-domain ODE by scipy's DOP853 (independent code)."""
    from scipy.integrate import solve_ivp

    s1 = np.sqrt(1 - e * e)

    def rhs(ecc, y):
        q = 1 - e * np.cos(ecc)
        f = np.arctan2(s1 * np.sin(ecc), np.cos(ecc) - e)
        return [y[1] * q, -1.5 * sigma * np.sin(2 * (y[0] - f)) / q**2]

    sol = solve_ivp(rhs, (-np.pi, np.pi), [theta, omega], method="DOP853", rtol=2.3e-14, atol=1e-14)
    if not sol.success:
        _study.fail(f"DOP853 failed at theta={theta}, omega={omega}: {sol.message}")
    return float(sol.y[0, -1]), float(sol.y[1, -1])


def run(*, theta0: float = 0.3, omega0: float = 1000.0, e: float = 0.99) -> dict:
    """Errors of omega' at the two CVODES settings, |J| and det J - 1."""
    from spinmodel import AphelionMap, IntegratorSettings, SpinModel

    model = SpinModel(e, SIGMA)
    _, w_ref = dop853(theta0, omega0, e, SIGMA)
    res = {"omega_ref": w_ref}
    for key, rel in (("rel_1e12", 1e-12), ("rel_1e15", 1e-15)):
        amap = AphelionMap(model, "cvodes", settings=IntegratorSettings(abstol=1e-12, reltol=rel))
        amap(theta0, omega0)  # build the integrator before timing
        t0 = time.perf_counter()
        _, w1 = amap(theta0, omega0)
        res[f"{key}_seconds"] = time.perf_counter() - t0
        res[f"{key}_error"] = abs(float(w1) - w_ref)
        print(
            f"CVODES abstol 1e-12, reltol {rel:g}: |omega' - DOP853| = "
            f"{res[f'{key}_error']:.2g} n ({res[f'{key}_seconds']:.3f} s)"
        )
    jac = np.asarray(AphelionMap(model, "cvodes").jacobian(theta0, omega0))
    res["jacobian_max"] = float(np.abs(jac).max())
    res["det_minus_1"] = float(abs(np.linalg.det(jac) - 1.0))
    print(f"|J| max entry {res['jacobian_max']:.3g}, |det J - 1| = {res['det_minus_1']:.2g}")
    return res


def main(argv=None) -> None:
    p = _study.parser(NAME, __doc__)
    p.add_argument("--theta0", type=float, default=0.3, help="aphelion angle, rad")
    p.add_argument("--omega0", type=_study.positive(float), default=1000.0, help="spin, n")
    p.add_argument("--e", type=float, default=0.99, help="eccentricity in (0, 1)")
    a = _study.parse(p, argv)
    if not 0.0 < a.e < 1.0:
        _study.fail(f"--e {a.e}: accepted: an eccentricity in (0, 1)")
    with _study.Record(NAME, a) as rec:
        for k, v in run(theta0=a.theta0, omega0=a.omega0, e=a.e).items():
            rec.value(k, v, "n" if k.endswith("error") or k == "omega_ref" else None)


if __name__ == "__main__":
    main()
