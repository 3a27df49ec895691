"""Robustness sweeps: N seeded variations of a scenario run as isolated parallel runs.

    python -m auvsil.sweep SPEC.yaml [--out DIR] [--workers N] [--runs N]
                                     [--scheduler ADDRESS] [--runner CMD]

The spec (examples in config/sweeps/):

    name: rugged_obstacles
    scenario: ../scenarios/rugged.yaml   # base scenario, relative to the spec file
    runs: 20                             # number of variations
    seed: 7                              # master seed; run i gets its own seed from (seed, i)
    first_seed: 1000000                  # or: run i's seed is first_seed + i (seed ranges)
    workers: 2                           # parallel runs (local process pool)
    runner: host                         # host | host_metrics | processes | a command
    timeout_s: 900                       # wall-time limit of one run (default 2 max_time_s + 60)
    vary:                                # dotted keys into the scenario -> distribution
      start.heading_deg: {uniform: [-20, 20]}
      current.north_mps: {normal: [0.0, 0.1], clip: [-0.5, 0.5]}
      cas.critical_distance_m: {choice: [8, 10, 12]}
      terrain.generator.seed: run_seed   # the run's seed
      terrain.generator.obstacles:       # a list of 1..4 random obstacles
        list: {count: [1, 4], item: {north_m: {uniform: [100, 400]}, radius_m: {uniform: [10, 40]}}}
      waypoints[1].east_m: {randint: [-50, 50]}

Distributions: ``uniform [lo, hi]``, ``normal [mean, std]`` (optional ``clip``),
``loguniform [lo, hi]``, ``randint [lo, hi]`` (inclusive), ``choice [...]``,
``list {count, item}`` (item: a map of distributions), ``run_seed``, ``value X``
or a plain number/string/list (fixed). Keys that do not exist yet are created,
in the order given, so a fixed ``terrain.generator: {value: {family: flat}}``
followed by ``terrain.generator.obstacles: {list: ...}`` replaces the base
scenario's terrain by generated ones. The run's seed also becomes the scenario's ``seed``
unless ``vary`` sets it.

Seeds: run i's seed is ``run_seed(seed, i)`` and its draws come from
``numpy.random.default_rng(run seed)``. With ``first_seed`` (seed ranges, auvsil.campaign)
run i's seed is ``first_seed + i`` and its draws come from
``numpy.random.default_rng([0, run seed, crc32(name)])``: a stream of its own per spec,
apart from the ``default_rng(run seed)`` of a terrain generator seeded with the run's seed.

Each run gets a folder ``DIR/runs/run_NNNN`` with its ``scenario.yaml`` (terrain
paths absolute; a ``terrain.generator`` block is expanded to .asc files in the
run folder by ``auvsil.terrain``), then one subprocess: the runner. ``host``
is ``tools/sil.sh run {scenario} --out {out} --host`` (the single-process memq
lockstep host), ``host_metrics`` the same with ``--no-plots --no-images`` (metrics only: no
plots, no FLS images, whose absence leaves the CAS's messages byte for byte the same,
auvsil.bench ``cas_same_without_images``; a fifth of the wall time), ``processes`` the same
without ``--host``; any other string or
list is a command with the placeholders {scenario} {out} {seed} {index} {repo}
{python} {spec_dir}. The runner must write ``{out}/metrics.json`` (and usually
``run.lcmlog``); its output goes to ``runner.log``. Runs are isolated by the
runner (each run its own LCM URL).

A run that fails (bad variation, non-zero exit, timeout, missing or invalid
metrics.json, a crashed worker) is kept in the summary with status ``failed``
and its reason; when it left a log, its metrics are computed from the log.

A run **succeeds** (``success(run)``, the one rule of every campaign: auvsil.noise_campaign
and auvsil.campaign import it) only when it ran (status ok), the mission ``completed``, it
did not ``collide`` and it never was inside the critical distance (``critical_violation_s``
== 0); a run that completes but spent any time inside the critical distance fails.

Output in DIR: ``summary.csv`` (one row per run: status, success, reason, sampled
parameters, metrics), ``summary.json`` (aggregates: success count and rate by that rule,
contacts, runs inside the critical distance, the least clearance overall, to the bottom
(``min_clearance_bottom_m``) and to the ice (``min_clearance_ice_m``); and every run),
``success.png`` (outcomes: success, inside critical, incomplete, collided, failed to run),
``clearance.png`` (distribution of the least clearance against
the critical distance), ``xte.png`` (cross-track error RMS and max), ``params.png`` (least clearance
against each numeric varied parameter).
``--scheduler ADDRESS`` runs the same tasks on a Dask distributed cluster
(the run folders must then be on a file system the workers share).
"""

