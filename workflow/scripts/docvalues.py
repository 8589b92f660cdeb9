"""Numbers in docs/*.md filled from the workflow's artefacts (issue 28 item 3).

A quoted number is tagged in the markdown as

    <!--v:RULE.KEY[:FORMAT]-->1116.50<!--/v-->

(an HTML comment, invisible in the rendered page): RULE is a rule of workflow/steps.py,
KEY a dotted path into that rule's ``values.json`` (``barrier``, ``prograde_part.median``,
``rows.3.1``), FORMAT a Python format spec (default ``g``; ``pct.1f``: the value times
100; ``sci2``: two significant digits written 2.1e-9). The record,
workflow/record/values.json, is the committed copy of the full run's values: ``values``
holds what rules of the workflow wrote (with the command and time of each), ``pending``
the numbers the docs quote from earlier runs of the same study whose rule has not been
run in full since (with the rule's stated cost).

A marker on the line above a table (the nearest non-blank line) says what its numbers are:

* ``<!--results:2,3-->``: columns 2 and 3 (1-based) hold results; every number in their
  body cells, integers included (67 orbits, 14/14), is inside a tag, numbers in code spans
  excepted. The other columns hold the inputs (e, sigma, omega_0 chosen, orbits asked for):
  an input integer belongs in a column not declared. A bare ``<!--results-->`` is refused:
  every results table names its result columns.
* ``<!--inputs-->``: defaults, parameters the reader chooses, a paper's values.
* ``<!--quoted:RULE-->`` (also at the start of a paragraph): numbers of an earlier run of
  RULE, a rule of workflow/steps.py that has not been run in full since. Accepted only while
  RULE has no entry in the record's ``values``; once it has, the check fails until the
  table is tagged.

``check`` reports every tag whose number no entry holds or whose text differs from the
formatted value; every untagged number in a declared results column, and a declared column
a row lacks; every malformed marker (a bare ``<!--results-->`` too), a results or inputs
marker with no table under it, a ``quoted:`` naming no rule or a rule with recorded values;
and on MARKED_PAGES every table of numbers (a number with a fraction or an exponent, or an
integer in a body row) that has no marker. Tables of results that no rule makes (NO_RULE:
a benchmark, a command no rule runs) are printed on every run as not checked, and an entry
of NO_RULE whose table is gone or marked is a problem.

    python workflow/scripts/docvalues.py record [--mode out] [--rules A,B]  # values.json -> record
    python workflow/scripts/docvalues.py pending --rule R < numbers.json  # a pending entry
    python workflow/scripts/docvalues.py fill                   # rewrite the tagged spans
    python workflow/scripts/docvalues.py check                  # exit 1 on any problem
    python workflow/scripts/docvalues.py coverage               # tags per page, pending list
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import re
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
RECORD = REPO / "workflow" / "record" / "values.json"
#: Pages whose numbers this workflow owns (architecture.md, api.md, cli.md carry no results;
#: headlines.md states the tests' findings, each beside its test).
PAGES = (
    "breakup.md",
    "forecast.md",
    "index.md",
    "install.md",
    "method.md",
    "portrait.md",
    "quickstart.md",
    "resonance.md",
    "spin3d.md",
    "validation.md",
    "yorp.md",
)
TAG = re.compile(r"<!--v:(?P<key>[A-Za-z0-9_./+\-]+)(?::(?P<fmt>[^>]*?))?-->(?P<text>.*?)<!--/v-->")
#: A number with a fraction or an exponent: what makes a table on MARKED_PAGES a table of
#: numbers that needs a marker (a results column checks every number: RESULT_NUMBER).
NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:[.,]\d+)+(?:e[-+]?\d+)?(?![\w])|\d+e[-+]?\d+")
CODE = re.compile(r"`[^`]*`")


def flatten(obj, prefix: str = "") -> dict:
    """Dotted keys of a nested dict/list: {'a': {'b': [1, 2]}} -> {'a.b.0': 1, 'a.b.1': 2}."""
    out = {}
    if isinstance(obj, dict):
        if set(obj) == {"value", "unit"}:
            return flatten(obj["value"], prefix)
        for k, v in obj.items():
            out.update(flatten(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out.update(flatten(v, f"{prefix}.{i}"))
    else:
        out[prefix] = obj
    return out


def load_record(path: Path = RECORD) -> dict:
    if not path.exists():
        return {"values": {}, "pending": {}, "runs": {}}
    return json.loads(path.read_text())


def lookup(record: dict, key: str):
    """(value, source) of a dotted key, source 'values' or 'pending'; KeyError if none."""
    rule, _, rest = key.partition(".")
    for source in ("values", "pending"):
        entry = record.get(source, {}).get(rule)
        if entry is not None and rest in flatten(entry):
            return flatten(entry)[rest], source
    raise KeyError(key)


def formatted(value, fmt: str | None) -> str:
    """``value`` in the format spec ``fmt``; ``pct`` before a spec: the value times 100."""
    if isinstance(value, str):
        return value
    fmt = fmt or "g"
    if fmt.startswith("sci"):  # sciN: N significant digits, exponent as written: 6e-8
        text = format(value, f".{int(fmt[3:] or 2) - 1}e")
        return re.sub(r"e([+-])0*(\d)", lambda m: "e" + m[1].replace("+", "") + m[2], text)
    if fmt.startswith("pct"):
        value, fmt = value * 100.0, fmt[3:] or "g"
    return format(value, fmt)


def build_record(mode: str = "out", old: dict | None = None, rules=None) -> dict:
    """The record from every workflow/<mode>/<rule>/values*.json, keeping old pending entries
    for rules that have not written values. With ``rules`` (names), only those rules'
    entries are rebuilt and every other entry of ``old`` is kept as it is (several people
    run rules at once; one of them records only the rules they ran)."""
    old = old or {}
    rec = {"values": {}, "pending": dict(old.get("pending", {})), "runs": {}}
    if rules is not None:
        rec["values"] = {k: v for k, v in old.get("values", {}).items() if k not in rules}
        rec["runs"] = {k: v for k, v in old.get("runs", {}).items() if k not in rules}
    base = REPO / "workflow" / mode
    for d in sorted(p for p in base.iterdir() if p.is_dir()) if base.exists() else []:
        if rules is not None and d.name not in rules:
            continue
        vals = {}
        for f in sorted(d.glob("values*.json")):
            v = json.loads(f.read_text())
            vals.update(v.get("values", {}))
            rec["runs"].setdefault(d.name, {})[f.name] = v.get("provenance", {})
        step = d / "step.json"
        if step.exists() and vals:
            rec["values"][d.name] = vals
            rec["runs"][d.name]["step"] = json.loads(step.read_text())
            rec["pending"].pop(d.name, None)
    return rec


def pages(root: Path = REPO / "docs"):
    for name in PAGES:
        p = root / name
        if p.exists():
            yield p


def fill(record: dict, root: Path = REPO / "docs") -> list[str]:
    """Rewrite every tagged span from the record; returns the problems (unknown keys)."""
    problems = []
    for page in pages(root):
        text = page.read_text()

        def sub(m, page=page):
            try:
                v, _ = lookup(record, m["key"])
            except KeyError:
                problems.append(f"{page.name}: no artefact holds {m['key']}")
                return m[0]
            fmt = f":{m['fmt']}" if m["fmt"] else ""
            return f"<!--v:{m['key']}{fmt}-->{formatted(v, m['fmt'])}<!--/v-->"

        new = TAG.sub(sub, text)
        if new != text:
            tmp = page.with_name(page.name + ".tmp")
            tmp.write_text(new)
            os.replace(tmp, page)
    return problems


#: A marker line above a table: ``<!--results:2,3-->`` (those 1-based columns hold results,
#: every number in them tagged), ``<!--inputs-->`` (defaults, parameters the reader chooses, a
#: paper's values), ``<!--quoted:RULE-->`` (numbers of an earlier run of RULE, a rule of
#: workflow/steps.py with no recorded values; also at the start of a paragraph).
MARKER = re.compile(r"^<!--(?P<kind>results|inputs|quoted)\b(?P<arg>[^>]*?)-->(?P<after>.*)$")
#: Pages on which every table of numbers (unmarked_tables: outside tags and code spans, a
#: number with a fraction or an exponent, or an integer in a body row) carries a marker.
#: validation.md joins when its remaining tables are marked (issue 28).
MARKED_PAGES = (
    "breakup.md",
    "forecast.md",
    "method.md",
    "portrait.md",
    "quickstart.md",
    "resonance.md",
    "spin3d.md",
    "yorp.md",
)
#: Tables of results on MARKED_PAGES that no rule of workflow/steps.py makes, so none of the
#: three markers is true of them (issue 28 item 1 is not done for these): (page, header row)
#: -> the command the page quotes beside the table and why no rule runs it. ``check`` prints
#: them on every run (listed, not skipped silently); an entry that matches no unmarked table
#: of its page is a problem (remove it once the table has a rule and is marked).
NO_RULE = {
    (
        "breakup.md",
        "| region | condition | reported |",
    ): "examples of `spinmodel breakup --body/--omega0/--period-hours` starts; no rule runs them",
    (
        "breakup.md",
        "| omega (n) | theta (rad) | kick (n) | relative omega error | theta error (rad) "
        "| at tol 1e-12 |",
    ): "`breakup_engine_accuracy.py --case 0.999946480566953 1e4 --theta 0.3` (Pereyra's orbit): "
    "the rule breakup_engine_accuracy runs the default cases, not these points",
    (
        "yorp.md",
        "| kind | baseline (orbits/s) | Y = 0 (ratio) | torque kernel (ratio) "
        "| Y = 0 chains bit-identical |",
    ): "the timing benchmark `benchmarks/yorp_walk_cost.py`: no rule",
    (
        "yorp.md",
        "| C | drift (n per orbit) | leaves the sea at | transit (yr) | method | Q1 (yr) "
        "| median (yr) | Q3 (yr) |",
    ): '`spinmodel breakup --body "2006 HY51" --yorp 0.01` and `--yorp -0.01`: no rule',
}
#: Any number in a declared results column, integers included (67 orbits, 14/14, 1911).
RESULT_NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:[.,]\d+)*(?:e[-+]?\d+)?(?!\w|[.,]\d)")


def parse_marker(line: str):
    """``(kind, arg)`` of a marker line: ``('results', [2, 3])``, ``('inputs', None)``,
    ``('quoted', 'RULE')``; None if the line is not a marker; ValueError saying what is
    wrong and what is accepted if it is a malformed one (a bare ``<!--results-->`` too)."""
    m = MARKER.match(line.strip())
    if not m:
        return None
    kind, arg, after = m["kind"], m["arg"], m["after"].strip()
    written = f"<!--{kind}{arg}-->"
    if kind == "quoted":
        if not re.fullmatch(r":[A-Za-z0-9_]+", arg):
            raise ValueError(
                f"{written}: write <!--quoted:RULE-->, RULE a rule of workflow/steps.py"
            )
        return kind, arg[1:]
    if after:
        raise ValueError(f"{written} stands alone on the line above its table")
    if kind == "inputs":
        if arg:
            raise ValueError(f"{written}: the inputs marker takes no argument: <!--inputs-->")
        return kind, None
    if not arg:
        raise ValueError(
            "bare <!--results--> names no columns: write <!--results:COLS-->, COLS the "
            "1-based columns holding results (inputs stay in the other columns)"
        )
    if not re.fullmatch(r":[1-9]\d*(,[1-9]\d*)*", arg):
        raise ValueError(
            f"{written}: COLS is a comma-separated list of 1-based columns, e.g. <!--results:2,3-->"
        )
    return kind, [int(c) for c in arg[1:].split(",")]


def _is_row(line: str) -> bool:
    return line.lstrip().startswith("|")


def tables(text: str):
    """``(line, rows, marker, marker_line)`` of every table (a run of lines starting with
    ``|``): ``line`` its first row's number (1-based), ``rows`` its lines, ``marker`` the
    parsed marker on the nearest non-blank line above it (None if that line is no marker or a
    malformed one), ``marker_line`` that line's number."""
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        if not _is_row(lines[i]):
            i += 1
            continue
        j = i
        while j < len(lines) and _is_row(lines[j]):
            j += 1
        k = next((k for k in range(i - 1, -1, -1) if lines[k].strip()), None)
        try:
            marker = parse_marker(lines[k]) if k is not None else None
        except ValueError:
            marker = None
        yield i + 1, lines[i:j], marker, (k + 1 if k is not None else None)
        i = j


