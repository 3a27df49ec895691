"""Replay a run log into chosen nodes and compare what they publish with the log.

``tools/sil.sh replay-into NODES LOG`` runs the chosen nodes (any of plant, sonar, gnc,
cas) in lockstep with ``auvsil_replay``, which publishes the log's messages on every other
channel at their recorded stamps; it records the nodes' outputs and compares them with the
log's (docs/replay.md). This module holds the Python side of it:

    python -m auvsil.replay compare RECORDED.lcmlog REFERENCE.lcmlog \\
        --channels AUTOPILOT_REF,CAS_STATUS [--json]
        # per channel: messages in each, identical ones, the first difference (utime, field,
        # both values); exit 0 identical, 1 different, 2 bad input
    python -m auvsil.replay strip IN.lcmlog -o OUT.lcmlog --drop-channels FLS_IMAGE[,...]
        [--sim-timestamps]
        # the log without those channels (every other event byte for byte; with
        # --sim-timestamps each event's receive time is its message's utime)
    python -m auvsil.replay plan LOG --nodes gnc,cas [--bin DIR] [--scenario FILE]
        # what sil.sh replay-into needs (key=value lines): the channels the nodes publish
        # (not replayed, compared), the inputs they require from the log, the log's last
        # tick, the scenario; exit 2 with a message when the log cannot drive those nodes
    python -m auvsil.replay make-golden [--bin DIR] [--out test/golden]
        # regenerates the golden log of test/python/test_golden_replay.py and checks that
        # gnc and cas replay from it identically

Messages are paired by channel and utime (the n-th message of a stamp with the n-th of the
same stamp in the other log) and compared byte for byte; the first difference is the
earliest stamp where the bytes differ or one log has no message.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import struct
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from . import fls, logs
from .scenario import navigation_mode

REPO = Path(__file__).resolve().parents[2]
NODES = ("plant", "sonar", "gnc", "cas")
#: lockstep channels of the run itself: never replayed, never compared
RUNTIME_CHANNELS = frozenset({"SIM_CLOCK", "SIM_JOIN", "SIM_ACK", "SIM_SILENT", "LCM_SELF_TEST"})
TICK_US = 20000

GOLDEN_DIR = REPO / "test" / "golden"
GOLDEN_SCENARIO = "config/scenarios/smoke_flat.yaml"
GOLDEN_MAX_TIME_S = 30.0
GOLDEN_NODES = "gnc,cas"
GOLDEN_DROP = ("FLS_IMAGE",)
GOLDEN_LOG = "smoke_flat_30s.lcmlog"
GOLDEN_META = "golden.json"
MAKE_GOLDEN = "tools/bootstrap.sh && .venv/bin/python -m auvsil.replay make-golden"


class ReplayError(ValueError):
    """Bad input: a missing or unreadable log, an unknown node or channel, no scenario."""


def default_bin() -> Path:
    build = os.environ.get("AUVSIL_BUILD_DIR")
    return Path(build) / "bin" if build else REPO / "build" / "release" / "bin"


def _split(text: str | None) -> list[str]:
    return [s.strip() for s in (text or "").split(",") if s.strip()]


def _read(path) -> logs.Log:
    p = Path(path)
    if not p.is_file():
        raise ReplayError(f"{path}: no such log file")
    try:
        return logs.read_log(p)
    except logs.LogError as e:
        raise ReplayError(str(e)) from e


def _messages(log: logs.Log, channel: str) -> list[bytes]:
    ix = log._index.get(channel)  # noqa: SLF001 - raw spans, bad messages included
    if ix is None:
        return []
    raw = log.raw
    return [raw[o:o + n] for o, n in zip(ix[0].tolist(), ix[1].tolist(), strict=True)]


def _utime(data: bytes) -> int:
    """Every auvsil message: 8-byte fingerprint, then int64_t utime."""
    return struct.unpack_from(">q", data, 8)[0] if len(data) >= 16 else -(2**63)


# ---------------------------------------------------------------------------
# compare


@dataclass
class ChannelResult:
    channel: str
    recorded: int = 0
    reference: int = 0
    identical: int = 0
    first: dict | None = None  # utime, t_s, field, recorded, reference

    @property
    def same(self) -> bool:
        return self.first is None

    def as_dict(self) -> dict:
        return {"channel": self.channel, "recorded": self.recorded, "reference": self.reference,
                "identical": self.identical, "first_difference": self.first}


@dataclass
class Comparison:
    recorded: str
    reference: str
    channels: list[ChannelResult] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def same(self) -> bool:
        return all(c.same for c in self.channels)

    def as_dict(self) -> dict:
        return {"recorded": self.recorded, "reference": self.reference, "identical": self.same,
                "channels": [c.as_dict() for c in self.channels], "notes": self.notes}


def _show(v) -> str:
    if isinstance(v, (bytes, bytearray)):
        return f"<{len(v)} bytes>"
    if isinstance(v, float):
        return repr(v)
    text = repr(v)
    return text if len(text) <= 80 else text[:77] + "..."


def _same_value(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        if math.isnan(a) or math.isnan(b):
            return struct.pack(">d", a) == struct.pack(">d", b)
        return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)
    return a == b


def _value_diff(a, b, where: str):
    if hasattr(a, "__slots__") and hasattr(b, "__slots__"):
        return _fields_diff(a, b, where + ".")
    if isinstance(a, (bytes, bytearray)) and isinstance(b, (bytes, bytearray)):
        if a == b:
            return None
        i = next((k for k, (x, y) in enumerate(zip(a, b, strict=False)) if x != y),
                 min(len(a), len(b)))
        return (f"{where} (byte {i}; {len(a)} and {len(b)} bytes)",
                a[i] if i < len(a) else "end", b[i] if i < len(b) else "end")
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        for i, (x, y) in enumerate(zip(a, b, strict=False)):
            d = _value_diff(x, y, f"{where}[{i}]")
            if d:
                return d
        return None if len(a) == len(b) else (f"{where} (length)", len(a), len(b))
    return None if _same_value(a, b) else (where, a, b)


def _fields_diff(a, b, prefix: str = ""):
    for name in a.__slots__:
        d = _value_diff(getattr(a, name), getattr(b, name), prefix + name)
        if d:
            return d
    return None


def _first_field(cls, rec: bytes, ref: bytes) -> tuple[str, str, str]:
    """(field, recorded value, reference value) of the first field that differs."""
    if cls is not None:
        try:
            d = _fields_diff(cls.decode(rec), cls.decode(ref))
        except Exception:  # noqa: BLE001 - undecodable: fall back to the bytes
            d = None
        if d:
            return d[0], _show(d[1]), _show(d[2])
    i = next((k for k, (x, y) in enumerate(zip(rec, ref, strict=False)) if x != y),
             min(len(rec), len(ref)))
    return (f"(encoded bytes: byte {i} of {len(rec)} and {len(ref)})",
            str(rec[i]) if i < len(rec) else "end", str(ref[i]) if i < len(ref) else "end")


def _keyed(msgs: list[bytes]) -> dict[tuple[int, int], bytes]:
    out, seen = {}, {}
    for m in msgs:
        u = _utime(m)
        n = seen.get(u, 0)
        seen[u] = n + 1
        out[(u, n)] = m
    return out


def compare_logs(recorded, reference, channels: list[str]) -> Comparison:
    """Compare the messages of ``channels`` in two logs (ReplayError on bad input)."""
    if not channels:
        raise ReplayError("no channel to compare (--channels A,B,...)")
    rec_log, ref_log = _read(recorded), _read(reference)
    cmp = Comparison(str(recorded), str(reference))
    for log, what in ((rec_log, "recorded"), (ref_log, "reference")):
        if log.truncated:
            cmp.notes.append(f"the {what} log ends in a truncated event (skipped)")
        if log.corrupt_bytes:
            cmp.notes.append(f"the {what} log has {log.corrupt_bytes} damaged bytes (skipped)")
    for ch in channels:
        if ch not in rec_log and ch not in ref_log:
            raise ReplayError(f"no message on {ch} in either log (a typo? the recorded log has "
                              f"{', '.join(rec_log.channels) or 'nothing'})")
        rec, ref = _keyed(_messages(rec_log, ch)), _keyed(_messages(ref_log, ch))
        res = ChannelResult(ch, len(rec), len(ref))
        cls = ref_log.type_of(ch) if ch in ref_log else rec_log.type_of(ch)
        for key in sorted(set(rec) | set(ref)):
            a, b = rec.get(key), ref.get(key)
            if a is not None and b is not None and ch == "FLS_IMAGE" and a != b:
                a, b = fls.canonical(a), fls.canonical(b)  # the same picture counts as same
            if a is not None and a == b:
                res.identical += 1
                continue
            if res.first is not None:
                continue
            if a is None or b is None:
                fld, va, vb = "(message)", "absent" if a is None else "present", \
                    "absent" if b is None else "present"
            else:
                fld, va, vb = _first_field(cls, a, b)
            res.first = {"utime": key[0], "t_s": key[0] / 1e6, "field": fld,
                         "recorded": va, "reference": vb}
        cmp.channels.append(res)
    return cmp


def format_comparison(cmp: Comparison) -> str:
    lines = [f"compare {cmp.recorded}", f"   with {cmp.reference}",
             f"  {'channel':16s} {'recorded':>9s} {'reference':>9s} {'identical':>9s}  "
             "first difference"]
    for c in cmp.channels:
        if c.first is None:
            diff = "-"
        else:
            f = c.first
            diff = (f"t={f['t_s']:.3f} s (utime {f['utime']}): {f['field']}: "
                    f"recorded {f['recorded']}, reference {f['reference']}")
        lines.append(f"  {c.channel:16s} {c.recorded:9d} {c.reference:9d} {c.identical:9d}  "
                     f"{diff}")
    lines += [f"  note: {n}" for n in cmp.notes]
    if cmp.same:
        lines.append(f"result: identical ({len(cmp.channels)} channels)")
    else:
        bad = [c.channel for c in cmp.channels if not c.same]
        lines.append(f"result: different on {', '.join(bad)} "
                     f"({len(cmp.channels) - len(bad)} of {len(cmp.channels)} channels identical)")
    return "\n".join(lines)


# ---------------------------------------------------------------------------
# strip


def strip_log(in_path, out_path, drop: list[str], sim_timestamps: bool = False) -> str:
    """Write ``in_path`` without the ``drop`` channels; returns a summary line.

    ``sim_timestamps``: each event's receive time becomes its message's utime (the same
    file from run to run, as the golden log must be); otherwise kept as recorded."""
    import lcm

    from .faults import _atomic_log

    if not drop:
        raise ReplayError("--drop-channels: give at least one channel")
    src = Path(in_path)
    if not src.is_file():
        raise ReplayError(f"{in_path}: no such log file")
    out = Path(out_path)
    if not out.parent.is_dir():
        raise ReplayError(f"-o {out_path}: no folder {out.parent}")
    try:
        log = lcm.EventLog(str(src), "r")
        events = [(e.timestamp, e.channel, e.data) for e in log]
        size = log.size()
        log.close()
    except (OSError, ValueError) as e:
        raise ReplayError(f"{in_path}: cannot read: {e}") from e
    if not events and size > 0:
        raise ReplayError(f"{in_path}: not an LCM log (no event found)")
    gone: dict[str, int] = {}
    last = 0
    with _atomic_log(out) as w:
        for ts, ch, data in events:
            if ch in drop:
                gone[ch] = gone.get(ch, 0) + 1
                continue
            if sim_timestamps:
                u = _utime(data)
                ts = last = max(last, u) if ch != "LCM_SELF_TEST" and u >= 0 else last
            w.write_event(ts, ch, data)
    mask = os.umask(0)
    os.umask(mask)
    out.chmod(0o666 & ~mask)  # a plain file, not mkstemp's 0600
    kept = len(events) - sum(gone.values())
    missing = [c for c in drop if c not in gone]
    return (f"{src.name} -> {out.name}: {len(events)} events in, {kept} out; dropped "
            + (", ".join(f"{c} {n}" for c, n in sorted(gone.items())) or "nothing")
            + (f" (not in the log: {', '.join(missing)})" if missing else ""))


# ---------------------------------------------------------------------------
# plan

_LINE = re.compile(r"^\s+(\S+)\s+(\S+)\s+(sporadic|[0-9.]+ Hz)\s+(required|latest)?\s*(.*)$")


@dataclass
class Interface:
    node: str
    publishes: dict[str, float] = field(default_factory=dict)  # channel -> rate [Hz]
    required: dict[str, float] = field(default_factory=dict)   # required inputs -> rate [Hz]


def node_interface(bin_dir: Path, node: str, args: tuple[str, ...] = ()) -> Interface:
    """The channels a node binary publishes and requires, from its --interface (with
    ``args``, e.g. gnc's ``--navigation ains``)."""
    exe = Path(bin_dir) / f"auvsil_{node}"
    if not os.access(exe, os.X_OK):
        raise ReplayError(f"{exe} is missing (build the repo: tools/bootstrap.sh)")
    try:
        res = subprocess.run([str(exe), *args, "--interface"], capture_output=True, text=True,
                             timeout=60)
    except subprocess.TimeoutExpired as e:
        raise ReplayError(f"{exe} --interface did not answer within 60 s") from e
    if res.returncode != 0:
        raise ReplayError(f"{exe} --interface failed: {res.stderr.strip()}")
    iface, section = Interface(node), None
    for line in res.stdout.splitlines():
        if line in ("subscribes:", "publishes:"):
            section = line[:-1]
            continue
        if not line.strip():
            if section == "publishes":
                break
            continue
        m = _LINE.match(line)
        if not m or section is None:
            continue
        ch, rate = m.group(1), 0.0 if m.group(3) == "sporadic" else float(m.group(3)[:-3])
        if section == "publishes" and ch not in RUNTIME_CHANNELS:
            iface.publishes[ch] = rate
        elif section == "subscribes" and m.group(4) == "required":
            iface.required[ch] = rate
    if not iface.publishes:
        raise ReplayError(f"{exe} --interface lists no published channel")
    return iface


def last_tick_utime(log: logs.Log) -> int:
    """The stamp of the log's last tick: its last SIM_CLOCK tick, else its latest message."""
    if "SIM_CLOCK" in log:
        clk = log["SIM_CLOCK"]
        tick = logs.lcm_type("sim_clock_t").COMMAND_TICK
        ticks = clk.utime[clk.command == tick] if "command" in clk else clk.utime
        if len(ticks):
            return int(ticks.max())
    stamps = [_utime(m) for c in log.channels if c not in RUNTIME_CHANNELS
              for m in _messages(log, c)]
    if not stamps:
        raise ReplayError(f"{log.path}: no message to replay")
    return max(stamps) // TICK_US * TICK_US


def find_scenario(log_path: Path, given: str | None) -> tuple[Path, str]:
    """(scenario file, where it came from)."""
    if given:
        p = Path(given)
        if not p.is_file():
            raise ReplayError(f"--scenario: no scenario file '{given}'")
        return p.resolve(), "--scenario"
    run_dir = log_path.resolve().parent
    if (run_dir / "scenario.yaml").is_file():
        return run_dir / "scenario.yaml", f"{run_dir / 'scenario.yaml'}"
    for name in ("metrics.json", "clock.json"):
        f = run_dir / name
        if not f.is_file():
            continue
        try:
            doc = json.loads(f.read_text())
        except (OSError, ValueError):
            continue
        for key in ("scenario_file", "scenario_path"):  # a file, if a future version says
            if isinstance(doc.get(key), str) and Path(doc[key]).is_file():
                return Path(doc[key]).resolve(), f"{f}'s {key}"
        sc = doc.get("scenario")
        if isinstance(sc, str) and re.fullmatch(r"[A-Za-z0-9_.-]+", sc):
            cand = REPO / "config" / "scenarios" / f"{sc}.yaml"
            if cand.is_file():
                return cand, f"{f}'s scenario name '{sc}'"
    raise ReplayError(f"which scenario? {run_dir} has no scenario.yaml and no metrics.json "
                      "naming one of config/scenarios/: give --scenario FILE")


def _scenario_doc(scenario: Path) -> dict:
    """The scenario file's YAML map (ReplayError when it is not one)."""
    import yaml

    try:
        doc = yaml.safe_load(scenario.read_text())
    except (OSError, yaml.YAMLError) as e:
        raise ReplayError(f"{scenario}: not a readable YAML file: {e}") from e
    if not isinstance(doc, dict):
        raise ReplayError(f"{scenario}: a scenario must be a YAML map")
    return doc


def plan(log_path, nodes_text: str, bin_dir=None, scenario: str | None = None) -> dict:
    """Everything sil.sh replay-into needs; ReplayError when the log cannot drive the nodes."""
    nodes = _split(nodes_text)
    if not nodes:
        raise ReplayError(f"no node given (choose from {', '.join(NODES)})")
    for n in nodes:
        if n not in NODES:
            raise ReplayError(f"unknown node '{n}' (choose from {', '.join(NODES)})")
    if len(set(nodes)) != len(nodes):
        raise ReplayError(f"a node named twice in '{nodes_text}'")
    nodes = [n for n in NODES if n in nodes]
    log_path = Path(log_path)
    log = _read(log_path)
    if log.n_events == 0:
        raise ReplayError(f"{log_path}: an empty log")
    sc, sc_from = find_scenario(log_path, scenario)
    bin_dir = Path(bin_dir) if bin_dir else default_bin()
    # gnc's channels depend on its navigation (ains: the sensors in, NAV_STATUS out).
    doc = _scenario_doc(sc)
    nav = ("--navigation", navigation_mode(doc, REPO / "config" / "gnc" / "gnc.yaml"))
    every = {n: node_interface(bin_dir, n, nav if n == "gnc" else ()) for n in NODES}
    ifaces = {n: every[n] for n in nodes}
    notes = [f"scenario {sc} (from {sc_from})"]
    gnc_no_cas = "gnc" in nodes and ((doc.get("cas") or {}).get("enabled", True) is False or
                                     ("cas" not in nodes and "AUTOPILOT_REF" not in log))
    if gnc_no_cas:
        notes.append("gnc runs with --no-cas (the scenario or the log has no CAS)")
        ifaces["gnc"].required.pop("AUTOPILOT_REF", None)
    published = {c: r for i in ifaces.values() for c, r in i.publishes.items()}
    periodic: dict[str, float] = {}
    for n, i in ifaces.items():
        for ch, rate in i.required.items():
            if ch in published:
                continue
            if ch not in log:
                who = [m for m in NODES if ch in every[m].publishes]
                by = f"{' or '.join(who)}'s output" if who else "not published by any node"
                raise ReplayError(f"{log_path} has no message on {ch} ({by}), which {n} "
                                  f"requires: replay from a log that has it"
                                  + (f", or replay into {' and '.join(who)} too" if who else ""))
            periodic[ch] = rate
    compare = [c for c in published if c in log]
    absent = [c for c in published if c not in log]
    if absent:
        notes.append(f"not compared (not in the log): {', '.join(absent)}")
    if not compare:
        raise ReplayError(f"{log_path} holds none of {', '.join(published)}, what "
                          f"{','.join(nodes)} publish: nothing to compare")
    last = last_tick_utime(log)
    if last <= 0:
        raise ReplayError(f"{log_path}: its last tick is at {last} us: nothing to replay")
    return {"nodes": ",".join(nodes), "scenario": str(sc), "max_time_s": f"{last * 1e-6:.6f}",
            "skip_channels": ",".join(published), "skip_nodes": ",".join(nodes),
            "periodic": ",".join(f"{c}:{r:g}" for c, r in periodic.items()),
            "compare_channels": ",".join(compare), "gnc_no_cas": "1" if gnc_no_cas else "0",
            "notes": notes}


# ---------------------------------------------------------------------------
# golden log


def make_golden(out_dir=None, bin_dir=None, check: bool = True) -> str:
    """Regenerate the golden log (a short smoke_flat run through auvsil_host, FLS_IMAGE
    stripped) and its golden.json, then check that gnc,cas replay from it identically."""
    out_dir = Path(out_dir) if out_dir else GOLDEN_DIR
    bin_dir = Path(bin_dir) if bin_dir else default_bin()
    host = bin_dir / "auvsil_host"
    if not os.access(host, os.X_OK):
        raise ReplayError(f"{host} is missing (build the repo: tools/bootstrap.sh)")
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="golden-") as tmp:
        full = Path(tmp) / "run.lcmlog"
        res = subprocess.run([str(host), "--scenario", str(REPO / GOLDEN_SCENARIO), "--log",
                              str(full), "--max-time-s", f"{GOLDEN_MAX_TIME_S:g}",
                              "--config-dir", os.environ.get("AUVSIL_CONFIG_DIR",
                                                             str(REPO / "config"))],
                             capture_output=True, text=True, timeout=600, cwd=REPO)
        if res.returncode != 0:
            raise ReplayError(f"the run failed: {res.stdout.strip()} {res.stderr.strip()}")
        summary = strip_log(full, out_dir / GOLDEN_LOG, list(GOLDEN_DROP),
                            sim_timestamps=True)
    log = logs.read_log(out_dir / GOLDEN_LOG)
    channels = ("STATE_EST", "ACTUATOR_CMD", "GUIDANCE", "AUTOPILOT_REF", "CAS_STATUS")
    meta = {
        "log": GOLDEN_LOG,
        "scenario": GOLDEN_SCENARIO,
        "max_time_s": GOLDEN_MAX_TIME_S,
        "nodes": GOLDEN_NODES,
        "channels": list(channels),
        "dropped_channels": list(GOLDEN_DROP),
        "recorded_with": f"auvsil_host --scenario {GOLDEN_SCENARIO} --max-time-s "
                         f"{GOLDEN_MAX_TIME_S:g}",
        "regenerate": MAKE_GOLDEN,
        "counts": {c: log.count(c) for c in log.channels},
    }
    (out_dir / GOLDEN_META).write_text(json.dumps(meta, indent=2) + "\n")
    lines = [summary, f"{out_dir / GOLDEN_LOG}: {(out_dir / GOLDEN_LOG).stat().st_size} bytes"]
    if check:
        with tempfile.TemporaryDirectory(prefix="golden-check-") as tmp:
            env = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1",
                   "AUVSIL_BUILD_DIR": str(bin_dir.parent)}
            res = subprocess.run([str(REPO / "tools" / "sil.sh"), "replay-into", GOLDEN_NODES,
                                  str(out_dir / GOLDEN_LOG), "--scenario",
                                  str(REPO / GOLDEN_SCENARIO), "--out", str(Path(tmp) / "r")],
                                 capture_output=True, text=True, timeout=600, env=env)
            if res.returncode != 0:
                raise ReplayError("the new golden log does not replay identically into "
                                  f"{GOLDEN_NODES}:\n{res.stdout}{res.stderr}")
            lines.append(f"checked: {GOLDEN_NODES} replay from it identically")
    return "\n".join(lines)


