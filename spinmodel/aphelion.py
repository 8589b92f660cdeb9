"""The aphelion map (theta, omega) -> (theta', omega') of the exact equation of motion.

One application integrates one orbit from aphelion (E = -pi, t = -pi) to the next
aphelion (E = +pi, t = +pi). theta is measured from the pericentre direction and kept
unwrapped (theta' - theta is about 2 pi omega); omega is in units of n.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from types import SimpleNamespace

import numpy as np
import xarray as xr

from .errors import ParameterError, check_count, check_real, check_size
from .exact import CasADiBackend, CVODESBackend, backend_name, make_backend
from .exact.backends import FAST_TOL, MAX_CASADI_OMEGA  # noqa: F401  their old home
from .io import write_netcdf_atomic
from .model import SpinModel, integrator
from .orbit import cos_sin_true_anomaly, mean_anomaly, r_over_a, solve_kepler, true_anomaly
from .parts import PartStore, run_chain
from .provenance import provenance, set_history
from .settings import IntegratorSettings
from .spinmap import SpinMap, map_attrs

#: Largest trace accepted (orbits; held in memory, 24 bytes each) and checkpoint segments.
MAX_TRACE_ORBITS = 2e8
MAX_SEGMENTS = 1e6


def check_backend(backend: str) -> str:
    """The registry's name of exact-map backend ``backend``, else raise `ParameterError`
    listing the accepted ones.

    The names are those of `spinmodel.registry.EXACT_BACKENDS` (``"engine"``, the compiled
    engine, as on the CLI; ``"cvodes"``, ``"idas"``; any registered one). ``"fast"``, the
    engine's old name, is a deprecated alias (`registry.BACKEND_ALIASES`) and returns
    ``"engine"``; the provenance strings keep their word (``fast tol=...``, from
    `exact.EngineBackend.describe`), so files written before compare and resume.
    """
    return backend_name(backend, "integrator")


def _check_state(theta, omega):
    theta = np.asarray(theta, dtype=float)
    omega = np.asarray(omega, dtype=float)
    for name, arr in (("theta", theta), ("omega", omega)):
        if not np.all(np.isfinite(arr)):
            bad = float(arr[~np.isfinite(arr)].flat[0])
            raise ParameterError(
                f"{name}={bad!r} is not finite; accepted: finite numbers "
                f"({'rad' if name == 'theta' else 'units of n'})"
            )
    return np.broadcast_arrays(theta, omega)


class AphelionMap:
    """The exact one-orbit map of a spin model, on a chosen backend, called as
    ``amap(theta, omega)`` (`spinmodel.exact.ExactMap` is the same map as a `SpinMap`).

    Parameters
    ----------
    model : SpinModel
        The body's (e, sigma).
    backend : {"cvodes", "idas", "engine"}
        CasADi CVODES on the E-domain ODE, CasADi IDAS on the time DAE, or the compiled
        engine (`spinmodel.fast`), or any backend registered in
        `spinmodel.registry.EXACT_BACKENDS`; ``"fast"`` is the engine's deprecated alias.
        The attribute ``backend`` holds the registry's name (`check_backend`: ``"engine"``
        for ``"fast"``); `describe` keeps the provenance word (``fast tol=...``).
    settings : IntegratorSettings, optional
        CasADi settings (cvodes/idas backends); defaults per method.
    tol : float
        Tolerance of the engine (ignored by the CasADi backends).

    Examples
    --------
    >>> amap = AphelionMap(SpinModel(0.9684, 0.2))
    >>> theta1, omega1 = amap(0.3, 200.0)
    """

    def __init__(
        self,
        model: SpinModel,
        backend: str = "cvodes",
        settings: IntegratorSettings | None = None,
        tol: float = FAST_TOL,
    ) -> None:
        if not isinstance(model, SpinModel):
            raise ParameterError(f"model={model!r} is not a SpinModel")
        self.model = model
        #: The registry's name of the backend (``"engine"``, ``"cvodes"``, ``"idas"``, ...).
        self.backend = check_backend(backend)
        #: The backend object (`spinmodel.exact.backends`); ``backend`` is its name.
        self.impl = make_backend(self.backend, settings=settings, tol=tol)
        self.settings = self.impl.settings
        self.tol = self.impl.tol

    # ------------------------------------------------------------------ helpers
    def check_spin(self, omega, name: str = "omega") -> None:
        """Refuse, on the CasADi backends, a spin beyond `MAX_CASADI_OMEGA`."""
        self.impl.check_spin(omega, name)

    def describe(self) -> str:
        """A one-line description of the integrator for provenance attributes."""
        return self.impl.describe()

    def _casadi(self) -> CasADiBackend:
        """A CasADi backend for what the engine does not compute itself (the parameter
        Jacobian, dense output): this map's own, else CVODES at its default settings."""
        return self.impl if isinstance(self.impl, CasADiBackend) else CVODESBackend()

    # ------------------------------------------------------------------ the map
    def __call__(self, theta, omega):
        """Apply the map once.

        Parameters
        ----------
        theta : array_like
            Aphelion angle(s) from the pericentre direction, rad.
        omega : array_like
            Aphelion spin rate(s), units of n.

        Returns
        -------
        theta1, omega1 : numpy.ndarray
            The state at the next aphelion (theta1 unwrapped), broadcast shape of inputs.
        """
        theta, omega = _check_state(theta, omega)
        return self.impl.map(self.model, theta, omega)

    def jacobian(self, theta, omega) -> np.ndarray:
        """The 2x2 Jacobian d(theta', omega')/d(theta, omega).

        Returns an array of shape ``broadcast(theta, omega).shape + (2, 2)``; rows are
        (theta', omega'), columns (theta, omega). The engine uses its variational
        equations, the CasADi backends their forward sensitivities.
        """
        theta, omega = _check_state(theta, omega)
        return self.impl.jacobian(self.model, theta, omega)

    def parameter_jacobian(self, theta, omega) -> np.ndarray:
        """d(theta', omega')/d(e, sigma), shape ``... + (2, 2)``; columns (e, sigma)."""
        theta, omega = _check_state(theta, omega)
        return self._casadi().sensitivities(self.model, theta, omega, "Jp")

    # ------------------------------------------------------------------ traces
    def iterate(
        self,
        theta0: float,
        omega0: float,
        orbits: int,
        callback: Callable[[int], None] | None = None,
    ):
        """Aphelion states of ``orbits`` successive orbits, start included.

        Returns
        -------
        theta, omega : numpy.ndarray
            Length ``orbits + 1``; index 0 is the start; theta unwrapped (the fast engine
            integrates theta reduced to [0, 2 pi) and adds the removed turns back here).
        """
        orbits = check_count("orbits", orbits, minimum=1)
        theta0 = check_real("theta0", theta0)
        omega0 = check_real("omega0", omega0)
        if not isinstance(self.impl, CasADiBackend):
            red, om, turns = self.impl.trajectory(self.model, theta0, omega0, orbits)
            if callback is not None:
                callback(orbits)
            return red + 2 * math.pi * turns, om
        theta = np.empty(orbits + 1)
        omega = np.empty(orbits + 1)
        theta[0], omega[0] = theta0, omega0
        F = integrator(self.settings)
        for k in range(orbits):
            xf = self.impl.one(F, self.model, theta[k], omega[k])
            theta[k + 1], omega[k + 1] = xf[0, -1], xf[1, -1]
            if callback is not None:
                callback(1)
        return theta, omega

    def iterate_reduced(self, theta0: float, omega0: float, orbits: int):
        """`iterate` with theta reduced to [0, 2 pi) and the removed turns counted.

        Returns
        -------
        theta_reduced, omega, turns : numpy.ndarray
            The unwrapped angle is ``theta_reduced + 2 pi turns`` (turns relative to the
            start's own revolution, which is kept in ``theta_reduced[0] = theta0``).
        """
        if not isinstance(self.impl, CasADiBackend):
            return self.impl.trajectory(
                self.model,
                check_real("theta0", theta0),
                check_real("omega0", omega0),
                check_count("orbits", orbits),
            )
        th, om = self.iterate(theta0, omega0, orbits)
        red = np.concatenate([[th[0]], np.mod(th[1:], 2 * math.pi)])
        return red, om, np.round((th - red) / (2 * math.pi))

    def trace(
        self,
        theta0: float,
        omega0: float,
        orbits: int,
        *,
        body: str | None = None,
        callback: Callable[[int], None] | None = None,
    ) -> xr.Dataset:
        """`iterate` as a self-describing Dataset with dimension ``orbit``."""
        theta, omega = self.iterate(theta0, omega0, orbits, callback=callback)
        return trace_dataset(theta, omega, self, body=body)

    def dense(self, theta0: float, omega0: float, points: int = 2001) -> xr.Dataset:
        """The state inside one orbit on a uniform grid of eccentric anomaly (CVODES).

        Used to draw a pericentre kick. Returns a Dataset over ``E`` with theta, omega,
        time t (1/n, 0 at pericentre), true anomaly f and r/a.
        """
        points = check_count("points", points, minimum=2)
        cv = self.impl if isinstance(self.impl, CVODESBackend) else CVODESBackend()
        settings = cv.settings
        grid = tuple(np.linspace(-math.pi, math.pi, points)[1:].tolist())
        F = integrator(settings, grid)
        xf = cv.one(F, self.model, check_real("theta0", theta0), check_real("omega0", omega0))
        ecc = np.linspace(-math.pi, math.pi, points)
        theta = np.concatenate([[theta0], xf[0]])
        omega = np.concatenate([[omega0], xf[1]])
        e = self.model.e
        ds = xr.Dataset(
            {
                "theta": ("E", theta, {"units": "rad", "long_name": "body angle from pericentre"}),
                "omega": (
                    "E",
                    omega,
                    {"units": "1", "spinmodel_units": "n", "long_name": "spin rate"},
                ),
                "t": (
                    "E",
                    mean_anomaly(ecc, e),
                    {"units": "1", "spinmodel_units": "1/n", "long_name": "time from pericentre"},
                ),
                "f": ("E", true_anomaly(ecc, e), {"units": "rad", "long_name": "true anomaly"}),
                "r": (
                    "E",
                    r_over_a(ecc, e),
                    {
                        "units": "1",
                        "spinmodel_units": "a",
                        "long_name": "orbital distance / semimajor axis",
                    },
                ),
            },
            coords={"E": ("E", ecc, {"units": "rad", "long_name": "eccentric anomaly"})},
            attrs=provenance(
                kind="dense-orbit", e=e, sigma=self.model.sigma, integrator=settings.describe()
            ),
        )
        return ds


