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
run in full since (with the rule's stated cost). ``check`` reports every tag whose number
no entry holds or whose text differs from the formatted value, and every number in a
results table (a table after ``<!--results-->``) outside a tag and outside code spans; a
results number is one with a fraction or an exponent (integers in those tables are
inputs).

    python workflow/scripts/docvalues.py record [--mode out] [--rules A,B]  # values.json -> record
    python workflow/scripts/docvalues.py pending --rule R < numbers.json  # a pending entry
    python workflow/scripts/docvalues.py fill                   # rewrite the tagged spans
    python workflow/scripts/docvalues.py check                  # exit 1 on any problem
    python workflow/scripts/docvalues.py coverage               # tags per page, pending list
"""

from __future__ import annotations

import argparse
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
#: A measured number in a results table: one with a fraction or an exponent (integers there
#: are the inputs: 200 n, 9000 orbits, 3 h, seeds, chain counts).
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


RESULTS = re.compile(r"^<!--results(?::(?P<cols>[\d,]+))?-->$")
#: Pages on which every table holding a number with a fraction or an exponent (outside tags
#: and code spans) is marked: ``<!--results...-->`` (its numbers are then tagged) or
#: ``<!--inputs-->`` (defaults, parameters the reader chooses, a paper's values). portrait.md
#: joins when its remaining tables are tagged (issue 28).
MARKED_PAGES = ("forecast.md", "method.md", "resonance.md", "spin3d.md")
INPUTS = re.compile(r"^<!--inputs-->$")


def unmarked_tables(text: str):
    """(line number, untagged numbers) of every table with no results/inputs marker above it
    that holds an untagged number with a fraction or an exponent."""
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].lstrip().startswith("|") and (
            i == 0 or not lines[i - 1].strip().startswith("|")
        ):
            j = i
            while j < len(lines) and lines[j].lstrip().startswith("|"):
                j += 1
            above = next((lines[k].strip() for k in range(i - 1, -1, -1) if lines[k].strip()), "")
            body = CODE.sub("", TAG.sub("", "\n".join(lines[i:j])))
            nums = NUMBER.findall(body)
            if nums and not (RESULTS.match(above) or INPUTS.match(above)):
                yield i + 1, nums
            i = j
        else:
            i += 1


def results_tables(text: str):
    """(line number, checked cells) of every row of a table marked ``<!--results-->``, or
    ``<!--results:2,3-->`` to check only those columns (1-based; e.g. not the paper's claim)."""
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        m = RESULTS.match(lines[i].strip())
        if m:
            cols = [int(c) for c in m["cols"].split(",")] if m["cols"] else None
            j = i + 1
            while j < len(lines) and not lines[j].lstrip().startswith("|"):
                j += 1
            while j < len(lines) and lines[j].lstrip().startswith("|"):
                cells = [c for c in re.split(r"(?<!\\)\|", lines[j].strip())[1:-1]]
                if cols:
                    cells = [cells[c - 1] for c in cols if c - 1 < len(cells)]
                yield j + 1, "|" + "|".join(cells) + "|"
                j += 1
            i = j
        else:
            i += 1


def check(record: dict, root: Path = REPO / "docs") -> tuple[list[str], dict]:
    """Problems of every page and coverage counts {page: (tags, from values, pending)}."""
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
        for line_no, row in results_tables(text):
            bare = CODE.sub("", TAG.sub("", row))
            if bare.strip().strip("|").replace("-", "").replace("|", "").strip() == "":
                continue  # the separator row
            if "|" in bare and row.count("|") and line_no == _header_line(text, line_no):
                continue
            nums = NUMBER.findall(bare)
            if nums:
                problems.append(
                    f"docs/{page.name}:{line_no}: results table cell numbers without a tag: "
                    + ", ".join(nums[:6])
                )
        if page.name in MARKED_PAGES:
            for line_no, nums in unmarked_tables(text):
                problems.append(
                    f"docs/{page.name}:{line_no}: a table of numbers without <!--results--> or "
                    f"<!--inputs--> above it: {', '.join(nums[:6])}"
                )
        cover[page.name] = (n, nv, npend)
    return problems, cover


def _header_line(text: str, line_no: int) -> int:
    """Line number of the header row of the table holding ``line_no``."""
    lines = text.splitlines()
    i = line_no - 1
    while i > 0 and lines[i - 1].lstrip().startswith("|"):
        i -= 1
    return i + 1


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


def _rule_names() -> set[str]:
    import importlib.util

    spec = importlib.util.spec_from_file_location("wf_steps", REPO / "workflow" / "steps.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["wf_steps"] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return set(mod.BY_NAME)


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
    if a.what == "coverage":
        for page, (n, nv, npend) in cover.items():
            print(f"{page}: {n} tagged numbers, {nv} from workflow values, {npend} pending")
        for rule, entry in sorted(rec.get("pending", {}).items()):
            print(f"pending {rule}: {', '.join(sorted(flatten(entry)))}")
    print("\n".join(probs), file=sys.stderr if probs else sys.stdout)
    return 1 if probs else 0


if __name__ == "__main__":
    raise SystemExit(main())
