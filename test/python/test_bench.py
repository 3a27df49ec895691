"""Performance tooling: the FLS images switch (the CAS's messages do not change without
images, in one process and as processes), the FLS payload sizes and the polar estimate,
bench_sonar's JSON with the grid-size scale, and the argument checks and table of
tools/sil.sh bench."""

from __future__ import annotations

import json
import os
import subprocess

import lcm
import pytest
from auvsil import bench
from conftest import BUILD, REPO

SIL = REPO / "tools" / "sil.sh"
RUGGED = REPO / "config" / "scenarios" / "rugged_terrain.yaml"
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1", "PYTHONPATH": str(REPO / "tools")}


def sil(*args, timeout=600):
    return subprocess.run([str(SIL), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=ENV)


def channel_counts(log) -> dict[str, int]:
    n: dict[str, int] = {}
    for e in lcm.EventLog(str(log), "r"):
        n[e.channel] = n.get(e.channel, 0) + 1
    return n


@pytest.mark.parametrize("mode", [["--host"], []], ids=["host", "processes"])
def test_no_images_leaves_the_cas_unchanged(tmp_path, mode):
    # 150 s of the rugged mission: the ridge at 200 m north is met by then (reflexive climb).
    logs = {}
    for label, extra in (("images", []), ("noimages", ["--no-images"])):
        out = tmp_path / label
        res = sil("run", RUGGED, "--no-plots", "--max-time-s", 150, "--out", out, *mode, *extra)
        assert res.returncode == 0, res.stderr
        logs[label] = out / "run.lcmlog"
    with_img, without = channel_counts(logs["images"]), channel_counts(logs["noimages"])
    # 5 Hz over 150 s (ticks 0..7500: the first and the last ping both land)
    assert 740 <= with_img.get("FLS_IMAGE", 0) <= 752
    assert "FLS_IMAGE" not in without
    assert without["CAS_STATUS"] == with_img["CAS_STATUS"] >= 1400
    assert bench.channel_digest(logs["images"]) == bench.channel_digest(logs["noimages"])
    # the echo levels at 5 Hz are about half of the log
    assert logs["noimages"].stat().st_size < 0.75 * logs["images"].stat().st_size
    est = bench.fls_sizes(logs["images"])
    assert est["fls_encoding"] == "png-polar"  # the repo's default: the echo levels
    assert 2_000 < est["fls_message_bytes_mean"] < 20_000
    assert bench.fls_sizes(logs["noimages"]) == {}


def test_polar_estimate_of_pictures_is_the_polar_message_size(tmp_path):
    # The same pings as pictures (png) and as echo levels (png-polar): the estimate read back
    # from the pictures is the polar messages' size within a few per cent (PNG chunks, the
    # fixed-point remap's rounding).
    scen = tmp_path / "pictures.yaml"
    doc = (RUGGED.read_text().replace("terrain/rugged_terrain_bottom.asc",
                                      str(RUGGED.parent / "terrain/rugged_terrain_bottom.asc"))
           + "sonar:\n  image: {message: picture}\n")
    scen.write_text(doc)
    sizes = {}
    for label, s in (("picture", scen), ("polar", RUGGED)):
        out = tmp_path / label
        res = sil("run", s, "--no-plots", "--max-time-s", 60, "--out", out, "--host")
        assert res.returncode == 0, res.stderr
        sizes[label] = bench.fls_sizes(out / "run.lcmlog")
    pic, pol = sizes["picture"], sizes["polar"]
    assert pic["fls_encoding"] == "png" and pol["fls_encoding"] == "png-polar"
    assert pic["fls_png_bytes_mean"] > 4 * pol["fls_message_bytes_mean"]
    assert pic["fls_polar_deflate_bytes_mean"] == pytest.approx(pol["fls_message_bytes_mean"],
                                                                rel=0.1)


def test_host_help_names_the_switch():
    res = subprocess.run([str(BUILD / "bin" / "auvsil_host"), "--help"], capture_output=True,
                         text=True, timeout=30)
    assert res.returncode == 0
    assert "--no-image" in res.stdout


def test_bench_sonar_json_and_grid_scale():
    res = subprocess.run([str(BUILD / "bin" / "bench_sonar"), "--json"], capture_output=True,
                         text=True, timeout=900)
    assert res.returncode == 0, res.stderr
    fig = json.loads(res.stdout.strip().splitlines()[-1])
    for k in ("rays_per_s_exact_10m", "rays_per_s_march_10m", "rays_per_s_exact_1m",
              "rays_per_s_march_1m", "sonar_update_us", "fls_image_ms"):
        assert fig[k] > 0, k
    # the exact caster beats the 0.1 m marcher by far on the 10 m grid
    assert fig["rays_per_s_exact_10m"] > 5 * fig["rays_per_s_march_10m"]
    assert fig["fls_image_ms"] > fig["fls_image_render_ms"] > fig["fls_echo_ms"] > 0
    small, big = fig["grid_scale"]
    assert (small["cells"], big["cells"]) == (300, 3000)
    # the World holds at least a float per cell, and 100 times the cells cost 50-200 times
    # the memory
    assert big["world_bytes"] >= 4 * 3000 * 3000
    assert 50 <= big["world_bytes"] / small["world_bytes"] <= 200
    # the table went to stderr, stdout is only the JSON
    assert "ray casting" in res.stderr and len(res.stdout.strip().splitlines()) == 1


def test_bench_sonar_refuses_unknown_options():
    res = subprocess.run([str(BUILD / "bin" / "bench_sonar"), "--frobnicate"],
                         capture_output=True, text=True, timeout=30)
    assert res.returncode == 2
    assert "usage: bench_sonar" in res.stderr


@pytest.mark.parametrize("args,needle", [
    (["--campaign-runs", "-1"], "--campaign-runs must be >= 0"),
    (["--frobnicate"], "unrecognized arguments"),
])
def test_bench_refuses_bad_arguments(args, needle):
    res = sil("bench", *args, timeout=60)
    assert res.returncode == 2
    assert needle in res.stderr


def test_bench_missing_binaries_is_a_clear_error(tmp_path):
    assert bench.main(["--bin", str(tmp_path)]) == 2


def test_table_lists_the_figures_with_their_goals():
    fig = {"rays_per_s_exact_10m": 1.5e7, "rt_factor_multi_images": 44.0,
           "cas_same_without_images": True, "log_bytes_per_sim_hour": 1.0e9,
           "scale": {"mission_length": [
               {"factor": f, "sim_time_s": 250.0 * f, "cpu_s": 1.0 * f,
                "cpu_us_per_sim_s": 4000.0, "cpu_per_sim_s_vs_quarter": 1.0,
                "log_bytes": 7e7 * f} for f in (1, 2, 4)],
               "grid": [{"cells": 300, "cell_m": 10, "rays_per_s_exact": 1e7,
                         "rays_per_s_sonar": 2e7, "world_bytes": 1.2e6}],
               "fls_beams": {"note": "fixed 45"}, "campaign_runs": 4,
               "campaign_runs_per_hour_local_1": 300.0}}
    text = bench.table(fig)
    lines = {ln.split()[0]: ln for ln in text.splitlines() if ln and not ln.startswith(" ")}
    assert "1.5e+07" in lines["rays_per_s_exact_10m"] and ">= 1e7" in lines["rays_per_s_exact_10m"]
    assert " 44 " in lines["rt_factor_multi_images"] and ">= 200" in lines["rt_factor_multi_images"]
    assert "true" in lines["cas_same_without_images"]
    assert "rt_factor_single" not in lines  # figures not measured are not made up
    assert "x4:    1000 sim s" in text and "grid 300 x 300" in text and "300 runs/h" in text
