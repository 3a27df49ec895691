"""Seeded terrain and ice generators for the thesis's scenario families (chapter 11).

Every generator returns a :class:`Grid` of elevations in metres, positive up,
on cell centres (docs/design.md "Terrain"); an ice grid holds the elevation of the
ice underside (-30 for a 30 m draft) and NaN for open water. ``auvsil.grid.write_asc``
writes the ESRI ASCII form the C++ parser (``common/world``) reads; the same
seed gives the same file byte for byte.

Families (thesis 11.1-11.6, table 11.1; the route runs north along east = 0):

* ``rugged``: rugged bottom with gradients over 60 deg and steep transitions;
  a steep ridge on the route at ~200 m, the highest peak at mid-route.
* ``rugged_islet``: the same terrain raised so the highest peak breaks the
  surface: an islet in the middle of the route.
* ``extreme``: gradients over 75 deg, extreme transitions and a bank across
  the route that is too shallow to pass over (top shallower than the minimum
  depth) yet below the surface.
* ``vertical_obstacle``: flat bottom with a square block 200 m high whose top is
  close to the surface.
* ``level_ice``: level ice at 30 m draft over a rugged bottom whose peaks leave
  too small a gap to keep both distances.
* ``varying_ice``: the same bottom under undulating ice of varying draft.

Held-out families (``HELDOUT``, issue 14: terrain the CAS was never tuned on, flown by
``python -m auvsil.campaign``): ``seamount_field``, ``ridge_low``, ``ridge_high``,
``canyon``, ``wall_gap``, ``dead_end``, ``ice_keel_rising_bottom``, ``ice_leads``,
``pressure_ridges``. Each draws its geometry from ``numpy.random.default_rng(seed)`` within
the parameter ranges of its builder's docstring (given parameters must lie in them), comes
with its route, and is passable by the thesis's rules (``passable_mask``, ``route_passable``;
docs/terrain_families.md says why for each). The grids are 2.5-D (one bottom elevation and
one ice underside per cell): an overhanging bottom cannot be expressed.

CLI (regenerates the committed grids of config/scenarios/terrain)::

    python -m auvsil.terrain --help
    python -m auvsil.terrain all --out config/scenarios/terrain
    python -m auvsil.terrain rugged --seed 3 --out /tmp/t
    python -m auvsil.terrain check config/scenarios/terrain/rugged_terrain_bottom.asc
    python -m auvsil.terrain import chart.nc --origin 48.5,-123.3 --out DIR   # auvsil.charts

``generate_files(generator, out_dir, seed)`` expands a scenario's
``terrain.generator`` block (``family`` plus the family's keyword arguments,
optional ``obstacles`` list) into files, for auvsil.scenario/auvsil.sweep.
"""

from __future__ import annotations

import argparse
import functools
import inspect
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .grid import Grid, read_asc, write_asc

# ---- building blocks -------------------------------------------------------------


def _empty(extent, cell_m):
    n0, n1, e0, e1 = extent
    nr = int(round((n1 - n0) / cell_m)) + 1
    nc = int(round((e1 - e0) / cell_m)) + 1
    if nr * nc > 4_000_000:
        raise ValueError("grid too large (> 4 M cells)")
    return Grid(np.zeros((nr, nc)), float(cell_m), float(n0), float(e0))


def _smooth_noise(rng, shape, amplitude, octaves=4):
    """Seeded value noise: sum of bilinearly upsampled random lattices, zero mean."""
    nr, nc = shape
    out = np.zeros(shape)
    for o in range(octaves):
        step = max(2, 2 ** (octaves - o + 1))
        lr, lc = nr // step + 2, nc // step + 2
        lat = rng.standard_normal((lr, lc))
        y = np.arange(nr) / step
        x = np.arange(nc) / step
        y0, x0 = np.floor(y).astype(int), np.floor(x).astype(int)
        fy, fx = (y - y0)[:, None], (x - x0)[None, :]
        a = lat[y0][:, x0]
        b = lat[y0 + 1][:, x0]
        c = lat[y0][:, x0 + 1]
        d = lat[y0 + 1][:, x0 + 1]
        out += (a * (1 - fy) * (1 - fx) + b * fy * (1 - fx) + c * (1 - fy) * fx + d * fy * fx) / (
            2**o
        )
    out -= out.mean()
    return amplitude * out / max(np.abs(out).max(), 1e-9)


def _mesa(N, E, north, east, radius, height, sharpness=4.0, stretch=(1.0, 1.0), angle_deg=0.0):
    """A steep-sided hill: height * exp(-(r / radius)^sharpness), r in a rotated, stretched
    frame."""
    a = math.radians(angle_deg)
    dn, de = N - north, E - east
    u = (dn * math.cos(a) + de * math.sin(a)) / stretch[0]
    v = (-dn * math.sin(a) + de * math.cos(a)) / stretch[1]
    r = np.hypot(u, v) / radius
    return height * np.exp(-(r**sharpness))


def add_obstacles(grid: Grid, obstacles) -> Grid:
    """Adds obstacles: dicts with north_m, east_m, radius_m, height_m and optional
    shape (mesa | cone | cylinder), sharpness; used by sweeps."""
    N, E = grid.mesh()
    z = grid.z.copy()
    for ob in obstacles or []:
        n, e = float(ob["north_m"]), float(ob.get("east_m", 0.0))
        r, h = float(ob.get("radius_m", 20.0)), float(ob.get("height_m", 40.0))
        shape = ob.get("shape", "mesa")
        d = np.hypot(N - n, E - e)
        if shape == "cone":
            bump = h * np.clip(1.0 - d / r, 0.0, None)
        elif shape == "cylinder":
            bump = np.where(d <= r, h, 0.0)
        elif shape == "mesa":
            bump = h * np.exp(-((d / r) ** float(ob.get("sharpness", 4.0))))
        else:
            raise ValueError(f"unknown obstacle shape {shape!r} (mesa | cone | cylinder)")
        z = z + bump
    return Grid(z, grid.cell_m, grid.south_m, grid.west_m)


# ---- the families (thesis chapter 11) ----------------------------------------------

DEFAULT_EXTENT = (-150.0, 850.0, -350.0, 350.0)  # north min, max, east min, max [m]


