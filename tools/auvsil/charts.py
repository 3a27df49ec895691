"""Real charts into the simulator's grids (docs/charts.md).

    python -m auvsil.terrain import SRC --origin LAT,LON [--crop N0,N1,E0,E1] [--cell-m M]
                                        [--values elevation|depth|draft] --out DIR
    python -m auvsil.terrain ice-profile TRACK.csv --origin LAT,LON --width-m W --out DIR

Reads GeoTIFF, netCDF (GEBCO/EMODnet layout), ESRI ASCII (geographic or projected,
CRS from its ``.prj`` or ``--src-crs``), BAG (through GDAL, as rasterio ships it) and
XYZ soundings; writes ``DIR/NAME.asc`` (elevation positive up, metres of the local
frame, the file the nodes read) and ``DIR/NAME.json``, the sidecar that records the
source, its CRS, the origin, the local frame and every method used.

The local frame (:class:`LocalFrame`) is a transverse Mercator projection on WGS 84
centred on the origin with scale factor 1 (north_m = northing, east_m = easting; grid
north is true north on the origin's meridian), computed by PROJ through pyproj: the
same frame resolves scenario latitudes and longitudes (auvsil.scenario).
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import math
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .grid import ASC_MAX_ABS_ELEVATION_M, Grid, write_asc

RESAMPLING = ("bilinear", "cubic", "nearest", "average")
#: How raster sources are read: suffix -> GDAL driver family (told apart by rasterio).
RASTER_SUFFIXES = {".tif": "GeoTIFF", ".tiff": "GeoTIFF", ".gtiff": "GeoTIFF",
                   ".nc": "netCDF", ".nc4": "netCDF", ".grd": "netCDF", ".asc": "ESRI ASCII",
                   ".bag": "BAG"}
XYZ_SUFFIXES = (".xyz", ".csv", ".txt")
MAX_CELLS = 4_000_000
_ELEVATION_WORDS = ("elevation", "height", "altitude", "topo", "bathymetry_elevation")
_DEPTH_WORDS = ("depth", "draft", "sounding")


class ChartError(ValueError):
    """A chart that cannot be imported; the message names the file and the field."""


@dataclass(frozen=True)
class LocalFrame:
    """The metric frame of a scenario: transverse Mercator on WGS 84 centred on the origin."""

    lat_deg: float
    lon_deg: float

    def __post_init__(self):
        if not (math.isfinite(self.lat_deg) and -85.0 <= self.lat_deg <= 85.0):
            raise ChartError(f"origin latitude {self.lat_deg!r} outside [-85, 85] deg")
        if not (math.isfinite(self.lon_deg) and -180.0 <= self.lon_deg <= 360.0):
            raise ChartError(f"origin longitude {self.lon_deg!r} outside [-180, 360] deg")

    @property
    def proj4(self) -> str:
        return (f"+proj=tmerc +lat_0={self.lat_deg:.10g} +lon_0={self.lon_deg:.10g} +k=1 "
                "+x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs")

    @property
    def crs(self):
        from pyproj import CRS

        return CRS.from_proj4(self.proj4)

    def _to_local(self, src_crs):
        from pyproj import Transformer

        return Transformer.from_crs(src_crs, self.crs, always_xy=True)

    def to_local(self, lat_deg, lon_deg):
        """(north_m, east_m) of WGS 84 latitudes and longitudes."""
        east, north = self._to_local("EPSG:4326").transform(np.asarray(lon_deg, float),
                                                            np.asarray(lat_deg, float))
        return north, east

    def to_geographic(self, north_m, east_m):
        """(lat_deg, lon_deg) of local north/east metres."""
        lon, lat = self._to_local("EPSG:4326").transform(
            np.asarray(east_m, float), np.asarray(north_m, float), direction="INVERSE")
        return lat, lon

    def describe(self) -> dict:
        return {"lat_deg": self.lat_deg, "lon_deg": self.lon_deg, "proj": self.proj4,
                "axes": "north_m = northing, east_m = easting (metres)",
                "projection": "transverse Mercator centred on the origin, k0 = 1, WGS 84"}


def parse_origin(text: str) -> LocalFrame:
    parts = [p.strip() for p in str(text).split(",")]
    try:
        if len(parts) != 2:
            raise ValueError
        lat, lon = float(parts[0]), float(parts[1])
    except ValueError:
        raise ChartError(f"--origin {text!r}: give LAT,LON in decimal degrees") from None
    return LocalFrame(lat, lon)


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# ---- sign convention -----------------------------------------------------------------


def _words(text) -> str:
    return str(text or "").lower()


def detect_convention(meta: dict, fmt: str) -> tuple[str | None, str]:
    """("elevation" | "depth" | None, why) from a band's metadata (netCDF attributes as GDAL
    gives them, band description, BAG's definition)."""
    if fmt == "BAG":
        return "elevation", "BAG format (its elevation layer is positive up by definition)"
    found = []
    pos = _words(meta.get("positive"))
    if pos in ("up", "down"):
        found.append(("elevation" if pos == "up" else "depth", f"attribute positive = {pos!r}"))
    for key in ("standard_name", "long_name", "NETCDF_VARNAME", "description"):
        w = _words(meta.get(key))
        if not w:
            continue
        if any(d in w for d in _DEPTH_WORDS):
            found.append(("depth", f"{key} = {meta[key]!r}"))
        elif any(e in w for e in _ELEVATION_WORDS):
            found.append(("elevation", f"{key} = {meta[key]!r}"))
    kinds = {k for k, _ in found}
    if len(kinds) > 1:
        raise ChartError("the metadata contradicts itself on the sign convention: "
                         + "; ".join(f"{why} says {k}" for k, why in found)
                         + " (give --values to say which holds)")
    if not found:
        return None, "no sign metadata"
    return found[0][0], found[0][1]


