"""The C++ readers and the Python ones give the same answers on the same files.

Grids: ``auvsil_sonar --print-grid FILE`` (common/world/src/asc.cpp) against
``auvsil.grid.read_asc``: every committed grid gives the same header and the same value at
every cell centre; every malformed grid gives the same refusal, the same line and the same
message. Scenarios: ``auvsil_sonar --print-scenario FILE`` (common/config/src/scenario.cpp)
against ``auvsil.scenario.load_scenario``: every committed scenario gives the same start,
waypoints, terrain paths, limits, current and settings; every malformed one is refused by both,
each naming the key.
"""

from __future__ import annotations

import json
import math
import random
import subprocess

import numpy as np
import pytest
import yaml
from auvsil.grid import GridError, read_asc
from auvsil.scenario import CAS_KEY_RANGES, ScenarioError, load_scenario, resolve_scenario
from conftest import BIN, REPO

SONAR = BIN / "auvsil_sonar"
pytestmark = pytest.mark.skipif(not SONAR.exists(), reason="auvsil_sonar not built")
TERRAIN = REPO / "config" / "scenarios" / "terrain"
SCENARIOS = sorted((REPO / "config" / "scenarios").glob("*.yaml"))


def cpp(option: str, path) -> tuple[dict | None, str]:
    """(the JSON it printed, None) or (None, its error message without the program name)."""
    r = subprocess.run([str(SONAR), option, str(path)], capture_output=True, timeout=60)
    if r.returncode == 0:
        return json.loads(r.stdout), ""
    err = r.stderr.decode("utf-8", "replace")  # as written: a '\r' in a quoted line stays
    assert r.returncode == 2, err
    assert err.startswith("auvsil_sonar: ") and err.endswith("\n"), err
    return None, err[len("auvsil_sonar: "):-1]


# ---- grids ----------------------------------------------------------------------------------


def assert_same_grid(out: dict, path) -> None:
    g = read_asc(path)
    assert (out["nrows"], out["ncols"]) == g.z.shape
    assert (out["cell_m"], out["south_m"], out["west_m"]) == (g.cell_m, g.south_m, g.west_m)
    z = np.array([[math.nan if v is None else v for v in row] for row in out["z"]])
    np.testing.assert_array_equal(z, g.z)  # bit for bit, NODATA (NaN) in the same cells
    # The points those values stand at: the cell centres, from the C++ header.
    nr, nc = g.z.shape
    np.testing.assert_array_equal(out["south_m"] + out["cell_m"] * np.arange(nr - 1, -1, -1),
                                  g.north)
    np.testing.assert_array_equal(out["west_m"] + out["cell_m"] * np.arange(nc), g.east)
    i, j = np.meshgrid(np.arange(nr), np.arange(nc), indexing="ij")
    np.testing.assert_allclose(g.sample(g.north[i], g.east[j]), z, rtol=0, atol=1e-9)


@pytest.mark.parametrize("path", sorted(TERRAIN.glob("*.asc")), ids=lambda p: p.name)
def test_committed_grids_read_the_same(path):
    out, err = cpp("--print-grid", path)
    assert out is not None, err
    assert_same_grid(out, path)


HEAD = "ncols 3\nnrows 2\nxllcorner 100\nyllcorner -20\ncellsize 10\nNODATA_value -9999\n"
ROWS = "-10 -20 -30\n-40 -9999 -60\n"

