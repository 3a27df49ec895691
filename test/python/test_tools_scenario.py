"""auvsil.scenario: YAML validation and the ESRI ASCII reader."""

import math

import numpy as np
import pytest
import yaml
from auvsil.grid import read_asc
from auvsil.scenario import ScenarioError, load_scenario, parse_scenario

GRID = """ncols 3
nrows 2
xllcorner 100
yllcorner -20
cellsize 10
NODATA_value -9999
-10 -20 -30
-40 -9999 -60
"""


def _scenario(tmp_path, **over):
    (tmp_path / "terrain").mkdir(exist_ok=True)
    (tmp_path / "terrain" / "b.asc").write_text(GRID)
    doc = {"name": "t", "terrain": {"bottom": "terrain/b.asc"},
           "start": {"north_m": 1, "east_m": 2, "depth_m": 30, "heading_deg": 90,
                     "speed_mps": 2},
           "waypoints": [{"north_m": 100, "east_m": 0, "altitude_m": 20}],
           "cas": {"critical_distance_m": 8}, "current": {"north_mps": 0.2}, "seed": 5}
    doc.update(over)
    p = tmp_path / "scen" / "s.yaml"
    p.parent.mkdir(exist_ok=True)
    # the terrain path is relative to the scenario file
    doc["terrain"] = {k: ("../" + v if isinstance(v, str) else v)
                      for k, v in doc["terrain"].items()}
    p.write_text(yaml.safe_dump(doc))
    return p


def test_load_resolves_paths_and_converts_degrees(tmp_path):
    s = load_scenario(_scenario(tmp_path))
    assert s.name == "t" and s.seed == 5
    assert s.terrain.bottom == tmp_path / "terrain" / "b.asc"
    assert s.start.heading_rad == pytest.approx(math.pi / 2)
    assert s.cas.critical_distance_m == 8 and s.cas.min_surface_distance_m == 15  # default
    assert s.current_north_mps == 0.2 and s.current_east_mps == 0
    assert s.max_time_s == 600 and s.autopilot == "lq_torque_alloc"
    assert s.waypoints[0].altitude_m == 20
    assert s.sensor_profile == "config"
    assert load_scenario(_scenario(tmp_path, sensor_profile="fls")).sensor_profile == "fls"


@pytest.mark.parametrize("over, words", [
    ({"start": {"north_m": 0, "east_m": 0, "depth_m": 2000}}, ["start.depth_m", "1000"]),
    ({"waypoints": [{"north_m": 0, "east_m": 0, "altitude_m": 0.5}]},
     ["waypoints[0].altitude_m", "[1, 200]"]),
    ({"waypoints": []}, ["waypoints", "at least one"]),
    ({"cas": {"critical_distance": 5}}, ["cas.critical_distance", "unknown key"]),
    ({"cas": {"enabled": "yes"}}, ["cas.enabled", "true or false"]),
    ({"autopilot": "pid"}, ["autopilot", "lq_rudder"]),
    ({"sensor_profile": "perfect"}, ["sensor_profile", "ideal"]),
    ({"speed": 3}, ["speed", "unknown key"]),
    ({"terrain": {"bottom": "nothere.asc"}}, ["terrain.bottom", "does not exist"]),
    ({"seed": -1}, ["seed"]),
    ({"max_time_s": float("nan")}, ["max_time_s", "not a number"]),
])
def test_errors_name_file_key_and_range(tmp_path, over, words):
    p = _scenario(tmp_path, **over)
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    msg = str(e.value)
    assert str(p) in msg
    for w in words:
        assert w in msg


def test_generator_block_without_bottom(tmp_path):
    s = parse_scenario({"terrain": {"generator": {"kind": "rugged"}},
                        "start": {"north_m": 0, "east_m": 0, "depth_m": 10},
                        "waypoints": [{"north_m": 1, "east_m": 1, "altitude_m": 10}]},
                       tmp_path / "g.yaml")
    assert s.terrain.bottom is None and s.terrain.generator == {"kind": "rugged"}
    assert s.name == "g"


def test_not_yaml(tmp_path):
    p = tmp_path / "x.yaml"
    p.write_text("a: [1, 2\n")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(p)
    with pytest.raises(ScenarioError, match="cannot be read"):
        load_scenario(tmp_path / "missing.yaml")


def test_read_asc_orientation_and_nodata(tmp_path):
    p = tmp_path / "g.asc"
    p.write_text(GRID)
    g = read_asc(p)
    assert g.z.shape == (2, 3)
    np.testing.assert_allclose(g.north, [-5.0, -15.0])  # first row northernmost, cell centres
    np.testing.assert_allclose(g.east, [105.0, 115.0, 125.0])
    assert g.z[0, 0] == -10 and np.isnan(g.z[1, 1])
    assert g.extent == (100.0, 130.0, -20.0, 0.0)
    assert g.sample(-5.0, 110.0) == pytest.approx(-15.0)  # between -10 and -20
    assert np.isnan(g.sample(-10.0, 110.0))               # touches NODATA
    assert np.isnan(g.sample(50.0, 110.0))                # outside


def test_read_asc_centre_header_and_errors(tmp_path):
    # As strict as the C++ parser: the line and the field in every message.
    p = tmp_path / "c.asc"
    p.write_text("ncols 2\nnrows 2\nxllcenter 0\nyllcenter 0\ncellsize 1\n1 2\n3 4\n")
    g = read_asc(p)
    np.testing.assert_allclose(g.east, [0, 1])
    np.testing.assert_allclose(g.north, [1, 0])
    p.write_text("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n")
    with pytest.raises(ScenarioError, match=r"c.asc:6: data row 1 has 3 values, ncols = 2"):
        read_asc(p)
    p.write_text("ncols 2\nnrows 2\nxllcorner 0\ncellsize 1\n1 2\n3 4\n")
    with pytest.raises(ScenarioError, match="yllcorner"):
        read_asc(p)
    p.write_text("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 x\n3 4\n")
    with pytest.raises(ScenarioError, match=r"c.asc:6: value 2 'x' is not a finite number"):
        read_asc(p)
    p.write_text("ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n")
    with pytest.raises(ScenarioError, match=r"c.asc:2: nrows must be >= 2"):
        read_asc(p)