def resolve_convention(meta: dict, fmt: str, flag: str | None, src: Path,
                       kind: str) -> tuple[str, str]:
    """The source's convention, from its metadata or the --values flag, never guessed: a
    flag that contradicts the metadata, or neither, is a ChartError."""
    detected, why = detect_convention(meta, fmt)
    wanted = None if flag is None else ("depth" if flag in ("depth", "draft") else "elevation")
    if detected and wanted and detected != wanted:
        raise ChartError(f"{src}: --values {flag} contradicts the file ({why} means {detected})")
    if detected:
        return detected, why
    if wanted:
        return wanted, f"--values {flag}"
    hint = "draft (positive down) or elevation" if kind == "ice" else "elevation or depth"
    raise ChartError(f"{src}: values: the file does not say whether its values are elevations "
                     f"(positive up) or depths (positive down); give --values ({hint})")


def _check_units(meta: dict, src: Path):
    u = _words(meta.get("units"))
    if u and u not in ("m", "meter", "meters", "metre", "metres", "m above msl"):
        raise ChartError(f"{src}: units: values are in {meta['units']!r}, only metres are read")


# ---- sources -------------------------------------------------------------------------


@dataclass
class Raster:
    shape: tuple         # (rows, cols) of the whole source
    transform: object    # affine.Affine of the source
    crs: object          # rasterio CRS
    fmt: str
    meta: dict
    name: str            # GDAL's name of what was read (subdataset of a netCDF)


def _netcdf_subdataset(src: Path, variable: str | None, ds) -> str | None:
    subs = list(ds.subdatasets)
    if not subs:
        return None
    names = {s.rsplit(":", 1)[-1]: s for s in subs}
    if variable:
        if variable not in names:
            raise ChartError(f"{src}: --variable {variable!r} not in the file "
                             f"(2-D variables: {', '.join(names)})")
        return names[variable]
    for pick in ("elevation", "z", "depth", "Band1", "draft", "ice_draft"):
        if pick in names:
            return names[pick]
    if len(names) == 1:
        return subs[0]
    raise ChartError(f"{src}: the file has several 2-D variables ({', '.join(names)}); "
                     "choose one with --variable")


def read_raster(src: Path, variable: str | None, src_crs: str | None) -> Raster:
    import rasterio
    from rasterio.crs import CRS
    from rasterio.errors import RasterioIOError

    suffix = src.suffix.lower()
    fmt = RASTER_SUFFIXES[suffix]
    name = str(src)
    try:
        if fmt == "netCDF":
            with rasterio.open(src) as ds:
                sub = _netcdf_subdataset(src, variable, ds)
            if sub:
                name = sub
        with warnings.catch_warnings():  # NotGeoreferencedWarning: refused below, by name
            warnings.simplefilter("ignore")
            ds = rasterio.open(name)
        with ds:
            if ds.count < 1:
                raise ChartError(f"{src}: no raster band")
            shape = (ds.height, ds.width)
            meta = {k.split("#", 1)[-1]: v for k, v in ds.tags(1).items()}
            for k, v in ds.tags().items():  # netCDF globals (NC_GLOBAL#...) and variable#attr
                if "#" in k and k.split("#", 1)[0] == meta.get("NETCDF_VARNAME"):
                    meta.setdefault(k.split("#", 1)[1], v)
            if ds.descriptions and ds.descriptions[0]:
                meta.setdefault("description", ds.descriptions[0])
            crs = ds.crs
            transform = ds.transform
            tags = ds.tags()
    except RasterioIOError as e:
        raise ChartError(f"{src}: cannot be read as {fmt}: {e}") from None
    crs_note = None
    if crs is None and fmt == "netCDF" and not src_crs:
        units = {v.lower() for k, v in tags.items() if k.endswith("#units")}
        if {"degrees_north", "degrees_east"} <= units:
            # CF latitude/longitude coordinates without a grid_mapping: geographic degrees;
            # GEBCO and EMODnet state WGS 84.
            crs = CRS.from_epsg(4326)
            crs_note = "CF lat/lon coordinates without grid_mapping: WGS 84 degrees"
    if transform.is_identity:
        raise ChartError(f"{src}: transform: the file has no georeferencing GDAL can read "
                         "(a netCDF needs regularly spaced lat/lon or x/y coordinate variables)")
    if src_crs:
        try:
            given = CRS.from_user_input(src_crs)
        except Exception as e:  # noqa: BLE001 - rasterio raises its own CRSError
            raise ChartError(f"--src-crs {src_crs!r}: not a CRS: {e}") from None
        if crs is not None and given != crs and not _same_horizontal(crs, given):
            raise ChartError(f"{src}: crs: the file says {crs.to_string()}, --src-crs says "
                             f"{src_crs}")
        crs = given
    if crs is None:
        raise ChartError(f"{src}: crs: the file has no coordinate reference system (an ESRI "
                         "ASCII grid without .prj?); give --src-crs, e.g. EPSG:4326 for "
                         "degrees of WGS 84")
    if transform.b != 0 or transform.d != 0:
        raise ChartError(f"{src}: transform: rotated grids are not read")
    if crs_note:
        meta["crs_note"] = crs_note
    return Raster(shape, transform, crs, fmt, meta, name)