def rugged(
    seed: int = 1,
    cell_m: float = 10.0,
    extent=DEFAULT_EXTENT,
    base_depth_m: float = 130.0,
    raise_m: float = 0.0,
) -> Grid:
    """Thesis 11.1: rugged terrain, gradients > 60 deg, steep gradient transitions.

    A steep ridge crosses the route at 200 m (50 m high), the highest peak stands
    on the route at mid-route (350 m, 75 m high); random steep hills and a
    terraced step elsewhere. raise_m lifts everything (11.2, the islet)."""
    rng = np.random.default_rng(seed)
    g = _empty(extent, cell_m)
    N, E = g.mesh()
    z = -base_depth_m + _smooth_noise(rng, N.shape, 8.0)
    # The ridge at 200 m: elongated across the route, steep faces.
    z += _mesa(
        N,
        E,
        200.0 + rng.uniform(-5, 5),
        rng.uniform(-10, 10),
        22.0,
        50.0,
        4.5,
        (1.0, 3.5),
        rng.uniform(-10, 10),
    )
    # The highest peak at mid-route.
    z += _mesa(N, E, 350.0, rng.uniform(-8, 8), 35.0, 75.0, 4.0)
    # Steep hills off and near the route.
    for _ in range(10):
        n = rng.uniform(extent[0] + 100, extent[1] - 50)
        e = rng.choice([-1.0, 1.0]) * rng.uniform(60.0, extent[3] - 40.0)
        z += _mesa(N, E, n, e, rng.uniform(15, 35), rng.uniform(25, 55), rng.uniform(3.5, 5.5))
    # A terraced step (steep transition) further along the route.
    z += (
        30.0
        / (1.0 + np.exp(-(N - 560.0) / 3.0))
        * (np.abs(E) < 200.0)
        * np.exp(-(((N - 560.0) / 90.0) ** 2))
    )
    return Grid(z + raise_m, g.cell_m, g.south_m, g.west_m)


def rugged_islet(
    seed: int = 1,
    cell_m: float = 10.0,
    extent=DEFAULT_EXTENT,
    base_depth_m: float = 130.0,
    peak_above_m: float = 12.0,
) -> Grid:
    """Thesis 11.2: the rugged terrain raised so the highest peak on the route breaks the
    surface by peak_above_m."""
    g = rugged(seed, cell_m, extent, base_depth_m)
    route = np.abs(g.mesh()[1]) < 60.0
    top = float(np.max(np.where(route, g.z, -np.inf)))
    return Grid(g.z + (peak_above_m - top), g.cell_m, g.south_m, g.west_m)


def extreme(
    seed: int = 1,
    cell_m: float = 10.0,
    extent=DEFAULT_EXTENT,
    base_depth_m: float = 150.0,
    bank_depth_m: float = 8.0,
) -> Grid:
    """Thesis 11.3: extremely rugged, gradients > 75 deg, extreme transitions, and a
    bank across the route at 380 m whose top (bank_depth_m) is too shallow to pass over."""
    rng = np.random.default_rng(seed)
    g = _empty(extent, cell_m)
    N, E = g.mesh()
    z = -base_depth_m + _smooth_noise(rng, N.shape, 15.0)
    # Pinnacles with near-vertical sides, on and beside the route.
    for n_along in (80.0, 150.0, 260.0, 540.0, 640.0):
        z += _mesa(
            N,
            E,
            n_along + rng.uniform(-10, 10),
            rng.uniform(-15, 15),
            rng.uniform(18, 25),
            rng.uniform(70, 90),
            8.0,
        )
    for _ in range(14):
        n = rng.uniform(extent[0] + 80, extent[1] - 40)
        e = rng.choice([-1.0, 1.0]) * rng.uniform(50.0, extent[3] - 30.0)
        z += _mesa(N, E, n, e, rng.uniform(12, 30), rng.uniform(40, 100), rng.uniform(6, 10))
    # The bank: an elongated steep-sided shoal, its flat top at -bank_depth_m.
    bank = _mesa(
        N, E, 380.0, rng.uniform(-20, 20), 45.0, 1.0, 8.0, (1.0, 2.6), rng.uniform(-15, 15)
    )
    floor = -base_depth_m - 40.0
    z = np.maximum(z, floor + bank * (floor * -1.0 - bank_depth_m))
    z = np.minimum(z, -bank_depth_m)  # the bank is the highest: nothing breaks the surface
    return Grid(z, g.cell_m, g.south_m, g.west_m)


def vertical_obstacle(
    seed: int = 1,
    cell_m: float = 10.0,
    extent=DEFAULT_EXTENT,
    base_depth_m: float = 210.0,
    height_m: float = 200.0,
    side_m: float = 120.0,
    center_north_m: float = 350.0,
    center_east_m: float = 0.0,
) -> Grid:
    """Thesis 11.4: flat bottom and a square block height_m high (vertical walls at the
    cell resolution), its top base_depth_m - height_m below the surface."""
    rng = np.random.default_rng(seed)
    g = _empty(extent, cell_m)
    N, E = g.mesh()
    z = -base_depth_m + _smooth_noise(rng, N.shape, 1.0)
    half = 0.5 * side_m
    block = (np.abs(N - center_north_m) <= half) & (np.abs(E - center_east_m) <= half)
    z = np.where(block, -base_depth_m + height_m, z)
    return Grid(z, g.cell_m, g.south_m, g.west_m)


def ice_bottom(
    seed: int = 1, cell_m: float = 10.0, extent=DEFAULT_EXTENT, base_depth_m: float = 110.0
) -> Grid:
    """Thesis 11.5/11.6 bottom: rugged, two peaks on the route (at 220 m and 480 m) that
    leave less than 35 m (15 m to ice + 20 m altitude) under 30 m ice."""
    rng = np.random.default_rng(seed)
    g = _empty(extent, cell_m)
    N, E = g.mesh()
    z = -base_depth_m + _smooth_noise(rng, N.shape, 6.0)
    z += _mesa(N, E, 220.0, rng.uniform(-10, 10), 40.0, 60.0, 4.0, (1.0, 1.6), rng.uniform(-20, 20))
    z += _mesa(N, E, 480.0, rng.uniform(-10, 10), 35.0, 55.0, 4.0, (1.0, 1.4), rng.uniform(-20, 20))
    for _ in range(8):
        n = rng.uniform(extent[0] + 100, extent[1] - 50)
        e = rng.choice([-1.0, 1.0]) * rng.uniform(90.0, extent[3] - 40.0)
        z += _mesa(N, E, n, e, rng.uniform(15, 30), rng.uniform(20, 45), rng.uniform(3, 6))
    return Grid(z, g.cell_m, g.south_m, g.west_m)