def unmarked_tables(text: str):
    """(line number, untagged numbers) of every table with no results/inputs/quoted marker
    above it that holds an untagged number outside code spans: one with a fraction or an
    exponent anywhere, or an integer in a body row (an integer-only table is a table of
    numbers too; a number in the header alone is a label)."""
    for line, rows, marker, _ in tables(text):
        if marker is not None:
            continue
        nums = NUMBER.findall(CODE.sub("", TAG.sub("", "\n".join(rows))))
        nums = nums or RESULT_NUMBER.findall(CODE.sub("", TAG.sub("", "\n".join(rows[2:]))))
        if nums:
            yield line, nums


def _cells(row: str) -> list[str]:
    return re.split(r"(?<!\\)\|", row.strip())[1:-1]


def results_tables(text: str):
    """(line number, checked cells, missing columns) of every body row (not the header, not
    the separator) of a table marked ``<!--results:COLS-->``: the cells of columns COLS
    (1-based) the row has, joined as ``|a|b|``, and the declared columns it lacks."""
    for line, rows, marker, _ in tables(text):
        if not marker or marker[0] != "results":
            continue
        for n, row in enumerate(rows):
            if n == 0 or re.fullmatch(r"[\s|:\-]*", row):
                continue  # the header and the separator row
            cells = _cells(row)
            picked = [cells[c - 1] for c in marker[1] if c <= len(cells)]
            missing = [c for c in marker[1] if c > len(cells)]
            yield line + n, "|" + "|".join(picked) + "|", missing