def _same_horizontal(a, b) -> bool:
    from pyproj import CRS

    try:
        ha, hb = CRS.from_user_input(a.to_wkt()), CRS.from_user_input(b.to_wkt())
        ha = ha.sub_crs_list[0] if ha.is_compound else ha
        hb = hb.sub_crs_list[0] if hb.is_compound else hb
        return ha.equals(hb, ignore_axis_order=True)
    except Exception:  # noqa: BLE001 - unknown: not the same
        return False


def read_xyz(src: Path) -> np.ndarray:
    """(n, 3) soundings x y z: whitespace- or comma-separated, '#' comments, at most one
    header line."""
    rows = []
    header_seen = False
    try:
        lines = src.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise ChartError(f"{src}: cannot be read as XYZ text: {e}") from None
    for i, line in enumerate(lines, 1):
        s = line.split("#", 1)[0].strip()
        if not s:
            continue
        toks = s.replace(",", " ").replace(";", " ").split()
        try:
            vals = [float(t) for t in toks]
        except ValueError:
            if not rows and not header_seen:
                header_seen = True
                continue
            raise ChartError(f"{src}:{i}: not three numbers x y z: {line.strip()!r}") from None
        if len(vals) < 3 or not all(math.isfinite(v) for v in vals[:3]):
            raise ChartError(f"{src}:{i}: a sounding needs three finite numbers x y z, got "
                             f"{line.strip()!r}")
        rows.append(vals[:3])
    if not rows:
        raise ChartError(f"{src}: no soundings")
    return np.array(rows, float)


# ---- the import ---------------------------------------------------------------------


def _parse_crop(text: str | None):
    if text is None:
        return None
    try:
        n0, n1, e0, e1 = (float(v) for v in text.split(","))
    except ValueError:
        raise ChartError(f"--crop {text!r}: give NORTH_MIN,NORTH_MAX,EAST_MIN,EAST_MAX in metres "
                         "of the local frame") from None
    if not (n0 < n1 and e0 < e1):
        raise ChartError(f"--crop {text!r}: empty crop (north_min < north_max and east_min < "
                         "east_max are needed)")
    return n0, n1, e0, e1


def _footprint_local(raster: Raster, frame: LocalFrame, src: Path):
    """The inner rectangle (n0, n1, e0, e1) of the source's data footprint in the local frame,
    and the origin's position in the source's pixel grid."""
    from pyproj import Transformer

    nr, nc = raster.shape
    t = raster.transform
    k = np.linspace(0.0, 1.0, 33)
    # Cell-edge outline of the grid in source coordinates, densified (edges curve in tmerc).
    cols = np.concatenate([k * nc, np.full(33, nc), k * nc, np.zeros(33)])
    rows = np.concatenate([np.zeros(33), k * nr, np.full(33, nr), k * nr])
    xs = t.c + t.a * cols
    ys = t.f + t.e * rows
    to = Transformer.from_crs(raster.crs, frame.crs, always_xy=True)
    e, n = to.transform(xs, ys)
    if not (np.all(np.isfinite(e)) and np.all(np.isfinite(n))):
        raise ChartError(f"{src}: the source's extent does not project into the local frame "
                         "(too far from the origin?)")
    top, right, bottom, left = (slice(0, 33), slice(33, 66), slice(66, 99), slice(99, 132))
    ys_top, ys_bottom = (n[top], n[bottom]) if t.e < 0 else (n[bottom], n[top])
    n0, n1 = float(np.max(ys_bottom)), float(np.min(ys_top))
    e0, e1 = float(np.max(e[left])), float(np.min(e[right]))
    # Where the origin falls in the source.
    ox, oy = Transformer.from_crs("EPSG:4326", raster.crs, always_xy=True).transform(
        frame.lon_deg, frame.lat_deg)
    row = (oy - t.f) / t.e
    inside = False
    for shift in ((0.0, 360.0, -360.0) if raster.crs.is_geographic else (0.0,)):
        col = (ox + shift - t.c) / t.a  # a geographic source may count longitude in 0..360
        if 0.0 <= col <= nc and 0.0 <= row <= nr:
            inside, ox = True, ox + shift
            break
    if not inside:
        lon0, lat0 = t.c, t.f
        lon1, lat1 = t.c + t.a * nc, t.f + t.e * nr
        raise ChartError(f"{src}: --origin {frame.lat_deg:g},{frame.lon_deg:g} lies outside the "
                         f"source (its extent, in {raster.crs.to_string()}: x {min(lon0, lon1):g} "
                         f"to {max(lon0, lon1):g}, y {min(lat0, lat1):g} to {max(lat0, lat1):g})")
    return (n0, n1, e0, e1), (ox, oy), shift