def level_ice(
    seed: int = 1, cell_m: float = 10.0, extent=DEFAULT_EXTENT, draft_m: float = 30.0
) -> Grid:
    """Thesis 11.5: level ice, underside at draft_m everywhere."""
    g = _empty(extent, cell_m)
    return Grid(np.full(g.z.shape, -draft_m), g.cell_m, g.south_m, g.west_m)


def varying_ice(
    seed: int = 1,
    cell_m: float = 10.0,
    extent=DEFAULT_EXTENT,
    mean_draft_m: float = 30.0,
    amplitude_m: float = 8.0,
    keels: int = 6,
    open_leads: bool = False,
) -> Grid:
    """Thesis 11.6: undulating ice of varying draft (mean +- amplitude, plus pressure-ridge
    keels)."""
    rng = np.random.default_rng(seed)
    g = _empty(extent, cell_m)
    N, E = g.mesh()
    draft = mean_draft_m + amplitude_m * (
        0.6 * np.sin(2 * np.pi * N / 260.0 + rng.uniform(0, 6.3))
        + 0.4 * np.sin(2 * np.pi * E / 340.0 + rng.uniform(0, 6.3))
    )
    draft += _smooth_noise(rng, N.shape, 0.3 * amplitude_m, octaves=3)
    for _ in range(keels):
        n, e = rng.uniform(extent[0], extent[1]), rng.uniform(extent[2], extent[3])
        draft += _mesa(
            N,
            E,
            n,
            e,
            rng.uniform(15, 30),
            rng.uniform(4, 10),
            2.0,
            (1.0, rng.uniform(2, 5)),
            rng.uniform(0, 180),
        )
    draft = np.clip(draft, 2.0, None)
    z = -draft
    if open_leads:
        lead = np.abs(E - rng.uniform(-100, 100) - 0.3 * (N - 350.0)) < 15.0
        z = np.where(lead, np.nan, z)
    return Grid(z, g.cell_m, g.south_m, g.west_m)


FAMILIES = {
    "rugged": rugged,
    "rugged_islet": rugged_islet,
    "extreme": extreme,
    "vertical_obstacle": vertical_obstacle,
    "level_ice": ice_bottom,  # bottom; ice from level_ice()
    "varying_ice": ice_bottom,  # bottom; ice from varying_ice()
    "flat": None,
}
ICE = {"level_ice": level_ice, "varying_ice": varying_ice}

# The committed grids: scenario name -> (family, seed).
COMMITTED = {
    "rugged_terrain": ("rugged", 11),
    "rugged_islet": ("rugged_islet", 11),
    "extreme_terrain": ("extreme", 23),
    "vertical_obstacle": ("vertical_obstacle", 5),
    "level_ice": ("level_ice", 31),
    "varying_ice": ("varying_ice", 31),
}


def flat(
    seed: int = 1, cell_m: float = 10.0, extent=DEFAULT_EXTENT, base_depth_m: float = 100.0
) -> Grid:
    g = _empty(extent, cell_m)
    return Grid(np.full(g.z.shape, -base_depth_m), g.cell_m, g.south_m, g.west_m)


FAMILIES["flat"] = flat


# ---- held-out families (issue 14) ----------------------------------------------------
#
# Terrain the CAS was never tuned on, for auvsil.campaign. Each family draws its geometry
# from a seeded numpy Generator within the ranges of its docstring (a parameter given
# explicitly, as a campaign's ``vary`` block does, must lie in that range), and every case
# is passable by the thesis's rules: there is a path from the start through the waypoints on
# which the vehicle stays at least the critical distance from bottom and ice while never
# shallower than the depth limit (surface or ice + min_surface_distance_m). docs/
# terrain_families.md says why for each family. The grids are 2.5-D (one bottom elevation
# and one ice underside per cell, the world model's form): an overhanging bottom cannot be
# expressed and is not faked.

#: The CAS geometry the held-out families are built against: thesis table 11.1 as
#: config/cas/cas.yaml holds it (a test checks) and the leg altitude of the campaigns.
DEPTH_LIMIT_M = 15.0  # min_surface_distance_m: depth limit below the surface or the ice
CRITICAL_M = 10.0  # critical_distance_m
LEG_ALTITUDE_M = 20.0  # altitude_m of every campaign waypoint
HULL_RADIUS_M = 0.375  # config/vehicle/hugin1000.yaml hull diameter / 2 (clearance capsule)
PASS_MARGIN_M = 2.0  # the least extra room a passable case leaves beyond the critical distance


@dataclass(frozen=True)
class HeldOutFamily:
    """A held-out family: its builder, parameter ranges, route and grid."""

    name: str
    build: Callable  # (rng, p, template Grid, N, E) -> (bottom z, ice z or None)
    ranges: dict  # parameter -> (lo, hi); integers where both bounds are ints
    route: tuple  # ((north, east) of the start, then of each waypoint) [m]
    start_depth_m: float  # the campaign's start depth (at least the leg altitude above bottom)
    extent: tuple = (-150.0, 950.0, -400.0, 400.0)
    cell_m: float = 10.0
    blocks: bool = False  # has features that cannot be passed over (edge following needed)
    has_ice: bool = False

    @property
    def doc(self) -> str:
        return inspect.getdoc(self.build) or ""


def _along_across(N, E, north, east, angle_deg):
    """Coordinates in a frame whose axis is turned angle_deg from east towards north: along
    the axis, and across it (positive on the north side)."""
    a = math.radians(angle_deg)
    dn, de = N - north, E - east
    return de * math.cos(a) + dn * math.sin(a), dn * math.cos(a) - de * math.sin(a)


def _flank(dist, top, half_top, slope_deg):
    """Elevation of a flat-topped feature: top within half_top of its axis, falling at
    slope_deg beyond."""
    return top - np.clip(dist - half_top, 0.0, None) * math.tan(math.radians(slope_deg))


def _smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _draw_params(rng, ranges: dict, given: dict, family: str) -> dict:
    """Every parameter drawn in a fixed order (the same seed gives the same values whatever
    is given), then the given ones checked against their range and used."""
    unknown = sorted(set(given) - set(ranges))
    if unknown:
        raise ValueError(f"{family}: unknown parameter {unknown[0]!r} (one of "
                         f"{', '.join(ranges)}, cell_m, extent, obstacles)")
    p = {}
    for k, (lo, hi) in ranges.items():
        integer = isinstance(lo, int) and isinstance(hi, int)
        p[k] = int(rng.integers(lo, hi + 1)) if integer else float(rng.uniform(lo, hi))
        v = given.get(k)
        if v is None:
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or (integer and int(v) != v):
            kind = "an integer" if integer else "a number"
            raise ValueError(f"{family}: {k}: {v!r} is not {kind}")
        if not lo <= v <= hi:
            raise ValueError(f"{family}: {k}: {v:g} out of range [{lo:g}, {hi:g}]")
        p[k] = int(v) if integer else float(v)
    return p


