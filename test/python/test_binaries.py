"""Every process answers --help and --interface, and refuses bad options and bad config."""

from __future__ import annotations

import subprocess

import pytest
from conftest import BIN, REPO

NODES = ["auvsil_plant", "auvsil_sonar", "auvsil_navsensors", "auvsil_gnc", "auvsil_cas",
         "auvsil_testnode"]


def run(*args, timeout=30):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("name", NODES + ["auvsil_clock", "auvsil_host"])
def test_help(name):
    res = run(BIN / name, "--help")
    assert res.returncode == 0, res.stderr
    assert "usage" in res.stdout.lower()


@pytest.mark.parametrize("name", NODES + ["auvsil_clock"])
def test_interface_lists_channels_types_and_units(name):
    res = run(BIN / name, "--interface")
    assert res.returncode == 0, res.stderr
    assert "subscribes" in res.stdout and "publishes" in res.stdout
    assert "SIM_CLOCK" in res.stdout
    assert "[us]" in res.stdout  # field units come along with the types


@pytest.mark.parametrize("name", NODES + ["auvsil_clock", "auvsil_host"])
def test_unknown_option_is_refused(name):
    res = run(BIN / name, "--no-such-option", "1")
    assert res.returncode == 2
    assert "unknown option" in res.stderr


@pytest.mark.parametrize("url", ["udpm://239.255.76.1:7667?ttl=1", "udpm://239.255.76.1:7667",
                                 "tcpq://127.0.0.1:7700"])
def test_bus_with_ttl_or_other_provider_is_refused(url):
    res = run(BIN / "auvsil_clock", "--url", url, "--participants", "a")
    assert res.returncode == 2
    assert "ttl" in res.stderr or "only udpm" in res.stderr


@pytest.mark.parametrize("name", ["auvsil_plant", "auvsil_sonar", "auvsil_navsensors",
                                  "auvsil_gnc", "auvsil_cas"])
def test_bad_scenario_is_refused_with_file_and_key(name, tmp_path):
    bad = tmp_path / "bad.yaml"
    src = (REPO / "config" / "scenarios" / "smoke_flat.yaml").read_text()
    bad.write_text(src.replace("depth_m: 125", "depth_m: -125"))
    (tmp_path / "terrain").symlink_to(REPO / "config" / "scenarios" / "terrain")
    res = run(BIN / name, "--scenario", bad, "--url", "memq://")
    assert res.returncode == 2, res.stderr
    assert "bad.yaml" in res.stderr and "depth_m" in res.stderr


def test_navigation_mode_and_sensor_block_are_checked(tmp_path):
    # gnc refuses an unknown --navigation; navsensors a bad figure of the scenario's
    # nav_sensors block, naming the key (docs/navigation.md).
    scen = REPO / "config" / "scenarios" / "lawnmower_ains.yaml"
    res = run(BIN / "auvsil_gnc", "--scenario", scen, "--navigation", "kalman", "--url", "memq://")
    assert res.returncode == 2 and "--navigation must be ideal or ains" in res.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text(scen.read_text() + "nav_sensors: {dvl: {noise_sigma_mps: -1}}\n")
    (tmp_path / "terrain").symlink_to(REPO / "config" / "scenarios" / "terrain")
    res = run(BIN / "auvsil_navsensors", "--scenario", bad, "--url", "memq://")
    assert res.returncode == 2, res.stderr
    assert "noise_sigma_mps" in res.stderr and "nav_sensors" in res.stderr
