"""Fault logs (LCM logs whose FAULTS events are replayed into a run) and log mutation.

``tools/sil.sh run SCENARIO --faults F.lcmlog`` starts ``auvsil_faults``, which
publishes each fault on a lockstep tick ahead of its start, so runs with faults
stay deterministic. Write a fault log from ``--fault`` options, a YAML script, or both:

    python -m auvsil.faults --out F.lcmlog \\
        --fault t_s=60,target=fls,kind=dropout,duration_s=20,beams=10-20 \\
        --fault t_s=90,target=vertical_altimeter,kind=stuck,value=5
    python -m auvsil.faults --spec script.yaml --out F.lcmlog [--seed N]
    python -m auvsil.faults --list          # targets, kinds and allowed values

A script (keys of a fault as in --fault; only t_s, target and kind are required):

    seed: 100                 # optional: added to every fault's seed
    faults:
      - {t_s: 60, target: fls, kind: noise, value: 0.5, duration_s: 20, beams: 10-20}
      - {t_s: 90, target: nav_position, kind: drift, value: 0.1, value2: -0.05}
      - {t_s: 120, target: "channel:STATE_EST@cas", kind: delay, value: 5}

Fault keys: t_s [s] (start, simulated time), target, kind, value, value2,
duration_s [s] (0 = until a clear), beams (fls only: "A-B", [A, B] or one beam,
0..44), seed (default: the fault's number, 1 for the first, so two faults draw
differently). Faults are numbered from 1 in script order, --fault options after
the script's. Every fault is checked as auvsil_faults checks it (the C++ check()
in common/faults); a refused fault names its number, target, field and the
allowed values, and nothing is written. Each fault is one FAULTS event stamped
with its start time (utime = start_utime).

Mutate a recorded log (any LCM log of a run):

    python -m auvsil.faults mutate IN.lcmlog -o OUT.lcmlog [--seed N]
        [--from-s T0] [--to-s T1]            # default window of the operations
        [--drop CHANNEL:FRACTION[:T0:T1]]    # drop a seeded fraction of the messages
        [--delay CHANNEL:SECONDS[:T0:T1]]    # utime and event time later
        [--bias CHANNEL.FIELD:VALUE[:T0:T1]] # add VALUE (arrays: each element)
        [--freeze CHANNEL[:T0:T1]]           # hold the last message before T0
        [--splice OTHER.lcmlog:T0:T1] [--splice-channels A,B]

Operations repeat and apply in command-line order. Times are simulated seconds
(the messages' utime); a window [T0, T1] is inclusive, an empty bound is open
(``STATE_EST:0.2:30:`` from 30 s on). Events on channels no operation touches
are copied byte for byte. A bad channel, field, type or number exits with
status 2 and leaves no output file. Details: docs/faults.md.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import struct
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import lcm
import numpy as np
import yaml

# ---------------------------------------------------------------------------
# Targets, kinds and the checks: a transcription of common/faults/src/faults.cpp
# (check(), kinds_for(), owner_of()). Keep the two identical in what they accept.

KIND_NAMES = ("clear", "dropout", "stuck", "bias", "noise", "scale", "max_range", "spurious",
              "rate_limit", "drift", "freeze", "drop", "delay", "corrupt", "silent")
KINDS = {name: code for code, name in enumerate(KIND_NAMES)}  # = fault_t KIND_*

SONARS = ("vertical_altimeter", "forward_altimeter", "sss_port", "sss_starboard", "fls")
FINS = ("fin_top", "fin_bottom", "fin_port", "fin_starboard")
ACTUATORS = FINS + ("propeller",)
NAV = ("nav", "nav_position", "nav_heading", "nav_depth")
NAV_SENSORS = ("imu_gyro", "imu_accel", "dvl", "depth_sensor", "heading_sensor")
#: the fixed target names; besides these: "channel:NAME", "channel:NAME@node", "node:NAME"
TARGETS = SONARS + ACTUATORS + NAV + NAV_SENSORS
FLS_BEAMS = 45

SONAR_KINDS = ("clear", "dropout", "stuck", "bias", "noise", "scale", "max_range", "spurious")
FIN_KINDS = ("clear", "dropout", "stuck", "bias", "noise", "scale", "rate_limit")
PROPELLER_KINDS = ("clear", "dropout", "stuck", "bias", "noise", "scale")
NAV_KINDS = ("clear", "freeze")
NAV_OFFSET_KINDS = ("clear", "bias", "drift")
IMU_KINDS = ("clear", "bias", "noise", "scale")
DVL_KINDS = ("clear", "dropout", "bias", "noise", "scale")
DEPTH_SENSOR_KINDS = ("clear", "dropout", "bias", "noise", "stuck")
HEADING_SENSOR_KINDS = ("clear", "dropout", "bias", "noise")
CHANNEL_KINDS = ("clear", "drop", "delay", "freeze", "corrupt")
NODE_KINDS = ("clear", "silent")

KIND_MEANING = {
    "clear": "ends every earlier fault on the target",
    "dropout": "no valid measurement",
    "stuck": "reads value",
    "bias": "value added",
    "noise": "Gaussian noise added, standard deviation value",
    "scale": "times value",
    "max_range": "no echo within max range",
    "spurious": "a ghost echo at range value where the true echo is farther",
    "rate_limit": "slews at most value",
    "drift": "an offset growing at value per second",
    "freeze": "the receiver keeps the last message",
    "drop": "a fraction value of the messages is lost",
    "delay": "messages arrive value ticks late",
    "corrupt": "a fraction value of the messages get every float NaN",
    "silent": "keeps acknowledging ticks, publishes nothing",
}
# where a family's meaning differs from the above
_FAMILY_MEANING = {
    ("fin_top", "dropout"): "holds where it is",
    ("fin_top", "stuck"): "holds angle value",
    ("propeller", "dropout"): "lost (0 rev/s)",
    ("propeller", "stuck"): "turns at value",
    ("nav", "freeze"): "the navigation estimate is frozen",
    ("nav_position", "bias"): "value north, value2 east added (nav_depth: value)",
    ("nav_position", "drift"): "offsets growing at value north, value2 east per second",
}

_NAME = re.compile(r"[A-Za-z0-9_-]{1,64}")
_INT64 = (-(2**63), 2**63 - 1)


def kind_name(kind: int) -> str:
    return KIND_NAMES[kind] if 0 <= kind < len(KIND_NAMES) else "unknown"


def _valid_name(s: str) -> bool:
    return _NAME.fullmatch(s) is not None


def parse_channel_target(target: str) -> tuple[str, str] | None:
    """("NAME", "node") for "channel:NAME@node", ("NAME", "") for "channel:NAME", else None."""
    if not target.startswith("channel:"):
        return None
    channel, at, node = target[8:].partition("@")
    if _valid_name(channel) and (not at or _valid_name(node)):
        return channel, node
    return None


def parse_node_target(target: str) -> str | None:
    """NAME for "node:NAME", else None."""
    if target.startswith("node:") and _valid_name(target[5:]):
        return target[5:]
    return None


def kinds_for(target: str) -> tuple[str, ...] | None:
    """The kinds a target accepts; None for an unknown target."""
    if target in SONARS:
        return SONAR_KINDS
    if target == "propeller":
        return PROPELLER_KINDS
    if target in ACTUATORS:
        return FIN_KINDS
    if target == "nav":
        return NAV_KINDS
    if target in NAV:
        return NAV_OFFSET_KINDS
    if target in ("imu_gyro", "imu_accel"):
        return IMU_KINDS
    if target == "dvl":
        return DVL_KINDS
    if target == "depth_sensor":
        return DEPTH_SENSOR_KINDS
    if target == "heading_sensor":
        return HEADING_SENSOR_KINDS
    if parse_channel_target(target) is not None:
        return CHANNEL_KINDS
    if parse_node_target(target) is not None:
        return NODE_KINDS
    return None


def owner_of(target: str) -> str:
    """Who applies a fault on the target: "sonar", "plant", "gnc", "navsensors", "runtime"
    or ""."""
    if target in SONARS:
        return "sonar"
    if target in ACTUATORS:
        return "plant"
    if target in NAV:
        return "gnc"
    if target in NAV_SENSORS:
        return "navsensors"
    if parse_channel_target(target) is not None or parse_node_target(target) is not None:
        return "runtime"
    return ""


@dataclass(frozen=True)
class ValueRule:
    """value in [lo, hi] unit; |value2| <= value2_abs when set; whole: an integer value."""

    lo: float
    hi: float
    unit: str
    value2_abs: float | None = None
    value2_unit: str = ""
    whole: bool = False


def value_rule(target: str, kind: str) -> ValueRule | None:
    """The allowed values of a kind on a target it applies to; None: value is not checked."""
    sonar = owner_of(target) == "sonar"
    propeller = target == "propeller"
    if owner_of(target) == "navsensors":
        return _nav_sensor_rule(target, kind)
    if kind == "stuck":
        if sonar:
            return ValueRule(0.0, 1000.0, "m")
        if propeller:
            return ValueRule(-100.0, 100.0, "rev/s")
        return ValueRule(-0.5 * math.pi, 0.5 * math.pi, "rad")
    if kind == "bias":
        if sonar:
            return ValueRule(-1000.0, 1000.0, "m")
        if target == "nav_heading":
            return ValueRule(-math.pi, math.pi, "rad")
        if owner_of(target) == "gnc":
            return ValueRule(-1e5, 1e5, "m", 1e5, "m")
        if propeller:
            return ValueRule(-100.0, 100.0, "rev/s")
        return ValueRule(-1.0, 1.0, "rad")
    if kind == "noise":
        if sonar:
            return ValueRule(0.0, 100.0, "m (standard deviation)")
        if propeller:
            return ValueRule(0.0, 100.0, "rev/s (standard deviation)")
        return ValueRule(0.0, 1.0, "rad (standard deviation)")
    if kind == "scale":
        return ValueRule(0.0, 10.0, "(factor)")
    if kind == "spurious":
        return ValueRule(0.01, 1000.0, "m (ghost echo range)")
    if kind == "rate_limit":
        return ValueRule(1e-4, 100.0, "rad/s")
    if kind == "drift":
        if target == "nav_heading":
            return ValueRule(-1.0, 1.0, "rad/s")
        return ValueRule(-100.0, 100.0, "m/s", 100.0, "m/s")
    if kind in ("drop", "corrupt"):
        return ValueRule(0.0, 1.0, "(fraction of messages)")
    if kind == "delay":
        return ValueRule(1.0, 1000.0, "ticks", whole=True)
    return None


def _nav_sensor_rule(target: str, kind: str) -> ValueRule | None:
    """value_rule for the navigation sensors (units by target)."""
    gyro, accel = target == "imu_gyro", target == "imu_accel"
    heading, depth = target == "heading_sensor", target == "depth_sensor"
    if kind == "bias":
        if gyro:
            return ValueRule(-0.1, 0.1, "rad/s")
        if accel:
            return ValueRule(-10.0, 10.0, "m/s^2")
        if heading:
            return ValueRule(-math.pi, math.pi, "rad")
        return ValueRule(-1000.0, 1000.0, "m") if depth else ValueRule(-10.0, 10.0, "m/s")
    if kind == "noise":
        if gyro:
            return ValueRule(0.0, 1.0, "rad/s (standard deviation)")
        if heading:
            return ValueRule(0.0, 1.0, "rad (standard deviation)")
        if accel:
            return ValueRule(0.0, 10.0, "m/s^2 (standard deviation)")
        if depth:
            return ValueRule(0.0, 100.0, "m (standard deviation)")
        return ValueRule(0.0, 10.0, "m/s (standard deviation)")
    if kind == "scale":
        return ValueRule(0.0, 10.0, "(factor)")
    if kind == "stuck":
        return ValueRule(-100.0, 10000.0, "m")
    return None


def describe_targets() -> str:
    """= describe_targets() in faults.cpp: the target families and their kinds."""
    return ("sonars (vertical_altimeter, forward_altimeter, sss_port, sss_starboard, fls "
            "[beam_first..beam_last]): " + ", ".join(SONAR_KINDS)
            + "; fins (fin_top, fin_bottom, fin_port, fin_starboard): " + ", ".join(FIN_KINDS)
            + "; propeller: " + ", ".join(PROPELLER_KINDS) + "; nav: " + ", ".join(NAV_KINDS)
            + "; nav_position, nav_heading, nav_depth: " + ", ".join(NAV_OFFSET_KINDS)
            + "; imu_gyro, imu_accel: " + ", ".join(IMU_KINDS) + "; dvl: " + ", ".join(DVL_KINDS)
            + "; depth_sensor: " + ", ".join(DEPTH_SENSOR_KINDS)
            + "; heading_sensor: " + ", ".join(HEADING_SENSOR_KINDS)
            + "; channel:NAME or channel:NAME@node: " + ", ".join(CHANNEL_KINDS)
            + "; node:NAME: " + ", ".join(NODE_KINDS))


def check_fault(f, label: str = "fault") -> str:
    """"" when the fault_t ``f`` is applicable, else why not (the outcome of C++ check()).

    ``label`` names the fault in the message ("fault 3 of x.yaml")."""
    target, kind = f.target, int(f.kind)
    kname = kind_name(kind)
    who = f"{label} on '{target}' ({kname})"
    kinds = kinds_for(target)
    if kinds is None:
        return f"{label}: target '{target}' is unknown; targets: {describe_targets()}"
    if kname not in kinds:
        return (f"{label} on '{target}': kind {kind} ({kname}) does not apply; "
                f"kinds: {', '.join(kinds)}")
    if f.start_utime < 0 or f.start_utime > 10**13:
        return f"{who}: start time t_s must be in [0, 1e7] s (start_utime {f.start_utime} us)"
    d = f.duration_s
    if not math.isfinite(d) or d < 0.0 or d > 1e7:
        return f"{who}: duration_s {d:g} must be in [0, 1e7] s (0 = until cleared)"
    if not math.isfinite(f.value) or not math.isfinite(f.value2):
        return f"{who}: value and value2 must be finite (value {f.value}, value2 {f.value2})"
    if f.beam_first != -1 or f.beam_last != -1:
        beams = f"beams {f.beam_first}-{f.beam_last}"
        if target != "fls":
            return f"{who}: {beams}: beam_first/beam_last apply to the fls only"
        if kname == "clear":
            return f"{who}: {beams}: a clear ends every fls fault and takes no beams"
        if f.beam_first < 0 or f.beam_last > FLS_BEAMS - 1 or f.beam_first > f.beam_last:
            return f"{who}: {beams}: beams must satisfy 0 <= beam_first <= beam_last <= 44"
    rule = value_rule(target, kname)
    if rule is None:
        return ""
    if rule.whole and not float(f.value).is_integer():
        return f"{who}: value {f.value:.10g} must be a whole number of ticks"
    if rule.value2_abs is not None and abs(f.value2) > rule.value2_abs:
        return (f"{who}: value2 {f.value2:.10g} must be in [{-rule.value2_abs:g}, "
                f"{rule.value2_abs:g}] {rule.value2_unit}")
    if f.value < rule.lo or f.value > rule.hi:
        return f"{who}: value {f.value:.10g} must be in [{rule.lo:g}, {rule.hi:g}] {rule.unit}"
    return ""


def _fmt(x: float) -> str:
    for v, name in ((math.pi, "pi"), (0.5 * math.pi, "pi/2")):
        if abs(x) == v:
            return ("-" if x < 0 else "") + name
    return f"{x:g}"


def value_table() -> str:
    """Targets, kinds and their values, one block per target family (--list)."""
    families = (
        ("sonars: " + ", ".join(SONARS) + " (fls: beams A-B, 0 <= A <= B <= 44)", "fls",
         SONAR_KINDS),
        ("fins: " + ", ".join(FINS), "fin_top", FIN_KINDS),
        ("propeller", "propeller", PROPELLER_KINDS),
        ("nav", "nav", NAV_KINDS),
        ("nav_position, nav_depth", "nav_position", NAV_OFFSET_KINDS),
        ("nav_heading", "nav_heading", NAV_OFFSET_KINDS),
        ("imu_gyro (every axis)", "imu_gyro", IMU_KINDS),
        ("imu_accel (every axis)", "imu_accel", IMU_KINDS),
        ("dvl (every axis of the bottom-track velocity)", "dvl", DVL_KINDS),
        ("depth_sensor", "depth_sensor", DEPTH_SENSOR_KINDS),
        ("heading_sensor", "heading_sensor", HEADING_SENSOR_KINDS),
        ("channel:NAME, channel:NAME@node (NAME, node: [A-Za-z0-9_-]{1,64}; @node: that "
         "receiver only)", "channel:X", CHANNEL_KINDS),
        ("node:NAME", "node:X", NODE_KINDS),
    )
    lines = []
    for title, rep, kinds in families:
        lines.append(title)
        for k in kinds:
            rule = value_rule(rep, k)
            if rule is None:
                val = "-"
            else:
                val = f"value in [{_fmt(rule.lo)}, {_fmt(rule.hi)}] {rule.unit}"
                if rule.whole:
                    val += ", whole"
                if rule.value2_abs is not None:
                    val += f", value2 in [{_fmt(-rule.value2_abs)}, {_fmt(rule.value2_abs)}]"
            meaning = _FAMILY_MEANING.get((rep, k), KIND_MEANING[k])
            lines.append(f"  {k:<11s} {val:<58s} {meaning}")
    lines.append("every fault: t_s >= 0 s, duration_s in [0, 1e7] s (0 = until a clear), "
                 "value and value2 finite")
    return "\n".join(lines)


# ---------------------------------------------------------------------------
# Fault specs -> fault_t

SPEC_KEYS = ("t_s", "target", "kind", "value", "value2", "duration_s", "beams", "seed")


def _us(seconds: float) -> int:
    """Seconds to microseconds, rounded half away from zero (std::llround)."""
    return int(math.copysign(math.floor(abs(seconds) * 1e6 + 0.5), seconds))


def _number(spec: dict, key: str, label: str, default: float | None = None) -> float:
    v = spec.get(key)
    if v is None:
        v = default
    if v is None:
        raise ValueError(f"{label}: {key} is required")
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise ValueError(f"{label}: {key} must be a number, got {v!r}")
    try:
        return float(v)
    except ValueError:
        raise ValueError(f"{label}: {key} must be a number, got {v!r}") from None


def _integer(v, what: str, label: str) -> int:
    if isinstance(v, bool):
        raise ValueError(f"{label}: {what} must be an integer, got {v!r}")
    if isinstance(v, int):
        return v
    if isinstance(v, float) and v.is_integer():
        return int(v)
    if isinstance(v, str):
        with contextlib.suppress(ValueError):
            return int(v.strip())
    raise ValueError(f"{label}: {what} must be an integer, got {v!r}")


def _beams(v, label: str) -> tuple[int, int]:
    """beams: "A-B", [A, B], one beam N (N-N), "all" or -1 (every beam) -> (first, last)."""
    bad = ValueError(f"{label}: beams must be 'A-B', [A, B] or one beam number "
                     f"(0 <= A <= B <= {FLS_BEAMS - 1}), got {v!r}")
    if isinstance(v, str):
        s = v.strip()
        if s == "all":
            return -1, -1
        m = re.fullmatch(r"(\d+)\s*-\s*(\d+)", s)
        if m:
            return int(m[1]), int(m[2])
        try:
            n = int(s)
        except ValueError:
            raise bad from None
        return n, n
    if isinstance(v, (list, tuple)):
        if len(v) != 2:
            raise bad
        try:
            return _integer(v[0], "beams", label), _integer(v[1], "beams", label)
        except ValueError:
            raise bad from None
    if isinstance(v, int) and not isinstance(v, bool):
        return v, v
    raise bad


def make_fault(spec: dict, index: int = 0, seed_offset: int = 0, where: str = ""):
    """A checked fault_t from a spec {t_s, target, kind[, value, value2, duration_s, beams,
    seed]}; ValueError (naming the fault, the field and what is allowed) on bad input.

    ``index``: the fault's place in its script (0-based; the fault is numbered index + 1 in
    messages and its seed defaults to index + 1); ``seed_offset`` is added to the seed;
    ``where`` follows the number in messages (" of x.yaml")."""
    from auvsil import fault_t

    label = f"fault {index + 1}{where}"
    if not isinstance(spec, dict):
        raise ValueError(f"{label}: expected a mapping with keys {', '.join(SPEC_KEYS)}, "
                         f"got {spec!r}")
    target, kind = spec.get("target"), spec.get("kind")
    full = label + (f" on '{target}'" if isinstance(target, str) else "") + (
        f" ({kind})" if isinstance(kind, str) else "")
    unknown = [k for k in spec if k not in SPEC_KEYS]
    if unknown:
        raise ValueError(f"{full}: unknown key{'s' if len(unknown) > 1 else ''} "
                         f"{', '.join(map(repr, unknown))}; keys: {', '.join(SPEC_KEYS)}")
    for key in ("t_s", "target", "kind"):
        if spec.get(key) is None:
            raise ValueError(f"{full}: {key} is required")
    if not isinstance(target, str):
        raise ValueError(f"{label}: target must be a string, got {target!r} "
                         f"(targets: {describe_targets()})")
    kinds = kinds_for(target)
    if kinds is None:
        raise ValueError(f"{label}: target '{target}' is unknown; targets: {describe_targets()}")
    if kind not in KINDS:
        raise ValueError(f"{label} on '{target}': kind {kind!r} is unknown; kinds for "
                         f"'{target}': {', '.join(kinds)}")
    t_s = _number(spec, "t_s", full)
    if not math.isfinite(t_s) or abs(t_s) > 9e12:
        raise ValueError(f"{full}: t_s must be a finite number of seconds >= 0, got {t_s}")
    first, last = _beams(spec["beams"], full) if spec.get("beams") is not None else (-1, -1)
    seed = _integer(spec.get("seed", index + 1), "seed", full) + int(seed_offset)
    if not _INT64[0] <= seed <= _INT64[1]:
        raise ValueError(f"{full}: seed {seed} does not fit a 64-bit integer")
    f = fault_t()
    f.start_utime = _us(t_s)
    f.utime = f.start_utime
    f.target = target
    f.kind = KINDS[kind]
    f.value = _number(spec, "value", full, 0.0)
    f.value2 = _number(spec, "value2", full, 0.0)
    f.duration_s = _number(spec, "duration_s", full, 0.0)
    # out-of-int16 beams are refused by the check below before anything is encoded
    f.beam_first, f.beam_last = first, last
    f.seed = seed
    err = check_fault(f, label)
    if err:
        raise ValueError(err)
    return f


def faults_from_script(doc, where: str = "", seed: int = 0, first_index: int = 0) -> list:
    """The checked fault_t of a parsed YAML script ``{seed: N, faults: [...]}``."""
    if not isinstance(doc, dict) or not isinstance(doc.get("faults"), list):
        raise ValueError(f"fault script{where}: expected a mapping with a 'faults' list, "
                         f"got {type(doc).__name__}")
    unknown = [k for k in doc if k not in ("faults", "seed", "description")]
    if unknown:
        raise ValueError(f"fault script{where}: unknown key(s) {', '.join(map(repr, unknown))}; "
                         "keys: faults, seed, description")
    offset = seed + (_integer(doc["seed"], "seed", f"fault script{where}")
                     if doc.get("seed") is not None else 0)
    return [make_fault(s, first_index + i, offset, where) for i, s in enumerate(doc["faults"])]


def load_script(path: str | Path, seed: int = 0, first_index: int = 0) -> list:
    """The checked fault_t of a YAML fault script file."""
    path = Path(path)
    if path.exists() and not path.is_file():
        raise ValueError(f"{path}: not a regular file")
    try:
        doc = yaml.safe_load(path.read_text())
    except OSError as e:
        raise ValueError(f"{path}: cannot read: {e.strerror}") from e
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not UTF-8 text ({e.reason} at byte {e.start})") from None
    except yaml.YAMLError as e:
        raise ValueError(f"{path}: not valid YAML: {e}") from e
    except RecursionError:
        raise ValueError(f"{path}: not a usable YAML document (nested too deeply)") from None
    return faults_from_script(doc, f" of {path.name}", seed, first_index)


@contextlib.contextmanager
def _atomic_log(path: str | Path):
    """An lcm.EventLog writing to a temporary file renamed to ``path`` on success only."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    log = None
    try:
        log = lcm.EventLog(tmp, "w", overwrite=True)
        yield log
        log.close()
        log = None
        os.replace(tmp, path)
    finally:
        if log is not None:
            log.close()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


