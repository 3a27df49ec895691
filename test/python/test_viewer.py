"""The interactive 3-D run viewer (auvsil.viewer): fan geometry, decimation, the report's
link, and the page opened in a real headless browser (chromium) without JS errors."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest
from auvsil import viewer
from auvsil.grid import Grid
from auvsil.logs import read_log
from auvsil.report import write_run_report
from auvsil.scenario import load_scenario
from conftest import REPO

GOLDEN = REPO / "test" / "golden" / "smoke_flat_30s.lcmlog"
SMOKE = REPO / "config" / "scenarios" / "smoke_flat.yaml"


def test_fan_ends_follow_the_attitude():
    truth = SimpleNamespace(utime=np.array([0]), north_m=np.array([100.0]),
                            east_m=np.array([50.0]), depth_m=np.array([40.0]),
                            roll_rad=np.array([0.0]), pitch_rad=np.array([0.0]),
                            yaw_rad=np.array([np.pi / 2]))  # heading east
    beams = np.radians([-20.0, 0.0, 20.0])
    ranges = SimpleNamespace(utime=np.array([0, 0]), t_s=np.array([0.0, 0.0]),
                             fls_beam_angle_rad=np.stack([beams, beams]),
                             fls_m=np.array([[30.0, 10.0, 50.0]] * 2),
                             fls_status=np.array([[1, 1, 0], [1, -1, 1]]),
                             fls_configuration=np.array([0, 1]),
                             max_range_m=np.array([50.0, 50.0]))
    fans = viewer.fan_points(_Sized(ranges, 2), _Sized(truth, 1))
    _t, pos, ends, ok = fans[0]
    # Vertical fan heading east: the level beam 10 m east, the -20 deg beam 30 m along a line
    # 20 deg down (depth grows), the no-echo beam drawn at the 50 m maximum range, 20 deg up.
    np.testing.assert_allclose(ends[1], [100.0, 60.0, 40.0], atol=1e-9)
    np.testing.assert_allclose(ends[0], [100.0, 50 + 30 * np.cos(beams[0]),
                                         40 - 30 * np.sin(beams[0])], atol=1e-9)
    np.testing.assert_allclose(ends[2], [100.0, 50 + 50 * np.cos(beams[2]),
                                         40 - 50 * np.sin(beams[2])], atol=1e-9)
    assert ok.tolist() == [True, True, True]
    # Horizontal fan: +20 deg is to starboard, i.e. south when heading east; invalid: left out.
    _t, pos, ends, ok = fans[1]
    np.testing.assert_allclose(ends[2], [100 - 50 * np.sin(beams[2]),
                                         50 + 50 * np.cos(beams[2]), 40.0], atol=1e-9)
    assert ok.tolist() == [True, False, True]
    # From the mount 2.2 m forward (east when heading east): every end moves with it.
    moved = viewer.fan_points(_Sized(ranges, 2), _Sized(truth, 1), [2.2, 0.0, 0.1])
    np.testing.assert_allclose(moved[0][1], [100.0, 52.2, 40.1], atol=1e-9)
    np.testing.assert_allclose(moved[0][2][1], [100.0, 62.2, 40.1], atol=1e-9)
    import yaml

    sonar = yaml.safe_load((REPO / "config" / "sensors" / "sonar.yaml").read_text())
    np.testing.assert_allclose(viewer.fls_mount_body_m(), sonar["fls"]["position_body_m"])


class _Sized:
    """A channel stand-in: attributes of a namespace, and a length."""

    def __init__(self, ns, n):
        self.__dict__.update(vars(ns))
        self._n = n

    def __len__(self):
        return self._n


def test_large_terrain_is_decimated_to_its_own_nodes():
    import plotly.graph_objects as go

    z = np.arange(1000 * 800, dtype=float).reshape(1000, 800)
    g = Grid(z, 1.0, 500.0 - 999.0, 0.0)  # rows from north 500 m down, 1 m cells
    s = viewer._surface(go, g, "bottom", "deep_r", 1.0, True)
    assert np.shape(s.z) == (200, 160)  # every 5th row and column
    assert np.asarray(s.z)[1, 1] == z[5, 5] and np.asarray(s.x)[1] == 5.0


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def open_headless(browser, page, tmp_path):
    """The page's DOM after its scripts ran, and the browser's console log."""
    profile = tmp_path / "profile"
    profile.mkdir(exist_ok=True)
    res = subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
         "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
         "--enable-logging=stderr", "--v=0", "--virtual-time-budget=20000",
         "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=180)
    console = [ln for ln in res.stderr.splitlines() if "CONSOLE" in ln]
    return res, res.stdout, console


def test_report_links_the_viewer_and_it_renders_in_a_browser(tmp_path):
    browser = find_chromium()
    if browser is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is missing: tools/bootstrap.sh installs it")
        pytest.skip("no chromium on this machine (tools/bootstrap.sh installs it)")
    run = tmp_path / "run"
    shutil.copy(GOLDEN, tmp_path / "run.lcmlog")
    write_run_report(run, tmp_path / "run.lcmlog", SMOKE)
    report = (run / "report.html").read_text()
    href = re.search(r"<a href='([^']+)'>Interactive 3-D view</a>", report)
    assert href, "the report links no 3-D view"
    page = run / href.group(1)
    assert page.name == "view3d.html" and page.stat().st_size > 1_000_000  # plotly.js inlined
    assert "<script src=\"http" not in page.read_text()  # nothing from the network
    res, dom, console = open_headless(browser, page, tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    err = re.search(r'data-auvsil-error="([^"]*)"', dom)
    assert err is None, err.group(1)
    rendered = re.search(r'data-auvsil-rendered="([^"]*)"', dom)
    assert rendered, "plotly never finished drawing"
    # Bottom, two path modes of the smoke run's log at least, waypoint, fan and vehicle.
    fig = viewer.build_figure(read_log(GOLDEN), load_scenario(SMOKE))
    assert rendered.group(1) == str(len(fig.data))
    assert "gl-container" in dom and "<canvas" in dom  # the WebGL scene exists
    bad = [ln for ln in console if re.search(r"Uncaught|TypeError|ReferenceError|SyntaxError|"
                                             r"is not defined|Failed to load", ln)]
    assert not bad, bad
    # The report page itself opens cleanly too.
    res, dom, console = open_headless(browser, run / "report.html", tmp_path)
    assert res.returncode == 0 and "Interactive 3-D view" in dom
    assert not [ln for ln in console if "Uncaught" in ln or "Failed to load" in ln]


def test_clis_answer_help():
    env = {**os.environ, "PYTHONPATH": str(REPO / "tools")}
    for mod, word in (("auvsil.viewer", "--out"), ("auvsil.scenario", "mission-csv"),
                      ("auvsil.terrain", "import")):
        r = subprocess.run([sys.executable, "-m", mod, "--help"], capture_output=True,
                           text=True, env=env)
        assert r.returncode == 0 and word in r.stdout, (mod, r.stderr)
