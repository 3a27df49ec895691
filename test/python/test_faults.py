"""Fault logs: written by auvsil.faults, replayed by auvsil_faults on lockstep ticks."""

from __future__ import annotations

import subprocess
import threading

import lcm
import pytest
from auvsil.faults import make_fault, write_fault_log
from conftest import BIN


def test_bad_fault_specs_are_refused():
    for bad in ({"t_s": -1, "target": "fls", "kind": "dropout"},
                {"t_s": 1, "target": "radar", "kind": "dropout"},
                {"t_s": 1, "target": "fls", "kind": "explode"},
                {"t_s": "nan", "target": "fls", "kind": "bias"},
                {"t_s": 1, "target": "fls", "kind": "bias", "colour": "red"}):
        with pytest.raises(ValueError):
            make_fault(bad)


def test_replayer_publishes_each_fault_on_its_tick(tmp_path, bus_url):
    from auvsil import fault_t

    log = tmp_path / "f.lcmlog"
    write_fault_log(log, [{"t_s": 2.5, "target": "fls", "kind": "dropout", "duration_s": 2},
                          {"t_s": 0.51, "target": "nav_position", "kind": "bias", "value": 3}])
    got: list = []
    bus = lcm.LCM(bus_url)
    bus.subscribe("FAULTS", lambda _c, d: got.append(fault_t.decode(d)))
    stop = threading.Event()

    def pump_bus():
        while not stop.is_set():
            bus.handle_timeout(20)

    pump = threading.Thread(target=pump_bus)
    pump.start()
    node = subprocess.Popen([BIN / "auvsil_faults", "--url", bus_url, "--log", log])
    clock = subprocess.run([BIN / "auvsil_clock", "--url", bus_url, "--participants", "faults",
                            "--max-time-s", "2"], capture_output=True, text=True, timeout=30)
    assert clock.returncode == 0, clock.stderr
    node.wait(timeout=10)
    stop.set()
    pump.join()
    # Published 1 s of simulated time ahead (tick 0 at the latest), with the start inside.
    assert [(f.target, f.utime, f.start_utime) for f in got] == [
        ("nav_position", 0, 510000), ("fls", 1500000, 2500000)]
    assert got[0].value == 3.0 and got[1].duration_s == 2.0


def test_replayer_refuses_a_bad_fault_before_the_run(tmp_path):
    from auvsil import fault_t
    from auvsil.faults import write_faults

    bad = fault_t()
    bad.start_utime = bad.utime = 1_000_000
    bad.target, bad.kind, bad.value = "fin_top", fault_t.KIND_STUCK, 2.0  # > pi/2 rad
    bad.beam_first = bad.beam_last = -1
    log = tmp_path / "bad.lcmlog"
    write_faults(log, [bad])
    res = subprocess.run([BIN / "auvsil_faults", "--log", log], capture_output=True, text=True,
                         timeout=10)
    assert res.returncode == 2
    assert "fin_top" in res.stderr and "value 2 must be in" in res.stderr


def test_replayer_refuses_a_missing_log(tmp_path):
    res = subprocess.run([BIN / "auvsil_faults", "--log", tmp_path / "none.lcmlog"],
                         capture_output=True, text=True, timeout=10)
    assert res.returncode == 2
    assert "none.lcmlog: fault log does not exist" in res.stderr
