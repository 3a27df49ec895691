"""auvsil.metrics on a crafted run log with known answers."""

import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from auvsil import logs, metrics

T = logs.lcm_type
RECV0 = 1_700_000_000_000_000


def mode_at(t):
    if 20.0 <= t < 30.0:
        return 2  # reflexive
    if 40.0 <= t < 45.0:
        return 4  # edge follow
    return 1  # transit


def east_at(t):
    if t < 20.0:
        return 3.0
    if t < 30.0:
        return 50.0
    if t < 55.0:
        return -1.0
    return 100.0


def altitude_at(t):
    if t < 10.0:
        return 22.0
    if t < 20.0:
        return 19.0
    if 30.0 <= t < 40.0:
        return 23.0
    return 20.0


def png_bytes(k):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    img = np.zeros((40, 60))
    img[5 + k % 20: 15 + k % 20, 10:50] = 1.0
    buf = io.BytesIO()
    plt.imsave(buf, img, cmap="copper", format="png")
    return buf.getvalue()


def craft_run(path, cas=True, images=True, duration_s=60.0, wall_s=30.0,
              stop_reason="mission complete"):
    """A 60 s run north along one leg (0,0)->(300,0) at 2 m/s, depth 50 m.

    CAS: reflexive 20-30 s, edge follow 40-45 s; mission complete from 55 s.
    AUTOPILOT_REF: vertical PITCH 5-10 s, min depth 100 m (depth-limited) 15-20 s.
    Clearance: min 25 m, 8 m during 12-14 s, 4.5 m at 13 s, bottom contact at 50 s.
    """
    ev = []
    ticks = int(round(duration_s * 50))
    scale = wall_s / (duration_s - 0.02)

    def put(ch, m, ut):
        m.utime = ut
        ev.append((ch, m, RECV0 + int(ut * scale)))

    for k in range(ticks):
        ut = k * 20000
        t = ut * 1e-6
        clk = T("sim_clock_t")()
        clk.tick, clk.tick_period_us = k, 20000
        put("SIM_CLOCK", clk, ut)
        s = T("vehicle_state_t")()
        s.north_m, s.east_m, s.depth_m = 2.0 * t, east_at(t), 50.0
        s.yaw_rad, s.pitch_rad, s.u_mps = 0.0, 0.01 * math.sin(t), 2.0
        s.fin_rad = [0.01, -0.01, 0.02 * math.sin(t), -0.02 * math.sin(t)]
        put("STATE_TRUTH", s, ut)
        if k % 5 == 0:
            g = T("guidance_t")()
            g.waypoint_index, g.n_waypoints = 0, 1
            g.leg_start_north_m, g.leg_start_east_m = 0.0, 0.0
            g.leg_end_north_m, g.leg_end_east_m = 300.0, 0.0
            g.cross_track_m = east_at(t)
            g.altitude_ref_m, g.altitude_m = 20.0, altitude_at(t)
            g.mission_complete = 1 if t >= 55.0 else 0
            put("GUIDANCE", g, ut)
            c = T("clearance_t")()
            c.altitude_m = altitude_at(t)
            c.bottom_m = c.min_m = 8.0 if 12.0 <= t < 14.0 else 25.0
            if k == 13 * 50:
                c.bottom_m = c.min_m = 4.5
            c.ice_m = c.surface_m = 49.0
            c.contact = 1 if k == 50 * 50 else 0
            put("CLEARANCE_TRUTH", c, ut)
            if cas:
                st = T("cas_status_t")()
                st.mode = mode_at(t)
                st.mode_name = metrics.MODE_NAMES[st.mode]
                st.critical_distance_m = 10.0
                st.reflexive_count = 1 if t >= 20.0 else 0
                st.edge_follow_count = 1 if t >= 40.0 else 0
                st.skipped_waypoint = -1
                put("CAS_STATUS", st, ut)
                r = T("autopilot_ref_t")()
                r.vertical_mode = 1 if 5.0 <= t < 10.0 else 0
                r.min_depth_m = 100.0 if 15.0 <= t < 20.0 else 0.0
                put("AUTOPILOT_REF", r, ut)
        if images and k % 10 == 0 and k < 1000:
            im = T("sonar_image_t")()
            im.encoding, im.data = "png", png_bytes(k // 10)
            im.n_bytes = len(im.data)
            im.max_range_m = 50.0
            put("FLS_IMAGE", im, ut)
    stop = T("sim_clock_t")()
    stop.command, stop.reason, stop.tick = 1, stop_reason, ticks
    put("SIM_CLOCK", stop, (ticks - 1) * 20000)
    return logs.write_log(path, ev)


@pytest.fixture(scope="module")
def run_log(tmp_path_factory):
    return craft_run(tmp_path_factory.mktemp("run") / "run.lcmlog")


def test_known_answers(run_log):
    m = metrics.compute_metrics(run_log)
    for k in metrics.DESIGN_KEYS:
        assert k in m
    assert m["scenario"] == run_log.parent.name
    assert m["completed"] is True
    assert m["collided"] is True and m["contact"] == "bottom"
    assert m["first_contact_s"] == pytest.approx(50.0)
    assert m["min_clearance_m"] == pytest.approx(4.5)
    assert m["min_clearance_t_s"] == pytest.approx(13.0)
    assert m["critical_violation_s"] == pytest.approx(2.0)
    # xte: 20 s at +3 m, 20 s at -1 m (transit on the leg); reflexive, edge follow and
    # after mission complete excluded
    assert m["xte_rms_m"] == pytest.approx(math.sqrt(5.0))
    assert m["xte_max_m"] == pytest.approx(3.0)
    assert m["xte_time_s"] == pytest.approx(40.0)
    # altitude: 5 s at +2, 5 s at -1, 10 s at +3, 10 s at 0
    assert m["altitude_error_rms_m"] == pytest.approx(math.sqrt(1150 / 300))
    assert m["altitude_time_s"] == pytest.approx(30.0)
    assert m["altitude_error_max_m"] == pytest.approx(3.0)
    straight = 2996 * 0.04
    jumps = sum(math.hypot(0.04, d) for d in (47.0, 51.0, 101.0))
    assert m["path_length_m"] == pytest.approx(straight + jumps)
    assert m["sim_time_s"] == pytest.approx(59.98)
    assert m["wall_time_s"] == pytest.approx(30.0, abs=1e-5)
    assert m["rt_factor"] == pytest.approx(59.98 / 30.0, rel=1e-6)
    modes = m["cas_mode_time_s"]
    assert modes["reflexive"] == pytest.approx(10.0)
    assert modes["edge_follow"] == pytest.approx(5.0)
    assert modes["transit"] == pytest.approx(44.98)
    assert modes["depth_limit"] == 0.0
    assert m["reflexive_count"] == 1 and m["edge_follow_count"] == 1
    assert m["stop_reason"] == "mission complete"
    assert m["critical_distance_m"] == 10.0


def test_no_cas_counts_every_leg_sample(tmp_path):
    p = craft_run(tmp_path / "nocas.lcmlog", cas=False, images=False)
    m = metrics.compute_metrics(p, wall_time_s=12.5)
    assert m["scenario"] == "nocas"
    # 20 s at 3, 10 s at 50, 25 s at -1 (until complete at 55 s)
    want = math.sqrt((20 * 9 + 10 * 2500 + 25 * 1) / 55)
    assert m["xte_rms_m"] == pytest.approx(want)
    assert m["xte_max_m"] == pytest.approx(50.0)
    assert m["wall_time_s"] == 12.5
    assert m["reflexive_count"] == 0
    assert all(v == 0.0 for v in m["cas_mode_time_s"].values())


def test_scenario_critical_distance_and_name(tmp_path, run_log):
    from auvsil.scenario import parse_scenario

    (tmp_path / "b.asc").write_text("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\n"
                                    "cellsize 10\n-100 -100\n-100 -100\n")
    sc = parse_scenario({"name": "legs", "terrain": {"bottom": "b.asc"},
                         "start": {"north_m": 0, "east_m": 0, "depth_m": 50},
                         "waypoints": [{"north_m": 300, "east_m": 0, "altitude_m": 20}],
                         "cas": {"critical_distance_m": 30.0}}, tmp_path / "s.yaml")
    m = metrics.compute_metrics(run_log, scenario=sc)
    assert m["scenario"] == "legs"
    assert m["critical_violation_s"] == pytest.approx(60.0 - 0.02)  # always below 30 m


def test_a_run_the_plant_ended_on_contact_counts_as_collided(tmp_path):
    # A 10 s run has no contact in its clearance messages (the crafted contact is at 50 s);
    # the stop reason alone says the plant ended it on contact.
    clean = metrics.compute_metrics(craft_run(tmp_path / "a.lcmlog", images=False,
                                              duration_s=10.0, stop_reason="timeout"))
    assert clean["collided"] is False
    hit = metrics.compute_metrics(craft_run(tmp_path / "b.lcmlog", images=False, duration_s=10.0,
                                            stop_reason="plant: collided with bottom"))
    assert hit["collided"] is True and hit["stop_reason"] == "plant: collided with bottom"


def test_truncated_log_still_scores(tmp_path):
    p = craft_run(tmp_path / "run.lcmlog", images=False, duration_s=10.0)
    raw = p.read_bytes()
    p.write_bytes(raw[:-5])
    m = metrics.compute_metrics(p)
    assert m["log_truncated"] is True
    assert m["sim_time_s"] == pytest.approx(9.98)
    assert m["completed"] is False


def test_empty_log(tmp_path):
    p = tmp_path / "run.lcmlog"
    p.write_bytes(b"")
    m = metrics.compute_metrics(p)
    assert m["completed"] is False and m["min_clearance_m"] is None and m["xte_rms_m"] is None
    json.loads(metrics.to_json(m))


def test_cross_track_sign():
    # eastbound leg: a point north of it is to port (negative)
    assert metrics.cross_track(5.0, 50.0, 0.0, 0.0, 0.0, 100.0) == pytest.approx(-5.0)
    assert metrics.cross_track(-5.0, 50.0, 0.0, 0.0, 0.0, 100.0) == pytest.approx(5.0)


def test_report_cli_prints_json(run_log):
    out = subprocess.run([sys.executable, "-m", "auvsil.report", str(run_log)],
                         capture_output=True, text=True, check=True, timeout=60)
    m = json.loads(out.stdout)
    assert m["min_clearance_m"] == pytest.approx(4.5)
    assert set(metrics.DESIGN_KEYS) <= set(m)


def test_report_cli_bad_log(tmp_path):
    p = tmp_path / "x.lcmlog"
    p.write_bytes(b"garbage" * 10)
    out = subprocess.run([sys.executable, "-m", "auvsil.report", str(p)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode != 0 and "not an LCM log" in out.stderr
