"""The four vehicle-model tests of thesis section 3.3, run with `auvsil_plant --open-loop`.

Prints the target-versus-model table of thesis 3.3 and plots each test like thesis figures
3.2 to 3.5 (six states against time).

    python -m auvsil.model_tests [--binary PATH] [--vehicle FILE] [--out DIR] [--no-plots]

Exit status 0 when every row is inside its band, 1 otherwise, 2 when it cannot run.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]

# Thesis section 3.3: test id -> (title, initial state, fins [deg], duration [s]).
TESTS = {
    1: ("Test 1: zero fin input, from rest", {"depth_m": 100.0}, [0, 0, 0, 0], 200.0),
    2: (
        "Test 2: maximum yaw rate (top and bottom fins 12.5 deg)",
        {"u_mps": 2.05, "depth_m": 100.0, "propeller_rps": 2.65},
        [12.5, 12.5, 0, 0],
        100.0,
    ),
    3: (
        "Test 3: maximum pitch rate (port and starboard fins 12.5 deg)",
        {"u_mps": 2.05, "depth_m": 100.0, "propeller_rps": 2.65},
        [0, 0, 12.5, 12.5],
        40.0,
    ),
    4: (
        "Test 4: all fins at 12.5 deg",
        {"u_mps": 2.05, "depth_m": 100.0, "propeller_rps": 2.65},
        [12.5, 12.5, 12.5, 12.5],
        150.0,
    ),
}
PROPELLER_RPS = 2.65


@dataclass
class Row:
    test: int
    quantity: str
    target: str
    lo: float
    hi: float
    value: float

    @property
    def ok(self) -> bool:
        return self.lo <= self.value <= self.hi


def find_binary() -> Path | None:
    env = os.environ.get("AUVSIL_PLANT")
    if env:
        return Path(env)
    cands = sorted(REPO.glob("build/*/bin/auvsil_plant"), key=lambda p: p.stat().st_mtime)
    return cands[-1] if cands else None


def load_csv(path: Path) -> dict[str, list[float]]:
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        cols: dict[str, list[float]] = {k: [] for k in reader.fieldnames or []}
        for r in reader:
            for k, v in r.items():
                cols[k].append(float(v))
    cols["t_s"] = [u * 1e-6 for u in cols["utime"]]
    return cols


def run_test(binary: Path, test: int, workdir: Path, vehicle: Path | None = None,
             overrides: dict | None = None) -> dict[str, list[float]]:
    """Runs one thesis test through the open-loop mode and returns its CSV columns."""
    _, initial, fins, duration = TESTS[test]
    doc = {"initial": initial,
           "steps": [{"t_s": 0, "fins_deg": fins, "propeller_rps": PROPELLER_RPS}]}
    if overrides:
        doc["vehicle"] = overrides
    inputs = workdir / f"test{test}.yaml"
    out = workdir / f"test{test}.csv"
    inputs.write_text(yaml.safe_dump(doc))
    cmd = [str(binary), "--open-loop", str(inputs), "--duration", str(duration), "--csv", str(out)]
    if vehicle:
        cmd += ["--vehicle", str(vehicle)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {res.stderr.strip()}")
    return load_csv(out)


def deg(x: float) -> float:
    return math.degrees(x)


def evaluate(data: dict[int, dict[str, list[float]]]) -> list[Row]:
    """The target-versus-model table (thesis 3.3) from the four runs."""
    rows: list[Row] = []
    d = data[1]
    u = d["u_mps"]
    u_end = u[-1]
    t95 = next((t for t, x in zip(d["t_s"], u, strict=True) if x >= 0.95 * u_end), float("nan"))
    roll1 = abs(deg(sum(d["roll_rad"][-100:]) / 100))
    rows += [Row(1, "surge settles [m/s]", "2.05 +- 0.05", 2.0, 2.1, u_end),
             Row(1, "95 % of surge reached [s]", "35 .. 65 (thesis ~50)", 35, 65, t95),
             Row(1, "steady roll [deg]", "0.5 .. 1.5 (thesis ~1)", 0.5, 1.5, roll1)]
    d = data[2]
    att = max(max(abs(deg(x)) for x in d["roll_rad"]), max(abs(deg(x)) for x in d["pitch_rad"]))
    rows += [Row(2, "yaw rate [rad/s]", "0.095 +- 0.010", 0.085, 0.105, abs(d["r_radps"][-1])),
             Row(2, "sway [m/s]", "0.18 .. 0.32 (thesis ~0.25)", 0.18, 0.32, abs(d["v_mps"][-1])),
             Row(2, "surge [m/s]", "1.75 .. 1.95 (thesis ~1.85)", 1.75, 1.95, d["u_mps"][-1]),
             Row(2, "max |roll|, |pitch| [deg]", "< 3", 0.0, 3.0, att)]
    d = data[3]
    n20 = min(len(d["q_radps"]), 200)
    ipk = max(range(n20), key=lambda i: d["q_radps"][i])
    qpk = d["q_radps"][ipk]
    i15 = min(150, len(d["q_radps"]) - 1)
    falling = d["q_radps"][i15] < qpk - 0.01 and d["pitch_rad"][i15] > d["pitch_rad"][ipk]
    wmax = max(abs(x) for x in d["w_mps"][: ipk + 50])
    rows += [Row(3, "peak pitch rate [rad/s]", "0.096 +- 0.010", 0.086, 0.106, qpk),
             Row(3, "pitch rate falls as pitch grows", "yes (1)", 1, 1, 1.0 if falling else 0.0),
             Row(3, "heave [m/s]", "0.2 .. 0.4 (thesis ~0.3)", 0.2, 0.4, wmax),
             Row(3, "max pitch [deg] (thesis: rolls over past ~80)", "info", -1e9, 1e9,
                 max(deg(x) for x in d["pitch_rad"]))]
    d = data[4]
    t = d["t_s"]
    late = [abs(deg(r)) for tt, r in zip(t, d["roll_rad"], strict=True) if tt >= t[-1] - 30]
    climb = d["depth_m"][0] - d["depth_m"][-1]
    rows += [Row(4, "settled |roll| [deg]", "30 .. 55 (thesis ~43)", 30, 55, sum(late) / len(late)),
             Row(4, "max |roll| [deg]", "<= 55", 0, 55, max(abs(deg(r)) for r in d["roll_rad"])),
             Row(4, "max pitch [deg]", "< 80", -90, 80, max(deg(x) for x in d["pitch_rad"])),
             Row(4, "climb over the run [m] (upward helix)", "> 10", 10, 1e9, climb)]
    return rows


def format_table(rows: list[Row]) -> str:
    lines = [f"{'test':<5}{'quantity':<48}{'target':<28}{'model':>10}  ok",
             "-" * 96]
    for r in rows:
        lines.append(f"{r.test:<5}{r.quantity:<48}{r.target:<28}{r.value:>10.4g}  "
                     f"{'yes' if r.ok else 'NO'}")
    return "\n".join(lines)


def plot(data: dict[int, dict[str, list[float]]], out_dir: Path) -> list[Path]:
    """Six panels per test, like thesis figures 3.2 to 3.5."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = {
        1: [("roll_rad", "roll [rad]"), ("yaw_rad", "yaw [rad]"), ("pitch_rad", "pitch [rad]"),
            ("u_mps", "surge u [m/s]"), ("v_mps", "sway v [m/s]"), ("w_mps", "heave w [m/s]")],
        2: [("r_radps", "yaw rate r [rad/s]"), ("v_mps", "sway v [m/s]"),
            ("u_mps", "surge u [m/s]"),
            ("roll_rad", "roll [rad]"), ("pitch_rad", "pitch [rad]"), ("yaw_rad", "yaw [rad]")],
        3: [("q_radps", "pitch rate q [rad/s]"), ("pitch_rad", "pitch [rad]"),
            ("w_mps", "heave w [m/s]"), ("roll_rad", "roll [rad]"), ("yaw_rad", "yaw [rad]"),
            ("u_mps", "surge u [m/s]")],
        4: [("roll_rad", "roll [rad]"), ("pitch_rad", "pitch [rad]"), ("yaw_rad", "yaw [rad]"),
            ("q_radps", "pitch rate q [rad/s]"), ("r_radps", "yaw rate r [rad/s]"),
            ("depth_m", "depth [m]")],
    }
    files = []
    out_dir.mkdir(parents=True, exist_ok=True)
    for test, d in data.items():
        fig, axes = plt.subplots(3, 2, figsize=(10, 8), sharex=True)
        for ax, (key, label) in zip(axes.flat, panels[test], strict=True):
            ax.plot(d["t_s"], d[key], lw=1.2)
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        for ax in axes[-1]:
            ax.set_xlabel("time [s]")
        if test == 4:
            ax = axes.flat[-1]
            ax.invert_yaxis()
        fig.suptitle(f"HUGIN public stand-in, {TESTS[test][0]} (cf. thesis fig. 3.{test + 1})")
        fig.tight_layout()
        f = out_dir / f"model_test{test}.png"
        fig.savefig(f, dpi=100)
        plt.close(fig)
        files.append(f)
    return files