# (name, text): each refusal of the reader once, and spellings at the edge of what it takes.
GRID_CASES = [
    ("good", HEAD + ROWS),
    ("centre_form", HEAD.replace("llcorner", "llcenter") + ROWS),
    ("crlf_tabs_blank_lines", (HEAD + "\n" + ROWS).replace("\n", "\r\n").replace(" ", "\t")),
    ("no_final_newline", HEAD + ROWS.rstrip("\n")),
    ("spellings", HEAD + "+5 .5 5.\n1E2 -0 1.5e-310\n"),
    ("integer_as_float", HEAD.replace("ncols 3", "ncols 3.0") + ROWS),
    ("no_nodata", HEAD.replace("NODATA_value -9999\n", "") + "-10 -20 -30\n-40 -50 -60\n"),
    ("empty", ""),
    ("header_only", HEAD),
    ("cut_in_header", "ncols 3\nnrows"),
    ("three_tokens", HEAD.replace("cellsize 10", "cellsize 10 m") + ROWS),
    ("unknown_key", HEAD.replace("cellsize 10\n", "cellsize 10\nprojection utm\n") + ROWS),
    ("plus_word_key", HEAD.replace("cellsize 10\n", "cellsize 10\n+x 1\n") + ROWS),
    ("infinity_key", HEAD + "infinity 1\n" + ROWS),
    ("duplicate_ncols", HEAD.replace("nrows 2", "nrows 2\nncols 3") + ROWS),
    ("duplicate_after_bad_value", HEAD.replace("nrows 2", "nrows 2\nncols x") + ROWS),
    ("duplicate_xll", HEAD.replace("yllcorner", "xllcenter 1\nyllcorner") + ROWS),
    ("duplicate_cellsize", HEAD.replace("cellsize 10", "cellsize 10\ncellsize x") + ROWS),
    ("duplicate_nodata", HEAD + "NODATA_value 1\n" + ROWS),
    ("ncols_word", HEAD.replace("ncols 3", "ncols three") + ROWS),
    ("ncols_fraction", HEAD.replace("ncols 3", "ncols 2.5") + ROWS),
    ("ncols_huge", HEAD.replace("ncols 3", "ncols 1e16") + ROWS),
    ("ncols_one", HEAD.replace("ncols 3", "ncols 1") + ROWS),
    ("ncols_negative", HEAD.replace("ncols 3", "ncols -4") + ROWS),
    ("ncols_over_limit", HEAD.replace("ncols 3", "ncols 100001") + ROWS),
    ("too_many_cells", HEAD.replace("ncols 3", "ncols 100000").replace("nrows 2", "nrows 600")),
    ("extent_absurd", HEAD.replace("ncols 3", "ncols 1000").replace("cellsize 10",
                                                                      "cellsize 20000")),
    ("xll_word", HEAD.replace("xllcorner 100", "xllcorner east") + ROWS),
    ("xll_absurd", HEAD.replace("xllcorner 100", "xllcorner 1e8") + ROWS),
    ("cell_zero", HEAD.replace("cellsize 10", "cellsize 0") + ROWS),
    ("cell_negative", HEAD.replace("cellsize 10", "cellsize -1") + ROWS),
    ("cell_tiny", HEAD.replace("cellsize 10", "cellsize 1e-9") + ROWS),
    ("cell_huge", HEAD.replace("cellsize 10", "cellsize 1e9") + ROWS),
    ("cell_nan", HEAD.replace("cellsize 10", "cellsize nan") + ROWS),
    ("cell_underscore", HEAD.replace("cellsize 10", "cellsize 1_0") + ROWS),
    ("nodata_word", HEAD.replace("-9999\n", "none\n", 1) + ROWS),
    ("lacks_ncols", HEAD.replace("ncols 3\n", "") + ROWS),
    ("lacks_nrows", HEAD.replace("nrows 2\n", "") + ROWS),
    ("lacks_xll", HEAD.replace("xllcorner 100\n", "") + ROWS),
    ("lacks_yll", HEAD.replace("yllcorner -20\n", "") + ROWS),
    ("lacks_cellsize", HEAD.replace("cellsize 10\n", "") + ROWS),
    ("mixes_corner_centre", HEAD.replace("xllcorner", "xllcenter") + ROWS),
    ("too_few_rows", HEAD + "-10 -20 -30\n"),
    ("too_many_rows", HEAD + ROWS + "1 2 3\n"),
    ("short_row", HEAD + "-10 -20\n-40 -50 -60\n"),
    ("long_row_after_bad_value", HEAD + "-10 x -30\n-40 -50 -60 -70\n"),
    ("bad_value_after_absurd", HEAD + "-10 20000 x\n-40 -50 -60\n"),
    ("word_value", HEAD + "-10 abc -30\n-40 -50 -60\n"),
    ("nan_value", HEAD + "nan -20 -30\n-40 -50 -60\n"),
    ("inf_value", HEAD + "-10 -20 inf\n-40 -50 -60\n"),
    ("overflow_value", HEAD + "-10 -20 1e400\n-40 -50 -60\n"),
    ("underflow_value", HEAD + "-10 -20 1e-400\n-40 -50 -60\n"),
    ("plus_minus_value", HEAD + "-10 +-20 -30\n-40 -50 -60\n"),
    ("hex_value", HEAD + "-10 0x10 -30\n-40 -50 -60\n"),
    ("underscore_value", HEAD + "-10 -2_0 -30\n-40 -50 -60\n"),
    ("exponent_cut", HEAD + "-10 1e -30\n-40 -50 -60\n"),
    ("absurd_elevation", HEAD + "-10 -20 -30\n-40 -50 -12000.5\n"),
    ("absurd_nodata_is_a_hole", HEAD.replace("-9999\n", "-99999\n", 1) + "-10 -99999 -30\n"
                                                                       "-40 -50 -60\n"),
    ("vertical_tab_in_value", HEAD + "-10 -20\x0b -30\n-40 -50 -60\n"),
]