def trace_dataset(
    theta, omega, amap: AphelionMap, *, body: str | None = None, first_orbit: int = 0
) -> xr.Dataset:
    """Wrap aphelion states in a Dataset with units, long names and provenance.

    ``amap`` names the map in the attributes: an `AphelionMap` (e, sigma, integrator) or
    any map with a ``model`` and ``describe`` (a `SpinMapTrace`: its `map_attrs`)."""
    theta = np.asarray(theta, dtype=float)
    omega = np.asarray(omega, dtype=float)
    d_omega = np.concatenate([[np.nan], np.diff(omega)])
    orbit = np.arange(first_orbit, first_orbit + theta.size)
    return xr.Dataset(
        {
            "theta": (
                "orbit",
                theta,
                {
                    "units": "rad",
                    "long_name": "aphelion angle of the long axis from pericentre, unwrapped",
                },
            ),
            "omega": (
                "orbit",
                omega,
                {"units": "1", "spinmodel_units": "n", "long_name": "aphelion spin rate"},
            ),
            "d_omega": (
                "orbit",
                d_omega,
                {
                    "units": "1",
                    "spinmodel_units": "n",
                    "long_name": "spin update omega[k] - omega[k-1] over the orbit "
                    "ending at aphelion k",
                    "comment": "NaN at the first orbit of the trace: "
                    "no earlier state to difference with",
                },
            ),
        },
        coords={
            "orbit": ("orbit", orbit, {"units": "1", "long_name": "aphelion passage (0 = start)"})
        },
        attrs=provenance(
            kind="trace",
            body=body,
            e=getattr(amap.model, "e", None),
            sigma=getattr(amap.model, "sigma", None),
            integrator=amap.describe(),
            **getattr(amap, "extra_attrs", {}),
        ),
    )


