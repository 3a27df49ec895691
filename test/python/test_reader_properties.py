"""Property tests (Hypothesis) of the Python readers on truncated and corrupted input.

- ``auvsil.logs.read_log``: a log cut anywhere reads back exactly the whole events before
  the cut and says ``truncated``; bytes that are not events are skipped up to the next event
  and counted in ``corrupt_bytes``; random damage raises nothing but ``LogError``, and the
  metrics of a damaged log are still computed.
- ``auvsil.grid.read_asc`` (the one grid reader of the tools): a cut or damaged grid raises
  ``GridError`` naming the file and the line, or reads back the grid it still is.
- ``auvsil.scenario.load_scenario``: a damaged scenario raises ``ScenarioError`` naming the
  file, or loads with every value in its documented range.
- ``auvsil.run_info.read_run_info``: damaged RUN_INFO messages give no origin, an origin that
  passes every check (finite, in range, its own frame), or ``RunInfoError``; nothing else.
"""

from __future__ import annotations

import math
import re
import struct
import time

import numpy as np
import pytest
import yaml
from auvsil import logs, metrics
from auvsil.grid import GridError, read_asc
from auvsil.scenario import ScenarioError, load_scenario, parse_scenario
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

FAST = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
SYNC = struct.pack(">I", 0xEDA1DA01)


# ---- a small log with fixed-size, string and variable-length types ----------------------


def _messages():
    T = logs.lcm_type
    out = []
    for k in range(6):
        s = T("vehicle_state_t")()
        s.utime, s.north_m, s.depth_m, s.yaw_rad = k * 20000, 1.5 * k, 30.0 + k, 0.1 * k
        out.append(("STATE_TRUTH", s))
        if k % 2 == 0:
            c = T("cas_status_t")()
            c.utime, c.mode, c.mode_name, c.reason = k * 20000, 1, "transit", "r" * k
            c.input_faults, c.reaction, c.skipped_waypoint = "", "", -1
            out.append(("CAS_STATUS", c))
        if k % 3 == 0:
            im = T("sonar_image_t")()
            im.utime, im.encoding = k * 20000, "png"
            im.data = bytes(range(k + 3))
            im.n_bytes = len(im.data)
            out.append(("FLS_IMAGE", im))
    return out


@pytest.fixture(scope="module")
def base_log(tmp_path_factory):
    path = tmp_path_factory.mktemp("log") / "base.lcmlog"
    msgs = _messages()
    logs.write_log(path, [(ch, m, 1000 + i) for i, (ch, m) in enumerate(msgs)])
    raw = path.read_bytes()
    ends, pos = [], 0  # byte offset after each event
    for ch, m in msgs:
        pos += 28 + len(ch) + len(m.encode())
        ends.append(pos)
    assert ends[-1] == len(raw)
    return raw, msgs, ends


def _encoded(log: logs.Log) -> list[tuple[str, bytes]]:
    """Every good message of the log, in file order, as (channel, bytes)."""
    out = []
    for name in log.channels:
        ch = log[name]
        offs, _ = ch._spans
        out += [(int(o), name, ch.raw(i)) for i, o in enumerate(offs)]
    return [(c, b) for _, c, b in sorted(out)]


@FAST
@given(cut=st.integers(min_value=0, max_value=10_000))
def test_a_cut_log_reads_the_whole_events_before_the_cut(base_log, tmp_path, cut):
    raw, msgs, ends = base_log
    cut = cut % (len(raw) + 1)
    p = tmp_path / "cut.lcmlog"
    p.write_bytes(raw[:cut])
    log = logs.read_log(p)
    whole = sum(1 for e in ends if e <= cut)
    assert log.n_events == whole
    assert log.truncated == (cut not in ends and cut > 0)
    assert log.corrupt_bytes == 0
    assert _encoded(log) == [(c, m.encode()) for c, m in msgs[:whole]]
    for name in log.channels:
        assert log[name].n_bad == 0