@pytest.mark.parametrize("name,text", GRID_CASES, ids=[c[0] for c in GRID_CASES])
def test_grids_give_the_same_values_or_the_same_refusal(tmp_path, name, text):
    p = tmp_path / f"{name}.asc"
    p.write_bytes(text.encode("ascii"))
    out, err = cpp("--print-grid", p)
    try:
        read_asc(p)
    except GridError as e:
        assert out is None, f"C++ reads what Python refuses: {e}"
        assert err == str(e)
        return
    assert out is not None, f"Python reads what C++ refuses: {err}"
    assert_same_grid(out, p)


def test_damaged_grids_give_the_same_answer(tmp_path):
    """Random small damage to a good grid (seeded): the same values or the same message."""
    rng = random.Random(12)
    alphabet = "0123456789+-.eE \t\r\nxna_"
    good = HEAD + ROWS
    for k in range(150):
        text = good
        for _ in range(rng.randint(1, 3)):
            at = rng.randrange(len(text))
            text = text[:at] + "".join(rng.choices(alphabet, k=rng.randint(0, 3))) + \
                text[at + 1:]
        p = tmp_path / f"d{k}.asc"
        p.write_text(text)
        out, err = cpp("--print-grid", p)
        try:
            read_asc(p)
        except GridError as e:
            assert (out, err) == (None, str(e)), repr(text)
            continue
        assert out is not None, (repr(text), err)
        assert_same_grid(out, p)


def test_a_binary_grid_is_refused_by_both(tmp_path):
    p = tmp_path / "bin.asc"
    p.write_bytes(HEAD.encode() + b"\xff\xfe 1 2\n3 4 5\n")
    out, err = cpp("--print-grid", p)
    assert out is None and err.startswith(f"{p}:7: ")
    with pytest.raises(GridError, match=r"bin\.asc:7: not a text grid"):
        read_asc(p)


# ---- scenarios ------------------------------------------------------------------------------


def python_view(path) -> dict:
    """load_scenario's answer in the shape of scenario_json (common/config)."""
    s = load_scenario(path)
    t = s.terrain
    return {
        "file": str(s.file), "name": s.name,
        "terrain": {"bottom": str(t.bottom) if t.bottom else None,
                    "ice": str(t.ice) if t.ice else None, "generator": t.generator is not None},
        "start": {"north_m": s.start.north_m, "east_m": s.start.east_m,
                  "depth_m": s.start.depth_m, "heading_rad": s.start.heading_rad,
                  "speed_mps": s.start.speed_mps,
                  "launch_error_sigma_m": s.start.launch_error_sigma_m},
        "waypoints": [[w.north_m, w.east_m, w.altitude_m] for w in s.waypoints],
        "cas_enabled": s.cas.enabled,
        "current": [s.current_north_mps, s.current_east_mps], "max_time_s": s.max_time_s,
        "seed": s.seed, "autopilot": s.autopilot, "autopilot_priority": s.autopilot_priority,
        "sensor_profile": s.sensor_profile, "navigation": s.navigation,
        "model_error": list(s.model_error) if s.model_error else None,
        "origin": list(s.origin) if s.origin else None,
        "reference_steps": [[r["t_s"], r["yaw_rad"], r["pitch_rad"], r["roll_rad"]]
                            for r in s.reference_steps],
        "blocks": [b for b in ("plant", "design_model", "sonar", "gnc", "nav", "nav_sensors",
                               "faults") if s.raw.get(b) is not None],
    }


