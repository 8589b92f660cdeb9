"""Every ``spinmodel ...`` command quoted in docs/*.md and README.md runs as written (issue 28).

The commands are extracted from the pages: every line starting with ``spinmodel `` in a
fenced or indented code block, and every inline code span starting with ``spinmodel `` (a
span may break across a line). The README's tour (its "A short tour" block) is run by
tests/reproducibility/test_readme.py and is left out here; its other lines are included.
docs/cli.md and docs/api.md are generated from the code (they quote no command line).

Each command runs once (the same text quoted at several places is one test, named by the
command), in a temporary folder of its own, with the CLI in process. A command whose input
is written by another quoted command runs after it: the writer is run first (once, in its
own folder) and the file linked into the reader's folder. The test asserts exit code 0, no
traceback, and that every output the command names (``-o``, ``--plot``) exists, the netCDF
ones opening with xarray.

The quick form is the command as written with the options of :data:`QUICK` set (replaced
where the command gives them, added where it relies on the default): only size options
(orbits, chains, samples, grid points, workers, bands). :data:`SYNTAX` lists the forms that
are a usage summary (placeholders such as NAME, brackets, alternatives), :data:`NAMES` the
code spans that name a command or an option in prose (not an invocation), each with the
reason; :data:`INPUTS` the inputs the docs take from the workflow's folders, with the
quoted command that makes them here; :data:`READER_INPUTS` an input made for one reader by
another command than the quick form of the quoted writer, with the reason. A new command
in the docs without an entry fails ``test_every_quoted_command_has_a_quick_form``.
"""

from __future__ import annotations

import re
import shlex
import traceback
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: Generated pages: the CLI reference (from --help) and the API table (from docstrings).
GENERATED = ("cli.md", "api.md")
FENCE = re.compile(r"^\s*(```|~~~)")
INLINE = re.compile(r"(?<!`)`(spinmodel [^`]*)`(?!`)")
#: A placeholder of a usage summary: an upper-case word (NAME, S, ts_STEPxN; not HY51),
#: brackets, "|", " / ".
PLACEHOLDER = re.compile(r"[A-Z]{2,}(?!\d)|(?<![\w\-.])[A-Z](?![\w\-.])|[\[\]|]|\s/\s")

#: Usage summaries (placeholders) are not commands; their runnable forms are quoted too.
SYNTAX = "placeholders (NAME, S, STEP, [--option], a|b, / between alternatives)"

#: Code spans naming a command or an option in prose, not an invocation, with the reason.
NAMES = {
    "spinmodel walk --method": "the option's name (architecture.md's tables of spellings)",
    "spinmodel walk --method exact": "names the exact walk in prose; its runs are quoted in full",
    "spinmodel grid --check": "the option's name; `grid --check FILE` runs are quoted in full",
    "spinmodel breakup": "the command's name (CLI of breakup.md, yorp.md); as an invocation it"
    " is the atlas, which needs -o: `spinmodel breakup -o atlas.nc` is quoted",
    "spinmodel portrait": "the command's name (portrait.md, validation.md); its runs are quoted",
    "spinmodel trace": "the command's name (yorp.md); its runs are quoted in full",
    "spinmodel trace --model 3d": "names the 3D trace (spin3d.md); its runs are quoted in full",
    "spinmodel plot": "the command's name (install.md, README); its runs are quoted in full",
    "spinmodel plot FIGURE": "the command's name with a placeholder",
    "spinmodel forecast": "the command's name; its runs are quoted in forecast.md",
    "spinmodel trace --model 3d --yorp": "the option's name (yorp.md)",
    "spinmodel trace --yorp-rate": "the option's name (yorp.md)",
}