@FAST
@given(
    blobs=st.dictionaries(
        st.integers(min_value=0, max_value=30),
        st.binary(min_size=1, max_size=80).filter(lambda b: 0xED not in b),
        max_size=4,
    )
)
def test_bytes_between_events_are_skipped_and_counted(base_log, tmp_path, blobs):
    raw, msgs, ends = base_log
    starts = [0] + ends
    cuts = sorted({starts[i % len(starts)]: b for i, b in blobs.items()}.items())
    damaged, prev = b"", 0
    for at, blob in cuts:
        damaged += raw[prev:at] + blob
        prev = at
    damaged += raw[prev:]
    p = tmp_path / "gaps.lcmlog"
    p.write_bytes(damaged)
    log = logs.read_log(p)
    assert log.n_events == len(msgs)
    assert log.corrupt_bytes == sum(len(b) for _, b in cuts)
    assert not log.truncated
    assert _encoded(log) == [(c, m.encode()) for c, m in msgs]


@FAST
@given(
    edits=st.lists(
        st.tuples(
            st.integers(min_value=0, max_value=100_000), st.integers(min_value=0, max_value=255)
        ),
        min_size=1,
        max_size=8,
    ),
    cut=st.none() | st.integers(min_value=0, max_value=100_000),
)
def test_damaged_logs_raise_only_log_error_and_still_score(base_log, tmp_path, edits, cut):
    raw, msgs, _ = base_log
    buf = bytearray(raw)
    for at, value in edits:
        buf[at % len(buf)] = value
    if cut is not None:
        buf = buf[: cut % (len(buf) + 1)]
    p = tmp_path / "damaged.lcmlog"
    p.write_bytes(bytes(buf))
    t0 = time.monotonic()
    try:
        log = logs.read_log(p)
    except logs.LogError as e:
        assert str(p) in str(e)
        return
    chans = log.decode_all()
    good = 0
    for ch in chans.values():
        n = len(ch)
        good += n
        for col in ch.columns.values():
            assert len(col) == n
    # every event is accounted for: read, or inside a counted damaged region
    assert log.n_events <= len(msgs) + len(edits)
    assert good <= log.n_events
    m = metrics.compute_metrics(log, None)
    assert m["log_events"] == log.n_events
    assert m["log_corrupt_bytes"] == log.corrupt_bytes
    assert time.monotonic() - t0 < 5.0


@FAST
@given(data=st.binary(max_size=600), sync_at=st.lists(st.integers(0, 600), max_size=3))
def test_random_bytes_are_a_log_error_or_an_empty_log(tmp_path, data, sync_at):
    buf = bytearray(data)
    for at in sync_at:  # plant sync words so the header paths are reached
        at = at % (len(buf) + 1)
        buf[at:at] = SYNC
    p = tmp_path / "random.lcmlog"
    p.write_bytes(bytes(buf))
    try:
        log = logs.read_log(p)
    except logs.LogError as e:
        assert str(p) in str(e)
        return
    for ch in log.decode_all().values():
        assert all(len(c) == len(ch) for c in ch.columns.values())
    assert log.n_events > 0 or log.truncated or len(buf) == 0


def test_a_directory_and_an_unreadable_path_are_log_errors(tmp_path):
    with pytest.raises(logs.LogError, match="is a directory"):
        logs.read_log(tmp_path)
    with pytest.raises(logs.LogError, match="cannot read"):
        logs.read_log(tmp_path / "missing.lcmlog")


# ---- grids --------------------------------------------------------------------------

GRID = (
    "ncols 4\nnrows 3\nxllcorner -20\nyllcorner -15\ncellsize 10\nNODATA_value -9999\n"
    "-50.5 -51 -52.25 -53\n-60 -9999 -62 -63\n-70 -71 -72 -73.5\n"
)
Z = np.array([[-50.5, -51, -52.25, -53], [-60, np.nan, -62, -63], [-70, -71, -72, -73.5]])
LINE = re.compile(r":\d+: ")


def _check_grid_error(e: Exception, path) -> None:
    assert isinstance(e, GridError) and isinstance(e, ScenarioError)
    assert str(e).startswith(f"{path}:"), str(e)


