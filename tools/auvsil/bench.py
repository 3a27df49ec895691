"""One benchmark of the whole harness: the parts, whole missions, the log, and how cost grows.

    tools/sil.sh bench [--json] [--quick] [--record] [--out DIR] [--campaign-runs N]
    python -m auvsil.bench --bin BUILD/bin [same options]

Parts (each C++ benchmark measures its figures side by side in one process, least thread
CPU time of several repeats): exact and 0.1 m marching ray casts on the 10 m and 1 m grids,
a full sonar update, one FLS image with its PNG (``bench_sonar``), plant RK4 steps
(``bench_plant``), lockstep ticks per second over udpm and memq beside the Python reference
(``tools/bench_lockstep.py``).

Missions: ``config/scenarios/rugged_terrain.yaml`` run to its end by ``tools/sil.sh run``
as separate processes with FLS images and with ``--no-images``, and in one process
(``--host``) with and without images. ``rt_factor_*`` is simulated over wall time of the
lockstep (tick 0 to the stop, from the clock master's summary). ``cas_same_without_images``
compares the CAS_STATUS, AUTOPILOT_REF and STATE_TRUTH messages of the runs with and
without images byte for byte. ``log_bytes_per_sim_hour`` is the run log of the processes
with images scaled to one simulated hour; ``log_events_per_s`` the events per second
``auvsil.logs`` indexes and decodes from that log.

Scale (skipped by ``--quick``): the one-process mission cut at 1/4, 1/2 and 1 of its
length (CPU seconds per simulated second should not grow), ray casting on 300 x 300 and
3000 x 3000 grids of 10 m cells with the World's heap (from ``bench_sonar``), and campaign
throughput (runs per hour of ``config/sweeps/rugged_start_current.yaml``) with 1 and 2
local workers and on a Dask LocalCluster of 2 workers.

``--record`` appends the figures, with the commit, to ``docs/bench_history.jsonl``.
Exit 0 when every figure was measured, 1 when a benchmark failed, 2 on bad arguments.
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from . import gitinfo

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "config" / "scenarios" / "rugged_terrain.yaml"
SWEEP = ROOT / "config" / "sweeps" / "rugged_start_current.yaml"
HISTORY = ROOT / "docs" / "bench_history.jsonl"
PY = sys.executable
# Channels whose messages must not change when the FLS images are switched off.
SAME_CHANNELS = ("CAS_STATUS", "AUTOPILOT_REF", "STATE_TRUTH")


class BenchError(RuntimeError):
    pass


def children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd: list[str], env: dict | None = None, timeout: float = 3600) -> str:
    p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env,
                       timeout=timeout, check=False)
    if p.returncode != 0:
        tail = "\n".join((p.stderr or p.stdout).strip().splitlines()[-5:])
        raise BenchError(f"{Path(str(cmd[0])).name} exited with {p.returncode}: {tail}")
    return p.stdout


def parts(bin_dir: Path) -> dict:
    out: dict = {}
    sonar = json.loads(run([bin_dir / "bench_sonar", "--json"]).strip().splitlines()[-1])
    out.update(sonar)
    plant = run([bin_dir / "bench_plant"])
    m = re.search(r"rk4_steps_per_s (\d+)", plant)
    if not m:
        raise BenchError("bench_plant: no rk4_steps_per_s line in its output")
    out["plant_steps_per_s"] = float(m.group(1))
    env = dict(os.environ, AUVSIL_BUILD_DIR=str(bin_dir.parent))
    lock = json.loads(run([PY, ROOT / "tools" / "bench_lockstep.py", "--json"],
                          env=env).strip().splitlines()[-1])
    out.update({k: v for k, v in lock.items() if k != "participants"})
    return out


def channel_digest(log: Path, channels=SAME_CHANNELS) -> dict[str, str]:
    import lcm

    h = {c: hashlib.sha256() for c in channels}
    n = dict.fromkeys(channels, 0)
    for e in lcm.EventLog(str(log), "r"):
        if e.channel in h:
            h[e.channel].update(e.data)
            n[e.channel] += 1
    return {c: f"{n[c]}:{h[c].hexdigest()[:16]}" for c in channels}


def mission(bin_dir: Path, out: Path, extra: list[str], scenario: Path = SCENARIO) -> dict:
    """One run of the scenario by tools/sil.sh run; its figures and the CAS's messages."""
    env = dict(os.environ, AUVSIL_BUILD_DIR=str(bin_dir.parent), AUVSIL_NO_BOOTSTRAP="1",
               PYTHONPATH=str(ROOT / "tools"))
    run([ROOT / "tools" / "sil.sh", "run", scenario, "--no-plots", "--out", out, *extra],
        env=env)
    clock = json.loads((out / "clock.json").read_text())
    metrics = json.loads((out / "metrics.json").read_text())
    log = out / "run.lcmlog"
    sim_s, wall_s = float(clock["sim_time_s"]), float(clock["wall_time_s"])
    return {
        "sim_time_s": sim_s,
        "wall_time_s": wall_s,
        "rt_factor": sim_s / wall_s,
        "log_bytes": log.stat().st_size,
        "completed": metrics.get("completed"),
        "collided": metrics.get("collided"),
        "min_clearance_m": metrics.get("min_clearance_m"),
        "digest": channel_digest(log),
    }