def marker_problems(text: str, page: str, record: dict, rules=None) -> list[str]:
    """Problems of the marker lines of a page: malformed (a bare ``<!--results-->`` too),
    a results or inputs marker with no table under it, a ``quoted:RULE`` whose RULE is not a
    rule of workflow/steps.py (``rules``: their names, read from steps.py when None) or has
    recorded values."""
    problems = []
    lines = text.splitlines()
    for i, raw in enumerate(lines):
        try:
            marker = parse_marker(raw)
        except ValueError as exc:
            problems.append(f"docs/{page}:{i + 1}: {exc}")
            continue
        if marker is None:
            continue
        kind, arg = marker
        nxt = next((ln for ln in lines[i + 1 :] if ln.strip()), "")
        if kind in ("results", "inputs") and not _is_row(nxt):
            problems.append(f"docs/{page}:{i + 1}: <!--{kind}...--> with no table under it")
        if kind == "quoted":
            rules = _rule_names() if rules is None else rules
            if arg not in rules:
                problems.append(
                    f"docs/{page}:{i + 1}: <!--quoted:{arg}--> names no rule of "
                    "workflow/steps.py: name the rule whose command the text quotes"
                )
            elif arg in record.get("values", {}):
                problems.append(
                    f"docs/{page}:{i + 1}: {arg} now has recorded values: tag this table "
                    f"(<!--results:COLS--> and <!--v:{arg}.KEY-->) and drop <!--quoted:{arg}-->"
                )
    return problems


