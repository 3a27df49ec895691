"""tools/auvsil/autopilot_figures.py: metrics on known step responses, CSV round trip, plots."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from auvsil import autopilot_figures as af

REPO = Path(__file__).resolve().parents[2]


def synthetic_run(name="lq_torque_alloc_roll", tau=3.0, roll_peak=0.01, pitch_offset=0.02):
    """First-order responses to a step at t = 10 s: yaw 90 deg, pitch 45 deg."""
    t = np.arange(0.0, 80.0, 0.02)
    s = np.clip(t - 10.0, 0.0, None)
    step = (t >= 10.0).astype(float)
    yaw_ref = step * math.pi / 2
    pitch_ref = step * math.pi / 4
    yaw = yaw_ref * (1 - np.exp(-s / tau))
    pitch = (pitch_ref - pitch_offset * step) * (1 - np.exp(-s / tau))
    roll = roll_peak * np.exp(-s / 5.0) * np.sin(s) * step
    return af.Run(name, t, roll, pitch, yaw, np.zeros_like(t), pitch_ref, yaw_ref,
                  np.zeros((len(t), 4)))


def test_metrics_of_first_order_responses():
    m = af.metrics(synthetic_run(tau=3.0))
    # 90 % rise of a first-order lag: tau ln 10; yaw settles into 5 %: tau ln 20.
    assert m.yaw_rise_s == pytest.approx(3.0 * math.log(10), abs=0.03)
    assert m.yaw_settling_s == pytest.approx(3.0 * math.log(20), abs=0.03)
    assert m.steady_pitch_error_rad == pytest.approx(0.02, abs=1e-4)
    assert m.steady_yaw_error_rad < 1e-6
    assert 0.003 < m.peak_roll_rad <= 0.01


def test_unsettled_run_reports_none_and_flat_references_fail():
    r = synthetic_run(tau=200.0)
    m = af.metrics(r)
    assert m.yaw_settling_s is None and m.yaw_rise_s is None
    r.pitch_ref[:] = 0.0
    r.yaw_ref[:] = 0.0
    with pytest.raises(af.FigureError):
        af.metrics(r)


def test_csv_round_trip_table_and_plot(tmp_path):
    r = synthetic_run("lq_rudder")
    path = tmp_path / "autopilot_lq_rudder.csv"
    cols = ["t_s", "roll_rad", "pitch_rad", "yaw_rad", "roll_ref_rad", "pitch_ref_rad",
            "yaw_ref_rad", "fin_top_rad", "fin_bottom_rad", "fin_port_rad", "fin_starboard_rad"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for i in range(len(r.t_s)):
            w.writerow([r.t_s[i], r.roll[i], r.pitch[i], r.yaw[i], 0, r.pitch_ref[i],
                        r.yaw_ref[i], 0, 0, 0, 0])
    back = af.read_csv_run(path)
    assert back.name == "lq_rudder"
    assert af.metrics(back).peak_roll_rad == pytest.approx(af.metrics(r).peak_roll_rad)
    assert af.main(["--csv-dir", str(tmp_path), "--out", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "autopilot_lq_rudder.png").stat().st_size > 1000
    assert "lq_rudder" in (tmp_path / "out" / "autopilot_table.md").read_text()


def test_bad_csv_is_a_clear_error(tmp_path, capsys):
    (tmp_path / "autopilot_x.csv").write_text("t_s,roll_rad\n0,0\n")
    assert af.main(["--csv-dir", str(tmp_path), "--out", str(tmp_path / "o")]) == 1
    assert "missing column" in capsys.readouterr().err


def test_the_tool_runs_every_case_through_the_host(tmp_path):
    out = tmp_path / "figures"
    assert af.main(["--out", str(out)]) == 0
    rows = json.loads((out / "autopilot_table.json").read_text())
    assert [r["name"] for r in rows] == list(af.CASES)
    by = {r["name"]: r for r in rows}
    # Table 5.x's ordering: allocation with roll priority rolls a tenth of rudder control.
    assert by["lq_rudder"]["peak_roll_rad"] >= 10 * by["lq_torque_alloc_roll"]["peak_roll_rad"]
    assert by["feedback_linearization"]["steady_roll_rad"] < 0.001
    for name in af.CASES:
        assert by[name]["steady_pitch_error_rad"] <= 0.035
        assert (out / f"autopilot_{name}.png").stat().st_size > 10_000


def test_model_error_table_compares_each_autopilot_over_the_seeds():
    nominal = [af.metrics(synthetic_run("lq_rudder", roll_peak=0.0)),
               af.metrics(synthetic_run("feedback_linearization", roll_peak=0.0))]
    off = {s: [af.Metrics(m.name, m.peak_roll_rad, 1e-4 * s * (i + 1), 0.01 * s, 0.0,
                          None, None, None, None) for i, m in enumerate(nominal)]
           for s in (1, 2, 3)}
    md = af.model_error_markdown(nominal, off, 0.2)
    rows = [r for r in md.splitlines() if r.startswith("| lq_") or r.startswith("| feed")]
    assert len(rows) == 2 and "+-20% off (mean over 3 seeds)" in md
    # lq_rudder: mean of 1e-4, 2e-4, 3e-4; worst 3e-4; worst pitch error 0.03.
    assert rows[0].split("|")[3].strip() == "0.000200"
    assert rows[0].split("|")[4].strip() == "0.000300"
    assert rows[0].split("|")[5].strip() == "0.0300"
    assert rows[1].split("|")[4].strip() == "0.000600"