from __future__ import annotations

import argparse
import copy
import csv
import json
import math
import os
import re
import shlex
import signal
import subprocess
import sys
import time
import traceback
import zlib
from pathlib import Path

import numpy as np
import yaml

from .scenario import ScenarioError, expand_generator, load_scenario, parse_scenario

REPO = Path(__file__).resolve().parents[2]
_SIL = REPO / "tools" / "sil.sh"
RUNNERS = {
    "host": [str(_SIL), "run", "{scenario}", "--out", "{out}", "--host"],
    "host_metrics": [str(_SIL), "run", "{scenario}", "--out", "{out}", "--host", "--no-plots",
                     "--no-images"],
    "processes": [str(_SIL), "run", "{scenario}", "--out", "{out}"],
}
METRIC_COLUMNS = ("completed", "collided", "min_clearance_m", "min_clearance_bottom_m",
                  "min_clearance_ice_m", "critical_violation_s", "xte_rms_m", "xte_max_m",
                  "altitude_error_rms_m", "path_length_m", "path_length_horizontal_m",
                  "sim_time_s", "wall_time_s", "rt_factor", "reflexive_count",
                  "edge_follow_count", "stop_reason")
MODES = ("disabled", "transit", "reflexive", "depth_limit", "edge_follow", "safe_hold")


class SpecError(ValueError):
    """The sweep spec is invalid; the message names the file and key."""


# ---------------------------------------------------------------------------
# spec and sampling


def read_spec_map(path: Path, what: str) -> dict:
    """A spec file's YAML map; SpecError naming the file for unreadable, bad YAML or no map."""
    try:
        doc = yaml.safe_load(path.read_text())
    except OSError as e:
        raise SpecError(f"{path}: cannot read: {e.strerror}") from e
    except yaml.YAMLError as e:
        raise SpecError(f"{path}: not valid YAML: {e}") from e
    if not isinstance(doc, dict):
        raise SpecError(f"{path}: a {what} must be a YAML map")
    return doc


def load_spec(path) -> dict:
    path = Path(path).absolute()
    spec = read_spec_map(path, "sweep spec")
    allowed = {"name", "description", "scenario", "runs", "seed", "first_seed", "workers",
               "runner", "timeout_s", "vary"}
    extra = sorted(set(spec) - allowed)
    if extra:
        raise SpecError(f"{path}: {extra[0]}: unknown key (allowed: {', '.join(sorted(allowed))})")
    if "scenario" not in spec:
        raise SpecError(f"{path}: scenario: missing (the base scenario file)")
    base = Path(spec["scenario"])
    if not base.is_absolute():
        base = path.parent / base
    spec["scenario"] = Path(os.path.normpath(base))
    spec["spec_file"] = path
    spec.setdefault("name", path.stem)
    for key, lo, hi, default in (("runs", 1, 100000, 10), ("workers", 1, 1024, 2),
                                 ("seed", 0, 2**63 - 1, 0)):
        v = spec.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise SpecError(f"{path}: {key}: {v!r} is not an integer in [{lo}, {hi}]")
        spec[key] = v
    fs = spec.get("first_seed")
    if fs is not None and (isinstance(fs, bool) or not isinstance(fs, int)
                           or not 0 <= fs <= (1 << 53) - 100000):
        raise SpecError(f"{path}: first_seed: {fs!r} is not an integer in [0, 2^53 - 100000]")
    t = spec.get("timeout_s")
    if t is not None and (isinstance(t, bool) or not isinstance(t, (int, float)) or t <= 0):
        raise SpecError(f"{path}: timeout_s: {t!r} is not a positive number of seconds")
    spec.setdefault("runner", "host")
    r = spec["runner"]
    if not (isinstance(r, str) or (isinstance(r, list) and all(isinstance(x, str) for x in r))):
        raise SpecError(f"{path}: runner: must be host, processes, or a command string or list")
    vary = spec.get("vary") or {}
    if not isinstance(vary, dict):
        raise SpecError(f"{path}: vary: must be a map of scenario key -> distribution")
    spec["vary"] = vary
    rng = np.random.default_rng(0)
    for key, dist in vary.items():  # check every distribution once
        try:
            _parse_key(key)
            sample(dist, rng, 0)
        except (SpecError, ValueError, TypeError) as e:
            raise SpecError(f"{path}: vary.{key}: {e}") from e
    return spec


