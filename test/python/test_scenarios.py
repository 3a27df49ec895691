"""Acceptance: the thesis's collision-avoidance scenarios (chapter 11), closed loop through
the real processes (tools/sil.sh run), scored from the log, with the modes the thesis
reports. Each run folder keeps its plots (top view coloured by mode, lateral profile with
reflexive/edge-follower marks) under build/acceptance/<scenario>/."""

from __future__ import annotations

import json
import os
import subprocess

import numpy as np
from auvsil.logs import read_log
from conftest import BUILD, REPO

SIL = REPO / "tools" / "sil.sh"
OUT = BUILD / "acceptance"
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1"}
MODE_REFLEXIVE, MODE_DEPTH_LIMIT, MODE_EDGE_FOLLOW = 2, 3, 4


def run(scenario: str, *extra: str, name: str | None = None):
    out = OUT / (name or scenario)
    res = subprocess.run([str(SIL), "run", str(REPO / "config" / "scenarios" / f"{scenario}.yaml"),
                          "--out", str(out), *extra], capture_output=True, text=True,
                         timeout=900, env=ENV)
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


def accept(scenario: str):
    """Runs a scenario with the CAS: safe, complete and plotted; returns its metrics and log."""
    out, m, log = run(scenario)
    assert_safe_and_complete(m)
    assert_plots(out)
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


def test_extreme_terrain_edge_follows_round_the_bank():
    m, _ = accept("extreme_terrain")
    assert m["edge_follow_count"] >= 1


def test_vertical_obstacle_repeated_reflexive_then_edge_follower():
    m, log = accept("vertical_obstacle")
    assert m["reflexive_count"] >= 2 and m["edge_follow_count"] >= 1
    order = modes_in_order(log)
    assert order.index(MODE_REFLEXIVE) < order.index(MODE_EDGE_FOLLOW)


def test_level_ice_edge_follows_with_the_ice_depth_within_5_cm():
    m, log = accept("level_ice")
    assert m["edge_follow_count"] >= 1
    st = log["CAS_STATUS"]
    detected = st.ice_detected == 1
    assert detected.any()
    # Level ice at 30 m draft: every ice depth the CAS settles on is within 5 cm of it.
    during_ef = detected & (st.mode == MODE_EDGE_FOLLOW)
    assert during_ef.any()
    np.testing.assert_allclose(st.ice_depth_m[during_ef], 30.0, atol=0.05)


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
