"""Scenario YAML loader (docs/design.md "Scenario YAML").

``load_scenario(path)`` validates like the C++ loader (common/config/src/scenario.cpp):
the same keys, defaults and ranges; degrees converted once (``heading_rad``);
terrain paths resolved relative to the scenario file. A bad value raises
``ScenarioError`` naming the file, the key and the allowed range. The grids it names are
read by ``auvsil.grid``.
"""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .errors import ScenarioError
from .grid import read_asc

_TOP_KEYS = {"name", "description", "terrain", "start", "waypoints", "cas", "current",
             "max_time_s", "seed", "autopilot", "autopilot_priority", "reference_steps",
             "sensor_profile", "navigation", "plant", "design_model", "model_error", "sonar",
             "gnc", "nav", "nav_sensors", "faults", "origin"}
NAVIGATION_MODES = ("ideal", "ains")  # docs/navigation.md


def navigation_mode(doc: dict, gnc_yaml) -> str:
    """The navigation gnc flies a scenario's YAML map with (gnc's navigation_mode_for): its
    ``navigation`` key, its gnc block's navigation.mode, else ``gnc_yaml``'s navigation.mode,
    else ideal. An unreadable gnc.yaml counts as saying nothing (gnc itself refuses it)."""
    mode = doc.get("navigation") or ((doc.get("gnc") or {}).get("navigation") or {}).get("mode")
    if mode is None:
        try:
            gnc = yaml.safe_load(Path(gnc_yaml).read_text()) or {}
            mode = (gnc.get("navigation") or {}).get("mode")
        except Exception:  # noqa: BLE001
            mode = None
    return mode or "ideal"
AUTOPILOTS = ("lq_rudder", "lq_torque_alloc", "lq_integral_roll", "feedback_linearization")
PRIORITIES = ("roll", "pitch_yaw")
SENSOR_PROFILES = ("config", "ideal", "mild", "fls", "realistic")  # sensors/src/sonar_config.cpp


@dataclass
class Start:
    north_m: float = 0.0
    east_m: float = 0.0
    depth_m: float = 0.0
    heading_rad: float = 0.0
    speed_mps: float = 0.0
    launch_error_sigma_m: float = 0.0  # the plant starts this far off the plan (seeded)


@dataclass
class Waypoint:
    north_m: float
    east_m: float
    altitude_m: float  # altitude reference of the leg that ends here


#: The CAS keys a scenario's ``cas`` block may set (thesis table 11.1) and their ranges: those
#: of common/config/include/auvsil/config/cas_limits.hpp, which the C++ loader and the CAS use
#: (test/python/test_cpp_python_parity.py holds the two sides to the same refusals).
CAS_KEY_RANGES = {
    "critical_distance_m": (0.0, 50.0),
    "min_surface_distance_m": (0.0, 200.0),
    "reflexive_backtrack_m": (0.0, 500.0),
    "reflexive_climb_m": (0.0, 500.0),
    "edge_distance_m": (1.0, 50.0),
}


def _cas_yaml_defaults() -> dict:
    """Table 11.1's values as the CAS starts from them: config/cas/cas.yaml (or
    $AUVSIL_CONFIG_DIR/cas/cas.yaml), the one place they are written."""
    import os

    base = os.environ.get("AUVSIL_CONFIG_DIR") or Path(__file__).resolve().parents[2] / "config"
    return dict(_read_cas_yaml(str(Path(base) / "cas" / "cas.yaml")))


@functools.lru_cache(maxsize=8)
def _read_cas_yaml(name: str) -> tuple:
    path = Path(name)
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as e:
        raise ScenarioError(f"{path}: the CAS defaults cannot be read: {e}") from None
    data = data.get("cas", data) if isinstance(data, dict) else {}
    out = {}
    for k in ("enabled", *CAS_KEY_RANGES):
        v = data.get(k) if isinstance(data, dict) else None
        ok = isinstance(v, bool) if k == "enabled" else (
            isinstance(v, (int, float)) and not isinstance(v, bool))
        if not ok:
            raise ScenarioError(f"{path}: {k}: missing or not a "
                                f"{'boolean' if k == 'enabled' else 'number'}")
        out[k] = v if k == "enabled" else float(v)
    return tuple(out.items())