#: The quick form: options set, by command group, and why each value is enough.
QUICK = {
    "--help": {},
    "--version": {},
    "bodies": {},
    "trace": {"--orbits": "20"},  # 20 aphelion states (the fast engine's checkpoint size)
    "trace --model 3d": {"--orbits": "3"},  # 3D orbits cost 0.02-0.3 s each
    "walk": {
        "--chains": "4",
        "--orbits": "2000",
        "--workers": "1",
    },  # 2000: --record-every 1000 divides it
    # the band's first 200 n (178.58 + 100 n has fewer than 4 knots of omega' inside: refused)
    "grid --kind symplectic": {"--omega-max": "+200", "--workers": "1"},
    "grid --check": {"--samples": "20"},
    "area": {"--omega-points": "11", "--theta-points": "8"},
    "resonance find": {},  # one Newton solve, ~10 s
    "resonance verify": {"--orbits": "5"},
    "resonance scan": {"--omega-max": "+0.6"},  # the band's first 0.6 n: one resonance pair
    # the island table's first 1 n, a 50-orbit chaos map, Greene's residues to q <= 8 and no
    # noble refinement (measured: HY51's default portrait 45 s CPU with q <= 13, 22 s with these)
    "portrait": {
        "--sea-orbits": "50",
        "--omega-max": "+1",
        "--barrier-qmax": "8",
        "--barrier-refine": "0",
    },
    "breakup atlas": {"--e-count": "2", "--sigma": "0.2", "--workers": "1"},  # 2 of the e rows
    "breakup yorp boundary": {"--radius-m": "100"},  # one radius of the four
    "breakup body": {},  # the verdict: a closed-form look-up
    "breakup walks": {"--walks": "4", "--max-orbits": "100"},
    "breakup yorp walks": {"--max-orbits": "1000"},
    "forecast": {"--samples": "40"},
    "plot": {},  # from a dataset another quoted command wrote
}
#: Defaults a relative QUICK value ("+30": that much above the lower edge) starts from.
LOWER_EDGE = {
    "grid --kind symplectic": ("--omega-min", 438.0),
    "resonance scan": ("--omega-min", 955.0),
    "portrait": ("--omega-min", 960.0),
}

#: Inputs under workflow/ (the workflow's output folders) that the docs read: the quoted
#: command run here first to make the file at that path (its quick form), and why.
INPUTS = {
    "workflow/out/atlas/atlas.nc": (
        "spinmodel breakup -o workflow/out/atlas/atlas.nc",
        "the workflow's atlas rule (benchmarks/bench_breakup.py) writes it; `spinmodel "
        "breakup -o atlas.nc` (breakup.md) makes the same atlas",
    ),
}

#: Inputs of one reader made by another command than the quoted writer's quick form, why.
READER_INPUTS = {
    "spinmodel resonance find --from-walk walk.nc": {
        "walk.nc": (
            "spinmodel walk --method theta-star --omega0-min 966.45 --omega0-max 966.55"
            " --n-stuck 1000 --seed 1 -o walk.nc",
            "the quoted walks writing walk.nc are random-theta walks, which never stop a"
            " chain (quickstart.md's, as written: 8 x 1e6 orbits, 0 captured; resonance.md"
            " says the walk needs captured chains); this theta-star walk starts in the"
            " 966.5 n island and counts 1000 orbits there as a capture",
        )
    },
}


def _code_lines(text: str):
    """(line number, command) of every code-block line starting with ``spinmodel ``."""
    lines = text.splitlines()
    fenced = False
    i = 0
    while i < len(lines):
        line = lines[i]
        if FENCE.match(line):
            fenced = not fenced
        elif fenced or (line.startswith("    ") and not line.lstrip().startswith(("*", "-", "|"))):
            cmd, start = line.strip(), i + 1
            if cmd.startswith("spinmodel "):
                while cmd.endswith("\\") and i + 1 < len(lines):
                    i += 1
                    cmd = cmd[:-1].rstrip() + " " + lines[i].strip()
                yield start, cmd
        i += 1


def _tour(text: str) -> set[str]:
    block = text.split("## A short tour", 1)[1].split("From Python", 1)[0]
    return {_strip(x) for x in block.splitlines() if x.strip().startswith("spinmodel ")}


