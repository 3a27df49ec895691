"""auvsil.live, headless, fed by lcm-logplayer replaying a crafted log on an isolated bus."""

import json
import subprocess
import sys
import time
from pathlib import Path

import matplotlib.image as mpimg
import pytest
from auvsil import bus, live, logs
from test_tools_metrics import craft_run

VENV_BIN = Path(sys.executable).parent


def _url():
    return bus.fresh_url()


def test_live_follows_a_replayed_log(tmp_path):
    player = VENV_BIN / "lcm-logplayer"
    if not player.exists():
        pytest.skip("lcm-logplayer not in the virtualenv")
    log = craft_run(tmp_path / "run.lcmlog", duration_s=6.0, wall_s=1.5)
    url = _url()
    out = tmp_path / "live.png"
    viewer = subprocess.Popen(
        [sys.executable, "-m", "auvsil.live", "--url", url, "--headless", "--save", str(out),
         "--summary", "--duration", "30", "--idle-exit", "1.5", "--rate", "5"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = viewer.stdout.readline()
        assert line.startswith("listening on"), line + viewer.stderr.read()
        time.sleep(0.3)
        subprocess.run([str(player), "--lcm-url", url, str(log)], check=True, timeout=30,
                       capture_output=True)
        stdout, stderr = viewer.communicate(timeout=40)
    finally:
        if viewer.poll() is None:
            viewer.kill()
            viewer.wait()
    assert viewer.returncode == 0, stderr
    summary = json.loads(stdout.strip().splitlines()[-1])
    st = logs.read_log(log)["STATE_TRUTH"]
    # UDP multicast on loopback: allow a few lost packets, but the end must be there
    assert summary["counts"]["STATE_TRUTH"] >= 0.9 * len(st), summary
    assert summary["state_channel"] == "STATE_TRUTH"
    assert summary["last_north_m"] == pytest.approx(st.north_m[-1], abs=0.5)
    assert summary["last_depth_m"] == pytest.approx(50.0)
    assert summary["modes_seen"] == ["transit"]
    assert summary["fls_utime"] is not None and summary["bad"] == 0
    img = mpimg.imread(out)
    assert img.shape[0] > 400 and img.shape[1] > 600
    assert img[..., :3].std() > 0.05  # something was drawn


def test_live_state_without_a_bus():
    s = live.LiveState()
    T = logs.lcm_type
    c = T("cas_status_t")()
    c.mode, c.mode_name = 2, "reflexive"
    s.handle("CAS_STATUS", c.encode())
    est = T("vehicle_state_t")()
    est.north_m = 1.0
    s.handle("STATE_EST", est.encode())
    truth = T("vehicle_state_t")()
    truth.north_m = 7.0
    s.handle("STATE_TRUTH", truth.encode())
    s.handle("STATE_EST", est.encode())       # ignored once truth is heard
    s.handle("STATE_TRUTH", b"garbage")       # counted as bad, no crash
    out = s.summary()
    assert out["state_channel"] == "STATE_TRUTH" and out["samples"] == 1
    assert out["last_north_m"] == 7.0 and out["bad"] == 1
    assert out["modes_seen"] == ["reflexive"] and s.mode_at == [2]


def test_live_state_takes_the_origin_from_run_info():
    from auvsil.charts import LocalFrame

    s = live.LiveState()
    m = logs.lcm_type("run_info_t")()
    m.scenario_name, m.origin_kind = "salish_chart", 1
    m.origin_lat_deg, m.origin_lon_deg = 48.2389, -125.7833
    m.frame_proj = LocalFrame(48.2389, -125.7833).proj4
    s.handle("RUN_INFO", m.encode())
    assert s.summary()["origin"] == [48.2389, -125.7833]
    assert s.summary()["scenario"] == "salish_chart" and s.bad == 0
    m.origin_lat_deg = float("nan")  # refused: the last good origin stays
    s.handle("RUN_INFO", m.encode())
    assert s.bad == 1 and s.summary()["origin"] == [48.2389, -125.7833]
    none = logs.lcm_type("run_info_t")()
    none.scenario_name = "smoke_flat"
    s.handle("RUN_INFO", none.encode())
    assert s.summary()["origin"] is None and s.summary()["scenario"] == "smoke_flat"
