"""The Monte-Carlo engine: long spin histories over a surrogate or the exact map.

The implementation is the package `spinmodel.walks`, one module per concept (`spec`,
`chains`, `ensemble`, `stats`, `dataset`, `mapwalk`); this module is its public face and
keeps every name it had (issue 27). `map_walk(m, ...)` walks any `SpinMap` (an
`exact.ExactMap`, a surrogate's `spin_map()`, a map of one's own) with the same
per-chain results and names, in Python-level segments of ``m.iterate``.

Methods, one observer:

* one per surrogate kind (`spinmodel.surrogates.REGISTRY`): ``random-theta`` (the paper's
  "fast method", also accepted as ``fast``): omega_{i+1} = omega_i + d_omega(theta_i, omega_i)
  with theta_i uniform in [0, pi) drawn afresh every orbit; ``theta-star`` (the
  high-fidelity method of the authors' notebook, `spinmodel.surrogates.theta_star`);
  ``symplectic`` (the area-preserving fit, `spinmodel.symplectic`);
* ``exact``: the compiled exact map (`spinmodel.fast`), for checking the others.

Every chain has its own counter-based random stream (SplitMix64 of (seed, chain) seeding a
xoshiro256** generator), so a chain's history does not depend on how chains are split
among workers. Start states are the chain's first two draws: omega_0 uniform in the start
range, theta_0 uniform in [0, pi).

The observer (shared by all methods) keeps per-chain minimum, maximum, a 1-n histogram of
every orbit's spin (the stationary distribution, with the states below and above its range
counted apart, never clipped into its edge bins), decimated history (whose exact quantiles
give the medians), first passage above a threshold, fission (first passage of |omega| above
the body's fission spin) and the authors' "stuck in resonance" detector. A chain stops when
captured, at fission, or when it leaves the surrogate's range (recorded, never clamped).
The detector runs only on deterministic maps: a random-theta chain redraws its angle every
orbit, so a quiet stretch of its spin is slow diffusion, not a resonance (``capture``).
"""

from __future__ import annotations

from .walkkernel import chain_uniforms  # noqa: F401  (its former home)
from .walks.chains import (  # noqa: F401
    CHAIN_FIELDS,
    walk_chunk,
)
from .walks.dataset import (  # noqa: F401
    assemble_dataset,
    spec_from_walk,
)
from .walks.ensemble import (  # noqa: F401
    check_start_range,
    plan_walk,
    run_ensemble,
    surrogate_tables,
)
from .walks.mapwalk import map_walk  # noqa: F401  (a walk of any SpinMap)
from .walks.spec import (  # noqa: F401
    DEFAULT_DELTA_RAD_DAY,
    MAX_CHAINS,
    MAX_ORBITS,
    MAX_RECORDS,
    METHOD_CHOICES,
    METHODS,
    NEVER,
    NOTEBOOK_N_RAD_DAY,
    PARTS_LAYOUT,
    STOP_REASONS,
    CaptureDetector,
    WalkSpec,
    capture_detector,
    start_range,
)
from .walks.stats import (  # noqa: F401
    capture_note,
    ensemble_statistics,
    pooled_median,
    record_median,
)
