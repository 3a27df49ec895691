"""Aided inertial navigation in the closed loop (docs/navigation.md): the
lawn-mower route on the IMU, DVL, depth and attitude sensors alone, scored against the
truth: horizontal drift within 0.2 % of the distance travelled with bottom lock; with the
DVL lost for 5 minutes the error grows, stays bounded within the filter's 3 sigma, and the
outage is reported; the filter's NEES within its 95 % bounds. The 5 km survey
(lawnmower_5km_ains.yaml, 2700 s) runs with AUVSIL_LONG_TESTS=1; the CI flies the 1.1 km
variant."""

from __future__ import annotations

import json
import os
import subprocess

import numpy as np
import pytest
from auvsil import faults, metrics
from auvsil.logs import read_log
from conftest import BUILD, REPO

SIL = REPO / "tools" / "sil.sh"
OUT = BUILD / "acceptance"
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1"}


def run(scenario: str, name: str, *extra: str):
    out = OUT / name
    res = subprocess.run([str(SIL), "run", str(REPO / "config" / "scenarios" / f"{scenario}.yaml"),
                          "--out", str(out), "--host", *extra], capture_output=True, text=True,
                         timeout=1200, env=ENV)
    assert res.returncode == 0, res.stdout + res.stderr
    return out, json.loads((out / "metrics.json").read_text())


def assert_navigated(m, max_drift=0.002):
    assert m["completed"] and not m["collided"], m["stop_reason"]
    assert m["nav_mode"] == "ains"
    assert m["nav_distance_m"] > 1000.0
    # Horizontal error within 0.2 % of the distance travelled, at the end and at its worst.
    assert m["nav_horizontal_drift_per_distance"] <= max_drift, m
    assert m["nav_horizontal_max_error_per_distance"] <= max_drift, m
    assert m["nav_vertical_error_max_m"] < 0.5  # the depth sensor's bias is 0.05 m (1 sigma)


def test_lawnmower_on_aided_inertial_navigation():
    out, m = run("lawnmower_ains", "lawnmower_ains")
    assert_navigated(m)
    # Bottom lock all the way: no DVL gap beyond a few lost pings.
    assert m["nav_dvl_outage_max_s"] < 2.0
    assert m["nav_dvl_updates"] > 0.9 * 5 * m["sim_time_s"]
    # The filter is consistent: never over-confident (NEES, 9 dof, above its 97.5 % bound at
    # under 5 % of samples) and mostly inside the two-sided 95 % interval (the launch put the
    # vehicle 0.5 m, 1 sigma, off the plan the filter starts from; test_ains checks both
    # sides over a Monte Carlo, test_nees_over_five_launches over seeds).
    assert m["nav_nees_above_fraction"] <= 0.05, m["nav_nees_above_fraction"]
    assert m["nav_nees_in_bounds_fraction"] >= 0.85, m["nav_nees_in_bounds_fraction"]
    assert m["nav_nees_mean"] < metrics.NEES_BOUNDS[1]
    assert m["nav_within_3sigma_fraction"] >= 0.95
    assert (out / "navigation.png").stat().st_size > 10_000
    assert "navigation.png" in (out / "report.html").read_text()
    # The CAS and gnc flew on the estimate: it differs from the truth (it drifts).
    assert m["nav_horizontal_error_max_m"] > 0.01


