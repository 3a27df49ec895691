"""Acceptance: the thesis's collision-avoidance scenarios (chapter 11), closed loop through
the real processes (tools/sil.sh run), scored from the log, with the modes the thesis
reports. The sonar is the default one, realistic (range noise, dropouts, grazing losses and
ghosts, config/sensors/sonar.yaml); `sensor_profile: ideal` (the thesis's noise-free sonar)
is run where the thesis states a figure. Each run folder keeps its plots (top view coloured
by mode, lateral profile with reflexive/edge-follower marks) under
build/acceptance/<scenario>/."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from auvsil.logs import read_log
from conftest import BUILD, REPO

SIL = REPO / "tools" / "sil.sh"
OUT = BUILD / "acceptance"
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1"}
MODE_REFLEXIVE, MODE_DEPTH_LIMIT, MODE_EDGE_FOLLOW = 2, 3, 4


def variant(scenario: str, suffix: str, **keys) -> Path:
    """The scenario with top-level keys replaced (terrain paths made absolute)."""
    src = REPO / "config" / "scenarios" / f"{scenario}.yaml"
    doc = yaml.safe_load(src.read_text())
    for k, v in doc["terrain"].items():
        doc["terrain"][k] = str((src.parent / v).resolve())
    doc.update(keys)
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"{scenario}_{suffix}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def ideal(scenario: str) -> Path:
    """The scenario with the thesis's noise-free sonar."""
    return variant(scenario, "ideal", sensor_profile="ideal")


def run(scenario: str | Path, *extra: str, name: str | None = None):
    path = scenario if isinstance(scenario, Path) else \
        REPO / "config" / "scenarios" / f"{scenario}.yaml"
    out = OUT / (name or path.stem)
    res = subprocess.run([str(SIL), "run", str(path), "--out", str(out), *extra],
                         capture_output=True, text=True, timeout=900, env=ENV)
    assert res.returncode == 0, res.stdout + res.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    return out, metrics, read_log(out / "run.lcmlog")


def assert_safe_and_complete(m):
    assert m["completed"], m["stop_reason"]
    assert not m["collided"]
    assert m["critical_violation_s"] == 0.0, m["critical_violation_s"]
    assert m["min_clearance_m"] >= 10.0


def modes_in_order(log) -> list[int]:
    mode = log["CAS_STATUS"].mode
    changes = np.flatnonzero(np.diff(mode) != 0) + 1
    return [int(mode[0])] + [int(mode[i]) for i in changes]


def assert_plots(out):
    for png in ("top.png", "lateral.png", "timeseries.png"):
        assert (out / png).stat().st_size > 10_000, png
    assert (out / "report.html").exists()


def accept(scenario: str | Path):
    """Runs a scenario with the CAS: safe, complete and plotted; returns its metrics and log."""
    out, m, log = run(scenario)
    assert_safe_and_complete(m)
    assert_plots(out)
    # The default sonar is the realistic one: returns were lost to noise and ghosts seen.
    noisy = not (isinstance(scenario, Path) and scenario.stem.endswith("_ideal"))
    assert (m["sonar_noise_dropouts"] > 100 and m["sonar_spurious_echoes"] > 10) == noisy, m
    return m, log


def test_rugged_terrain_reflexive_avoidance():
    m, _ = accept("rugged_terrain")
    assert m["reflexive_count"] >= 1


def test_rugged_terrain_without_cas_breaks_the_critical_distance():
    _, m, _ = run("rugged_terrain", "--no-cas", "--no-plots", name="rugged_terrain_no_cas")
    assert m["collided"] or m["critical_violation_s"] > 0.0


def test_rugged_islet_reflexive_then_depth_limit_and_edge_follower():
    m, log = accept("rugged_islet")
    assert m["reflexive_count"] >= 1 and m["edge_follow_count"] >= 1
    order = modes_in_order(log)
    assert order.index(MODE_REFLEXIVE) < order.index(MODE_EDGE_FOLLOW)
    # The reflexive climb ends at the depth limit (islet above the surface): the edge follower
    # starts there and the depth controller holds it.
    st, truth = log["CAS_STATUS"], log["STATE_TRUTH"]
    ef = np.flatnonzero(st.mode == MODE_EDGE_FOLLOW)
    k = np.searchsorted(truth.utime, st.utime[ef])
    np.testing.assert_allclose(truth.depth_m[k], st.min_depth_m[ef], atol=2.0)