def log_read_rate(log: Path) -> tuple[float, int]:
    from auvsil import logs

    best = float("inf")
    n = 0
    for _ in range(2):
        t0 = time.perf_counter()
        lg = logs.read_log(log)
        lg.decode_all()
        best = min(best, time.perf_counter() - t0)
        n = lg.n_events
    return n / best, n


def fls_sizes(log: Path) -> dict:
    """Mean size of the logged FLS_IMAGE payloads, and for pictures (png) of the same echo
    levels kept polar.

    The fan picture is a bilinear remap of n_range_bins x n_beams echo levels; at each
    bin's centre the picture holds that level. Reading those pixels back gives the polar
    levels, deflated here at zlib level 1 with PNG's per-row filter byte: what a png-polar
    message of the same pings weighs, within its PNG chunks.
    """
    import io
    import zlib

    import lcm
    import numpy as np
    from PIL import Image

    from auvsil import logs

    decode = logs.lcm_type("sonar_image_t").decode
    png, polar, sizes, encodings = [], [], [], set()
    index = None
    for e in lcm.EventLog(str(log), "r"):
        if e.channel != "FLS_IMAGE":
            continue
        m = decode(e.data)
        sizes.append(m.n_bytes)
        encodings.add(m.encoding)
        if m.encoding != "png" or m.n_bytes <= 0:
            continue
        pic = np.asarray(Image.open(io.BytesIO(bytes(m.data))))
        if index is None:
            bins = m.min_range_m + (np.arange(m.n_range_bins) + 0.5) * (
                m.max_range_m - m.min_range_m) / m.n_range_bins
            phi = (np.arange(m.n_beams) + 0.5) / m.n_beams * m.fov_rad - 0.5 * m.fov_rad
            r, p = np.meshgrid(bins, phi, indexing="ij")
            x = np.rint(m.apex_x_px + r * np.sin(p) / m.metres_per_px).astype(int)
            y = np.rint(m.apex_y_px - r * np.cos(p) / m.metres_per_px).astype(int)
            index = (np.clip(y, 0, pic.shape[0] - 1), np.clip(x, 0, pic.shape[1] - 1))
        levels = pic[index].astype(np.uint8)
        rows = np.hstack([np.zeros((levels.shape[0], 1), np.uint8), levels])
        png.append(m.n_bytes)
        polar.append(len(zlib.compress(rows.tobytes(), 1)))
    if not sizes:
        return {}
    out = {"fls_message_bytes_mean": float(np.mean(sizes)),
           "fls_encoding": ",".join(sorted(encodings))}
    if png:
        out.update({"fls_png_bytes_mean": float(np.mean(png)),
                    "fls_polar_deflate_bytes_mean": float(np.mean(polar))})
    return out


def missions(bin_dir: Path, work: Path) -> tuple[dict, dict]:
    runs = {
        "multi_images": [],
        "multi_noimages": ["--no-images"],
        "single": ["--host"],
        "single_noimages": ["--host", "--no-images"],
    }
    res = {k: mission(bin_dir, work / k, v) for k, v in runs.items()}
    log = work / "multi_images" / "run.lcmlog"
    rate, n_events = log_read_rate(log)
    mi = res["multi_images"]
    fig = {
        "rt_factor_multi_images": mi["rt_factor"],
        "rt_factor_multi_noimages": res["multi_noimages"]["rt_factor"],
        "rt_factor_single": res["single"]["rt_factor"],
        "rt_factor_single_noimages": res["single_noimages"]["rt_factor"],
        "mission_sim_s": mi["sim_time_s"],
        "log_bytes_per_sim_hour": mi["log_bytes"] / mi["sim_time_s"] * 3600.0,
        "log_bytes_per_sim_hour_noimages":
            res["multi_noimages"]["log_bytes"] / res["multi_noimages"]["sim_time_s"] * 3600.0,
        "log_events_per_s": rate,
        "log_events_per_sim_s": n_events / mi["sim_time_s"],
        "cas_same_without_images": (mi["digest"] == res["multi_noimages"]["digest"]
                                    and res["single"]["digest"]
                                    == res["single_noimages"]["digest"]),
        "cas_same_single_and_multi": mi["digest"] == res["single"]["digest"],
        **fls_sizes(log),
    }
    for k in ("completed", "collided", "min_clearance_m"):
        fig[f"mission_{k}"] = mi[k]
    return fig, res


