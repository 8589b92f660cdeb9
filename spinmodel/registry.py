"""The toolkit's names: kinds, methods and choices, in one module that imports nothing numerical.

Every name a user can choose (a surrogate kind, a walk method, an interpolation, a figure,
a bundled resolution) is listed here once; the modules that implement them import these
tuples, and the command line builds its options from them without importing numpy, numba,
CasADi or xarray (so that ``spinmodel --help`` answers at once).

**Surrogate kinds** are the entry points of the group `SURROGATE_GROUP`
(``"spinmodel.surrogates"``), ``name = "module:Class"``, imported on first use
(`spinmodel.surrogates.kind_class`). spinmodel's own kinds are the table
``[project.entry-points."spinmodel.surrogates"]`` of its pyproject.toml: read from the
installed metadata beside the package (a wheel) or, in a checkout (an editable install,
``PYTHONPATH``), from the pyproject.toml beside it, so that a line added there counts
without reinstalling. Kinds of other installed packages are found by
`importlib.metadata.entry_points` when a name is not one of spinmodel's (that scan of every
installed distribution costs ~0.1 s, which ``--help`` does not pay); `register_kind` adds
one at run time (a notebook, a test).
"""

from __future__ import annotations

from collections.abc import Iterator, MutableMapping
from pathlib import Path

#: The entry-point group of surrogate kinds.
SURROGATE_GROUP = "spinmodel.surrogates"


def _table(text: str, header: str) -> dict[str, str] | None:
    """The ``name = value`` lines of section ``[header]`` of an INI or TOML text (values
    unquoted), or None without that section. Both files hold the entry points in this flat
    form; parsing it by hand keeps tomllib/configparser (and re, 20-50 ms) out of start-up."""
    out, inside = None, False
    for raw in text.splitlines():
        line = raw.strip()
        if line.startswith("["):
            inside = line == f"[{header}]"
            if inside:
                out = {}
        elif inside and line and not line.startswith("#") and "=" in line:
            name, _, value = line.partition("=")
            out[name.strip().strip('"')] = value.split(" #")[0].strip().strip('"')
    return out


def _own_entry_points(group: str) -> dict[str, str]:
    """spinmodel's own entry points of ``group`` (name -> "module:Class")."""
    here = Path(__file__).resolve().parent
    for info in sorted(here.parent.glob("spinmodel-*.dist-info")):
        txt = info / "entry_points.txt"
        if txt.is_file():
            return _table(txt.read_text(), group) or {}
    pyproject = here.parent / "pyproject.toml"
    if pyproject.is_file():
        return _table(pyproject.read_text(), f'project.entry-points."{group}"') or {}
    return {}


class KindRegistry(MutableMapping):
    """Name -> "module:Class" of one entry-point group: spinmodel's own entries, those
    registered at run time and, on a miss, those of other installed packages."""

    def __init__(self, group: str = SURROGATE_GROUP, order: tuple[str, ...] = ()) -> None:
        self.group = group
        # one order however spinmodel is installed: a wheel's entry_points.txt lists the
        # names alphabetically, pyproject.toml (an editable install) as written; ``order``
        # first, then the rest sorted (the order of --help and of every listing)
        own = _own_entry_points(group)
        first = [k for k in order if k in own]
        self._kinds = {k: own[k] for k in (*first, *sorted(set(own) - set(first)))}
        self._scanned = False

    def discover(self) -> KindRegistry:
        """Add the kinds every installed distribution declares in the group (once)."""
        if not self._scanned:
            from importlib.metadata import entry_points

            self._scanned = True
            for ep in entry_points(group=self.group):
                self._kinds.setdefault(ep.name, ep.value)
        return self

    def __getitem__(self, name: str) -> str:
        if name not in self._kinds:
            self.discover()
        return self._kinds[name]

    def __contains__(self, name) -> bool:
        try:
            self[name]
        except KeyError:
            return False
        return True

    def __setitem__(self, name: str, target: str) -> None:
        module, sep, cls = str(target).partition(":")
        if not (module and sep and cls):
            raise ValueError(f"kind {name!r}: target={target!r} is not 'module:Class'")
        self._kinds[name] = target

    def __delitem__(self, name: str) -> None:
        del self._kinds[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._kinds)

    def __len__(self) -> int:
        return len(self._kinds)

    def __repr__(self) -> str:
        return f"KindRegistry({self._kinds!r})"


