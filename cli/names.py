"""The command line's words, one meaning each, and the old spellings kept for one release.

The CLI's words (docs/cli.md, "Words of the command line"):

* ``--integrator {cvodes, idas, engine}``: the exact map's backend (``engine`` is the
  compiled exact engine, `spinmodel.exact.EngineBackend`); ``fast`` is its deprecated
  alias. ``resonance scan --integrator {cvodes, engine}`` is the backend of the final
  Newton step and the monodromy matrix (its deprecated spelling: ``--refine casadi|fast``).
* ``walk --method {random-theta, theta-star, symplectic, exact}``: the surrogate kind or the
  map a walk iterates; ``fast`` is the deprecated alias of ``random-theta`` (the paper's
  "fast method").

An old spelling gives the same result bit for bit: it is turned into the new one while the
options are parsed, and one line on standard error names the new spelling. The line is
printed when the command has finished (`flush_deprecations`), so that a command refused
for another reason still answers with its one-line error alone.

The library keeps its own (older) strings for the same choices; `library_backend` and
`scan_refine` translate the CLI's words into them: the engine is ``backend="fast"`` of
`spinmodel.AphelionMap`, `spinmodel.spin3d.AphelionMap3D`, `spinmodel.radiation.YorpTraceMap`,
`spinmodel.grid.GridSpec` and `spinmodel.check.check_file` (whose provenance attributes
record ``integrator_backend = "fast"`` and ``integrator = "fast tol=..."``), and the scan's
``refine="casadi" | "fast"`` (`spinmodel.resonance.scan_fixed_points`; its dataset's
``integrator`` attribute and per-point ``method`` variable).
"""

from __future__ import annotations

import re

import click

from spinmodel.registry import BACKEND_ALIASES, INTEGRATORS, KIND_ALIASES, WALK_METHODS

#: The backends of ``resonance scan --integrator`` (Newton and monodromy).
SCAN_INTEGRATORS = ("cvodes", "engine")
#: ``resonance scan --refine`` (deprecated) -> ``--integrator``.
REFINE_ALIASES = {"casadi": "cvodes", "fast": "engine"}
#: The library's names of the CLI's backends where they differ (`library_backend`).
LIBRARY_BACKENDS = {"engine": "fast"}
#: The library's ``refine=`` of `spinmodel.resonance.scan_fixed_points` per backend.
LIBRARY_REFINE = {"cvodes": "casadi", "engine": "fast"}

#: Deprecation lines of the running command, printed by `flush_deprecations`.
_PENDING: list[str] = []


def deprecation(old: str, new: str) -> None:
    """Note that the command line used the old spelling ``old`` of ``new``."""
    line = (
        f"DeprecationWarning: {old} is deprecated and goes in the next release; use {new} "
        "(the same choice, the same result)"
    )
    if line not in _PENDING:
        _PENDING.append(line)


def flush_deprecations(show: bool = True) -> None:
    """Print the pending deprecation lines on standard error (``show``) and forget them."""
    lines = list(_PENDING)
    _PENDING.clear()
    if show:
        for line in lines:
            click.echo(line, err=True)


class AliasChoice(click.Choice):
    """A `click.Choice` that also takes deprecated spellings of its values.

    ``--help`` and the error for an unknown value list the current ``choices`` only; a
    value of ``aliases`` (old -> new) is turned into the new one with a deprecation line
    (`deprecation`). ``new_option``: the option the new spelling belongs to, when the old
    spelling was another option (``--refine fast`` -> ``--integrator engine``).
    """

    def __init__(self, choices, aliases: dict[str, str], new_option: str | None = None):
        super().__init__(tuple(choices))
        self.aliases = dict(aliases)
        self.new_option = new_option

    def convert(self, value, param, ctx):
        if isinstance(value, str) and value in self.aliases:
            option = param.opts[0] if param is not None and param.opts else ""
            new = self.aliases[value]
            deprecation(f"{option} {value}", f"{self.new_option or option} {new}")
            return new
        return super().convert(value, param, ctx)


def integrator_type(choices=INTEGRATORS) -> AliasChoice:
    """``--integrator``'s type: ``choices``, and ``fast`` for ``engine`` (deprecated)."""
    return AliasChoice(choices, {k: v for k, v in BACKEND_ALIASES.items() if v in choices})


def walk_method_type() -> AliasChoice:
    """``walk --method``'s type: the walk methods, and ``fast`` for ``random-theta``."""
    return AliasChoice(WALK_METHODS, KIND_ALIASES)


def refine_type() -> AliasChoice:
    """``resonance scan --refine``'s type (deprecated; every value becomes --integrator)."""
    return AliasChoice(tuple(REFINE_ALIASES), REFINE_ALIASES, new_option="--integrator")


def library_backend(name: str) -> str:
    """The library's name of the CLI's backend ``name`` (``engine`` -> ``"fast"``)."""
    return LIBRARY_BACKENDS.get(name, name)


def scan_refine(name: str) -> str:
    """The ``refine=`` of `spinmodel.resonance.scan_fixed_points` for the CLI's backend."""
    return LIBRARY_REFINE[name]


def shown_backend(description: str) -> str:
    """A backend's provenance description (``fast tol=1e-10``, ``spin3d fast DOP853 ...``)
    in the CLI's words, for printing (the dataset keeps the library's)."""
    return re.sub(r"\bfast\b", "engine", description)
