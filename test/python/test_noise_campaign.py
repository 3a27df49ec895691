"""Sonar noise at FLS-class levels on thesis scenarios: a few runs of the documented campaign
here (its run 0 of two scenarios that held in all ten seeds), the whole campaign, seven
scenarios x ten seeds, from `python -m auvsil.noise_campaign` (docs/noise_campaign.md, which
also lists the seeds that do not hold yet)."""

from __future__ import annotations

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
    import json

    summary = json.loads((tmp_path / "varying_ice" / "summary.json").read_text())
    assert summary["runs"][0]["metrics"]["sonar_noise_dropouts"] > 1000