def run_all(binary: Path, vehicle: Path | None = None, overrides: dict | None = None,
            workdir: Path | None = None) -> dict[int, dict[str, list[float]]]:
    with tempfile.TemporaryDirectory() as tmp:
        wd = workdir or Path(tmp)
        return {t: run_test(binary, t, wd, vehicle, overrides) for t in TESTS}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", type=Path, help="auvsil_plant (default: newest build/*/bin)")
    ap.add_argument("--vehicle", type=Path,
                    help="vehicle file (default config/vehicle/hugin1000.yaml)")
    ap.add_argument("--out", type=Path, default=Path("model_tests"), help="folder for the plots")
    ap.add_argument("--no-plots", action="store_true")
    a = ap.parse_args(argv)
    binary = a.binary or find_binary()
    if binary is None or not binary.exists():
        print("model_tests: auvsil_plant not found; build it or pass --binary", file=sys.stderr)
        return 2
    try:
        data = run_all(binary, a.vehicle)
    except (RuntimeError, OSError) as e:
        print(f"model_tests: {e}", file=sys.stderr)
        return 2
    rows = evaluate(data)
    print(format_table(rows))
    if not a.no_plots:
        for f in plot(data, a.out):
            print(f"plot: {f}")
    return 0 if all(r.ok for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
