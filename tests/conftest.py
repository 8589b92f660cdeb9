import atexit
import os
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import spinmodel

#: The checkout the tests belong to.
CHECKOUT = Path(__file__).resolve().parents[1]
# Worker processes (spawned) unpickle functions of the test modules by their names
# ``tests.test_x``; pytest imports them without touching sys.path (--import-mode=importlib),
# since putting the checkout on sys.path would shadow the installed spinmodel with its
# sources. A folder holding only a link named ``tests`` makes them importable, and
# nothing else.
_SHIM = Path(tempfile.mkdtemp(prefix="spinmodel-tests-path-"))
(_SHIM / "tests").symlink_to(CHECKOUT / "tests", target_is_directory=True)
sys.path.insert(0, str(_SHIM))
atexit.register(shutil.rmtree, _SHIM, True)

#: Where the spinmodel under test was imported from.
IMPORTED_FROM = Path(spinmodel.__file__).resolve().parent
#: True when that is the checkout's source folder (an editable install, or the checkout
#: first on sys.path), not an installed copy (a venv inside the checkout is installed).
FROM_SOURCES = IMPORTED_FROM == CHECKOUT / "spinmodel"


def pytest_report_header(config):
    kind = "the checkout's sources" if FROM_SOURCES else "an installed package"
    return f"spinmodel {spinmodel.__version__} from {IMPORTED_FROM} ({kind})"


def pytest_sessionstart(session):
    """Under CI the suite must test the installed wheel, not the source tree (a module left
    out of the wheel would otherwise go unseen)."""
    if (os.environ.get("CI") or os.environ.get("SPINMODEL_REQUIRE_INSTALLED")) and FROM_SOURCES:
        pytest.exit(
            f"spinmodel was imported from the checkout ({IMPORTED_FROM}), not from an "
            "installed wheel: install the wheel and run `pytest` (not `python -m pytest`, "
            "which puts the checkout first on sys.path)",
            returncode=3,
        )


def pytest_collection_modifyitems(config, items):
    """The notebooks (docs/notebooks, run by nbmake) are in the slow tier: each starts a
    kernel and runs a tour of the toolkit (10-15 s apiece in the last CI run)."""
    for item in items:
        if item.path.suffix == ".ipynb":
            item.add_marker(pytest.mark.slow)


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