def test_dvl_lost_for_five_minutes_error_grows_stays_bounded_and_is_reported(tmp_path):
    flog = tmp_path / "dvl_loss.lcmlog"
    faults.write_fault_log(flog, [{"t_s": 120, "target": "dvl", "kind": "dropout",
                                   "duration_s": 300}])
    out, m = run("lawnmower_ains", "lawnmower_ains_dvl_loss", "--faults", str(flog),
                 "--no-plots")
    assert m["completed"] and not m["collided"]
    assert m["faults_injected"] == 1
    # Reported: the outage is in the metrics (the filter's time since its last DVL update).
    assert 299.0 <= m["nav_dvl_outage_max_s"] <= 302.0
    log = read_log(out / "run.lcmlog")
    err = metrics.nav_errors(log)
    nn = metrics.nav_nees(log, err)
    h = np.hypot(err["north_m"], err["east_m"])
    t = err["t_s"]
    # The error grows without the DVL (the change of the error vector from the start of each
    # window: the launch error is a constant offset the filter cannot see) ...
    e_ne = np.stack([err["north_m"], err["east_m"]], 1)

    def growth(t0, t1):
        w = (t >= t0) & (t < t1)
        return np.max(np.linalg.norm(e_ne[w] - e_ne[np.flatnonzero(w)[0]], axis=1))

    before, grown = growth(60, 120), growth(120, 420)
    assert grown > 0.5 and grown > 5.0 * before, (before, grown)
    during = h[(t > 120) & (t < 420)]
    # ... and stays bounded: within the filter's 3 sigma (which it reports) and a few metres.
    s3 = np.hypot(nn["sigma3_m"][:, 0], nn["sigma3_m"][:, 1])
    k = np.searchsorted(t, nn["t_s"])
    k = np.minimum(k, len(t) - 1)
    inside = h[k] <= s3
    assert inside.mean() >= 0.97, inside.mean()
    assert during.max() < 20.0
    # The sigma grows during the outage and shrinks no more once the DVL is back (position
    # is not observable), while the velocity is corrected again: the error stops growing.
    s_at = np.interp([119.0, 419.0, 540.0], nn["t_s"], s3)
    assert s_at[1] > 3.0 * s_at[0]
    assert s_at[2] < 1.2 * s_at[1]


def test_nees_over_five_launches(tmp_path):
    """lawnmower_ains with seeds 1..5 (sensor errors and the launch error drawn anew): the
    NEES of each run is correlated in time (the position error hardly changes), so its
    consistency shows over runs: pooled, inside the two-sided 95 % interval at >= 85 % of
    the samples, above it at <= 3 %, and the mean near the 9 degrees of freedom."""
    import yaml

    src = REPO / "config" / "scenarios" / "lawnmower_ains.yaml"
    inside, above, means = [], [], []
    for seed in range(1, 6):
        doc = yaml.safe_load(src.read_text())
        doc["terrain"]["bottom"] = str(src.parent / doc["terrain"]["bottom"])
        doc["seed"] = seed
        path = tmp_path / f"lawnmower_ains_{seed}.yaml"
        path.write_text(yaml.safe_dump(doc))
        out = tmp_path / f"run{seed}"
        res = subprocess.run([str(SIL), "run", str(path), "--out", str(out), "--host",
                              "--no-plots"], capture_output=True, text=True, timeout=600, env=ENV)
        assert res.returncode == 0, res.stdout + res.stderr
        m = json.loads((out / "metrics.json").read_text())
        assert m["completed"] and m["nav_within_3sigma_fraction"] >= 0.95, m
        inside.append(m["nav_nees_in_bounds_fraction"])
        above.append(m["nav_nees_above_fraction"])
        means.append(m["nav_nees_mean"])
    print("NEES per seed: in bounds", inside, "above", above, "mean", means)
    assert np.mean(inside) >= 0.85, inside
    assert np.mean(above) <= 0.03, above
    assert 5.0 <= np.mean(means) <= 12.0, means


@pytest.mark.skipif(os.environ.get("AUVSIL_LONG_TESTS") != "1",
                    reason="5 km survey (about 2700 s simulated): AUVSIL_LONG_TESTS=1")
def test_five_km_lawnmower_drift_within_two_per_mille():
    _, m = run("lawnmower_5km_ains", "lawnmower_5km_ains", "--no-plots")
    assert m["nav_distance_m"] > 5000.0
    assert_navigated(m)
    assert m["nav_nees_above_fraction"] <= 0.05


THESIS = ("rugged_terrain", "rugged_islet", "extreme_terrain", "vertical_obstacle", "level_ice",
          "varying_ice", "waypoint_in_obstacle")