def _read_window(raster: Raster, frame: LocalFrame, extent, lon_shift: float, src: Path):
    """The source's values (NaN for nodata) over the local extent plus two cells, read as one
    window (a GEBCO tile may be far larger than the crop), with the window's transform."""
    import rasterio
    from affine import Affine
    from pyproj import Transformer
    from rasterio.windows import Window

    n0, n1, e0, e1 = extent
    k = np.linspace(0.0, 1.0, 33)
    dn, de = n1 - n0, e1 - e0
    north = np.concatenate([np.full(33, n1), n1 - k * dn, np.full(33, n0), n0 + k * dn])
    east = np.concatenate([e0 + k * de, np.full(33, e1), e1 - k * de, np.full(33, e0)])
    x, y = Transformer.from_crs(frame.crs, raster.crs, always_xy=True).transform(east, north)
    if raster.crs.is_geographic:
        x = np.asarray(x) + lon_shift
    t = raster.transform
    cols, rows = (np.asarray(x) - t.c) / t.a, (np.asarray(y) - t.f) / t.e
    nr, nc = raster.shape
    c0 = int(max(0, math.floor(cols.min()) - 2))
    c1 = int(min(nc, math.ceil(cols.max()) + 2))
    r0 = int(max(0, math.floor(rows.min()) - 2))
    r1 = int(min(nr, math.ceil(rows.max()) + 2))
    window = Window(c0, r0, c1 - c0, r1 - r0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with rasterio.open(raster.name) as ds:
            z = ds.read(1, window=window, masked=True).astype(float).filled(np.nan)
    if not np.isfinite(z).any():
        raise ChartError(f"{src}: every value in the crop is NODATA")
    return z, t @ Affine.translation(c0, r0), {"col": c0, "row": r0, "cols": c1 - c0,
                                                "rows": r1 - r0}


def _native_cell_m(raster: Raster, frame: LocalFrame, at) -> float:
    from pyproj import Transformer

    to = Transformer.from_crs(raster.crs, frame.crs, always_xy=True)
    ox, oy = at
    e0, n0 = to.transform(ox, oy)
    e1, n1 = to.transform(ox + raster.transform.a, oy)
    e2, n2 = to.transform(ox, oy + raster.transform.e)
    d = min(math.hypot(e1 - e0, n1 - n0), math.hypot(e2 - e0, n2 - n0))
    return float(f"{d:.3g}")


def _grid_shape(extent, cell_m: float, src: Path):
    n0, n1, e0, e1 = extent
    nr = int(math.floor((n1 - n0) / cell_m + 1e-9))
    nc = int(math.floor((e1 - e0) / cell_m + 1e-9))
    if nr < 2 or nc < 2:
        raise ChartError(f"{src}: crop of {n1 - n0:.1f} x {e1 - e0:.1f} m holds fewer than 2 x 2 "
                         f"cells of {cell_m:g} m")
    if nr * nc > MAX_CELLS:
        raise ChartError(f"{src}: {nr} x {nc} cells of {cell_m:g} m exceed {MAX_CELLS} cells; "
                         "crop, or give a larger --cell-m")
    return nr, nc


def _fill_holes(z: np.ndarray, policy: str, cell_m: float, max_fill_m: float, src: Path,
                kind: str) -> dict:
    holes = ~np.isfinite(z)
    info = {"policy": policy, "holes": int(holes.sum())}
    if not holes.any() or policy == "nodata":
        if policy == "nodata":
            info["method"] = ("kept as NODATA" + (" (open water)" if kind == "ice" else ""))
        return info
    if policy == "refuse":
        r, c = (int(v) for v in np.argwhere(holes)[0])
        raise ChartError(f"{src}: {int(holes.sum())} cells without data in the crop (first at "
                         f"row {r}, column {c}); give --holes fill, or crop them away")
    from rasterio.fill import fillnodata

    dist_px = max(1.0, max_fill_m / cell_m)
    reach = _reachable(holes, dist_px)
    if not reach.all():
        raise ChartError(f"{src}: {int((~reach).sum())} cells without data lie farther than "
                         f"--max-fill-m {max_fill_m:g} m from any data; crop them away or raise "
                         "--max-fill-m")
    filled = fillnodata(np.where(holes, 0.0, z), mask=(~holes).astype("uint8"),
                        max_search_distance=2.0 * dist_px, smoothing_iterations=0)
    z[holes] = filled[holes]
    info.update({"method": "GDAL FillNodata: inverse-distance weighting (search radius "
                           f"{2 * max_fill_m:g} m, no smoothing) of holes with data within "
                           f"{max_fill_m:g} m (square search)",
                 "filled_cells": int(holes.sum()),
                 "max_fill_m": max_fill_m})
    return info


def _reachable(holes: np.ndarray, dist_px: float) -> np.ndarray:
    """True where a hole cell has data within dist_px cells along rows and columns (a square
    search: a separable running 'any' by cumulative sums)."""
    r = int(math.ceil(dist_px))
    m = (~holes).astype(np.int64)
    for axis in (0, 1):
        pad = [(0, 0), (0, 0)]
        pad[axis] = (r + 1, r)
        c = np.cumsum(np.pad(m, pad), axis=axis)
        n = m.shape[axis]
        hi = np.take(c, np.arange(2 * r + 1, 2 * r + 1 + n), axis=axis)
        lo = np.take(c, np.arange(0, n), axis=axis)
        m = ((hi - lo) > 0).astype(np.int64)
    return m.astype(bool) | ~holes


def import_chart(src, frame: LocalFrame, out_dir, *, name: str | None = None,
                 kind: str = "bottom", crop=None, cell_m: float | None = None,
                 values: str | None = None, resampling: str = "bilinear",
                 holes: str | None = None, max_fill_m: float | None = None,
                 variable: str | None = None, src_crs: str | None = None,
                 command: str | None = None) -> dict:
    """Import one chart: returns the sidecar (also written as DIR/NAME.json)."""
    src = Path(src)
    if not src.is_file():
        raise ChartError(f"{src}: no such file")
    if kind not in ("bottom", "ice"):
        raise ChartError(f"--kind {kind!r}: bottom or ice")
    if resampling not in RESAMPLING:
        raise ChartError(f"--resampling {resampling!r}: one of {', '.join(RESAMPLING)}")
    holes = holes or ("nodata" if kind == "ice" else "fill")
    if holes not in ("fill", "refuse", "nodata"):
        raise ChartError(f"--holes {holes!r}: fill, refuse or nodata")
    if kind == "bottom" and holes == "nodata":
        raise ChartError("--holes nodata: a bottom grid may not hold NODATA (the simulator "
                         "refuses it); use fill or refuse")
    crop = _parse_crop(crop) if isinstance(crop, str) or crop is None else tuple(crop)
    suffix = src.suffix.lower()
    if suffix in RASTER_SUFFIXES:
        z, extent, cell, source, method = _import_raster(src, frame, crop, cell_m, resampling,
                                                         variable, src_crs)
        meta, fmt = source.pop("_meta"), source["format"]
    elif suffix in XYZ_SUFFIXES:
        z, extent, cell, source, method = _import_xyz(src, frame, crop, cell_m, src_crs)
        meta, fmt = {}, "XYZ"
    else:
        raise ChartError(f"{src}: format: unknown suffix {src.suffix!r} (GeoTIFF .tif, netCDF "
                         ".nc/.grd, ESRI ASCII .asc, BAG .bag, soundings .xyz/.csv/.txt)")
    if not np.isfinite(z).any():
        raise ChartError(f"{src}: no valid values in the crop (all NODATA)")
    _check_units(meta, src)
    convention, why = resolve_convention(meta, fmt, values, src, kind)
    if convention == "depth":
        z = -z
    hole_info = _fill_holes(z, holes, cell, max_fill_m if max_fill_m else 10.0 * cell, src,
                            kind)
    big = np.nanmax(np.abs(z))
    if big > ASC_MAX_ABS_ELEVATION_M:  # what the grid readers would refuse
        raise ChartError(f"{src}: values up to {big:g} m are no elevations in metres")
    n0, _n1, e0, _e1 = extent
    grid = Grid(z, cell, n0 + 0.5 * cell, e0 + 0.5 * cell)
    out_dir = Path(out_dir)
    stem = name or src.stem
    asc = write_asc(out_dir / f"{stem}.asc", grid)
    sidecar = {
        "grid": asc.name,
        "kind": kind,
        "source": source,
        "origin": frame.describe(),
        "values": {"source_convention": convention, "detected_from": why,
                   "written": "elevation [m], positive up" + (
                       " (of the ice underside: -draft)" if kind == "ice" else "")},
        "resampling": method,
        "cell_m": cell,
        "extent_m": {"north": [extent[0], extent[1]], "east": [extent[2], extent[3]],
                     "note": "cell edges in the local frame"},
        "shape": list(z.shape),
        "holes": hole_info,
        "elevation_range_m": [float(np.nanmin(z)), float(np.nanmax(z))],
        "command": command,
    }
    (out_dir / f"{stem}.json").write_text(json.dumps(sidecar, indent=2) + "\n")
    return sidecar


def _import_raster(src, frame, crop, cell_m, resampling, variable, src_crs):
    from rasterio.warp import Resampling, reproject

    raster = read_raster(src, variable, src_crs)
    footprint, at, lon_shift = _footprint_local(raster, frame, src)
    if crop is None:
        extent = footprint
    else:
        extent = crop
        n0, n1, e0, e1 = crop
        fn0, fn1, fe0, fe1 = footprint
        if n1 <= fn0 or n0 >= fn1 or e1 <= fe0 or e0 >= fe1:
            raise ChartError(f"{src}: --crop lies outside the source (its footprint: north "
                             f"{fn0:.0f} to {fn1:.0f} m, east {fe0:.0f} to {fe1:.0f} m)")
        if n0 < fn0 - 1e-6 or n1 > fn1 + 1e-6 or e0 < fe0 - 1e-6 or e1 > fe1 + 1e-6:
            raise ChartError(f"{src}: --crop reaches outside the source (its footprint: north "
                             f"{fn0:.0f} to {fn1:.0f} m, east {fe0:.0f} to {fe1:.0f} m)")
    cell = float(cell_m) if cell_m else _native_cell_m(raster, frame, at)
    if not cell > 0:
        raise ChartError(f"--cell-m {cell_m!r}: must be > 0")
    nr, nc = _grid_shape(extent, cell, src)
    from affine import Affine

    z, src_transform, window = _read_window(raster, frame, extent, lon_shift, src)
    dst = np.full((nr, nc), np.nan)
    dst_transform = Affine(cell, 0.0, extent[2], 0.0, -cell, extent[0] + nr * cell)
    reproject(source=z, destination=dst, src_transform=src_transform,
              src_crs=raster.crs, src_nodata=np.nan, dst_transform=dst_transform,
              dst_crs=frame.crs, dst_nodata=np.nan, resampling=Resampling[resampling])
    # Cells are whole cells of the crop: its north/east edges end on the last whole cell.
    extent = (extent[0], extent[0] + nr * cell, extent[2], extent[2] + nc * cell)
    source = {"file": str(src), "name": src.name, "sha256": _sha256(src), "format": raster.fmt,
              "read_as": raster.name, "crs": raster.crs.to_string(),
              "crs_wkt": raster.crs.to_wkt(), "shape": list(raster.shape),
              "transform": list(raster.transform)[:6], "window_read": window,
              "_meta": raster.meta}
    if "crs_note" in raster.meta:
        source["crs_note"] = raster.meta["crs_note"]
    method = (f"{resampling} (GDAL warp through rasterio) from the source grid onto cell "
              "centres of the local frame")
    return dst, extent, cell, source, method


def _import_xyz(src, frame, crop, cell_m, src_crs):
    from pyproj import CRS, Transformer

    pts = read_xyz(src)
    try:
        crs = CRS.from_user_input(src_crs or "EPSG:4326")
    except Exception as e:  # noqa: BLE001 - pyproj's CRSError
        raise ChartError(f"--src-crs {src_crs!r}: not a CRS: {e}") from None
    if crs.is_geographic and (np.abs(pts[:, 1]).max() > 90 or np.abs(pts[:, 0]).max() > 360):
        raise ChartError(f"{src}: columns: x y are not longitude latitude in degrees (values "
                         "beyond +-90/360); give --src-crs for projected soundings")
    to = Transformer.from_crs(crs, frame.crs, always_xy=True)
    e, n = to.transform(pts[:, 0], pts[:, 1])
    z = pts[:, 2]
    if not (n.min() <= 0.0 <= n.max() and e.min() <= 0.0 <= e.max()):
        raise ChartError(f"{src}: --origin {frame.lat_deg:g},{frame.lon_deg:g} lies outside the "
                         f"soundings (north {n.min():.0f} to {n.max():.0f} m, east "
                         f"{e.min():.0f} to {e.max():.0f} m from it)")
    if cell_m:
        cell = float(cell_m)
    else:  # mean spacing of the soundings over their bounding box
        area = max(np.ptp(n) * np.ptp(e), 1.0)
        cell = float(f"{math.sqrt(area / len(z)):.3g}")
    if not cell > 0:
        raise ChartError(f"--cell-m {cell_m!r}: must be > 0")
    extent = crop or (float(n.min()), float(n.max()), float(e.min()), float(e.max()))
    nr, nc = _grid_shape(extent, cell, src)
    n0, _n1, e0, _e1 = extent
    row = nr - 1 - np.floor((n - n0) / cell).astype(int)
    col = np.floor((e - e0) / cell).astype(int)
    ok = (row >= 0) & (row < nr) & (col >= 0) & (col < nc)
    if not ok.any():
        raise ChartError(f"{src}: no soundings inside --crop")
    total = np.zeros(nr * nc)
    count = np.zeros(nr * nc)
    idx = row[ok] * nc + col[ok]
    np.add.at(total, idx, z[ok])
    np.add.at(count, idx, 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        grid = np.where(count > 0, total / count, np.nan).reshape(nr, nc)
    extent = (n0, n0 + nr * cell, e0, e0 + nc * cell)
    source = {"file": str(src), "name": src.name, "sha256": _sha256(src), "format": "XYZ",
              "crs": crs.to_string(), "soundings": int(len(z)),
              "soundings_used": int(ok.sum())}
    method = ("block mean: the mean of the soundings inside each cell (cells without a sounding "
              "are holes)")
    return grid, extent, cell, source, method


# ---- ice draft profile along a track --------------------------------------------------------


def read_track_csv(path: Path) -> np.ndarray:
    """(n, 3) lat_deg, lon_deg, draft_m of an upward-looking sonar's track (header needed)."""
    cols = {"lat": ("lat", "lat_deg", "latitude"), "lon": ("lon", "lon_deg", "longitude"),
            "draft": ("draft", "draft_m", "ice_draft_m", "ice_draft")}
    return _read_named_csv(path, cols, ("lat", "lon", "draft"))


def _read_named_csv(path: Path, cols: dict, order) -> np.ndarray:
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise ChartError(f"{path}: cannot be read: {e}") from None
    rows = list(csv.reader(line for line in text.splitlines() if line.strip()
                           and not line.lstrip().startswith("#")))
    if not rows:
        raise ChartError(f"{path}: empty file")
    head = [h.strip().lower() for h in rows[0]]
    where = {}
    for key in order:
        hit = [i for i, h in enumerate(head) if h in cols[key]]
        if not hit:
            raise ChartError(f"{path}: header: no {key} column (one of "
                             f"{', '.join(cols[key])}); header is {rows[0]}")
        where[key] = hit[0]
    out = []
    for i, r in enumerate(rows[1:], 2):
        try:
            vals = [float(r[where[k]]) for k in order]
        except (ValueError, IndexError):
            raise ChartError(f"{path}:{i}: not numbers in the {', '.join(order)} columns: "
                             f"{r}") from None
        if not all(math.isfinite(v) for v in vals):
            raise ChartError(f"{path}:{i}: a value is not finite: {r}")
        out.append(vals)
    if len(out) < 2:
        raise ChartError(f"{path}: needs at least two rows of data")
    return np.array(out, float)


def extrude_profile(north_m, east_m, draft_m, grid_north, grid_east, width_m):
    """Draft on a grid from a profile along a track: each cell within width_m / 2 of the track
    takes the draft interpolated (linearly in along-track distance) at its nearest point on
    the track; cells farther off are NaN (open water)."""
    n = np.asarray(north_m, float)
    e = np.asarray(east_m, float)
    d = np.asarray(draft_m, float)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(n), np.diff(e)))])
    N, E = np.meshgrid(grid_north, grid_east, indexing="ij")
    best = np.full(N.shape, np.inf)
    along = np.zeros(N.shape)
    for k in range(len(n) - 1):
        dn, de = n[k + 1] - n[k], e[k + 1] - e[k]
        seg2 = dn * dn + de * de
        if seg2 == 0:
            continue
        u = np.clip(((N - n[k]) * dn + (E - e[k]) * de) / seg2, 0.0, 1.0)
        dist = np.hypot(N - (n[k] + u * dn), E - (e[k] + u * de))
        closer = dist < best
        best = np.where(closer, dist, best)
        along = np.where(closer, s[k] + u * (s[k + 1] - s[k]), along)
    draft = np.interp(along, s, d)
    return np.where(best <= 0.5 * width_m, draft, np.nan)


