"""Writes salish_topobathy.tif, the real chart of the test suite, from the sample grid that
matplotlib ships (mpl-data/sample_data/topobathy.npz; provenance in README.md here).

    .venv/bin/python config/charts/make_salish_topobathy.py [OUT.tif]

The npz gives elevations [m, positive up] at cell centres with latitude and longitude
vectors (longitude 0..360 east). Its cells are square in spherical Mercator (the latitude
steps equal the longitude step in Mercator y, checked below), so the GeoTIFF is written in
EPSG:3857 with the exact cell size, rows north first; nothing is resampled. Same input, same
bytes (no time stamp in the file).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

R_WEB_MERCATOR_M = 6378137.0  # EPSG:3857 sphere radius


def sample_grid():
    """(elevation [m] rows south first, latitude [deg], longitude [deg east, -180..180])."""
    import matplotlib.cbook as cbook

    with np.load(cbook.get_sample_data("topobathy.npz", asfileobj=False)) as d:
        z = np.asarray(d["topo"], float)
        lat = np.asarray(d["latitude"], float)
        lon = np.asarray(d["longitude"], float)
    return z, lat, np.where(lon > 180.0, lon - 360.0, lon)


def mercator_transform(lat, lon):
    """The affine transform of the grid in EPSG:3857 and the largest misfit [m] of a cell
    centre from it (float32 rounding of the npz's coordinates)."""
    from affine import Affine

    x = R_WEB_MERCATOR_M * np.radians(lon)
    y = R_WEB_MERCATOR_M * np.log(np.tan(np.pi / 4 + np.radians(lat) / 2))
    i, j = np.arange(len(y)), np.arange(len(x))
    dy, y0 = np.polyfit(i, y, 1)
    dx, x0 = np.polyfit(j, x, 1)
    misfit = max(np.abs(y - (y0 + dy * i)).max(), np.abs(x - (x0 + dx * j)).max())
    top = y0 + dy * (len(y) - 1)  # northernmost centre
    return Affine(dx, 0.0, x0 - dx / 2, 0.0, -dy, top + dy / 2), float(misfit)


def write(path) -> Path:
    import rasterio

    z, lat, lon = sample_grid()
    transform, misfit = mercator_transform(lat, lon)
    if misfit > 50.0:
        raise SystemExit(f"the sample grid is not regular in spherical Mercator ({misfit:.0f} m)")
    path = Path(path)
    with rasterio.open(path, "w", driver="GTiff", width=z.shape[1], height=z.shape[0], count=1,
                       dtype="float32", crs="EPSG:3857", transform=transform, nodata=-9999.0,
                       compress="deflate", predictor=3) as ds:
        ds.write(z[::-1].astype("float32"), 1)  # rows north first
        ds.set_band_description(1, "elevation")
        ds.update_tags(1, units="m", positive="up",
                       source="matplotlib mpl-data/sample_data/topobathy.npz")
    return path


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_name("salish_topobathy.tif")
    print(write(out))
