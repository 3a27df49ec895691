"""auvsil.terrain: reproducibility, the chapter-11 claims, the .asc writer, the CLI."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from auvsil import terrain as T

REPO = Path(__file__).resolve().parents[2]
COMMITTED_DIR = REPO / "config" / "scenarios" / "terrain"


ALONG = np.linspace(0.0, 700.0, 701)


def _route(grid, along=ALONG):
    return along, grid.sample(along, np.zeros_like(along))


def test_same_seed_same_grid_other_seed_other_grid():
    for family in ("rugged", "extreme", "varying_ice"):
        a, ia = T.generate(family, 5)
        b, ib = T.generate(family, 5)
        c, _ = T.generate(family, 6)
        assert np.array_equal(a.z, b.z)
        if ia is not None:
            assert np.array_equal(ia.z, ib.z)
        assert not np.array_equal(a.z, c.z)


def test_committed_grids_are_the_generators_output(tmp_path):
    paths = T.write_committed(tmp_path)
    assert len(paths) == 8
    for p in paths:
        committed = COMMITTED_DIR / p.name
        assert committed.read_bytes() == p.read_bytes(), f"{p.name}: regenerate with the CLI"


def test_rugged_gradients_and_route_features():
    g, ice = T.generate("rugged", 11)
    assert ice is None
    assert g.max_gradient_deg() > 60.0
    n, z = _route(g)
    # The steep ridge near 200 m rises more than 40 m above the start depth.
    ridge = z[(n > 170) & (n < 230)].max()
    assert ridge - z[0] > 40.0
    # The highest peak on the route is at mid-route and below the surface.
    assert 300 < n[np.argmax(z)] < 400
    assert z.max() < -40.0
    # Steep transition on the route: slope between neighbouring centres > 60 deg somewhere.
    zs = g.sample(np.arange(0, 700, 10.0), np.zeros(70))
    assert np.degrees(np.arctan(np.abs(np.diff(zs)).max() / 10.0)) > 60.0


def test_islet_breaks_the_surface_mid_route_elsewhere_same_shape():
    r, _ = T.generate("rugged", 11)
    i, _ = T.generate("rugged_islet", 11)
    n, z = _route(i)
    assert z.max() > 0.0 and 300 < n[np.argmax(z)] < 400  # the islet
    shift = i.z - r.z
    assert np.allclose(shift, shift.flat[0])  # same landscape, raised
    assert (i.z > 0).sum() * i.cell_m**2 < 20000.0  # an islet, not a continent


def test_extreme_gradients_and_shallow_bank():
    g, _ = T.generate("extreme", 23)
    assert g.max_gradient_deg() > 75.0
    assert g.max_gradient_deg() > T.generate("rugged", 11)[0].max_gradient_deg()
    n, z = _route(g)
    bank = z[(n > 330) & (n < 430)]
    # Too shallow to pass over (shallower than the 15 m minimum depth) but below the surface.
    assert -15.0 < bank.max() < 0.0
    assert np.nanmax(g.z) < 0.0
    # The bank is wide: more than 100 m across the route at its top.
    N, E = g.mesh()
    top = g.z > -15.0
    assert np.ptp(E[top]) > 100.0


def test_vertical_obstacle_is_200_m_high_with_steep_walls():
    g, _ = T.generate("vertical_obstacle", 5)
    n, z = _route(g)
    assert z.max() - z[0] == pytest.approx(200.0, abs=2.0)
    assert z.max() > -15.0  # no passing over it at the 15 m minimum depth
    assert g.max_gradient_deg() > 85.0


def test_level_ice_gap_too_small_over_peaks():
    b, ice = T.generate("level_ice", 31)
    assert np.allclose(ice.z, -30.0)
    n, z = _route(b)
    for lo, hi in ((180, 260), (440, 520)):
        gap = -30.0 - z[(n > lo) & (n < hi)].max()
        assert 0.0 < gap < 35.0  # less than 15 m to the ice + 20 m altitude
    assert -30.0 - z[0] > 70.0  # elsewhere there is room


def test_varying_ice_draft_varies_over_the_same_bottom():
    b, ice = T.generate("varying_ice", 31)
    b2, _ = T.generate("level_ice", 31)
    assert np.array_equal(b.z, b2.z)
    draft = -ice.z
    assert draft.min() > 2.0 and draft.max() < 60.0
    assert draft.std() > 2.0 and draft.max() - draft.min() > 15.0
    n, z = _route(b)
    assert (-ice.sample(n, 0 * n) - -z).max() < 0  # ice always above the bottom


def test_write_asc_format_and_nodata(tmp_path):
    g = T.Grid(np.array([[1.0, np.nan, 3.25], [-4.5, 5.0, -6.0]]), 10.0, -45.0, 105.0)
    p = T.write_asc(tmp_path / "g.asc", g)
    lines = p.read_text().splitlines()
    assert lines[:6] == [
        "ncols 3",
        "nrows 2",
        "xllcorner 100",
        "yllcorner -50",
        "cellsize 10",
        "NODATA_value -9999",
    ]
    assert lines[6].split() == ["1", "-9999", "3.25"]
    back = T.read_asc(p)
    assert np.array_equal(np.isnan(back.z), np.isnan(g.z))
    assert np.allclose(np.nan_to_num(back.z), np.nan_to_num(g.z))
    assert back.south_m == -45.0 and back.west_m == 105.0
    with pytest.raises(ValueError):
        T.write_asc(tmp_path / "bad.asc", T.Grid(np.ones((1, 3)), 10.0, 0, 0))
    with pytest.raises(ValueError):
        T.write_asc(tmp_path / "bad.asc", T.Grid(np.ones((2, 2)), 0.0, 0, 0))


def test_one_grid_reader_and_one_grid_class_for_every_tool():
    from auvsil import charts, grid, plot, scenario

    assert T.read_asc is grid.read_asc and scenario.read_asc is grid.read_asc
    assert plot.read_asc is grid.read_asc
    assert T.Grid is grid.Grid and charts.Grid is grid.Grid and plot.Grid is grid.Grid
    assert T.write_asc is grid.write_asc and charts.write_asc is grid.write_asc
    g = grid.read_asc(COMMITTED_DIR / "rugged_terrain_bottom.asc")
    assert isinstance(g, grid.Grid) and g.z.shape == (101, 71)


def _sonar_binary():
    for b in sorted((REPO / "build").glob("*/bin/auvsil_sonar")):
        if os.access(b, os.X_OK):
            return b
    return None


@pytest.mark.skipif(_sonar_binary() is None, reason="auvsil_sonar not built")
def test_cpp_parser_reads_the_generated_grid_like_numpy(tmp_path):
    g, _ = T.generate("rugged", 3, extent=(-100.0, 300.0, -100.0, 100.0))
    p = T.write_asc(tmp_path / "b.asc", g)
    back = T.read_asc(p)
    for n, e in ((0.0, 0.0), (123.4, -56.7), (200.0, 33.0)):
        depth = -float(back.sample(n, e)) - 25.0
        out = subprocess.run(
            [
                str(_sonar_binary()),
                "--bottom",
                str(p),
                "--pose",
                f"{n},{e},{depth},0,0,0",
                "--json",
                "--config-dir",
                str(REPO / "config"),
                "--sensor-profile",
                "ideal",  # the exact geometry (the default sonar is realistic)
            ],
            capture_output=True,
            text=True,
            check=True,
        )
        res = json.loads(out.stdout)
        assert res["bottom_depth_m"] == pytest.approx(-float(back.sample(n, e)), abs=1e-6)
        # The vertical altimeter sits 0.375 m below and 0.5 m ahead of the origin (heading north).
        alt = -float(back.sample(n + 0.5, e)) - (depth + 0.375)
        assert res["vertical_altimeter_m"] == pytest.approx(alt, abs=1e-3)


def test_generate_files_block_with_obstacles(tmp_path):
    res = T.generate_files(
        {
            "family": "flat",
            "seed": 2,
            "name": "x",
            "base_depth_m": 80.0,
            "extent": [0, 200, -50, 50],
            "obstacles": [
                {"north_m": 100, "east_m": 0, "radius_m": 15, "height_m": 40, "shape": "cylinder"}
            ],
        },
        tmp_path,
    )
    assert res["ice"] is None
    g = T.read_asc(res["bottom"])
    assert g.sample(100.0, 0.0) == pytest.approx(-40.0)
    assert g.sample(10.0, 0.0) == pytest.approx(-80.0)
    ice = T.generate_files({"family": "level_ice", "ice_draft_m": 25.0}, tmp_path, seed=4)
    assert np.allclose(T.read_asc(ice["ice"]).z, -25.0)
    with pytest.raises(ValueError):
        T.generate_files({"family": "moon"}, tmp_path)
    with pytest.raises(ValueError):
        T.generate_files({"seed": 1}, tmp_path)


def test_cli_help_and_check():
    env = dict(os.environ, PYTHONPATH=str(REPO / "tools"))
    h = subprocess.run(
        [sys.executable, "-m", "auvsil.terrain", "--help"],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    assert "rugged" in h.stdout and "all" in h.stdout
    c = subprocess.run(
        [
            sys.executable,
            "-m",
            "auvsil.terrain",
            "check",
            str(COMMITTED_DIR / "extreme_terrain_bottom.asc"),
        ],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    info = json.loads(c.stdout)
    assert info["max_gradient_deg"] > 75.0 and math.isclose(info["cell_m"], 10.0)
