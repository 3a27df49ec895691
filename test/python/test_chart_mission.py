"""Missions in latitude and longitude (scenario ``origin``, ``lat_deg``/``lon_deg``), CSV
missions, and the real chart flown closed loop with the CAS (config/scenarios/salish_chart.yaml
over matplotlib's topography and bathymetry sample, docs/charts.md)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pyproj
import pytest
import yaml
from auvsil.charts import LocalFrame
from auvsil.grid import read_asc
from auvsil.scenario import (
    ScenarioError,
    load_scenario,
    mission_from_csv,
    parse_scenario,
    resolve_scenario,
)
from conftest import BIN, REPO

SCENARIO = REPO / "config" / "scenarios" / "salish_chart.yaml"
GEOD = pyproj.Geod(ellps="WGS84")


def geodesic_ne(lat0, lon0, lat, lon):
    az, _, d = GEOD.inv(lon0, lat0, lon, lat)
    return d * np.cos(np.radians(az)), d * np.sin(np.radians(az))


def test_geographic_positions_resolve_to_the_charts_frame():
    sc = load_scenario(SCENARIO)
    raw = yaml.safe_load(SCENARIO.read_text())
    lat0, lon0 = raw["origin"]["lat_deg"], raw["origin"]["lon_deg"]
    assert sc.origin == (lat0, lon0)
    for got, given in ((sc.start, raw["start"]), (sc.waypoints[0], raw["waypoints"][0])):
        n, e = geodesic_ne(lat0, lon0, given["lat_deg"], given["lon_deg"])
        # Transverse Mercator at 1.5 km from its centre: within centimetres of the geodesic.
        assert abs(got.north_m - n) < 0.05 and abs(got.east_m - e) < 0.05
    # The start sits 21 m over the imported chart's bottom, as the scenario says.
    bottom = read_asc(sc.terrain.bottom)
    assert abs(-bottom.sample(sc.start.north_m, sc.start.east_m) - sc.start.depth_m - 21.4) < 0.5


def test_geographic_positions_need_an_origin_and_one_form(tmp_path):
    base = {"terrain": {"bottom": str(REPO / "config/scenarios/terrain/flat_150m.asc")},
            "start": {"lat_deg": 60.0, "lon_deg": 5.0, "depth_m": 100},
            "waypoints": [{"north_m": 100.0, "east_m": 0.0, "altitude_m": 20}]}
    with pytest.raises(ScenarioError, match=r"start.lat_deg: .*origin"):
        parse_scenario(base, tmp_path / "s.yaml")
    both = {**base, "origin": {"lat_deg": 60.0, "lon_deg": 5.0},
            "start": {"lat_deg": 60.0, "lon_deg": 5.0, "north_m": 0.0, "depth_m": 100}}
    with pytest.raises(ScenarioError, match=r"start.north_m: give north_m/east_m or lat_deg"):
        parse_scenario(both, tmp_path / "s.yaml")
    bad = {**base, "origin": {"lat_deg": 95.0, "lon_deg": 5.0}}
    with pytest.raises(ScenarioError, match=r"origin.lat_deg: 95 out of range"):
        parse_scenario(bad, tmp_path / "s.yaml")


def sonar(*args):
    return subprocess.run([str(BIN / "auvsil_sonar"), *args], capture_output=True, text=True)


@pytest.mark.skipif(not (BIN / "auvsil_sonar").exists(), reason="auvsil_sonar not built")
def test_nodes_read_the_resolved_copy_and_refuse_the_geographic_one(tmp_path):
    res = sonar("--scenario", str(SCENARIO), "--pose", "0,0,100,0,0,0", "--json")
    assert res.returncode != 0
    assert "start.lat_deg" in res.stderr and "auvsil.scenario resolve" in res.stderr
    out = resolve_scenario(SCENARIO, tmp_path / "run" / "scenario.yaml")
    data = yaml.safe_load(out.read_text())
    assert "lat_deg" not in data["start"] and data["origin"]["lat_deg"] == 48.2389
    assert os.path.isabs(data["terrain"]["bottom"])
    sc = load_scenario(out)
    st = sc.start
    res = sonar("--scenario", str(out), "--pose", f"{st.north_m},{st.east_m},{st.depth_m},0,0,0",
                "--json")
    assert res.returncode == 0, res.stderr
    # The C++ world reads the imported chart at the resolved position: 21.4 m of water under
    # the start (the vertical altimeter sits 0.375 m below the vehicle's origin).
    assert json.loads(res.stdout)["vertical_altimeter_m"] == pytest.approx(21.4 - 0.375, abs=0.5)


def test_csv_missions_with_altitude_or_depth(tmp_path):
    frame = LocalFrame(48.2389, -125.7833)
    pts = [(-400.0, 1500.0), (0.0, 1000.0)]
    lines = ["latitude,longitude,altitude_m"]
    for n, e in pts:
        la, lo = frame.to_geographic(n, e)
        lines.append(f"{float(la):.7f},{float(lo):.7f},25")
    (tmp_path / "alt.csv").write_text("\n".join(lines) + "\n")
    wps = mission_from_csv(tmp_path / "alt.csv")
    assert [w["altitude_m"] for w in wps] == [25.0, 25.0]
    bottom_file = REPO / "config/scenarios/terrain/salish_strait_bottom.asc"
    bottom = read_asc(bottom_file)
    depths = [-bottom.sample(n, e) - 30.0 for n, e in pts]  # 30 m over the bottom
    lines = ["lat,lon,depth_m"]
    for (n, e), d in zip(pts, depths, strict=True):
        la, lo = frame.to_geographic(n, e)
        lines.append(f"{float(la):.7f},{float(lo):.7f},{float(d):.2f}")
    (tmp_path / "depth.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(ScenarioError, match="needs the bottom grid and the origin"):
        mission_from_csv(tmp_path / "depth.csv")
    wps = mission_from_csv(tmp_path / "depth.csv", bottom_file, (48.2389, -125.7833))
    assert [w["altitude_m"] for w in wps] == pytest.approx([30.0, 30.0], abs=0.02)
    # The CLI prints scenario waypoints; the result plugs into a scenario with the origin.
    env = {**os.environ, "PYTHONPATH": str(REPO / "tools")}
    r = subprocess.run([sys.executable, "-m", "auvsil.scenario", "mission-csv",
                        str(tmp_path / "alt.csv")], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    doc = yaml.safe_load(r.stdout)
    sc = parse_scenario({"origin": {"lat_deg": 48.2389, "lon_deg": -125.7833},
                         "terrain": {"bottom": str(bottom_file)},
                         "start": {"north_m": -500.0, "east_m": 1600.0, "depth_m": 380.0},
                         **doc}, tmp_path / "m.yaml")
    assert [(round(w.north_m, 2), round(w.east_m, 2)) for w in sc.waypoints] == pts
    (tmp_path / "bad.csv").write_text("lat,lon,altitude_m\n48.2,-125.7,25\n48.2,x,25\n")
    r = subprocess.run([sys.executable, "-m", "auvsil.scenario", "mission-csv",
                        str(tmp_path / "bad.csv")], capture_output=True, text=True, env=env)
    assert r.returncode == 2 and "bad.csv:3: not a number" in r.stderr
    (tmp_path / "high.csv").write_text("lat,lon,altitude_m\n48.2,-125.7,500\n")
    with pytest.raises(ScenarioError, match=r"high.csv:2: altitude 500.0 m outside \[1, 200\]"):
        mission_from_csv(tmp_path / "high.csv")


@pytest.mark.skipif(not (BIN / "auvsil_host").exists(), reason="auvsil_host not built")
def test_real_chart_flown_with_the_cas(tmp_path):
    out = tmp_path / "run"
    env = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1"}
    res = subprocess.run([str(REPO / "tools" / "sil.sh"), "run", str(SCENARIO), "--host",
                          "--out", str(out)], capture_output=True, text=True, timeout=600,
                         env=env)
    assert res.returncode == 0, res.stdout + res.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["completed"] and not m["collided"], m["stop_reason"]
    assert m["critical_violation_s"] == 0.0 and m["min_clearance_m"] > 12.0
    assert m["origin"]["lat_deg"] == 48.2389 and m["origin"]["lon_deg"] == -125.7833
    assert "+proj=tmerc" in m["origin"]["frame"]
    # 20 m over the real slope (441 m to 313 m of water): the bottom follower tracks it.
    assert m["altitude_error_rms_m"] < 2.0
    assert (out / "scenario.yaml").exists()  # the metric copy the nodes flew
    from auvsil.logs import read_log

    log = read_log(out / "run.lcmlog")
    assert len(log["CAS_STATUS"]) > 100  # the CAS ran the whole way
    from auvsil.run_info import read_run_info

    info = read_run_info(log)  # the memq host publishes RUN_INFO too, every 10 s
    assert info.origin == (48.2389, -125.7833) and m["origin"] == info.origin_dict()
    assert info.n_messages == int(log["STATE_TRUTH"].t_s[-1] // 10) + 1
    truth = log["STATE_TRUTH"]
    assert truth.depth_m.max() - truth.depth_m.min() > 90.0  # it climbed with the bottom
    assert (out / "report.html").exists()


@pytest.mark.skipif(not (BIN / "auvsil_host").exists(), reason="auvsil_host not built")
def test_sil_refuses_a_geographic_scenario_without_origin(tmp_path):
    data = yaml.safe_load(SCENARIO.read_text())
    del data["origin"]
    data["terrain"]["bottom"] = str(REPO / "config/scenarios/terrain/salish_strait_bottom.asc")
    bad = tmp_path / "no_origin.yaml"
    bad.write_text(yaml.safe_dump(data))
    env = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1"}
    res = subprocess.run([str(REPO / "tools" / "sil.sh"), "run", str(bad), "--host", "--out",
                          str(tmp_path / "run")], capture_output=True, text=True, timeout=120,
                         env=env)
    assert res.returncode == 2, res.stdout + res.stderr
    assert "start.lat_deg" in res.stderr and "origin" in res.stderr
    assert not (tmp_path / "run" / "metrics.json").exists()


def test_mission_planner_wpl_missions(tmp_path):
    from auvsil.scenario import read_mission

    frame = LocalFrame(48.2389, -125.7833)
    bottom_file = REPO / "config/scenarios/terrain/salish_strait_bottom.asc"
    bottom = read_asc(bottom_file)
    (la0, lo0), (la1, lo1) = (frame.to_geographic(-400.0, 1500.0),
                              frame.to_geographic(0.0, 1000.0))
    depth1 = float(-bottom.sample(0.0, 1000.0) - 30.0)
    rows = ["QGC WPL 110",
            f"0\t1\t0\t16\t0\t0\t0\t0\t{float(la0):.8f}\t{float(lo0):.8f}\t0\t1",  # home
            f"1\t0\t10\t16\t0\t0\t0\t0\t{float(la0):.8f}\t{float(lo0):.8f}\t25\t1",
            f"2\t0\t3\t16\t0\t0\t0\t0\t{float(la1):.8f}\t{float(lo1):.8f}\t{-depth1:.2f}\t1"]
    wpl = tmp_path / "m.waypoints"
    wpl.write_text("\n".join(rows) + "\n")
    wps = read_mission(wpl, bottom_file, (48.2389, -125.7833))
    assert len(wps) == 2 and wps[0]["altitude_m"] == 25.0
    assert wps[1]["altitude_m"] == pytest.approx(30.0, abs=0.02)  # depth -> altitude
    n, e = frame.to_local(wps[1]["lat_deg"], wps[1]["lon_deg"])
    assert abs(float(n)) < 0.01 and abs(float(e) - 1000.0) < 0.01
    with pytest.raises(ScenarioError, match="needs the bottom grid"):
        read_mission(wpl)
    wpl.write_text("\n".join(rows[:2] + [rows[2].replace("\t16\t", "\t21\t", 1)]) + "\n")
    with pytest.raises(ScenarioError, match=r"m.waypoints:3: command 21 is not NAV_WAYPOINT"):
        read_mission(wpl, bottom_file, (48.2389, -125.7833))