@FAST
@given(cut=st.integers(min_value=0, max_value=len(GRID)))
def test_a_cut_grid_is_refused_with_its_line_or_reads_whole(tmp_path, cut):
    p = tmp_path / "cut.asc"
    text = GRID[:cut]
    p.write_text(text)
    last = GRID.rstrip().rsplit(" ", 1)
    try:
        g = read_asc(p)
    except GridError as e:
        _check_grid_error(e, p)
        assert LINE.search(str(e)), str(e)
        assert cut < len(GRID.rstrip()) + 1
        return
    # Only a cut inside or after the last value leaves a whole grid; the last value is then
    # whatever is left of its digits.
    assert cut > len(last[0])
    np.testing.assert_array_equal(g.z[:, :-1], Z[:, :-1])
    np.testing.assert_array_equal(g.z[:-1], Z[:-1])
    assert g.z[-1, -1] == float(text.rstrip().rsplit(" ", 1)[1])
    np.testing.assert_allclose(g.east, [-15, -5, 5, 15])
    np.testing.assert_allclose(g.north, [10, 0, -10])


PRINTABLE = st.characters(min_codepoint=32, max_codepoint=126) | st.sampled_from("\n\t\r")


@FAST
@given(
    edits=st.lists(
        st.tuples(st.integers(0, len(GRID) - 1), st.text(PRINTABLE, max_size=6)),
        min_size=1,
        max_size=4,
    )
)
def test_damaged_grids_are_refused_by_name_or_read_as_finite_grids(tmp_path, edits):
    text = GRID
    for at, s in edits:
        text = text[:at] + s + text[at + 1 :]
    p = tmp_path / "damaged.asc"
    p.write_text(text)
    try:
        g = read_asc(p)
    except GridError as e:
        _check_grid_error(e, p)
        return
    z = g.z
    assert z.ndim == 2 and z.shape[0] >= 2 and z.shape[1] >= 2
    assert not np.isinf(z).any()
    assert np.all(np.isnan(z) | (np.abs(z) <= 12_000))


@FAST
@given(
    ncols=st.integers(-5, 10**12),
    nrows=st.integers(-5, 10**12),
    cell=st.sampled_from(["10", "0", "-1", "nan", "inf", "1e-9", "1e9", "abc", "1_0"]),
)
def test_grid_headers_out_of_range_are_refused_before_allocating(tmp_path, ncols, nrows, cell):
    p = tmp_path / "head.asc"
    p.write_text(
        f"ncols {ncols}\nnrows {nrows}\nxllcorner 0\nyllcorner 0\ncellsize {cell}\n1 2\n3 4\n"
    )
    t0 = time.monotonic()
    try:
        g = read_asc(p)
    except GridError as e:
        _check_grid_error(e, p)
        assert time.monotonic() - t0 < 1.0
        return
    assert (ncols, nrows, cell) == (2, 2, "10") and g.z.shape == (2, 2)


@pytest.mark.timeout(20)
def test_fifos_are_refused_not_read(tmp_path):
    import os

    from auvsil import faults

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(GridError, match="not a regular file"):
        read_asc(fifo)
    with pytest.raises(ScenarioError, match="not a regular file"):
        load_scenario(fifo)
    with pytest.raises(logs.LogError, match="not a regular file"):
        logs.read_log(fifo)
    with pytest.raises(ValueError, match="not a regular file"):
        faults.load_script(fifo)


def test_binary_and_directory_grids_are_grid_errors(tmp_path):
    p = tmp_path / "bin.asc"
    p.write_bytes(b"ncols 2\nnrows 2\n\xff\xfe\x00")
    with pytest.raises(GridError, match=r"bin.asc:3: not a text grid"):
        read_asc(p)
    with pytest.raises(GridError, match="is a directory"):
        read_asc(tmp_path)


# ---- scenarios ----------------------------------------------------------------------

