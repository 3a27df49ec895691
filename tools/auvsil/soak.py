"""Soak runs: a long lawn-mower mission in lockstep and a stretch in real time, measured.

    python -m auvsil.soak                          # 2 h simulated lockstep + 10 min real time
    python -m auvsil.soak --sim-s 240 --realtime-s 30   # the short version of the test suite

Both parts run ``tools/sil.sh run`` with separate processes on a udpm bus (FLS images on, as
configured) over the lawn-mower route of ``config/scenarios/lawnmower.yaml``, repeated until
the time is up. While a run goes, the resident set size (VmRSS) of every auvsil process is
sampled from /proc. After it, the run's log is read:

- lost messages: on every periodic channel, the stamps missing between consecutive messages
  (a gap of g periods counts g - 1) plus stamps that came twice;
- tick jitter (real time only): |wall interval - simulated interval| between consecutive
  SIM_CLOCK messages, as the logger received them.

The rules (exit 1 when one fails): every process's RSS grows less than 5 % after the warm-up
(the first 20 % of the run), no message is lost in either part, and the real-time tick jitter
has p99 below 2 ms. The figures are printed and written to OUT/soak.json (docs/soak.md).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from auvsil import logs

REPO = Path(__file__).resolve().parents[2]
RSS_GROWTH_MAX = 0.05
JITTER_P99_MAX_S = 0.002
WARM_UP_FRACTION = 0.2
# The lawn-mower loop: north 300 m, east 60 m, back south, east 60 m (about 6 min at 2 m/s).
LOOP = [(300.0, 0.0), (300.0, 60.0), (0.0, 60.0), (0.0, 0.0)]


def soak_scenario(duration_s: float, path: Path) -> Path:
    """config/scenarios/lawnmower.yaml with the loop repeated to last duration_s."""
    base = REPO / "config/scenarios/lawnmower.yaml"
    doc = yaml.safe_load(base.read_text())
    doc["name"] = "soak"
    doc["terrain"]["bottom"] = str((base.parent / doc["terrain"]["bottom"]).resolve())
    loops = int(math.ceil(duration_s / 300.0)) + 1
    doc["waypoints"] = [{"north_m": n, "east_m": e, "altitude_m": 20.0}
                        for _ in range(loops) for n, e in LOOP]
    doc["max_time_s"] = float(duration_s)
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _children(root: int) -> dict[int, str]:
    """pid -> program name of every auvsil_* process below root."""
    parent, name = {}, {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            stat = Path(f"/proc/{d}/stat").read_text()
            argv0 = Path(f"/proc/{d}/cmdline").read_bytes().split(b"\0")[0].decode()
        except (OSError, UnicodeDecodeError):
            continue
        parent[int(d)] = int(stat.rsplit(")", 1)[1].split()[1])
        name[int(d)] = os.path.basename(argv0)
    out = {}
    for pid, prog in name.items():
        p = pid
        while p > 1 and p != root:
            p = parent.get(p, 0)
        if p == root and prog.startswith("auvsil_"):
            out[pid] = prog
    return out


def _rss_kb(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        pass
    return None


def run_sampled(scenario: Path, out: Path, realtime: bool, interval_s: float) -> dict:
    """Runs tools/sil.sh, sampling every process's RSS; returns the samples and the status."""
    cmd = [str(REPO / "tools/sil.sh"), "run", str(scenario), "--no-plots", "--out", str(out)]
    if realtime:
        cmd.append("--realtime")
    t0 = time.monotonic()
    samples: dict[str, list[tuple[float, int]]] = {}
    with open(out.parent / f"{out.name}.sil.log", "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        try:
            while proc.poll() is None:
                for pid, prog in _children(proc.pid).items():
                    rss = _rss_kb(pid)
                    if rss is not None:
                        samples.setdefault(prog.removeprefix("auvsil_"), []).append(
                            (time.monotonic() - t0, rss))
                time.sleep(interval_s)
        except BaseException:  # Ctrl-C: sil.sh stops every process and keeps the log
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=60)
            raise
    clock = json.loads((out / "clock.json").read_text()) if (out / "clock.json").exists() else {}
    return {"rc": proc.returncode, "wall_s": time.monotonic() - t0, "clock": clock,
            "samples": samples}


def rss_figures(samples: dict[str, list[tuple[float, int]]]) -> dict[str, dict]:
    """Per process: RSS at the end of the warm-up, the largest after it, the growth."""
    out = {}
    for prog, rows in sorted(samples.items()):
        t = np.array([r[0] for r in rows])
        rss = np.array([r[1] for r in rows], dtype=float)
        # Warm-up: the first 20 % of the process's own sampled span.
        after = t >= t[0] + WARM_UP_FRACTION * (t[-1] - t[0])
        warm = rss[after][0]
        peak = rss[after].max()
        out[prog] = {"samples": int(len(rss)), "rss_start_kb": int(rss[0]),
                     "rss_warm_kb": int(warm), "rss_max_after_warm_kb": int(peak),
                     "rss_end_kb": int(rss[-1]), "growth": float(peak / warm - 1.0)}
    return out