def write_faults(path: str | Path, faults: list) -> int:
    """Write fault_t messages as they are (no check) on FAULTS, each event stamped with its
    start_utime, in start order. Returns the number written."""
    ordered = sorted(faults, key=lambda f: f.start_utime)
    data = [(f.start_utime, f.encode()) for f in ordered]  # encode errors before any write
    with _atomic_log(path) as log:
        for t, d in data:
            log.write_event(t, "FAULTS", d)
    return len(data)


def write_fault_log(path: str | Path, specs: list[dict], seed: int = 0) -> int:
    """Check the specs (numbered in list order) and write them as a fault log."""
    return write_faults(path, [make_fault(s, i, seed) for i, s in enumerate(specs)])


def _parse_cli_fault(text: str) -> dict:
    spec = {}
    for item in text.split(","):
        if "=" not in item:
            raise argparse.ArgumentTypeError(f"'{item}': expected key=value")
        k, v = item.split("=", 1)
        spec[k.strip()] = v.strip()
    return spec


# ---------------------------------------------------------------------------
# Seeded draws: = uniform01() and hash_string() in faults.cpp


_M64 = (1 << 64) - 1


def _splitmix(x: int) -> int:
    x = (x + 0x9E3779B97F4A7C15) & _M64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _M64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _M64
    return x ^ (x >> 31)


