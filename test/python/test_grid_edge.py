"""Leaving the terrain grid: beyond its edge the world would be invented (edge values
extended for ever), so the plant ends the run there and the run is a failure, unless the
scenario's terrain.outside says what lies beyond the grid."""

from __future__ import annotations

import json
import os
import subprocess

import yaml
from conftest import REPO

SIL = REPO / "tools" / "sil.sh"
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1"}
FLAT = REPO / "config" / "scenarios" / "terrain" / "flat_150m.asc"  # north/east -300 .. 700 m


def _scenario(tmp_path, **terrain_extra):
    # Starts 10 m inside the north edge heading north, with the waypoint behind: the turn
    # back carries the vehicle over the edge.
    doc = {"name": "grid_edge", "terrain": {"bottom": str(FLAT), **terrain_extra},
           "start": {"north_m": 690.0, "east_m": 0.0, "depth_m": 125.0, "heading_deg": 0.0,
                     "speed_mps": 2.05},
           "waypoints": [{"north_m": 450.0, "east_m": 0.0, "altitude_m": 20.0}],
           "cas": {"enabled": True, "critical_distance_m": 10.0}, "max_time_s": 400, "seed": 1}
    path = tmp_path / "grid_edge.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def _run(tmp_path, scenario, name):
    out = tmp_path / name
    res = subprocess.run([str(SIL), "run", str(scenario), "--host", "--no-plots", "--out",
                          str(out)], capture_output=True, text=True, timeout=300, env=ENV)
    return res, out


def test_a_vehicle_leaving_the_grid_ends_the_run_as_a_failure(tmp_path):
    res, out = _run(tmp_path, _scenario(tmp_path), "off")
    m = json.loads((out / "metrics.json").read_text())
    assert m["stop_reason"].startswith("left the terrain grid at north 70"), m["stop_reason"]
    assert m["completed"] is False
    assert m["sim_time_s"] < 60  # at the edge, not after minutes over invented terrain
    assert res.returncode == 0, res.stderr  # the run finished (design.md "Commands"); it failed
    assert "left the terrain grid" in (out / "logs" / "host.log").read_text()


def test_terrain_outside_lets_the_vehicle_fly_beyond_the_grid(tmp_path):
    res, out = _run(tmp_path, _scenario(tmp_path, outside=-150.0), "outside")
    m = json.loads((out / "metrics.json").read_text())
    assert res.returncode == 0, res.stderr
    assert m["completed"] is True and m["stop_reason"] == "mission complete"