def ains_variant(scenario: str, tmp_path):
    """The thesis scenario with ``navigation: ains`` (terrain paths made absolute)."""
    import yaml

    src = REPO / "config" / "scenarios" / f"{scenario}.yaml"
    doc = yaml.safe_load(src.read_text())
    for key in ("bottom", "ice"):
        if key in doc["terrain"]:
            doc["terrain"][key] = str(src.parent / doc["terrain"][key])
    doc["navigation"] = "ains"
    doc["start"]["launch_error_sigma_m"] = 0.5  # the launch fix's error, as lawnmower_ains
    out = tmp_path / f"{scenario}_ains.yaml"
    out.write_text(yaml.safe_dump(doc))
    return out


@pytest.mark.skipif(os.environ.get("AUVSIL_LONG_TESTS") != "1",
                    reason="the seven thesis scenarios again (about 3 min): AUVSIL_LONG_TESTS=1")
@pytest.mark.parametrize("scenario", THESIS)
def test_thesis_scenarios_pass_on_aided_inertial_navigation(scenario, tmp_path):
    # The acceptance of test_scenarios.py (safe and complete) with gnc and the CAS on the
    # filter's estimate; the DVL loses lock over the steep slopes and under the climbs.
    out = OUT / f"{scenario}_ains"
    res = subprocess.run([str(SIL), "run", str(ains_variant(scenario, tmp_path)), "--out",
                          str(out), "--host", "--no-plots"], capture_output=True, text=True,
                         timeout=1200, env=ENV)
    assert res.returncode == 0, res.stdout + res.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["nav_mode"] == "ains"
    assert m["completed"] and not m["collided"], m["stop_reason"]
    assert m["critical_violation_s"] == 0.0 and m["min_clearance_m"] >= 10.0
    assert m["nav_nees_above_fraction"] <= 0.05


def test_current_estimated_from_the_water_track_and_crabbed_into(tmp_path):
    """lawnmower_current on the filter: the DVL's water track gives the 0.3 m/s cross current,
    and guidance crabbing into it (current_feedforward) removes most of plain LOS's steady
    cross-track error (docs/navigation.md, "The current")."""
    import yaml

    _, ff = run("lawnmower_current_ains", "lawnmower_current_ains", "--no-plots")
    assert ff["completed"] and not ff["collided"], ff["stop_reason"]
    assert ff["nav_mode"] == "ains"
    # The estimate: within 1 cm/s (RMS) of the truth after its 60 s of settling.
    assert ff["nav_current_error_rms_mps"] < 0.01, ff["nav_current_error_rms_mps"]
    assert ff["nav_current_error_max_mps"] < 0.03, ff["nav_current_error_max_mps"]
    src = REPO / "config" / "scenarios" / "lawnmower_current_ains.yaml"
    doc = yaml.safe_load(src.read_text())
    doc["terrain"]["bottom"] = str(src.parent / doc["terrain"]["bottom"])
    doc["gnc"]["guidance"]["current_feedforward"] = False
    plain_yaml = tmp_path / "lawnmower_current_ains_plain.yaml"
    plain_yaml.write_text(yaml.safe_dump(doc))
    out = OUT / "lawnmower_current_ains_plain"
    res = subprocess.run([str(SIL), "run", str(plain_yaml), "--out", str(out), "--host",
                          "--no-plots"], capture_output=True, text=True, timeout=1200, env=ENV)
    assert res.returncode == 0, res.stdout + res.stderr
    plain = json.loads((out / "metrics.json").read_text())
    assert plain["completed"], plain["stop_reason"]
    # The estimate is the same with or without its use (the filter does not see guidance).
    assert plain["nav_current_error_rms_mps"] < 0.01
    # Plain LOS must crab through its aiming point: asin(0.3 / 2.05) needs atan(e / 15 m),
    # e = 2.2 m. The feedforward crabs by itself (0.1 m here).
    mid_ff, mid_plain = ff["xte_leg_middle_rms_m"], plain["xte_leg_middle_rms_m"]
    assert 1.8 < mid_plain < 2.8, mid_plain
    assert mid_ff < 0.3, mid_ff
