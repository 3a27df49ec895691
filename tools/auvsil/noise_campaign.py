"""Sonar-noise campaign: the thesis scenarios under seeded range noise and dropouts,
counted strictly (completed, no contact, never inside the critical distance).

    python -m auvsil.noise_campaign [--level fls|mild|realistic|config] [--seeds N]
                                    [--first-seed K] [--from DIR]
                                    [--scenarios a,b] [--workers 2] [--out DIR]
                                    [--table FILE]

Levels (the scenario's ``sensor_profile``, applied to every sonar;
sensors/src/sonar_config.cpp defines them):
  fls   range sigma 0.1 m + 0.5 % of range, 5 % dropouts (FLS-class, issue 11's stress level)
  mild  range sigma 0.05 m + 0.2 % of range, 1 % dropouts
  realistic  mild, plus echoes lost beyond 80 deg incidence and 0.2 % ghost echoes (the
        typical figures in config/sensors/sonar.yaml)
  config  config/sensors/sonar.yaml as it is

Each scenario runs N times, run i with the scenario seed
``auvsil.sweep.run_seed(K, i)`` (the seed draws the noise), through ``auvsil.sweep``
(runner host, the memq lockstep host); a Markdown table of
outcomes per scenario is printed, and written to FILE with ``--table``. Exit 0 when every
run succeeded strictly, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import yaml

from .sweep import run_sweep

REPO = Path(__file__).resolve().parents[2]
THESIS = ("rugged_terrain", "rugged_islet", "extreme_terrain", "vertical_obstacle", "level_ice",
          "varying_ice", "waypoint_in_obstacle")
LEVELS = {
    "fls": {"enabled": True, "range_sigma_m": 0.1, "range_sigma_fraction": 0.005,
            "dropout_probability": 0.05},
    "mild": {"enabled": True, "range_sigma_m": 0.05, "range_sigma_fraction": 0.002,
             "dropout_probability": 0.01},
    "realistic": {"enabled": True, "range_sigma_m": 0.05, "range_sigma_fraction": 0.002,
                  "dropout_probability": 0.01, "grazing_dropout_deg": 80.0,
                  "spurious_probability": 0.002},
}


def strict(run: dict) -> bool:
    m = run.get("metrics") or {}
    return (run.get("status") == "ok" and bool(m.get("completed")) and not m.get("collided")
            and (m.get("critical_violation_s") or 0.0) == 0.0)


def campaign(level="fls", seeds=10, first_seed=1, scenarios=THESIS, workers=2, out=None):
    out = Path(out or tempfile.mkdtemp(prefix="noise_campaign_")).absolute()
    out.mkdir(parents=True, exist_ok=True)
    for name in scenarios:
        spec = {"name": f"noise_{level}_{name}",
                "scenario": str(REPO / "config" / "scenarios" / f"{name}.yaml"),
                "runs": seeds, "seed": first_seed, "workers": workers, "runner": "host",
                "vary": {"seed": "run_seed", "sensor_profile": {"value": level}}}
        path = out / f"{name}.yaml"
        path.write_text(yaml.safe_dump(spec, sort_keys=False))
        run_sweep(path, out=out / name, workers=workers, progress=False)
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
            "failed_seeds": [r.get("seed") for r, good in zip(runs, ok, strict=True) if not good],
        })
    return rows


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


def table(rows, level) -> str:
    lines = [f"Sonar noise `{level}`: {describe(level_noise(level))}.", "",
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


def document(rows, level, seeds, table_path) -> str:
    """The table as a page of docs/, saying the command that made it."""
    cmd = (f"`.venv/bin/python -m auvsil.noise_campaign --level {level} --seeds {seeds} "
           f"--table {table_path}`")
    return (f"# Sonar-noise campaign: `{level}`\n\nProduced by {cmd} (about 8 minutes on two "
            "cores; do not edit by hand; `--from DIR` rebuilds it from a campaign's folder). "
            "Faults and sensing: [faults.md](faults.md); how the CAS copes with noisy ranges: "
            "[cas.md](cas.md).\n\n" + table(rows, level))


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
    ap.add_argument("--from", dest="from_dir", help="no runs: the table of this campaign folder")
    a = ap.parse_args(argv)
    names = a.scenarios.split(",")
    unknown = [] if a.from_dir else [
        s for s in names if not (REPO / "config" / "scenarios" / f"{s}.yaml").exists()]
    if unknown or a.seeds < 1:
        ap.error(f"unknown scenarios {unknown}" if unknown else "--seeds must be >= 1")
    if a.from_dir:
        rows = rows_from(a.from_dir, names)
    else:
        rows = campaign(a.level, a.seeds, a.first_seed, names, a.workers, a.out)
    text = table(rows, a.level)
    print(text, end="")
    if a.table:
        Path(a.table).write_text(document(rows, a.level, a.seeds, a.table))
    return 0 if all(r["strict_success"] == r["runs"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
