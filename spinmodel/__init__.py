"""spinmodel: chaotic spin of triaxial minor bodies on highly eccentric orbits.

After Makarov, Goldin & Veras (ApJ 2020). Internal units: time in 1/n, spin in units of
the mean motion n, angles in radians from the pericentre direction.
"""

from ._jitcache import configure as _configure_jit_cache

_configure_jit_cache()  # before any kernel module is imported (see _jitcache)

from . import accessor as _accessor  # noqa: F401  (registers ds.spin)
from . import bodies, orbit
from .aphelion import AphelionMap, theta_star
from .bodies import Body
from .errors import IntegrationError, ParameterError, SpinModelError, StoreError, UnknownBodyError
from .model import SpinModel
from .provenance import package_version
from .settings import IntegratorSettings
from .spin3d import AphelionMap3D, SpinModel3D
from .surrogate import Surrogate, open_store

__version__ = package_version()

__all__ = [
    "AphelionMap",
    "AphelionMap3D",
    "Body",
    "IntegrationError",
    "IntegratorSettings",
    "ParameterError",
    "SpinModel",
    "SpinModel3D",
    "SpinModelError",
    "StoreError",
    "Surrogate",
    "open_store",
    "UnknownBodyError",
    "bodies",
    "orbit",
    "theta_star",
    "__version__",
]
