"""auvsil.metrics' navigation keys on a crafted log with known answers (docs/metrics.md,
"Navigation"): estimate against the truth of the tick before, drift per distance, NEES."""

import math

import numpy as np
import pytest
from auvsil import logs, metrics

T = logs.lcm_type
TICK = 20000


def craft(path, nav_status=True, ticks=5001):
    """100 s north at 2 m/s (200 m). STATE_EST at tick k is the truth of tick k-1 plus
    (0.002 t north, 0.3 east, -0.1 down) [m]; NAV_STATUS at 10 Hz with a diagonal
    covariance: position sigma 0.5 m, velocity 0.01 m/s, attitude 0.001 rad. A 0.3 m/s
    current to the east, estimated as 0 before 30 s, 0.28 m/s to 80 s, 0.31 m/s after."""
    ev = []

    def put(ch, m, ut):
        m.utime = ut
        ev.append((ch, m, 1_700_000_000_000_000 + ut))

    cov = np.diag([0.25] * 3 + [1e-4] * 3 + [1e-6] * 3)
    for k in range(ticks):
        ut, t = k * TICK, k * TICK * 1e-6
        s = T("vehicle_state_t")()
        s.north_m, s.depth_m, s.u_mps = 2.0 * t, 50.0, 2.0
        s.current_east_mps = 0.3
        put("STATE_TRUTH", s, ut)
        if k == 0:
            continue
        tp = t - 0.02
        e = T("vehicle_state_t")()
        e.north_m = 2.0 * tp - 0.002 * tp
        e.east_m, e.depth_m, e.u_mps = -0.3, 50.1, 2.0
        e.current_east_mps = 0.0 if tp < 30 else 0.28 if tp < 80 else 0.31
        put("STATE_EST", e, ut)
        if nav_status and k % 5 == 0:
            n = T("nav_status_t")()
            n.valid_utime, n.initialised = ut - TICK, 1
            n.covariance_pva = list(cov.reshape(-1))
            n.since_dvl_s = 0.2 if t < 50 else min(t - 50, 30.0)
            n.dvl_updates, n.rejected_updates = k // 10, 3
            put("NAV_STATUS", n, ut)
    return logs.write_log(path, ev)


def test_navigation_error_and_drift_per_distance(tmp_path):
    m = metrics.compute_metrics(craft(tmp_path / "run.lcmlog"))
    assert m["nav_mode"] == "ains"
    final_north = 0.002 * (100.0 - 0.02)
    assert m["nav_horizontal_error_final_m"] == pytest.approx(math.hypot(final_north, 0.3),
                                                              rel=1e-6)
    assert m["nav_horizontal_error_max_m"] == pytest.approx(m["nav_horizontal_error_final_m"])
    assert m["nav_vertical_error_max_m"] == pytest.approx(0.1, rel=1e-6)
    assert m["nav_vertical_error_rms_m"] == pytest.approx(0.1, rel=1e-6)
    assert m["nav_distance_m"] == pytest.approx(2.0 * (100.0 - 0.02), rel=1e-6)
    assert m["nav_horizontal_drift_per_distance"] == pytest.approx(
        m["nav_horizontal_error_final_m"] / m["nav_distance_m"], rel=1e-9)
    # NEES of a diagonal covariance: (north^2 + 0.3^2 + 0.1^2) / 0.25 (velocity, attitude 0).
    t = np.arange(5, 5001, 5) * 0.02 - 0.02
    want = ((0.002 * t) ** 2 + 0.09 + 0.01) / 0.25
    assert m["nav_nees_mean"] == pytest.approx(want.mean(), rel=1e-4)
    assert m["nav_nees_in_bounds_fraction"] == pytest.approx(0.0)  # all far below 2.70
    assert m["nav_nees_above_fraction"] == 0.0
    assert m["nav_within_3sigma_fraction"] == 1.0
    assert m["nav_horizontal_sigma3_max_m"] == pytest.approx(3.0 * math.hypot(0.5, 0.5))
    assert m["nav_dvl_outage_max_s"] == pytest.approx(30.0)
    assert m["nav_dvl_updates"] == 500 and m["nav_rejected_updates"] == 3
    # The current from 60 s on: 0.02 m/s off for 20 s, then 0.01 m/s for 20 s.
    assert m["nav_current_error_max_mps"] == pytest.approx(0.02, rel=1e-6)
    assert m["nav_current_error_rms_mps"] == pytest.approx(math.sqrt((4e-4 + 1e-4) / 2), rel=0.01)


def test_ideal_navigation_without_nav_status_scores_zero_error(tmp_path):
    # Without NAV_STATUS the estimate refers to the tick before too; no NEES.
    m = metrics.compute_metrics(craft(tmp_path / "run.lcmlog", nav_status=False))
    assert m["nav_mode"] == "ideal"
    assert m["nav_vertical_error_max_m"] == pytest.approx(0.1, rel=1e-6)
    assert m["nav_nees_mean"] is None and m["nav_dvl_outage_max_s"] is None


def test_no_estimate_no_navigation_keys(tmp_path):
    ev = []
    s = T("vehicle_state_t")()
    s.utime = 0
    ev.append(("STATE_TRUTH", s, 1))
    m = metrics.compute_metrics(logs.write_log(tmp_path / "run.lcmlog", ev))
    assert m["nav_horizontal_error_rms_m"] is None and m["nav_nees_mean"] is None