def import_ice_profile(track, frame: LocalFrame, out_dir, *, width_m: float, cell_m: float,
                       name: str | None = None, crop=None, command: str | None = None) -> dict:
    track = Path(track)
    if not track.is_file():
        raise ChartError(f"{track}: no such file")
    if not (width_m and width_m > 0):
        raise ChartError(f"--width-m {width_m!r}: must be > 0")
    if not (cell_m and cell_m > 0):
        raise ChartError(f"--cell-m {cell_m!r}: must be > 0")
    data = read_track_csv(track)
    if (data[:, 2] < 0).any():
        raise ChartError(f"{track}: draft: negative drafts (draft is positive down, metres "
                         "below the surface)")
    n, e = frame.to_local(data[:, 0], data[:, 1])
    half = 0.5 * width_m
    crop = _parse_crop(crop) if isinstance(crop, str) or crop is None else tuple(crop)
    extent = crop or (float(n.min() - half), float(n.max() + half), float(e.min() - half),
                      float(e.max() + half))
    nr, nc = _grid_shape(extent, cell_m, track)
    n0, e0 = extent[0], extent[2]
    gn = n0 + cell_m * (np.arange(nr)[::-1] + 0.5)
    ge = e0 + cell_m * (np.arange(nc) + 0.5)
    draft = extrude_profile(n, e, data[:, 2], gn, ge, width_m)
    if not np.isfinite(draft).any():
        raise ChartError(f"{track}: the track's swath misses the crop entirely")
    grid = Grid(-draft, cell_m, n0 + 0.5 * cell_m, e0 + 0.5 * cell_m)
    out_dir = Path(out_dir)
    stem = name or track.stem
    asc = write_asc(out_dir / f"{stem}.asc", grid)
    sidecar = {
        "grid": asc.name, "kind": "ice",
        "source": {"file": str(track), "name": track.name, "sha256": _sha256(track),
                   "format": "draft profile CSV (lat, lon, draft)", "crs": "EPSG:4326",
                   "points": int(len(data))},
        "origin": frame.describe(),
        "values": {"source_convention": "draft (positive down)", "detected_from": "CSV column",
                   "written": "elevation of the ice underside [m], positive up (-draft)"},
        "resampling": (f"extruded across the track: each cell within {half:g} m of the track "
                       "takes the draft at its nearest track point (linear along the track)"),
        "cell_m": cell_m, "width_m": width_m,
        "extent_m": {"north": [n0, n0 + nr * cell_m], "east": [e0, e0 + nc * cell_m],
                     "note": "cell edges in the local frame"},
        "shape": [nr, nc],
        "holes": {"policy": "nodata", "method": "cells off the swath are NODATA (open water)",
                  "holes": int((~np.isfinite(draft)).sum())},
        "command": command,
    }
    (out_dir / f"{stem}.json").write_text(json.dumps(sidecar, indent=2) + "\n")
    return sidecar