SEAMOUNT_RADIUS_M = (30.0, 70.0)  # base radius of a seamount
ISLET_TOP_M = (-6.0, 15.0)  # elevation of an islet's top: 6 m deep to 15 m above the surface
LOW_SEAMOUNT_MIN_DEPTH_M = DEPTH_LIMIT_M + CRITICAL_M + 10.0  # 35 m: a low top is no shallower
ISLET_SPACING_M = 70.0  # least horizontal room between two islets' impassable footprints
ISLET_ROUTE_CLEARANCE_M = 60.0  # ... and between a footprint and the start or a waypoint


def _seamount_field(rng, p, g, N, E):
    """Seamounts on a plain: ``seamounts`` (4-9) of them, ``islets`` (1-3) of which break the
    depth limit (top 6 m deep to 15 m above the surface: edge following round them); the
    others keep their tops at least 35 m deep (depth limit + critical distance + 10 m: passed
    over). Plain at ``base_depth_m`` (100-150 m) +- 4 m; each seamount a steep-sided hill of
    base radius 30-70 m (sharpness 2.5-4), centred at north 120-620 m, east within 220 m of
    the route; the first islet within 40 m of the route line. Islets' impassable footprints
    (shallower than depth limit + critical distance + 2 m) keep 70 m between each other and
    60 m from the start and the waypoints, so a passage always exists. Route: north along
    east = 0 to 750 m."""
    base = -p["base_depth_m"]
    z = base + _smooth_noise(rng, N.shape, 4.0)
    block = -(DEPTH_LIMIT_M + CRITICAL_M + PASS_MARGIN_M)
    n_islets = min(p["islets"], p["seamounts"])
    feet = []  # (north, east, footprint radius) of the islets
    for k in range(p["seamounts"]):
        islet = k < n_islets
        for _ in range(1000):
            n = rng.uniform(120.0, 620.0)
            e = rng.uniform(-40.0, 40.0) if k == 0 else rng.uniform(-220.0, 220.0)
            r = rng.uniform(*SEAMOUNT_RADIUS_M)
            sharp = rng.uniform(2.5, 4.0)
            top = (rng.uniform(*ISLET_TOP_M) if islet
                   else rng.uniform(base + 15.0, -LOW_SEAMOUNT_MIN_DEPTH_M))
            h = top - base
            if not islet:
                break
            foot = r * math.log(h / (block - base)) ** (1.0 / sharp)
            if all(math.hypot(n - rn, e - re) - foot >= ISLET_ROUTE_CLEARANCE_M
                   for rn, re in _HELDOUT_ROUTES["seamount_field"]) and all(
                    math.hypot(n - fn, e - fe) - foot - ff >= ISLET_SPACING_M
                    for fn, fe, ff in feet):
                feet.append((n, e, foot))
                break
        else:
            raise RuntimeError("seamount_field: no room for an islet (cannot happen)")
        z = np.maximum(z, base + h * np.exp(-((np.hypot(N - n, E - e) / r) ** sharp)))
    return z, None


def _ridge_low(rng, p, g, N, E):
    """A ridge across the whole grid, low enough to pass over: its crest never shallower than
    ``crest_depth_m`` (35-60 m: the depth limit + the critical distance + at least 10 m), with
    saddles up to ``saddle_m`` (0-20 m) deeper along it. Axis through north
    ``ridge_north_m`` (300-450 m) on the route, turned ``angle_deg`` (-35..35 deg) from east;
    flat crest ``top_width_m`` (10-60 m) wide, flanks at ``flank_slope_deg`` (30-70 deg) down
    to a plain at ``base_depth_m`` (110-160 m) +- 3 m. Route: north along east = 0 to 750 m."""
    along, across = _along_across(N, E, p["ridge_north_m"], 0.0, p["angle_deg"])
    wave = rng.uniform(150.0, 400.0)
    crest = -p["crest_depth_m"] - p["saddle_m"] * 0.5 * (
        1.0 + np.sin(2 * np.pi * along / wave + rng.uniform(0, 2 * np.pi)))
    ridge = _flank(np.abs(across), crest, 0.5 * p["top_width_m"], p["flank_slope_deg"])
    return np.maximum(-p["base_depth_m"] + _smooth_noise(rng, N.shape, 3.0), ridge), None


def _ridge_high(rng, p, g, N, E):
    """A ridge across the route too shallow to pass over, with both ends inside the grid: crest
    elevation ``crest_m`` (-8..5 m: 8 m deep to 5 m above the surface, shallower than the depth
    limit), flat crest ``top_width_m`` (10-40 m), flanks and rounded ends at
    ``flank_slope_deg`` (40-75 deg), plain at ``base_depth_m`` (100-150 m) +- 3 m. Axis through
    north ``ridge_north_m`` (330-450 m), east 0, turned ``angle_deg`` (-30..30 deg) from east;
    it runs ``west_end_m`` (120-280 m) to the west and ``east_end_m`` (120-280 m) to the east
    along its axis, so one way round is shorter; the grid (east +-500 m) leaves more than
    150 m of plain beyond either end. Route: north along east = 0 to 800 m (one leg)."""
    along, across = _along_across(N, E, p["ridge_north_m"], 0.0, p["angle_deg"])
    t = np.clip(along, -p["west_end_m"], p["east_end_m"])
    d = np.hypot(along - t, across)
    ridge = _flank(d, p["crest_m"], 0.5 * p["top_width_m"], p["flank_slope_deg"])
    return np.maximum(-p["base_depth_m"] + _smooth_noise(rng, N.shape, 3.0), ridge), None


