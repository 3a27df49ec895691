"""The CAS's progress monitor in closed loop (docs/cas.md "Progress monitor", issue 14): a
held-out case whose CAS circled or wandered before the monitor now ends in a declared
outcome inside the terrain grid. Real processes in one (``tools/sil.sh run --host``), the
terrain from a family generator (auvsil.terrain) with a tuning seed (1..99,999; never an
evaluation seed)."""

from __future__ import annotations

import copy
import json
import os
import subprocess

import yaml
from auvsil import campaign
from auvsil.scenario import expand_generator
from conftest import BUILD, REPO

SIL = REPO / "tools" / "sil.sh"
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1"}
OUT = BUILD / "acceptance"

# Tuning seed and geometry of the case: run 0 of `python -m auvsil.campaign --families
# pressure_ridges --seeds tuning` (the spec's vary block drew these for seed 1). Before the
# monitor its CAS edge followed under the ice in circles short of waypoint 1 for 1,640 s and
# the run ended at max_time_s (1,800 s).
FAMILY = "pressure_ridges"
SEED = 1
DRAWN = {
    "terrain.generator.level_draft_m": 2.981788922156589,
    "terrain.generator.keels": 3,
    "terrain.generator.keel_max_draft_m": 23.50049923462624,
    "terrain.generator.under_keel_m": 15.570303973004487,
    "current.north_mps": 0.007973336809176052,
    "current.east_mps": -0.04357619438053738,
    "start.heading_deg": 1.8029645942225123,
}


def scenario(tmp_path):
    doc = copy.deepcopy(campaign.load_campaign(FAMILY)["scenario"])
    doc["name"] = f"{FAMILY}_progress"
    doc["seed"] = SEED
    gen = doc["terrain"]["generator"]
    gen["seed"] = SEED
    for key, value in DRAWN.items():
        node, *path = key.split(".")
        target = doc[node]
        for k in path[:-1]:
            target = target[k]
        target[path[-1]] = value
    files = expand_generator(gen, tmp_path / "terrain", SEED)  # as auvsil.sweep does
    doc["terrain"] = {"bottom": str(files["bottom"])}
    if files.get("ice"):
        doc["terrain"]["ice"] = str(files["ice"])
    path = tmp_path / f"{FAMILY}_progress.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def test_a_case_that_orbited_now_ends_in_a_declared_outcome_inside_the_grid(tmp_path):
    out = OUT / f"{FAMILY}_progress"
    res = subprocess.run([str(SIL), "run", str(scenario(tmp_path)), "--host", "--no-plots",
                          "--out", str(out)], capture_output=True, text=True, timeout=900,
                         env=ENV)
    assert res.returncode == 0, res.stdout + res.stderr
    m = json.loads((out / "metrics.json").read_text())
    reason = m["stop_reason"] or ""
    assert "left the terrain grid" not in reason, reason
    assert not reason.startswith("max_time_s"), reason
    # A declared outcome: completed (every waypoint reached or declared unreachable), or the
    # monitor's last resort (safe hold, then the mission aborted).
    assert m["completed"] or "aborted by the CAS" in reason, reason
    assert not m["collided"]
    assert m["cas_progress_escalations"] >= 1, m["cas_progress_events"]
    events = m["cas_progress_events"]
    assert events[0]["reason"].startswith("no progress (stage"), events
    if m["completed"]:
        assert m["skipped_waypoints"], m  # it got there by declaring a waypoint unreachable
    # Declared well before max_time_s (1,800 s): the orbit is seen within a few turns.
    assert m["sim_time_s"] < 900, m["sim_time_s"]
    stages = [e["stage"] for e in events]
    assert "skip_waypoint" in stages or "safe_hold" in stages, events
