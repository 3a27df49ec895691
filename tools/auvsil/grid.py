"""ESRI ASCII grids (``.asc``, docs/design.md "Terrain"): the one reader, writer and ``Grid`` of
the Python tools.

Elevation positive up; ``xllcorner`` = east, ``yllcorner`` = north (or ``xllcenter`` /
``yllcenter`` for the south-western cell centre); first data row northernmost; values at
cell centres; NODATA -> NaN (for an ice grid: open water).

``read_asc(path)`` is the strict reader of the C++ side (``common/world/src/asc.cpp``)
rule for rule: the same header keys, limits, number spelling and order of checks, so the
same file gives the same values or the same refusal with the same line and message
(``test/python/test_cpp_python_parity.py`` holds the two to it). A malformed grid raises
``GridError`` (a ``ScenarioError``) as ``FILE:LINE: reason``.

``write_asc(path, grid)`` writes the corner form with NODATA -9999; the same grid gives the
same file byte for byte.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ScenarioError

NODATA = -9999.0

#: What the reader accepts: the limits of the C++ parser (common/world, AscLimits).
ASC_MAX_CELLS = 50_000_000
ASC_MAX_DIM = 100_000
ASC_MAX_ABS_COORDINATE_M = 1e7
ASC_MAX_ABS_ELEVATION_M = 12_000.0
ASC_CELL_RANGE_M = (1e-3, 1e5)
ASC_HEADER_KEYS = ("ncols", "nrows", "xllcorner", "yllcorner", "xllcenter", "yllcenter",
                   "cellsize", "NODATA_value")


class GridError(ScenarioError):
    """A grid file that cannot be used; the message names the file, the line and the field."""


@dataclass
class Grid:
    """Elevations ``z[row, col]`` [m, positive up], row 0 northernmost, NaN = NODATA; cell
    centres at ``north[row]``, ``east[col]``."""

    z: np.ndarray
    cell_m: float
    south_m: float  # north of the southernmost cell centre
    west_m: float  # east of the westernmost cell centre
    path: Path | None = None  # the file it was read from

    @property
    def north(self) -> np.ndarray:
        """(nrows,) cell-centre north [m], decreasing."""
        nr = self.z.shape[0]
        return self.south_m + self.cell_m * np.arange(nr - 1, -1, -1)

    @property
    def east(self) -> np.ndarray:
        """(ncols,) cell-centre east [m], increasing."""
        return self.west_m + self.cell_m * np.arange(self.z.shape[1])

    @property
    def extent(self):
        """(east_min, east_max, north_min, north_max) of the cell edges [m], for imshow."""
        h = self.cell_m / 2
        nr, nc = self.z.shape
        return (self.west_m - h, self.west_m + (nc - 1) * self.cell_m + h,
                self.south_m - h, self.south_m + (nr - 1) * self.cell_m + h)

    def mesh(self):
        """(N, E) arrays shaped like z."""
        return np.meshgrid(self.north, self.east, indexing="ij")

    def max_gradient_deg(self) -> float:
        """Steepest slope between neighbouring cell centres [deg] (NaN cells ignored)."""
        z = self.z
        dn = np.abs(np.diff(z, axis=0))
        de = np.abs(np.diff(z, axis=1))
        m = max(np.nanmax(dn) if dn.size else 0.0, np.nanmax(de) if de.size else 0.0)
        return math.degrees(math.atan(m / self.cell_m))

    def sample(self, north_m, east_m) -> np.ndarray:
        """Bilinear value at points between the four nearest cell centres; NaN outside the
        cell centres' extent or where a corner of non-zero weight is NODATA."""
        north_m = np.asarray(north_m, float)
        east_m = np.asarray(east_m, float)
        nr, nc = self.z.shape
        fi = (self.north[0] - north_m) / self.cell_m  # fractional row from the north
        fj = (east_m - self.west_m) / self.cell_m
        inside = (fi >= 0) & (fi <= nr - 1) & (fj >= 0) & (fj <= nc - 1)
        i0 = np.clip(np.floor(np.nan_to_num(fi)).astype(int), 0, nr - 2)
        j0 = np.clip(np.floor(np.nan_to_num(fj)).astype(int), 0, nc - 2)
        a = np.clip(fi - i0, 0, 1)
        b = np.clip(fj - j0, 0, 1)
        z = self.z
        v = np.zeros(np.broadcast(a, b).shape)
        for w, zz in (((1 - a) * (1 - b), z[i0, j0]), ((1 - a) * b, z[i0, j0 + 1]),
                      (a * (1 - b), z[i0 + 1, j0]), (a * b, z[i0 + 1, j0 + 1])):
            v = v + np.where(w > 0, w * zz, 0.0)  # a corner of weight 0 may be NODATA
        return np.where(inside, v, np.nan)


