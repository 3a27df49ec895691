"""auvsil.plot and the run report on a crafted run with a crafted terrain."""

import json
import re
import subprocess
import sys

import matplotlib.image as mpimg
import numpy as np
import pytest
import yaml
from auvsil import logs, plot, report
from auvsil.scenario import load_scenario
from test_tools_metrics import craft_run


def write_asc(path, z, x0=-150.0, y0=-50.0, cs=5.0, nodata=-9999.0):
    nr, nc = z.shape
    with open(path, "w") as f:
        f.write(f"ncols {nc}\nnrows {nr}\nxllcorner {x0}\nyllcorner {y0}\ncellsize {cs}\n"
                f"NODATA_value {nodata}\n")
        for row in np.where(np.isnan(z), nodata, z):
            f.write(" ".join(f"{v:.2f}" for v in row) + "\n")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("plotrun")
    craft_run(d / "run.lcmlog", duration_s=20.0)
    nr, nc = 90, 60
    north = -50 + 5 * (np.arange(nr)[::-1] + 0.5)
    east = -150 + 5 * (np.arange(nc) + 0.5)
    E, N = np.meshgrid(east, north)
    write_asc(d / "bottom.asc", -70 + 15 * np.exp(-((N - 20) ** 2 + E**2) / 300))
    write_asc(d / "ice.asc", np.where((N > 10) & (N < 30), -20.0, np.nan))
    (d / "scenario.yaml").write_text(yaml.safe_dump({
        "name": "plots", "terrain": {"bottom": "bottom.asc", "ice": "ice.asc"},
        "start": {"north_m": 0, "east_m": 0, "depth_m": 50},
        "waypoints": [{"north_m": 300, "east_m": 0, "altitude_m": 20}],
        "cas": {"critical_distance_m": 10}}))
    return d


def test_lateral_profile_uses_the_terrain(run_dir):
    sc = load_scenario(run_dir / "scenario.yaml")
    rd = plot.RunData(logs.read_log(run_dir / "run.lcmlog"), sc)
    bd = rd.bottom_depth()
    # the vehicle flies north along east=3 (first 20 s); the hill top is at north 20 m
    i = np.argmin(np.abs(rd.n - 20.0))
    assert bd[i] == pytest.approx(70 - 15 * np.exp(-(9 / 300)), abs=0.6)
    assert rd.ice_depth()[i] == pytest.approx(20.0)
    assert np.isnan(rd.ice_depth()[0])
    assert rd.mode_starts(2).tolist() == []  # no reflexive within 20 s
    assert rd.crit == 10


def test_plot_without_scenario_uses_clearance_altitude(tmp_path):
    p = craft_run(tmp_path / "run.lcmlog", images=False, duration_s=35.0)
    rd = plot.RunData(logs.read_log(p))
    np.testing.assert_allclose(rd.bottom_depth()[:10], 50 + 22.0)
    np.testing.assert_allclose(rd.mode_starts(2), [20.0])
    written = plot.make_plots(p, tmp_path / "o")
    assert "fls" not in written and "top" in written and "lateral" in written


def test_plot_cli_with_metrics_writes_report(run_dir, tmp_path):
    out = tmp_path / "cli"
    mfile = tmp_path / "m.json"
    m = report.compute_metrics(run_dir / "run.lcmlog")
    mfile.write_text(report.to_json(m))
    proc = subprocess.run([sys.executable, "-m", "auvsil.plot", str(run_dir / "run.lcmlog"),
                           "--out", str(out), "--scenario", str(run_dir / "scenario.yaml"),
                           "--metrics", str(mfile)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    page = (out / "report.html").read_text()
    srcs = re.findall(r"<img src='([^']+)'", page)
    assert sorted(srcs) == sorted(["top.png", "lateral.png", "timeseries.png", "view3d.png",
                                   "fls.png"])
    for s in srcs:  # every plot readable and not blank
        img = mpimg.imread(out / s)
        assert img.shape[0] > 300 and img.shape[1] > 500
        assert img[..., :3].std() > 0.05


def test_write_run_report(run_dir):
    # scenario.yaml is found beside the log; plots are covered by the CLI test
    m = report.write_run_report(run_dir, wall_time_s=4.0, plots=False)
    assert m["scenario"] == "plots" and m["wall_time_s"] == 4.0
    saved = json.loads((run_dir / "metrics.json").read_text())
    assert saved["min_clearance_m"] == pytest.approx(4.5)
    page = (run_dir / "report.html").read_text()
    assert "<th>min_clearance_m</th><td>4.500</td>" in page
    for key in ("completed", "collided", "xte_rms_m", "cas_mode_time_s", "rt_factor"):
        assert f"<th>{key}</th>" in page


def test_plot_cli_errors(tmp_path):
    bad = tmp_path / "bad.lcmlog"
    bad.write_bytes(b"nope" * 20)
    proc = subprocess.run([sys.executable, "-m", "auvsil.plot", str(bad), "--out",
                           str(tmp_path / "o")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "not an LCM log" in proc.stderr


def test_generator_terrain_is_expanded_for_plots(tmp_path):
    pytest.importorskip("auvsil.terrain")
    from auvsil.scenario import parse_scenario

    sc = parse_scenario({"name": "g", "terrain": {"generator": {
        "family": "varying_ice", "cell_m": 20, "extent": [-50, 350, -200, 200]}},
        "start": {"north_m": 0, "east_m": 0, "depth_m": 50},
        "waypoints": [{"north_m": 300, "east_m": 0, "altitude_m": 20}]}, tmp_path / "g.yaml")
    bottom, ice = plot.terrain_grids(sc)
    assert min(bottom.z.shape) >= 20 and np.all(np.isfinite(bottom.z))
    assert ice is not None and np.nanmax(ice.z) < 0  # ice underside below the surface
