"""The bad-input matrix (docs/bad_inputs.md): malformed terrain grids, scenario and config
files, fault scripts and fault logs, run logs, bus URLs and live LCM messages, each fed to
the real command that takes it.

Every case asserts how the command ends: a refusal (non-zero exit, a message that names
the file and the field, no run: ``tools/sil.sh`` writes no metrics.json) or the documented
safe reaction (the input is dropped or flagged, and said so). No case may end by a signal,
print a Python traceback or run into its timeout.
"""

from __future__ import annotations

import os
import struct
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import lcm
import pytest
from auvsil import bus
from auvsil.logs import lcm_type, write_log
from conftest import BIN, BUILD, REPO

SIL = REPO / "tools" / "sil.sh"
PY = sys.executable
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1", "AUVSIL_BUILD_DIR": str(BUILD)}
GOLDEN = REPO / "test" / "golden" / "smoke_flat_30s.lcmlog"
T = lcm_type


@dataclass
class Outcome:
    rc: int
    out: str  # stdout + stderr, and the log files the case names
    run_dir: Path | None = None  # a tools/sil.sh run folder: must hold no metrics.json


def run(argv, timeout=30, env=None, cwd=REPO) -> subprocess.CompletedProcess:
    return subprocess.run([str(a) for a in argv], capture_output=True, text=True,
                          timeout=timeout, env=env or ENV, cwd=cwd)


# ---- inputs: a small scenario on a 20 x 20 flat grid (150 m deep, 50 m cells) ----------

def grid_text(ncols=20, nrows=20, cell="50", rows=None, header_extra="") -> str:
    head = (f"ncols {ncols}\nnrows {nrows}\nxllcorner -300\nyllcorner -300\ncellsize {cell}\n"
            f"NODATA_value -9999\n{header_extra}")
    body = rows if rows is not None else ["-150 " * 19 + "-150"] * 20
    return head + "\n".join(body) + "\n"


SCENARIO = """name: bad_input
terrain:
  bottom: bottom.asc
start: {north_m: -20.0, east_m: 0.0, depth_m: 125, heading_deg: 0.0, speed_mps: 2.05}
waypoints:
  - {north_m: 180.0, east_m: 0.0, altitude_m: 20.0}
cas:
  enabled: true
  critical_distance_m: 10.0
max_time_s: 3
seed: 1
"""


def write_case(tmp: Path, yaml_edits=(), grid=None) -> Path:
    text = SCENARIO
    for old, new in yaml_edits:
        assert old in text, old
        text = text.replace(old, new)
    (tmp / "scen.yaml").write_text(text)
    (tmp / "bottom.asc").write_text(grid if grid is not None else grid_text())
    return tmp / "scen.yaml"


def sil_run(tmp: Path, scenario: Path, *extra, udpm=False, env=None) -> Outcome:
    out = tmp / "run"
    argv = [SIL, "run", scenario, "--no-plots", "--out", out, "--max-time-s", "3", *extra]
    if not udpm:
        argv.append("--host")
    res = run(argv, timeout=60, env=env)
    return Outcome(res.returncode, res.stdout + res.stderr, out)


# ---- runners: each builds its input in tmp and runs the command ----------------------

def scenario_case(tmp, yaml=(), grid=None, udpm=False):
    return sil_run(tmp, write_case(tmp, yaml, grid), udpm=udpm)


def grid_case(tmp, **kw):
    return scenario_case(tmp, grid=grid_text(**kw))


def raw_grid_case(tmp, text):
    return scenario_case(tmp, grid=text)


def path_case(tmp, what):
    """The scenario's bottom grid or the scenario itself is a directory or unreadable."""
    scen = write_case(tmp)
    if what == "grid-dir":
        (tmp / "bottom.asc").unlink()
        (tmp / "bottom.asc").mkdir()
    elif what == "grid-fifo":
        (tmp / "bottom.asc").unlink()
        os.mkfifo(tmp / "bottom.asc")
    elif what == "grid-unreadable":
        (tmp / "bottom.asc").chmod(0)
    elif what == "scenario-dir":
        scen.unlink()
        scen.mkdir()
    elif what == "scenario-binary":
        scen.write_bytes(b"name: x\n\xff\xfe\x00\x81")
    elif what == "scenario-fifo":
        scen.unlink()
        os.mkfifo(scen)
    return sil_run(tmp, scen)