def theta_star(theta_ap, omega_ap):
    """theta* = theta_ap + pi omega_ap (reduced to [0, pi)), the angle extrapolated to
    pericentre."""
    return np.mod(np.asarray(theta_ap) + math.pi * np.asarray(omega_ap), math.pi)


__all__ = [
    "AphelionMap",
    "SpinMapTrace",
    "run_trace",
    "theta_star",
    "trace_dataset",
    "solve_kepler",
    "cos_sin_true_anomaly",
]


class SpinMapTrace:
    """A `spinmodel.spinmap.SpinMap` shaped for `run_trace` (what it reads of an
    `AphelionMap`: ``model``, ``impl``, ``describe``, ``check_spin``, ``iterate_reduced``,
    and ``turn``, the angle a counted turn removes).

    The capabilities it looks for, by attribute: a map with ``model`` and a ``backend``
    with ``trajectory`` (an `exact.ExactMap`) runs the backend's own reduced loop, the
    same call as `AphelionMap.iterate_reduced` (so the same bits); a ``check_spin`` (the
    map's or its backend's) refuses a start before any work; ``map_attrs``
    (`spinmodel.spinmap.map_attrs`) names the map. Any other SpinMap runs ``m.iterate``
    per checkpoint segment, its angle reduced modulo ``m.angle_period`` (one turn) at the
    segment's end.
    """

    def __init__(self, m) -> None:
        if not isinstance(m, SpinMap):
            raise ParameterError(
                f"amap={m!r} is neither an AphelionMap nor a SpinMap (spinmodel.spinmap); "
                "accepted: an AphelionMap, an exact.ExactMap, a surrogate's spin_map(), a "
                "portrait.periodic.ReversibleMap"
            )
        self.map = m
        attrs = map_attrs(m)
        self.model = SimpleNamespace(**{k: attrs.pop(k) for k in ("e", "sigma") if k in attrs})
        name = attrs.pop("map", type(m).__name__)
        #: the provenance string: the map's integrator, else its name
        self.integrator = attrs.pop("integrator", name)
        #: what else `map_attrs` says of the map (the trace dataset's attributes)
        self.extra_attrs = attrs
        self.impl = getattr(m, "backend", None)
        self._trajectory = getattr(self.impl, "trajectory", None)
        if getattr(m, "model", None) is None:
            self._trajectory = None
        self._check = getattr(m, "check_spin", None) or getattr(self.impl, "check_spin", None)
        self.turn = 2 * math.pi if self._trajectory is not None else float(m.angle_period)

    def describe(self) -> str:
        return self.integrator

    def check_spin(self, omega, name: str = "omega") -> None:
        if self._check is not None:
            self._check(omega, name)

    def iterate_reduced(self, theta0: float, omega0: float, orbits: int):
        """(angle reduced, spin, turns of ``turn`` removed), length ``orbits + 1``."""
        if self._trajectory is not None:
            return self._trajectory(self.map.model, theta0, omega0, orbits)
        X = np.asarray(self.map.iterate(np.array([theta0, omega0]), orbits), dtype=float)
        th, om = X[:, 0], X[:, 1]
        red = np.concatenate([[th[0]], np.mod(th[1:], self.turn)])
        return red, om, np.round((th - red) / self.turn)


