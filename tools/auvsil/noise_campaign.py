"""Sonar-noise campaign: the thesis scenarios under seeded range noise and dropouts,
counted strictly (completed, no contact, never inside the critical distance).

    python -m auvsil.noise_campaign [--level fls|mild|realistic|config] [--seeds N]
                                    [--first-seed K] [--terrain thesis|heldout] [--from DIR]
                                    [--keep-logs]
                                    [--scenarios a,b] [--workers 2] [--out DIR]
                                    [--table FILE]

Levels (the scenario's ``sensor_profile``, applied to every sonar;
sensors/src/sonar_config.cpp defines them):
  fls   range sigma 0.1 m + 0.5 % of range, 5 % dropouts (FLS-class stress level)
  mild  range sigma 0.05 m + 0.2 % of range, 1 % dropouts
  realistic  mild, plus echoes lost beyond 80 deg incidence and 0.2 % ghost echoes (the
        typical figures in config/sensors/sonar.yaml)
  config  config/sensors/sonar.yaml as it is

Each scenario runs N times, run i with the scenario seed
``auvsil.sweep.run_seed(K, i)`` (the seed draws the noise), through ``auvsil.sweep``
(runner host, the memq lockstep host); a Markdown table of
outcomes per scenario is printed, and written to FILE with ``--table``. Exit 0 when every
run succeeded strictly, 1 otherwise. A run's log is deleted once it is scored (about 200 MB
a run); ``--keep-logs`` keeps them.

``--terrain heldout`` flies each scenario over terrain nobody tuned on: the scenario's
generator family (auvsil.terrain, ``COMMITTED``) with a generator seed drawn per run from
``HELDOUT_SEEDS`` (100..999999; the committed grids use seeds below 100), the rest of the
scenario (start, waypoints, CAS parameters) as it is. Scenarios whose terrain is not a
generated family are refused.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import yaml

from . import gitinfo
from .sweep import run_sweep
from .sweep import success as strict  # the one strict rule (auvsil.sweep.success)
from .terrain import COMMITTED

REPO = Path(__file__).resolve().parents[2]
THESIS = ("rugged_terrain", "rugged_islet", "extreme_terrain", "vertical_obstacle", "level_ice",
          "varying_ice", "waypoint_in_obstacle")
HELDOUT_SEEDS = (100, 999_999)  # terrain generator seeds of --terrain heldout (committed: < 100)
TERRAINS = ("thesis", "heldout")
LEVELS = {
    "fls": {"enabled": True, "range_sigma_m": 0.1, "range_sigma_fraction": 0.005,
            "dropout_probability": 0.05},
    "mild": {"enabled": True, "range_sigma_m": 0.05, "range_sigma_fraction": 0.002,
             "dropout_probability": 0.01},
    "realistic": {"enabled": True, "range_sigma_m": 0.05, "range_sigma_fraction": 0.002,
                  "dropout_probability": 0.01, "grazing_dropout_deg": 80.0,
                  "spurious_probability": 0.002},
}


def campaign(level="fls", seeds=10, first_seed=1, scenarios=THESIS, workers=2, out=None,
             terrain="thesis", keep_logs=False):
    out = Path(out or tempfile.mkdtemp(prefix="noise_campaign_")).absolute()
    out.mkdir(parents=True, exist_ok=True)
    (out / "noise_campaign.json").write_text(json.dumps({"commit": gitinfo.commit()}) + "\n")
    for name in scenarios:
        vary = {"seed": "run_seed", "sensor_profile": {"value": level}}
        if terrain == "heldout":
            vary["terrain.generator"] = {"value": {"family": COMMITTED[name][0]}}
            vary["terrain.generator.seed"] = {"randint": list(HELDOUT_SEEDS)}
        spec = {"name": f"noise_{level}_{name}",
                "scenario": str(REPO / "config" / "scenarios" / f"{name}.yaml"),
                "runs": seeds, "seed": first_seed, "workers": workers, "runner": "host",
                "vary": vary}
        path = out / f"{name}.yaml"
        path.write_text(yaml.safe_dump(spec, sort_keys=False))
        run_sweep(path, out=out / name, workers=workers, progress=False)
        if not keep_logs:  # ~200 MB a run, 20 GB a campaign; the table needs only the metrics
            for log in (out / name / "runs").glob("run_*/run.lcmlog"):
                log.unlink()
    return rows_from(out, scenarios)


def rows_from(out, scenarios=THESIS) -> list[dict]:
    """The table's rows from a campaign's folder (each scenario's sweep summary.json)."""
    rows = []
    for name in scenarios:
        runs = json.loads((Path(out) / name / "summary.json").read_text())["runs"]
        ok = [strict(r) for r in runs]
        ms = [r.get("metrics") or {} for r in runs]
        rows.append({
            "scenario": name, "runs": len(runs), "strict_success": sum(ok),
            "completed": sum(bool(m.get("completed")) for m in ms),
            "contact": sum(bool(m.get("collided")) for m in ms),
            "breach": sum((m.get("critical_violation_s") or 0) > 0 for m in ms),
            "least_clearance_m": min((m.get("min_clearance_m") for m in ms
                                      if m.get("min_clearance_m") is not None), default=None),
            "failed_seeds": [_seed_label(r) for r, good in zip(runs, ok, strict=True)
                             if not good],
        })
    return rows


def _seed_label(run: dict):
    """The run's seed, and its terrain's generator seed when the campaign drew one."""
    t = (run.get("params") or {}).get("terrain.generator.seed")
    return run.get("seed") if t is None else f"{run.get('seed')} (terrain {t})"


def level_noise(level) -> dict:
    """The noise block of a level; `config` is config/sensors/sonar.yaml's (the default)."""
    if level == "config":
        return yaml.safe_load((REPO / "config" / "sensors" / "sonar.yaml").read_text())["noise"]
    return LEVELS[level]


def describe(n) -> str:
    words = [f"range sigma {n['range_sigma_m']} m + {100 * n['range_sigma_fraction']:g} % of "
             f"range", f"{100 * n['dropout_probability']:g} % dropouts"]
    if n.get("grazing_dropout_deg"):
        words.append(f"echoes lost beyond {n['grazing_dropout_deg']:g} deg incidence")
    if n.get("spurious_probability"):
        words.append(f"{100 * n['spurious_probability']:g} % ghost echoes")
    return ", ".join(words)


def table(rows, level, terrain="thesis") -> str:
    where = ("" if terrain == "thesis" else
             f" Terrain held out: each run's grid generated with a seed drawn from "
             f"{HELDOUT_SEEDS[0]}..{HELDOUT_SEEDS[1]} (the committed grids use seeds below 100).")
    lines = [f"Sonar noise `{level}`: {describe(level_noise(level))}.{where}", "",
             "| scenario | runs | strict success | completed | contact | inside critical | "
             "least clearance [m] | seeds that failed |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lc = r["least_clearance_m"]
        lines.append(f"| {r['scenario']} | {r['runs']} | {r['strict_success']} | "
                     f"{r['completed']} | {r['contact']} | {r['breach']} | "
                     f"{'-' if lc is None else f'{lc:.1f}'} | "
                     f"{', '.join(map(str, r['failed_seeds'])) or '-'} |")
    tot = sum(r["runs"] for r in rows)
    good = sum(r["strict_success"] for r in rows)
    lines += ["", f"{good} of {tot} runs succeed strictly (completed, no contact, never inside "
              "the critical distance)."]
    return "\n".join(lines) + "\n"


def document(rows, level, seeds, table_path, terrain="thesis", commit=None) -> str:
    """The table as a page of docs/, saying the command and the commit that made it."""
    commit = commit or gitinfo.commit()
    opt = "" if terrain == "thesis" else f" --terrain {terrain}"
    cmd = (f"`.venv/bin/python -m auvsil.noise_campaign --level {level} --seeds {seeds}{opt} "
           f"--table {table_path}`")
    title = level if terrain == "thesis" else f"{level}, {terrain} terrain"
    return (f"# Sonar-noise campaign: `{title}`\n\nProduced by {cmd} on commit `{commit}` "
            "(about 8 minutes on two cores; do not edit by hand; `--from DIR` rebuilds it from "
            "a campaign's folder). "
            "Faults and sensing: [faults.md](faults.md); how the CAS copes with noisy ranges: "
            "[cas.md](cas.md).\n\n" + table(rows, level, terrain))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.noise_campaign", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--level", choices=sorted([*LEVELS, "config"]), default="fls")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--scenarios", default=",".join(THESIS))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out")
    ap.add_argument("--table")
    ap.add_argument("--terrain", choices=TERRAINS, default="thesis",
                    help="thesis: the committed grids; heldout: new grids of the same family")
    ap.add_argument("--keep-logs", action="store_true",
                    help="keep each run's run.lcmlog (deleted once scored: ~200 MB a run)")
    ap.add_argument("--from", dest="from_dir", help="no runs: the table of this campaign folder")
    a = ap.parse_args(argv)
    held = a.terrain == "heldout"
    if held and a.scenarios == ",".join(THESIS):
        a.scenarios = ",".join(s for s in THESIS if s in COMMITTED)
    names = a.scenarios.split(",")
    unknown = [] if a.from_dir else [
        s for s in names if not (REPO / "config" / "scenarios" / f"{s}.yaml").exists()]
    if unknown or a.seeds < 1:
        ap.error(f"unknown scenarios {unknown}" if unknown else "--seeds must be >= 1")
    not_generated = [s for s in names if held and s not in COMMITTED]
    if not_generated:
        ap.error(f"--terrain heldout: {not_generated} fly no generated terrain family "
                 f"(families: {', '.join(sorted(COMMITTED))})")
    if a.from_dir:
        rows = rows_from(a.from_dir, names)
        out = Path(a.from_dir)
    else:
        out = Path(a.out or tempfile.mkdtemp(prefix="noise_campaign_")).absolute()
        rows = campaign(a.level, a.seeds, a.first_seed, names, a.workers, out, a.terrain,
                        a.keep_logs)
    meta = out / "noise_campaign.json"  # the commit the runs were made on
    commit = json.loads(meta.read_text())["commit"] if meta.exists() else "unknown"
    text = table(rows, a.level, a.terrain)
    print(text, end="")
    if a.table:
        Path(a.table).write_text(document(rows, a.level, a.seeds, a.table, a.terrain, commit))
    return 0 if all(r["strict_success"] == r["runs"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