def _strip(cmd: str) -> str:
    """The command without a trailing shell comment, whitespace normalised."""
    return " ".join(shlex.split(cmd, comments=True)) if "#" in cmd else " ".join(cmd.split())


def quoted() -> dict[str, list[str]]:
    """{command: [page:line, ...]} of every quoted ``spinmodel`` command line."""
    found: dict[str, list[str]] = {}
    readme = (ROOT / "README.md").read_text()
    tour = _tour(readme)
    pages = [p for p in sorted((ROOT / "docs").glob("*.md")) if p.name not in GENERATED]
    for page in [*pages, ROOT / "README.md"]:
        text = page.read_text()
        where = page.relative_to(ROOT).as_posix()
        hits = [(n, c) for n, c in _code_lines(text)]
        for m in INLINE.finditer(text):
            hits.append((text.count("\n", 0, m.start()) + 1, m[1]))
        for n, c in hits:
            cmd = _strip(c)
            if page.name == "README.md" and cmd in tour:
                continue  # run by test_readme.py's tour
            found.setdefault(cmd, []).append(f"{where}:{n}")
    return found


def _opt(args: list[str], name: str) -> str | None:
    return args[args.index(name) + 1] if name in args[:-1] else None


def group(args: list[str]) -> str:
    """The :data:`QUICK` entry of a command's arguments (without ``spinmodel``)."""
    head = args[0]
    if head in ("--help", "--version", "bodies", "area", "forecast", "plot", "walk", "portrait"):
        return head
    if head == "trace":
        return "trace --model 3d" if _opt(args, "--model") == "3d" else "trace"
    if head == "grid":
        return "grid --check" if "--check" in args else f"grid --kind {_opt(args, '--kind')}"
    if head == "resonance":
        return f"resonance {args[1]}"
    if head == "breakup":
        orbit = any(o in args for o in ("--body", "--a", "--q", "--period-years"))
        if "--yorp" in args or "--yorp-rate" in args:
            return "breakup yorp walks" if orbit else "breakup yorp boundary"
        if not orbit:
            return "breakup atlas"
        return "breakup walks" if "--walks" in args else "breakup body"
    return head


def quick_form(args: list[str]) -> list[str]:
    """The command with the :data:`QUICK` options of its group set."""
    key = group(args)
    out = list(args)
    for opt, value in QUICK[key].items():
        if value.startswith("+"):
            low_opt, default = LOWER_EDGE[key]
            low = _opt(out, low_opt)
            value = repr(float(low if low is not None else default) + float(value[1:]))
        if opt in out[:-1]:
            out[out.index(opt) + 1] = value
        else:
            out += [opt, value]
    return out


def outputs(args: list[str]) -> list[str]:
    """The files a command names as its outputs."""
    return [args[i + 1] for i, a in enumerate(args[:-1]) if a in ("-o", "--output", "--plot")]


def inputs(args: list[str]) -> list[str]:
    """Files a command reads (positional .nc arguments, --surrogate, --check, --from-walk)."""
    files = [a for a in args[1:] if a.endswith(".nc") and not a.startswith("-")]
    named = [_opt(args, o) for o in ("--surrogate", "--check", "--from-walk")]
    return sorted({f for f in files + named if f and f not in outputs(args)})


def runnable() -> dict[str, list[str]]:
    """The quoted commands this test runs: not usage summaries, not names in prose."""
    return {c: w for c, w in quoted().items() if c not in NAMES and not PLACEHOLDER.search(c[10:])}


COMMANDS = runnable()


