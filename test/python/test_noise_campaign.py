"""Sonar noise on thesis scenarios: a few runs of the documented campaigns here (run 0 of
scenarios that held in all ten seeds), the whole campaigns, seven scenarios x ten seeds, from
`python -m auvsil.noise_campaign` (docs/noise_campaign.md for the FLS-class stress level,
docs/noise_campaign_realistic.md for the `realistic` profile; both list the seeds that do not
hold yet)."""

from __future__ import annotations

import json
import os

from auvsil import noise_campaign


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
    assert noise_campaign.main(["--level", "realistic", "--seeds", "2", "--scenarios", "a,b",
                                "--from", str(tmp_path), "--table", str(out)]) == 1
    assert out.read_text() == noise_campaign.document(rows, "realistic", 2, str(out))