def config_case(tmp, file, old, new):
    """A copy of config/ with one edit, used through $AUVSIL_CONFIG_DIR."""
    import shutil

    cfg = tmp / "config"
    for sub in ("vehicle", "sensors", "gnc", "cas"):
        shutil.copytree(REPO / "config" / sub, cfg / sub)
    p = cfg / file
    if old is None:  # the file is a directory
        p.unlink()
        p.mkdir()
    else:
        text = p.read_text()
        assert old in text, old
        p.write_text(text.replace(old, new, 1))
    return sil_run(tmp, write_case(tmp), env={**ENV, "AUVSIL_CONFIG_DIR": str(cfg)})


def fault_script_case(tmp, script):
    p = tmp / "faults.yaml"
    p.write_text(script) if isinstance(script, str) else p.write_bytes(script)
    res = run([PY, "-m", "auvsil.faults", "--spec", p, "--out", tmp / "f.lcmlog"])
    assert not (tmp / "f.lcmlog").exists(), "a refused script leaves no fault log"
    return Outcome(res.returncode, res.stdout + res.stderr)


def fault(**kw):
    f = T("fault_t")()
    f.target, f.kind, f.duration_s, f.start_utime = "fls", 1, 2.0, 1_000_000
    f.beam_first = f.beam_last = -1
    for k, v in kw.items():
        setattr(f, k, v)
    return f


def with_len(msg, at: int, length: int) -> bytes:
    """msg encoded, with the 32-bit length field at byte `at` replaced."""
    b = bytearray(msg.encode())
    b[at:at + 4] = struct.pack(">i", length)
    return bytes(b)


FAULT_TARGET_LEN_AT = 8 + 8 + 8  # fingerprint, utime, start_utime


def fault_log_case(tmp, events=None, raw=None, via="check"):
    """A fault log, checked by auvsil_faults --check or given to tools/sil.sh run --faults."""
    p = tmp / "f.lcmlog"
    if raw is not None:
        good = tmp / "good.lcmlog"
        write_log(good, [("FAULTS", fault(), 0), ("FAULTS", fault(start_utime=3_000_000), 1)])
        p.write_bytes(raw(good.read_bytes()))
    else:
        write_log(p, [(ch, m, i) for i, (ch, m) in enumerate(events)])
    if via == "sil":
        return sil_run(tmp, write_case(tmp), "--faults", p)
    res = run([BIN / "auvsil_faults", "--check", "--log", p])
    return Outcome(res.returncode, res.stdout + res.stderr)


def short_log(tmp, edit=None, extra=(), seconds=3.0) -> Path:
    """The golden log's first seconds, each (channel, bytes) passed through edit."""
    evs = []
    for ev in lcm.EventLog(str(GOLDEN), "r"):
        d = bytes(ev.data)
        if len(d) >= 16 and struct.unpack(">q", d[8:16])[0] > seconds * 1e6:
            continue
        if edit is not None:
            d = edit(ev.channel, d)
        evs.append((ev.channel, d, ev.timestamp))
    evs += list(extra)
    p = tmp / "run.lcmlog"
    write_log(p, evs)
    return p


def report_case(tmp, damage=None, edit=None):
    """python -m auvsil.report (the metrics of sil.sh) on a damaged run log."""
    p = short_log(tmp, edit)
    raw = p.read_bytes()
    if callable(damage):
        p.write_bytes(damage(raw))
    elif damage == "directory":
        p = tmp / "dir.lcmlog"
        p.mkdir()
    res = run([PY, "-m", "auvsil.report", p, "--scenario",
               REPO / "config" / "scenarios" / "smoke_flat.yaml"])
    return Outcome(res.returncode, res.stdout + res.stderr)


def logs_case(tmp, edit=None, extra=()):
    """python -m auvsil.logs (decodes every channel) on a log with damaged messages."""
    p = short_log(tmp, edit, extra() if callable(extra) else extra, seconds=1.0)
    res = run([PY, "-m", "auvsil.logs", p])
    return Outcome(res.returncode, res.stdout + res.stderr)


def url_case(tmp, argv):
    res = run([a if not isinstance(a, str) or not a.startswith("BIN/") else BIN / a[4:]
               for a in argv], timeout=20)
    return Outcome(res.returncode, res.stdout + res.stderr)


def _url() -> str:
    return bus.fresh_url()


def _control(url: str) -> str:
    port = int(url.rsplit(":", 1)[1].split("?")[0])
    return url.replace(f":{port}?", f":{port + 1}?")