def test_every_quoted_command_has_a_quick_form():
    """Every command the docs quote is run here, or listed as a name with its reason."""
    found = quoted()
    assert len(COMMANDS) >= 40, sorted(COMMANDS)
    for cmd in COMMANDS:
        args = shlex.split(cmd)[1:]
        assert group(args) in QUICK, f"no quick form for {cmd!r} ({found[cmd]})"
        for f in inputs(args):
            assert (
                f in INPUTS
                or f in READER_INPUTS.get(cmd, {})
                or any(f in outputs(shlex.split(c)[1:]) for c in COMMANDS)
            ), f"{cmd!r} reads {f}, which no quoted command writes ({found[cmd]})"
    stale = sorted(set(NAMES) - set(found))
    assert not stale, f"NAMES entries no page quotes any more: {stale}"
    skipped = [c for c in found if c not in COMMANDS and c not in NAMES]
    assert all(PLACEHOLDER.search(c[10:]) for c in skipped)


def test_the_quick_forms_change_only_size_options():
    sizes = {o for q in QUICK.values() for o in q}
    for cmd in COMMANDS:
        args = shlex.split(cmd)[1:]
        new = quick_form(args)
        changed = {new[i] for i in range(len(new)) if i >= len(args) or new[i] != args[i]}
        changed = {c for c in changed if c.startswith("--")} | {
            new[i - 1] for i in range(1, len(args)) if new[i] != args[i]
        }
        assert changed <= sizes, (cmd, changed - sizes)


class _Folders:
    """One folder per command under ``base`` (a reader runs a page's command where its
    inputs are, not every page's in one folder: two pages may name the same output); a
    command's inputs are linked in from the folder where their writer ran, once."""

    def __init__(self, base: Path):
        self.base = base
        self.done: dict[str, tuple[Path, object]] = {}

    def writer_of(self, f: str, reader: str = "") -> str:
        if f in READER_INPUTS.get(reader, {}):
            return READER_INPUTS[reader][f][0]
        if f in INPUTS:
            return INPUTS[f][0]
        return next(c for c in COMMANDS if f in outputs(shlex.split(c)[1:]))

    def run(self, cmd: str):
        """(folder, result) of ``cmd``'s quick form, run once in a folder of its own."""
        if cmd in self.done:
            return self.done[cmd]
        import os

        from click.testing import CliRunner
        from spinmodel.cli.main import cli

        args = shlex.split(cmd)[1:]
        here = self.base / f"c{len(list(self.base.iterdir())):03d}"
        here.mkdir()
        for f in inputs(args):
            writer = self.writer_of(f, cmd)
            where, res = self.run(writer)
            assert res.exit_code == 0, f"{writer!r} (writes {f}) failed:\n{res.output[-1500:]}"
            (here / f).parent.mkdir(parents=True, exist_ok=True)
            (here / f).symlink_to(where / f)
        for f in outputs(args):
            (here / f).parent.mkdir(parents=True, exist_ok=True)
        old = Path.cwd()
        os.chdir(here)
        try:
            res = CliRunner().invoke(cli, quick_form(args))
        finally:
            os.chdir(old)
        self.done[cmd] = (here, res)
        return self.done[cmd]


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    return _Folders(tmp_path_factory.mktemp("doc_commands"))


@pytest.mark.slow
@pytest.mark.parametrize(
    "cmd", list(COMMANDS), ids=[c.encode("ascii", "replace").decode() for c in COMMANDS]
)
def test_quoted_command_runs(cmd, folders):
    pytest.importorskip("matplotlib")
    import xarray as xr

    here, res = folders.run(cmd)
    detail = res.output[-2000:]
    if res.exc_info and not isinstance(res.exception, SystemExit):
        detail += "".join(traceback.format_exception(*res.exc_info))[-3000:]
    where = ", ".join(COMMANDS[cmd])
    assert res.exit_code == 0, (
        f"{shlex.join(quick_form(shlex.split(cmd)[1:]))} ({where}):\n{detail}"
    )
    assert "Traceback" not in res.output, detail
    for f in outputs(shlex.split(cmd)[1:]):
        p = here / f
        assert p.exists(), f"{cmd}: {f} not written"
        if p.suffix == ".nc":
            with xr.open_dataset(p) as ds:
                assert ds.attrs or ds.data_vars, f
