"""RUN_INFO: the log carries the run's geographic origin (docs/charts.md, "The log carries the
origin"). The real processes fly the real chart (config/scenarios/salish_chart.yaml, cut short),
and the log alone gives back the scenario's origin, a frame that pyproj rebuilds from the log's
PROJ string, and positions that map back to the scenario's latitudes and longitudes; a scenario
without an origin says so; metrics and plots take the origin from the log."""

from __future__ import annotations

import json
import math
import os
import subprocess

import lcm
import numpy as np
import pyproj
import pytest
import yaml
from auvsil.charts import LocalFrame
from auvsil.logs import lcm_type, read_log
from auvsil.report import with_origin
from auvsil.run_info import (
    ORIGIN_NONE,
    ORIGIN_WGS84,
    RunInfoError,
    message_problem,
    read_run_info,
    run_info_problems,
)
from auvsil.scenario import ScenarioError, load_scenario
from conftest import BIN, REPO

SIL = REPO / "tools" / "sil.sh"
SALISH = REPO / "config" / "scenarios" / "salish_chart.yaml"
FLAT = REPO / "config" / "scenarios" / "smoke_flat.yaml"
GEOD = pyproj.Geod(ellps="WGS84")
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1"}
needs_bins = pytest.mark.skipif(not (BIN / "auvsil_plant").exists(), reason="not built")


def sil_run(scenario, out, *extra, timeout=300):
    res = subprocess.run([str(SIL), "run", str(scenario), "--out", str(out), *map(str, extra)],
                         capture_output=True, text=True, timeout=timeout, env=ENV)
    assert res.returncode == 0, res.stdout + res.stderr
    return out / "run.lcmlog"


@pytest.fixture(scope="module")
def salish_run(tmp_path_factory):
    """25 s of the real chart mission, flown by the separate processes on a udpm bus."""
    out = tmp_path_factory.mktemp("salish") / "run"
    return sil_run(SALISH, out, "--max-time-s", 25, "--no-plots", "--no-images")


@needs_bins
def test_the_log_alone_places_the_run_on_the_chart(salish_run):
    raw = yaml.safe_load(SALISH.read_text())
    lat0, lon0 = raw["origin"]["lat_deg"], raw["origin"]["lon_deg"]
    info = read_run_info(salish_run)
    assert info is not None and info.n_bad == 0
    assert abs(info.origin[0] - lat0) <= 1e-9 and abs(info.origin[1] - lon0) <= 1e-9
    assert info.scenario_name == "salish_chart" and info.seed == raw["seed"]
    assert info.bottom_grid == "salish_strait_bottom.asc" and info.ice_grid == ""
    assert info.frame_proj == LocalFrame(lat0, lon0).proj4
    # Tick 0 and every 10 s: 0, 10, 20 s of a 25 s run.
    log = read_log(salish_run)
    ch = log["RUN_INFO"]
    assert list(ch.utime) == [0, 10_000_000, 20_000_000]
    assert set(ch.origin_kind) == {ORIGIN_WGS84}

    # pyproj alone, from the log's PROJ string: the start the plant flew from (STATE_TRUTH at
    # tick 0, resolved to the millimetre by the launcher) is the scenario's start in degrees.
    to_geo = pyproj.Transformer.from_crs(info.frame_proj, "EPSG:4326", always_xy=True)
    st = log["STATE_TRUTH"]
    lon, lat = to_geo.transform(st.east_m[0], st.north_m[0])
    _, _, d = GEOD.inv(lon, lat, raw["start"]["lon_deg"], raw["start"]["lat_deg"])
    assert d < 0.01, f"start {d:.4f} m off"
    # Every position of the run the same way as through auvsil's own frame, to 0.01 m.
    lat_a, lon_a = info.frame.to_geographic(st.north_m, st.east_m)
    lon_b, lat_b = to_geo.transform(st.east_m, st.north_m)
    _, _, dd = GEOD.inv(lon_a, lat_a, lon_b, lat_b)
    assert np.max(dd) < 0.01
    # And back: the waypoint in degrees lands where the scenario's metric copy put it.
    to_local = pyproj.Transformer.from_crs("EPSG:4326", info.frame_proj, always_xy=True)
    e, n = to_local.transform(raw["waypoints"][0]["lon_deg"], raw["waypoints"][0]["lat_deg"])
    wp = yaml.safe_load((salish_run.parent / "scenario.yaml").read_text())["waypoints"][0]
    assert math.hypot(n - wp["north_m"], e - wp["east_m"]) < 0.01

    # The same from the shell.
    r = subprocess.run([str(REPO / ".venv" / "bin" / "python"), "-m", "auvsil.run_info",
                        str(salish_run)], capture_output=True, text=True, env=ENV, timeout=60)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["origin"] == info.origin_dict() and out["n_messages"] == 3
    assert out["scenario_name"] == "salish_chart"
    golden = REPO / "test" / "golden" / "smoke_flat_30s.lcmlog"  # older than RUN_INFO
    r = subprocess.run([str(REPO / ".venv" / "bin" / "python"), "-m", "auvsil.run_info",
                        str(golden)], capture_output=True, text=True, env=ENV, timeout=60)
    assert r.returncode == 1 and "no valid RUN_INFO" in r.stderr