def uniform01(seed: int, a: int, b: int) -> float:
    """A number in [0, 1) fixed by (seed, a, b): the C++ uniform01()."""
    h = _splitmix(_splitmix(_splitmix(seed & _M64) ^ (a & _M64)) ^ (b & _M64))
    return (h >> 11) * (1.0 / 9007199254740992.0)


def hash_string(s: str) -> int:
    """FNV-1a of the UTF-8 bytes: the C++ hash_string()."""
    h = 14695981039346656037
    for c in s.encode():
        h = ((h ^ c) * 1099511628211) & _M64
    return h


# ---------------------------------------------------------------------------
# mutate


class MutateError(ValueError):
    """A bad operation, channel, field, number or input log."""


_NUMERIC = {"int8_t": 8, "int16_t": 16, "int32_t": 32, "int64_t": 64, "float": 0, "double": 0}


class _Event:
    __slots__ = ("ts", "channel", "data", "utime", "seq")

    def __init__(self, ts, channel, data, utime, seq):
        self.ts, self.channel, self.data, self.utime, self.seq = ts, channel, data, utime, seq


class _Source:
    """The events of one log, with each channel's type and each event's simulated time."""

    def __init__(self, path: str | Path):
        from auvsil import logs

        self.path = Path(path)
        if not self.path.is_file():
            raise MutateError(f"{path}: no such log file")
        try:
            log = lcm.EventLog(str(self.path), "r")
        except (OSError, ValueError) as e:
            raise MutateError(f"{path}: cannot read: {e}") from e
        try:
            raw = [(e.timestamp, e.channel, e.data) for e in log]
            size = log.size()
        finally:
            log.close()
        if not raw and size > 0:
            raise MutateError(f"{path}: not an LCM log (no event found)")
        used = sum(28 + len(c.encode()) + len(d) for _, c, d in raw)
        self.skipped_bytes = max(0, size - used)
        by_fp = None
        self.types: dict[str, type | None] = {}
        first: dict[str, bytes] = {}
        for _, c, d in raw:
            first.setdefault(c, d)
        for c, d in first.items():
            tn = logs.CHANNEL_TYPES.get(c)
            if tn is not None:
                try:
                    self.types[c] = logs.lcm_type(tn)
                except logs.LogError as e:
                    raise MutateError(str(e)) from e
                continue
            if by_fp is None:
                by_fp = _types_by_fingerprint()
            self.types[c] = by_fp.get(d[:8]) if len(d) >= 8 else None
        stamp = {c: _utime_reader(cls) for c, cls in self.types.items()}
        counts: dict[str, int] = {}
        self.events = []
        for ts, c, d in raw:
            k = counts.get(c, 0)
            counts[c] = k + 1
            self.events.append(_Event(ts, c, d, stamp[c](d), k))
        self.counts = counts
        self.clock = _Clock(self.events)

    @property
    def channels(self) -> list[str]:
        return sorted(self.counts)


