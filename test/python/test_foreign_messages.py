"""Messages on a run's channels that no participant published (auvsil.provenance): found in
crafted logs by each of their tells, absent from real runs, and reported by tools/sil.sh
for a process that publishes into a live run without having joined it."""

from __future__ import annotations

import json
import os
import subprocess
import time

import lcm
from auvsil import logs, provenance
from auvsil.logs import lcm_type, write_log
from conftest import BUILD, REPO

SIL = REPO / "tools" / "sil.sh"
SMOKE = REPO / "config" / "scenarios" / "smoke_flat.yaml"
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1", "AUVSIL_BUILD_DIR": str(BUILD)}


def _tick(k, stop=False):
    c = lcm_type("sim_clock_t")()
    c.tick, c.utime, c.tick_period_us = k, k * 20000, 20000
    c.command = 1 if stop else 0
    return ("SIM_CLOCK", c)


def _msg(channel, type_name, utime):
    m = lcm_type(type_name)()
    m.utime = utime
    return (channel, m)


def _log(tmp_path, events):
    p = tmp_path / "run.lcmlog"
    write_log(p, [(ch, m, i) for i, (ch, m) in enumerate(events)])
    return logs.read_log(p)


def _clean_run(n=5):
    ev = []
    for k in range(n):
        ev += [
            _tick(k),
            _msg("STATE_TRUTH", "vehicle_state_t", k * 20000),
            _msg("ACTUATOR_CMD", "actuator_cmd_t", k * 20000),
        ]
        if k % 5 == 0:
            ev += [_msg("GUIDANCE", "guidance_t", k * 20000)]
    return ev + [_tick(n - 1, stop=True)]


def test_a_clean_lockstep_log_has_no_foreign_message(tmp_path):
    log = _log(tmp_path, _clean_run())
    assert provenance.foreign_messages(log) == {}
    assert provenance.foreign_messages(log, ["plant", "gnc"]) == {}


def test_each_tell_of_a_foreign_message_is_counted(tmp_path):
    ev = _clean_run()
    ev.insert(1, _msg("STATE_TRUTH", "vehicle_state_t", 20000))  # before tick 1
    ev.insert(5, _msg("STATE_TRUTH", "vehicle_state_t", 0))  # a second stamp 0
    ev.append(_msg("ACTUATOR_CMD", "actuator_cmd_t", 30000))  # between ticks
    ev.append(_msg("ACTUATOR_CMD", "actuator_cmd_t", 10**9))  # after the last tick
    ev.append(_msg("CAS_STATUS", "cas_status_t", 40000))  # the CAS is not in the run
    ev.append(_tick(9, stop=True))  # a second STOP
    log = _log(tmp_path, ev)
    found = provenance.foreign_messages(log, ["plant", "sonar", "gnc", "logger"])
    assert found == {
        "before_tick": {"STATE_TRUTH": 1},
        "duplicate": {"STATE_TRUTH": 2, "SIM_CLOCK": 1},
        "no_tick": {"ACTUATOR_CMD": 2},
        "absent_publisher": {"CAS_STATUS": 1},
    }
    assert provenance.total(found) == 7
    # Without the participants the absent publisher is not known; everything else is.
    assert "absent_publisher" not in provenance.foreign_messages(log)
    # A log replayed into a run: the replay publishes channels of others.
    assert "absent_publisher" not in provenance.foreign_messages(log, ["gnc", "replay"])


def test_sil_reports_a_process_publishing_into_a_live_run(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [
            str(SIL),
            "run",
            str(SMOKE),
            "--no-cas",
            "--out",
            str(out),
            "--no-plots",
            "--speed",
            "4",
            "--max-time-s",
            "8",
        ],
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url_file = out / "bus.url"
        deadline = time.monotonic() + 30
        while not url_file.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.8)
        bus = lcm.LCM(url_file.read_text().strip())
        ref = lcm_type("autopilot_ref_t")()  # the CAS's channel, in a run without the CAS
        ref.utime = 1_000_000
        bus.publish("AUTOPILOT_REF", ref.encode())
        state = lcm_type("vehicle_state_t")()  # the plant's stamp 0 a second time
        bus.publish("STATE_TRUTH", state.encode())
        state.utime = 10**12  # a stamp the run never reaches
        bus.publish("STATE_TRUTH", state.encode())
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, stderr
    m = json.loads((out / "metrics.json").read_text())
    kinds = m["foreign_message_kinds"]
    assert kinds["absent_publisher"] == {"AUTOPILOT_REF": 1}
    assert kinds["no_tick"] == {"STATE_TRUTH": 1}
    assert sum(kinds.get(k, {}).get("STATE_TRUTH", 0) for k in ("before_tick", "duplicate")) == 1
    assert m["foreign_messages"] == 3
    assert (
        "sil.sh: warning: 3 messages on the run's channels that no participant published" in stderr
    )
    assert "absent_publisher: AUTOPILOT_REF 1" in stderr


def test_a_run_without_intruders_reports_none(tmp_path):
    out = tmp_path / "run"
    res = subprocess.run(
        [
            str(SIL),
            "run",
            str(SMOKE),
            "--host",
            "--out",
            str(out),
            "--no-plots",
            "--max-time-s",
            "5",
        ],
        env=ENV,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["foreign_messages"] == 0 and m["foreign_message_kinds"] == {}
    assert "warning" not in res.stderr
