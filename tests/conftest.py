import numpy as np
import pytest
from scipy.integrate import solve_ivp

HY51_E = 0.9684
HY51_SIGMA = 0.2


def dop853_reference(theta, omega, e, sigma, tol=1e-13):
    """Independent reference: scipy DOP853 on the E-domain ODE, true anomaly via arctan2.

    Written here, not taken from the package, so that it shares no code with it.
    """
    s1 = np.sqrt(1 - e * e)

    def rhs(ecc, y):
        q = 1 - e * np.cos(ecc)
        f = np.arctan2(s1 * np.sin(ecc), np.cos(ecc) - e)
        return [y[1] * q, -1.5 * sigma * np.sin(2 * (y[0] - f)) / q**2]

    with np.errstate(all="raise"):
        sol = solve_ivp(
            rhs, (-np.pi, np.pi), [theta, omega], method="DOP853", rtol=max(tol, 2.3e-14), atol=tol
        )
    assert sol.success
    return sol.y[0, -1], sol.y[1, -1]


@pytest.fixture(scope="session")
def hy51():
    from spinmodel import SpinModel

    return SpinModel(HY51_E, HY51_SIGMA)
