"""The fault matrix (config/faults/matrix.yaml) run end to end through tools/sil.sh, each
case's outcome asserted, and docs/fault_matrix.md checked to be the table it produces."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml
from auvsil import fault_matrix

REPO = Path(__file__).resolve().parents[2]
SPEC = REPO / "config" / "faults" / "matrix.yaml"
CASES = [c["name"] for c in fault_matrix.load_matrix(SPEC)]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("fault_matrix")
    os.environ.setdefault("AUVSIL_NO_BOOTSTRAP", "1")  # tools/test.sh has built everything
    return {r["case"]["name"]: r for r in fault_matrix.run_matrix(SPEC, out, workers=2,
                                                                  progress=False)}


@pytest.mark.parametrize("name", CASES)
def test_case_is_as_expected(results, name):
    r = results[name]
    known = r["case"].get("known_defect")
    if known:
        assert r["missed"], f"{name}: the known defect is gone (FIXED?): update the matrix"
    else:
        assert not r["missed"], f"{name}: " + "; ".join(r["missed"])


def test_the_matrix_has_every_fault_family(results):
    targets = {f["target"].split(":")[0] for r in results.values() for f in r["case"]["faults"]}
    assert {"vertical_altimeter", "forward_altimeter", "fls", "fin_top", "propeller", "nav",
            "nav_position", "nav_heading", "nav_depth", "channel", "node"} <= targets
    assert len(results) >= 16


def test_docs_table_is_what_the_command_produces(results):
    doc = fault_matrix.document([results[n] for n in CASES], "config/faults/matrix.yaml")
    assert (REPO / "docs" / "fault_matrix.md").read_text() == doc, (
        "docs/fault_matrix.md is out of date: run .venv/bin/python -m auvsil.fault_matrix "
        "config/faults/matrix.yaml --table docs/fault_matrix.md")


def test_bad_matrix_specs_are_refused(tmp_path):
    good = {"name": "a", "scenario": "smoke_flat", "faults": []}
    for bad, word in (({"cases": [{**good, "colour": 1}]}, "allowed keys"),
                      ({"cases": [good, good]}, "duplicate"),
                      ({"cases": [{**good, "scenario": "nowhere"}]}, "no scenario"),
                      ({"cases": [{**good, "runner": "cloud"}]}, "runner"),
                      ({"cases": [{**good, "expect": {"fast": True}}]}, "expect"),
                      ({"cases": [], "extra": 1}, "top-level")):
        p = tmp_path / "m.yaml"
        p.write_text(yaml.safe_dump(bad))
        with pytest.raises(fault_matrix.SpecError, match=word):
            fault_matrix.load_matrix(p)


def test_judge_reads_every_expectation(tmp_path):
    case = {"name": "x", "expect": {"completed": True, "reactions": ["sonar_lost_hold"],
                                    "stop_reason": "mission complete", "min_reflexive": 2,
                                    "faulted_returns": 10, "log": {"gnc": "frozen"}}}
    m = {"completed": False, "collided": True, "contact": "bottom", "first_contact_s": 3.0,
         "critical_violation_s": 1.5, "cas_reactions": [{"t_s": 1, "reaction": "nav_lost_hold"}],
         "stop_reason": "collided with bottom", "reflexive_count": 1,
         "sonar_faulted_returns": 0}
    (tmp_path / "logs").mkdir()
    missed = fault_matrix.judge(case, m, tmp_path)
    assert len(missed) == 8, missed
    ok = {"completed": True, "collided": False, "critical_violation_s": 0.0,
          "cas_reactions": [{"t_s": 1, "reaction": "sonar_lost_hold"}],
          "stop_reason": "mission complete", "reflexive_count": 2, "sonar_faulted_returns": 10}
    (tmp_path / "logs" / "gnc.log").write_text("gnc: navigation estimate frozen\n")
    assert fault_matrix.judge(case, ok, tmp_path) == []