def run_seed(master: int, index: int) -> int:
    """The seed of run ``index``: independent streams from one master seed."""
    return int(np.random.SeedSequence([master, index]).generate_state(1, np.uint64)[0] >> 11)


def _pair(v, what):
    if not (isinstance(v, (list, tuple)) and len(v) == 2
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        raise SpecError(f"{what} needs [a, b] numbers, got {v!r}")
    return float(v[0]), float(v[1])


_KINDS = {"uniform", "normal", "loguniform", "randint", "choice", "list", "value"}


def sample(dist, rng: np.random.Generator, seed: int):
    """One draw of a distribution spec (see the module docstring)."""
    if dist == "run_seed":
        return int(seed)
    if not isinstance(dist, dict):
        return copy.deepcopy(dist)  # a fixed value
    kinds = set(dist) & _KINDS
    if len(kinds) != 1:
        raise SpecError(f"give exactly one of {', '.join(sorted(_KINDS))} (got {sorted(dist)})")
    kind = kinds.pop()
    v = dist[kind]
    if kind == "value":
        return copy.deepcopy(v)
    if kind == "uniform":
        lo, hi = _pair(v, "uniform")
        if hi < lo:
            raise SpecError(f"uniform [{lo}, {hi}]: upper bound below lower")
        x = float(rng.uniform(lo, hi))
    elif kind == "normal":
        mu, sd = _pair(v, "normal")
        if sd < 0:
            raise SpecError("normal: standard deviation < 0")
        x = float(rng.normal(mu, sd))
    elif kind == "loguniform":
        lo, hi = _pair(v, "loguniform")
        if not 0 < lo <= hi:
            raise SpecError("loguniform needs 0 < lo <= hi")
        x = float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    elif kind == "randint":
        lo, hi = _pair(v, "randint")
        return int(rng.integers(int(lo), int(hi) + 1))
    elif kind == "choice":
        if not isinstance(v, list) or not v:
            raise SpecError("choice needs a non-empty list")
        return copy.deepcopy(v[int(rng.integers(len(v)))])
    else:  # list
        if not isinstance(v, dict) or "item" not in v:
            raise SpecError("list needs {count: [lo, hi] or n, item: {...}}")
        c = v.get("count", 1)
        n = int(rng.integers(int(c[0]), int(c[1]) + 1)) if isinstance(c, list) else int(c)
        item = v["item"]
        if isinstance(item, dict) and not set(item) & _KINDS:
            return [{k: sample(d, rng, seed) for k, d in item.items()} for _ in range(n)]
        return [sample(item, rng, seed) for _ in range(n)]
    if "clip" in dist:
        lo, hi = _pair(dist["clip"], "clip")
        x = min(max(x, lo), hi)
    return x


_KEY = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")


def _parse_key(key: str) -> list:
    parts = []
    for tok in key.split("."):
        m = _KEY.fullmatch(tok)
        if not m:
            raise SpecError(f"bad key {key!r} (use a.b[0].c)")
        parts.append(m.group(1))
        parts.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return parts


def set_key(doc: dict, key: str, value):
    """doc[a][b][0][c] = value for key 'a.b[0].c', creating maps on the way."""
    parts = _parse_key(key)
    cur = doc
    for p, nxt in zip(parts[:-1], parts[1:], strict=True):
        if isinstance(p, int):
            if not isinstance(cur, list) or p >= len(cur):
                raise SpecError(f"{key}: index {p} out of range")
            if cur[p] is None:
                cur[p] = [] if isinstance(nxt, int) else {}
            cur = cur[p]
        else:
            if not isinstance(cur, dict):
                raise SpecError(f"{key}: {p} is not inside a map")
            if cur.get(p) is None:
                cur[p] = [] if isinstance(nxt, int) else {}
            cur = cur[p]
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(cur, list) or last >= len(cur):
            raise SpecError(f"{key}: index {last} out of range")
    elif not isinstance(cur, dict):
        raise SpecError(f"{key}: parent is not a map")
    cur[last] = value


def make_tasks(spec: dict, out: Path, runner=None, n_runs=None) -> list[dict]:
    base = load_scenario(spec["scenario"])  # validates the base once
    n = n_runs or spec["runs"]
    timeout = spec.get("timeout_s") or 2 * base.max_time_s + 60
    tasks = []
    for i in range(n):
        if spec.get("first_seed") is not None:
            seed = spec["first_seed"] + i
            rng = np.random.default_rng([0, seed, zlib.crc32(spec["name"].encode())])
        else:
            seed = run_seed(spec["seed"], i)
            rng = np.random.default_rng(seed)
        params = {k: sample(d, rng, seed) for k, d in spec["vary"].items()}
        tasks.append({
            "index": i, "seed": seed, "params": params,
            "base_file": str(base.file), "base": base.raw,
            "run_dir": str(out / "runs" / f"run_{i:04d}"),
            "runner": runner if runner is not None else spec["runner"],
            "spec_dir": str(spec["spec_file"].parent), "timeout_s": float(timeout),
        })
    return tasks


# ---------------------------------------------------------------------------
# one run (executed in a worker process)


def _absolute_terrain(doc: dict, base_dir: Path):
    t = doc.get("terrain")
    if isinstance(t, dict):
        for k in ("bottom", "ice"):
            if isinstance(t.get(k), str) and not Path(t[k]).is_absolute():
                t[k] = os.path.normpath(str(base_dir / t[k]))


def prepare_run(task: dict) -> Path:
    """Write the run's scenario.yaml (variation applied, terrain expanded); returns its path."""
    run_dir = Path(task["run_dir"])
    run_dir.mkdir(parents=True, exist_ok=True)
    doc = copy.deepcopy(task["base"])
    base_dir = Path(task["base_file"]).parent
    _absolute_terrain(doc, base_dir)
    doc["seed"] = task["seed"]
    for k, v in task["params"].items():
        set_key(doc, k, copy.deepcopy(v))  # keep the recorded params as drawn
    doc["name"] = f"{doc.get('name', 'scenario')}_{task['index']:04d}"
    gen = (doc.get("terrain") or {}).get("generator")
    if gen is not None:
        files = expand_generator(gen, run_dir / "terrain", int(doc["seed"]))
        doc["terrain"] = {k: v for k, v in doc["terrain"].items() if k != "generator"}
        doc["terrain"]["bottom"] = str(files["bottom"])
        if files.get("ice"):
            doc["terrain"]["ice"] = str(files["ice"])
    path = run_dir / "scenario.yaml"
    parse_scenario(doc, path)  # raises ScenarioError on a bad variation
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def runner_command(runner, scenario: Path, task: dict) -> list[str]:
    if isinstance(runner, str) and runner in RUNNERS:
        cmd = list(RUNNERS[runner])
    elif isinstance(runner, str):
        cmd = shlex.split(runner)
    else:
        cmd = list(runner)
    values = {"scenario": str(scenario), "out": task["run_dir"], "seed": str(task["seed"]),
              "index": str(task["index"]), "repo": str(REPO), "python": sys.executable,
              "spec_dir": task["spec_dir"]}
    return [c.format(**values) for c in cmd]


def _tail(path: Path, n=3) -> str:
    try:
        lines = [ln.strip() for ln in path.read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return ""
    return " | ".join(lines[-n:])[-400:]


def _kill_group(proc):
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=5)
            return
        except subprocess.TimeoutExpired:
            continue


def run_one(task: dict) -> dict:
    """Prepare and execute one run; never raises: failures come back with a reason."""
    res = {"index": task["index"], "seed": task["seed"], "params": task["params"],
           "run_dir": task["run_dir"], "status": "failed", "reason": "", "returncode": None,
           "wall_s": 0.0, "metrics": None}
    t0 = time.monotonic()
    run_dir = Path(task["run_dir"])
    try:
        scenario = prepare_run(task)
    except (ScenarioError, ValueError, OSError) as e:
        res["reason"] = f"scenario: {e}"
        return res
    except Exception as e:  # noqa: BLE001 - a generator bug is a failed run, not a lost one
        res["reason"] = f"scenario: {type(e).__name__}: {e}"
        return res
    try:
        cmd = runner_command(task["runner"], scenario, task)
    except (KeyError, IndexError, ValueError) as e:
        res["reason"] = f"runner: bad command template: {e}"
        return res
    log = run_dir / "runner.log"
    env = dict(os.environ, AUVSIL_RUN_INDEX=str(task["index"]), AUVSIL_RUN_SEED=str(task["seed"]),
               **task.get("env", {}))
    try:
        with open(log, "w") as lf:
            proc = subprocess.Popen(cmd, cwd=run_dir, stdout=lf, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, env=env, start_new_session=True)
            try:
                rc = proc.wait(timeout=task["timeout_s"])
            except subprocess.TimeoutExpired:
                _kill_group(proc)
                rc = None
    except OSError as e:
        res["reason"] = f"runner: cannot start {cmd[0]}: {e.strerror}"
        return res
    res["wall_s"] = time.monotonic() - t0
    res["returncode"] = rc
    mpath = run_dir / "metrics.json"
    metrics, mreason = None, ""
    if mpath.exists():
        try:
            metrics = json.loads(mpath.read_text())
            if not isinstance(metrics, dict):
                metrics, mreason = None, "metrics.json is not a JSON object"
        except (OSError, ValueError) as e:
            mreason = f"metrics.json invalid: {e}"
    else:
        mreason = "no metrics.json"
    if metrics is None and (run_dir / "run.lcmlog").exists():
        try:  # salvage what the log holds
            from .metrics import compute_metrics

            metrics = compute_metrics(run_dir / "run.lcmlog", load_scenario(scenario))
            mreason += " (metrics computed from run.lcmlog)"
        except Exception as e:  # noqa: BLE001
            mreason += f"; run.lcmlog unreadable: {e}"
    res["metrics"] = metrics
    if rc is None:
        res["reason"] = f"timeout after {task['timeout_s']:g} s"
    elif rc != 0:
        res["reason"] = f"exit code {rc}: {_tail(log)}".rstrip(": ")
    elif mreason:
        res["reason"] = mreason
    else:
        res["status"] = "ok"
    if mreason and res["status"] == "failed" and mreason not in res["reason"]:
        res["reason"] += f"; {mreason}"
    return res


def _failed(task, reason):
    return {"index": task["index"], "seed": task["seed"], "params": task["params"],
            "run_dir": task["run_dir"], "status": "failed", "reason": reason,
            "returncode": None, "wall_s": 0.0, "metrics": None}


# ---------------------------------------------------------------------------
# execution


class Progress:
    def __init__(self, total, stream=sys.stderr):
        self.total, self.done, self.failed = total, 0, 0
        self.t0 = time.monotonic()
        self.stream = stream
        self.tty = hasattr(stream, "isatty") and stream.isatty()

    def update(self, res):
        self.done += 1
        self.failed += res["status"] != "ok"
        width = 30
        fill = int(width * self.done / max(self.total, 1))
        el = time.monotonic() - self.t0
        eta = el / self.done * (self.total - self.done) if self.done else 0
        line = (f"[{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total} "
                f"ok {self.done - self.failed} failed {self.failed} "
                f"elapsed {el:.0f} s eta {eta:.0f} s")
        if self.tty:
            self.stream.write("\r" + line + ("\n" if self.done == self.total else ""))
        else:
            tag = "" if res["status"] == "ok" else f"  run {res['index']}: {res['reason']}"
            self.stream.write(line + tag + "\n")
        self.stream.flush()


def run_local(tasks, workers, progress=None) -> list[dict]:
    from concurrent.futures import ProcessPoolExecutor, as_completed

    results = {}
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futs = {pool.submit(run_one, t): t for t in tasks}
        for f in as_completed(futs):
            t = futs[f]
            try:
                r = f.result()
            except Exception as e:  # noqa: BLE001 - e.g. a worker killed: keep the run
                r = _failed(t, f"worker error: {type(e).__name__}: {e}")
            results[t["index"]] = r
            if progress:
                progress.update(r)
    return [results[t["index"]] for t in tasks]


def run_dask(tasks, address, progress=None) -> list[dict]:
    try:
        from dask.distributed import Client, as_completed
    except ImportError as e:
        raise SpecError("--scheduler needs dask[distributed] (pip install 'dask[distributed]')"
                        ) from e
    results = {}
    with Client(address, timeout=30) as client:
        futs = client.map(run_one, tasks, pure=False, key=[f"auvsil-run-{t['index']}-"
                                                            f"{t['seed']}" for t in tasks])
        index = {f.key: t for f, t in zip(futs, tasks, strict=True)}
        for f in as_completed(futs):
            t = index[f.key]
            try:
                r = f.result()
            except Exception as e:  # noqa: BLE001
                r = _failed(t, f"worker error: {type(e).__name__}: {e}")
            results[t["index"]] = r
            if progress:
                progress.update(r)
    return [results[t["index"]] for t in tasks]


# ---------------------------------------------------------------------------
# summary


def success(r) -> bool:
    """The strict rule of every sweep and campaign: the run ran (status ok), the mission
    completed, no collision, and no time inside the critical distance (a missing
    critical_violation_s is no proof of that: failure)."""
    m = r.get("metrics") or {}
    inside = m.get("critical_violation_s")
    return (r.get("status") == "ok" and m.get("completed") is True
            and m.get("collided") is False and _num(inside) is not None and inside == 0)


def inside_critical(r) -> bool:
    """The run spent time inside the critical distance."""
    v = _num((r.get("metrics") or {}).get("critical_violation_s"))
    return v is not None and v > 0


def _spread(results, key):
    v = [x for x in (_num((r.get("metrics") or {}).get(key)) for r in results) if x is not None]
    return {"min": min(v), "median": float(np.median(v)), "max": max(v)} if v else None


def _num(v):
    return v if isinstance(v, (int, float)) and not isinstance(v, bool) and v is not None \
        and math.isfinite(v) else None


def _csv_value(v):
    if v is None:
        return ""
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return v


def write_summary(results, out: Path, spec: dict, crit_m: float) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    pkeys = list(spec["vary"])
    cols = (["index", "seed", "status", "success", "reason", "returncode", "wall_s"]
            + [f"param:{k}" for k in pkeys] + list(METRIC_COLUMNS)
            + [f"cas_mode_time_s:{m}" for m in MODES] + ["run_dir"])
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in results:
            m = r.get("metrics") or {}
            modes = m.get("cas_mode_time_s") or {}
            row = ([r["index"], r["seed"], r["status"], success(r), r["reason"], r["returncode"],
                    round(r["wall_s"], 3)]
                   + [r["params"].get(k) for k in pkeys] + [m.get(k) for k in METRIC_COLUMNS]
                   + [modes.get(x) for x in MODES] + [r["run_dir"]])
            w.writerow([_csv_value(v) for v in row])
    n = len(results)
    ok = [r for r in results if r["status"] == "ok"]
    xte = [_num((r["metrics"] or {}).get("xte_rms_m")) for r in ok]
    xte = [x for x in xte if x is not None]
    agg = {
        "name": spec["name"], "scenario": str(spec["scenario"]), "runs": n,
        "ok": len(ok), "failed": n - len(ok),
        "success": sum(success(r) for r in results),
        "success_rate": sum(success(r) for r in results) / n if n else None,
        "collided": sum(bool((r["metrics"] or {}).get("collided")) for r in results),
        "incomplete": sum(r["status"] == "ok" and not (r["metrics"] or {}).get("completed")
                          for r in results),
        "critical_distance_m": crit_m,
        "inside_critical": sum(inside_critical(r) for r in results),
        "min_clearance_m": _spread(results, "min_clearance_m"),
        "min_clearance_bottom_m": _spread(results, "min_clearance_bottom_m"),
        "min_clearance_ice_m": _spread(results, "min_clearance_ice_m"),
        "xte_rms_m": {"median": float(np.median(xte)), "max": max(xte)} if xte else None,
        "failures": [{"index": r["index"], "reason": r["reason"]} for r in results
                     if r["status"] != "ok"],
    }
    (out / "summary.json").write_text(json.dumps({"summary": agg, "runs": results}, indent=2,
                                                 default=str))
    plot_summary(results, out, crit_m, spec["name"])
    return agg


def plot_summary(results, out: Path, crit_m: float, name: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(results)
    cats = {"success": 0, "inside critical": 0, "incomplete": 0, "collided": 0, "failed": 0}
    for r in results:
        m = r.get("metrics") or {}
        if r["status"] != "ok":
            cats["failed"] += 1
        elif m.get("collided"):
            cats["collided"] += 1
        elif not m.get("completed"):
            cats["incomplete"] += 1
        elif success(r):
            cats["success"] += 1
        else:
            cats["inside critical"] += 1
    fig, ax = plt.subplots(figsize=(7, 4))
    colours = ["#2ca02c", "#bcbd22", "#ff7f0e", "#d62728", "#7f7f7f"]
    bars = ax.bar(list(cats), list(cats.values()), color=colours)
    ax.bar_label(bars)
    rate = cats["success"] / n if n else 0.0
    ax.set_ylabel("runs")
    ax.set_title(f"{name}: strict success {100 * rate:.0f} % of {n} runs")
    fig.tight_layout()
    fig.savefig(out / "success.png", dpi=100)
    plt.close(fig)

    clear = np.array([v for v in (_num((r.get("metrics") or {}).get("min_clearance_m"))
                                  for r in results) if v is not None])
    fig, ax = plt.subplots(figsize=(7, 4))
    if len(clear):
        ax.hist(clear, bins=max(5, min(30, len(clear))), color="#1f77b4", edgecolor="k")
    ax.axvline(crit_m, color="r", ls="--", label=f"critical distance {crit_m:g} m")
    ax.set_xlabel("least clearance over the run [m]")
    ax.set_ylabel("runs")
    ax.set_title(f"{name}: least clearance ({len(clear)} runs with metrics)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "clearance.png", dpi=100)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    data, labels = [], []
    for key in ("xte_rms_m", "xte_max_m"):
        v = [x for x in (_num((r.get("metrics") or {}).get(key)) for r in results
                         if r["status"] == "ok") if x is not None]
        if v:
            data.append(v)
            labels.append(key)
    if data:
        ax.boxplot(data, tick_labels=labels)
        for i, v in enumerate(data, start=1):
            jitter = np.random.default_rng(i).uniform(-0.08, 0.08, len(v))
            ax.plot(i + jitter, v, "k.", alpha=0.6)
    ax.set_ylabel("cross-track error [m]")
    ax.set_title(f"{name}: cross-track error on waypoint legs")
    fig.tight_layout()
    fig.savefig(out / "xte.png", dpi=100)
    plt.close(fig)

    # least clearance against each numeric varied parameter
    keys = sorted({k for r in results for k, v in r["params"].items() if _num(v) is not None
                   and k != "seed"})
    if keys and len(clear):
        cols = min(3, len(keys))
        rows = int(math.ceil(len(keys) / cols))
        fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows), squeeze=False)
        for ax in axes.ravel()[len(keys):]:
            ax.axis("off")
        for ax, k in zip(axes.ravel(), keys, strict=False):
            for r in results:
                x = _num(r["params"].get(k))
                y = _num((r.get("metrics") or {}).get("min_clearance_m"))
                if x is None or y is None:
                    continue
                ax.plot(x, y, "o", color="#2ca02c" if success(r) else "#d62728", ms=5)
            ax.axhline(crit_m, color="r", ls="--", lw=1)
            ax.set_xlabel(k, fontsize=8)
            ax.set_ylabel("least clearance [m]", fontsize=8)
        fig.suptitle(f"{name}: least clearance per parameter (green: success)")
        fig.tight_layout()
        fig.savefig(out / "params.png", dpi=90)
        plt.close(fig)


def _builtin(runner) -> bool:
    return isinstance(runner, str) and runner in RUNNERS


def build_once(out: Path) -> dict:
    """sil.sh bootstraps (and builds) before every run; parallel runs must not race on
    that: bootstrap once here and tell the runs to skip it."""
    if os.environ.get("AUVSIL_NO_BOOTSTRAP") == "1":
        return {"AUVSIL_NO_BOOTSTRAP": "1"}
    boot = REPO / "tools" / "bootstrap.sh"
    if not boot.exists():
        return {}
    log = out / "bootstrap.log"
    with open(log, "w") as lf:
        rc = subprocess.call([str(boot), "--preset", os.environ.get("AUVSIL_PRESET", "release")],
                             stdout=lf, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    if rc != 0:
        raise SpecError(f"bootstrap/build failed (exit {rc}), see {log}: {_tail(log)}")
    return {"AUVSIL_NO_BOOTSTRAP": "1"}


def run_sweep(spec_path, out=None, workers=None, scheduler=None, runner=None, n_runs=None,
              progress=True, env=None) -> dict:
    """Runs a sweep; ``env`` adds environment variables to every run (also on Dask
    workers, whose own environment is not the caller's)."""
    spec = load_spec(spec_path)
    if out is None:
        out = REPO / "runs" / "sweeps" / f"{spec['name']}-{time.strftime('%Y%m%d-%H%M%S')}"
    out = Path(out).absolute()
    out.mkdir(parents=True, exist_ok=True)
    try:
        tasks = make_tasks(spec, out, runner, n_runs)
    except ScenarioError as e:
        raise SpecError(f"{spec['spec_file']}: scenario: {e}") from e
    crit = load_scenario(spec["scenario"]).cas.critical_distance_m
    extra = dict(env or {})
    if _builtin(runner if runner is not None else spec["runner"]):
        extra.update(build_once(out))
    for t in tasks:
        t["env"] = extra
    prog = Progress(len(tasks)) if progress else None
    if scheduler:
        results = run_dask(tasks, scheduler, prog)
    else:
        results = run_local(tasks, workers or spec["workers"], prog)
    agg = write_summary(results, out, spec, crit)
    agg["out"] = str(out)
    return agg


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.sweep",
                                 description="Run seeded variations of a scenario in parallel.")
    ap.add_argument("spec", help="sweep spec YAML (see config/sweeps/)")
    ap.add_argument("--out", help="output folder (default runs/sweeps/NAME-TIME)")
    ap.add_argument("--workers", type=int, help="parallel runs (default: the spec's workers)")
    ap.add_argument("--runs", type=int, help="override the spec's number of runs")
    ap.add_argument("--scheduler", help="Dask scheduler address (tcp://host:8786)")
    ap.add_argument("--runner", help="override the spec's runner (host, processes or a command)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    if a.workers is not None and a.workers < 1:
        ap.error("--workers must be >= 1")
    try:
        agg = run_sweep(a.spec, a.out, a.workers, a.scheduler, a.runner, a.runs,
                        progress=not a.quiet)
    except SpecError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    rate = agg["success_rate"]
    print(f"{agg['runs']} runs: {agg['success']} succeeded strictly ({100 * (rate or 0):.0f} %), "
          f"{agg['failed']} failed to run, {agg['collided']} collided, "
          f"{agg['incomplete']} incomplete, {agg['inside_critical']} inside the critical distance")
    for f in agg["failures"]:
        print(f"  run {f['index']}: {f['reason']}")
    print(f"summary: {agg['out']}/summary.csv")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        traceback.print_exc(limit=0)
        sys.exit(130)
