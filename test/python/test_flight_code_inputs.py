"""Flight code (gnc, cas) subscribes nothing a real vehicle could not know: no truth
channel, except STATE_TRUTH for gnc's ideal navigation (the thesis's, 2.3); with the aided
inertial navigation (``navigation: ains``) not even that. Read from every node's
--interface, so a new subscription cannot slip in unseen."""

from __future__ import annotations

import re
import subprocess

import pytest
from conftest import BIN, REPO

# Channels only the harness may read: the simulation's truth, and RUN_INFO (it names the
# truth's terrain and ice grid files).
TRUTH = {"STATE_TRUTH", "SONAR_TRUTH", "CLEARANCE_TRUTH", "RUN_INFO"}
ALLOWED = {"gnc": {"STATE_TRUTH"}, "cas": set()}


def subscriptions(binary: str, *args: str) -> set[str]:
    out = subprocess.run([BIN / binary, "--interface", *args], capture_output=True, text=True,
                         timeout=10, check=True).stdout
    block = out.split("\nsubscribes:\n", 1)[1].split("\npublishes:\n", 1)[0]
    return {m.group(1) for m in re.finditer(r"^\s+([A-Z_]+)\s", block, re.M)}


@pytest.mark.parametrize("node", ["gnc", "cas"])
def test_flight_code_subscribes_no_truth(node):
    subs = subscriptions(f"auvsil_{node}")
    assert subs, "no subscriptions parsed"
    assert subs & TRUTH <= ALLOWED[node], f"{node} subscribes truth: {sorted(subs & TRUTH)}"
    assert "SONAR_RANGES" in subs  # it does read the sonar, only not its truth


NAV_SENSORS = {"IMU", "DVL", "DEPTH", "ATTITUDE"}


def test_gnc_with_aided_inertial_navigation_subscribes_no_truth_at_all():
    subs = subscriptions("auvsil_gnc", "--navigation", "ains")
    assert not subs & TRUTH, f"gnc (ains) subscribes truth: {sorted(subs & TRUTH)}"
    assert NAV_SENSORS <= subs and "SONAR_RANGES" in subs
    # The same with the mode from a scenario, and with --no-cas.
    scen = REPO / "config" / "scenarios" / "lawnmower_ains.yaml"
    assert not subscriptions("auvsil_gnc", "--scenario", str(scen)) & TRUTH
    assert not subscriptions("auvsil_gnc", "--scenario", str(scen), "--no-cas") & TRUTH
    # The ideal navigation keeps its STATE_TRUTH and reads no navigation sensor.
    ideal = subscriptions("auvsil_gnc", "--navigation", "ideal")
    assert "STATE_TRUTH" in ideal and not ideal & NAV_SENSORS


def test_cas_reads_the_estimate_whatever_the_navigation():
    subs = subscriptions("auvsil_cas")
    assert "STATE_EST" in subs and not subs & TRUTH


def test_navigation_sensors_publish_only_measurements():
    out = subprocess.run([BIN / "auvsil_navsensors", "--interface"], capture_output=True,
                         text=True, timeout=10, check=True).stdout
    pubs = out.split("\npublishes:\n", 1)[1]
    for ch in NAV_SENSORS:
        assert re.search(rf"^\s+{ch}\s", pubs, re.M), ch
    assert not any(re.search(rf"^\s+{ch}\s", pubs, re.M) for ch in TRUTH)
    assert "STATE_TRUTH" in out.split("\npublishes:\n", 1)[0]  # what it measures from


def test_sonar_publishes_truth_apart_from_what_it_measures():
    out = subprocess.run([BIN / "auvsil_sonar", "--interface"], capture_output=True, text=True,
                         timeout=10, check=True).stdout
    pubs = out.split("\npublishes:\n", 1)[1]
    assert "SONAR_TRUTH" in pubs and "SONAR_RANGES" in pubs
    # The measured message's type carries no label of what was hit.
    ranges_t = out.split("struct sonar_ranges_t", 1)[1].split("}", 1)[0]
    assert "_hit" not in ranges_t and "HIT_" not in ranges_t and "status" in ranges_t


def test_the_plant_publishes_run_info_for_the_harness():
    out = subprocess.run([BIN / "auvsil_plant", "--interface"], capture_output=True, text=True,
                         timeout=10, check=True).stdout
    pubs = out.split("\npublishes:\n", 1)[1].split("\ntypes", 1)[0]
    assert re.search(r"^\s+RUN_INFO\s+run_info_t\s+0\.1 Hz\s", pubs, re.M), pubs
    assert "struct run_info_t" in out and "origin_lat_deg" in out  # its fields' units