def check(record: dict, root: Path = REPO / "docs", rules=None) -> tuple[list[str], dict]:
    """Problems of every page and coverage counts {page: (tags, from values, pending)};
    ``rules``: the rule names of workflow/steps.py (read from it when None and a page has a
    ``quoted:`` marker)."""
    problems, cover = [], {}
    for page in pages(root):
        text = page.read_text()
        n = nv = npend = 0
        for m in TAG.finditer(text):
            n += 1
            line = text.count("\n", 0, m.start()) + 1
            try:
                v, source = lookup(record, m["key"])
            except KeyError:
                problems.append(f"docs/{page.name}:{line}: no artefact holds {m['key']}")
                continue
            if formatted(v, m["fmt"]) != m["text"]:
                problems.append(
                    f"docs/{page.name}:{line}: {m['key']} quoted as {m['text']!r}, the "
                    f"artefact holds {formatted(v, m['fmt'])!r}"
                )
            nv += source == "values"
            npend += source == "pending"
        problems += marker_problems(text, page.name, record, rules)
        for line_no, row, missing in results_tables(text):
            if missing:
                problems.append(
                    f"docs/{page.name}:{line_no}: results column "
                    f"{', '.join(map(str, missing))} declared but the row has no such cell"
                )
            nums = RESULT_NUMBER.findall(CODE.sub("", TAG.sub("", row)))
            if nums:
                problems.append(
                    f"docs/{page.name}:{line_no}: results table cell numbers without a tag: "
                    + ", ".join(nums[:6])
                )
        if page.name in MARKED_PAGES:
            listed = _no_rule_matches(page.name, text)
            for line_no, nums in unmarked_tables(text):
                if line_no in listed:
                    continue  # listed by no_rule_tables
                problems.append(
                    f"docs/{page.name}:{line_no}: a table of numbers without <!--results:COLS-->"
                    f", <!--inputs--> or <!--quoted:RULE--> above it: {', '.join(nums[:6])}"
                )
        cover[page.name] = (n, nv, npend)
    return problems, cover


