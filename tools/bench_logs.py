"""Benchmark of auvsil.logs: events per second to index and decode a run log.

    .venv/bin/python tools/bench_logs.py [--sim-s 600] [--log FILE]

Without --log it crafts a log with the message mix of a lockstep run (per 20 ms
tick: SIM_CLOCK, 4 SIM_ACK, STATE_TRUTH, STATE_EST, ACTUATOR_CMD; at 10 Hz
SONAR_RANGES, GUIDANCE, AUTOPILOT_REF, CAS_STATUS, CLEARANCE_TRUTH; FLS_IMAGE at
5 Hz with a 2 kB picture) and prints events/s for indexing only and for
indexing plus decoding every channel (the target is >= 200,000 events/s).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from auvsil import logs  # noqa: E402


def craft(path: Path, sim_s: float) -> int:
    import lcm

    T = logs.lcm_type
    clock, ack, st, act = T("sim_clock_t")(), T("tick_ack_t")(), T("vehicle_state_t")(), \
        T("actuator_cmd_t")()
    rng, gd, ref, cas, clr, img = (T("sonar_ranges_t")(), T("guidance_t")(),
                                   T("autopilot_ref_t")(), T("cas_status_t")(),
                                   T("clearance_t")(), T("sonar_image_t")())
    cas.mode_name, cas.reason = "transit", "waypoint leg"
    img.encoding, img.data = "png", bytes(range(256)) * 8
    img.n_bytes = len(img.data)
    clock.tick_period_us = 20000
    ev = lcm.EventLog(str(path), "w", overwrite=True)
    n = 0
    ticks = int(sim_s * 50)
    for k in range(ticks):
        ut = k * 20000
        recv = 1_700_000_000_000_000 + k * 400

        def w(ch, m, ut=ut, recv=recv):
            m.utime = ut
            ev.write_event(recv, ch, m.encode())

        clock.tick = k
        w("SIM_CLOCK", clock)
        st.north_m = k * 0.04
        w("STATE_TRUTH", st)
        w("STATE_EST", st)
        w("ACTUATOR_CMD", act)
        n += 4
        if k % 5 == 0:
            for ch, m in (("SONAR_RANGES", rng), ("GUIDANCE", gd), ("AUTOPILOT_REF", ref),
                          ("CAS_STATUS", cas), ("CLEARANCE_TRUTH", clr)):
                w(ch, m)
            n += 5
        if k % 10 == 0:
            w("FLS_IMAGE", img)
            n += 1
        for node in ("plant", "sonar", "gnc", "cas"):
            ack.tick, ack.node = k, node
            w("SIM_ACK", ack)
            n += 1
    ev.close()
    return n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-s", type=float, default=600.0, help="simulated seconds to craft")
    ap.add_argument("--log", help="benchmark this log instead of a crafted one")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(a.log) if a.log else Path(tmp) / "bench.lcmlog"
        if not a.log:
            t0 = time.perf_counter()
            n = craft(path, a.sim_s)
            print(f"crafted {n} events ({a.sim_s:.0f} s simulated, "
                  f"{path.stat().st_size / 1e6:.1f} MB) in {time.perf_counter() - t0:.1f} s")
        best_index = best_all = float("inf")
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            log = logs.read_log(path)
            t1 = time.perf_counter()
            log.decode_all()
            t2 = time.perf_counter()
            best_index = min(best_index, t1 - t0)
            best_all = min(best_all, t2 - t0)
        n = log.n_events
        print(f"events: {n}")
        print(f"index only:        {n / best_index:12,.0f} events/s ({best_index:.3f} s)")
        print(f"index + decode all: {n / best_all:12,.0f} events/s ({best_all:.3f} s)")
        target = 200_000
        verdict = "meets" if n / best_all >= target else "MISSES"
        print(f"target {target:,} events/s: {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
