"""The fault matrix: faults injected into scenarios, each outcome asserted.

    python -m auvsil.fault_matrix config/faults/matrix.yaml [--out DIR] [--workers N]
                                  [--only NAME,NAME] [--table docs/fault_matrix.md]

Each case of the spec (see config/faults/matrix.yaml for the keys) writes its faults
as a fault log (``auvsil.faults``) and runs ``tools/sil.sh run SCENARIO --faults LOG``
(``--host`` for runner: host) into ``DIR/<case>/``; the run's ``metrics.json`` and
process logs are then checked against the case's ``expect``. The table of cases and
outcomes is printed as Markdown and, with ``--table FILE``, written there (docs/ holds
the one of the whole matrix). A case may carry ``known_defect: "..."``: it is expected to
miss its expectations that way until the defect is fixed (the table says so, and says
"FIXED?" when it no longer misses). Exit status 0 when every case is as expected, 1
otherwise, 2 on a bad spec.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import yaml

from .faults import write_fault_log

REPO = Path(__file__).resolve().parents[2]
SIL = REPO / "tools" / "sil.sh"
SCENARIOS = REPO / "config" / "scenarios"
CASE_KEYS = {"name", "scenario", "why", "faults", "expect", "runner", "known_defect"}
EXPECT_KEYS = {"completed", "contact", "breach", "reactions", "no_reactions", "stop_reason",
               "log", "min_reflexive", "faulted_returns", "nav_error_max_m",
               "nav_vertical_error_max_m", "min_gate_resets"}


class SpecError(ValueError):
    pass


def load_matrix(path) -> list[dict]:
    doc = yaml.safe_load(Path(path).read_text()) or {}
    if set(doc) - {"cases"}:
        raise SpecError(f"{path}: unknown top-level keys {sorted(set(doc) - {'cases'})}")
    cases = doc.get("cases") or []
    names = set()
    for i, c in enumerate(cases):
        where = f"{path}: case {i + 1}"
        required = {"name", "scenario", "faults"}
        if not isinstance(c, dict) or set(c) - CASE_KEYS or not required <= set(c):
            raise SpecError(f"{where}: needs name, scenario, faults; "
                            f"allowed keys {sorted(CASE_KEYS)}")
        if c["name"] in names:
            raise SpecError(f"{where}: duplicate name {c['name']!r}")
        names.add(c["name"])
        if set(c.get("expect") or {}) - EXPECT_KEYS:
            raise SpecError(f"{where} ({c['name']}): unknown expect keys "
                            f"{sorted(set(c['expect']) - EXPECT_KEYS)}")
        if c.get("runner", "processes") not in ("host", "processes"):
            raise SpecError(f"{where} ({c['name']}): runner must be host or processes")
        if not (SCENARIOS / f"{c['scenario']}.yaml").exists():
            raise SpecError(f"{where} ({c['name']}): no scenario {c['scenario']!r} in {SCENARIOS}")
    return cases


def _reactions(m: dict) -> list[str]:
    seen: list[str] = []
    for r in m.get("cas_reactions") or []:
        if r["reaction"] not in seen:
            seen.append(r["reaction"])
    return seen


def judge(case: dict, m: dict | None, out: Path) -> list[str]:
    """What the run missed of its expectations ([] = all met)."""
    if m is None:
        return ["the run wrote no metrics.json (see its logs)"]
    e = {"contact": False, "breach": False, **(case.get("expect") or {})}
    miss = []
    if "completed" in e and bool(m.get("completed")) != bool(e["completed"]):
        miss.append(f"completed {m.get('completed')}, expected {e['completed']}")
    if not e["contact"] and m.get("collided"):
        miss.append(f"contact with the {m.get('contact')} at {m.get('first_contact_s')} s")
    breach = (m.get("critical_violation_s") or 0.0) > 0.0
    if breach != bool(e["breach"]):
        miss.append(f"{m.get('critical_violation_s', 0):.1f} s inside the critical distance, "
                    f"expected {'some' if e['breach'] else 'none'}")
    got = _reactions(m)
    for r in e.get("reactions") or []:
        if r not in got:
            miss.append(f"reaction {r} not seen (seen: {', '.join(got) or 'none'})")
    if e.get("no_reactions") and got:
        miss.append(f"reactions {', '.join(got)} seen, expected none")
    if "stop_reason" in e and e["stop_reason"] not in str(m.get("stop_reason")):
        miss.append(f"stop reason {m.get('stop_reason')!r} lacks {e['stop_reason']!r}")
    for proc, text in (e.get("log") or {}).items():
        log = out / "logs" / f"{proc}.log"
        if not log.exists() or text not in log.read_text(errors="replace"):
            # the memq host writes one log for every node
            host = out / "logs" / "host.log"
            if not (host.exists() and text in host.read_text(errors="replace")):
                miss.append(f"{proc}'s log lacks {text!r}")
    if "min_reflexive" in e and (m.get("reflexive_count") or 0) < e["min_reflexive"]:
        miss.append(f"{m.get('reflexive_count')} reflexive manoeuvres, expected >= "
                    f"{e['min_reflexive']}")
    if "nav_error_max_m" in e:
        err = m.get("nav_horizontal_error_max_m")
        if err is None or err > e["nav_error_max_m"]:
            miss.append(f"horizontal navigation error up to {err} m, expected <= "
                        f"{e['nav_error_max_m']} m")
    if "nav_vertical_error_max_m" in e:
        err = m.get("nav_vertical_error_max_m")
        if err is None or err > e["nav_vertical_error_max_m"]:
            miss.append(f"vertical navigation error up to {err} m, expected <= "
                        f"{e['nav_vertical_error_max_m']} m")
    if "min_gate_resets" in e and (m.get("nav_gate_resets") or 0) < e["min_gate_resets"]:
        miss.append(f"{m.get('nav_gate_resets')} navigation gate resets, expected >= "
                    f"{e['min_gate_resets']}")
    if "faulted_returns" in e and (m.get("sonar_faulted_returns") or 0) < e["faulted_returns"]:
        miss.append(f"{m.get('sonar_faulted_returns')} faulted sonar returns, expected >= "
                    f"{e['faulted_returns']}")
    return miss


def verdict(r: dict) -> str:
    """pass | FAIL | known defect (missed, as the case's known_defect says) | FIXED? (a known
    defect case that now meets its expectations: update the matrix)."""
    known = r["case"].get("known_defect")
    if not r["missed"]:
        return "FIXED? (known defect no longer seen)" if known else "pass"
    return f"known defect: {known}" if known else "FAIL"


def ok(r: dict) -> bool:
    """A case is as expected: met its expectations, or shows its documented known defect."""
    return bool(r["missed"]) == bool(r["case"].get("known_defect"))


def run_case(case: dict, out_dir: Path, env: dict) -> dict:
    out = out_dir / case["name"]
    out.mkdir(parents=True, exist_ok=True)
    log = out / "faults.lcmlog"
    write_fault_log(log, case["faults"])
    cmd = [str(SIL), "run", str(SCENARIOS / f"{case['scenario']}.yaml"), "--faults", str(log),
           "--out", str(out), "--no-plots"]
    if case.get("runner") == "host":
        cmd.append("--host")
    t0 = time.monotonic()
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, stdin=subprocess.DEVNULL,
                         timeout=1800)
    (out / "sil.log").write_text(res.stdout + res.stderr)
    mpath = out / "metrics.json"
    m = json.loads(mpath.read_text()) if mpath.exists() else None
    miss = judge(case, m, out)
    if res.returncode != 0:
        miss.insert(0, f"sil.sh exit {res.returncode}: {res.stderr.strip().splitlines()[-1:]}")
    return {"case": case, "metrics": m, "missed": miss, "wall_s": time.monotonic() - t0}


def _fault_text(f: dict) -> str:
    parts = [f"{f['target']} {f['kind']}"]
    if "value" in f:
        parts.append(f"{f['value']:g}")
    if "beams" in f:
        parts.append(f"beams {f['beams']}")
    window = f"from {f['t_s']:g} s" + (f" for {f['duration_s']:g} s" if f.get("duration_s") else "")
    return " ".join(parts) + f" ({window})"


def _expect_text(e: dict) -> str:
    words = []
    if "completed" in e:
        words.append("completes" if e["completed"] else "does not complete")
    words.append("contact allowed" if e.get("contact") else "no contact")
    words.append("breach expected" if e.get("breach") else "no breach")
    words += list(e.get("reactions") or [])
    if e.get("no_reactions"):
        words.append("no reaction")
    if "min_reflexive" in e:
        words.append(f">= {e['min_reflexive']} reflexive")
    if "nav_error_max_m" in e:
        words.append(f"nav error <= {e['nav_error_max_m']:g} m")
    if "nav_vertical_error_max_m" in e:
        words.append(f"vertical nav error <= {e['nav_vertical_error_max_m']:g} m")
    if "min_gate_resets" in e:
        words.append(f">= {e['min_gate_resets']} nav gate reset")
    return ", ".join(words)


def table(results: list[dict]) -> str:
    rows = ["| case | scenario | runner | faults | expected | completed | contact | "
            "least clearance [m] | inside critical [s] | reflexive | reactions seen | verdict |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        c, m = r["case"], r["metrics"] or {}
        clear = m.get("min_clearance_m")
        rows.append(
            f"| {c['name']} | {c['scenario']} | {c.get('runner', 'processes')} | "
            f"{'; '.join(_fault_text(f) for f in c['faults'])} | "
            f"{_expect_text(c.get('expect') or {})} | {'yes' if m.get('completed') else 'no'} | "
            f"{m.get('contact', '?')} | {'-' if clear is None else f'{clear:.1f}'} | "
            f"{m.get('critical_violation_s', 0) or 0:.1f} | {m.get('reflexive_count', 0)} | "
            f"{', '.join(_reactions(m)) or '-'} | {verdict(r)}"
            f"{'' if not r['missed'] else ' (' + '; '.join(r['missed']) + ')'} |")
    return "\n".join(rows) + "\n"


def document(results: list[dict], spec: str) -> str:
    n_ok = sum(not r["missed"] for r in results)
    n_known = sum(bool(r["missed"]) and bool(r["case"].get("known_defect")) for r in results)
    return (f"# Fault matrix\n\nProduced by `python -m auvsil.fault_matrix {spec} --table "
            f"docs/fault_matrix.md` (do not edit by hand; `test/python/test_fault_matrix.py` "
            f"fails when it is out of date). Faults, reactions and their meaning: "
            f"[faults.md](faults.md).\n\n{n_ok} of {len(results)} cases meet their "
            f"expectations; {n_known} {'shows' if n_known == 1 else 'show'} a known defect, "
            f"still open.\n\n" + table(results) + "\nWhy each case is there:\n\n"
            + "".join(f"- **{r['case']['name']}**: {r['case'].get('why', '')}\n" for r in results))


def run_matrix(spec, out=None, workers=2, only=None, progress=True) -> list[dict]:
    from .sweep import build_once

    cases = load_matrix(spec)
    if only:
        unknown = set(only) - {c["name"] for c in cases}
        if unknown:
            raise SpecError(f"--only: no cases {sorted(unknown)}")
        cases = [c for c in cases if c["name"] in only]
    out = Path(out or REPO / "runs" / f"fault_matrix-{time.strftime('%Y%m%d-%H%M%S')}").absolute()
    out.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, **build_once(out)}
    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        futures = [pool.submit(run_case, c, out, env) for c in cases]
        results = []
        for f in futures:
            r = f.result()
            results.append(r)
            if progress:
                print(f"[{len(results)}/{len(cases)}] {r['case']['name']}: {verdict(r)} "
                      f"{'; '.join(r['missed'])} ({r['wall_s']:.0f} s)", file=sys.stderr)
    (out / "results.json").write_text(json.dumps(
        [{"case": r["case"]["name"], "missed": r["missed"]} for r in results], indent=1))
    return results


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.fault_matrix", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("spec", help="matrix YAML (config/faults/matrix.yaml)")
    ap.add_argument("--out", help="folder for the runs (default runs/fault_matrix-<date>)")
    ap.add_argument("--workers", type=int, default=2, help="runs at once (default 2)")
    ap.add_argument("--only", help="comma-separated case names")
    ap.add_argument("--table", help="write the Markdown document there")
    a = ap.parse_args(argv)
    try:
        results = run_matrix(a.spec, a.out, a.workers, a.only.split(",") if a.only else None)
    except SpecError as e:
        print(f"fault_matrix: {e}", file=sys.stderr)
        return 2
    print(table(results), end="")
    if a.table:
        Path(a.table).write_text(document(results, a.spec))
    return 0 if all(ok(r) for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