def _canyon(rng, p, g, N, E):
    """A plateau across the whole grid (top ``wall_top_m``, -8..5 m: impassable) cut by a
    straight canyon along the route: floor at ``floor_depth_m`` (90-140 m) +- 1.5 m, the same
    depth as the plain outside, walls at ``wall_slope_deg`` (60-80 deg), ``width_m`` (40-80 m)
    wide at the vehicle's depth (floor + the 20 m leg altitude), centred ``offset_m``
    (-5..5 m) east of the route. The plateau spans north ``canyon_south_m`` (150-250 m) to
    that + ``length_m`` (250-400 m). The vehicle on the route line at the leg altitude keeps
    (width / 2 - |offset|) sin(slope) >= 13 m from the walls. 5 m cells. Route: north along
    east = 0 to 750 m (the first waypoint, 350 m, lies inside the canyon)."""
    tan = math.tan(math.radians(p["wall_slope_deg"]))
    floor = -p["floor_depth_m"] + _smooth_noise(rng, N.shape, 1.5)
    w_floor = p["width_m"] - 2.0 * LEG_ALTITUDE_M / tan
    cut = -p["floor_depth_m"] + np.clip(np.abs(E - p["offset_m"]) - 0.5 * w_floor, 0.0,
                                         None) * tan
    north = p["canyon_south_m"] + p["length_m"]
    outside = np.clip(np.maximum(p["canyon_south_m"] - N, N - north), 0.0, None)
    plateau = p["wall_top_m"] - outside * tan
    return np.maximum(floor, np.minimum(plateau, cut)), None


def _wall_gap(rng, p, g, N, E):
    """A wall across the whole grid (top ``wall_top_m``, -8..5 m: impassable), ``thickness_m``
    (20-60 m) thick at the top, faces at ``wall_slope_deg`` (60-85 deg), its axis through north
    ``wall_north_m`` (330-450 m) turned ``angle_deg`` (-20..20 deg) from east, on a plain at
    ``base_depth_m`` (100-150 m) +- 3 m; a gap cut down to the plain, ``gap_width_m``
    (60-120 m) wide at the vehicle's depth (plain + 20 m), centred where the axis is at east
    ``gap_east_m`` (-150..150 m): on the route or off it. Route: north along east = 0 to
    800 m (one leg)."""
    tan = math.tan(math.radians(p["wall_slope_deg"]))
    along, across = _along_across(N, E, p["wall_north_m"], 0.0, p["angle_deg"])
    wall = _flank(np.abs(across), p["wall_top_m"], 0.5 * p["thickness_m"], p["wall_slope_deg"])
    along_gap = p["gap_east_m"] / math.cos(math.radians(p["angle_deg"]))
    w_floor = p["gap_width_m"] - 2.0 * LEG_ALTITUDE_M / tan
    cut = -p["base_depth_m"] + np.clip(np.abs(along - along_gap) - 0.5 * w_floor, 0.0, None) * tan
    plain = -p["base_depth_m"] + _smooth_noise(rng, N.shape, 3.0)
    return np.maximum(plain, np.minimum(wall, cut)), None


def _dead_end(rng, p, g, N, E):
    """A bay open to the south that the route runs into: walls of top ``wall_top_m`` (-8..5 m:
    impassable), ``thickness_m`` (20-50 m) thick at the top, faces at ``wall_slope_deg``
    (65-85 deg), on a plain at ``base_depth_m`` (100-150 m) +- 3 m. At the vehicle's depth
    (plain + 20 m) the bay is ``bay_width_m`` (120-200 m) wide (room for a 180 deg turn, 43 m
    across, with more than the critical distance each side) and ``bay_depth_m`` (150-250 m)
    deep from its mouth at north ``mouth_north_m`` (100-200 m) to the back wall; its axis lies
    ``offset_m`` (-20..20 m) east of the route. The only waypoint lies 800 m north, behind the
    back wall: the vehicle must leave the bay and go round it (the grid leaves more than 150 m
    of plain outside the walls). Route: north along east = 0 to 800 m (one leg)."""
    tan = math.tan(math.radians(p["wall_slope_deg"]))
    level = -p["base_depth_m"] + LEG_ALTITUDE_M
    run = (p["wall_top_m"] - level) / tan  # horizontal run of a face from the top to the level
    half_t = 0.5 * p["thickness_m"]
    wc = 0.5 * p["bay_width_m"] + half_t + run  # wall axes east/west of the bay axis
    n0 = p["mouth_north_m"]
    n1 = n0 + p["bay_depth_m"] + half_t + run  # back wall axis
    e0 = p["offset_m"]
    z = -p["base_depth_m"] + _smooth_noise(rng, N.shape, 3.0)
    for (na, ea), (nb, eb) in (((n0, e0 - wc), (n1, e0 - wc)), ((n0, e0 + wc), (n1, e0 + wc)),
                               ((n1, e0 - wc), (n1, e0 + wc))):
        dn, de = nb - na, eb - ea
        t = np.clip(((N - na) * dn + (E - ea) * de) / (dn * dn + de * de), 0.0, 1.0)
        d = np.hypot(N - na - t * dn, E - ea - t * de)
        z = np.maximum(z, _flank(d, p["wall_top_m"], half_t, p["wall_slope_deg"]))
    return z, None


def _ice_keel_rising_bottom(rng, p, g, N, E):
    """Level ice of ``level_draft_m`` (1-5 m) +- 0.3 m with one pressure-ridge keel across the
    whole grid, ``keel_draft_m`` (15-30 m) deep, flat-bottomed over 10 m and ``keel_width_m``
    (30-70 m) wide at the level ice, axis through north ``keel_north_m`` (380-450 m) turned
    ``angle_deg`` (-15..15 deg) from east. Under it the bottom rises from ``base_depth_m``
    (100-140 m) over ``rise_length_m`` (150-250 m; the rise starts at least 50 m ahead of the
    start) to a flat top ``gap_m`` (28-34 m) below the keel, keel width + ``top_extra_m``
    (20-60 m) long: at the depth limit under the keel
    (keel + 15 m) the vehicle keeps 15 m to the ice and gap - 15 = 13-19 m to the bottom: more
    than the critical distance to both, less than the 20 m leg altitude. Route: north along
    east = 0 to 750 m."""
    along, across = _along_across(N, E, p["keel_north_m"], 0.0, p["angle_deg"])
    level = np.clip(p["level_draft_m"] + _smooth_noise(rng, N.shape, 0.3), 0.5, None)
    half, flat = 0.5 * p["keel_width_m"], 5.0
    keel = p["keel_draft_m"] * np.ones_like(N)
    frac = np.clip((half - np.abs(across)) / (half - flat), 0.0, 1.0)
    draft = level + (keel - level) * frac
    top = -(p["keel_draft_m"] + p["gap_m"])
    t = np.clip(np.abs(across) - 0.5 * (p["keel_width_m"] + p["top_extra_m"]), 0.0, None)
    s = _smoothstep(t / p["rise_length_m"])
    base = -p["base_depth_m"] + _smooth_noise(rng, N.shape, 3.0)
    return top + (base - top) * s, -draft


LEAD_WIDTH_M = (15.0, 60.0)  # width of an open lead
LEAD_ANGLE_DEG = (-60.0, 60.0)  # a lead's direction from east