def host_cpu(bin_dir: Path, max_time_s: float, log: Path) -> dict:
    """The one-process host alone (no scoring), with images: wall and CPU seconds."""
    c0, t0 = children_cpu_s(), time.perf_counter()
    out = run([bin_dir / "auvsil_host", "--scenario", SCENARIO, "--log", log,
               "--max-time-s", f"{max_time_s:g}"])
    wall, cpu = time.perf_counter() - t0, children_cpu_s() - c0
    summary = json.loads(out.strip().splitlines()[-1])
    sim = float(summary["sim_time_s"])
    return {"sim_time_s": sim, "wall_s": wall, "cpu_s": cpu, "cpu_us_per_sim_s": 1e6 * cpu / sim,
            "log_bytes": log.stat().st_size}


def campaign(bin_dir: Path, work: Path, runs: int) -> dict:
    env = dict(os.environ, AUVSIL_BUILD_DIR=str(bin_dir.parent), AUVSIL_NO_BOOTSTRAP="1",
               PYTHONPATH=str(ROOT / "tools"))
    base = [PY, "-m", "auvsil.sweep", SWEEP, "--runs", str(runs), "--quiet"]
    out = {}
    for label, extra in (("local_1", ["--workers", "1"]), ("local_2", ["--workers", "2"])):
        t0 = time.perf_counter()
        run([*base, "--out", work / label, *extra], env=env)
        out[f"campaign_runs_per_hour_{label}"] = runs / (time.perf_counter() - t0) * 3600
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        t0 = time.perf_counter()
        run([*base, "--out", work / "dask_2", "--scheduler", cluster.scheduler_address], env=env)
        out["campaign_runs_per_hour_dask_2"] = runs / (time.perf_counter() - t0) * 3600
    out["campaign_runs"] = runs
    return out


def scale(bin_dir: Path, work: Path, full_s: float, campaign_runs: int, sonar: dict) -> dict:
    lengths = []
    for frac in (0.25, 0.5, 1.0):
        r = host_cpu(bin_dir, full_s * frac, work / f"len_{frac}.lcmlog")
        (work / f"len_{frac}.lcmlog").unlink()
        lengths.append(r)
    base = lengths[0]["cpu_us_per_sim_s"]
    out = {
        "mission_length": [{"factor": f, **r, "cpu_per_sim_s_vs_quarter":
                            r["cpu_us_per_sim_s"] / base}
                           for f, r in zip((1, 2, 4), lengths, strict=True)],
        "grid": sonar.get("grid_scale", []),
        "fls_beams": {"measured": [sonar.get("fls_beams")],
                      "note": "the FLS has a fixed 45 beams (kFlsBeams); 128 and 256 are not "
                              "configurable"},
    }
    if campaign_runs > 0:
        out.update(campaign(bin_dir, work / "campaign", campaign_runs))
    return out