# ---- reading ---------------------------------------------------------------------------

# A number as the C++ reader takes it: std::from_chars (general format) with an optional
# sign: no blanks, no '_', no hex, no nan/inf spelt out (those are refused as non-finite
# there too), and nothing that rounds to zero from a non-zero spelling (out of range).
_NUM = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"  # one way to match
_NUMBER = re.compile(_NUM)
_ROW = re.compile(rf"[ \t\r]*(?:{_NUM}(?:[ \t\r]+|\Z))*")  # a line of numbers only
_BLANKS = re.compile(r"[ \t\r]+")  # the C++ reader splits on these only


def _number(tok: str) -> float | None:
    """The finite value of a token, or None where the C++ reader refuses it."""
    if not _NUMBER.fullmatch(tok):
        return None
    v = float(tok)
    return v if math.isfinite(v) and (v != 0.0 or not _underflows(tok)) else None


def _underflows(tok: str) -> bool:
    """A non-zero spelling that rounds to 0 (from_chars reports it out of range)."""
    mant = tok.lower().split("e")[0]
    return any(c in "123456789" for c in mant)


def _split(line: str) -> list[str]:
    return [t for t in _BLANKS.split(line) if t]


def _is_data_line(first: str) -> bool:
    return (_number(first) is not None or first[0] in "-." or first[0].isdigit()
            or first.lower() in ("nan", "inf"))


def _integer(tok: str) -> int | None:
    v = _number(tok)
    if v is None or v != math.floor(v) or abs(v) > 1e15:
        return None
    return int(v)


def parse_asc_text(text: str, source) -> Grid:
    """The grid of ``.asc`` text; ``source`` names it in the GridError messages. The checks
    and their order are those of ``parse_asc`` in common/world/src/asc.cpp; a header that
    claims more cells than the limits is refused before anything is allocated for them."""
    lines = text.split("\n")  # as std::getline: a final newline ends the last line
    if lines and lines[-1] == "":
        lines.pop()

    def fail(lineno: int, msg: str):
        raise GridError(f"{source}:{lineno}: {msg}")

    have: dict[str, float] = {}  # ncols, nrows, x, y, cellsize, nodata
    x_center = y_center = False
    k = 0  # index of the line being read; its number is k + 1
    while True:
        if k >= len(lines):
            fail(k + 1, "unexpected end of file in the header (no data rows)")
        tok = _split(lines[k])
        if not tok:
            k += 1
            continue
        first = tok[0]
        if _is_data_line(first):
            break
        ln = k + 1
        if len(tok) != 2:
            fail(ln, f"header line must be 'key value', got '{lines[k]}'")
        key, val = first.lower(), tok[1]

        def dup(slot: str, _first=first, _ln=ln):
            if slot in have:
                fail(_ln, f"duplicate header key '{_first}'")

        if key in ("ncols", "nrows"):
            iv = _integer(val)
            if iv is None:
                fail(ln, f"{key} is not an integer: '{val}'")
            if iv < 2:
                fail(ln, f"{key} must be >= 2, got {iv}")
            if iv > ASC_MAX_DIM:
                fail(ln, f"{key} {iv} exceeds the limit {ASC_MAX_DIM}")
            dup(key)
            have[key] = iv
        elif key in ("xllcorner", "xllcenter", "yllcorner", "yllcenter"):
            dv = _number(val)
            if dv is None:
                fail(ln, f"{key} is not a finite number: '{val}'")
            if abs(dv) > ASC_MAX_ABS_COORDINATE_M:
                fail(ln, f"{key} is absurdly large")
            dup(key[0])
            have[key[0]] = dv
            if key[0] == "x":
                x_center = key.endswith("center")
            else:
                y_center = key.endswith("center")
        elif key == "cellsize":
            dup(key)
            dv = _number(val)
            if dv is None:
                fail(ln, f"cellsize is not a finite number: '{val}'")
            if dv <= 0.0:
                fail(ln, f"cellsize must be > 0, got {val}")
            lo, hi = ASC_CELL_RANGE_M
            if not lo <= dv <= hi:
                fail(ln, f"cellsize {dv:g} outside [{lo:g}, {hi:g}] m")
            have[key] = dv
        elif key == "nodata_value":
            dup("nodata")
            dv = _number(val)
            if dv is None:
                fail(ln, "NODATA_value is not a finite number")
            have["nodata"] = dv
        else:
            fail(ln, f"unknown header key '{first}' (allowed: {', '.join(ASC_HEADER_KEYS)})")
        k += 1
    ln = k + 1  # the first data line
    for slot, name in (("ncols", "ncols"), ("nrows", "nrows"), ("x", "xllcorner/xllcenter"),
                       ("y", "yllcorner/yllcenter"), ("cellsize", "cellsize")):
        if slot not in have:
            fail(ln, f"header lacks {name}")
    if x_center != y_center:
        fail(ln, "mixes xll/yll corner and center")
    nc, nr, cell = int(have["ncols"]), int(have["nrows"]), have["cellsize"]
    if nc * nr > ASC_MAX_CELLS:
        fail(ln, f"grid of {nc * nr} cells exceeds the limit {ASC_MAX_CELLS}")
    if max(nc, nr) * cell > ASC_MAX_ABS_COORDINATE_M:
        fail(ln, "grid extent is absurdly large")
    nodata = have.get("nodata")
    z = np.empty((nr, nc))
    row = 0
    for i in range(k, len(lines)):
        toks = _split(lines[i])
        if not toks:
            continue
        if row >= nr:
            fail(i + 1, f"more than nrows = {nr} data rows")
        if len(toks) != nc:
            fail(i + 1, f"data row {row + 1} has {len(toks)} values, ncols = {nc}")
        if _ROW.fullmatch(lines[i]):  # the common case, checked a row at a time
            vals = np.array([float(t) for t in toks])
            hole = vals == nodata if nodata is not None else np.zeros(nc, bool)
            bad = ~np.isfinite(vals) | (~hole & (np.abs(vals) > ASC_MAX_ABS_ELEVATION_M))
            if not bad.any() and not any(_underflows(toks[c]) for c in np.flatnonzero(vals == 0)):
                vals[hole] = math.nan
                z[row] = vals
                row += 1
                continue
        for c, t in enumerate(toks):  # find the first offender, in the C++ reader's order
            v = _number(t)
            if v is None:
                fail(i + 1, f"value {c + 1} '{t}' is not a finite number")
            if nodata is not None and v == nodata:
                v = math.nan
            elif abs(v) > ASC_MAX_ABS_ELEVATION_M:
                fail(i + 1, f"value {t} is an absurd elevation "
                            f"(|v| > {ASC_MAX_ABS_ELEVATION_M:g} m)")
            z[row, c] = v
        row += 1
    if row < nr:
        fail(len(lines), f"only {row} data rows, nrows = {nr}")
    half = 0.0 if x_center else 0.5 * cell
    return Grid(z, cell, have["y"] + half, have["x"] + half)