def _ice_leads(rng, p, g, N, E):
    """Floes of draft ``floe_draft_m`` (2-8 m) x 0.65-1.35 (smooth variation) broken by
    ``leads`` (1-4) open leads (NaN cells: open water, as in every ice grid here), each 15-60 m
    wide, crossing the route between north 120 and 650 m at -60..60 deg from east. The bottom
    (``base_depth_m``, 70-110 m, +- 3 m) rises to a shoal across the grid, its top
    ``shoal_room_m`` (14-30 m) below the depth limit under the deepest floe (deepest draft +
    15 m), ``shoal_length_m`` (60-160 m) long at north ``shoal_north_m`` (350-450 m), ramps
    100-200 m long: the vehicle flies under the ice at or near the depth limit, always more
    than the critical distance from the bottom (the CAS holds the deepest ice it saw, so the
    deepest floe counts everywhere). Route: north along east = 0 to 750 m."""
    draft = p["floe_draft_m"] * (1.0 + _smooth_noise(rng, N.shape, 0.35, octaves=3))
    leads = np.zeros(N.shape, bool)
    centres = []
    for _ in range(p["leads"]):
        for _ in range(1000):
            n = rng.uniform(120.0, 650.0)
            if all(abs(n - c) >= 60.0 for c in centres):
                break
        centres.append(n)
        _, across = _along_across(N, E, n, 0.0, rng.uniform(*LEAD_ANGLE_DEG))
        leads |= np.abs(across) < 0.5 * rng.uniform(*LEAD_WIDTH_M)
    deepest = float(draft[~leads].max())
    top = -(deepest + DEPTH_LIMIT_M + p["shoal_room_m"])
    dn = np.clip(np.abs(N - p["shoal_north_m"]) - 0.5 * p["shoal_length_m"], 0.0, None)
    s = _smoothstep(dn / rng.uniform(100.0, 200.0))
    base = -p["base_depth_m"] + _smooth_noise(rng, N.shape, 3.0)
    return top + (base - top) * s, np.where(leads, np.nan, -draft)


KEEL_DRAFT_M = (8.0, 25.0)  # a keel's deepest draft (the first keel's is keel_max_draft_m)
KEEL_WIDTH_M = (40.0, 100.0)  # a keel's width at the level ice
KEEL_ANGLE_DEG = (-45.0, 45.0)
KEEL_SPACING_M = 60.0  # least distance between two keels where they cross the route
BOTTOM_RELIEF_M = 2.0  # pressure_ridges: bottom relief about its mean


def _pressure_ridges(rng, p, g, N, E):
    """Level ice of ``level_draft_m`` (1-4 m) +- 0.3 m with ``keels`` (2-6) pressure-ridge
    keels, each a triangular cross-section 40-100 m wide, crossing the route between north 150
    and 620 m (at least 60 m apart there) at -45..45 deg from east; the deepest keel's draft is
    ``keel_max_draft_m`` (12-25 m), the others 8 m to that, each varying along its length
    between 0.8 and 1 of its draft. The bottom lies ``under_keel_m`` (15-20 m) +- 2 m below
    the depth limit under the deepest keel (its draft + 15 m): the vehicle there keeps at
    least 13 m, more than the critical distance, to the bottom, while at the 20 m leg
    altitude it would come within under_keel - 5 +- 2 m (8-17 m) of that keel: it must go
    down under it. Near the start (north < 30 m) the bottom is a plain 70 m deep, rising to
    the family's bottom by north 130 m. Route: north along east = 0 to 750 m."""
    draft = np.clip(p["level_draft_m"] + _smooth_noise(rng, N.shape, 0.3), 0.5, None)
    crossings = []
    for k in range(p["keels"]):
        for _ in range(1000):
            n = rng.uniform(150.0, 620.0)
            if all(abs(n - c) >= KEEL_SPACING_M for c in crossings):
                break
        crossings.append(n)
        kd = p["keel_max_draft_m"] if k == 0 else rng.uniform(KEEL_DRAFT_M[0],
                                                             p["keel_max_draft_m"])
        along, across = _along_across(N, E, n, 0.0, rng.uniform(*KEEL_ANGLE_DEG))
        vary = 0.9 + 0.1 * np.cos(2 * np.pi * along / rng.uniform(120.0, 400.0)
                                  + (0.0 if k == 0 else rng.uniform(0, 2 * np.pi)))
        half = 0.5 * rng.uniform(*KEEL_WIDTH_M)
        draft = np.maximum(draft, kd * vary * np.clip(1.0 - np.abs(across) / half, 0.0, None))
    mean = p["keel_max_draft_m"] + DEPTH_LIMIT_M + p["under_keel_m"]
    bottom = -mean + _smooth_noise(rng, N.shape, BOTTOM_RELIEF_M)
    s = _smoothstep((N - 30.0) / 100.0)
    return -PRESSURE_RIDGES_START_PLAIN_M * (1 - s) + bottom * s, -draft


PRESSURE_RIDGES_START_PLAIN_M = 70.0


_HELDOUT_ROUTES = {
    "seamount_field": ((0.0, 0.0), (350.0, 0.0), (750.0, 0.0)),
    "ridge_low": ((0.0, 0.0), (350.0, 0.0), (750.0, 0.0)),
    "ridge_high": ((0.0, 0.0), (800.0, 0.0)),
    "canyon": ((0.0, 0.0), (350.0, 0.0), (750.0, 0.0)),
    "wall_gap": ((0.0, 0.0), (800.0, 0.0)),
    "dead_end": ((0.0, 0.0), (800.0, 0.0)),
    "ice_keel_rising_bottom": ((0.0, 0.0), (350.0, 0.0), (750.0, 0.0)),
    "ice_leads": ((0.0, 0.0), (350.0, 0.0), (750.0, 0.0)),
    "pressure_ridges": ((0.0, 0.0), (350.0, 0.0), (750.0, 0.0)),
}