def assert_same_scenario(cpp_view: dict, py_view: dict) -> None:
    def close(a, b, where):
        if isinstance(a, float) or isinstance(b, float):
            assert isinstance(a, (int, float)) and isinstance(b, (int, float)), where
            assert math.isclose(a, b, rel_tol=1e-15, abs_tol=1e-12), (where, a, b)
        elif isinstance(a, dict):
            assert a.keys() == b.keys(), where
            for k in a:
                close(a[k], b[k], f"{where}.{k}")
        elif isinstance(a, list):
            assert len(a) == len(b), where
            for i, (x, y) in enumerate(zip(a, b, strict=True)):
                close(x, y, f"{where}[{i}]")
        else:
            assert a == b, (where, a, b)

    close(cpp_view, py_view, "scenario")


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.name)
def test_committed_scenarios_load_the_same(tmp_path, path):
    raw = yaml.safe_load(path.read_text())
    geographic = "lat_deg" in json.dumps(raw)
    if geographic:  # the nodes read metres: the launcher resolves lat/lon first
        resolved = resolve_scenario(path, tmp_path / path.name)
        out, err = cpp("--print-scenario", resolved)
        assert out is not None, err
        mine, theirs = python_view(path), python_view(resolved)
        ne = [(mine["start"]["north_m"], theirs["start"]["north_m"]),
              (mine["start"]["east_m"], theirs["start"]["east_m"])]
        ne += [(a, b) for w, v in zip(mine["waypoints"], theirs["waypoints"], strict=True)
               for a, b in zip(w[:2], v[:2], strict=True)]
        assert max(abs(a - b) for a, b in ne) <= 5e-4  # resolved to the millimetre
        assert_same_scenario(out, theirs)
        out2, err2 = cpp("--print-scenario", path)
        assert out2 is None and "lat_deg" in err2
        return
    out, err = cpp("--print-scenario", path)
    assert out is not None, err
    assert_same_scenario(out, python_view(path))


BASE = {
    "name": "parity",
    "terrain": {"bottom": str(TERRAIN / "flat_150m.asc")},
    "start": {"north_m": -20.0, "east_m": 0.0, "depth_m": 125, "heading_deg": 30.0,
              "speed_mps": 2.05},
    "waypoints": [{"north_m": 180.0, "east_m": 0.0, "altitude_m": 20.0}],
    "cas": {"enabled": True, "critical_distance_m": 10.0},
    "current": {"north_mps": 0.1, "east_mps": -0.2},
    "max_time_s": 300,
    "seed": 3,
}


def _edit(path: tuple, value):
    d = json.loads(json.dumps(BASE))
    node = d
    for k in path[:-1]:
        node = node.setdefault(k, {}) if isinstance(k, str) else node[k]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return d


_DELETE = object()
_CAS_EDGES = [(("cas", k), v, ok) for k, (lo, hi) in CAS_KEY_RANGES.items()
              for v, ok in ((lo, True), (hi, True), (lo - 0.5, False), (hi + 0.5, False))]