def read_asc(path) -> Grid:
    """The grid of an ``.asc`` file (parse_asc_text); GridError for a missing, unreadable,
    binary or malformed file."""
    path = Path(path)
    try:
        if path.is_dir():
            raise GridError(f"{path}: grid file is a directory, not a file")
        if path.exists() and not path.is_file():  # a FIFO or a device would block or never end
            raise GridError(f"{path}: grid file is not a regular file")
        data = path.read_bytes()
    except OSError as e:
        raise GridError(f"{path}: grid cannot be read: {e.strerror}") from e
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise GridError(f"{path}:{line}: not a text grid (byte {data[e.start]:#04x} at offset "
                        f"{e.start})") from None
    g = parse_asc_text(text, path)
    g.path = path
    return g


# ---- writing ---------------------------------------------------------------------------


def write_asc(path, grid: Grid, decimals: int = 2) -> Path:
    """Writes an ESRI ASCII grid (xllcorner/yllcorner, NODATA -9999)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    nr, nc = grid.z.shape
    if nr < 2 or nc < 2:
        raise ValueError("a grid needs at least 2 x 2 cells")
    if not grid.cell_m > 0:
        raise ValueError("cell size must be > 0")
    z = np.round(np.asarray(grid.z, float), decimals)
    if np.any(np.isinf(z)):
        raise ValueError("grid holds infinite values")
    half = 0.5 * grid.cell_m
    lines = [
        f"ncols {nc}",
        f"nrows {nr}",
        f"xllcorner {_num(grid.west_m - half)}",
        f"yllcorner {_num(grid.south_m - half)}",
        f"cellsize {_num(grid.cell_m)}",
        f"NODATA_value {int(NODATA)}",
    ]
    fmt = f"{{:.{decimals}f}}"
    for row in z:
        lines.append(
            " ".join(str(int(NODATA)) if math.isnan(v) else _trim(fmt.format(v)) for v in row)
        )
    path.write_text("\n".join(lines) + "\n")
    return path


def _num(v: float) -> str:
    return _trim(f"{v:.6f}")


def _trim(s: str) -> str:
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s