HELDOUT = {
    f.name: f
    for f in (
        HeldOutFamily("seamount_field", _seamount_field,
                      {"base_depth_m": (100.0, 150.0), "seamounts": (4, 9), "islets": (1, 3)},
                      _HELDOUT_ROUTES["seamount_field"], 75.0, blocks=True),
        HeldOutFamily("ridge_low", _ridge_low,
                      {"base_depth_m": (110.0, 160.0), "crest_depth_m": (35.0, 60.0),
                       "saddle_m": (0.0, 20.0), "ridge_north_m": (300.0, 450.0),
                       "angle_deg": (-35.0, 35.0), "top_width_m": (10.0, 60.0),
                       "flank_slope_deg": (30.0, 70.0)},
                      _HELDOUT_ROUTES["ridge_low"], 87.0),
        HeldOutFamily("ridge_high", _ridge_high,
                      {"base_depth_m": (100.0, 150.0), "crest_m": (-8.0, 5.0),
                       "ridge_north_m": (330.0, 450.0), "angle_deg": (-30.0, 30.0),
                       "west_end_m": (120.0, 280.0), "east_end_m": (120.0, 280.0),
                       "top_width_m": (10.0, 40.0), "flank_slope_deg": (40.0, 75.0)},
                      _HELDOUT_ROUTES["ridge_high"], 77.0,
                      extent=(-150.0, 950.0, -500.0, 500.0), blocks=True),
        HeldOutFamily("canyon", _canyon,
                      {"floor_depth_m": (90.0, 140.0), "width_m": (40.0, 80.0),
                       "wall_top_m": (-8.0, 5.0), "wall_slope_deg": (60.0, 80.0),
                       "canyon_south_m": (150.0, 250.0), "length_m": (250.0, 400.0),
                       "offset_m": (-5.0, 5.0)},
                      _HELDOUT_ROUTES["canyon"], 68.0, extent=(-150.0, 900.0, -300.0, 300.0),
                      cell_m=5.0, blocks=True),
        HeldOutFamily("wall_gap", _wall_gap,
                      {"base_depth_m": (100.0, 150.0), "wall_top_m": (-8.0, 5.0),
                       "thickness_m": (20.0, 60.0), "wall_slope_deg": (60.0, 85.0),
                       "wall_north_m": (330.0, 450.0), "angle_deg": (-20.0, 20.0),
                       "gap_width_m": (60.0, 120.0), "gap_east_m": (-150.0, 150.0)},
                      _HELDOUT_ROUTES["wall_gap"], 77.0, blocks=True),
        HeldOutFamily("dead_end", _dead_end,
                      {"base_depth_m": (100.0, 150.0), "wall_top_m": (-8.0, 5.0),
                       "thickness_m": (20.0, 50.0), "wall_slope_deg": (65.0, 85.0),
                       "bay_width_m": (120.0, 200.0), "bay_depth_m": (150.0, 250.0),
                       "mouth_north_m": (100.0, 200.0), "offset_m": (-20.0, 20.0)},
                      _HELDOUT_ROUTES["dead_end"], 77.0,
                      extent=(-150.0, 950.0, -500.0, 500.0), blocks=True),
        HeldOutFamily("ice_keel_rising_bottom", _ice_keel_rising_bottom,
                      {"base_depth_m": (100.0, 140.0), "level_draft_m": (1.0, 5.0),
                       "keel_draft_m": (15.0, 30.0), "keel_north_m": (380.0, 450.0),
                       "keel_width_m": (30.0, 70.0), "angle_deg": (-15.0, 15.0),
                       "gap_m": (28.0, 34.0), "rise_length_m": (150.0, 250.0),
                       "top_extra_m": (20.0, 60.0)},
                      _HELDOUT_ROUTES["ice_keel_rising_bottom"], 77.0, has_ice=True),
        HeldOutFamily("ice_leads", _ice_leads,
                      {"base_depth_m": (70.0, 110.0), "floe_draft_m": (2.0, 8.0),
                       "leads": (1, 4), "shoal_room_m": (14.0, 30.0),
                       "shoal_north_m": (350.0, 450.0), "shoal_length_m": (60.0, 160.0)},
                      _HELDOUT_ROUTES["ice_leads"], 47.0, has_ice=True),
        HeldOutFamily("pressure_ridges", _pressure_ridges,
                      {"level_draft_m": (1.0, 4.0), "keels": (2, 6),
                       "keel_max_draft_m": (12.0, 25.0), "under_keel_m": (15.0, 20.0)},
                      _HELDOUT_ROUTES["pressure_ridges"], 50.0, has_ice=True),
    )
}


def generate_heldout(family: str, seed: int = 1, cell_m=None, extent=None, **params):
    """(bottom, ice or None, the parameters used) of a held-out family."""
    fam = HELDOUT[family]
    rng = np.random.default_rng(seed)
    p = _draw_params(rng, fam.ranges, params, family)
    g = _empty(tuple(extent) if extent is not None else fam.extent,
               float(cell_m) if cell_m is not None else fam.cell_m)
    N, E = g.mesh()
    z, ice = fam.build(rng, p, g, N, E)
    bottom = Grid(np.asarray(z, float), g.cell_m, g.south_m, g.west_m)
    ice_g = None if ice is None else Grid(np.asarray(ice, float), g.cell_m, g.south_m, g.west_m)
    return bottom, ice_g, p


def passable_mask(bottom: Grid, ice: Grid | None = None, hold_deepest_ice: bool = True,
                  margin_m: float = PASS_MARGIN_M) -> np.ndarray:
    """Cells where the vehicle can be by the thesis's rules: at some depth no shallower than
    the depth limit (the ice underside, or the surface, + DEPTH_LIMIT_M) it is at least the
    critical distance + the hull radius + margin_m from the bottom below, and no cell that
    fails this lies closer than that distance horizontally. With hold_deepest_ice the depth
    limit is the deepest ice of the grid everywhere (the CAS keeps the deepest ice it saw)."""
    room = CRITICAL_M + HULL_RADIUS_M + margin_m
    ceiling = np.zeros(bottom.z.shape)
    if ice is not None:
        draft = np.nan_to_num(-ice.z, nan=0.0)
        ceiling = np.full(bottom.z.shape, draft.max()) if hold_deepest_ice else draft
    blocked = -bottom.z < ceiling + DEPTH_LIMIT_M + room
    r = int(math.ceil(room / bottom.cell_m))
    grown = blocked.copy()
    nr, nc = blocked.shape
    for di in range(-r, r + 1):
        for dj in range(-r, r + 1):
            if (di, dj) == (0, 0) or math.hypot(di, dj) * bottom.cell_m > room:
                continue
            src = blocked[max(0, -di):nr - max(0, di), max(0, -dj):nc - max(0, dj)]
            grown[max(0, di):nr - max(0, -di), max(0, dj):nc - max(0, -dj)] |= src
    return ~grown


def _cell(grid: Grid, north, east):
    i = int(round((grid.north[0] - north) / grid.cell_m))
    j = int(round((east - grid.west_m) / grid.cell_m))
    return i, j