@pytest.mark.parametrize("east_mps", [0.3, -0.3])
def test_rugged_islet_in_a_cross_current_keeps_the_critical_distance(east_mps):
    # The thesis flies still water. A 0.3 m/s current across the route sets the vehicle off
    # the islet while it follows the edge; at the leg change it must not hand the guidance a
    # crossing of the islet's side (it came within 3.9 m).
    path = variant("rugged_islet", f"current_{east_mps:+.1f}",
                   current={"north_mps": 0.0, "east_mps": east_mps})
    _, m, _ = run(path, "--host", "--no-plots")
    assert_safe_and_complete(m)
    assert m["edge_follow_count"] >= 1


def test_extreme_terrain_edge_follows_round_the_bank():
    m, _ = accept("extreme_terrain")
    assert m["edge_follow_count"] >= 1


def test_vertical_obstacle_repeated_reflexive_then_edge_follower():
    m, log = accept("vertical_obstacle")
    assert m["reflexive_count"] >= 2 and m["edge_follow_count"] >= 1
    order = modes_in_order(log)
    assert order.index(MODE_REFLEXIVE) < order.index(MODE_EDGE_FOLLOW)


def ice_depths_in_edge_following(scenario):
    m, log = accept(scenario)
    assert m["edge_follow_count"] >= 1
    st = log["CAS_STATUS"]
    during_ef = (st.ice_detected == 1) & (st.mode == MODE_EDGE_FOLLOW)
    assert during_ef.any()
    return st.ice_depth_m[during_ef]


def test_level_ice_edge_follows_with_the_ice_depth_within_5_cm_with_an_ideal_sonar():
    # Level ice at 30 m draft: every ice depth the CAS settles on is within 5 cm of it (the
    # thesis: 0.1 m).
    np.testing.assert_allclose(ice_depths_in_edge_following(ideal("level_ice")), 30.0,
                               atol=0.05)


def test_level_ice_depth_errs_deep_under_realistic_noise():
    # The deepest ice seen is kept (10.4): noise makes it deeper, never shallower, than the
    # 30 m draft (the safe side), here by at most 1 m.
    depth = ice_depths_in_edge_following("level_ice")
    assert depth.min() >= 30.0 - 0.05 and depth.max() <= 31.0, (depth.min(), depth.max())


def test_varying_ice_edge_follows_at_the_lowest_measured_ice():
    m, log = accept("varying_ice")
    assert m["edge_follow_count"] >= 1
    st = log["CAS_STATUS"]
    ef = (st.mode == MODE_EDGE_FOLLOW) & (st.ice_detected == 1)
    assert ef.any()
    # The depth limit under edge following sits the minimum distance below the deepest
    # ice measured so far (thesis 10.3, 10.4).
    np.testing.assert_allclose(st.min_depth_m[ef] - st.ice_depth_m[ef], 15.0, atol=0.05)


def test_waypoint_inside_the_obstacle_is_skipped_and_the_mission_goes_on():
    m, log = accept("waypoint_in_obstacle")
    assert m["skipped_waypoints"] == [0]
    assert m["final_waypoint_index"] == 1
    st = log["CAS_STATUS"]
    assert (st.skipped_waypoint == 0).any()
    reasons = {str(r) for r in st.reason}
    assert any("waypoint 0 unreachable: inside an obstacle" in r for r in reasons), reasons
    # gnc moved on while the vehicle was still beside the block (rejoined beyond it), not by
    # reaching the waypoint's circle of acceptance.
    g = log["GUIDANCE"]
    first = np.flatnonzero(g.waypoint_index == 1)[0]
    assert g.distance_to_waypoint_m[first - 1] > 50.0


THESIS = ["rugged_terrain", "rugged_islet", "extreme_terrain", "vertical_obstacle", "level_ice",
          "varying_ice", "waypoint_in_obstacle"]


@pytest.mark.parametrize("scenario", THESIS)
def test_thesis_scenarios_pass_with_the_plant_off_the_design_model(scenario):
    # The plant's mass and inertia, added mass, damping and fin lift each off by up to 20 %
    # (seeded) while gnc and the CAS keep designing on the nominal model.
    path = variant(scenario, "model_error", model_error={"fraction": 0.2, "seed": 11})
    out, m, _ = run(path, "--host", "--no-plots")
    assert_safe_and_complete(m)
    assert "model error up to 20 %" in (out / "logs" / "host.log").read_text()
