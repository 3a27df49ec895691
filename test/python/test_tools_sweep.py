"""auvsil.sweep end to end with a fake runner (a script that writes metrics.json)."""

import csv
import json
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import yaml
from auvsil import sweep

FAKE_RUNNER = textwrap.dedent("""
    import json, sys, time
    from pathlib import Path
    import yaml
    scenario, out, index = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3])
    sc = yaml.safe_load(open(scenario))
    print("fake runner", index)
    if index == 1:
        print("the plant fell over", file=sys.stderr)
        sys.exit(3)
    if index == 2:
        sys.exit(0)  # no metrics.json
    if index == 3:
        time.sleep(60)  # killed by the timeout
    if index == 4:
        sys.path.insert(0, sys.argv[4])
        from test_tools_metrics import craft_run
        craft_run(out / "run.lcmlog", images=False, duration_s=4.0)
        sys.exit(0)  # a log but no metrics.json: salvaged
    h = sc["start"]["heading_deg"]
    clearance = 20.0 - abs(h) / 2.0
    m = {"scenario": sc["name"], "completed": sc["current"]["north_mps"] < 0.1,
         "collided": clearance < 12.0, "min_clearance_m": clearance,
         "min_clearance_bottom_m": clearance, "min_clearance_ice_m": clearance + 5.0,
         "critical_violation_s": 0.0,
         "xte_rms_m": abs(sc["current"]["north_mps"]) * 10, "xte_max_m": 5.0,
         "cas_mode_time_s": {"transit": 10.0}, "terrain_bottom": sc["terrain"]["bottom"]}
    if index == 5:  # completed, no contact, but 0.4 s inside the critical distance: a failure
        m.update(completed=True, collided=False, critical_violation_s=0.4, min_clearance_m=9.6,
                 min_clearance_bottom_m=9.6, min_clearance_ice_m=3.5)
    (out / "metrics.json").write_text(json.dumps(m))
""")


@pytest.fixture
def spec_file(tmp_path):
    (tmp_path / "scen").mkdir()
    (tmp_path / "scen" / "flat.asc").write_text(
        "ncols 3\nnrows 3\nxllcorner -15\nyllcorner -15\ncellsize 10\n"
        + "-80 -80 -80\n" * 3)
    base = {"name": "flat", "terrain": {"bottom": "flat.asc"},
            "start": {"north_m": 0, "east_m": 0, "depth_m": 30, "heading_deg": 0},
            "waypoints": [{"north_m": 200, "east_m": 0, "altitude_m": 20}],
            "cas": {"critical_distance_m": 10.0}, "max_time_s": 100}
    (tmp_path / "scen" / "flat.yaml").write_text(yaml.safe_dump(base))
    (tmp_path / "fake_runner.py").write_text(FAKE_RUNNER)
    test_dir = str(__import__("pathlib").Path(__file__).parent)
    spec = {"name": "fake", "scenario": "scen/flat.yaml", "runs": 8, "seed": 11, "workers": 2,
            "timeout_s": 10,  # the python runs finish in ~1 s; 2 s was too short at load 10
            "runner": f"{{python}} {{spec_dir}}/fake_runner.py {{scenario}} {{out}} {{index}} "
                      f"{test_dir}",
            "vary": {"start.heading_deg": {"uniform": [-30, 30]},
                     "current.north_mps": {"choice": [0.0, 0.2]},
                     "waypoints[0].east_m": {"randint": [-5, 5]},
                     "seed": "run_seed"}}
    p = tmp_path / "sweep.yaml"
    p.write_text(yaml.safe_dump(spec))
    return p


def _rows(out):
    with open(out / "summary.csv") as f:
        return list(csv.DictReader(f))


