"""auvsil.campaign: a real tiny held-out campaign (two cheap families, one run each, the memq
host), one through a Dask LocalCluster, and the table and strict rule on a made-up folder.
The documented campaign itself (every family, evaluation seeds) is docs/campaign.md."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
import yaml
from auvsil import campaign, sweep, terrain

CHEAP = ("ridge_low", "pressure_ridges")  # about 400 s simulated each, one with ice


@pytest.fixture(autouse=True)
def _built(monkeypatch):
    import os

    if "AUVSIL_NO_BOOTSTRAP" not in os.environ:  # tools/test.sh has built everything
        monkeypatch.setenv("AUVSIL_NO_BOOTSTRAP", "1")


def _check_runs(out: Path, family: str, first_seed: int):
    summary = json.loads((out / family / "summary.json").read_text())
    runs = summary["runs"]
    for i, r in enumerate(runs):
        assert r["status"] == "ok", r["reason"]
        assert r["seed"] == first_seed + i  # the seed set's range
        assert r["params"]["terrain.generator.seed"] == r["seed"]
        for k, v in r["params"].items():  # the geometry drawn inside the family's ranges
            if k.startswith("terrain.generator.") and k != "terrain.generator.seed":
                lo, hi = terrain.HELDOUT[family].ranges[k.split(".")[-1]]
                assert lo <= v <= hi
        sc = yaml.safe_load((Path(r["run_dir"]) / "scenario.yaml").read_text())
        assert sc["sensor_profile"] == "realistic"
        assert Path(r["run_dir"]) in Path(sc["terrain"]["bottom"]).parents
        assert not (Path(r["run_dir"]) / "run.lcmlog").exists()  # scored, then deleted
    return summary


def test_tiny_campaign_runs_scores_and_documents(tmp_path):
    out = tmp_path / "c"
    rows, folder = campaign.campaign(CHEAP, runs=1, seeds="tuning", workers=2, out=out)
    assert folder == out
    assert [r["family"] for r in rows] == list(CHEAP)
    for row in rows:
        summary = _check_runs(out, row["family"], 1)
        run = summary["runs"][0]
        m = run["metrics"]
        assert row["runs"] == 1
        assert row["strict_success"] == int(sweep.success(run))  # the one rule
        assert summary["summary"]["success"] == row["strict_success"]
        assert row["contact"] == int(bool(m["collided"]))
        assert row["inside_critical"] == int(m["critical_violation_s"] > 0)
        assert row["least_bottom_m"] == pytest.approx(m["min_clearance_bottom_m"])
        assert row["mean_reflexive"] == m["reflexive_count"]
        assert row["mean_edge_follow"] == m["edge_follow_count"]
        length = campaign.route_length(yaml.safe_load(
            (Path(run["run_dir"]) / "scenario.yaml").read_text()))
        assert length == pytest.approx(750.0)
        assert row["path_over_route"] == pytest.approx(m["path_length_horizontal_m"] / length)
        assert (row["failed_seeds"] == []) == (row["strict_success"] == 1)
        assert sum(row["reasons"].values()) == 1 - row["strict_success"]
    ridge, ridges = rows
    assert ridge["least_ice_m"] is None  # no ice in that family
    assert ridges["least_ice_m"] == pytest.approx(
        json.loads((out / "pressure_ridges" / "summary.json").read_text())
        ["runs"][0]["metrics"]["min_clearance_ice_m"])
    meta = json.loads((out / "campaign.json").read_text())
    assert meta["seeds"] == "tuning" and meta["seed_range"] == [1, 1]
    assert re.fullmatch(r"[0-9a-f]{7,}(\+dirty)?|unknown", meta["commit"])
    page = campaign.document(rows, meta, "docs/x.md")
    assert "--families ridge_low,pressure_ridges --runs 1 --seeds tuning --table docs/x.md" \
        in page
    assert f"`{meta['commit']}`" in page and "seeds 1..1" in page
    for f in CHEAP:
        assert re.search(rf"^\| {f} \| 1 \| [01] \| ", page, re.M)
    # --from rebuilds the same page without running
    again = tmp_path / "again.md"
    rc = campaign.main(["--from", str(out), "--table", str(again)])
    assert rc == (0 if all(r["strict_success"] == 1 for r in rows) else 1)
    assert again.read_text() == campaign.document(rows, meta, str(again))


def test_campaign_on_a_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    out = tmp_path / "dask"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        rc = campaign.main(["--families", "ridge_low", "--runs", "1", "--seeds", "evaluation",
                            "--scheduler", cluster.scheduler_address, "--out", str(out),
                            "--quiet"])
    summary = _check_runs(out, "ridge_low", campaign.SEED_SETS["evaluation"][0])
    assert rc == (0 if summary["summary"]["success"] == 1 else 1)
    meta = json.loads((out / "campaign.json").read_text())
    assert meta["scheduler"] == cluster.scheduler_address and meta["seeds"] == "evaluation"


def test_seed_sets_are_disjoint_and_every_family_has_a_valid_spec():
    (a0, a1), (b0, _) = campaign.SEED_SETS["tuning"], campaign.SEED_SETS["evaluation"]
    assert a1 < b0 and a0 >= 1
    assert set(campaign.families()) == set(terrain.HELDOUT)
    for f in campaign.families():
        doc = campaign.load_campaign(f)
        fam = terrain.HELDOUT[f]
        sc = doc["scenario"]
        assert sc["sensor_profile"] == "realistic" and "current" in sc
        assert [(sc["start"]["north_m"], sc["start"]["east_m"])] + [
            (w["north_m"], w["east_m"]) for w in sc["waypoints"]] == list(fam.route)
        assert sc["start"]["depth_m"] == fam.start_depth_m
        assert all(w["altitude_m"] == terrain.LEG_ALTITUDE_M for w in sc["waypoints"])
        vary = doc["vary"]
        assert vary["seed"] == "run_seed" and vary["terrain.generator.seed"] == "run_seed"
        for k, (lo, hi) in fam.ranges.items():  # the geometry drawn, inside the ranges
            dist = vary[f"terrain.generator.{k}"]
            (lo_v, hi_v), = [v for key, v in dist.items() if key in ("uniform", "randint")]
            assert lo <= lo_v <= hi_v <= hi, (f, k)
        assert "current.east_mps" in vary and "start.heading_deg" in vary
        # the sweep accepts it as a spec
        spec_path = Path(doc["path"])
        assert spec_path.parent == campaign.SPECS
        assert math.isfinite(campaign.route_length(sc))


def _fake_folder(tmp_path):
    def run(seed, completed=True, collided=False, inside=0.0, stop="mission complete",
            status="ok", path=800.0):
        return {"seed": seed, "status": status, "reason": "" if status == "ok" else
                "timeout after 60 s", "run_dir": str(tmp_path / "nowhere"),
                "metrics": None if status != "ok" else {
                    "completed": completed, "collided": collided,
                    "critical_violation_s": inside, "min_clearance_bottom_m": 12.0 - inside,
                    "min_clearance_ice_m": 200.0, "reflexive_count": 2, "edge_follow_count": 1,
                    "path_length_horizontal_m": path, "stop_reason": stop}}
    runs = [run(1), run(2, inside=0.5), run(3, completed=False, stop="max_time_s reached"),
            run(4, collided=True, completed=False, stop="collided with bottom"),
            run(5, status="failed")]
    fam = tmp_path / "ridge_high"
    fam.mkdir()
    (fam / "summary.json").write_text(json.dumps({"runs": runs}))
    (fam / "scenario.yaml").write_text(yaml.safe_dump(
        {"start": {"north_m": 0.0, "east_m": 0.0},
         "waypoints": [{"north_m": 800.0, "east_m": 0.0}]}))
    (tmp_path / "campaign.json").write_text(json.dumps(
        {"commit": "abc1234+dirty", "seeds": "evaluation", "seed_range": [1000000, 1000004],
         "runs": 5, "families": ["ridge_high"], "workers": 2}))
    return tmp_path


def test_strict_rule_and_table_from_a_folder(tmp_path):
    out = _fake_folder(tmp_path)
    (row,) = campaign.rows_from(out, ["ridge_high"])
    assert row["strict_success"] == 1  # only seed 1: seed 2 completed but came too close
    assert row["inside_critical"] == 1 and row["contact"] == 1
    assert row["reasons"] == {"inside critical": 1, "max_time_s reached": 1,
                              "collided with bottom": 1, "did not run: timeout after 60 s": 1}
    assert row["failed_seeds"] == [2, 3, 4, 5]
    assert row["least_bottom_m"] == pytest.approx(11.5) and row["least_ice_m"] is None
    assert row["path_over_route"] == pytest.approx(1.0)
    page_path = tmp_path / "page.md"
    assert campaign.main(["--from", str(out), "--table", str(page_path)]) == 1
    page = page_path.read_text()
    assert "on commit `abc1234+dirty`" in page and "seeds 1,000,000..1,000,004" in page
    assert "| ridge_high | 5 | 1 | 1 | 1 | 11.5 | - | 2.0 | 1.0 | 1.00 |" in page
    assert "1 of 5 runs succeed strictly" in page
    with pytest.raises(SystemExit):
        campaign.main(["--families", "moon", "--runs", "1"])


def test_runs_that_left_the_grid_count_as_one_reason_wherever_they_left():
    def left(n, e):
        return {"status": "ok", "metrics": {"completed": False, "collided": False,
                                            "critical_violation_s": 0.0, "stop_reason":
                                            f"left the terrain grid at north {n} m, east {e} m"}}
    reasons = {campaign.failure_reason(left(364.9, 405.0)),
               campaign.failure_reason(left(-12.0, -405.5))}
    assert reasons == {"left the terrain grid"}