# ---------------------------------------------------------------------------


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.replay", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("compare", help="compare two logs on some channels")
    c.add_argument("recorded")
    c.add_argument("reference")
    c.add_argument("--channels", required=True, help="comma-separated channels")
    c.add_argument("--json", action="store_true", help="print the result as JSON")
    s = sub.add_parser("strip", help="a log without some channels")
    s.add_argument("log")
    s.add_argument("-o", "--out", required=True)
    s.add_argument("--drop-channels", required=True, help="comma-separated channels")
    s.add_argument("--sim-timestamps", action="store_true",
                   help="event times := message utimes (a file that is the same every run)")
    p = sub.add_parser("plan", help="what tools/sil.sh replay-into needs (key=value lines)")
    p.add_argument("log")
    p.add_argument("--nodes", required=True, help="comma-separated: plant, sonar, gnc, cas")
    p.add_argument("--bin", help="folder of the binaries (default $AUVSIL_BUILD_DIR/bin or "
                                 "build/release/bin)")
    p.add_argument("--scenario")
    g = sub.add_parser("make-golden", help="regenerate test/golden (see docs/replay.md)")
    g.add_argument("--out", help="folder (default test/golden)")
    g.add_argument("--bin", help="folder of the binaries (default as for plan)")
    g.add_argument("--no-check", action="store_true", help="skip the replay check")
    try:
        a = ap.parse_args(argv)
    except SystemExit as e:
        return 2 if e.code else 0
    try:
        if a.cmd == "compare":
            cmp = compare_logs(a.recorded, a.reference, _split(a.channels))
            print(json.dumps(cmp.as_dict(), indent=2) if a.json else format_comparison(cmp))
            return 0 if cmp.same else 1
        if a.cmd == "strip":
            print(strip_log(a.log, a.out, _split(a.drop_channels), a.sim_timestamps))
            return 0
        if a.cmd == "plan":
            result = plan(a.log, a.nodes, a.bin, a.scenario)
            for key, value in result.items():
                if key == "notes":
                    for n in value:
                        print(f"note={n}")
                else:
                    print(f"{key}={value}")
            return 0
        if a.cmd == "make-golden":
            print(make_golden(a.out, a.bin, check=not a.no_check))
            return 0
    except ReplayError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 2


if __name__ == "__main__":
    sys.exit(main())