def check_summary(out, n):
    rows = _rows(out)
    assert [int(r["index"]) for r in rows] == list(range(n))
    by = {int(r["index"]): r for r in rows}
    assert by[1]["status"] == "failed" and "exit code 3" in by[1]["reason"]
    assert "the plant fell over" in by[1]["reason"]
    assert by[2]["status"] == "failed" and "no metrics.json" in by[2]["reason"]
    assert by[3]["status"] == "failed" and "timeout after 10 s" in by[3]["reason"]
    assert by[4]["status"] == "failed" and "computed from run.lcmlog" in by[4]["reason"]
    assert float(by[4]["min_clearance_m"]) == pytest.approx(25.0)  # salvaged from the log
    r5 = by[5]  # ran, completed, never touched, but came inside the critical distance
    assert r5["status"] == "ok" and r5["completed"] == "True" and r5["collided"] == "False"
    assert float(r5["critical_violation_s"]) == pytest.approx(0.4)
    assert r5["success"] == "False"
    for i in [0] + list(range(6, n)):
        r = by[i]
        assert r["status"] == "ok", r["reason"]
        h = float(r["param:start.heading_deg"])
        assert -30 <= h <= 30
        assert float(r["min_clearance_m"]) == pytest.approx(20.0 - abs(h) / 2.0)
        assert (r["collided"] == "True") == (20.0 - abs(h) / 2.0 < 12.0)
        cur = float(r["param:current.north_mps"])
        assert (r["completed"] == "True") == (cur < 0.1)
        assert r["success"] == str(cur < 0.1 and not 20.0 - abs(h) / 2.0 < 12.0)
        sc = yaml.safe_load(open(f"{r['run_dir']}/scenario.yaml"))
        assert sc["start"]["heading_deg"] == pytest.approx(h)
        assert sc["seed"] == int(r["seed"])
        assert sc["waypoints"][0]["east_m"] == int(r["param:waypoints[0].east_m"])
        metrics = json.loads(open(f"{r['run_dir']}/metrics.json").read())
        assert metrics["terrain_bottom"].endswith("scen/flat.asc")  # made absolute
    summary = json.loads((out / "summary.json").read_text())["summary"]
    assert summary["runs"] == n and summary["failed"] == 4
    assert summary["success"] == sum(r["success"] == "True" for r in rows)
    assert summary["success"] <= n - 5 and summary["inside_critical"] == 1
    assert summary["success_rate"] == pytest.approx(summary["success"] / n)
    ok = [by[i] for i in [0] + list(range(5, n))]
    assert summary["min_clearance_bottom_m"]["min"] == pytest.approx(
        min(float(r["min_clearance_bottom_m"]) for r in ok))
    # the ice is its own figure: run 5 came to 3.5 m of the ice (others 10 m or more)
    assert summary["min_clearance_ice_m"]["min"] == pytest.approx(3.5)
    assert {f["index"] for f in summary["failures"]} == {1, 2, 3, 4}
    for png in ("success.png", "clearance.png", "xte.png", "params.png"):
        assert (out / png).stat().st_size > 5000


def test_sweep_local_pool_end_to_end(spec_file, tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "auvsil.sweep", str(spec_file), "--out",
                           str(out), "--workers", "4"], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "8/8" in proc.stderr  # progress bar
    assert "run 1: exit code 3" in proc.stdout
    check_summary(out, 8)


