"""A walk ensemble's specification: methods, the capture detector, start ranges and
`WalkSpec` (split from spinmodel.walk, issue 27)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import (
    MAX_SEED,
    ParameterError,
    check_count,
    check_real,
    check_size,
)
from ..interp import METHODS as INTERPOLATIONS
from ..registry import CAPTURE_MODES, EXACT, WALK_METHOD_CHOICES, WALK_METHODS
from ..surrogates import (
    ALIASES,
    REGISTRY,
    kind_class,
)
from ..walkkernel import (
    observer_params,
)

#: Walk methods (one per surrogate kind, and the exact map), the names the CLI accepts
#: and the capture-detector settings: `spinmodel.registry`.
METHODS = WALK_METHODS
METHOD_CHOICES = WALK_METHOD_CHOICES
#: Largest ensemble accepted: stored omega records (8 bytes each) and chains (each with a
#: 6000-bin histogram).
MAX_RECORDS = 5e8
MAX_CHAINS = 1e5
#: Most orbits per chain: the kernels count orbits in int64 (largest 9.2e18).
MAX_ORBITS = 10**18
#: Layout of the checkpoint pieces: keyed by their first chain, each holding its chains as
#: named arrays (`CHAIN_FIELDS`, records, histogram with below/above slots).
PARTS_LAYOUT = 3
#: n_stuck given to the kernels when the detector is off (a count never reached).
NEVER = np.iinfo(np.int64).max
STOP_REASONS = (
    "completed",
    "captured",
    "fission",
    "left surrogate below",
    "left surrogate above",
    "integration failure",
)
#: The authors' tracker step, rad/day, and the mean motion of 2006 HY51 their notebook
#: converts it with, 2 pi / (4.17 yr x 365.25 d) rad/day (reference notes).
DEFAULT_DELTA_RAD_DAY = 1e-4
NOTEBOOK_N_RAD_DAY = 2 * math.pi / (4.17 * 365.25)


@dataclass(frozen=True)
class CaptureDetector:
    """The authors' "stuck in resonance" detector (reference notes).

    A tracker follows omega: when omega leaves tracker +- width the tracker moves towards it
    by ``delta`` and the counter resets; otherwise the counter increments. A chain is
    captured when the counter exceeds ``n_stuck``; the capture orbit is where that quiet
    stretch began.

    Parameters
    ----------
    width : float
        Half-width of the band, units of n (production value 2 n).
    delta : float
        Tracker step, units of n (production value 1e-4 rad/day, i.e. 0.0242 n for 2006 HY51).
    n_stuck : int
        Orbits in the band that count as capture (production value 200,000).
    """

    width: float = 2.0
    delta: float = DEFAULT_DELTA_RAD_DAY / NOTEBOOK_N_RAD_DAY
    n_stuck: int = 200_000

    def __post_init__(self) -> None:
        check_real("capture_width", self.width, lo=0.0)
        check_real("capture_delta", self.delta, lo=0.0)
        check_count("n_stuck", self.n_stuck, minimum=1)


def capture_detector(
    body=None,
    *,
    width: float = 2.0,
    delta_rad_day: float | None = None,
    n_stuck: int = 200_000,
    option: str = "capture_delta",
) -> CaptureDetector:
    """The detector for a body, its tracker step given in rad/day (the authors' unit).

    Parameters
    ----------
    body : Body, optional
        Converts rad/day to units of n with its mean motion. None (an explicit model):
        only the default step is accepted, the authors' 1e-4 rad/day for 2006 HY51
        (`CaptureDetector.delta`, 0.0242 n).
    width : float
        Band half-width, units of n.
    delta_rad_day : float, optional
        Tracker step, rad/day; default `DEFAULT_DELTA_RAD_DAY`.
    n_stuck : int
        Orbits inside the band that count as capture.
    option : str
        The name the caller gave ``delta_rad_day`` (used in error messages).
    """
    if delta_rad_day is None:
        delta = (
            DEFAULT_DELTA_RAD_DAY / body.n_rad_per_day
            if body is not None
            else CaptureDetector.delta
        )
    elif body is None:
        raise ParameterError(
            f"{option}={delta_rad_day!r} is in rad/day and an explicit model has no mean "
            f"motion; accepted: {option} with a body"
        )
    else:
        delta = check_real(option, delta_rad_day, lo=0.0) / body.n_rad_per_day
    return CaptureDetector(width=width, delta=delta, n_stuck=n_stuck)


def start_range(surrogate, omega0_min: float | None = None, omega0_max: float = 970.0):
    """The start-spin range of a walk, units of n: omega0_min None takes the surrogate
    kind's default (20 n, the paper's; the symplectic band's lower edge + 1 n)."""
    if surrogate is None:
        return (20.0 if omega0_min is None else omega0_min), omega0_max
    return surrogate.start_range(omega0_min, omega0_max)


# ----------------------------------------------------------------------------- spec and chunks
@dataclass(frozen=True)
class WalkSpec:
    """An ensemble of walks.

    Parameters
    ----------
    method : {"random-theta", "theta-star", "symplectic", "exact"}
        A surrogate kind (``fast`` is accepted for ``random-theta`` and stored as it) or
        the exact map.
    e, sigma : float
        The model (checked against the surrogate's).
    chains, orbits : int
        Number of chains and the most orbits each runs.
    seed : int
        Seed of the counter-based streams.
    record_every : int
        Decimation of the stored omega history (every k-th aphelion).
    omega0_min, omega0_max : float
        Start spins are uniform in this range, units of n.
    threshold : float
        "first orbit above" threshold, units of n.
    fission_omega : float
        Fission spin, units of n.
    detector : CaptureDetector
    capture : {"auto", "on", "off"}
        Whether the detector may stop chains: "auto" runs it on deterministic maps and not
        on random-theta chains, whose angle is redrawn every orbit (there a quiet stretch
        of spin is slow diffusion, not a resonance; `capture_active`).
    interpolation : {"bicubic", "linear"}
    starts : tuple of (theta, omega)
        Explicit start states, one per chain (rad, n); empty: drawn from the streams.
    body : str
    tol : float
        Tolerance of the exact method.
    hist_min, hist_max, hist_bin : float
        Histogram of every orbit's omega (units of n): the stationary distribution. States
        outside [hist_min, hist_max) are counted apart (``omega_hist_below``/``_above``);
        medians come from the exact quantiles of the recorded spins, not from it.
    yorp : float
        The YORP torque's Y (units of n^2, signed; `spinmodel.radiation.Radiation.y`). The
        exact method runs the compiled engine's ``iterate_chains(..., yorp=Y)``; a surrogate
        kind adds the torque's share of each orbit before and after its step
        (`spinmodel.walks.torque`, the kind's ``torque_kernel``). Either way the rotation
        average is applied at every spin (as `spinmodel.breakup.yorp_fission`'s exact
        walks: the sea crosses slow rotation). 0 (default): no torque, the walk bit for bit.
    """

    method: str
    e: float
    sigma: float
    chains: int
    orbits: int
    seed: int = 0
    record_every: int = 1000
    omega0_min: float = 20.0
    omega0_max: float = 970.0
    threshold: float = 1000.0
    fission_omega: float = math.inf
    detector: CaptureDetector = CaptureDetector()
    interpolation: str = "bicubic"
    body: str = ""
    tol: float = 1e-10
    hist_min: float = -2000.0
    hist_max: float = 4000.0
    hist_bin: float = 1.0
    starts: tuple = ()
    capture: str = "auto"
    yorp: float = 0.0

    def __post_init__(self) -> None:
        if self.method in ALIASES:
            object.__setattr__(self, "method", ALIASES[self.method])
        if self.method != EXACT and self.method not in REGISTRY:  # the live registry
            raise ParameterError(
                f"method={self.method!r} is unknown; accepted: "
                + ", ".join(repr(m) for m in (*REGISTRY, EXACT, *ALIASES))
            )
        if self.capture not in CAPTURE_MODES:
            raise ParameterError(
                f"capture={self.capture!r} is unknown; accepted: "
                + ", ".join(repr(m) for m in CAPTURE_MODES)
            )
        check_count("chains", self.chains, minimum=1)
        check_count("orbits", self.orbits, minimum=1, maximum=MAX_ORBITS)
        check_count("record_every", self.record_every, minimum=1)
        check_count("seed", self.seed, minimum=0, maximum=MAX_SEED)
        check_real("omega0_min", self.omega0_min)
        check_real("omega0_max", self.omega0_max)
        check_real("threshold", self.threshold)
        if not (self.fission_omega == math.inf or math.isfinite(self.fission_omega)):
            check_real("fission_omega", self.fission_omega)
        check_real("tol", self.tol, lo=0.0)
        check_real("yorp", self.yorp)
        if self.yorp != 0.0 and self.method != EXACT:
            from .torque import torque_kernel

            if torque_kernel(kind_class(self.method)) is None:
                raise ParameterError(
                    f"yorp={self.yorp!r} with method={self.method!r}: that kind has no walk "
                    "kernel with the torque (torque_kernel); accepted: "
                    + ", ".join(
                        repr(m)
                        for m in (*REGISTRY, EXACT)
                        if m == EXACT or torque_kernel(kind_class(m)) is not None
                    )
                    + ", or yorp=0"
                )
        check_size("chains", self.chains, MAX_CHAINS, "fewer --chains")
        if self.omega0_max < self.omega0_min:
            raise ParameterError(
                f"omega0_max={self.omega0_max!r} is below omega0_min={self.omega0_min!r}"
            )
        if self.starts and len(self.starts) != self.chains:
            raise ParameterError(
                f"starts has {len(self.starts)} states for "
                f"chains={self.chains}; accepted: one (theta, omega) per chain"
            )
        if self.interpolation not in INTERPOLATIONS:
            raise ParameterError(
                f"interpolation={self.interpolation!r} is unknown; accepted: "
                + ", ".join(repr(m) for m in sorted(INTERPOLATIONS))
            )

    def check_records(self, n_chains: int | None = None) -> None:
        """Refuse more stored records than `MAX_RECORDS` for ``n_chains`` chains (default
        the whole ensemble; a chunk, or a rerun of one chain, holds only its own)."""
        n = self.chains if n_chains is None else n_chains
        check_size(
            "stored records (chains x records per chain)",
            n * self.n_records,
            MAX_RECORDS,
            "fewer --chains or a larger --record-every",
        )

    @property
    def n_records(self) -> int:
        return self.orbits // self.record_every + 1

    @property
    def n_bins(self) -> int:
        return int(math.ceil((self.hist_max - self.hist_min) / self.hist_bin))

    @property
    def redraws_angle(self) -> bool:
        """True when the method draws a fresh aphelion angle every orbit (random-theta)."""
        return self.method != EXACT and kind_class(self.method).redraws_angle

    @property
    def capture_active(self) -> bool:
        """Whether the capture detector may stop chains (see ``capture``)."""
        return self.capture == "on" or (self.capture == "auto" and not self.redraws_angle)

    def params(self):
        """The observer's float and integer parameters (`walkkernel.observer_params`)."""
        d = self.detector
        return observer_params(
            width=d.width,
            delta=d.delta,
            fission=self.fission_omega,
            threshold=self.threshold,
            hist_lo=self.hist_min,
            hist_bin=self.hist_bin,
            n_stuck=d.n_stuck if self.capture_active else NEVER,
            record_every=self.record_every,
        )

    def given_starts(self, chains: np.ndarray) -> np.ndarray:
        """(theta, omega) per chain of ``chains``: explicit starts, NaN where drawn."""
        out = np.full((len(chains), 2), np.nan)
        if self.starts:
            out[:] = np.asarray(self.starts, dtype=float)[chains]
        return out

    def to_dict(self) -> dict:
        out = asdict(self)
        out["starts"] = [list(map(float, x)) for x in self.starts]
        out["fission_omega"] = repr(self.fission_omega)
        if self.yorp == 0.0:  # the part stores of walks without a torque stay as they were
            del out["yorp"]
        return out