def _types_by_fingerprint() -> dict[bytes, type]:
    """Packed fingerprint -> generated class, for every generated type of the package."""
    import auvsil
    from auvsil import logs

    out = {}
    names = set(logs.TYPE_NAMES) | {n for n in dir(auvsil) if n.endswith("_t")}
    for n in sorted(names):
        try:
            cls = logs.lcm_type(n)
        except logs.LogError:
            continue
        if hasattr(cls, "_get_packed_fingerprint"):
            out[cls._get_packed_fingerprint()] = cls
    return out


def _utime_reader(cls):
    """data -> the message's utime [us], or None (unknown type, no utime, wrong fingerprint)."""
    if cls is None or not cls.__slots__ or cls.__slots__[0] != "utime" or \
            cls.__typenames__[0] != "int64_t":
        return lambda _d: None
    fp = cls._get_packed_fingerprint()

    def read(d: bytes):
        if len(d) >= 16 and d[:8] == fp:
            return struct.unpack_from(">q", d, 8)[0]
        return None

    return read


class _Clock:
    """Simulated time -> the log's event timestamps, piecewise linear over the SIM_CLOCK
    ticks (or every timed event), slope 1 outside: identity for a log stamped in simulated
    time, the logger's wall clock for a recorded run."""

    def __init__(self, events):
        timed = [(e.utime, e.ts, e.channel) for e in events if e.utime is not None]
        pairs = [(u, t) for u, t, c in timed if c == "SIM_CLOCK"] or [(u, t) for u, t, _ in timed]
        if not pairs:
            self.u = self.t = None
            return
        arr = np.array(sorted(pairs), dtype=np.float64)
        u, first = np.unique(arr[:, 0], return_index=True)
        self.u, self.t = u, np.maximum.accumulate(arr[first, 1])

    def __call__(self, utime: int) -> float:
        if self.u is None:
            return float(utime)
        if utime <= self.u[0]:
            return self.t[0] + (utime - self.u[0])
        if utime >= self.u[-1]:
            return self.t[-1] + (utime - self.u[-1])
        return float(np.interp(utime, self.u, self.t))


