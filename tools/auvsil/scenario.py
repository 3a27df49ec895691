"""Scenario YAML loader (DESIGN.md "Scenario YAML") and an ESRI ASCII grid reader.

``load_scenario(path)`` validates like the C++ loader (common/config/src/scenario.cpp):
the same keys, defaults and ranges; degrees converted once (``heading_rad``);
terrain paths resolved relative to the scenario file. A bad value raises
``ScenarioError`` naming the file, the key and the allowed range.

``read_asc(path)`` reads an ESRI ASCII grid (``.asc``): elevation positive up,
``xllcorner`` = east, ``yllcorner`` = north, first data row northernmost, values
at cell centres, NODATA -> NaN (for an ice grid: open water).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml


class ScenarioError(ValueError):
    """A scenario or grid file is missing or invalid; the message names file and key."""


_TOP_KEYS = {"name", "description", "terrain", "start", "waypoints", "cas", "current",
             "max_time_s", "seed", "autopilot", "autopilot_priority", "reference_steps",
             "sensor_profile", "plant", "sonar", "gnc", "nav", "faults"}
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


@dataclass
class Waypoint:
    north_m: float
    east_m: float
    altitude_m: float  # altitude reference of the leg that ends here


@dataclass
class Cas:  # thesis table 11.1 defaults
    enabled: bool = True
    critical_distance_m: float = 10.0
    min_surface_distance_m: float = 15.0
    reflexive_backtrack_m: float = 30.0
    reflexive_climb_m: float = 30.0
    edge_distance_m: float = 20.0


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
    cas: Cas = field(default_factory=Cas)
    current_north_mps: float = 0.0
    current_east_mps: float = 0.0
    max_time_s: float = 600.0
    seed: int = 1
    autopilot: str = "lq_torque_alloc"
    autopilot_priority: str = "roll"
    sensor_profile: str = "config"
    reference_steps: list[dict] = field(default_factory=list)
    raw: dict = field(default_factory=dict)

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

    s = top.child("start")
    s.only({"north_m", "east_m", "depth_m", "heading_deg", "speed_mps"})
    start = Start(s.number("north_m", -1e6, 1e6), s.number("east_m", -1e6, 1e6),
                  s.number("depth_m", 0.0, 1000.0),
                  math.radians(s.number("heading_deg", -360.0, 360.0, 0.0)),
                  s.number("speed_mps", 0.0, 3.0, 0.0))

    wps = []
    raw_wps = data.get("waypoints") or []
    if not isinstance(raw_wps, list):
        raise top.err("waypoints", "must be a list")
    for i, w in enumerate(raw_wps):
        if not isinstance(w, dict):
            raise top.err(f"waypoints[{i}]", "must be a map")
        n = _Node(w, file, f"waypoints[{i}]")
        n.only({"north_m", "east_m", "altitude_m"})
        wps.append(Waypoint(n.number("north_m", -1e6, 1e6), n.number("east_m", -1e6, 1e6),
                            n.number("altitude_m", 1.0, 200.0)))
    if not wps and not top.has("reference_steps"):
        raise top.err("waypoints", "a mission needs at least one waypoint")

    cas = Cas()
    c = top.child("cas", required=False)
    if c is not None:
        c.only({"enabled", "critical_distance_m", "min_surface_distance_m",
                "reflexive_backtrack_m", "reflexive_climb_m", "edge_distance_m"})
        cas = Cas(c.boolean("enabled", True), c.number("critical_distance_m", 0.0, 50.0, 10.0),
                  c.number("min_surface_distance_m", 0.0, 200.0, 15.0),
                  c.number("reflexive_backtrack_m", 0.0, 500.0, 30.0),
                  c.number("reflexive_climb_m", 0.0, 500.0, 30.0),
                  c.number("edge_distance_m", 1.0, 50.0, 20.0))
    cn = ce = 0.0
    cur = top.child("current", required=False)
    if cur is not None:
        cur.only({"north_mps", "east_mps", "model", "time_constant_s", "sigma_mps"})
        cn = cur.number("north_mps", -3.0, 3.0, 0.0)
        ce = cur.number("east_mps", -3.0, 3.0, 0.0)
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
    return Scenario(
        file=file, name=name, terrain=terrain, start=start, waypoints=wps, cas=cas,
        current_north_mps=cn, current_east_mps=ce,
        max_time_s=top.number("max_time_s", 1.0, 1e6, 600.0),
        seed=top.integer("seed", 0, 1 << 53, 1),
        autopilot=top.choice("autopilot", "lq_torque_alloc", AUTOPILOTS),
        autopilot_priority=top.choice("autopilot_priority", "roll", PRIORITIES),
        sensor_profile=top.choice("sensor_profile", "config", SENSOR_PROFILES),
        reference_steps=steps, raw=copy.deepcopy(data))


def load_scenario(path) -> Scenario:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise ScenarioError(f"{path}: scenario file cannot be read: {e.strerror}") from e
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ScenarioError(f"{path}: not valid YAML: {e}") from e
    return parse_scenario(data, path)


# ---------------------------------------------------------------------------
# ESRI ASCII grids


@dataclass
class Grid:
    """A grid of samples at cell centres; ``z[i, j]`` at (north[i], east[j]), row 0 northernmost."""

    z: np.ndarray        # (nrows, ncols) elevation [m], positive up; NaN = NODATA
    north: np.ndarray    # (nrows,) cell-centre north [m], decreasing
    east: np.ndarray     # (ncols,) cell-centre east [m], increasing
    cellsize: float
    path: Path | None = None

    @property
    def extent(self):
        """(east_min, east_max, north_min, north_max) of the cell edges, for imshow."""
        h = self.cellsize / 2
        return (self.east[0] - h, self.east[-1] + h, self.north[-1] - h, self.north[0] + h)

    def sample(self, north_m, east_m) -> np.ndarray:
        """Bilinear interpolation at points; NaN outside the grid or next to NODATA."""
        north_m = np.asarray(north_m, float)
        east_m = np.asarray(east_m, float)
        fi = (self.north[0] - north_m) / self.cellsize  # fractional row
        fj = (east_m - self.east[0]) / self.cellsize
        nr, nc = self.z.shape
        inside = (fi >= 0) & (fi <= nr - 1) & (fj >= 0) & (fj <= nc - 1)
        i0 = np.clip(np.floor(fi).astype(int), 0, max(nr - 2, 0))
        j0 = np.clip(np.floor(fj).astype(int), 0, max(nc - 2, 0))
        i1 = np.minimum(i0 + 1, nr - 1)
        j1 = np.minimum(j0 + 1, nc - 1)
        a = np.clip(fi - i0, 0, 1)
        b = np.clip(fj - j0, 0, 1)
        z = self.z
        v = np.zeros(np.broadcast(a, b).shape)
        for w, zz in (((1 - a) * (1 - b), z[i0, j0]), ((1 - a) * b, z[i0, j1]),
                      (a * (1 - b), z[i1, j0]), (a * b, z[i1, j1])):
            v = v + np.where(w > 0, w * zz, 0.0)  # a corner of weight 0 may be NODATA
        return np.where(inside, v, np.nan)


def read_asc(path) -> Grid:
    path = Path(path)
    try:
        lines = path.read_text().split("\n")
    except OSError as e:
        raise ScenarioError(f"{path}: grid cannot be read: {e.strerror}") from e
    header: dict[str, float] = {}
    k = 0
    while k < len(lines):
        parts = lines[k].split()
        if not parts:
            k += 1
            continue
        key = parts[0].lower()
        if key[0].isalpha():
            if len(parts) != 2:
                raise ScenarioError(f"{path}: line {k + 1}: bad header line {lines[k]!r}")
            try:
                header[key] = float(parts[1])
            except ValueError as e:
                raise ScenarioError(f"{path}: line {k + 1}: {key} is not a number") from e
            k += 1
        else:
            break
    for req in ("ncols", "nrows", "cellsize"):
        if req not in header:
            raise ScenarioError(f"{path}: header lacks {req}")
    nc, nr, cs = int(header["ncols"]), int(header["nrows"]), header["cellsize"]
    if nc < 1 or nr < 1 or not cs > 0:
        raise ScenarioError(f"{path}: ncols, nrows must be >= 1 and cellsize > 0")
    try:
        vals = np.array(" ".join(lines[k:]).split(), dtype=float)
    except ValueError as e:
        raise ScenarioError(f"{path}: grid values are not all numbers") from e
    if vals.size != nc * nr:
        raise ScenarioError(f"{path}: {vals.size} values for {nrows_ncols(nr, nc)}")
    z = vals.reshape(nr, nc)
    if "nodata_value" in header:
        z = np.where(z == header["nodata_value"], np.nan, z)
    if "xllcorner" in header:
        e0 = header["xllcorner"] + cs / 2
    elif "xllcenter" in header:
        e0 = header["xllcenter"]
    else:
        raise ScenarioError(f"{path}: header lacks xllcorner")
    if "yllcorner" in header:
        n0 = header["yllcorner"] + cs / 2
    elif "yllcenter" in header:
        n0 = header["yllcenter"]
    else:
        raise ScenarioError(f"{path}: header lacks yllcorner")
    east = e0 + cs * np.arange(nc)
    north = n0 + cs * np.arange(nr)[::-1]  # first row northernmost
    return Grid(z, north, east, cs, path)


def nrows_ncols(nr, nc) -> str:
    return f"{nr} rows x {nc} columns"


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