def run_trace(
    amap: AphelionMap,
    theta0: float,
    omega0: float,
    orbits: int,
    *,
    output=None,
    checkpoint_every: int | None = None,
    body: str | None = None,
    progress: Callable[[int], None] | None = None,
    on_start: Callable[[int, int], None] | None = None,
    notice: Callable[[str], None] | None = None,
    overwrite: bool = False,
) -> xr.Dataset:
    """A long exact trace in checkpointed segments; resumes an interrupted run.

    Parameters
    ----------
    amap : AphelionMap or SpinMap
        Map and backend (the fast engine for long traces); or any
        `spinmodel.spinmap.SpinMap` (an `exact.ExactMap`: the same trace, bit for bit, as
        the AphelionMap of its model and backend; a surrogate's ``spin_map()``; the
        standard map), run through `SpinMapTrace`.
    theta0, omega0 : float
        Start at aphelion (rad, units of n).
    orbits : int
        Number of orbits.
    output : path, optional
        Final netCDF file. Finished segments are kept in ``OUTPUT.parts/`` (a `PartStore`)
        until the trace is complete, so an interruption loses at most one segment.
    checkpoint_every : int, optional
        Orbits per segment (default 10,000 on the fast engine, 50 on CasADi backends).
    overwrite : bool
        Discard a partial run of other settings in ``OUTPUT.parts/`` instead of refusing it.
    notice : callable, optional
        Receives one-line notices (a damaged checkpoint segment recomputed).

    Returns
    -------
    xarray.Dataset
        As `AphelionMap.trace`.
    """
    if not hasattr(amap, "iterate_reduced"):  # a SpinMap, not an AphelionMap (or alike)
        amap = SpinMapTrace(amap)
    orbits = check_count("orbits", orbits, minimum=1)
    theta0 = check_real("theta0", theta0)
    omega0 = check_real("omega0", omega0)
    amap.check_spin(omega0, "omega0")
    if checkpoint_every is None:
        checkpoint_every = 50 if isinstance(amap.impl, CasADiBackend) else 10_000
    every = check_count("checkpoint_every", checkpoint_every, minimum=1)
    check_size(
        "trace orbits",
        orbits,
        MAX_TRACE_ORBITS,
        "fewer --orbits (a trace is held in memory: 24 bytes per orbit)",
    )
    n_seg = math.ceil(orbits / every)
    check_size("checkpoint segments", n_seg, MAX_SEGMENTS, "a larger --checkpoint-every")
    sizes = [min(every, orbits - k * every) for k in range(n_seg)]
    store = None
    if output is not None:
        spec = {
            "kind": "trace",
            "e": getattr(amap.model, "e", None),
            "sigma": getattr(amap.model, "sigma", None),
            "integrator": amap.describe(),
            "theta0": theta0,
            "omega0": omega0,
            "orbits": orbits,
            "checkpoint_every": every,
            "body": body or "",
            "parts_layout": 1,
        }
        store = PartStore(output, spec, notice=notice)
        store.resume("trace", discard_other=overwrite)

    def valid(k, seg):
        names = ("theta_reduced", "omega", "turns")
        return all(name in seg and seg[name].shape == (sizes[k],) for name in names)

    def piece(k, previous):
        # Segments continue from the last state with theta reduced to [0, 2 pi) (the map is
        # 2 pi-periodic in theta) and keep count of the removed turns, so that precision does
        # not decay over long traces; `theta` in the dataset is reduced + 2 pi turns.
        th, om, turns = theta0, omega0, 0.0
        if previous is not None:
            th, om = float(previous["theta_reduced"][-1]), float(previous["omega"][-1])
            turns = float(previous["turns"][-1])
        t_red, w_seg, t_turns = amap.iterate_reduced(th, om, sizes[k])
        return {"theta_reduced": t_red[1:], "omega": w_seg[1:], "turns": turns + t_turns[1:]}

    segments = run_chain(
        store,
        sizes,
        piece,
        validate=valid,
        progress=progress,
        on_start=on_start,
        finite=("theta_reduced", "omega", "turns"),
    )
    turn = getattr(amap, "turn", 2 * math.pi)  # 2 pi, or a SpinMap's angle period
    theta = np.concatenate(
        [[theta0]]
        + [segments[k]["theta_reduced"] + turn * segments[k]["turns"] for k in range(n_seg)]
    )
    omega = np.concatenate([[omega0]] + [segments[k]["omega"] for k in range(n_seg)])
    ds = trace_dataset(theta, omega, amap, body=body)
    if store is not None:
        set_history(ds.attrs, store.meta())
        write_netcdf_atomic(ds, output)
        store.remove()
    return ds