@dataclass
class _Op:
    kind: str  # drop | delay | bias | freeze | splice
    text: str  # as given, for messages
    channel: str = ""
    field: str = ""
    number: float = 0.0
    path: str = ""
    t0: int | None = None  # [us] window; None: open
    t1: int | None = None
    own_window: bool = False

    @property
    def name(self) -> str:
        return f"--{self.kind} {self.text}"

    def window(self) -> str:
        if self.t0 is None and self.t1 is None:
            return ""
        lo = "" if self.t0 is None else f"{self.t0 * 1e-6:g}"
        hi = "" if self.t1 is None else f"{self.t1 * 1e-6:g}"
        return f" [{lo}, {hi}] s"

    def covers(self, utime) -> bool:
        return utime is not None and (self.t0 is None or utime >= self.t0) and (
            self.t1 is None or utime <= self.t1)


def _seconds(text: str, what: str, op: str, allow_empty: bool = False) -> int | None:
    if allow_empty and text.strip() == "":
        return None
    return _us(_value(text, what, op))


def _value(text: str, what: str, op: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise MutateError(f"{op}: {what} {text!r} is not a number") from None
    if not math.isfinite(v):
        raise MutateError(f"{op}: {what} {text!r} must be finite")
    return v


def _parse_op(kind: str, text: str) -> _Op:
    op = _Op(kind, text)
    name = op.name
    if kind == "splice":
        parts = text.rsplit(":", 2)
        if len(parts) != 3 or not parts[0]:
            raise MutateError(f"{name}: expected OTHER.lcmlog:T0:T1")
        op.path = parts[0]
        window = parts[1:]
    else:
        head, *rest = text.split(":")
        n_values = 0 if kind == "freeze" else 1
        if len(rest) not in (n_values, n_values + 2):
            form = {"drop": "CHANNEL:FRACTION", "delay": "CHANNEL:SECONDS",
                    "bias": "CHANNEL.FIELD:VALUE", "freeze": "CHANNEL"}[kind]
            raise MutateError(f"{name}: expected {form} or {form}:T0:T1")
        if kind == "bias":
            op.channel, dot, op.field = head.partition(".")
            if not dot or not op.field:
                raise MutateError(f"{name}: expected CHANNEL.FIELD:VALUE (e.g. "
                                  "SONAR_RANGES.fls_m:-2.0)")
        else:
            op.channel = head
        if not op.channel:
            raise MutateError(f"{name}: no channel")
        if kind == "drop":
            op.number = _value(rest[0], "FRACTION", name)
            if not 0.0 <= op.number <= 1.0:
                raise MutateError(f"{name}: FRACTION {rest[0]} must be in [0, 1]")
        elif kind == "delay":
            op.number = _value(rest[0], "SECONDS", name)
            if op.number < 0.0 or op.number > 1e7:
                raise MutateError(f"{name}: SECONDS {rest[0]} must be in [0, 1e7]")
        elif kind == "bias":
            op.number = _value(rest[0], "VALUE", name)
        window = rest[n_values:]
    if window:
        op.own_window = True
        op.t0 = _seconds(window[0], "T0", name, allow_empty=True)
        op.t1 = _seconds(window[1], "T1", name, allow_empty=True)
        if op.t0 is not None and op.t1 is not None and op.t0 > op.t1:
            raise MutateError(f"{name}: T0 {window[0]} is after T1 {window[1]}")
    return op


def _scalar_add(v, number, bits: int, where: str):
    if bits == 0:
        return v + number
    out = v + int(number)
    if not -(1 << (bits - 1)) <= out < (1 << (bits - 1)):
        raise MutateError(f"{where}: {v} + {int(number)} = {out} overflows int{bits}_t")
    return out


def _add(v, number, bits: int, where: str):
    if isinstance(v, (list, tuple)):
        return [_add(x, number, bits, where) for x in v]
    return _scalar_add(v, number, bits, where)


class _Mutation:
    def __init__(self, src: _Source, ops: list[_Op], seed: int, splice_channels):
        self.src, self.ops, self.seed = src, ops, seed
        self.splice_channels = splice_channels
        self.others: dict[str, _Source] = {}
        self.resort = False

    # -- checks against the logs, before anything is changed
    def validate(self):
        known = set(self.src.counts)
        for op in self.ops:
            if op.kind == "splice":
                other = self.others.get(op.path)
                if other is None:
                    other = self.others[op.path] = _Source(op.path)
                known |= set(other.counts)
                if self.splice_channels:
                    for c in self.splice_channels:
                        if c not in self.src.counts and c not in other.counts:
                            raise MutateError(f"--splice-channels: no channel {c!r} in "
                                              f"{self.src.path.name} or {other.path.name}")
                for c in set(self.src.counts) & set(other.counts):
                    a, b = self.src.types.get(c), other.types.get(c)
                    if a is not None and b is not None and a is not b and \
                            (not self.splice_channels or c in self.splice_channels):
                        raise MutateError(f"{op.name}: channel {c} is {a.__name__} in "
                                          f"{self.src.path.name} but {b.__name__} in "
                                          f"{other.path.name}")
        for op in self.ops:
            if op.kind == "splice":
                continue
            if op.channel not in known:
                raise MutateError(f"{op.name}: no channel {op.channel!r} in "
                                  f"{self.src.path.name} (has {', '.join(sorted(known))})")
            cls = self._type(op.channel)
            if cls is None or cls.__slots__[:1] != ["utime"] or cls.__typenames__[0] != "int64_t":
                raise MutateError(f"{op.name}: channel {op.channel} has no known LCM type "
                                  "with a utime")
            if op.kind == "bias":
                self._check_field(op, cls)

    def _type(self, channel):
        cls = self.src.types.get(channel)
        for other in self.others.values():
            cls = cls or other.types.get(channel)
        return cls

    @staticmethod
    def _check_field(op: _Op, cls):
        fields = dict(zip(cls.__slots__, cls.__typenames__, strict=True))
        numeric = [f for f, t in fields.items() if t in _NUMERIC]
        if op.field not in fields:
            raise MutateError(f"{op.name}: {cls.__name__} has no field {op.field!r}; numeric "
                              f"fields: {', '.join(numeric)}")
        tn = fields[op.field]
        if tn not in _NUMERIC:
            raise MutateError(f"{op.name}: field {op.field} is {tn}, not a number; numeric "
                              f"fields: {', '.join(numeric)}")
        if _NUMERIC[tn] and not float(op.number).is_integer():
            raise MutateError(f"{op.name}: field {op.field} is {tn}: VALUE must be a whole "
                              "number")

    # -- the operations
    def run(self) -> list[str]:
        events = self.src.events
        notes = []
        for i, op in enumerate(self.ops):
            events, note = getattr(self, "_" + op.kind)(i, op, events)
            notes.append(note)
        if self.resort:
            events.sort(key=lambda e: e.ts)  # stable: equal stamps keep their order
        self.events = events
        return notes

    def _decode(self, ev: _Event):
        cls = self._type(ev.channel)
        try:
            return cls.decode(ev.data)
        except (ValueError, struct.error) as e:
            raise MutateError(f"{ev.channel}: message {ev.seq} does not decode as "
                              f"{cls.__name__}: {e}") from e

    def _targets(self, op, events):
        return [e for e in events if e.channel == op.channel and op.covers(e.utime)]

    def _drop(self, i, op, events):
        key = hash_string(op.channel) ^ ((i * 0x9E3779B97F4A7C15) & _M64)
        targets = self._targets(op, events)
        gone = {id(e) for e in targets if uniform01(self.seed, key, e.seq) < op.number}
        n = len(targets)
        return ([e for e in events if id(e) not in gone],
                f"drop {op.channel}{op.window()}: {len(gone)} of {n} dropped")

    def _delay(self, _i, op, events):
        d = _us(op.number)
        targets = self._targets(op, events)
        clock = self.src.clock
        for e in targets:
            m = self._decode(e)
            m.utime = e.utime + d
            e.ts = int(round(e.ts + clock(m.utime) - clock(e.utime)))
            e.utime = m.utime
            e.data = m.encode()
        self.resort |= bool(targets) and d != 0
        return events, f"delay {op.channel}{op.window()} +{op.number:g} s: {len(targets)} delayed"

    def _bias(self, _i, op, events):
        cls = self._type(op.channel)
        tn = dict(zip(cls.__slots__, cls.__typenames__, strict=True))[op.field]
        targets = self._targets(op, events)
        for e in targets:
            m = self._decode(e)
            where = f"{op.name}: message {e.seq} of {op.channel}"
            setattr(m, op.field, _add(getattr(m, op.field), op.number, _NUMERIC[tn], where))
            e.data = m.encode()
            if op.field == "utime":
                e.utime = m.utime
        return events, f"bias {op.channel}.{op.field}{op.window()} {op.number:+g}: " \
                       f"{len(targets)} changed"

    def _freeze(self, _i, op, events):
        targets = self._targets(op, events)
        held = None
        if op.t0 is not None:
            for e in events:
                if e.channel == op.channel and e.utime is not None and e.utime < op.t0:
                    held = e
        if held is None and targets:
            held = targets[0]
        n = 0
        if held is not None:
            m = self._decode(held)
            for e in targets:
                if e is held:
                    continue
                m.utime = e.utime
                e.data = m.encode()
                n += 1
        src = "none" if held is None else f"{held.utime * 1e-6:g} s"
        return events, f"freeze {op.channel}{op.window()}: {n} replaced by the message of {src}"

    def _splice(self, _i, op, events):
        other = self.others[op.path]
        chans = set(self.splice_channels) if self.splice_channels else None

        def chosen(e):  # events without a utime (unknown type) are never spliced
            return (chans is None or e.channel in chans) and op.covers(e.utime)

        kept = [e for e in events if not chosen(e)]
        clock = self.src.clock
        new = [_Event(int(round(clock(e.utime) + e.ts - other.clock(e.utime))), e.channel, e.data,
                      e.utime, (1 << 40) + e.seq) for e in other.events if chosen(e)]
        removed = len(events) - len(kept)
        self.resort |= bool(new)
        return kept + new, (f"splice {other.path.name}{op.window()}: {removed} removed, "
                            f"{len(new)} inserted")


def mutate(in_path, out_path, ops: list[tuple[str, str]], seed: int = 1,
           from_s: float | None = None, to_s: float | None = None,
           splice_channels: list[str] | None = None) -> str:
    """Apply ``ops`` [(kind, text) as on the command line, e.g. ("drop", "STATE_EST:0.2")]
    to the log ``in_path`` and write ``out_path``; returns the summary line. MutateError on a
    bad operation (nothing is written)."""
    parsed = [_parse_op(k, t) for k, t in ops]
    if not parsed:
        raise MutateError("no operation given (--drop, --delay, --bias, --freeze, --splice)")
    t0 = None if from_s is None else _seconds(str(from_s), "--from-s", "--from-s")
    t1 = None if to_s is None else _seconds(str(to_s), "--to-s", "--to-s")
    if t0 is not None and t1 is not None and t0 > t1:
        raise MutateError(f"--from-s {from_s} is after --to-s {to_s}")
    for op in parsed:
        if not op.own_window:
            if op.kind == "splice":
                raise MutateError(f"{op.name}: give the window, OTHER.lcmlog:T0:T1")
            op.t0, op.t1 = t0, t1
    out = Path(out_path)
    if not out.parent.is_dir():
        raise MutateError(f"-o {out_path}: no folder {out.parent}")
    src = _Source(in_path)
    job = _Mutation(src, parsed, seed, splice_channels)
    job.validate()
    notes = job.run()
    with _atomic_log(out) as log:
        for e in job.events:
            log.write_event(e.ts, e.channel, e.data)
    head = f"{src.path.name} -> {out.name}: {len(src.events)} events in, {len(job.events)} out"
    if src.skipped_bytes:
        head += f" ({src.skipped_bytes} bytes of the input were not events)"
    return head + "; " + "; ".join(notes)


class _OpAction(argparse.Action):
    """Appends (operation, text) to ``ops``, keeping the command-line order across options."""

    def __call__(self, parser, namespace, values, option_string=None):
        ops = list(getattr(namespace, "ops", None) or [])
        ops.append((self.dest, values))
        namespace.ops = ops


def _mutate_main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.faults mutate", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", help="LCM log to read")
    ap.add_argument("-o", "--out", required=True, help="LCM log to write (may be the input)")
    ap.add_argument("--seed", type=int, default=1, help="seed of --drop (default 1)")
    ap.add_argument("--from-s", type=float, help="start of the default window [s]")
    ap.add_argument("--to-s", type=float, help="end of the default window [s]")
    ap.add_argument("--splice-channels", help="channels --splice replaces (default: all)")
    for name, metavar, text in (
            ("drop", "CHANNEL:FRACTION[:T0:T1]", "drop each message with probability FRACTION "
             "(seeded: the same --seed drops the same messages)"),
            ("delay", "CHANNEL:SECONDS[:T0:T1]", "utime + SECONDS; the event moves as far on "
             "the log's own clock (its SIM_CLOCK ticks), the log stays sorted"),
            ("bias", "CHANNEL.FIELD:VALUE[:T0:T1]", "add VALUE to a numeric field (arrays: "
             "every element; integer fields: a whole VALUE)"),
            ("freeze", "CHANNEL[:T0:T1]", "each message is the last one before T0 (none: the "
             "first in the window) with the current message's utime"),
            ("splice", "OTHER.lcmlog:T0:T1", "the window's events (of --splice-channels) are "
             "replaced by OTHER's events of the same window")):
        ap.add_argument(f"--{name}", dest=name, action=_OpAction, metavar=metavar, help=text)
    ap.set_defaults(ops=[])
    a = ap.parse_args(argv)
    chans = [c.strip() for c in a.splice_channels.split(",") if c.strip()] \
        if a.splice_channels else None
    try:
        print(mutate(a.log, a.out, a.ops, a.seed, a.from_s, a.to_s, chans))
    except MutateError as e:
        print(f"mutate: error: {e}", file=sys.stderr)
        return 2
    return 0