@needs_bins
def test_metrics_and_plots_take_the_origin_from_the_log(salish_run, tmp_path):
    from auvsil.plot import RunData, _geographic_axes
    from matplotlib.figure import Figure

    m = json.loads((salish_run.parent / "metrics.json").read_text())
    info = read_run_info(salish_run)
    assert m["origin"] == info.origin_dict()
    # No scenario file at all: the log still gives the plots their latitude and longitude.
    rd = RunData(read_log(salish_run), None)
    assert rd.origin == info.origin
    fig = Figure()
    ax = fig.add_subplot()
    ax.set_xlim(-1000.0, 1000.0)
    ax.set_ylim(-2000.0, 500.0)
    _geographic_axes(rd, ax)
    secs = ax.child_axes
    assert sorted(s.get_xlabel() or s.get_ylabel() for s in secs) == ["latitude [deg]",
                                                                      "longitude [deg]"]
    top = next(s for s in secs if s.get_xlabel())
    right = next(s for s in secs if s.get_ylabel())
    # The right axis's tick at north n is the latitude of (n, the map's centre east) by pyproj.
    to_geo = pyproj.Transformer.from_crs(info.frame_proj, "EPSG:4326", always_xy=True)
    n = np.array([-1500.0, 0.0, 300.0])
    lat_axis = right._functions[0](n)
    lat_pyproj = to_geo.transform(np.zeros(3), n)[1]
    np.testing.assert_allclose(lat_axis, lat_pyproj, atol=1e-9)
    lon_axis = top._functions[0](np.array([-500.0, 800.0]))
    lon_pyproj = to_geo.transform(np.array([-500.0, 800.0]), np.full(2, -750.0))[0]
    np.testing.assert_allclose(lon_axis, lon_pyproj, atol=1e-9)

    # A scenario whose origin is not the log's is not the scenario the run flew.
    other = yaml.safe_load((salish_run.parent / "scenario.yaml").read_text())
    other["origin"]["lat_deg"] += 0.01
    p = tmp_path / "other.yaml"
    p.write_text(yaml.safe_dump(other))
    with pytest.raises(ScenarioError, match="not the origin the run's log carries"):
        with_origin({}, load_scenario(p), read_log(salish_run))
    r = subprocess.run([str(REPO / ".venv" / "bin" / "python"), "-m", "auvsil.report",
                        str(salish_run), "--scenario", str(p)], capture_output=True, text=True,
                       env=ENV, timeout=120)
    assert r.returncode == 2 and "RUN_INFO" in r.stderr, r.stderr


@needs_bins
def test_a_cut_log_still_has_the_origin(salish_run, tmp_path):
    """Only the events from 12 s on (a log cut at its start, or a viewer joining late)."""
    cut = tmp_path / "cut.lcmlog"
    src = lcm.EventLog(str(salish_run), "r")
    dst = lcm.EventLog(str(cut), "w", overwrite=True)
    kept = 0
    for ev in src:
        if len(ev.data) >= 16 and int.from_bytes(ev.data[8:16], "big", signed=True) >= 12e6:
            dst.write_event(ev.timestamp, ev.channel, ev.data)
            kept += 1
    src.close()
    dst.close()
    assert kept > 100
    info = read_run_info(cut)
    assert info is not None and info.first_utime == 20_000_000 and info.n_messages == 1
    assert info.origin == read_run_info(salish_run).origin