@dataclass
class Cas:
    """Table 11.1's CAS parameters: config/cas/cas.yaml's values, then the scenario's."""

    enabled: bool
    critical_distance_m: float
    min_surface_distance_m: float
    reflexive_backtrack_m: float
    reflexive_climb_m: float
    edge_distance_m: float

    @classmethod
    def from_cas_yaml(cls) -> Cas:
        return cls(**_cas_yaml_defaults())


@dataclass
class Terrain:
    bottom: Path | None = None      # absolute path of the bottom grid (None with a generator only)
    ice: Path | None = None         # absolute path of the ice-underside grid
    generator: dict | None = None   # generator block (expanded to files by auvsil.terrain)


@dataclass
class Scenario:
    file: Path
    name: str
    terrain: Terrain
    start: Start
    waypoints: list[Waypoint]
    cas: Cas = field(default_factory=Cas.from_cas_yaml)
    current_north_mps: float = 0.0
    current_east_mps: float = 0.0
    max_time_s: float = 600.0
    seed: int = 1
    autopilot: str = "lq_torque_alloc"
    autopilot_priority: str = "roll"
    sensor_profile: str = "config"
    navigation: str | None = None  # ideal | ains; None: gnc.yaml's navigation.mode
    # Plant model error against gnc's design model: (fraction, seed), or None.
    model_error: tuple[float, int] | None = None
    reference_steps: list[dict] = field(default_factory=list)
    raw: dict = field(default_factory=dict)
    origin: tuple[float, float] | None = None  # (lat_deg, lon_deg) of north_m = east_m = 0

    @property
    def dir(self) -> Path:
        return self.file.parent