# ---------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] == "mutate":
        return _mutate_main(argv[1:])
    ap = argparse.ArgumentParser(prog="python -m auvsil.faults", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", help="fault log to write")
    ap.add_argument("--fault", action="append", type=_parse_cli_fault, default=[],
                    help="t_s=..,target=..,kind=..[,value=..][,value2=..][,duration_s=..]"
                         "[,beams=A-B][,seed=..]")
    ap.add_argument("--spec", help="YAML fault script (a 'faults' list)")
    ap.add_argument("--seed", type=int, default=0, help="added to every fault's seed")
    ap.add_argument("--list", action="store_true", help="print targets, kinds and values")
    args = ap.parse_args(argv)
    if args.list:
        print(value_table())
        return 0
    if not args.out:
        ap.error("--out is required (or --list)")
    if not args.fault and not args.spec:
        ap.error("give at least one --fault or a --spec")
    try:
        faults = load_script(args.spec, args.seed) if args.spec else []
        n0 = len(faults)
        faults += [make_fault(s, n0 + i, args.seed, " (--fault)") for i, s in enumerate(args.fault)]
        n = write_faults(args.out, faults)
    except ValueError as e:
        ap.error(str(e))
    except OSError as e:
        ap.error(f"{args.out}: cannot write: {e.strerror}")
    print(f"wrote {n} faults to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