BASE = {
    "name": "prop",
    "terrain": {"bottom": "bottom.asc"},
    "start": {
        "north_m": 0.0,
        "east_m": 0.0,
        "depth_m": 30.0,
        "heading_deg": 10.0,
        "speed_mps": 2.0,
    },
    "waypoints": [{"north_m": 100.0, "east_m": 0.0, "altitude_m": 20.0}],
    "cas": {"enabled": True, "critical_distance_m": 10.0},
    "current": {"north_mps": 0.1, "east_mps": 0.0},
    "max_time_s": 100,
    "seed": 3,
}
PATHS = [
    ("name",),
    ("terrain",),
    ("terrain", "bottom"),
    ("start",),
    ("start", "north_m"),
    ("start", "depth_m"),
    ("start", "heading_deg"),
    ("start", "speed_mps"),
    ("waypoints",),
    ("waypoints", 0),
    ("waypoints", 0, "altitude_m"),
    ("cas",),
    ("cas", "enabled"),
    ("cas", "critical_distance_m"),
    ("current", "north_mps"),
    ("max_time_s",),
    ("seed",),
    ("autopilot",),
    ("sensor_profile",),
    ("start", "depht_m"),
    ("bogus",),
]
VALUES = (
    st.none()
    | st.booleans()
    | st.integers(-(10**20), 10**20)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=8)
    | st.lists(st.integers(), max_size=3)
    | st.dictionaries(st.text(max_size=4), st.integers(), max_size=2)
)


def _set(doc, path, value):
    node = doc
    for k in path[:-1]:
        if isinstance(node, list):
            if not node:
                return
            k = 0
        elif not isinstance(node, dict) or k not in node:
            return
        node = node[k]
    if isinstance(node, dict):
        node[path[-1]] = value
    elif isinstance(node, list) and node:
        node[0] = value


@FAST
@given(
    changes=st.lists(
        st.tuples(st.sampled_from(PATHS), VALUES | st.just("<delete>")), min_size=1, max_size=3
    )
)
def test_damaged_scenarios_name_the_file_or_load_in_range(tmp_path, changes):
    (tmp_path / "bottom.asc").write_text(GRID)
    import copy

    doc = copy.deepcopy(BASE)
    for path, value in changes:
        if value == "<delete>":
            parent = doc
            for k in path[:-1]:
                parent = parent.get(k) if isinstance(parent, dict) else None
            if isinstance(parent, dict):
                parent.pop(path[-1], None)
        else:
            _set(doc, path, value)
    p = tmp_path / "scenario.yaml"
    try:
        text = yaml.safe_dump(doc)
    except yaml.YAMLError:
        assume(False)
    p.write_text(text)
    try:
        s = load_scenario(p)
    except ScenarioError as e:
        assert str(p) in str(e), str(e)
        return
    assert s.name and isinstance(s.name, str)
    for v, lo, hi in (
        (s.start.depth_m, 0, 1000),
        (s.start.speed_mps, 0, 3),
        (s.start.heading_rad, -2 * math.pi, 2 * math.pi),
        (s.max_time_s, 1, 1e6),
        (s.cas.critical_distance_m, 0, 50),
        (s.current_north_mps, -3, 3),
    ):
        assert math.isfinite(v) and lo <= v <= hi
    assert isinstance(s.seed, int) and 0 <= s.seed <= 1 << 53
    assert s.waypoints and all(1 <= w.altitude_m <= 200 for w in s.waypoints)
    assert s.terrain.bottom is not None and s.terrain.bottom.exists()


@FAST
@given(data=st.binary(max_size=300) | st.text(max_size=300).map(str.encode))
def test_random_scenario_files_are_scenario_errors(tmp_path, data):
    p = tmp_path / "random.yaml"
    p.write_bytes(data)
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    assert str(p) in str(e.value)


def test_parse_scenario_refuses_a_non_map_by_file():
    with pytest.raises(ScenarioError, match=r"x\.yaml: a scenario must be a YAML map"):
        parse_scenario([1, 2], "x.yaml")


# ---- fault scripts --------------------------------------------------------------------

