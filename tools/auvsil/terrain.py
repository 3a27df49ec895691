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
import math
import sys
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


def generate(family: str, seed: int = 1, **kwargs) -> tuple[Grid, Grid | None]:
    """(bottom, ice or None) of a family. kwargs: cell_m, extent and the family's parameters;
    ice parameters prefixed ice_ (e.g. ice_draft_m), obstacles: a list for add_obstacles."""
    if family not in FAMILIES:
        raise ValueError(f"unknown terrain family {family!r} (one of {', '.join(FAMILIES)})")
    obstacles = kwargs.pop("obstacles", None)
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
    p.add_argument("--cell", type=float, default=10.0, help="cell size [m] (default 10)")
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
    res = generate_files(
        {"family": a.what, "seed": a.seed, "cell_m": a.cell, "name": a.name or a.what}, a.out
    )
    for k in ("bottom", "ice"):
        if res[k]:
            print(json.dumps({"file": str(res[k]), **describe(read_asc(res[k]))}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
