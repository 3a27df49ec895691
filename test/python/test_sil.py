"""tools/sil.sh end to end: argument checks, a short run through the real processes with
the log written in lcm-logger's format and read back with lcm.EventLog, nothing lost,
the same bytes from run to run, and a clean stop on SIGINT."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time

import lcm
import pytest
from auvsil import fls
from conftest import REPO

SIL = REPO / "tools" / "sil.sh"
SMOKE = REPO / "config" / "scenarios" / "smoke_flat.yaml"
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1"}


def sil(*args, timeout=300, **kw):
    return subprocess.run([str(SIL), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=ENV, **kw)


def auvsil_processes(marker: str) -> list[str]:
    """Command lines of live auvsil_* / lcm-logger processes that mention marker."""
    out = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            cmd = open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if marker in cmd and ("auvsil_" in cmd or "lcm-logger" in cmd):
            out.append(cmd)
    return out


@pytest.mark.parametrize("args,needle", [
    ([], "usage"),
    (["bogus"], "unknown command"),
    (["run"], "give a scenario"),
    (["run", "/nonexistent.yaml"], "no scenario file"),
    (["run", SMOKE, "--speed", "fast"], "--speed needs a number"),
    (["run", SMOKE, "--frobnicate"], "unknown option"),
    (["run", SMOKE, "--host", "--realtime"], "do not go together"),
])
def test_refuses_bad_arguments(args, needle):
    res = sil(*args)
    assert res.returncode == 2
    assert needle in res.stderr


def test_run_logs_scores_and_stops(tmp_path):
    out = tmp_path / "run"
    res = sil("run", SMOKE, "--out", out, "--no-plots")
    assert res.returncode == 0, res.stderr
    assert "smoke_flat" in res.stdout
    log = out / "run.lcmlog"
    assert log.stat().st_size > 0
    # Read back with lcm.EventLog and the generated Python types.
    from auvsil import sim_clock_t, vehicle_state_t

    counts: dict[str, int] = {}
    last_state = None
    stop = None
    for ev in lcm.EventLog(str(log), "r"):
        counts[ev.channel] = counts.get(ev.channel, 0) + 1
        if ev.channel == "STATE_TRUTH":
            last_state = vehicle_state_t.decode(ev.data)
        if ev.channel == "SIM_CLOCK":
            c = sim_clock_t.decode(ev.data)
            if c.command == sim_clock_t.COMMAND_STOP:
                stop = c
    assert stop is not None, "the STOP tick is in the log"
    ticks = counts["SIM_CLOCK"] - 1
    # 50 Hz state every tick, 10 Hz sonar: nothing lost on the way to the log.
    assert counts["STATE_TRUTH"] == ticks
    assert abs(counts["SONAR_RANGES"] - ticks / 5) <= 1
    assert last_state is not None and last_state.utime == (ticks - 1) * 20000
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("scenario", "completed", "collided", "min_clearance_m", "critical_violation_s",
                "xte_rms_m", "sim_time_s", "wall_time_s", "rt_factor", "cas_mode_time_s"):
        assert key in metrics
    assert metrics["scenario"] == "smoke_flat"
    assert json.loads((out / "clock.json").read_text())["status"] == "ended"
    assert auvsil_processes(str(out)) == []


def payloads(log) -> dict[str, list[bytes]]:
    """Every channel's payloads in order; FLS_IMAGE by what its PNG shows (fls.canonical)."""
    out: dict[str, list[bytes]] = {}
    for ev in lcm.EventLog(str(log), "r"):
        if ev.channel != "LCM_SELF_TEST":
            data = fls.canonical(ev.data) if ev.channel == "FLS_IMAGE" else ev.data
            out.setdefault(ev.channel, []).append(data)
    return out


def test_two_runs_give_the_same_bytes(tmp_path):
    for name in ("a", "b"):
        res = sil("run", SMOKE, "--out", tmp_path / name, "--no-plots")
        assert res.returncode == 0, res.stderr
    a, b = payloads(tmp_path / "a" / "run.lcmlog"), payloads(tmp_path / "b" / "run.lcmlog")
    assert sorted(a) == sorted(b)
    for ch in a:
        assert a[ch] == b[ch], f"{ch} differs between two runs of the same scenario"


def test_memq_host_gives_the_same_bytes_as_processes(tmp_path):
    for name, extra in (("procs", []), ("host", ["--host"])):
        res = sil("run", SMOKE, "--out", tmp_path / name, "--no-plots", *extra)
        assert res.returncode == 0, res.stderr
    a = payloads(tmp_path / "procs" / "run.lcmlog")
    b = payloads(tmp_path / "host" / "run.lcmlog")
    assert sorted(a) == sorted(b)
    for ch in a:
        assert a[ch] == b[ch], f"{ch} differs between separate processes and the memq host"


def test_stock_lcm_logger_still_works(tmp_path):
    res = sil("run", SMOKE, "--out", tmp_path / "run", "--no-plots", "--lcm-logger")
    assert res.returncode == 0, res.stderr
    channels = {ev.channel for ev in lcm.EventLog(str(tmp_path / "run" / "run.lcmlog"), "r")}
    assert {"STATE_TRUTH", "SONAR_RANGES", "SIM_CLOCK"} <= channels


def test_sigint_stops_everything_and_keeps_the_log(tmp_path):
    out = tmp_path / "run"
    # SIGINT at its default in the child whatever this process inherited: bash cannot trap a
    # signal that was ignored when it started (a harness run in the background ignores it).
    proc = subprocess.Popen([str(SIL), "run", str(SMOKE), "--out", str(out), "--speed", "1",
                             "--no-plots"], env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    url_file = out / "bus.url"
    deadline = time.time() + 30
    while not url_file.exists() and time.time() < deadline:
        time.sleep(0.1)
    time.sleep(3.0)
    url = url_file.read_text().strip()
    assert auvsil_processes(url), "the run is going"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    time.sleep(0.5)
    assert auvsil_processes(url) == [], "orphaned processes"
    events = list(lcm.EventLog(str(out / "run.lcmlog"), "r"))
    states = [e for e in events if e.channel == "STATE_TRUTH"]
    assert len(states) > 50, "the log was flushed"
