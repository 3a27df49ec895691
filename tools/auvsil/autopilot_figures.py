"""The thesis's autopilot test (chapter 5) as a table and figures like 5.1 to 5.4.

``python -m auvsil.autopilot_figures [--csv-dir DIR | --log LOG ...] [--out DIR]``

Without ``--csv-dir`` or ``--log`` it runs ``config/scenarios/autopilot_step.yaml`` once per
autopilot and priority through the in-process host (``tools/sil.sh run --host --no-cas``: the
real plant, sonar and gnc nodes in lockstep) and reads the logs. ``--log`` takes LCM logs of
such runs (STATE_EST and GUIDANCE; the references come from GUIDANCE, which carries the
reference steps); ``--csv-dir`` CSV files of the same columns from elsewhere.

Writes ``DIR/autopilot_table.md`` and ``.json`` (peak roll, steady roll, steady
pitch and yaw errors, 90 % rise and 5 % settling times of pitch and yaw) and
``DIR/autopilot_<name>.png`` (roll, pitch, yaw with references in red and
measurements in blue, and the four fins), and prints the table.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import REPO_ROOT  # noqa: E402

STEADY_WINDOW_S = 10.0  # the last 10 s of a run count as steady state
SETTLE_BAND = 0.05  # settling: stays within 5 % of the step
RISE_FRACTION = 0.9

CASE_TITLES = {
    "lq_rudder": "LQ rudder control (5.2, cf. fig. 5.1)",
    "lq_torque_alloc_roll": "LQ torque + allocation, roll priority (5.3, cf. fig. 5.2)",
    "lq_torque_alloc_pitch_yaw": "LQ torque + allocation, pitch/yaw priority (5.3)",
    "lq_integral_roll": "LQ with integrated roll (5.4, cf. fig. 5.3)",
    "feedback_linearization": "Feedback-linearising roll control (5.5, cf. fig. 5.4)",
}


class FigureError(RuntimeError):
    """Missing input or a run that cannot be evaluated."""


@dataclass
class Run:
    name: str
    t_s: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    yaw: np.ndarray
    roll_ref: np.ndarray
    pitch_ref: np.ndarray
    yaw_ref: np.ndarray
    fins: np.ndarray | None = None  # (n, 4) actual fins [rad], top bottom port starboard


@dataclass
class Metrics:
    name: str
    peak_roll_rad: float
    steady_roll_rad: float
    steady_pitch_error_rad: float
    steady_yaw_error_rad: float
    pitch_rise_s: float | None
    yaw_rise_s: float | None
    pitch_settling_s: float | None
    yaw_settling_s: float | None


def wrap_pi(a):
    return (np.asarray(a) + math.pi) % (2.0 * math.pi) - math.pi


def step_time(run: Run) -> float:
    """First time a pitch or yaw reference differs from its initial value."""
    moved = (np.abs(run.pitch_ref - run.pitch_ref[0]) > 1e-9) | (
        np.abs(wrap_pi(run.yaw_ref - run.yaw_ref[0])) > 1e-9
    )
    if not moved.any():
        raise FigureError(f"{run.name}: the references never step")
    return float(run.t_s[np.argmax(moved)])


def _rise(t, x, x0, target, t0):
    """Time after t0 to first reach RISE_FRACTION of the step x0 -> target."""
    span = target - x0
    if abs(span) < 1e-12:
        return None
    done = (t >= t0) & ((x - (x0 + RISE_FRACTION * span)) * np.sign(span) >= 0)
    return float(t[np.argmax(done)] - t0) if done.any() else None


def _settle(t, err, band, t0):
    """Time after t0 of the last sample outside the band (None: never settles in the run)."""
    after = t >= t0
    outside = after & (np.abs(err) > band)
    if not outside.any():
        return 0.0
    last = t[outside][-1]
    return None if last >= t[-1] - 1e-9 else float(last - t0)


def metrics(run: Run) -> Metrics:
    if len(run.t_s) < 10:
        raise FigureError(f"{run.name}: too few samples")
    t0 = step_time(run)
    t = run.t_s
    after = t >= t0
    steady = t >= t[-1] - STEADY_WINDOW_S
    pitch_err = run.pitch - run.pitch_ref
    yaw_err = wrap_pi(run.yaw - run.yaw_ref)
    i0 = max(int(np.argmax(after)) - 1, 0)
    pitch_step = float(run.pitch_ref[-1] - run.pitch[i0])
    yaw_step = float(wrap_pi(run.yaw_ref[-1] - run.yaw[i0]))
    return Metrics(
        name=run.name,
        peak_roll_rad=float(np.max(np.abs(run.roll[after]))),
        steady_roll_rad=float(np.mean(np.abs(run.roll[steady] - run.roll_ref[steady]))),
        steady_pitch_error_rad=float(np.mean(np.abs(pitch_err[steady]))),
        steady_yaw_error_rad=float(np.mean(np.abs(yaw_err[steady]))),
        pitch_rise_s=_rise(t, run.pitch, float(run.pitch[i0]), float(run.pitch_ref[-1]), t0),
        yaw_rise_s=_rise(t, np.unwrap(run.yaw), float(run.yaw[i0]), float(run.yaw[i0]) + yaw_step,
                         t0),
        pitch_settling_s=_settle(t, pitch_err, SETTLE_BAND * abs(pitch_step), t0),
        yaw_settling_s=_settle(t, yaw_err, SETTLE_BAND * abs(yaw_step), t0),
    )


def read_csv_run(path: Path) -> Run:
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise FigureError(f"{path}: cannot read: {e.strerror}") from e
    if not rows:
        raise FigureError(f"{path}: no samples")

    def col(name):
        try:
            return np.array([float(r[name]) for r in rows])
        except (KeyError, ValueError) as e:
            raise FigureError(f"{path}: bad or missing column {name!r}") from e

    name = path.stem.removeprefix("autopilot_")
    fins = np.column_stack([col(f"fin_{k}_rad") for k in ("top", "bottom", "port", "starboard")])
    return Run(name, col("t_s"), col("roll_rad"), col("pitch_rad"), col("yaw_rad"),
               col("roll_ref_rad"), col("pitch_ref_rad"), col("yaw_ref_rad"), fins)


def read_log_run(path: Path) -> Run:
    from .logs import LogError, read_log

    try:
        log = read_log(path, channels=["STATE_EST", "GUIDANCE"])
    except LogError as e:
        raise FigureError(str(e)) from e
    if "STATE_EST" not in log or "GUIDANCE" not in log:
        raise FigureError(f"{path}: needs STATE_EST and GUIDANCE")
    est, gd = log["STATE_EST"], log["GUIDANCE"]
    t = np.asarray(est["utime"], dtype=float) * 1e-6
    tg = np.asarray(gd["utime"], dtype=float) * 1e-6
    # Hold each GUIDANCE reference until the next one (zero-order hold).
    idx = np.clip(np.searchsorted(tg, t, side="right") - 1, 0, len(tg) - 1)
    yaw_ref = np.asarray(gd["yaw_ref_rad"])[idx]
    pitch_ref = np.asarray(gd["pitch_ref_rad"])[idx]
    fins = np.asarray(est["fin_rad"]) if "fin_rad" in est else None
    return Run(path.parent.name or path.stem, t, np.asarray(est["roll_rad"]),
               np.asarray(est["pitch_rad"]), np.asarray(est["yaw_rad"]), np.zeros_like(t),
               pitch_ref, yaw_ref, fins)


# Autopilot and priority of each case (the scenario's `autopilot` and `autopilot_priority`).
CASES = {
    "lq_rudder": ("lq_rudder", "roll"),
    "lq_torque_alloc_roll": ("lq_torque_alloc", "roll"),
    "lq_torque_alloc_pitch_yaw": ("lq_torque_alloc", "pitch_yaw"),
    "lq_integral_roll": ("lq_integral_roll", "roll"),
    "feedback_linearization": ("feedback_linearization", "roll"),
}


def run_cases(out: Path, config_dir: Path | None, keys: dict | None = None) -> list[Run]:
    """Each case of CASES through the host (with scenario `keys` added, e.g. a model_error);
    returns the runs, named by case."""
    import yaml

    src = REPO_ROOT / "config" / "scenarios" / "autopilot_step.yaml"
    doc = yaml.safe_load(src.read_text())
    doc["terrain"] = {k: str((src.parent / v).resolve()) for k, v in doc["terrain"].items()}
    env = {**os.environ, **({"AUVSIL_CONFIG_DIR": str(config_dir)} if config_dir else {})}
    out.mkdir(parents=True, exist_ok=True)
    runs = []
    for name, (kind, priority) in CASES.items():
        scenario = out / f"autopilot_step_{name}.yaml"
        scenario.write_text(yaml.safe_dump({**doc, **(keys or {}), "autopilot": kind,
                                            "autopilot_priority": priority}, sort_keys=False))
        folder = out / f"run_{name}"
        cmd = [str(REPO_ROOT / "tools" / "sil.sh"), "run", str(scenario), "--host", "--no-cas",
               "--no-plots", "--out", str(folder)]
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
        if res.returncode != 0:
            raise FigureError(f"{name}: {' '.join(cmd)} failed: {res.stderr.strip()}")
        run = read_log_run(folder / "run.lcmlog")
        run.name = name
        runs.append(run)
    return runs


def table_markdown(ms: list[Metrics]) -> str:
    def f(v, d=2):
        return "n/a" if v is None else f"{v:.{d}f}"

    lines = [
        "| autopilot | peak roll [rad] | steady roll [rad] | steady pitch error [rad] | "
        "steady yaw error [rad] | pitch rise 90 % [s] | yaw rise 90 % [s] | "
        "pitch settling 5 % [s] | yaw settling 5 % [s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for m in ms:
        lines.append(
            f"| {m.name} | {m.peak_roll_rad:.5f} | {m.steady_roll_rad:.6f} | "
            f"{m.steady_pitch_error_rad:.4f} | {m.steady_yaw_error_rad:.4f} | "
            f"{f(m.pitch_rise_s)} | {f(m.yaw_rise_s)} | {f(m.pitch_settling_s)} | "
            f"{f(m.yaw_settling_s)} |"
        )
    return "\n".join(lines) + "\n"


def model_error_markdown(nominal: list[Metrics], perturbed: dict[int, list[Metrics]],
                         fraction: float) -> str:
    """Thesis 5.5.1's comparison: steady roll of each autopilot on the nominal plant and on
    plants off the design model (each seed one plant)."""
    seeds = sorted(perturbed)
    lines = [f"| autopilot | steady roll, nominal [rad] | steady roll, plant +-{fraction:.0%} "
             f"off (mean over {len(seeds)} seeds) [rad] | worst seed [rad] | worst steady "
             "pitch error [rad] |", "|---|---|---|---|---|"]
    for i, m in enumerate(nominal):
        rolls = [perturbed[s][i].steady_roll_rad for s in seeds]
        pitch = max(perturbed[s][i].steady_pitch_error_rad for s in seeds)
        lines.append(f"| {m.name} | {m.steady_roll_rad:.6f} | {np.mean(rolls):.6f} | "
                     f"{max(rolls):.6f} | {pitch:.4f} |")
    return "\n".join(lines) + "\n"


def plot_run(run: Run, path: Path) -> None:
    n = 4 if run.fins is not None else 3
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.2 * n), sharex=True)
    for ax, x, r, label in (
        (axes[0], run.roll, run.roll_ref, "roll [rad]"),
        (axes[1], run.pitch, run.pitch_ref, "pitch [rad]"),
        (axes[2], np.unwrap(run.yaw), run.yaw_ref, "yaw [rad]"),
    ):
        ax.plot(run.t_s, r, "r-", lw=1.0, label="reference")
        ax.plot(run.t_s, x, "b-", lw=1.2, label="measured")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    if run.fins is not None:
        for k, lab in enumerate(("top", "bottom", "port", "starboard")):
            axes[3].plot(run.t_s, np.degrees(run.fins[:, k]), lw=1.0, label=lab)
        axes[3].set_ylabel("fins [deg]")
        axes[3].legend(loc="upper right", fontsize=7, ncol=4)
        axes[3].grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(CASE_TITLES.get(run.name, run.name), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.autopilot_figures", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--csv-dir", type=Path, help="folder of autopilot_*.csv to read instead")
    ap.add_argument("--log", type=Path, nargs="+", help="LCM logs of autopilot_step runs")
    ap.add_argument("--config-dir", type=Path, help="config folder for the runs (default: the "
                    "repo's config; sets AUVSIL_CONFIG_DIR)")
    ap.add_argument("--out", type=Path, default=Path("autopilot_figures"))
    ap.add_argument("--model-error", type=float, metavar="F",
                    help="also run every case on plants off the design model by up to F (e.g. "
                    "0.2), one per seed, and write autopilot_model_error.md (thesis 5.5.1)")
    ap.add_argument("--error-seeds", type=int, default=5, metavar="N",
                    help="plants (seeds 1..N) for --model-error (default 5)")
    a = ap.parse_args(argv)
    try:
        a.out.mkdir(parents=True, exist_ok=True)
        if a.log:
            runs = [read_log_run(p) for p in a.log]
        elif a.csv_dir:
            files = sorted(a.csv_dir.glob("autopilot_*.csv"))
            if not files:
                raise FigureError(f"{a.csv_dir}: no autopilot_*.csv")
            runs = [read_csv_run(p) for p in files]
        else:
            runs = run_cases(a.out, a.config_dir)
        order = list(CASE_TITLES)
        runs.sort(key=lambda r: order.index(r.name) if r.name in order else len(order))
        ms = [metrics(r) for r in runs]
        for r in runs:
            plot_run(r, a.out / f"autopilot_{r.name}.png")
    except FigureError as e:
        print(f"autopilot_figures: {e}", file=sys.stderr)
        return 1
    md = table_markdown(ms)
    if a.model_error:
        if a.log or a.csv_dir:
            print("autopilot_figures: --model-error runs the cases itself (no --log/--csv-dir)",
                  file=sys.stderr)
            return 2
        try:
            perturbed = {}
            for seed in range(1, a.error_seeds + 1):
                keys = {"model_error": {"fraction": a.model_error, "seed": seed}}
                runs_s = run_cases(a.out / f"model_error_{seed}", a.config_dir, keys)
                perturbed[seed] = [metrics(r) for r in runs_s]
        except FigureError as e:
            print(f"autopilot_figures: {e}", file=sys.stderr)
            return 1
        me = model_error_markdown(ms, perturbed, a.model_error)
        (a.out / "autopilot_model_error.md").write_text(me)
        md += "\n" + me
    (a.out / "autopilot_table.md").write_text(md)
    (a.out / "autopilot_table.json").write_text(json.dumps([asdict(m) for m in ms], indent=2))
    print(md, end="")
    print(f"figures and table in {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
