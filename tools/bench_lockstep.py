"""Lockstep throughput benchmark: prints ticks per second side by side for

* C++ over udpm: auvsil_clock and 4 auvsil_testnode processes on a fresh bus;
* C++ over memq: the single-process host with 4 test participants;
* the Python reference: a minimal Python lockstep master and 4 Python
  participants speaking the same protocol over udpm (SIM_CLOCK on the bus,
  SIM_JOIN/SIM_ACK on the control bus, port + 1).

Goals: udpm >= 10,000 ticks/s and >= 2x the Python reference;
memq >= 200,000 ticks/s. Usage: .venv/bin/python tools/bench_lockstep.py [--ticks N] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from auvsil import bus  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(os.environ.get("AUVSIL_BUILD_DIR", ROOT / "build" / "release")) / "bin"


def fresh_url() -> str:
    return bus.fresh_url()


def control_of(url: str) -> str:
    head, rest = url.rsplit(":", 1)
    port, query = rest.split("?", 1)
    return f"{head}:{int(port) + 1}?{query}"


def cpp_udpm(ticks: int, participants: int) -> float:
    url = fresh_url()
    names = [f"p{i}" for i in range(participants)]
    nodes = [
        subprocess.Popen([str(BIN / "auvsil_testnode"), "--url", url, "--name", n, "--rate", "50"])
        for n in names
    ]
    out = subprocess.run(
        [str(BIN / "auvsil_clock"), "--url", url, "--participants", ",".join(names),
         "--max-time-s", str((ticks - 1) * 0.02)],
        capture_output=True, text=True, check=True,
    ).stdout
    for n in nodes:
        n.wait(timeout=10)
    summary = json.loads(out.strip().splitlines()[-1])
    return summary["ticks"] / summary["wall_time_s"]


def cpp_memq(ticks: int, participants: int) -> float:
    out = subprocess.run(
        [str(BIN / "bench_lockstep_memq"), str(participants), str(ticks)],
        capture_output=True, text=True, check=True,
    ).stdout
    return json.loads(out)["ticks_per_s"]


def py_participant(url: str, name: str) -> None:
    import lcm
    from auvsil import node_join_t, sim_clock_t, tick_ack_t

    bus, control = lcm.LCM(url), lcm.LCM(control_of(url))
    state = {"run": True, "started": False}

    def on_clock(_channel, data):
        c = sim_clock_t.decode(data)
        state["started"] = True
        if c.command == sim_clock_t.COMMAND_STOP:
            state["run"] = False
            return
        a = tick_ack_t()
        a.utime, a.tick, a.node, a.status = c.utime, c.tick, name, tick_ack_t.STATUS_OK
        control.publish("SIM_ACK", a.encode())

    bus.subscribe("SIM_CLOCK", on_clock)
    j = node_join_t()
    j.node, j.rate_hz, j.pid = name, 50.0, os.getpid()
    while not state["started"]:
        control.publish("SIM_JOIN", j.encode())
        bus.handle_timeout(50)
    while state["run"]:
        bus.handle()


def py_reference(ticks: int, participants: int) -> float:
    import lcm
    from auvsil import node_join_t, sim_clock_t, tick_ack_t

    url = fresh_url()
    names = {f"p{i}" for i in range(participants)}
    procs = [
        subprocess.Popen([sys.executable, __file__, "--participant", url, n]) for n in sorted(names)
    ]
    bus, control = lcm.LCM(url), lcm.LCM(control_of(url))
    joined: set[str] = set()
    waiting: set[str] = set()
    control.subscribe("SIM_JOIN", lambda _c, d: joined.add(node_join_t.decode(d).node))

    def on_ack(_c, d):
        waiting.discard(tick_ack_t.decode(d).node)

    control.subscribe("SIM_ACK", on_ack)
    while joined != names:
        control.handle_timeout(100)
    clock = sim_clock_t()
    clock.tick_period_us = 20000
    t0 = time.perf_counter()
    for k in range(ticks):
        clock.tick, clock.utime = k, k * 20000
        waiting = set(names)
        bus.publish("SIM_CLOCK", clock.encode())
        while waiting:
            control.handle()
    wall = time.perf_counter() - t0
    clock.command = sim_clock_t.COMMAND_STOP
    bus.publish("SIM_CLOCK", clock.encode())
    for p in procs:
        p.wait(timeout=10)
    return ticks / wall


def main() -> None:
    if len(sys.argv) == 4 and sys.argv[1] == "--participant":
        py_participant(sys.argv[2], sys.argv[3])
        return
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--ticks", type=int, default=20000, help="ticks per udpm run (memq runs 10x)")
    ap.add_argument("--participants", type=int, default=4)
    ap.add_argument("--json", action="store_true", help="print the three figures as JSON")
    args = ap.parse_args()
    n = args.participants
    py = py_reference(args.ticks // 4, n)
    udpm = cpp_udpm(args.ticks, n)
    memq = cpp_memq(args.ticks * 10, n)
    if args.json:
        print(json.dumps({"lockstep_ticks_per_s_udpm": udpm, "lockstep_ticks_per_s_memq": memq,
                          "python_reference_ticks_per_s": py, "participants": n}))
        return
    print(f"lockstep ticks/s with {n} participants on this {os.cpu_count()}-core machine")
    print(f"{'run':<40}{'ticks/s':>12}{'vs Python':>11}{'goal':>12}")
    print(f"{'Python reference (udpm, processes)':<40}{py:>12,.0f}{1.0:>10.1f}x{'':>12}")
    print(f"{'C++ udpm (processes)':<40}{udpm:>12,.0f}{udpm / py:>10.1f}x{'>= 10,000':>12}")
    print(f"{'C++ memq (one process)':<40}{memq:>12,.0f}{memq / py:>10.1f}x{'>= 200,000':>12}")


if __name__ == "__main__":
    main()