# ---- CLI ----------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m auvsil.terrain",
        description="Import real charts into the simulator's ESRI ASCII grids (docs/charts.md).")
    sub = p.add_subparsers(dest="cmd", required=True)
    im = sub.add_parser(
        "import", help="a bathymetry or ice-draft grid or soundings into DIR/NAME.asc + .json",
        description="Reprojects a chart to the local transverse Mercator frame centred on "
                    "--origin and writes DIR/NAME.asc (elevation, positive up) and its sidecar "
                    "DIR/NAME.json (source, CRS, origin, methods).")
    im.add_argument("src", help="GeoTIFF (.tif), netCDF (.nc, .grd), ESRI ASCII (.asc), BAG "
                                "(.bag) or XYZ soundings (.xyz, .csv, .txt: x y z per line)")
    im.add_argument("--origin", required=True, help="LAT,LON of the local frame's origin [deg]")
    im.add_argument("--out", required=True, help="output folder")
    im.add_argument("--name", help="file stem (default: the source's)")
    im.add_argument("--kind", choices=("bottom", "ice"), default="bottom",
                    help="bottom (default) or ice (a draft or ice-underside grid)")
    im.add_argument("--crop", help="NORTH_MIN,NORTH_MAX,EAST_MIN,EAST_MAX [m, local frame] "
                                   "(default: the source's whole footprint)")
    im.add_argument("--cell-m", type=float, help="cell size [m] (default: the source's, at the "
                                                 "origin; XYZ: the mean sounding spacing)")
    im.add_argument("--values", choices=("elevation", "depth", "draft"),
                    help="sign of the source's values, needed when its metadata does not say "
                         "(refused when it contradicts the metadata)")
    im.add_argument("--resampling", choices=RESAMPLING, default="bilinear",
                    help="raster resampling (default bilinear)")
    im.add_argument("--holes", choices=("fill", "refuse", "nodata"),
                    help="cells without data: fill (inverse-distance, default for bottom), "
                         "refuse, or nodata (default for ice: open water)")
    im.add_argument("--max-fill-m", type=float,
                    help="fill only holes within this distance of data [m] (default 10 cells)")
    im.add_argument("--variable", help="netCDF variable (default: elevation, z, depth, Band1)")
    im.add_argument("--src-crs", help="the source's CRS when the file lacks one (EPSG:4326, "
                                      "EPSG:32633, ...); XYZ default EPSG:4326 (lon lat z)")
    ip = sub.add_parser(
        "ice-profile", help="an ice draft profile along a track, extruded across it",
        description="Reads a CSV with lat, lon and draft columns (an upward-looking sonar's "
                    "profile) and writes an ice grid DIR/NAME.asc + .json: cells within "
                    "--width-m / 2 of the track take the draft of the nearest track point; "
                    "the rest is NODATA (open water).")
    ip.add_argument("track", help="CSV with a header: lat (lat_deg), lon (lon_deg), draft "
                                  "(draft_m) [deg, deg, m positive down]")
    ip.add_argument("--origin", required=True, help="LAT,LON of the local frame's origin [deg]")
    ip.add_argument("--width-m", type=float, required=True, help="swath width [m]")
    ip.add_argument("--cell-m", type=float, default=10.0, help="cell size [m] (default 10)")
    ip.add_argument("--crop", help="NORTH_MIN,NORTH_MAX,EAST_MIN,EAST_MAX [m] (default: the "
                                   "track's swath)")
    ip.add_argument("--out", required=True, help="output folder")
    ip.add_argument("--name", help="file stem (default: the track's)")
    return p


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    a = build_parser().parse_args(argv)
    command = "python -m auvsil.terrain " + " ".join(argv)
    try:
        frame = parse_origin(a.origin)
        if a.cmd == "import":
            side = import_chart(a.src, frame, a.out, name=a.name, kind=a.kind, crop=a.crop,
                                cell_m=a.cell_m, values=a.values, resampling=a.resampling,
                                holes=a.holes, max_fill_m=a.max_fill_m, variable=a.variable,
                                src_crs=a.src_crs, command=command)
        else:
            side = import_ice_profile(a.track, frame, a.out, width_m=a.width_m,
                                      cell_m=a.cell_m, name=a.name, crop=a.crop,
                                      command=command)
    except ChartError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    out = Path(a.out)
    print(json.dumps({"grid": str(out / side["grid"]), "sidecar": str(out / (Path(
        side["grid"]).stem + ".json")), "shape": side["shape"], "cell_m": side["cell_m"],
        "values": side["values"]["detected_from"]}))
    return 0
