"""gnc in closed loop with the plant and the sonar, through the one in-process loop every test
and tool uses: auvsil_host (the real nodes on memq:// in lockstep, `tools/sil.sh run --host`).

- the thesis's autopilot test (5.2-5.5): at t = 10 s yaw 90 deg and pitch 45 deg;
- LOS guidance on a lawn-mower route (ch. 6), in still water and in a cross current, with
  plain and integral LOS;
- the bottom follower (7.1, 7.2): holding the altitude over a flat bottom, and altimeters
  only against FLS-aided over a rugged profile;
- a model mismatch: the controllers designed on gnc's design model while the plant differs.

The sonar is the thesis's noise-free one (`sensor_profile: ideal`) and the CAS is off: these
judge gnc, not the CAS."""

from __future__ import annotations

import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from auvsil import autopilot_figures as af
from auvsil.grid import Grid, write_asc
from auvsil.logs import read_log
from conftest import BUILD, REPO

SIL = REPO / "tools" / "sil.sh"
OUT = BUILD / "gnc_closed_loop"
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1"}
FLAT = REPO / "config" / "scenarios" / "terrain" / "flat_150m.asc"


def scenario(name: str, **keys) -> Path:
    doc = {"name": name, "terrain": {"bottom": str(FLAT)},
           "start": {"north_m": 0.0, "east_m": 0.0, "depth_m": 120.0, "heading_deg": 0.0,
                     "speed_mps": 2.05},
           "waypoints": [], "cas": {"enabled": False}, "sensor_profile": "ideal",
           "current": {"north_mps": 0.0, "east_mps": 0.0}, "max_time_s": 80, "seed": 1}
    doc.update(keys)
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def host_run(path: Path, channels):
    out = OUT / path.stem
    res = subprocess.run([str(SIL), "run", str(path), "--host", "--no-cas", "--no-plots",
                          "--out", str(out)], capture_output=True, text=True, timeout=600,
                         env=ENV)
    assert res.returncode == 0, res.stdout + res.stderr
    log = read_log(out / "run.lcmlog", channels=channels)
    return json.loads((out / "metrics.json").read_text()), log, out


# ---------------------------------------------------------------- autopilot test (5.2-5.5)

def step(kind: str, priority: str = "roll", **keys) -> af.Metrics:
    name = f"step_{kind}_{priority}" + "".join(f"_{k}" for k in keys)
    path = scenario(name, reference_steps=[{"t_s": 10.0, "yaw_deg": 90.0, "pitch_deg": 45.0,
                                            "roll_deg": 0.0}],
                    autopilot=kind, autopilot_priority=priority, **keys)
    _, _, out = host_run(path, ["STATE_EST", "GUIDANCE"])
    return af.metrics(af.read_log_run(out / "run.lcmlog"))


@pytest.fixture(scope="module")
def steps():
    return {k: step(*k) for k in [("lq_rudder", "roll"), ("lq_torque_alloc", "roll"),
                                  ("lq_torque_alloc", "pitch_yaw"),
                                  ("lq_integral_roll", "roll"),
                                  ("feedback_linearization", "roll")]}


def test_roll_priority_allocation_cuts_the_peak_roll_tenfold(steps):
    rudder, alloc = steps["lq_rudder", "roll"], steps["lq_torque_alloc", "roll"]
    assert rudder.peak_roll_rad >= 10.0 * alloc.peak_roll_rad
    assert alloc.steady_pitch_error_rad <= 0.035 and rudder.steady_pitch_error_rad <= 0.035
    assert alloc.pitch_settling_s is not None and alloc.yaw_settling_s is not None


def test_pitch_yaw_priority_is_faster_but_rolls_more(steps):
    roll, py = steps["lq_torque_alloc", "roll"], steps["lq_torque_alloc", "pitch_yaw"]
    assert py.peak_roll_rad > roll.peak_roll_rad
    # Uninterrupted by the roll controller, yaw reaches 90 % of the step sooner (5.3.1).
    assert py.yaw_rise_s is not None and py.yaw_rise_s < roll.yaw_rise_s
    assert py.steady_pitch_error_rad <= 0.035


def test_feedback_linearisation_leaves_no_steady_roll(steps):
    fl = steps["feedback_linearization", "roll"]
    assert fl.steady_roll_rad < 0.001
    assert fl.steady_pitch_error_rad <= 0.035


def test_integral_roll_removes_the_propeller_offset(steps):
    pd, pid = steps["lq_torque_alloc", "roll"], steps["lq_integral_roll", "roll"]
    assert pid.steady_roll_rad < 0.5 * pd.steady_roll_rad + 1e-5
    assert pid.steady_pitch_error_rad <= 0.035


# ---------------------------------------------------------------- LOS (ch. 6)

LAWNMOWER = [(300, 0), (300, 60), (0, 60), (0, 120), (300, 120)]


def lawnmower(name: str, east_mps: float, integral: bool):
    path = scenario(name, start={"north_m": -20.0, "east_m": 0.0, "depth_m": 130.0,
                                 "heading_deg": 0.0, "speed_mps": 2.05},
                    waypoints=[{"north_m": n, "east_m": e, "altitude_m": 20.0}
                               for n, e in LAWNMOWER],
                    current={"north_mps": 0.0, "east_mps": east_mps},
                    gnc={"guidance": {"integral": integral}}, max_time_s=1200)
    m, log, _ = host_run(path, ["GUIDANCE"])
    g = log["GUIDANCE"]
    # The long legs (0, 2, 4) once settled: 150 m into the leg up to 30 m before its end.
    on = (g.waypoint_index % 2 == 0) & (g.along_track_m >= 150) & (g.along_track_m <= 270)
    xte = np.abs(g.cross_track_m[on])
    return m, sorted(set(g.waypoint_index[on].tolist())), xte


