"""Sonar noise on thesis scenarios: a few runs of the documented campaigns here (run 0 of
scenarios that held in all ten seeds), the whole campaigns, seven scenarios x ten seeds, from
`python -m auvsil.noise_campaign` (docs/noise_campaign.md for the FLS-class stress level,
docs/noise_campaign_realistic.md for the `realistic` profile; both list the seeds that do not
hold yet)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
import yaml
from auvsil import noise_campaign
from conftest import REPO


def test_thesis_scenarios_hold_strictly_under_fls_noise(tmp_path):
    os.environ.setdefault("AUVSIL_NO_BOOTSTRAP", "1")  # tools/test.sh has built everything
    rows = noise_campaign.campaign("fls", seeds=1, first_seed=1,
                                   scenarios=("varying_ice", "vertical_obstacle"), workers=2,
                                   out=tmp_path)
    for r in rows:
        assert r["runs"] == 1
        assert r["strict_success"] == 1, r  # completed, no contact, never inside 10 m
    # The noise was really there: sonar returns were lost to it.
    summary = json.loads((tmp_path / "varying_ice" / "summary.json").read_text())
    assert summary["runs"][0]["metrics"]["sonar_noise_dropouts"] > 1000


def test_realistic_profile_has_ghosts_and_grazing_losses_and_holds(tmp_path):
    os.environ.setdefault("AUVSIL_NO_BOOTSTRAP", "1")
    rows = noise_campaign.campaign("realistic", seeds=1, first_seed=1,
                                   scenarios=("level_ice",), workers=1, out=tmp_path)
    assert rows[0]["strict_success"] == 1, rows
    m = json.loads((tmp_path / "level_ice" / "summary.json").read_text())["runs"][0]["metrics"]
    # 0.2 % ghosts of 49 returns at 10 Hz over ~900 s: about 900; 1 % random dropouts about
    # 4,400, plus every echo met beyond 80 deg incidence.
    assert 500 < m["sonar_spurious_echoes"] < 1500
    assert m["sonar_noise_dropouts"] > 4000


def test_table_and_page_from_a_campaign_folder(tmp_path):
    # Two scenarios' sweep summaries as auvsil.sweep writes them: one run failing strictly.
    def run(seed, completed=True, collided=False, inside=0.0, clearance=12.0):
        return {"seed": seed, "status": "ok",
                "metrics": {"completed": completed, "collided": collided,
                            "critical_violation_s": inside, "min_clearance_m": clearance}}
    for name, runs in {"a": [run(1), run(2, inside=0.4, clearance=9.6)],
                       "b": [run(3), run(4, completed=False)]}.items():
        (tmp_path / name).mkdir()
        (tmp_path / name / "summary.json").write_text(json.dumps({"runs": runs}))
    rows = noise_campaign.rows_from(tmp_path, ("a", "b"))
    assert [r["strict_success"] for r in rows] == [1, 1]
    assert rows[0]["failed_seeds"] == [2] and rows[0]["breach"] == 1
    assert rows[0]["least_clearance_m"] == 9.6
    assert rows[1]["failed_seeds"] == [4] and rows[1]["completed"] == 1
    page = noise_campaign.document(rows, "realistic", 2, "docs/x.md")
    assert "--level realistic --seeds 2 --table docs/x.md" in page
    assert "ghost echoes" in page and "80 deg incidence" in page
    assert "2 of 4 runs succeed strictly" in page
    out = tmp_path / "page.md"
    (tmp_path / "noise_campaign.json").write_text('{"commit": "abc1234"}')  # the runs' commit
    assert noise_campaign.main(["--level", "realistic", "--seeds", "2", "--scenarios", "a,b",
                                "--from", str(tmp_path), "--table", str(out)]) == 1
    assert out.read_text() == noise_campaign.document(rows, "realistic", 2, str(out),
                                                      commit="abc1234")
    assert "on commit `abc1234`" in out.read_text()


def test_heldout_terrain_flies_new_grids_of_the_scenarios_family(tmp_path):
    os.environ.setdefault("AUVSIL_NO_BOOTSTRAP", "1")
    rows = noise_campaign.campaign("realistic", seeds=2, first_seed=7,
                                   scenarios=("rugged_terrain",), workers=2, out=tmp_path,
                                   terrain="heldout")
    assert rows[0]["runs"] == 2 and rows[0]["completed"] == 2, rows
    runs = json.loads((tmp_path / "rugged_terrain" / "summary.json").read_text())["runs"]
    committed = (REPO / "config" / "scenarios" / "terrain" / "rugged_terrain_bottom.asc")
    grids = set()
    for r in runs:
        seed = r["params"]["terrain.generator.seed"]
        lo, hi = noise_campaign.HELDOUT_SEEDS
        assert lo <= seed <= hi  # never a committed grid's seed (those are below 100)
        scenario = yaml.safe_load(open(f"{r['run_dir']}/scenario.yaml"))
        bottom = Path(scenario["terrain"]["bottom"])
        assert Path(r["run_dir"]) in bottom.parents
        assert bottom.read_text() != committed.read_text()
        grids.add(bottom.read_text())
        # Scored, then its log deleted (--keep-logs keeps it).
        assert (Path(r["run_dir"]) / "metrics.json").exists()
        assert not (Path(r["run_dir"]) / "run.lcmlog").exists()
    assert len(grids) == 2  # a new grid per run
    page = noise_campaign.document(rows, "realistic", 2, "docs/h.md", "heldout")
    assert "--terrain heldout" in page and "Terrain held out" in page
    # Only scenarios flying a generated family can be held out.
    with pytest.raises(SystemExit):
        noise_campaign.main(["--terrain", "heldout", "--scenarios", "waypoint_in_obstacle"])