@needs_bins
def test_a_scenario_without_origin_says_none(tmp_path):
    log = sil_run(FLAT, tmp_path / "run", "--host", "--max-time-s", 11, "--no-plots",
                  "--no-images")
    info = read_run_info(log)
    assert info is not None and info.origin is None and info.frame is None
    assert info.frame_proj is None and info.n_messages == 2  # 0 and 10 s
    ch = read_log(log)["RUN_INFO"]
    assert set(ch.origin_kind) == {ORIGIN_NONE}
    assert set(ch.origin_lat_deg) == {0.0} and set(ch.frame_proj) == {""}
    assert info.scenario_name == load_scenario(FLAT).name
    assert "origin" not in json.loads((tmp_path / "run" / "metrics.json").read_text())


# ---- the reader's checks, on crafted logs ------------------------------------------------------


def _msg(**kw):
    m = lcm_type("run_info_t")()
    m.scenario_name, m.seed, m.bottom_grid = "s", 1, "b.asc"
    m.origin_kind, m.origin_lat_deg, m.origin_lon_deg = ORIGIN_WGS84, 60.5, 5.25
    m.frame_proj = LocalFrame(60.5, 5.25).proj4
    for k, v in kw.items():
        setattr(m, k, v)
    return m


def _write_log(path, msgs):
    log = lcm.EventLog(str(path), "w", overwrite=True)
    for i, m in enumerate(msgs):
        m.utime = i * 10_000_000
        log.write_event(m.utime, "RUN_INFO", m.encode())
    log.close()
    return path


@pytest.mark.parametrize("fields,named", [
    ({"origin_lat_deg": math.nan}, "origin_lat_deg"),
    ({"origin_lon_deg": math.inf}, "origin_lon_deg"),
    ({"origin_lat_deg": 85.5, "frame_proj": LocalFrame(60.5, 5.25).proj4}, "origin_lat_deg"),
    ({"origin_lon_deg": -180.5}, "origin_lon_deg"),
    ({"origin_lon_deg": 5.26}, "frame_proj"),
    ({"origin_kind": 3}, "origin_kind"),
    ({"origin_kind": ORIGIN_NONE}, "ORIGIN_NONE"),
])
def test_bad_messages_are_named_and_skipped(tmp_path, fields, named):
    assert message_problem(_msg()) == ""
    bad = _msg(**fields)
    assert named in message_problem(bad)
    log = _write_log(tmp_path / "l.lcmlog", [bad, _msg()])
    info = read_run_info(log)
    assert info.n_bad == 1 and info.n_messages == 1 and info.origin == (60.5, 5.25)
    assert named in run_info_problems(log)[0]
    only_bad = read_run_info(_write_log(tmp_path / "b.lcmlog", [bad]))
    assert only_bad is None  # never an origin from a message that fails the checks


def test_messages_that_disagree_are_an_error(tmp_path):
    other = _msg(origin_lat_deg=61.0, frame_proj=LocalFrame(61.0, 5.25).proj4)
    with pytest.raises(RunInfoError, match="origin"):
        read_run_info(_write_log(tmp_path / "l.lcmlog", [_msg(), other]))
    with pytest.raises(RunInfoError, match="scenario_name"):
        read_run_info(_write_log(tmp_path / "n.lcmlog", [_msg(), _msg(scenario_name="x")]))


def test_a_log_older_than_run_info_takes_the_scenarios_origin(tmp_path):
    golden = REPO / "test" / "golden" / "smoke_flat_30s.lcmlog"
    log = read_log(golden)
    assert "RUN_INFO" not in log and read_run_info(log) is None
    data = yaml.safe_load(FLAT.read_text())
    data["origin"] = {"lat_deg": 63.4305, "lon_deg": 10.3951}
    data["terrain"] = {k: str((FLAT.parent / v).resolve()) for k, v in data["terrain"].items()}
    p = tmp_path / "geo.yaml"
    p.write_text(yaml.safe_dump(data))
    m = with_origin({}, load_scenario(p), log)
    assert m["origin"] == {"lat_deg": 63.4305, "lon_deg": 10.3951,
                           "frame": LocalFrame(63.4305, 10.3951).proj4}