def bus_case(tmp, process, channel, payload, control=False):
    """A live process on a fresh bus gets a damaged message, then (nodes) a clean STOP."""
    url = _url()
    argv = {"plant": [BIN / "auvsil_plant", "--url", url, "--scenario", write_case(tmp)],
            "logger": [BIN / "auvsil_logger", "--url", url, "--log", tmp / "l.lcmlog"],
            "clock": [BIN / "auvsil_clock", "--url", url, "--participants", "a",
                      "--join-timeout-s", "1.5"]}[process]
    proc = subprocess.Popen([str(a) for a in argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=ENV)
    try:
        if process == "clock":
            time.sleep(0.5)
        else:  # wait until it has joined: then its subscriptions are in place
            joined = []
            ctl = lcm.LCM(_control(url))
            ctl.subscribe("SIM_JOIN", lambda _c, _d: joined.append(1))
            deadline = time.monotonic() + 15
            while not joined and time.monotonic() < deadline and proc.poll() is None:
                ctl.handle_timeout(100)
            assert joined, f"{process} did not join"
        bus = lcm.LCM(_control(url) if control else url)
        for _ in range(3):
            bus.publish(channel, payload)
        time.sleep(0.3)
        alive = proc.poll() is None
        if process != "clock":
            stop = T("sim_clock_t")()
            stop.command, stop.reason = 1, "test over"
            lcm.LCM(url).publish("SIM_CLOCK", stop.encode())
        out, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert alive, f"{process} died on the damaged message: {err}"
    return Outcome(proc.returncode, out + err)


_replays: dict[str, Outcome] = {}


def replay_case(tmp, which):
    """tools/sil.sh replay-into plant from a log with damaged inputs; one run shared by the
    rows that look at it."""
    if "shared" in _replays:
        return _replays["shared"]

    def edit(ch, d):
        if ch != "ACTUATOR_CMD":
            return d
        m = T("actuator_cmd_t").decode(d)
        k = m.utime // 20000
        if 50 <= k < 53:
            m.fin_cmd_rad = [float("nan")] * 4
        elif 53 <= k < 56:
            m.propeller_cmd_rps = float("inf")
        elif 56 <= k < 60:
            m.fin_cmd_rad = [1.0, 0.0, 0.0, 0.0]  # far outside the fin limit
        return m.encode()

    bad_kind = fault(target="propeller", kind=99, start_utime=2_000_000, utime=1_000_000)
    bad_value = fault(target="propeller", kind=3, value=float("nan"), start_utime=2_000_000,
                      utime=1_000_000)
    bad_len = with_len(fault(target="propeller", kind=3, start_utime=2_000_000, utime=1_000_000),
                       FAULT_TARGET_LEN_AT, -5)
    other_type = T("vehicle_state_t")()  # a second message on ACTUATOR_CMD, of another type
    other_type.utime = 40_000
    extra = [("FAULTS", bad_kind.encode(), 0), ("FAULTS", bad_value.encode(), 0),
             ("FAULTS", bad_len, 0), ("ACTUATOR_CMD", other_type.encode(), 0)]
    log = short_log(tmp, edit, extra)
    res = run([SIL, "replay-into", "plant", log, "--out", tmp / "replay", "--scenario",
               REPO / "config" / "scenarios" / "smoke_flat.yaml"], timeout=60)
    plant_log = (tmp / "replay" / "logs" / "plant.log").read_text()
    _replays["shared"] = Outcome(res.returncode, res.stdout + res.stderr + plant_log)
    return _replays["shared"]


def sonar_pose_case(tmp):
    """tools/sil.sh replay-into sonar from a log whose STATE_TRUTH goes NaN, infinite and
    absurd for 0.3 s: the sonar answers the pings of those poses with STATUS_INVALID."""

    def edit(ch, d):
        if ch != "STATE_TRUTH":
            return d
        m = T("vehicle_state_t").decode(d)
        k = (m.utime - 1_000_000) // 20000
        if 0 <= k < 5:
            m.north_m = float("nan")
        elif 5 <= k < 10:
            m.depth_m = float("inf")
        elif 10 <= k < 15:
            m.yaw_rad, m.pitch_rad = 1e300, float("-inf")
        return m.encode()

    res = run([SIL, "replay-into", "sonar", short_log(tmp, edit), "--out", tmp / "replay",
               "--scenario", REPO / "config" / "scenarios" / "smoke_flat.yaml"], timeout=60)
    from auvsil.logs import read_log

    rng = read_log(tmp / "replay" / "run.lcmlog")["SONAR_RANGES"]
    statuses = set()
    for i in range(len(rng)):
        if 1_100_000 <= rng.utime[i] <= 1_300_000:
            m = rng.message(i)
            statuses |= {m.vertical_altimeter_status, m.forward_altimeter_status,
                         m.sss_port_status, m.sss_starboard_status, *m.fls_status}
    return Outcome(res.returncode, res.stdout + res.stderr
                   + f"\nstatuses at the non-finite poses: {sorted(statuses)}\n")


def _cut(frac):
    return lambda raw: raw[:int(len(raw) * frac) + 5]


def _insert_junk(raw):
    mid = len(raw) // 2
    mid = raw.find(struct.pack(">I", 0xEDA1DA01), mid)
    return raw[:mid] + b"not an event" * 10 + raw[mid:]


def _wrong_type(ch, d):
    return T("clearance_t")().encode() if ch == "STATE_TRUTH" else d


def _images_negative_length():
    """Six FLS images, two of them with a negative n_bytes."""
    out = []
    for k in range(6):
        m = T("sonar_image_t")()
        m.utime, m.encoding, m.data = k * 200_000, "png", bytes(range(10))
        m.n_bytes = len(m.data)
        d = m.encode()
        out.append(("FLS_IMAGE", with_len(m, len(d) - 10 - 4, -7) if k % 3 == 1 else d, 0))
    return out


def _junk_before_second(raw):
    at = raw.find(struct.pack(">I", 0xEDA1DA01), 4)
    return raw[:at] + b"junk" + raw[at:]


def _status_negative_string(ch, d):
    if ch != "CAS_STATUS":
        return d
    b = bytearray(d)
    b[8 + 8 + 1:8 + 8 + 1 + 4] = struct.pack(">i", -2)  # mode_name's length
    return bytes(b)


CLOCK = T("sim_clock_t")
CLOCK_REASON_LEN_AT = 8 + 8 + 8 + 8 + 1 + 1


def _clock_bad_len(n):
    c = CLOCK()
    c.reason = "x"
    return with_len(c, CLOCK_REASON_LEN_AT, n)


def _silent_negative_count():
    s = T("sim_silent_t")()
    s.node, s.channels, s.n_channels = "gnc", ["STATE_EST"], 1
    b = bytearray(s.encode())
    at = 8 + 8 + 4 + len(s.node) + 1
    b[at:at + 2] = b"\xff\xff"
    return bytes(b)


def _join_negative_name():
    j = T("node_join_t")()
    j.node, j.rate_hz = "a", 50.0
    return with_len(j, 8 + 8, -9)


ROWS = [f"{'-150 ' * 19}-150"] * 20
# a block 5 m below the surface round the waypoint (north 180, east 0)
BLOCK = ["-150 " * 5 + "-5 -5 " + "-150 " * 12 + "-150" if r in (9, 10) else row
         for r, row in enumerate(ROWS)]
NAN_ROW = ROWS[:3] + [" ".join(["-150"] * 7 + ["NaN"] + ["-150"] * 12)] + ROWS[4:]
TEXT_ROW = ROWS[:5] + [" ".join(["-150"] * 12 + ["deep"] + ["-150"] * 7)] + ROWS[6:]
WP = "  - {north_m: 180.0, east_m: 0.0, altitude_m: 20.0}"
ROOT = os.geteuid() == 0

# (id, runner, arguments, expected exit code ("fail" = non-zero), needles in the output)
CASES = [
    # terrain grids (sil.sh run --host: the plant and the sonar load them)
    ("grid-truncated", raw_grid_case, {"text": grid_text()[:900]}, "fail",
     ["bottom.asc:", "values, ncols = 20"]),
    ("grid-too-few-rows", grid_case, {"rows": ROWS[:12]}, "fail",
     ["bottom.asc:", "only 12 data rows, nrows = 20"]),
    ("grid-wrong-ncols", grid_case, {"ncols": 21}, "fail",
     ["bottom.asc:7:", "has 20 values, ncols = 21"]),
    ("grid-nan-cell", grid_case, {"rows": NAN_ROW}, "fail",
     ["bottom.asc:10:", "value 8 'NaN' is not a finite number"]),
    ("grid-text-cell", grid_case, {"rows": TEXT_ROW}, "fail",
     ["bottom.asc:12:", "value 13 'deep' is not a finite number"]),
    ("grid-zero-cellsize", grid_case, {"cell": "0"}, "fail",
     ["bottom.asc:5:", "cellsize must be > 0"]),
    ("grid-negative-cellsize", grid_case, {"cell": "-50"}, "fail",
     ["bottom.asc:5:", "cellsize must be > 0"]),
    ("grid-huge-header", grid_case, {"ncols": 90000, "nrows": 90000}, "fail",
     ["bottom.asc:", "cells exceeds the limit"]),
    ("grid-huge-dimension", grid_case, {"ncols": 10**9}, "fail",
     ["bottom.asc:1:", "ncols 1000000000 exceeds the limit"]),
    ("grid-unknown-header-key", grid_case, {"header_extra": "projection utm\n"}, "fail",
     ["bottom.asc:7:", "unknown header key 'projection'"]),
    ("grid-absurd-elevation", grid_case, {"rows": ROWS[:1] + ["-150 " * 19 + "-99999"]
                                          + ROWS[2:]}, "fail",
     ["bottom.asc:8:", "absurd elevation"]),
    ("grid-directory", path_case, {"what": "grid-dir"}, "fail",
     ["bottom.asc", "grid file is a directory"]),
    ("grid-fifo", path_case, {"what": "grid-fifo"}, "fail",  # reading it would block
     ["bottom.asc", "grid file is not a regular file"]),
    pytest.param("grid-unreadable", path_case, {"what": "grid-unreadable"}, "fail",
                 ["bottom.asc", "cannot be read: Permission denied"],
                 marks=pytest.mark.skipif(ROOT, reason="root reads a chmod 000 file"),
                 id="grid-unreadable"),
    # scenario files
    ("scenario-missing-key", scenario_case, {"yaml": [("depth_m: 125, ", "")]}, "fail",
     ["scen.yaml", "start.depth_m: missing"]),
    ("scenario-misspelt-key", scenario_case,
     {"yaml": [("critical_distance_m: 10.0", "critcal_distance_m: 10.0")]}, "fail",
     ["scen.yaml", "cas.critcal_distance_m: unknown key"]),
    ("scenario-out-of-range", scenario_case,
     {"yaml": [("speed_mps: 2.05", "speed_mps: 9")]}, "fail",
     ["scen.yaml", "start.speed_mps", "outside the allowed range [0, 3]"]),
    ("scenario-nan-value", scenario_case,
     {"yaml": [("altitude_m: 20.0", "altitude_m: .nan")]}, "fail",
     ["scen.yaml", "waypoints[0].altitude_m"]),
    # the geographic origin (docs/charts.md): the plant would put it on RUN_INFO
    ("scenario-origin-nan", scenario_case,
     {"yaml": [("seed: 1", "seed: 1\norigin: {lat_deg: .nan, lon_deg: 5.0}")]}, "fail",
     ["scen.yaml", "origin.lat_deg"]),
    ("scenario-origin-out-of-range", scenario_case,
     {"yaml": [("seed: 1", "seed: 1\norigin: {lat_deg: 60.0, lon_deg: 400.0}")]}, "fail",
     ["scen.yaml", "origin.lon_deg", "outside the allowed range [-180, 360]"]),
    ("scenario-text-for-number", scenario_case,
     {"yaml": [("heading_deg: 0.0", "heading_deg: north")]}, "fail",
     ["scen.yaml", "start.heading_deg: must be a number"]),
    # a constant current only: the Gauss-Markov one is the vehicle's (plant: {current: ...})
    ("scenario-current-model", scenario_case,
     {"yaml": [("seed: 1", "seed: 1\ncurrent: {north_mps: 0.1, model: gauss_markov}")]}, "fail",
     ["scen.yaml", "current.model", "plant: {current:"]),
    ("scenario-current-time-constant", scenario_case,
     {"yaml": [("seed: 1", "seed: 1\ncurrent: {time_constant_s: 60}")]}, "fail",
     ["scen.yaml", "current.time_constant_s", "plant: {current:"]),
    ("scenario-current-sigma", scenario_case,
     {"yaml": [("seed: 1", "seed: 1\ncurrent: {sigma_mps: 0.1}")]}, "fail",
     ["scen.yaml", "current.sigma_mps", "plant: {current:"]),
    ("scenario-cas-out-of-range", scenario_case,  # config/cas_limits.hpp: [0, 50]
     {"yaml": [("critical_distance_m: 10.0", "critical_distance_m: 60.0")]}, "fail",
     ["scen.yaml", "cas.critical_distance_m", "50"]),
    ("scenario-bad-yaml", scenario_case, {"yaml": [("seed: 1", "seed: [1, 2")]}, "fail",
     ["scen.yaml", "line"]),
    ("scenario-missing-grid", scenario_case,
     {"yaml": [("bottom: bottom.asc", "bottom: nowhere.asc")]}, "fail",
     ["scen.yaml", "terrain.bottom", "nowhere.asc does not exist"]),
    ("scenario-waypoint-outside-grid", scenario_case,
     {"yaml": [(WP, "  - {north_m: 5000.0, east_m: 0.0, altitude_m: 20.0}")]}, "fail",
     ["scen.yaml", "waypoints[0]", "outside the bottom grid", "terrain.outside"]),
    ("scenario-start-outside-grid", scenario_case,
     {"yaml": [("east_m: 0.0, depth_m", "east_m: -900.0, depth_m")]}, "fail",
     ["scen.yaml", "key start:", "outside the bottom grid"]),
    ("scenario-waypoint-inside-the-bottom", scenario_case,  # the CAS's case (thesis ch. 13,
     {"grid": grid_text(rows=BLOCK)}, 0,                   # test_scenarios.py): it runs
     ["bad_input: ended (max_time_s reached)"]),
    ("scenario-start-below-bottom", scenario_case,
     {"yaml": [("depth_m: 125", "depth_m: 160")]}, "fail",
     ["scen.yaml", "start.depth_m: 160 m puts the hull in the bottom"]),
    ("scenario-start-below-bottom-udpm", scenario_case,
     {"yaml": [("depth_m: 125", "depth_m: 149.9")], "udpm": True}, "fail",
     ["plant exited with code 2", "scen.yaml", "start.depth_m", "never started"]),
    ("scenario-start-in-surface", scenario_case,
     {"yaml": [("depth_m: 125", "depth_m: 0")]}, "fail",
     ["scen.yaml", "start.depth_m: 0 m puts the hull through the surface"]),
    ("scenario-directory", path_case, {"what": "scenario-dir"}, "fail",
     ["no scenario file", "scen.yaml"]),
    ("scenario-binary", path_case, {"what": "scenario-binary"}, "fail",
     ["scen.yaml", "not a readable YAML file"]),
    ("scenario-fifo", path_case, {"what": "scenario-fifo"}, "fail",
     ["scen.yaml", "no scenario file"]),
    # config files (through $AUVSIL_CONFIG_DIR)
    ("config-gnc-misspelt", config_case,
     {"file": "gnc/gnc.yaml", "old": "lookahead_m:", "new": "lookahed_m:"}, "fail",
     ["gnc.yaml", "lookahed_m", "unknown key"]),
    ("config-vehicle-out-of-range", config_case,
     {"file": "vehicle/hugin1000.yaml", "old": "mass_kg: 1332.5", "new": "mass_kg: -3"},
     "fail", ["hugin1000.yaml", "mass_kg", "outside the allowed range"]),
    ("config-sonar-nan", config_case,
     {"file": "sensors/sonar.yaml", "old": "max_range_m: 50.0", "new": "max_range_m: .nan"},
     "fail", ["sonar.yaml", "max_range_m"]),
    ("config-cas-text", config_case,
     {"file": "cas/cas.yaml", "old": "critical_distance_m: 10.0",
      "new": "critical_distance_m: ten"}, "fail",
     ["cas.yaml", "critical_distance_m", "must be a number"]),
    ("config-gnc-broken-yaml", config_case,
     {"file": "gnc/gnc.yaml", "old": "guidance:", "new": "guidance: [\n"}, "fail",
     ["gnc.yaml", "line"]),
    ("config-gnc-list-as-key", config_case,
     {"file": "gnc/gnc.yaml", "old": "rate_hz: 50", "new": "? [a, b]\n: 1\nrate_hz: 50"}, "fail",
     ["gnc.yaml: top level: a key must be a plain word"]),
    ("config-gnc-directory", config_case, {"file": "gnc/gnc.yaml", "old": None, "new": None},
     "fail", ["gnc.yaml: YAML file is a directory, not a file"]),
    # fault scripts (python -m auvsil.faults)
    ("fault-script-unknown-target", fault_script_case,
     {"script": "faults:\n  - {t_s: 5, target: sonar_x, kind: dropout}\n"}, 2,
     ["faults.yaml", "target 'sonar_x' is unknown"]),
    ("fault-script-misspelt-key", fault_script_case,
     {"script": "faults:\n  - {t_s: 5, target: fls, kind: dropout, duraton_s: 3}\n"}, 2,
     ["faults.yaml", "duraton_s"]),
    ("fault-script-negative-time", fault_script_case,
     {"script": "faults:\n  - {t_s: -1, target: fls, kind: dropout}\n"}, 2,
     ["faults.yaml", "start time t_s must be in [0, 1e7] s"]),
    ("fault-script-nan-value", fault_script_case,
     {"script": "faults:\n  - {t_s: 1, target: vertical_altimeter, kind: bias, value: .nan}\n"},
     2, ["faults.yaml", "value"]),
    ("fault-script-binary", fault_script_case, {"script": b"faults: \xff\xfe\n"}, 2,
     ["faults.yaml", "not UTF-8"]),
    ("fault-script-not-a-list", fault_script_case, {"script": "faults: 3\n"}, 2,
     ["faults.yaml", "expected a mapping with a 'faults' list"]),
    # fault logs (auvsil_faults --check, and tools/sil.sh run --faults)
    ("fault-log-nan", fault_log_case,
     {"events": [("FAULTS", fault(target="vertical_altimeter", kind=3, value=float("nan")))]},
     2, ["f.lcmlog: event 1 on FAULTS", "value and value2 must be finite"]),
    ("fault-log-inf-duration", fault_log_case,
     {"events": [("FAULTS", fault(duration_s=float("inf")))]}, 2,
     ["f.lcmlog: event 1 on FAULTS", "duration_s must be in"]),
    ("fault-log-enum-out-of-range", fault_log_case,
     {"events": [("FAULTS", fault(kind=99))]}, 2,
     ["f.lcmlog: event 1 on FAULTS", "unknown kind 99"]),
    ("fault-log-negative-string-length", fault_log_case,
     {"events": [("FAULTS", with_len(fault(), FAULT_TARGET_LEN_AT, -3))]}, 2,
     ["f.lcmlog: event 1 on FAULTS is not a fault_t"]),
    ("fault-log-wrong-type", fault_log_case,
     {"events": [("FAULTS", T("vehicle_state_t")())]}, 2,
     ["f.lcmlog: event 1 on FAULTS is not a fault_t"]),
    ("fault-log-cut-mid-event", fault_log_case, {"raw": lambda r: r[:-9]}, 2,
     ["f.lcmlog: not a whole LCM event from byte 103 on (94 bytes after 1 whole events)"]),
    # found by fuzzing: liblcm allocates what a header claims (here 1.5 GB) before reading
    ("fault-log-huge-event-length", fault_log_case,
     {"raw": lambda r: r[:24] + struct.pack(">I", 0x5D00005A) + r[28:]}, 2,
     ["f.lcmlog: not a whole LCM event from byte 0 on",
      "(the event claims 1560281178 data bytes)"]),
    ("fault-log-junk-inside", fault_log_case, {"raw": _junk_before_second}, 2,
     ["f.lcmlog: not a whole LCM event from byte"]),
    ("fault-log-cut-via-sil", fault_log_case, {"raw": lambda r: r[:-9], "via": "sil"}, 2,
     ["--faults:", "f.lcmlog: not a whole LCM event"]),
    # run logs (python -m auvsil.report, python -m auvsil.logs): damage is flagged
    ("log-cut-mid-event", report_case, {"damage": _cut(0.5)}, 0,
     ['"log_truncated": true', '"log_corrupt_bytes": 0']),
    ("log-junk-inside", report_case, {"damage": _insert_junk}, 0,
     ['"log_truncated": false', '"log_corrupt_bytes": 120']),
    ("log-not-a-log", report_case, {"damage": lambda r: bytes(range(256)) * 4}, 2,
     ["run.lcmlog: not an LCM log"]),
    ("log-directory", report_case, {"damage": "directory"}, 2,
     ["dir.lcmlog: is a directory"]),
    ("log-wrong-type-on-channel", report_case, {"edit": _wrong_type}, 0,
     ['"log_bad_messages": 151']),
    ("log-wrong-type-decoded", logs_case, {"edit": _wrong_type}, 0,
     ["STATE_TRUTH", "vehicle_state_t", "(51 bad)"]),
    ("log-negative-array-length", logs_case, {"extra": _images_negative_length}, 0,
     ["FLS_IMAGE", "4 msgs", "(2 bad)"]),
    ("log-negative-string-length", logs_case, {"edit": _status_negative_string}, 0,
     ["CAS_STATUS", "(11 bad)"]),
    # bus URLs
    ("url-ttl-node", url_case, {"argv": ["BIN/auvsil_plant", "--url",
                                         "udpm://239.255.76.9:7000?ttl=1"]}, 2,
     ["ttl > 0 is refused", "--allow-ttl"]),
    ("url-ttl-hidden-behind-zero", url_case,
     {"argv": ["BIN/auvsil_clock", "--url", "udpm://239.255.76.9:7000?ttl=0&ttl=2",
               "--participants", "a"]}, 2, ["ttl > 0 is refused"]),
    ("url-ttl-python-tool", url_case,
     {"argv": [PY, "-m", "auvsil.live", "--url", "udpm://239.255.76.9:7000?ttl=3",
               "--headless", "--duration", "1"]}, 2, ["ttl > 0 is refused"]),
    ("url-allow-ttl-warns", url_case,  # warned, then refused for its scenario: no bus opened
     {"argv": ["BIN/auvsil_plant", "--url", "udpm://239.255.76.9:7000?ttl=1", "--allow-ttl",
               "--scenario", "/nonexistent/s.yaml"]}, 2,
     ["plant: warning", "ttl=1", "no authentication", "/nonexistent/s.yaml"]),
    ("url-not-udpm", url_case, {"argv": ["BIN/auvsil_logger", "--url",
                                         "tcpq://127.0.0.1:7700", "--log", "/dev/null"]}, 2,
     ["only udpm:// (ttl=0) and memq://"]),
    # live messages (a process on a fresh bus): dropped, counted, the process lives on
    ("msg-clock-negative-string", bus_case,
     {"process": "plant", "channel": "SIM_CLOCK", "payload": _clock_bad_len(-1)}, 0,
     ["SIM_CLOCK: 3 damaged messages dropped"]),
    ("msg-clock-zero-string", bus_case,
     {"process": "logger", "channel": "SIM_CLOCK", "payload": _clock_bad_len(0)}, 0,
     ["events written"]),
    ("msg-silent-negative-array", bus_case,
     {"process": "plant", "channel": "SIM_SILENT", "payload": _silent_negative_count()}, 0,
     ["SIM_SILENT: 3 damaged messages dropped"]),
    ("msg-fault-negative-string", bus_case,
     {"process": "plant", "channel": "FAULTS",
      "payload": with_len(fault(), FAULT_TARGET_LEN_AT, -5)}, 0,
     ["input FAULTS: 3 messages dropped that are not a whole fault_t"]),
    ("msg-wrong-type-on-channel", bus_case,
     {"process": "plant", "channel": "ACTUATOR_CMD",
      "payload": T("vehicle_state_t")().encode()}, 0,
     ["input ACTUATOR_CMD: 3 messages dropped that are not a whole actuator_cmd_t"]),
    ("msg-join-negative-string", bus_case,
     {"process": "clock", "channel": "SIM_JOIN", "payload": _join_negative_name(),
      "control": True}, 1, ["damaged SIM_JOIN message dropped", "SIM_JOIN: 3 damaged messages",
                            "no SIM_JOIN from a"]),
    ("msg-nan-pose", sonar_pose_case, {}, 1,
     ["statuses at the non-finite poses: [-1]", "SONAR_RANGES            31        31        28"]),
    ("msg-nan-command", replay_case, {"which": "actuator"}, 1,
     ["rejected ACTUATOR_CMD", "= nan outside", "10 rejected commands"]),
    ("msg-enum-and-nan-faults", replay_case, {"which": "faults"}, 1,
     ["fault refused", "unknown kind 99", "value and value2 must be finite",
      "input FAULTS: 1 message dropped that is not a whole fault_t",
      "input ACTUATOR_CMD: 1 message dropped that is not a whole actuator_cmd_t"]),
]


def _params():
    for c in CASES:
        yield c if hasattr(c, "marks") else pytest.param(*c, id=c[0])


@pytest.mark.timeout(90)
@pytest.mark.parametrize("case_id,runner,kwargs,rc,needles", list(_params()))
def test_bad_input(tmp_path, case_id, runner, kwargs, rc, needles):
    t0 = time.monotonic()
    res = runner(tmp_path, **kwargs)
    assert res.rc >= 0, f"ended by signal {-res.rc}:\n{res.out}"
    assert "Traceback" not in res.out, res.out
    if rc == "fail":
        assert res.rc != 0, res.out
    else:
        assert res.rc == rc, res.out
    for n in needles:
        assert n in res.out, f"{n!r} not in:\n{res.out}"
    if res.run_dir is not None:  # scored exactly when the run started
        assert (res.run_dir / "metrics.json").exists() == (rc == 0), res.out
    assert time.monotonic() - t0 < 60


def test_the_matrix_is_big_enough():
    assert len(CASES) >= 40
    assert len({c.values[0] if hasattr(c, "marks") else c[0] for c in CASES}) == len(CASES)