def reachable(free: np.ndarray, grid: Grid, start) -> np.ndarray:
    """Cells of ``free`` 8-connected to the cell of start (north, east)."""
    seen = np.zeros_like(free)
    i, j = _cell(grid, *start)
    if not (0 <= i < free.shape[0] and 0 <= j < free.shape[1]) or not free[i, j]:
        return seen
    seen[i, j] = True
    frontier = seen.copy()
    while frontier.any():
        grow = frontier.copy()
        grow[1:, :] |= frontier[:-1, :]
        grow[:-1, :] |= frontier[1:, :]
        grow[:, 1:] |= frontier[:, :-1]
        grow[:, :-1] |= frontier[:, 1:]
        grow[1:, 1:] |= frontier[:-1, :-1]
        grow[1:, :-1] |= frontier[:-1, 1:]
        grow[:-1, 1:] |= frontier[1:, :-1]
        grow[:-1, :-1] |= frontier[1:, 1:]
        frontier = grow & free & ~seen
        seen |= frontier
    return seen


def route_passable(bottom: Grid, ice: Grid | None, route, **kw) -> bool:
    """A path by the thesis's rules (passable_mask) joins the start and every waypoint."""
    reach = reachable(passable_mask(bottom, ice, **kw), bottom, route[0])
    return all(reach[_cell(bottom, *pt)] for pt in route)


def _heldout_bottom(family, seed=1, **kwargs):
    return generate_heldout(family, seed, **kwargs)[0]


for _name in HELDOUT:
    FAMILIES[_name] = functools.partial(_heldout_bottom, _name)


def generate(family: str, seed: int = 1, **kwargs) -> tuple[Grid, Grid | None]:
    """(bottom, ice or None) of a family. kwargs: cell_m, extent and the family's parameters;
    ice parameters prefixed ice_ (e.g. ice_draft_m), obstacles: a list for add_obstacles."""
    if family not in FAMILIES:
        raise ValueError(f"unknown terrain family {family!r} (one of {', '.join(FAMILIES)})")
    obstacles = kwargs.pop("obstacles", None)
    if family in HELDOUT:
        bottom, ice, _ = generate_heldout(family, seed, **kwargs)
        return (add_obstacles(bottom, obstacles) if obstacles else bottom), ice
    common = {k: kwargs[k] for k in ("cell_m", "extent") if k in kwargs}
    ice_kw = {k[4:]: v for k, v in kwargs.items() if k.startswith("ice_")}
    own = {
        k: v
        for k, v in kwargs.items()
        if not k.startswith("ice_") and k not in ("cell_m", "extent")
    }
    bottom = FAMILIES[family](seed=seed, **common, **own)
    if obstacles:
        bottom = add_obstacles(bottom, obstacles)
    ice = ICE[family](seed=seed + 1000, **common, **ice_kw) if family in ICE else None
    return bottom, ice


def generate_files(generator: dict, out_dir, seed: int | None = None) -> dict:
    """Expands a scenario ``terrain.generator`` block into ``out_dir/<name>_bottom.asc``
    (and ``_ice.asc``). Keys: family, seed (else the given seed), name, cell_m,
    extent [n_min, n_max, e_min, e_max], obstacles, and family parameters."""
    gen = dict(generator)
    family = gen.pop("family", None)
    if family is None:
        raise ValueError("terrain generator block needs 'family'")
    s = int(gen.pop("seed", seed if seed is not None else 1))
    name = str(gen.pop("name", family))
    if "extent" in gen:
        ext = gen["extent"]
        if len(ext) != 4 or not (ext[0] < ext[1] and ext[2] < ext[3]):
            raise ValueError("generator extent must be [north_min, north_max, east_min, east_max]")
        gen["extent"] = tuple(float(x) for x in ext)
    bottom, ice = generate(family, s, **gen)
    out_dir = Path(out_dir)
    res = {"bottom": write_asc(out_dir / f"{name}_bottom.asc", bottom), "ice": None}
    if ice is not None:
        res["ice"] = write_asc(out_dir / f"{name}_ice.asc", ice)
    return res


def write_committed(out_dir) -> list[Path]:
    """Regenerates the committed scenario grids (config/scenarios/terrain)."""
    paths = []
    for name, (family, seed) in COMMITTED.items():
        res = generate_files({"family": family, "seed": seed, "name": name}, out_dir)
        paths += [res["bottom"]] + ([res["ice"]] if res["ice"] else [])
    return paths


def describe(grid: Grid) -> dict:
    z = grid.z
    return {
        "shape": list(z.shape),
        "cell_m": grid.cell_m,
        "north_m": [float(grid.north[-1]), float(grid.north[0])],
        "east_m": [float(grid.east[0]), float(grid.east[-1])],
        "min_elevation_m": float(np.nanmin(z)),
        "max_elevation_m": float(np.nanmax(z)),
        "max_gradient_deg": round(grid.max_gradient_deg(), 2),
        "nodata_cells": int(np.isnan(z).sum()),
    }


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in ("import", "ice-profile"):  # real charts: auvsil.charts
        from .charts import main as charts_main

        return charts_main(argv)
    p = argparse.ArgumentParser(
        prog="python -m auvsil.terrain",
        description="Seeded terrain/ice grids (ESRI ASCII) for the thesis's scenario families. "
        "'import SRC ...' and 'ice-profile TRACK ...' read real charts (see "
        "'python -m auvsil.terrain import --help', docs/charts.md).",
    )
    p.add_argument(
        "what",
        help="a family (" + ", ".join(FAMILIES) + "), 'all' (the committed "
        "scenario grids), 'check FILE...' (print grid statistics), 'import' or 'ice-profile'",
    )
    p.add_argument("files", nargs="*", help="grids for 'check'")
    p.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    p.add_argument("--cell", type=float, default=None,
                   help="cell size [m] (default: the family's, 10; canyon 5)")
    p.add_argument("--out", default=".", help="output folder (default .)")
    p.add_argument("--name", default=None, help="file name stem (default: the family)")
    a = p.parse_args(argv)
    import json

    if a.what == "check":
        for f in a.files:
            print(json.dumps({"file": f, **describe(read_asc(f))}))
        return 0
    if a.what == "all":
        for path in write_committed(a.out):
            print(path)
        return 0
    if a.what not in FAMILIES:
        p.error(f"unknown family {a.what!r}")
    block = {"family": a.what, "seed": a.seed, "name": a.name or a.what}
    if a.cell is not None:
        block["cell_m"] = a.cell
    res = generate_files(block, a.out)
    for k in ("bottom", "ice"):
        if res[k]:
            print(json.dumps({"file": str(res[k]), **describe(read_asc(res[k]))}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