#: Surrogate kind name -> "module:Class" of its surrogate (imported on first use).
SURROGATE_KINDS = KindRegistry(order=("random-theta", "theta-star", "symplectic"))


def register_kind(name: str, target: str) -> None:
    """Register surrogate kind ``name`` as ``"module:Class"`` for this process (an installed
    package does it by an entry point in `SURROGATE_GROUP` instead)."""
    SURROGATE_KINDS[name] = target


#: Other names of kinds: ``fast`` (the paper's "fast method") is random-theta; on the walk
#: CLI ``--method fast`` is a deprecated alias of ``--method random-theta`` (cli/names.py).
KIND_ALIASES = {"fast": "random-theta"}
#: The kinds that `spinmodel grid` builds on a node grid of the exact map.
GRID_KINDS = ("random-theta", "theta-star")

#: The walk method that iterates the exact map itself (no surrogate).
EXACT = "exact"
#: Walk methods: one per surrogate kind, and the exact map.
WALK_METHODS = (*SURROGATE_KINDS, EXACT)
#: Names `walks.WalkSpec` accepts for ``method`` (aliases first); the walk CLI offers
#: `WALK_METHODS` and takes the aliases as deprecated spellings.
WALK_METHOD_CHOICES = (*KIND_ALIASES, *WALK_METHODS)
#: Capture-detector settings: "auto" runs it on deterministic maps only.
CAPTURE_MODES = ("auto", "on", "off")

#: Interpolation methods of the grid surrogates (name -> code of the compiled kernels).
INTERPOLATIONS = {"linear": 0, "bicubic": 1}
#: Policies for a surrogate queried outside its grid.
OUTSIDE = ("raise", "nan", "clamp")

#: The resolutions of the bundled random-theta stores.
RESOLUTIONS = ("paper", "fine")

#: The entry-point group of exact-map backends (`spinmodel.exact.backends`).
EXACT_BACKEND_GROUP = "spinmodel.exact_backends"
#: Exact-map backend name -> "module:Class" (`spinmodel.exact.make_backend`).
EXACT_BACKENDS = KindRegistry(EXACT_BACKEND_GROUP, order=("engine", "cvodes", "idas"))
#: Other names of backends: ``fast`` is the engine's old name (still `AphelionMap`'s and the
#: provenance strings' ``fast tol=...``; on the CLI ``--integrator fast`` is deprecated).
BACKEND_ALIASES = {"fast": "engine"}


def register_backend(name: str, target: str) -> None:
    """Register exact-map backend ``name`` as ``"module:Class"`` for this process (an
    installed package does it by an entry point in `EXACT_BACKEND_GROUP`)."""
    EXACT_BACKENDS[name] = target


#: The exact-map backends the CLI's ``--integrator`` offers (``engine``: the compiled
#: engine, `spinmodel.AphelionMap`'s ``"fast"``; ``fast`` is accepted, deprecated).
INTEGRATORS = ("cvodes", "idas", "engine")

#: Greene's test's largest period q by default (the portrait's barrier search).
GREENE_QMAX = 34

#: Default sigma values of the break-up atlas.
ATLAS_SIGMA = (0.1, 0.2, 0.3, 0.4, 0.5)

#: The figures `spinmodel.plot.make_figure` draws, with what each shows.
FIGURES = {
    "fig1": "aphelion spin of 400 exact orbits (paper Fig. 1)",
    "fig2": "spin update against aphelion spin for many exact orbits (paper Fig. 2)",
    "fig3": "spin update against aphelion angle at omega = 200 n (paper Fig. 3)",
    "fig4": "surrogate surface d_omega(theta, omega) (paper Fig. 4)",
    "fig5": "a 50,000-orbit section of a Monte-Carlo walk (paper Fig. 5)",
    "fig6": "exact orbits from the paper's resonance endpoint (paper Fig. 6)",
    "stationary": "stationary distribution of the aphelion spin per walk method",
    "capture": "cumulative distribution of the resonance-capture orbit",
    "section": "Poincare section of the exact map around a resonance island",
    "breakup-atlas": "break-up boundary q_max and time to fission over e and sigma (an atlas)",
}
