"""Writes the seed corpora of the fuzz targets (test/fuzz/corpus/<target>) from the repo's
own files: grids cut to a few cells, every config and scenario file, fault logs of the fault
matrix's cases, and the messages of a short host run.

    .venv/bin/python test/fuzz/make_seeds.py --build build/release --out /tmp/seeds

The corpora kept in the repo are these seeds merged with what fuzzing found, minimised with
libFuzzer's -merge=1 (docs/fuzzing.md).
"""

from __future__ import annotations

import argparse
import hashlib
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))

import lcm  # noqa: E402
from auvsil import faults, logs  # noqa: E402


def save(folder: Path, data: bytes) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / hashlib.sha1(data).hexdigest()).write_bytes(data)


def small_grid(text: str, ncols: int, nrows: int) -> str:
    """The grid's header and its north-west corner of ncols x nrows cells."""
    lines = text.splitlines()
    header, rows = [], []
    for line in lines:
        (rows if line[:1] in "-0123456789." else header).append(line)
    out = []
    size = {"ncols": f"ncols {ncols}", "nrows": f"nrows {nrows}"}
    for h in header:
        out.append(size.get(h.split()[0].lower(), h))
    out += [" ".join(r.split()[:ncols]) for r in rows[:nrows]]
    return "\n".join(out) + "\n"


def asc_seeds(out: Path) -> None:
    for grid in sorted((REPO / "config/scenarios/terrain").glob("*.asc")):
        text = grid.read_text()
        for ncols, nrows in ((4, 3), (7, 6)):
            kind = b"\x01" if grid.stem.endswith("_ice") else b"\x00"
            save(out / "asc", kind + small_grid(text, ncols, nrows).encode())
    save(out / "asc", b"\x00ncols 3\nnrows 2\nxllcenter 0\nyllcenter 0\ncellsize 5\n"
         b"NODATA_value -9999\n-10 -11 -12\n-13 -9999 -15\n")


YAML_FILES = [(0, "vehicle/hugin1000.yaml"), (1, "sensors/sonar.yaml"),
              (2, "sensors/navigation.yaml"), (3, "gnc/gnc.yaml"), (4, "cas/cas.yaml")]
OPEN_LOOP = (b"initial: {u_mps: 2.05, depth_m: 100}\nsteps:\n"
             b"  - {t_s: 0, fins_deg: [0, 0, 0, 0], propeller_rps: 2.65}\n"
             b"  - {t_s: 10, fins_deg: [12.5, 12.5, 0, 0], propeller_rps: 2.65}\n")


def yaml_seeds(out: Path) -> None:
    for selector, name in YAML_FILES:
        save(out / "yaml", bytes([selector]) + (REPO / "config" / name).read_bytes())
    for scenario in sorted((REPO / "config/scenarios").glob("*.yaml")):
        if b"lat_deg" in scenario.read_bytes():
            continue  # needs the Python tools to resolve it to metres first
        save(out / "yaml", b"\x05" + scenario.read_bytes())
    # A scenario in metres with its geographic origin (what the plant puts on RUN_INFO).
    save(out / "yaml", b"\x05" + (REPO / "config/scenarios/smoke_flat.yaml").read_bytes()
         + b"origin: {lat_deg: 48.2389, lon_deg: -125.7833}\n")
    save(out / "yaml", b"\x06" + OPEN_LOOP)


def fault_log_seeds(out: Path) -> list[bytes]:
    matrix = yaml.safe_load((REPO / "config/faults/matrix.yaml").read_text())
    blobs = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, case in enumerate(matrix["cases"]):
            path = Path(tmp) / f"{i}.lcmlog"
            faults.write_fault_log(path, case["faults"])
            blobs.append(path.read_bytes())
            save(out / "fault_log", blobs[-1])
    return blobs


def channels(replay: Path) -> list[str]:
    """The channel of each selector value, as replay_messages lists them."""
    with tempfile.NamedTemporaryFile() as empty:
        res = subprocess.run([str(replay), empty.name], env={"AUVSIL_FUZZ_PRINT_CHANNELS": "1"},
                             capture_output=True, text=True, check=True)
    return [line for line in res.stdout.splitlines() if line and not line.startswith("replay:")]


def record(index: int, data: bytes, in_view: bool = True) -> bytes:
    return bytes([index | (0x80 if in_view else 0)]) + struct.pack("<H", len(data)) + data


def message_seeds(out: Path, build: Path, fault_logs: list[bytes]) -> None:
    names = channels(build / "bin" / "replay_messages")
    index = {name: i for i, name in enumerate(names)}
    by_channel: dict[str, list[bytes]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "run.lcmlog"
        subprocess.run([str(build / "bin" / "auvsil_host"), "--scenario",
                        str(REPO / "config/scenarios/lawnmower_ains.yaml"), "--max-time-s", "4",
                        "--log", str(log)], check=True, capture_output=True)
        for blob in fault_logs:
            log_f = Path(tmp) / "faults.lcmlog"
            log_f.write_bytes(blob)
            for ev in lcm.EventLog(str(log_f), "r"):
                by_channel.setdefault("FAULTS", []).append(ev.data)
        for ev in lcm.EventLog(str(log), "r"):
            by_channel.setdefault(ev.channel, []).append(ev.data)
    join = logs.lcm_type("node_join_t")()
    join.node, join.rate_hz, join.pid = "gnc", 10.0, 1
    by_channel["SIM_JOIN"] = [join.encode()]
    ack = logs.lcm_type("tick_ack_t")()
    ack.tick, ack.utime, ack.node = 3, 60000, "cas"
    by_channel["SIM_ACK"] = [ack.encode()]
    mixed = b""
    for name, blobs in sorted(by_channel.items()):
        if name not in index:
            continue
        for blob in blobs[1:4] + blobs[-1:]:
            if len(blob) < 4096:
                save(out / "messages", record(index[name], blob))
        if len(blobs[-1]) < 4096:
            mixed += record(index[name], blobs[-1])
    save(out / "messages", mixed)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=str(REPO / "build/release"), help="release build folder")
    ap.add_argument("--out", required=True, help="folder for corpus/<target> seeds")
    a = ap.parse_args()
    out = Path(a.out)
    asc_seeds(out)
    yaml_seeds(out)
    message_seeds(out, Path(a.build), fault_log_seeds(out))
    for target in sorted(p.name for p in out.iterdir()):
        print(target, len(list((out / target).iterdir())), "seeds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
