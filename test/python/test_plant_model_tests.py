"""The thesis model-test table through `auvsil_plant --open-loop` and the Python tool."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from auvsil import model_tests

BINARY = model_tests.find_binary()
needs_binary = pytest.mark.skipif(BINARY is None, reason="auvsil_plant not built")


@needs_binary
def test_table_inside_bands(tmp_path: Path) -> None:
    data = model_tests.run_all(BINARY, workdir=tmp_path)
    rows = model_tests.evaluate(data)
    bad = [r for r in rows if not r.ok]
    assert not bad, model_tests.format_table(rows)
    assert len(rows) == 15
    # The table names every test.
    assert {r.test for r in rows} == {1, 2, 3, 4}


@needs_binary
def test_plots_written(tmp_path: Path) -> None:
    data = model_tests.run_all(BINARY, workdir=tmp_path)
    files = model_tests.plot(data, tmp_path / "plots")
    assert [f.name for f in files] == [f"model_test{i}.png" for i in range(1, 5)]
    assert all(f.stat().st_size > 10_000 for f in files)


@needs_binary
def test_csv_header_and_rate(tmp_path: Path) -> None:
    inputs = tmp_path / "in.yaml"
    inputs.write_text(
        "initial: {u_mps: 2.05, depth_m: 100}\n"
        "steps:\n"
        "  - {t_s: 0, fins_deg: [0, 0, 0, 0], propeller_rps: 2.65}\n"
        "  - {t_s: 10, fins_deg: [12.5, 12.5, 0, 0], propeller_rps: 2.65}\n")
    out = tmp_path / "out.csv"
    subprocess.run([str(BINARY), "--open-loop", str(inputs), "--duration", "20", "--csv",
                    str(out)], check=True)
    cols = model_tests.load_csv(out)
    for name in ["utime", "north_m", "east_m", "depth_m", "roll_rad", "pitch_rad", "yaw_rad",
                 "u_mps", "v_mps", "w_mps", "p_radps", "q_radps", "r_radps", "fin_top_rad",
                 "fin_bottom_rad", "fin_port_rad", "fin_starboard_rad", "propeller_rps"]:
        assert name in cols
    assert len(cols["utime"]) == 201  # 10 Hz for 20 s, both ends
    assert cols["utime"][1] - cols["utime"][0] == 100_000
    assert cols["fin_top_rad"][100] == 0.0
    assert cols["fin_top_rad"][-1] == pytest.approx(0.2181661565, abs=1e-9)
    assert abs(cols["r_radps"][-1]) > 0.02  # turning (propeller still spinning up from 0)


@needs_binary
def test_bad_inputs_give_clear_errors(tmp_path: Path) -> None:
    inputs = tmp_path / "bad.yaml"
    inputs.write_text("steps:\n  - {t_s: 0, fins_deg: [0, 0, 0], propeller_rps: 2.65}\n")
    res = subprocess.run([str(BINARY), "--open-loop", str(inputs), "--duration", "5", "--csv",
                          str(tmp_path / "o.csv")], capture_output=True, text=True)
    assert res.returncode != 0
    assert "bad.yaml" in res.stderr and "fins_deg" in res.stderr
    res = subprocess.run([str(BINARY), "--open-loop", str(inputs), "--duration", "-1", "--csv",
                          str(tmp_path / "o.csv")], capture_output=True, text=True)
    assert res.returncode == 2 and "--duration" in res.stderr