def test_los_keeps_the_lawnmower_legs_within_a_metre():
    m, legs, xte = lawnmower("los_still", 0.0, False)
    assert m["completed"], m["stop_reason"]
    assert legs == [0, 2, 4]
    assert xte.max() < 1.0


def test_integral_los_removes_the_cross_current_offset():
    _, legs_p, plain = lawnmower("los_current_plain", 0.3, False)
    m, legs_i, ilos = lawnmower("los_current_integral", 0.3, True)
    assert m["completed"], m["stop_reason"]
    assert legs_p == legs_i == [0, 2, 4]
    assert plain.mean() > 1.0  # plain LOS: a steady offset
    assert ilos.mean() < 0.25 * plain.mean()
    assert ilos.max() < 1.0


# ---------------------------------------------------------------- bottom follower (7.1, 7.2)

def rugged_profile(path: Path, base_depth_m: float = 150.0) -> Path:
    """A rugged north-running profile: flat floor at base_depth_m, a 45 deg ridge, a ~65 deg
    cliff, hummocks and a second ~60 deg wall (thesis 7.2, figures 7.6 and 7.7)."""
    cell = 5.0
    north = -100.0 + cell * (np.arange(320) + 0.5)

    def ramp(x, x0, x1):
        return np.clip((x - x0) / (x1 - x0), 0.0, 1.0)

    h = 35.0 * ramp(north, 250, 285) - 35.0 * ramp(north, 380, 430)
    h += 85.0 * ramp(north, 600, 640) - 45.0 * ramp(north, 760, 820)
    h += 12.0 * np.sin(north / 23.0) * ramp(north, 850, 900) * (1.0 - ramp(north, 940, 990))
    h += 55.0 * ramp(north, 1000, 1030) - 65.0 * ramp(north, 1120, 1180)
    z = np.repeat((-base_depth_m + h)[::-1, None], 21, axis=1)  # row 0 northernmost
    write_asc(path, Grid(z, cell, north[0], -50.0, path))
    return path


def bottom_follow(name: str, terrain: Path, start_depth_m: float, start_n: float,
                  end_n: float, use_fls: bool):
    path = scenario(name, terrain={"bottom": str(terrain)},
                    start={"north_m": start_n, "east_m": 0.0, "depth_m": start_depth_m,
                           "heading_deg": 0.0, "speed_mps": 2.05},
                    waypoints=[{"north_m": end_n, "east_m": 0.0, "altitude_m": 20.0}],
                    gnc={"bottom_follower": {"use_fls": use_fls}}, max_time_s=900)
    m, log, _ = host_run(path, ["STATE_TRUTH", "CLEARANCE_TRUTH", "GUIDANCE"])
    return m, log


def test_bottom_follower_settles_to_and_holds_the_altitude_over_a_flat_bottom():
    # Starts 30 m up: must settle to 20 m.
    m, log = bottom_follow("bf_flat", FLAT, 100.0, -250.0, 650.0, True)
    assert m["completed"], m["stop_reason"]
    g = log["GUIDANCE"]
    late = g.utime * 1e-6 > 200.0
    assert late.sum() > 1000
    assert np.abs(g.altitude_m[late] - 20.0).max() < 0.5


def test_fls_aided_bottom_follower_keeps_a_higher_least_clearance():
    terrain = rugged_profile(OUT / "rugged_profile.asc")
    least = {}
    for fls in (False, True):
        m, log = bottom_follow(f"bf_rugged_{'fls' if fls else 'altimeters'}", terrain, 130.0,
                               0.0, 1400.0, fls)
        assert m["completed"], m["stop_reason"]  # went through
        least[fls] = float(np.min(log["CLEARANCE_TRUTH"].bottom_m))
    # The FLS centre beam warns of the cliff early: at least 5 m more at the closest point.
    assert least[True] > 10.0
    assert least[True] > least[False] + 5.0


# ---------------------------------------------------------------- model mismatch

def test_controllers_are_designed_on_the_design_model_not_the_plant():
    # A plant that turns less willingly than gnc believes (yaw damping 30 % up, fin lift 20 %
    # down): the autopilot test still settles; the plant's block changes the truth only.
    truth = {"damping": {"N_ur": -1320.0 * 1.3}, "fins": {"Y_du2": 59.3 * 0.8}}
    nominal = step("lq_torque_alloc", "roll")
    mismatch = step("lq_torque_alloc", "roll", plant=truth)
    assert mismatch.yaw_rise_s is not None and mismatch.yaw_rise_s > nominal.yaw_rise_s
    assert mismatch.steady_yaw_error_rad < math.radians(2.0)
    assert mismatch.steady_pitch_error_rad <= 0.035
    # The same change made to the design model instead: the plant is nominal again, and the
    # controllers, designed for a more sluggish vehicle, drive it harder: a faster rise.
    # (The yaw rise is set by the saturated fins; the pitch response shows the new gains.)
    believed = step("lq_torque_alloc", "roll", design_model=truth)
    assert believed.yaw_rise_s < mismatch.yaw_rise_s
    assert believed.pitch_rise_s != pytest.approx(nominal.pitch_rise_s, abs=1e-6)
