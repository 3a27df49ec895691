"""Held-out Monte Carlo campaigns (issue 14): the CAS on terrain families it was never tuned
on, counted strictly.

    python -m auvsil.campaign [--families a,b|all] [--runs N] [--seeds tuning|evaluation]
                              [--workers N] [--scheduler ADDRESS] [--out DIR]
                              [--table docs/campaign.md] [--from DIR] [--keep-logs]

Each family (``auvsil.terrain.HELDOUT``; ranges and why each case is passable:
docs/terrain_families.md) has a spec ``config/campaigns/<family>.yaml``: the base scenario
inline (start, waypoints across the feature, ``sensor_profile: realistic``, a current, a
``terrain.generator`` block of the family) and the sweep ``vary`` block that draws the
terrain seed, the family's geometry, the current and the start heading. The command runs each
family as an ``auvsil.sweep`` (runner ``host_metrics``: the single-process memq host, metrics
only, no plots or FLS images; a local pool of ``--workers`` or a Dask cluster with
``--scheduler``) into ``DIR/<family>/``.

Seeds: run i of a family gets the seed ``first + i`` of the chosen set, for the scenario
(sensor noise) and the terrain generator alike; the geometry, current and heading are drawn
from a stream of the same seed (auvsil.sweep ``first_seed``).

* ``tuning``: seeds 1..99,999. Development and tuning look at these only.
* ``evaluation``: seeds 1,000,000..1,999,999. No parameter of the CAS or of the families is
  chosen on them; docs/campaign.md is made on them.

A run succeeds only by ``auvsil.sweep.success`` (ran, mission completed, no contact, never
inside the critical distance). The Markdown table (printed; written as a page with
``--table``) gives per family: runs, strict successes, contacts, runs inside the critical
distance, least clearance to the bottom and to the ice, mean reflexive and edge-follow
counts (mode entries), mean horizontal path length over route length (route: the legs from
the start through the waypoints), the runs in which a waypoint was declared unreachable
(skipped; a skipped last waypoint ends the mission as completed), the mean progress-monitor
escalations, failure reasons counted (the run's ``stop_reason``, or
"inside critical" for a run that completed but came too close) and the seeds that failed.
``DIR/campaign.json`` records the commit (``+dirty`` when the tree had changes), the seed set
and the command; ``--from DIR`` rebuilds the table from a campaign's folder without running.
A run's log is deleted once it is scored (~40 MB a run); ``--keep-logs`` keeps them. Exit 0
when every run succeeded strictly, 1 otherwise, 2 on bad arguments or specs.
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import os
import re
import sys
import time
from pathlib import Path

import yaml

from . import gitinfo, terrain
from .sweep import SpecError, inside_critical, read_spec_map, run_sweep, success

REPO = Path(__file__).resolve().parents[2]
SPECS = REPO / "config" / "campaigns"
SEED_SETS = {"tuning": (1, 99_999), "evaluation": (1_000_000, 1_999_999)}
RUNNER = "host_metrics"
SPEC_KEYS = {"family", "description", "timeout_s", "scenario", "vary"}


def families() -> list[str]:
    """The families with a campaign spec, in auvsil.terrain.HELDOUT order."""
    return [f for f in terrain.HELDOUT if (SPECS / f"{f}.yaml").exists()]


def load_campaign(family: str, specs_dir=SPECS) -> dict:
    path = Path(specs_dir) / f"{family}.yaml"
    doc = read_spec_map(path, "campaign spec")
    extra = sorted(set(doc) - SPEC_KEYS)
    if extra:
        raise SpecError(f"{path}: {extra[0]}: unknown key "
                        f"(allowed: {', '.join(sorted(SPEC_KEYS))})")
    if doc.get("family") != family or family not in terrain.HELDOUT:
        raise SpecError(f"{path}: family: must be {family!r}, a family of auvsil.terrain.HELDOUT")
    sc = doc.get("scenario")
    gen = ((sc or {}).get("terrain") or {}).get("generator") if isinstance(sc, dict) else None
    if not isinstance(gen, dict) or gen.get("family") != family:
        raise SpecError(f"{path}: scenario.terrain.generator.family: must be {family!r}")
    doc["path"] = path
    return doc


def route_length(scenario: dict) -> float:
    """Sum of the leg lengths from the start through the waypoints [m]."""
    pts = [scenario["start"]] + list(scenario.get("waypoints") or [])
    return sum(math.hypot(b["north_m"] - a["north_m"], b["east_m"] - a["east_m"])
               for a, b in zip(pts[:-1], pts[1:], strict=True))


def campaign(names, runs=3, seeds="tuning", workers=2, scheduler=None, out=None,
             keep_logs=False, progress=False, command=None) -> tuple[list[dict], Path]:
    """Runs the families' sweeps into out; returns the table's rows and the folder."""
    if seeds not in SEED_SETS:
        raise SpecError(f"seeds: {seeds!r} is not one of {', '.join(SEED_SETS)}")
    first, last = SEED_SETS[seeds]
    if not 1 <= runs <= last - first + 1:
        raise SpecError(f"runs: {runs} is not in [1, {last - first + 1}] (the {seeds} set)")
    specs = [load_campaign(f) for f in names]
    out = Path(out or REPO / "runs" / "campaigns" / time.strftime("%Y%m%d-%H%M%S")).absolute()
    out.mkdir(parents=True, exist_ok=True)
    # The binaries read this config folder (the repo's, unless AUVSIL_CONFIG_DIR says
    # otherwise): explicit, so that a build outside the repo and Dask workers read it too.
    config_dir = os.environ.get("AUVSIL_CONFIG_DIR") or str(REPO / "config")
    meta = {"commit": gitinfo.commit(), "seeds": seeds, "seed_range": [first, first + runs - 1],
            "runs": runs, "families": list(names), "runner": RUNNER, "config_dir": config_dir,
            "scheduler": scheduler, "workers": workers,
            "command": command or _command(names, runs, seeds)}
    (out / "campaign.json").write_text(json.dumps(meta, indent=2) + "\n")
    for doc in specs:
        fam_dir = out / doc["family"]
        fam_dir.mkdir(parents=True, exist_ok=True)
        (fam_dir / "scenario.yaml").write_text(yaml.safe_dump(doc["scenario"], sort_keys=False))
        spec = {"name": f"campaign_{doc['family']}", "scenario": "scenario.yaml", "runs": runs,
                "first_seed": first, "workers": workers, "runner": RUNNER,
                "vary": doc.get("vary") or {}}
        if doc.get("timeout_s"):
            spec["timeout_s"] = doc["timeout_s"]
        (fam_dir / "spec.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
        if progress:
            print(f"{doc['family']}: {runs} runs, seeds {first}..{first + runs - 1}",
                  file=sys.stderr)
        run_sweep(fam_dir / "spec.yaml", out=fam_dir, workers=workers, scheduler=scheduler,
                  n_runs=runs, progress=progress, env={"AUVSIL_CONFIG_DIR": config_dir})
        if not keep_logs:  # ~40 MB a run; the table needs only the metrics
            for log in (fam_dir / "runs").glob("run_*/run.lcmlog"):
                log.unlink()
    return rows_from(out, names), out


def _command(names, runs, seeds, table=None) -> str:
    fam = "all" if list(names) == families() else ",".join(names)
    cmd = f".venv/bin/python -m auvsil.campaign --families {fam} --runs {runs} --seeds {seeds}"
    return cmd + (f" --table {table}" if table else "")


def failure_reason(run: dict) -> str | None:
    """Why a run failed the strict rule (None when it succeeded)."""
    if success(run):
        return None
    if run.get("status") != "ok":
        return "did not run: " + str(run.get("reason") or "?").split(":")[0]
    m = run.get("metrics") or {}
    if m.get("collided"):
        return str(m.get("stop_reason") or f"contact ({m.get('contact', '?')})")
    if not m.get("completed"):
        # "left the terrain grid at north 364.9 m, east 405.0 m": counted without the place
        return re.sub(r" at north -?[0-9.]+ m, east -?[0-9.]+ m$", "",
                      str(m.get("stop_reason") or "incomplete"))
    if inside_critical(run):
        return "inside critical"
    return "critical time unknown"


def _scenario_of(run: dict, fallback: dict | None) -> dict | None:
    try:
        return yaml.safe_load((Path(run["run_dir"]) / "scenario.yaml").read_text())
    except (OSError, KeyError, yaml.YAMLError):
        return fallback


def _mean(values):
    v = [x for x in values if isinstance(x, (int, float)) and not isinstance(x, bool)
         and math.isfinite(x)]
    return sum(v) / len(v) if v else None


def _least(values):
    v = [x for x in values if isinstance(x, (int, float)) and not isinstance(x, bool)
         and math.isfinite(x)]
    return min(v) if v else None


def rows_from(out, names) -> list[dict]:
    """The table's rows from a campaign's folder (each family's sweep summary.json)."""
    rows = []
    for name in names:
        fam_dir = Path(out) / name
        runs = json.loads((fam_dir / "summary.json").read_text())["runs"]
        try:
            base = yaml.safe_load((fam_dir / "scenario.yaml").read_text())
        except OSError:
            base = None
        ms = [r.get("metrics") or {} for r in runs]
        ratios = []
        for r, m in zip(runs, ms, strict=True):
            sc = _scenario_of(r, base)
            length = route_length(sc) if sc else None
            p = m.get("path_length_horizontal_m")
            if length and isinstance(p, (int, float)):
                ratios.append(p / length)
        reasons = collections.Counter(x for x in map(failure_reason, runs) if x is not None)
        fam = terrain.HELDOUT.get(name)
        rows.append({
            "family": name, "runs": len(runs), "strict_success": sum(map(success, runs)),
            "contact": sum(bool(m.get("collided")) for m in ms),
            "inside_critical": sum(map(inside_critical, runs)),
            "least_bottom_m": _least(m.get("min_clearance_bottom_m") for m in ms),
            "least_ice_m": (_least(m.get("min_clearance_ice_m") for m in ms)
                            if fam is None or fam.has_ice else None),
            "mean_reflexive": _mean(m.get("reflexive_count") for m in ms),
            "mean_edge_follow": _mean(m.get("edge_follow_count") for m in ms),
            "path_over_route": _mean(ratios),
            # Runs whose CAS declared a waypoint unreachable (ch. 13 or the progress monitor):
            # every family is passable, so such a run "completed" without reaching it.
            "skipped_runs": sum(bool(m.get("skipped_waypoints")) for m in ms),
            "mean_escalations": _mean(m.get("cas_progress_escalations", 0) for m in ms),
            "reasons": dict(sorted(reasons.items(), key=lambda kv: (-kv[1], kv[0]))),
            "failed_seeds": [r.get("seed") for r in runs if not success(r)],
        })
    return rows


def _f(v, fmt="{:.1f}"):
    return "-" if v is None else fmt.format(v)


def table(rows) -> str:
    lines = ["| family | runs | strict successes | contacts | inside critical | "
             "least clearance bottom [m] | least clearance ice [m] | mean reflexive | "
             "mean edge follow | path / route | runs with a waypoint skipped | "
             "mean progress escalations | failure reasons | seeds that failed |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        reasons = ", ".join(f"{k} x{v}" for k, v in r["reasons"].items()) or "-"
        lines.append(
            f"| {r['family']} | {r['runs']} | {r['strict_success']} | {r['contact']} | "
            f"{r['inside_critical']} | {_f(r['least_bottom_m'])} | {_f(r['least_ice_m'])} | "
            f"{_f(r['mean_reflexive'])} | {_f(r['mean_edge_follow'])} | "
            f"{_f(r['path_over_route'], '{:.2f}')} | {r.get('skipped_runs', 0)} | "
            f"{_f(r.get('mean_escalations'))} | {reasons} | "
            f"{', '.join(map(str, r['failed_seeds'])) or '-'} |")
    tot = sum(r["runs"] for r in rows)
    good = sum(r["strict_success"] for r in rows)
    lines += ["", f"{good} of {tot} runs succeed strictly (ran, completed, no contact, never "
              "inside the critical distance)."]
    return "\n".join(lines) + "\n"


def document(rows, meta: dict, table_path) -> str:
    """The table as a page of docs/, naming the command, the seeds and the commit."""
    first, last = meta["seed_range"]
    lo, hi = SEED_SETS[meta["seeds"]]
    cmd = _command(meta["families"], meta["runs"], meta["seeds"], table_path)
    return (
        "# Held-out terrain campaign\n\n"
        f"Produced by `{cmd}{_where(meta)}` on commit `{meta['commit']}` (do not edit by hand; "
        "`--from DIR` rebuilds it from a campaign's folder). "
        f"Seed set `{meta['seeds']}` ({lo:,}..{hi:,}; this page: seeds {first:,}..{last:,}, "
        "run i of every family with seed "
        f"{first:,} + i, for the terrain, the sensor noise and the drawn geometry). "
        "The tuning set (1..99,999) is for development; no parameter of the CAS or of the "
        "families is chosen on the evaluation set (1,000,000..1,999,999). The families, their "
        "parameter ranges and why each case is passable: "
        "[terrain_families.md](terrain_families.md); the specs: `config/campaigns/`. "
        + _config_note(meta) + ", `sensor_profile: realistic`, a random current of up to "
        "0.25 m/s per axis, start heading within 10 deg of the route).\n\n"
        + table(rows)
        + "\nColumns: *strict successes* by `auvsil.sweep.success`; *contacts* runs that touched "
        "bottom, ice or surface; *inside critical* runs with any time closer than the critical "
        "distance (10 m) to anything; least clearances are the least over the family's runs of "
        "`min_clearance_bottom_m` and `min_clearance_ice_m` (\"-\": no ice); reflexive and "
        "edge-follow counts are CAS mode entries per run; *path / route* the mean "
        "`path_length_horizontal_m` over the route's length (legs from the start through the "
        "waypoints); *runs with a waypoint skipped* runs in which the CAS declared a waypoint "
        "unreachable (ch. 13 or the progress monitor; a skipped last waypoint ends the mission "
        "as completed, though every case is passable); *mean progress escalations* "
        "`cas_progress_escalations` per run; *failure reasons* the run's `stop_reason` "
        "(`max_time_s`: the mission did not end in time; a contact's reason) or *inside "
        "critical* for a run that completed but came too close. The failures are the CAS's "
        "as it stands: nothing here was tuned on them.\n")


def _config_note(meta) -> str:
    cfg = meta.get("config_dir")
    if not cfg or Path(cfg).resolve() == (REPO / "config").resolve():
        return "The CAS runs as committed (config/cas/cas.yaml"
    return f"The CAS runs with the config folder `{cfg}` (AUVSIL_CONFIG_DIR, not the repo's"


def _where(meta) -> str:
    if meta.get("scheduler"):
        return " --scheduler ADDRESS"
    return f" --workers {meta['workers']}" if meta.get("workers") else ""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.campaign", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--families", default="all",
                    help=f"comma-separated, or all ({', '.join(terrain.HELDOUT)})")
    ap.add_argument("--runs", type=int, default=3, help="runs per family (default 3)")
    ap.add_argument("--seeds", choices=sorted(SEED_SETS), default="tuning",
                    help="tuning: 1..99999 (development); evaluation: 1000000.. (the docs)")
    ap.add_argument("--workers", type=int, default=2, help="parallel runs (default 2)")
    ap.add_argument("--scheduler", help="Dask scheduler address (tcp://host:8786)")
    ap.add_argument("--out", help="campaign folder (default runs/campaigns/TIME)")
    ap.add_argument("--table", help="write the table as a Markdown page here")
    ap.add_argument("--from", dest="from_dir", help="no runs: the table of this campaign folder")
    ap.add_argument("--keep-logs", action="store_true",
                    help="keep each run's run.lcmlog (deleted once scored)")
    ap.add_argument("--quiet", action="store_true", help="no progress")
    a = ap.parse_args(argv)
    if a.from_dir:
        try:
            meta = json.loads((Path(a.from_dir) / "campaign.json").read_text())
        except (OSError, ValueError) as e:
            ap.error(f"--from {a.from_dir}: no campaign.json there ({e})")
        names = meta["families"] if a.families == "all" else a.families.split(",")
        missing = [n for n in names if not (Path(a.from_dir) / n / "summary.json").exists()]
        if missing:
            ap.error(f"--from {a.from_dir}: no results of {', '.join(missing)}")
        if names != meta["families"]:
            meta = dict(meta, families=names)
        rows = rows_from(a.from_dir, names)
    else:
        names = families() if a.families == "all" else a.families.split(",")
        unknown = [n for n in names if n not in families()]
        if unknown:
            ap.error(f"unknown families {unknown} (with a spec in config/campaigns: "
                     f"{', '.join(families())})")
        if a.workers < 1:
            ap.error("--workers must be >= 1")
        try:
            rows, out = campaign(names, a.runs, a.seeds, a.workers, a.scheduler, a.out,
                                 a.keep_logs, progress=not a.quiet)
        except SpecError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        meta = json.loads((out / "campaign.json").read_text())
        print(f"campaign folder: {out}", file=sys.stderr)
    print(table(rows), end="")
    if a.table:
        Path(a.table).write_text(document(rows, meta, a.table))
    return 0 if all(r["strict_success"] == r["runs"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