class _Node:
    """Checked getters over a YAML map, naming file and key in errors."""

    def __init__(self, data, file, where):
        self.d, self.file, self.where = data, file, where

    def err(self, key, msg):
        key = f"{self.where}.{key}" if self.where else key
        return ScenarioError(f"{self.file}: {key}: {msg}")

    def only(self, allowed):
        extra = sorted(set(self.d) - set(allowed))
        if extra:
            raise self.err(extra[0], f"unknown key (allowed: {', '.join(sorted(allowed))})")

    def has(self, key):
        return key in self.d and self.d[key] is not None

    def number(self, key, lo, hi, default=None):
        if not self.has(key):
            if default is None:
                raise self.err(key, f"missing (a number in [{lo:g}, {hi:g}])")
            return float(default)
        v = self.d[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.err(key, f"{v!r} is not a number (allowed [{lo:g}, {hi:g}])")
        if not lo <= v <= hi:
            raise self.err(key, f"{v:g} out of range [{lo:g}, {hi:g}]")
        return float(v)

    def integer(self, key, lo, hi, default):
        if not self.has(key):
            return default
        v = self.d[key]
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise self.err(key, f"{v!r} is not an integer in [{lo}, {hi}]")
        return int(v)

    def boolean(self, key, default):
        if not self.has(key):
            return default
        v = self.d[key]
        if not isinstance(v, bool):
            raise self.err(key, f"{v!r} is not true or false")
        return v

    def choice(self, key, default, choices):
        if not self.has(key):
            return default
        v = self.d[key]
        if v not in choices:
            raise self.err(key, f"{v!r} is not one of {', '.join(choices)}")
        return v

    def child(self, key, required=True):
        if not self.has(key):
            if required:
                raise self.err(key, "missing (a map)")
            return None
        v = self.d[key]
        if not isinstance(v, dict):
            raise self.err(key, "must be a map")
        return _Node(v, self.file, f"{self.where}.{key}" if self.where else key)

    def path(self, key, base: Path) -> Path:
        v = self.d[key]
        if not isinstance(v, str):
            raise self.err(key, f"{v!r} is not a file path")
        p = Path(v)
        if not p.is_absolute():
            p = base / p
        p = Path(_normpath(p))
        if not p.exists():
            raise self.err(key, f"file {p} does not exist")
        return p


def _normpath(p: Path) -> str:
    import os

    return os.path.normpath(str(p))


def parse_scenario(data: dict, file: Path) -> Scenario:
    """Validate a scenario mapping as if read from ``file`` (paths relative to its folder)."""
    file = Path(_normpath(Path(file).absolute()))
    if not isinstance(data, dict):
        raise ScenarioError(f"{file}: a scenario must be a YAML map")
    top = _Node(data, file, "")
    top.only(_TOP_KEYS)
    name = data.get("name") or file.stem
    if not isinstance(name, str):
        raise top.err("name", "must be a string")
    t = top.child("terrain")
    t.only({"bottom", "ice", "generator", "interpolation", "outside"})
    terrain = Terrain()
    if t.has("generator"):
        if not isinstance(t.d["generator"], dict):
            raise t.err("generator", "must be a map")
        terrain.generator = copy.deepcopy(t.d["generator"])
        if t.has("bottom"):
            terrain.bottom = t.path("bottom", file.parent)
    else:
        if not t.has("bottom"):
            raise t.err("bottom", "missing (an .asc file, or give a generator block)")
        terrain.bottom = t.path("bottom", file.parent)
    if t.has("ice"):
        terrain.ice = t.path("ice", file.parent)

    origin = _origin(top)
    s = top.child("start")
    s.only({"north_m", "east_m", "depth_m", "heading_deg", "speed_mps", "lat_deg", "lon_deg",
            "launch_error_sigma_m"})
    north, east = _position(s, origin)
    start = Start(north, east,
                  s.number("depth_m", 0.0, 1000.0),
                  math.radians(s.number("heading_deg", -360.0, 360.0, 0.0)),
                  s.number("speed_mps", 0.0, 3.0, 0.0),
                  s.number("launch_error_sigma_m", 0.0, 50.0, 0.0))

    wps = []
    raw_wps = data.get("waypoints") or []
    if not isinstance(raw_wps, list):
        raise top.err("waypoints", "must be a list")
    for i, w in enumerate(raw_wps):
        if not isinstance(w, dict):
            raise top.err(f"waypoints[{i}]", "must be a map")
        n = _Node(w, file, f"waypoints[{i}]")
        n.only({"north_m", "east_m", "altitude_m", "lat_deg", "lon_deg"})
        wps.append(Waypoint(*_position(n, origin), n.number("altitude_m", 1.0, 200.0)))
    if not wps and not top.has("reference_steps"):
        raise top.err("waypoints", "a mission needs at least one waypoint")

    cas = Cas.from_cas_yaml()
    c = top.child("cas", required=False)
    if c is not None:
        c.only({"enabled", *CAS_KEY_RANGES})
        cas = Cas(c.boolean("enabled", True),
                  **{k: c.number(k, lo, hi, getattr(cas, k))
                     for k, (lo, hi) in CAS_KEY_RANGES.items()})
    cn = ce = 0.0
    cur = top.child("current", required=False)
    if cur is not None:
        for k in ("model", "time_constant_s", "sigma_mps"):
            if k in cur.d:
                raise cur.err(k, "the scenario's current is constant (north_mps, east_mps); a "
                                 "Gauss-Markov current is set by the vehicle's current block, in "
                                 "a scenario as plant: {current: {time_constant_s: .., "
                                 "sigma_mps: ..}}")
        cur.only({"north_mps", "east_mps"})
        cn = cur.number("north_mps", -3.0, 3.0, 0.0)
        ce = cur.number("east_mps", -3.0, 3.0, 0.0)
    if top.has("nav_sensors") and not isinstance(data["nav_sensors"], dict):
        raise top.err("nav_sensors", "must be a map (keys of sensors/navigation.yaml)")
    steps = []
    if top.has("reference_steps"):
        if not isinstance(data["reference_steps"], list):
            raise top.err("reference_steps", "must be a list")
        for i, st in enumerate(data["reference_steps"]):
            n = _Node(st if isinstance(st, dict) else {}, file, f"reference_steps[{i}]")
            n.only({"t_s", "yaw_deg", "pitch_deg", "roll_deg"})
            steps.append({"t_s": n.number("t_s", 0.0, 1e6),
                          "yaw_rad": math.radians(n.number("yaw_deg", -720.0, 720.0, 0.0)),
                          "pitch_rad": math.radians(n.number("pitch_deg", -60.0, 60.0, 0.0)),
                          "roll_rad": math.radians(n.number("roll_deg", -90.0, 90.0, 0.0))})
    model_error = None
    if top.has("model_error"):
        me = top.child("model_error")
        me.only({"fraction", "seed"})
        if not me.has("fraction"):
            raise me.err("fraction", "missing")
        seed = top.integer("seed", 0, 1 << 53, 1)
        model_error = (me.number("fraction", 0.0, 0.5), me.integer("seed", 0, 1 << 53, seed))
    return Scenario(
        file=file, name=name, terrain=terrain, start=start, waypoints=wps, cas=cas,
        current_north_mps=cn, current_east_mps=ce,
        max_time_s=top.number("max_time_s", 1.0, 1e6, 600.0),
        seed=top.integer("seed", 0, 1 << 53, 1),
        autopilot=top.choice("autopilot", "lq_torque_alloc", AUTOPILOTS),
        autopilot_priority=top.choice("autopilot_priority", "roll", PRIORITIES),
        sensor_profile=top.choice("sensor_profile", "config", SENSOR_PROFILES),
        navigation=(top.choice("navigation", "ideal", NAVIGATION_MODES)
                    if top.has("navigation") else None),
        reference_steps=steps, raw=copy.deepcopy(data), origin=origin, model_error=model_error)


def _origin(top: _Node) -> tuple[float, float] | None:
    """The scenario's ``origin`` (lat_deg, lon_deg): the geographic position of north_m =
    east_m = 0 in the local frame of auvsil.charts.LocalFrame."""
    o = top.child("origin", required=False)
    if o is None:
        return None
    o.only({"lat_deg", "lon_deg"})
    return o.number("lat_deg", -85.0, 85.0), o.number("lon_deg", -180.0, 360.0)


def _position(n: _Node, origin) -> tuple[float, float]:
    """north_m, east_m of a start or waypoint given in metres or as lat_deg/lon_deg."""
    geo = n.has("lat_deg") or n.has("lon_deg")
    if not geo:
        return n.number("north_m", -1e6, 1e6), n.number("east_m", -1e6, 1e6)
    for k in ("north_m", "east_m"):
        if n.has(k):
            raise n.err(k, "give north_m/east_m or lat_deg/lon_deg, not both")
    if origin is None:
        raise n.err("lat_deg", "a geographic position needs the scenario's origin "
                               "(origin: {lat_deg: .., lon_deg: ..})")
    lat, lon = n.number("lat_deg", -85.0, 85.0), n.number("lon_deg", -180.0, 360.0)
    from .charts import LocalFrame

    north, east = LocalFrame(*origin).to_local(lat, lon)
    north, east = float(north), float(east)
    if not (abs(north) <= 1e6 and abs(east) <= 1e6):
        raise n.err("lat_deg", f"{lat:g}, {lon:g} lies more than 1000 km from the origin")
    return north, east


def load_scenario(path) -> Scenario:
    path = Path(path)
    try:
        if path.is_dir():
            raise ScenarioError(f"{path}: scenario file is a directory, not a file")
        if path.exists() and not path.is_file():
            raise ScenarioError(f"{path}: scenario file is not a regular file")
        text = path.read_text()
    except OSError as e:
        raise ScenarioError(f"{path}: scenario file cannot be read: {e.strerror}") from e
    except UnicodeDecodeError as e:
        raise ScenarioError(f"{path}: scenario file is not UTF-8 text ({e.reason} at byte "
                            f"{e.start})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ScenarioError(f"{path}: not valid YAML: {e}") from e
    except (ValueError, RecursionError) as e:  # e.g. an impossible date, absurd nesting
        raise ScenarioError(f"{path}: not a usable YAML document: {e}") from None
    return parse_scenario(data, path)


def expand_generator(generator: dict, out_dir, seed: int) -> dict:
    """Write the terrain of a ``generator`` block to .asc files with ``auvsil.terrain``.

    Returns {"bottom": Path, "ice": Path | None}.
    """
    try:
        from . import terrain
    except ImportError as e:
        raise ScenarioError("terrain generator block given but auvsil.terrain is missing") from e
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    fn = getattr(terrain, "generate_files", None)
    if fn is None:
        raise ScenarioError("auvsil.terrain has no generate_files(generator, out_dir, seed)")
    res = fn(generator, out_dir, seed)
    if isinstance(res, dict):
        return {"bottom": Path(res["bottom"]), "ice": Path(res["ice"]) if res.get("ice") else None}
    if isinstance(res, (tuple, list)):
        return {"bottom": Path(res[0]), "ice": Path(res[1]) if len(res) > 1 and res[1] else None}
    return {"bottom": Path(res), "ice": None}


# ---------------------------------------------------------------------------
# Geographic scenarios: resolved to metres for the nodes, missions from CSV


def is_geographic(data) -> bool:
    """True when a scenario mapping gives a start or waypoint in lat_deg/lon_deg."""
    if not isinstance(data, dict):
        return False
    items = [data.get("start")] + list(data.get("waypoints") or [])
    return any(isinstance(i, dict) and ("lat_deg" in i or "lon_deg" in i) for i in items)


def resolve_scenario(path, out) -> Path:
    """Writes the scenario at ``path`` as the C++ nodes read it: lat_deg/lon_deg replaced by
    north_m/east_m (millimetres, auvsil.charts.LocalFrame of the scenario's origin, which
    stays in the file) and file paths made absolute, so the copy may live anywhere (the run
    folder). Returns ``out``."""
    sc = load_scenario(path)
    data = copy.deepcopy(sc.raw)
    start = data["start"]
    for k in ("lat_deg", "lon_deg"):
        start.pop(k, None)
    start["north_m"], start["east_m"] = round(sc.start.north_m, 3), round(sc.start.east_m, 3)
    for w, wp in zip(data.get("waypoints") or [], sc.waypoints, strict=True):
        for k in ("lat_deg", "lon_deg"):
            w.pop(k, None)
        w["north_m"], w["east_m"] = round(wp.north_m, 3), round(wp.east_m, 3)
    t = data["terrain"]
    for key, p in (("bottom", sc.terrain.bottom), ("ice", sc.terrain.ice)):
        if p is not None:
            t[key] = str(p)
    if "name" not in data:
        data["name"] = sc.name
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(f"# {sc.file} resolved to metres by python -m auvsil.scenario resolve\n"
                   + yaml.safe_dump(data, sort_keys=False))
    return out


_CSV_COLUMNS = {"lat": ("lat", "lat_deg", "latitude"), "lon": ("lon", "lon_deg", "longitude"),
                "alt": ("alt", "altitude", "altitude_m", "alt_m"),
                "depth": ("depth", "depth_m")}


def mission_from_csv(path, bottom=None, origin=None) -> list[dict]:
    """Scenario waypoints (lat_deg, lon_deg, altitude_m) of a plain CSV mission with a header
    of lat, lon and altitude (metres above the bottom), or lat, lon and depth (metres below
    the surface: converted to an altitude over ``bottom``, an .asc grid in the frame of
    ``origin``). Raises ScenarioError naming the file, the line and the column."""
    import csv

    path = Path(path)
    lines = _mission_lines(path)
    rows = list(csv.reader(text for _n, text in lines))
    if len(rows) < 2:
        raise ScenarioError(f"{path}: a mission needs a header line and at least one waypoint")
    head = [h.strip().lower() for h in rows[0]]
    col = {k: next((i for i, h in enumerate(head) if h in names), None)
           for k, names in _CSV_COLUMNS.items()}
    first = lines[0][0]
    for k in ("lat", "lon"):
        if col[k] is None:
            raise ScenarioError(f"{path}:{first}: no {k} column (one of "
                                f"{', '.join(_CSV_COLUMNS[k])})")
    if (col["alt"] is None) == (col["depth"] is None):
        raise ScenarioError(f"{path}:{first}: give one of an altitude column (altitude_m: above "
                            "the bottom) or a depth column (depth_m)")
    kind = "altitude" if col["depth"] is None else "depth"
    items = []
    for (lineno, _t), r in zip(lines[1:], rows[1:], strict=True):
        try:
            vals = (float(r[col["lat"]]), float(r[col["lon"]]),
                    float(r[col["alt"] if kind == "altitude" else col["depth"]]))
        except (ValueError, IndexError):
            raise ScenarioError(f"{path}:{lineno}: not a number in the lat, lon or "
                                f"altitude/depth column: {r}") from None
        items.append((lineno, *vals, kind))
    return _mission_waypoints(path, items, bottom, origin)


def mission_from_wpl(path, bottom=None, origin=None) -> list[dict]:
    """Scenario waypoints of a Mission Planner / QGroundControl ``QGC WPL 110`` file (tab-
    separated: index, current, frame, command, param1..4, lat, lon, alt, autocontinue), read as
    ArduSub reads it: line index 0 is the home position and is skipped; only NAV_WAYPOINT
    (command 16) is taken; frame 10 (MAV_FRAME_GLOBAL_TERRAIN_ALT) gives the altitude above the
    bottom; frames 0 and 3 (global, relative to home at the surface) give a negative altitude,
    i.e. a depth (converted over ``bottom``). Anything else is refused, naming the line."""
    path = Path(path)
    lines = _mission_lines(path)
    if not lines or not lines[0][1].strip().startswith("QGC WPL"):
        raise ScenarioError(f"{path}:1: not a QGC WPL mission (first line 'QGC WPL 110')")
    items = []
    for lineno, text in lines[1:]:
        f = text.split()
        try:
            if len(f) != 12:
                raise ValueError
            index, frame, command = int(f[0]), int(f[2]), int(f[3])
            lat, lon, alt = float(f[8]), float(f[9]), float(f[10])
        except ValueError:
            raise ScenarioError(f"{path}:{lineno}: a QGC WPL item has 12 fields (index current "
                                "frame command p1 p2 p3 p4 lat lon alt autocontinue)") from None
        if index == 0:
            continue  # home
        if command != 16:
            raise ScenarioError(f"{path}:{lineno}: command {command} is not NAV_WAYPOINT (16), "
                                "the only item a scenario holds")
        if frame == 10:
            items.append((lineno, lat, lon, alt, "altitude"))
        elif frame in (0, 3):
            if alt > 0:
                raise ScenarioError(f"{path}:{lineno}: alt {alt:g} m is above the surface (a "
                                    "depth is a negative alt in frames 0 and 3)")
            items.append((lineno, lat, lon, -alt, "depth"))
        else:
            raise ScenarioError(f"{path}:{lineno}: frame {frame} not read (0 or 3: depth as a "
                                "negative alt; 10: altitude above the bottom)")
    if not items:
        raise ScenarioError(f"{path}: no NAV_WAYPOINT items after the home line")
    return _mission_waypoints(path, items, bottom, origin)


def read_mission(path, bottom=None, origin=None) -> list[dict]:
    """A QGC WPL mission (by its first line) or a plain CSV mission."""
    lines = _mission_lines(Path(path))
    if lines and lines[0][1].strip().startswith("QGC WPL"):
        return mission_from_wpl(path, bottom, origin)
    return mission_from_csv(path, bottom, origin)


def _mission_lines(path: Path) -> list[tuple[int, str]]:
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{path}: cannot be read: {e}") from None
    return [(i, ln) for i, ln in enumerate(text.splitlines(), 1)
            if ln.strip() and not ln.lstrip().startswith("#")]


def _mission_waypoints(path: Path, items, bottom, origin) -> list[dict]:
    """(lineno, lat, lon, value, "altitude" | "depth") items as scenario waypoints."""
    grid = frame = None
    if any(kind == "depth" for *_v, kind in items):
        if bottom is None or origin is None:
            raise ScenarioError(f"{path}: depth: converting depths to the altitudes a waypoint "
                                "holds needs the bottom grid and the origin (--bottom FILE "
                                "--origin LAT,LON)")
        from .charts import LocalFrame

        grid, frame = read_asc(bottom), LocalFrame(*origin)
    out = []
    for lineno, lat, lon, v, kind in items:
        if not (math.isfinite(lat) and math.isfinite(lon) and math.isfinite(v)):
            raise ScenarioError(f"{path}:{lineno}: a value is not finite")
        if not (-85.0 <= lat <= 85.0 and -180.0 <= lon <= 360.0):
            raise ScenarioError(f"{path}:{lineno}: lat {lat:g}, lon {lon:g} out of range")
        z = None
        if kind == "depth":
            n, e = frame.to_local(lat, lon)
            z = float(grid.sample(float(n), float(e)))
            if not math.isfinite(z):
                raise ScenarioError(f"{path}:{lineno}: waypoint outside the bottom grid {bottom}")
            alt = -z - v
        else:
            alt = v
        if not 1.0 <= alt <= 200.0:
            raise ScenarioError(f"{path}:{lineno}: altitude {alt:.1f} m outside [1, 200] m"
                                + (f" (depth {v:g} m over a bottom at {-z:.1f} m)"
                                   if z is not None else ""))
        out.append({"lat_deg": lat, "lon_deg": lon, "altitude_m": round(alt, 2)})
    return out


def main(argv=None) -> int:
    import argparse
    import sys

    ap = argparse.ArgumentParser(prog="python -m auvsil.scenario",
                                 description="Scenario tools: check, resolve geographic "
                                             "positions to metres, import CSV missions.")
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("check", help="validate a scenario (as the nodes do)")
    c.add_argument("scenario")
    r = sub.add_parser("resolve", help="write the scenario in metres (lat_deg/lon_deg -> "
                                       "north_m/east_m, absolute paths) for the nodes")
    r.add_argument("scenario")
    r.add_argument("--out", required=True, help="the resolved scenario file")
    m = sub.add_parser("mission", aliases=["mission-csv"],
                       help="scenario waypoints (YAML) of a mission: a CSV of lat, lon and "
                            "altitude_m or depth_m, or a QGC WPL 110 file (Mission Planner)")
    m.add_argument("csv", help="the mission file")
    m.add_argument("--bottom", help="bottom .asc grid (needed for a depth column)")
    m.add_argument("--origin", help="LAT,LON of the grid's local frame (with --bottom)")
    a = ap.parse_args(argv)
    try:
        if a.cmd == "check":
            sc = load_scenario(a.scenario)
            print(f"{sc.file}: ok ({len(sc.waypoints)} waypoints"
                  + (f", origin {sc.origin[0]:g}, {sc.origin[1]:g}" if sc.origin else "") + ")")
        elif a.cmd == "resolve":
            print(resolve_scenario(a.scenario, a.out))
        else:
            origin = None
            if a.origin:
                try:
                    lat, lon = (float(v) for v in a.origin.split(","))
                except ValueError:
                    raise ScenarioError(f"--origin {a.origin!r}: give LAT,LON") from None
                origin = (lat, lon)
            wps = read_mission(a.csv, a.bottom, origin)
            print(yaml.safe_dump({"waypoints": wps}, sort_keys=False), end="")
    except ScenarioError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