def table(fig: dict) -> str:
    rows = [
        ("rays_per_s_exact_10m", "ray/s", "exact ray casts, 10 m grid", ">= 1e7"),
        ("rays_per_s_march_10m", "ray/s", "0.1 m marching, 10 m grid", ""),
        ("rays_per_s_exact_1m", "ray/s", "exact ray casts, 1 m grid", ""),
        ("rays_per_s_march_1m", "ray/s", "0.1 m marching, 1 m grid", ""),
        ("sonar_update_us", "us", "full sonar update (5 sonars)", "< 20"),
        ("fls_image_ms", "ms", "one FLS image with its PNG", "< 1"),
        ("plant_steps_per_s", "1/s", "plant RK4 steps", ">= 5e5"),
        ("lockstep_ticks_per_s_udpm", "1/s", "lockstep ticks, udpm, 4 processes", ">= 1e4"),
        ("lockstep_ticks_per_s_memq", "1/s", "lockstep ticks, memq, one process", ">= 2e5"),
        ("python_reference_ticks_per_s", "1/s", "lockstep ticks, Python reference", ""),
        ("rt_factor_multi_images", "x", "mission, processes, FLS images", ">= 200"),
        ("rt_factor_multi_noimages", "x", "mission, processes, no images", ">= 500"),
        ("rt_factor_single", "x", "mission, one process, FLS images", ">= 400"),
        ("rt_factor_single_noimages", "x", "mission, one process, no images", ">= 5000"),
        ("cas_same_without_images", "", "CAS messages identical without images", "true"),
        ("log_bytes_per_sim_hour", "B", "run log per simulated hour, images", "<= 2.5e8"),
        ("log_bytes_per_sim_hour_noimages", "B", "run log per simulated hour, no images", ""),
        ("log_events_per_s", "1/s", "log events indexed + decoded", ">= 2e5"),
        ("fls_message_bytes_mean", "B", "one logged FLS_IMAGE payload", ""),
        ("fls_png_bytes_mean", "B", "one logged FLS picture (PNG)", ""),
        ("fls_polar_deflate_bytes_mean", "B", "its echo levels kept polar, deflated", ""),
    ]
    lines = [f"{'figure':<34}{'value':>14}  {'unit':<6}{'goal':<10}what"]
    for key, unit, what, goal in rows:
        if key not in fig:
            continue
        v = fig[key]
        val = str(v).lower() if isinstance(v, bool) else f"{v:.4g}"
        lines.append(f"{key:<34}{val:>14}  {unit:<6}{goal:<10}{what}")
    sc = fig.get("scale")
    if sc:
        lines.append("")
        lines.append("scale: one-process mission (images) cut to 1, 2, 4 quarters of its length")
        for r in sc["mission_length"]:
            lines.append(f"  x{r['factor']}: {r['sim_time_s']:7.0f} sim s  cpu {r['cpu_s']:6.2f} s "
                         f" {r['cpu_us_per_sim_s']:8.0f} us CPU per sim s "
                         f"({r['cpu_per_sim_s_vs_quarter']:.2f} of x1)  "
                         f"log {r['log_bytes'] / 1e6:.0f} MB")
        for g in sc["grid"]:
            lines.append(f"  grid {g['cells']} x {g['cells']} at {g['cell_m']} m: "
                         f"exact {g['rays_per_s_exact']:.3g} ray/s, sonar lines "
                         f"{g['rays_per_s_sonar']:.3g} ray/s, World heap "
                         f"{g['world_bytes'] / 1e6:.1f} MB")
        lines.append(f"  FLS beams: {sc['fls_beams']['note']}")
        for k in ("local_1", "local_2", "dask_2"):
            key = f"campaign_runs_per_hour_{k}"
            if key in sc:
                lines.append(f"  campaign ({sc['campaign_runs']} runs) {k}: {sc[key]:.0f} runs/h")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tools/sil.sh bench", description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True, help="build folder's bin/ (tools/sil.sh passes it)")
    ap.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    ap.add_argument("--quick", action="store_true", help="parts and missions only, no scale")
    ap.add_argument("--campaign-runs", type=int, default=4,
                    help="runs per campaign in the scale section (0: no campaign; default 4)")
    ap.add_argument("--record", action="store_true",
                    help=f"append the figures to {HISTORY.relative_to(ROOT)}")
    ap.add_argument("--out", help="keep the runs here (default: a temporary folder, removed)")
    a = ap.parse_args(argv)
    bin_dir = Path(a.bin).resolve()
    for b in ("bench_sonar", "bench_plant", "bench_lockstep_memq", "auvsil_host"):
        if not (bin_dir / b).is_file():
            print(f"bench: {bin_dir / b} is missing (build it first)", file=sys.stderr)
            return 2
    if a.campaign_runs < 0:
        print("bench: --campaign-runs must be >= 0", file=sys.stderr)
        return 2
    work = Path(a.out) if a.out else Path(tempfile.mkdtemp(prefix="auvsil-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        fig = {"commit": gitinfo.commit(),
               "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
               "cpus": os.cpu_count(), "load_1min": round(os.getloadavg()[0], 2)}
        fig.update(parts(bin_dir))
        mfig, _ = missions(bin_dir, work)
        fig.update(mfig)
        if not a.quick:
            fig["scale"] = scale(bin_dir, work, fig["mission_sim_s"], a.campaign_runs, fig)
        fig["load_1min_end"] = round(os.getloadavg()[0], 2)
    except (BenchError, subprocess.TimeoutExpired, OSError, ValueError, KeyError) as e:
        print(f"bench: {e}", file=sys.stderr)
        return 1
    finally:
        if not a.out:
            shutil.rmtree(work, ignore_errors=True)
    print(json.dumps(fig, indent=1) if a.json else table(fig))
    if a.record:
        with HISTORY.open("a") as f:
            f.write(json.dumps(fig) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