FAULT_KEYS = ("t_s", "target", "kind", "value", "value2", "duration_s", "beams", "seed", "bogus")
FAULT_VALUES = (
    VALUES
    | st.sampled_from(
        [
            "fls",
            "fin_top",
            "propeller",
            "nav_position",
            "channel:STATE_EST@cas",
            "node:gnc",
            "dropout",
            "bias",
            "stuck",
            "silent",
            "0-44",
            "3-1",
        ]
    )
    | st.floats(-10, 100)
)


PLAUSIBLE_FAULT = st.fixed_dictionaries(
    {
        "t_s": st.floats(0, 100),
        "target": st.sampled_from(["fls", "vertical_altimeter", "propeller", "node:gnc"]),
        "kind": st.sampled_from(["dropout", "bias", "silent", "stuck"]),
    },
    optional={"duration_s": st.floats(0, 50), "value": st.floats(-5, 5)},
)
FAULT_SPEC = PLAUSIBLE_FAULT | st.dictionaries(
    st.sampled_from(FAULT_KEYS), FAULT_VALUES, max_size=6
)
ACCEPTED = []


@FAST
@given(faults=st.lists(FAULT_SPEC, max_size=3), seed=st.none() | VALUES)
def test_damaged_fault_scripts_name_the_file_or_give_checked_faults(tmp_path, faults, seed):
    from auvsil import faults as F

    doc = {"faults": faults} if seed is None else {"faults": faults, "seed": seed}
    try:
        text = yaml.safe_dump(doc)
    except yaml.YAMLError:
        assume(False)
    p = tmp_path / "script.yaml"
    p.write_text(text)
    try:
        out = F.load_script(p)
    except ValueError as e:
        assert p.name in str(e), str(e)
        return
    assert len(out) == len(faults)
    ACCEPTED.append(len(out))
    for i, f in enumerate(out):
        assert F.check_fault(f) == ""
        assert all(math.isfinite(v) for v in (f.value, f.value2, f.duration_s))
        assert f.start_utime >= 0 and f.target == faults[i]["target"]


def test_the_fault_script_property_saw_accepted_scripts():
    # runs after the property above (file order): both of its branches were taken
    assert any(n > 0 for n in ACCEPTED)


# ---- RUN_INFO (auvsil.run_info) ------------------------------------------------------------


def _run_info_bytes() -> bytes:
    from auvsil.charts import LocalFrame

    m = logs.lcm_type("run_info_t")()
    m.scenario_name, m.seed, m.bottom_grid, m.ice_grid = "salish_chart", 1, "b.asc", ""
    m.origin_kind, m.origin_lat_deg, m.origin_lon_deg = 1, 48.2389, -125.7833
    m.frame_proj = LocalFrame(48.2389, -125.7833).proj4
    return m.encode()


RUN_INFO_BYTES = _run_info_bytes()


@FAST
@given(edits=st.lists(st.lists(st.tuples(st.integers(0, len(RUN_INFO_BYTES) - 1),
                                         st.integers(0, 255)), max_size=4),
                      min_size=1, max_size=3))
def test_damaged_run_info_gives_a_checked_origin_or_none(tmp_path, edits):
    from auvsil.charts import LocalFrame
    from auvsil.run_info import RunInfoError, read_run_info

    events = []
    for k, msg_edits in enumerate(edits):
        b = bytearray(RUN_INFO_BYTES)
        for at, v in msg_edits:
            b[at] = v
        events.append(("RUN_INFO", bytes(b), 1000 + k))
    p = tmp_path / "ri.lcmlog"
    logs.write_log(p, events)
    try:
        info = read_run_info(p)
    except RunInfoError as e:
        assert "RUN_INFO changes within the log" in str(e)
        return
    if info is None or info.origin is None:
        assert info is None or info.frame_proj is None
        return
    lat, lon = info.origin
    assert math.isfinite(lat) and math.isfinite(lon)
    assert -85.0 <= lat <= 85.0 and -180.0 <= lon <= 360.0
    assert info.frame_proj == LocalFrame(lat, lon).proj4
