"""Numbers in docs/ come from the workflow's artefacts (issue 28 item 3).

The tagged numbers of docs/*.md must equal the record of the full run
(workflow/record/values.json, written by ``workflow/scripts/docvalues.py record`` from the
rules' values.json); a tag whose key no artefact holds, a quoted number that differs from
its artefact, and an untagged number in a results table all fail.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def dv():
    spec = importlib.util.spec_from_file_location(
        "docvalues", ROOT / "workflow" / "scripts" / "docvalues.py"
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules["docvalues"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_docs_agree_with_the_record(dv):
    problems, cover = dv.check(dv.load_record())
    problems += dv.no_rule_tables()[1]
    assert not problems, "\n".join(problems)
    assert sum(n for n, _, _ in cover.values()) >= 20


def test_record_entries_carry_their_command(dv):
    rec = dv.load_record()
    for rule in rec["values"]:
        step = rec["runs"][rule]["step"]
        assert step["command"] and step["wall_seconds"] >= 0, rule
    steps = importlib.util.spec_from_file_location("wf_steps2", ROOT / "workflow" / "steps.py")
    mod = importlib.util.module_from_spec(steps)
    sys.modules["wf_steps2"] = mod
    steps.loader.exec_module(mod)
    for rule, entry in rec["pending"].items():
        assert rule in mod.BY_NAME, rule  # a pending number names the rule that makes it
        assert entry, rule


def _page(tmp_path, text):
    d = tmp_path / "docs"
    d.mkdir(exist_ok=True)
    (d / "validation.md").write_text(text)
    return d


def test_a_wrong_number_fails(dv, tmp_path):
    rec = {"values": {"r": {"x": 1116.5012}}, "pending": {}, "runs": {}}
    ok = _page(tmp_path, "barrier <!--v:r.x:.2f-->1116.50<!--/v--> n\n")
    assert dv.check(rec, ok)[0] == []
    bad = _page(tmp_path, "barrier <!--v:r.x:.2f-->1116.60<!--/v--> n\n")
    (p,) = dv.check(rec, bad)[0]
    assert "quoted as '1116.60'" in p and "'1116.50'" in p


def test_a_number_no_artefact_holds_fails(dv, tmp_path):
    rec = {"values": {"r": {"x": 1.0}}, "pending": {}, "runs": {}}
    d = _page(tmp_path, "<!--v:r.y-->1<!--/v--> and <!--v:q.x-->1<!--/v-->\n")
    probs = dv.check(rec, d)[0]
    assert len(probs) == 2 and all("no artefact holds" in p for p in probs)


def test_an_untagged_number_in_a_results_table_fails(dv, tmp_path):
    rec = {"values": {"r": {"x": 2.5}}, "pending": {}, "runs": {}}
    text = (
        "<!--results:1,2-->\n\n| a | b | command |\n| --- | --- | --- |\n"
        "| <!--v:r.x-->2.5<!--/v--> n | 3.7 n | `python x.py --n 5` |\n"
    )
    (p,) = dv.check(rec, _page(tmp_path, text))[0]
    assert "3.7" in p and "5" not in p.split(":")[-1]
    fixed = text.replace("3.7 n", "<!--v:r.x-->2.5<!--/v--> n")
    assert dv.check(rec, _page(tmp_path, fixed))[0] == []


def test_fill_rewrites_tagged_spans(dv, tmp_path):
    rec = {"values": {"r": {"x": [1, 534.71]}}, "pending": {}, "runs": {}}
    d = _page(tmp_path, "median <!--v:r.x.1:.1f-->530.0<!--/v--> n\n")
    assert dv.fill(rec, d) == []
    assert "<!--v:r.x.1:.1f-->534.7<!--/v-->" in (d / "validation.md").read_text()


def test_record_from_values_files(dv, tmp_path, monkeypatch):
    out = tmp_path / "workflow" / "out" / "rule_a"
    out.mkdir(parents=True)
    (out / "values.json").write_text(
        json.dumps({"values": {"m": {"value": 3, "unit": "n"}}, "provenance": {"command": "x"}})
    )
    (out / "step.json").write_text(json.dumps({"command": "x", "wall_seconds": 1}))
    monkeypatch.setattr(dv, "REPO", tmp_path)
    rec = dv.build_record("out", {"pending": {"rule_a": {"m": 2}, "rule_b": {"k": 1}}})
    assert dv.lookup(rec, "rule_a.m") == (3, "values")
    assert dv.lookup(rec, "rule_b.k") == (1, "pending")


def test_an_unmarked_table_of_numbers_fails_on_the_marked_pages(dv, tmp_path):
    """On dv.MARKED_PAGES a table holding a decimal must say what it is, results (then
    tagged), inputs or quoted; elsewhere it is not checked."""
    assert {"breakup.md", "forecast.md", "method.md", "quickstart.md", "resonance.md"} | {
        "portrait.md",
        "spin3d.md",
        "yorp.md",
    } <= set(dv.MARKED_PAGES)
    rec = {"values": {"r": {"x": 2.5}}, "pending": {}, "runs": {}}
    table = "| a | b |\n| --- | --- |\n| 1e-12 | 3.7 |\n"
    d = tmp_path / "docs"
    d.mkdir()
    (d / "forecast.md").write_text("text\n\n" + table)
    (p,) = dv.check(rec, d)[0]
    assert "forecast.md:3" in p and "3.7" in p
    (d / "forecast.md").write_text("text\n\n<!--inputs-->\n\n" + table)
    assert dv.check(rec, d)[0] == []
    (d / "forecast.md").write_text("<!--results:1,2-->\n\n" + table)
    (p,) = dv.check(rec, d)[0]
    assert "without a tag" in p
    (d / "forecast.md").unlink()
    (d / "index.md").write_text(table)  # not a marked page
    assert dv.check(rec, d)[0] == []


def test_record_of_some_rules_keeps_the_others(dv, tmp_path, monkeypatch):
    for rule, v in (("rule_a", 3), ("rule_b", 4)):
        out = tmp_path / "workflow" / "out" / rule
        out.mkdir(parents=True)
        (out / "values.json").write_text(json.dumps({"values": {"m": v}, "provenance": {}}))
        (out / "step.json").write_text(json.dumps({"command": "x", "wall_seconds": 1}))
    monkeypatch.setattr(dv, "REPO", tmp_path)
    old = {"values": {"rule_b": {"m": 9}}, "pending": {}, "runs": {"rule_b": {"step": {}}}}
    rec = dv.build_record("out", old, {"rule_a"})
    assert dv.lookup(rec, "rule_a.m") == (3, "values")
    assert dv.lookup(rec, "rule_b.m") == (9, "values")  # not rebuilt from its folder


def test_a_pending_entry_names_its_source_and_a_rule_without_values(dv):
    rec = {"values": {"done": {"x": 1}}, "pending": {}, "runs": {}}
    rules = {"done", "heavy"}
    new = dv.set_pending(rec, "heavy", {"x": 2.5, "quoted_from": "session 6 run"}, rules)
    assert dv.lookup(new, "heavy.x") == (2.5, "pending") and rec["pending"] == {}
    for rule, entry, says in (
        ("nope", {"quoted_from": "s"}, "not a rule"),
        ("done", {"quoted_from": "s"}, "has recorded values"),
        ("heavy", {"x": 1}, "quoted_from"),
        ("heavy", [1], "JSON object"),
    ):
        with pytest.raises(ValueError, match=says):
            dv.set_pending(rec, rule, entry, rules)


QUOTED_TABLE = "<!--quoted:{rule}-->\n\n| e | time |\n| --- | --- |\n| 0.9 | 66.8 |\n"


def test_quoted_naming_an_unknown_rule_fails(dv, tmp_path):
    rec = {"values": {"done": {"x": 1}}, "pending": {}, "runs": {}}
    d = tmp_path / "docs"
    d.mkdir()
    (d / "forecast.md").write_text("text\n\n" + QUOTED_TABLE.format(rule="nope"))
    (p,) = dv.check(rec, d, rules={"done", "heavy"})[0]
    assert "forecast.md:3" in p and "quoted:nope" in p and "names no rule" in p


def test_quoted_naming_a_rule_with_values_fails(dv, tmp_path):
    rec = {"values": {"done": {"x": 1}}, "pending": {}, "runs": {}}
    d = tmp_path / "docs"
    d.mkdir()
    (d / "forecast.md").write_text(QUOTED_TABLE.format(rule="done"))
    (p,) = dv.check(rec, d, rules={"done", "heavy"})[0]
    assert "forecast.md:1" in p and "done now has recorded values: tag this table" in p


def test_quoted_naming_a_rule_without_values_passes(dv, tmp_path):
    """A marked page's table (or a paragraph) may quote an earlier run of a rule that has no
    recorded values; without the marker the same table fails."""
    rec = {"values": {"done": {"x": 1}}, "pending": {}, "runs": {}}
    d = tmp_path / "docs"
    d.mkdir()
    (d / "forecast.md").write_text(
        QUOTED_TABLE.format(rule="heavy") + "\n<!--quoted:heavy--> The run gave 67 orbits.\n"
    )
    assert dv.check(rec, d, rules={"done", "heavy"})[0] == []
    (d / "forecast.md").write_text(QUOTED_TABLE.format(rule="heavy").split("\n", 2)[2])
    (p,) = dv.check(rec, d, rules={"done", "heavy"})[0]
    assert "quoted:RULE" in p and "66.8" in p


INT_TABLE = (
    "<!--results:{cols}-->\n\n| e | orbits asked | time to fission | captures |\n"
    "| --- | --- | --- | --- |\n| 0.9 | 5000 | {time} orbits | {caps}/14 |\n"
)


def test_an_untagged_integer_in_a_declared_column_fails(dv, tmp_path):
    """Integers are results too (67 orbits, 14/14): in a declared column each is tagged."""
    rec = {"values": {"r": {"t": 67, "n": 14}}, "pending": {}, "runs": {}}
    text = INT_TABLE.format(cols="3,4", time="67", caps="<!--v:r.n:d-->14<!--/v-->")
    (p,) = dv.check(rec, _page(tmp_path, text), rules={"r"})[0]
    assert "validation.md:5" in p and "without a tag: 67, 14" in p
    text = INT_TABLE.format(cols="3,4", time="<!--v:r.t:d-->67<!--/v-->", caps="14")
    (p,) = dv.check(rec, _page(tmp_path, text), rules={"r"})[0]
    assert "without a tag: 14" in p
    text = text.replace("| 14 |", "| <!--v:r.n:d-->14<!--/v-->/<!--v:r.n:d-->14<!--/v--> |")
    text = text.replace("14/14 |", "<!--v:r.n:d-->14<!--/v-->/<!--v:r.n:d-->14<!--/v--> |")
    assert dv.check(rec, _page(tmp_path, text), rules={"r"})[0] == []


def test_the_same_integer_in_an_undeclared_column_passes(dv, tmp_path):
    """The inputs (e, orbits asked for) stay in columns not declared; a declared column the
    row lacks is reported, not skipped."""
    rec = {"values": {"r": {"t": 67}}, "pending": {}, "runs": {}}
    text = INT_TABLE.format(cols="3", time="<!--v:r.t:d-->67<!--/v-->", caps="14")
    assert dv.check(rec, _page(tmp_path, text), rules={"r"})[0] == []
    (p,) = dv.check(rec, _page(tmp_path, text.replace("results:3", "results:3,5")))[0]
    assert "results column 5 declared but the row has no such cell" in p


def test_a_bare_results_marker_fails(dv, tmp_path):
    rec = {"values": {"r": {"t": 67}}, "pending": {}, "runs": {}}
    text = INT_TABLE.format(cols="3", time="<!--v:r.t:d-->67<!--/v-->", caps="14")
    probs = dv.check(rec, _page(tmp_path, text.replace("<!--results:3-->", "<!--results-->")))[0]
    assert len(probs) == 1 and "validation.md:1: bare <!--results--> names no columns" in probs[0]
    for bad in ("<!--results:-->", "<!--results:0,2-->", "<!--results:a-->", "<!--inputs:2-->"):
        (p,) = dv.check(rec, _page(tmp_path, text.replace("<!--results:3-->", bad)))[0]
        assert p.startswith("docs/validation.md:1: ") and bad in p, (bad, p)
    (p,) = dv.check(rec, _page(tmp_path, "<!--results:2-->\n\ntext, no table\n"))[0]
    assert "with no table under it" in p


def test_a_no_rule_table_is_listed_and_a_stale_entry_fails(dv, tmp_path, monkeypatch):
    """A table of results no rule makes (dv.NO_RULE) passes the check but is printed by
    no_rule_tables; an entry whose table is gone (or marked) is a problem."""
    rec = {"values": {}, "pending": {}, "runs": {}}
    d = tmp_path / "docs"
    d.mkdir()
    table = "| kind | speed |\n| --- | --- |\n| a | 2.76e+06 |\n"
    (d / "yorp.md").write_text("text\n\n" + table)
    monkeypatch.setattr(dv, "NO_RULE", {("yorp.md", "| kind | speed |"): "a benchmark"})
    assert dv.check(rec, d)[0] == []
    listed, stale = dv.no_rule_tables(d)
    assert listed == ["docs/yorp.md:3: not checked, no rule makes it: a benchmark"] and not stale
    (d / "yorp.md").write_text("text\n\n<!--inputs-->\n\n" + table)
    assert dv.check(rec, d)[0] == []
    (p,) = dv.no_rule_tables(d)[1]
    assert "NO_RULE lists the table '| kind | speed |'" in p and "remove the entry" in p


def test_an_unmarked_table_of_integers_fails_on_the_marked_pages(dv, tmp_path):
    """A table whose body holds only integers (67 orbits, 14 of 14) is a table of numbers
    too; a number in the header alone (q = 55) is a label."""
    rec = {"values": {}, "pending": {}, "runs": {}}
    d = tmp_path / "docs"
    d.mkdir()
    (d / "forecast.md").write_text("| case | orbits |\n| --- | --- |\n| up | 67 |\n")
    (p,) = dv.check(rec, d)[0]
    assert "forecast.md:1" in p and "67" in p
    (d / "forecast.md").write_text("| q = 55 | what |\n| --- | --- |\n| up | `--qmax 55` |\n")
    assert dv.check(rec, d)[0] == []