def test_sweep_on_dask_local_cluster(spec_file, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    out = tmp_path / "dask"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        agg = sweep.run_sweep(spec_file, out, scheduler=cluster.scheduler_address, n_runs=6,
                              progress=False)
    assert agg["runs"] == 6
    check_summary(out, 6)


def test_seeds_are_reproducible_and_distinct(spec_file, tmp_path):
    spec = sweep.load_spec(spec_file)
    a = sweep.make_tasks(spec, tmp_path / "a")
    b = sweep.make_tasks(spec, tmp_path / "b")
    assert [t["params"] for t in a] == [t["params"] for t in b]
    assert len({t["seed"] for t in a}) == len(a)
    assert len({t["params"]["start.heading_deg"] for t in a}) == len(a)


def test_distributions():
    rng = np.random.default_rng(1)
    xs = [sweep.sample({"uniform": [2, 4]}, rng, 0) for _ in range(2000)]
    assert 2 <= min(xs) and max(xs) <= 4 and abs(np.mean(xs) - 3) < 0.05
    ns = [sweep.sample({"normal": [1, 2], "clip": [-1, 3]}, rng, 0) for _ in range(2000)]
    assert min(ns) == -1 and max(ns) == 3
    ks = {sweep.sample({"randint": [1, 3]}, rng, 0) for _ in range(200)}
    assert ks == {1, 2, 3}
    assert sweep.sample("run_seed", rng, 42) == 42
    lst = sweep.sample({"list": {"count": [2, 2], "item": {"r_m": {"uniform": [1, 2]},
                                                            "kind": "cone"}}}, rng, 0)
    assert len(lst) == 2 and all(1 <= o["r_m"] <= 2 and o["kind"] == "cone" for o in lst)
    lg = [sweep.sample({"loguniform": [1, 100]}, rng, 0) for _ in range(4000)]
    assert abs(np.median(np.log10(lg)) - 1.0) < 0.1
    with pytest.raises(sweep.SpecError):
        sweep.sample({"uniform": [3, 1]}, rng, 0)
    with pytest.raises(sweep.SpecError):
        sweep.sample({"uniform": [1, 2], "normal": [0, 1]}, rng, 0)


def test_set_key():
    doc = {"a": {"b": [{"c": 1}, {"c": 2}]}}
    sweep.set_key(doc, "a.b[1].c", 5)
    sweep.set_key(doc, "x.y", 3)
    assert doc == {"a": {"b": [{"c": 1}, {"c": 5}]}, "x": {"y": 3}}
    with pytest.raises(sweep.SpecError):
        sweep.set_key(doc, "a.b[7].c", 1)


def test_bad_variation_is_a_failed_run_not_an_exception(spec_file, tmp_path):
    spec = sweep.load_spec(spec_file)
    task = sweep.make_tasks(spec, tmp_path / "o", n_runs=1)[0]
    task["params"] = {"start.depth_m": 5000.0}  # out of range
    r = sweep.run_one(task)
    assert r["status"] == "failed" and "depth_m" in r["reason"] and "1000" in r["reason"]
    task["params"] = {}
    task["runner"] = ["/nonexistent/runner", "{scenario}"]
    r = sweep.run_one(task)
    assert r["status"] == "failed" and "cannot start" in r["reason"]


def test_bad_spec_is_reported(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("scenario: nowhere.yaml\nruns: 0\n")
    proc = subprocess.run([sys.executable, "-m", "auvsil.sweep", str(p)], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2 and "runs" in proc.stderr
    p.write_text("scenario: nowhere.yaml\nvary: {start.heading_deg: {gauss: 1}}\n")
    with pytest.raises(sweep.SpecError, match="vary.start.heading_deg"):
        sweep.load_spec(p)
    assert math.isfinite(sweep.run_seed(1, 2))


def test_generated_terrain_with_random_obstacles(spec_file, tmp_path):
    pytest.importorskip("auvsil.terrain")
    from auvsil.grid import read_asc
    from auvsil.scenario import load_scenario

    spec = sweep.load_spec(spec_file)
    spec["vary"] = {
        "terrain.generator": {"value": {"family": "flat", "base_depth_m": 100.0, "cell_m": 10.0,
                                        "extent": [-50, 350, -100, 100]}},
        "terrain.generator.obstacles": {"list": {"count": [2, 3], "item": {
            "north_m": {"uniform": [50, 250]}, "east_m": {"uniform": [-20, 20]},
            "radius_m": {"uniform": [20, 30]}, "height_m": {"uniform": [40, 60]},
            "shape": "cylinder"}}}}
    task = sweep.make_tasks(spec, tmp_path / "gen", n_runs=1)[0]
    path = sweep.prepare_run(task)
    sc = load_scenario(path)
    assert sc.terrain.generator is None
    assert sc.terrain.bottom.parent == tmp_path / "gen" / "runs" / "run_0000" / "terrain"
    g = read_asc(sc.terrain.bottom)
    obstacles = task["params"]["terrain.generator.obstacles"]
    assert 2 <= len(obstacles) <= 3
    for ob in obstacles:  # each cylinder top stands where it was drawn (2 decimals in the file)
        assert g.sample(ob["north_m"], ob["east_m"]) >= -100 + ob["height_m"] - 0.01
    assert np.nanmin(g.z) == pytest.approx(-100.0)


@pytest.mark.parametrize("name", ["rugged_start_current", "obstacles", "ice_draft"])
def test_example_specs_are_valid(name):
    from pathlib import Path

    spec = Path(__file__).resolve().parents[2] / "config" / "sweeps" / f"{name}.yaml"
    s = sweep.load_spec(spec)
    assert s["runs"] >= 10 and s["runner"] == "host"


def test_strict_success_rule():
    def run(status="ok", **m):
        base = {"completed": True, "collided": False, "critical_violation_s": 0.0}
        base.update(m)
        return {"status": status, "metrics": base}

    assert sweep.success(run())
    assert not sweep.success(run(critical_violation_s=0.02))  # completed, but too close
    assert not sweep.success(run(critical_violation_s=None))  # not shown to be never inside
    assert not sweep.success(run(completed=False))
    assert not sweep.success(run(collided=True))
    assert not sweep.success(run(status="failed"))
    assert not sweep.success({"status": "ok", "metrics": None})
    assert sweep.inside_critical(run(critical_violation_s=0.02))
    assert not sweep.inside_critical(run())
    from auvsil import noise_campaign

    assert noise_campaign.strict is sweep.success  # one rule, one home


def test_first_seed_gives_a_seed_range_and_a_stream_per_spec(spec_file, tmp_path):
    spec = sweep.load_spec(spec_file)
    spec["first_seed"] = 1_000_000
    a = sweep.make_tasks(spec, tmp_path / "a", n_runs=4)
    assert [t["seed"] for t in a] == [1_000_000, 1_000_001, 1_000_002, 1_000_003]
    assert [t["params"]["seed"] for t in a] == [t["seed"] for t in a]
    assert [t["params"] for t in sweep.make_tasks(spec, tmp_path / "b", n_runs=4)] == \
        [t["params"] for t in a]
    other = dict(spec, name="another")
    b = sweep.make_tasks(other, tmp_path / "c", n_runs=4)
    assert [t["seed"] for t in b] == [t["seed"] for t in a]
    assert all(x["params"]["start.heading_deg"] != y["params"]["start.heading_deg"]
               for x, y in zip(a, b, strict=True))
    # not the generator's stream: default_rng(seed) of the same seed draws otherwise
    h = a[0]["params"]["start.heading_deg"]
    assert h != pytest.approx(np.random.default_rng(1_000_000).uniform(-30, 30))
    p = tmp_path / "bad.yaml"
    p.write_text(spec_file.read_text() + "first_seed: -1\n")
    with pytest.raises(sweep.SpecError, match="first_seed"):
        sweep.load_spec(p)