# (path, value, accepted)
SCENARIO_CASES = _CAS_EDGES + [
    (("cas", "enabled"), False, True),
    (("cas", "enabled"), "maybe", False),
    (("cas", "critcal_distance_m"), 10.0, False),
    (("cas", "critical_distance_m"), "ten", False),
    (("current", "model"), "gauss_markov", False),
    (("current", "time_constant_s"), 60.0, False),
    (("current", "sigma_mps"), 0.1, False),
    (("current", "north_mps"), 3.5, False),
    (("current", "east_mps"), -3.0, True),
    (("start", "depth_m"), -1.0, False),
    (("start", "depth_m"), _DELETE, False),
    (("start", "heading_deg"), 400.0, False),
    (("start", "heading_deg"), -360.0, True),
    (("start", "speed_mps"), 3.5, False),
    (("start", "launch_error_sigma_m"), 0.5, True),
    (("start", "launch_error_sigma_m"), -0.1, False),
    (("start", "launch_error_sigma_m"), 51.0, False),
    (("start", "lat_deg"), 48.0, False),
    (("start", "bogus"), 1, False),
    (("waypoints", 0, "altitude_m"), 0.5, False),
    (("waypoints", 0, "altitude_m"), 200.0, True),
    (("waypoints", 0, "north_m"), 2e6, False),
    (("waypoints",), [], False),
    (("waypoints",), "north", False),
    (("terrain", "bottom"), "missing.asc", False),
    (("terrain", "bottom"), _DELETE, False),
    (("terrain", "ice"), str(TERRAIN / "level_ice_ice.asc"), True),
    (("terrain", "colour"), "blue", False),
    (("max_time_s",), 0.5, False),
    (("max_time_s",), 1e6, True),
    (("seed",), -1, False),
    (("seed",), 2 ** 53, True),
    (("seed",), 2 ** 53 + 1, False),
    (("autopilot",), "lq_rudder", True),
    (("autopilot",), "pid", False),
    (("autopilot_priority",), "pitch_yaw", True),
    (("autopilot_priority",), "yaw", False),
    (("sensor_profile",), "realistic", True),
    (("sensor_profile",), "perfect", False),
    (("navigation",), "ains", True),
    (("model_error",), {"fraction": 0.2, "seed": 7}, True),
    (("model_error",), {"fraction": 0.5}, True),
    (("model_error",), {"fraction": 0.51}, False),
    (("model_error",), {"seed": 3}, False),
    (("model_error",), {"fraction": 0.1, "scale": 2}, False),
    (("navigation",), "gps", False),
    (("nav_sensors",), [1, 2], False),
    (("reference_steps",), [{"t_s": 5, "yaw_deg": 30, "pitch_deg": -5}], True),
    (("reference_steps",), [{"t_s": 5, "pitch_deg": 70}], False),
    (("unknown_block",), {}, False),
    (("origin",), {"lat_deg": 48.2389, "lon_deg": -125.7833}, True),
    (("origin",), {"lat_deg": -85.0, "lon_deg": 360.0}, True),
    (("origin",), {"lat_deg": 95.0, "lon_deg": 5.0}, False),
    (("origin",), {"lat_deg": float("nan"), "lon_deg": 5.0}, False),
    (("origin",), {"lat_deg": 60.0, "lon_deg": float("inf")}, False),
    (("origin",), {"lat_deg": 60.0, "lon_deg": -180.5}, False),
    (("origin",), {"lat_deg": 60.0}, False),
    (("origin",), {"lat_deg": 60.0, "lon_deg": 5.0, "alt_m": 1.0}, False),
    (("origin",), 60.0, False),
]


@pytest.mark.parametrize("path,value,accepted", SCENARIO_CASES,
                         ids=[f"{'.'.join(map(str, c[0]))}={c[1]!r}"[:60] for c in SCENARIO_CASES])
def test_scenarios_load_the_same_or_are_refused_by_both(tmp_path, path, value, accepted):
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(_edit(path, value), sort_keys=False))
    out, err = cpp("--print-scenario", p)
    try:
        mine = python_view(p)
    except ScenarioError as e:
        assert not accepted, str(e)
        assert out is None, f"C++ loads what Python refuses: {e}"
        key = str(path[-1]) if isinstance(path[-1], str) else str(path[-2])
        if value is _DELETE or path[-1] == "waypoints" and value == []:
            key = str(path[-1])
        assert key in str(e) and key in err, (str(e), err)
        assert str(p) in err and str(p) in str(e)
        return
    assert accepted, "Python loads it"
    assert out is not None, f"Python loads what C++ refuses: {err}"
    assert_same_scenario(out, mine)
