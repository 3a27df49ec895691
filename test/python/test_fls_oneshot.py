"""auvsil_sonar one-shot mode: JSON of every sonar at a pose, optional FLS image."""

import json
import os
import subprocess
from pathlib import Path

import pytest
from PIL import Image

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = [
    "rugged_terrain",
    "rugged_islet",
    "extreme_terrain",
    "vertical_obstacle",
    "level_ice",
    "varying_ice",
]


def _binary():
    for b in sorted((REPO / "build").glob("*/bin/auvsil_sonar")):
        if os.access(b, os.X_OK):
            return b
    return None


pytestmark = pytest.mark.skipif(_binary() is None, reason="auvsil_sonar not built")


def _run(*args, check=True):
    return subprocess.run([str(_binary()), *args], capture_output=True, text=True, check=check)


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_scenario_start_pose(name, tmp_path):
    import yaml

    sc = yaml.safe_load((REPO / "config" / "scenarios" / f"{name}.yaml").read_text())
    st = sc["start"]
    img = tmp_path / "fls.png"
    out = _run(
        "--scenario",
        str(REPO / "config" / "scenarios" / f"{name}.yaml"),
        "--pose",
        f"{st['north_m']},{st['east_m']},{st['depth_m']},0,0,{st['heading_deg']}",
        "--json",
        "--image",
        str(img),
    )
    res = json.loads(out.stdout)
    for key in ("vertical_altimeter_m", "forward_altimeter_m", "sss_port_m", "sss_starboard_m"):
        assert key in res
    assert len(res["fls_m"]) == 45
    # The start is 20 m above the bottom: the vertical altimeter (0.375 m below the
    # origin) reads about 19.6 m.
    assert res["vertical_altimeter_m"] == pytest.approx(20.0 - 0.375, abs=0.5)
    assert res["bottom_depth_m"] - st["depth_m"] == pytest.approx(20.0, abs=0.1)
    assert ("ice" in sc["terrain"]) == (res["ice_depth_m"] is not None)
    with Image.open(img) as im:
        assert im.mode == "P" and im.size == (360, 440)


def test_nulls_where_nothing_is_hit():
    # The exact geometry: the thesis's noise-free sonar (the default one is realistic).
    # At 91.4 m under 30 m ice and 20 m above the bottom: the top FLS beams see nothing.
    res = json.loads(
        _run(
            "--scenario",
            str(REPO / "config/scenarios/level_ice.yaml"),
            "--pose",
            "0,0,91.4,0,0,0",
            "--json",
            "--sensor-profile",
            "ideal",
        ).stdout
    )
    assert res["fls_m"][44] is None and res["hits"]["fls"][44] == "none"
    # 20 m above the bottom the lowest beam (22 deg down) reaches 53 m: nothing within 50 m.
    assert res["fls_m"][0] is None
    # Nose down 10 deg: 32 deg down, about 20 / sin 32 deg.
    res = json.loads(
        _run(
            "--scenario",
            str(REPO / "config/scenarios/level_ice.yaml"),
            "--pose",
            "0,0,91.4,0,-10,0",
            "--json",
            "--sensor-profile",
            "ideal",
        ).stdout
    )
    assert res["hits"]["fls"][0] == "bottom"
    assert res["fls_m"][0] == pytest.approx(20.0 / 0.53, rel=0.1)
    # Looking up at the ice from 20 m below it (pitch 60 deg up): the FLS sees ice.
    res = json.loads(
        _run(
            "--scenario",
            str(REPO / "config/scenarios/level_ice.yaml"),
            "--pose",
            "0,0,50,0,60,0",
            "--json",
            "--sensor-profile",
            "ideal",
        ).stdout
    )
    assert res["hits"]["fls"][22] == "ice"
    # The FLS (body x 2.2 m, z 0.1 m) is 18.145 m below the ice: 18.145 / sin 60 deg.
    mount_depth = 50.0 - 2.2 * 0.8660254 + 0.1 * 0.5
    assert res["fls_m"][22] == pytest.approx((mount_depth - 30.0) / 0.8660254, abs=1e-3)


def test_default_sonar_is_noisy_and_ideal_is_exact():
    args = ["--scenario", str(REPO / "config/scenarios/level_ice.yaml"), "--pose",
            "0,0,50,0,60,0", "--json"]
    noisy = json.loads(_run(*args).stdout)
    exact = json.loads(_run(*args, "--sensor-profile", "ideal").stdout)
    mount_depth = 50.0 - 2.2 * 0.8660254 + 0.1 * 0.5
    truth = (mount_depth - 30.0) / 0.8660254
    assert exact["fls_m"][22] == pytest.approx(truth, abs=1e-3)
    # Realistic range noise (0.05 m + 0.2 % of range, config/sensors/sonar.yaml): off the
    # exact range, within 5 sigma.
    assert noisy["fls_m"][22] != exact["fls_m"][22]
    assert noisy["fls_m"][22] == pytest.approx(truth, abs=5 * (0.05 + 0.002 * truth))
    r = _run(*args, "--sensor-profile", "perfect", check=False)
    assert r.returncode == 2 and "perfect" in r.stderr


def test_bad_input_is_refused():
    r = _run(
        "--scenario",
        str(REPO / "config/scenarios/level_ice.yaml"),
        "--pose",
        "0,0,nan,0,0,0",
        "--json",
        check=False,
    )
    assert r.returncode == 2 and "not a finite number" in r.stderr
    r = _run(
        "--scenario",
        str(REPO / "config/scenarios/level_ice.yaml"),
        "--pose",
        "0,0,1",
        "--json",
        check=False,
    )
    assert r.returncode == 2 and "6 numbers" in r.stderr
    r = _run("--scenario", "/nonexistent.yaml", "--pose", "0,0,1,0,0,0", "--json", check=False)
    assert r.returncode == 2 and "nonexistent" in r.stderr