def _no_rule_matches(page: str, text: str) -> dict[int, tuple[str, str]]:
    """{line: NO_RULE key} of the unmarked tables of numbers of ``page`` (its ``text``) that
    NO_RULE lists, each entry matching the first such table whose header row it gives."""
    lines, found = text.splitlines(), {}
    for line_no, _ in unmarked_tables(text):
        key = (page, lines[line_no - 1].strip())
        if key in NO_RULE and key not in found.values():
            found[line_no] = key
    return found


def no_rule_tables(root: Path = REPO / "docs") -> tuple[list[str], list[str]]:
    """(one line per NO_RULE table found on its page: where, and why no rule makes it;
    problems: every NO_RULE entry that matches no unmarked table of numbers of its page)."""
    out, found = [], set()
    for page in pages(root):
        if page.name not in MARKED_PAGES:
            continue
        for line_no, key in _no_rule_matches(page.name, page.read_text()).items():
            found.add(key)
            out.append(f"docs/{page.name}:{line_no}: not checked, no rule makes it: {NO_RULE[key]}")
    stale = [
        f"docs/{pg}: NO_RULE lists the table {header!r}, which is not an unmarked table of "
        "numbers there: remove the entry"
        for pg, header in sorted(set(NO_RULE) - found)
    ]
    return out, stale


def set_pending(record: dict, rule: str, entry: dict, rules) -> dict:
    """``record`` with ``entry`` as the pending numbers of ``rule`` (a rule of ``rules``
    that has no recorded values; ``entry`` says in ``quoted_from`` where they come from)."""
    if rule not in rules:
        raise ValueError(f"rule {rule!r} is not a rule of workflow/steps.py")
    if rule in record.get("values", {}):
        raise ValueError(f"rule {rule!r} has recorded values; a pending entry would hide none")
    if not isinstance(entry, dict) or not str(entry.get("quoted_from", "")).strip():
        raise ValueError("a pending entry is a JSON object with a non-empty 'quoted_from'")
    new = dict(record)
    new["pending"] = {**record.get("pending", {}), rule: entry}
    return new


def _write(record: dict) -> None:
    RECORD.parent.mkdir(parents=True, exist_ok=True)
    tmp = RECORD.with_name("values.json.tmp")
    tmp.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, RECORD)


@functools.cache
def _rule_names() -> frozenset[str]:
    import importlib.util

    spec = importlib.util.spec_from_file_location("wf_steps", REPO / "workflow" / "steps.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["wf_steps"] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return frozenset(mod.BY_NAME)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("what", choices=["record", "fill", "check", "coverage", "pending"])
    p.add_argument("--mode", default="out", choices=["out", "quick"])
    p.add_argument(
        "--rules",
        help="record: only these rules (comma-separated); every other entry is kept",
    )
    p.add_argument("--rule", help="pending: the rule whose numbers the JSON on stdin gives")
    a = p.parse_args(argv)
    rec = load_record()
    if a.what == "record":
        rules = set(a.rules.split(",")) if a.rules else None
        if rules and not rules <= _rule_names():
            print(
                f"error: --rules {a.rules}: not rules of workflow/steps.py: "
                f"{', '.join(sorted(rules - _rule_names()))}",
                file=sys.stderr,
            )
            return 2
        new = build_record(a.mode, rec, rules)
        _write(new)
        print(
            f"{RECORD.relative_to(REPO)}: {len(new['values'])} rules with values, "
            f"{len(new['pending'])} pending"
        )
        return 0
    if a.what == "pending":
        try:
            if not a.rule:
                raise ValueError("pending needs --rule RULE")
            new = set_pending(rec, a.rule, json.loads(sys.stdin.read()), _rule_names())
        except (ValueError, json.JSONDecodeError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        _write(new)
        count = len(flatten(new["pending"][a.rule]))
        print(f"{RECORD.relative_to(REPO)}: pending {a.rule}: {count} numbers")
        return 0
    if a.what == "fill":
        probs = fill(rec)
        print("\n".join(probs))
        return 1 if probs else 0
    probs, cover = check(rec)
    listed, stale = no_rule_tables()
    probs += stale
    print("\n".join(listed))
    if a.what == "coverage":
        for page, (n, nv, npend) in cover.items():
            print(f"{page}: {n} tagged numbers, {nv} from workflow values, {npend} pending")
        for rule, entry in sorted(rec.get("pending", {}).items()):
            print(f"pending {rule}: {', '.join(sorted(flatten(entry)))}")
    print("\n".join(probs), file=sys.stderr if probs else sys.stdout)
    return 1 if probs else 0


if __name__ == "__main__":
    raise SystemExit(main())