def lost_messages(log: logs.Log) -> dict[str, dict]:
    """Per periodic channel: messages, stamps missing between consecutive ones, duplicates."""
    out = {}
    for name in log.channels:
        ch = log[name]
        if len(ch) < 10 or ch.type is None or "utime" not in ch:
            continue
        stamps = np.asarray(ch["utime"], dtype=np.int64)
        if "command" in ch:  # SIM_CLOCK: the stop command repeats the last tick's stamp
            stamps = stamps[np.asarray(ch["command"]) == 0]
        stamps = np.sort(stamps)
        d = np.diff(stamps)
        period = int(np.median(d))
        if period <= 0 or np.mean(np.abs(d - period) < 1) < 0.5:
            continue  # not periodic (FAULTS, sporadic status)
        gaps = d[d > period]
        missing = int(np.sum(np.round(gaps / period) - 1))
        out[name] = {"messages": int(len(ch)), "period_us": period, "missing": missing,
                     "duplicates": int(np.sum(d == 0)), "decode_errors": int(ch.n_bad)}
    return out


def tick_jitter(log: logs.Log) -> dict:
    """|wall interval - simulated interval| between consecutive SIM_CLOCK ticks [s]."""
    clk = log["SIM_CLOCK"]
    keep = np.asarray(clk["command"]) == 0
    recv = np.asarray(clk.recv_utime, dtype=np.int64)[keep]
    sim = np.asarray(clk["utime"], dtype=np.int64)[keep]
    j = np.abs(np.diff(recv) - np.diff(sim)) * 1e-6
    return {"ticks": int(len(sim)), "p50_s": float(np.percentile(j, 50)),
            "p99_s": float(np.percentile(j, 99)), "max_s": float(j.max())}


def soak_part(label: str, duration_s: float, out: Path, realtime: bool, interval_s: float,
              keep_log: bool) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    scen = soak_scenario(duration_s, out / f"{label}_scenario.yaml")
    run = run_sampled(scen, out / label, realtime, interval_s)
    res = {"mode": "realtime" if realtime else "lockstep", "sim_s": duration_s,
           "wall_s": round(run["wall_s"], 1), "sil_rc": run["rc"], "clock": run["clock"],
           "rss": rss_figures(run["samples"])}
    log_path = out / label / "run.lcmlog"
    if log_path.exists():
        log = logs.read_log(log_path)
        res["channels"] = lost_messages(log)
        res["lost"] = sum(c["missing"] + c["duplicates"] for c in res["channels"].values())
        if realtime:
            res["jitter"] = tick_jitter(log)
        del log
        if not keep_log:
            log_path.unlink()
    return res


def verdict(res: dict, sim_s: float) -> list[str]:
    """The rules a part breaks (empty: it passes)."""
    bad = []
    if res["sil_rc"] != 0 or res["clock"].get("status") != "ended":
        bad.append(f"{res['mode']}: the run did not end normally: {res['clock']}")
    elif res["clock"].get("sim_time_s", 0.0) < sim_s - 0.1:
        bad.append(f"{res['mode']}: ended at {res['clock'].get('sim_time_s')} s, not {sim_s} s")
    for prog, r in res["rss"].items():
        if r["growth"] >= RSS_GROWTH_MAX:
            bad.append(f"{res['mode']}: {prog} RSS grew {100 * r['growth']:.1f} % after warm-up")
    if res.get("lost", 1) != 0:
        bad.append(f"{res['mode']}: {res.get('lost', 'no log:')} messages lost")
    if "jitter" in res and res["jitter"]["p99_s"] >= JITTER_P99_MAX_S:
        bad.append(f"{res['mode']}: tick jitter p99 {1e3 * res['jitter']['p99_s']:.2f} ms")
    return bad


def summary_lines(res: dict) -> list[str]:
    lines = [f"{res['mode']}: {res['clock'].get('sim_time_s', 0):g} of {res['sim_s']:g} s "
             f"simulated in {res['wall_s']:g} s wall, run {res['clock'].get('status')} "
             f"({res['clock'].get('reason')}), lost messages {res.get('lost')}"]
    for prog, r in res["rss"].items():
        lines.append(f"  {prog:<11} RSS {r['rss_warm_kb'] / 1024:7.1f} MiB after warm-up, max "
                     f"{r['rss_max_after_warm_kb'] / 1024:7.1f} MiB, growth "
                     f"{100 * r['growth']:+.2f} % ({r['samples']} samples)")
    if "jitter" in res:
        j = res["jitter"]
        lines.append(f"  tick jitter over {j['ticks']} ticks: p50 {1e3 * j['p50_s']:.3f} ms, "
                     f"p99 {1e3 * j['p99_s']:.3f} ms, max {1e3 * j['max_s']:.3f} ms; late acks "
                     f"{res['clock'].get('late_acks')}")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.soak",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--sim-s", type=float, default=7200.0,
                    help="simulated seconds of the lockstep part (0: skip; default 7200)")
    ap.add_argument("--realtime-s", type=float, default=600.0,
                    help="seconds of the real-time part (0: skip; default 600)")
    ap.add_argument("--out", default="runs/soak", help="folder for the runs and soak.json")
    ap.add_argument("--interval-s", type=float, default=2.0, help="RSS sampling period")
    ap.add_argument("--keep-logs", action="store_true", help="keep the runs' run.lcmlog")
    a = ap.parse_args(argv)
    out = Path(a.out)
    results, bad = {}, []
    for label, dur, rt in (("lockstep", a.sim_s, False), ("realtime", a.realtime_s, True)):
        if dur <= 0:
            continue
        res = soak_part(label, dur, out, rt, a.interval_s, a.keep_logs)
        results[label] = res
        bad += verdict(res, dur)
        print("\n".join(summary_lines(res)), flush=True)
    results["failures"] = bad
    (out / "soak.json").write_text(json.dumps(results, indent=1))
    for b in bad:
        print("FAIL:", b)
    print("soak:", "passed" if not bad else "FAILED", f"(figures in {out / 'soak.json'})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
