"""Integrator settings: one frozen dataclass passed straight through to CasADi."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from .errors import ParameterError, check_count, check_real

BACKENDS = ("cvodes", "idas", "fast")


@dataclass(frozen=True)
class IntegratorSettings:
    """How the exact aphelion map is integrated.

    Parameters
    ----------
    method : {"cvodes", "idas"}
        CasADi/SUNDIALS integrator: CVODES on the ODE in eccentric anomaly, or IDAS on the
        time-domain DAE with Kepler's equation as its algebraic part.  (Not the
        compiled engine's ``method=`` of `spinmodel.fast`, which picks its integration
        scheme; docs/notes_api.md lists every meaning of "method".)
    abstol, reltol : float
        SUNDIALS absolute and relative tolerances (states theta in rad, omega in n).
    max_num_steps : int
        Most steps CVODES/IDAS may take per output interval.
    multistep : {"adams", "bdf"}
        Linear multistep family (Adams is faster on this non-stiff-in-E problem).
    options : tuple of (str, object)
        Further CasADi integrator options, passed through unchanged.
    """

    method: str = "cvodes"
    abstol: float = 1e-12
    reltol: float = 1e-15
    max_num_steps: int = 1_000_000
    multistep: str = "adams"
    options: tuple = field(default=())

    def __post_init__(self) -> None:
        if self.method not in ("cvodes", "idas"):
            raise ParameterError(
                f"method={self.method!r} is not a CasADi integrator here; "
                "accepted: 'cvodes', 'idas'"
            )
        if self.multistep not in ("adams", "bdf"):
            raise ParameterError(
                f"multistep={self.multistep!r} is unknown; accepted: 'adams', 'bdf'"
            )
        check_real("abstol", self.abstol, lo=0.0, hi=1e-3, hi_open=False)
        check_real("reltol", self.reltol, lo=0.0, hi=1e-3, hi_open=False)
        check_count("max_num_steps", self.max_num_steps, minimum=1)

    def casadi_options(self) -> dict:
        """The option dictionary for ``casadi.integrator``."""
        opts = {
            "abstol": self.abstol,
            "reltol": self.reltol,
            "max_num_steps": int(self.max_num_steps),
            "linear_multistep_method": self.multistep,
        }
        opts.update(dict(self.options))
        return opts

    def with_(self, **changes) -> IntegratorSettings:
        """A copy with some fields changed."""
        return replace(self, **changes)

    def describe(self) -> str:
        """A one-line description for provenance attributes."""
        return (
            f"{self.method} {self.multistep} abstol={self.abstol:g} reltol={self.reltol:g} "
            f"max_num_steps={self.max_num_steps}"
        )


#: theta is kept unwrapped and reaches 2 pi omega (thousands of rad), so a relative
#: tolerance on it is far looser than it looks, and the pericentre kick amplifies the
#: error by |J| ~ 1e3: the defaults control the error absolutely (reltol ~ rounding).
#: IDAS is less accurate than CVODES at equal tolerances on this problem (shared notes:
#: 4e-7 vs 1e-8 at omega = 20 n); its default is a decade tighter.
DEFAULT_CVODES = IntegratorSettings()
DEFAULT_IDAS = IntegratorSettings(method="idas", abstol=1e-13, reltol=1e-15, multistep="bdf")


def default_settings(method: str) -> IntegratorSettings:
    """Default settings of the named CasADi integrator."""
    if method == "cvodes":
        return DEFAULT_CVODES
    if method == "idas":
        return DEFAULT_IDAS
    raise ParameterError(f"method={method!r} is unknown; accepted: 'cvodes', 'idas'")
