"""Chart import (auvsil.charts, ``python -m auvsil.terrain import``): synthetic GeoTIFF,
netCDF, ESRI ASCII, BAG and XYZ charts of known geometry, checked after reprojection
against positions computed independently (geodesic distance and azimuth from the origin,
pyproj.Geod), and the committed real chart (config/charts)."""

from __future__ import annotations

import json
import subprocess
import sys

import h5netcdf
import numpy as np
import pyproj
import pytest
import rasterio
from affine import Affine
from auvsil.charts import ChartError, LocalFrame, import_chart, import_ice_profile
from auvsil.grid import read_asc
from conftest import REPO

LAT0, LON0 = 60.0, 5.0  # a high latitude: degrees of longitude are half a degree of latitude
GEOD = pyproj.Geod(ellps="WGS84")
PEAK = (60.012, 5.03)  # lat, lon of the synthetic seamount: 1.34 km north, 1.67 km east


def geodesic_ne(lat, lon, lat0=LAT0, lon0=LON0):
    """North/east [m] of a point from the origin by geodesic distance and azimuth."""
    lat, lon = np.broadcast_arrays(np.asarray(lat, float), np.asarray(lon, float))
    az, _, d = GEOD.inv(np.full(lat.size, lon0), np.full(lat.size, lat0), lon.ravel(),
                        lat.ravel())
    az, d = np.reshape(az, lat.shape), np.reshape(d, lat.shape)
    return d * np.cos(np.radians(az)), d * np.sin(np.radians(az))


def seamount(lat, lon):
    """Elevation [m]: -400 plus a 150 m bump of 600 m radius at PEAK (broad enough to be
    sampled by a 0.002 deg grid)."""
    n, e = geodesic_ne(lat, lon, *PEAK)
    return -400.0 + 150.0 * np.exp(-(n**2 + e**2) / (2 * 600.0**2))


def geographic_grid(step_lat=0.002, step_lon=0.004):
    """Cell-centre latitudes (north first) and longitudes covering about 9 x 9 km."""
    lat = LAT0 + 0.04 - step_lat * (np.arange(41) + 0.5)
    lon = LON0 - 0.08 + step_lon * (np.arange(41) + 0.5)
    return lat, lon


def write_tif(path, z, transform, crs, **tags):
    with rasterio.open(path, "w", driver="GTiff", width=z.shape[1], height=z.shape[0], count=1,
                       dtype="float64", crs=crs, transform=transform, nodata=-9999.0) as ds:
        ds.write(np.where(np.isnan(z), -9999.0, z), 1)
        if tags:
            ds.update_tags(1, **tags)
    return path


def geographic_tif(path, **tags):
    lat, lon = geographic_grid()
    LAT, LON = np.meshgrid(lat, lon, indexing="ij")
    t = Affine(0.004, 0, LON0 - 0.08, 0, -0.002, LAT0 + 0.04)
    return write_tif(path, seamount(LAT, LON), t, "EPSG:4326", **tags)


def bump_centroid(grid):
    """(north, east) centroid of the bump (elevation above -400 m): accurate to metres for a
    bilinear resampling of the sampled bump, whatever the source's cell size."""
    w = np.clip(np.nan_to_num(grid.z, nan=-400.0) + 400.0, 0.0, None)
    N, E = np.meshgrid(grid.north, grid.east, indexing="ij")
    return float((w * N).sum() / w.sum()), float((w * E).sum() / w.sum())


def check_seamount(grid, tol_m):
    """The peak sits where geodesy puts it, and every cell matches the analytic surface."""
    n_exp, e_exp = geodesic_ne(*PEAK)
    n, e = bump_centroid(grid)
    assert abs(n - n_exp) < tol_m and abs(e - e_exp) < tol_m, ((n, e), (n_exp, e_exp))
    frame = LocalFrame(LAT0, LON0)
    N, E = np.meshgrid(grid.north, grid.east, indexing="ij")
    lat, lon = frame.to_geographic(N, E)
    return np.nanmax(np.abs(grid.z - seamount(lat, lon)))


def test_geotiff_in_degrees_lands_where_geodesy_says(tmp_path):
    src = geographic_tif(tmp_path / "sea.tif", positive="up")
    side = import_chart(src, LocalFrame(LAT0, LON0), tmp_path / "out", cell_m=50.0)
    g = read_asc(tmp_path / "out" / "sea.asc")
    assert g.cell_m == 50.0
    # The peak is 1.34 km north and 1.67 km east: treating degrees of longitude as degrees of
    # latitude (or ignoring cos(lat)) would put it 1.7 km off; every cell within 5 m of the
    # analytic surface (bilinear between source nodes 222 m apart: ~2.5 m).
    assert check_seamount(g, 15.0) < 5.0
    # The grid spans the footprint: longitudes 4.92 to 5.084 E (4.47 km west, 4.69 km east).
    west, east = geodesic_ne(LAT0, 4.92)[1], geodesic_ne(LAT0, 5.084)[1]
    assert west < g.east[0] - 25.0 < west + 60.0 and east - 60.0 < g.east[-1] + 25.0 < east
    assert side["origin"]["proj"].startswith("+proj=tmerc +lat_0=60 +lon_0=5 ")
    assert side["values"]["source_convention"] == "elevation"
    assert side["source"]["crs"] == "EPSG:4326" and side["holes"]["holes"] == 0


def test_netcdf_gebco_layout_and_depth_positive_sign(tmp_path):
    lat, lon = geographic_grid()
    LAT, LON = np.meshgrid(lat, lon, indexing="ij")
    z = seamount(LAT, LON)
    for var, attrs, values in (("elevation", {"positive": "up", "units": "m"}, z),
                               ("depth", {"positive": "down", "units": "m"}, -z)):
        path = tmp_path / f"{var}.nc"
        with h5netcdf.File(path, "w") as f:
            f.dimensions = {"lat": len(lat), "lon": len(lon)}
            v = f.create_variable("lat", ("lat",), "f8")
            v[:] = lat[::-1]  # GEBCO: latitudes ascending
            v.attrs.update({"units": "degrees_north", "standard_name": "latitude"})
            v = f.create_variable("lon", ("lon",), "f8")
            v[:] = lon
            v.attrs.update({"units": "degrees_east", "standard_name": "longitude"})
            v = f.create_variable(var, ("lat", "lon"), "f4")
            v[:] = values[::-1]
            v.attrs.update(attrs)
        side = import_chart(path, LocalFrame(LAT0, LON0), tmp_path / var, cell_m=50.0)
        g = read_asc(tmp_path / var / f"{var}.asc")
        assert check_seamount(g, 15.0) < 5.0, var  # a missed sign would make the peak a pit
        assert side["values"]["source_convention"] == ("elevation" if var == "elevation"
                                                        else "depth")
        assert "positive" in side["values"]["detected_from"]


def test_projected_esri_ascii_needs_its_crs(tmp_path):
    # UTM 32N: a plane z = -300 + 0.02 northing_offset - 0.01 easting_offset around the origin.
    utm = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    x0, y0 = utm.transform(LON0, LAT0)
    cell = 100.0
    xs = x0 - 3000 + cell * (np.arange(60) + 0.5)
    ys = y0 + 3000 - cell * (np.arange(60) + 0.5)
    X, Y = np.meshgrid(xs, ys)
    z = -300 + 0.02 * (Y - y0) - 0.01 * (X - x0)
    lines = [f"ncols {len(xs)}", f"nrows {len(ys)}", f"xllcorner {x0 - 3000:.3f}",
             f"yllcorner {y0 - 3000:.3f}", f"cellsize {cell}", "NODATA_value -9999"]
    lines += [" ".join(f"{v:.4f}" for v in row) for row in z]
    src = tmp_path / "utm.asc"
    src.write_text("\n".join(lines) + "\n")
    with pytest.raises(ChartError, match="crs.*--src-crs"):
        import_chart(src, LocalFrame(LAT0, LON0), tmp_path / "o", values="elevation")
    import_chart(src, LocalFrame(LAT0, LON0), tmp_path / "o", values="elevation",
                 src_crs="EPSG:32632", cell_m=50.0, crop=(-2000, 2000, -2000, 2000))
    g = read_asc(tmp_path / "o" / "utm.asc")
    N, E = np.meshgrid(g.north, g.east, indexing="ij")
    # UTM grid north is 2.6 deg off true north at 5 E (zone centre 9 E): the local grid must
    # turn the plane by that convergence. Expected value from each cell's UTM position.
    lat, lon = LocalFrame(LAT0, LON0).to_geographic(N, E)
    X, Y = utm.transform(lon, lat)
    expect = -300 + 0.02 * (Y - y0) - 0.01 * (X - x0)
    assert np.abs(g.z - expect).max() < 0.05
    ignoring_convergence = -300 + 0.02 * N - 0.01 * E
    assert np.abs(g.z - ignoring_convergence).max() > 1.0  # the test can tell the difference
    # The same file with a .prj needs no flag.
    crs = pyproj.CRS.from_epsg(32632)
    (tmp_path / "utm.prj").write_text(crs.to_wkt("WKT1_ESRI"))
    side = import_chart(src, LocalFrame(LAT0, LON0), tmp_path / "p", values="elevation",
                        cell_m=50.0, crop=(-2000, 2000, -2000, 2000))
    assert "32632" in side["source"]["crs"] or "UTM zone 32N" in side["source"]["crs_wkt"]
    # Only the crop's window of the source is read (4 km of its 6 km, plus a margin).
    win = side["source"]["window_read"]
    assert 40 <= win["cols"] <= 50 and 40 <= win["rows"] <= 50 and win["col"] >= 5


def test_bag_is_elevation_positive_up(tmp_path):
    from rasterio.shutil import copy

    utm = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    plat, plon = PEAK
    px, py = utm.transform(plon, plat)
    x0, y0 = utm.transform(LON0, LAT0)
    cell = 20.0
    xs = x0 - 1000 + cell * (np.arange(250) + 0.5)
    ys = y0 + 4000 - cell * (np.arange(250) + 0.5)
    X, Y = np.meshgrid(xs, ys)
    z = -400 + 150 * np.exp(-((X - px) ** 2 + (Y - py) ** 2) / (2 * 600.0**2))
    tif = write_tif(tmp_path / "s.tif", z, Affine(cell, 0, x0 - 1000, 0, -cell, y0 + 4000),
                    "EPSG:32632")
    copy(tif, tmp_path / "survey.bag", driver="BAG")
    side = import_chart(tmp_path / "survey.bag", LocalFrame(LAT0, LON0), tmp_path / "o",
                        cell_m=25.0)
    assert side["values"]["detected_from"].startswith("BAG")
    g = read_asc(tmp_path / "o" / "survey.asc")
    n, e = bump_centroid(g)
    n_exp, e_exp = geodesic_ne(*PEAK)
    assert abs(n - n_exp) < 5.0 and abs(e - e_exp) < 5.0
    assert abs(np.nanmax(g.z) - (-250.0)) < 1.0


def test_xyz_soundings_block_mean_and_filled_holes(tmp_path):
    rng = np.random.default_rng(4)
    lat = LAT0 + rng.uniform(-0.02, 0.02, 6000)
    lon = LON0 + rng.uniform(-0.04, 0.04, 6000)
    depth = -seamount(lat, lon)  # soundings: positive down
    lines = ["lon lat depth"] + [f"{a:.7f},{b:.7f},{c:.2f}" for a, b, c in zip(lon, lat, depth,
                                                                              strict=True)]
    src = tmp_path / "sound.xyz"
    src.write_text("\n".join(lines) + "\n")
    with pytest.raises(ChartError, match="--values"):
        import_chart(src, LocalFrame(LAT0, LON0), tmp_path / "o")
    side = import_chart(src, LocalFrame(LAT0, LON0), tmp_path / "o", values="depth",
                        cell_m=60.0, crop=(-2000, 2000, -2000, 2000))
    g = read_asc(tmp_path / "o" / "sound.asc")
    assert side["source"]["soundings"] == 6000
    assert side["holes"]["policy"] == "fill" and side["holes"]["filled_cells"] > 0
    assert np.isfinite(g.z).all()
    N, E = np.meshgrid(g.north, g.east, indexing="ij")
    lat_c, lon_c = LocalFrame(LAT0, LON0).to_geographic(N, E)
    err = np.abs(g.z - seamount(lat_c, lon_c))
    # Mean of the ~1 sounding of a 60 m cell, or the fill between them, against the value at
    # the cell centre on slopes up to 0.15: a few metres; a sign error is off by 800 m, a
    # wrong projection (cos(lat) ignored) by up to 150 m.
    assert np.median(err) < 0.5 and np.percentile(err, 95) < 3.0 and err.max() < 10.0


def test_holes_filled_or_refused_and_ice_keeps_open_water(tmp_path):
    lat, lon = geographic_grid()
    LAT, LON = np.meshgrid(lat, lon, indexing="ij")
    z = seamount(LAT, LON)
    z[12:16, 25:30] = np.nan  # a 4 x 5 cell gap in the survey over the seamount's top
    src = write_tif(tmp_path / "gap.tif", z, Affine(0.004, 0, LON0 - 0.08, 0, -0.002,
                                                    LAT0 + 0.04), "EPSG:4326", positive="up")
    frame = LocalFrame(LAT0, LON0)
    with pytest.raises(ChartError, match="cells without data"):
        import_chart(src, frame, tmp_path / "r", cell_m=50.0, holes="refuse")
    with pytest.raises(ChartError, match="farther than --max-fill-m 100 m"):
        import_chart(src, frame, tmp_path / "m", cell_m=50.0, max_fill_m=100.0)  # a 0.9 km gap
    side = import_chart(src, frame, tmp_path / "f", cell_m=50.0)
    g = read_asc(tmp_path / "f" / "gap.asc")
    assert side["holes"]["filled_cells"] > 0 and np.isfinite(g.z).all()
    n_peak, e_peak = geodesic_ne(*PEAK)
    top = g.sample(n_peak, e_peak)
    # Filled from the ring of survey cells round the gap (about -287 m, 450 m from the top):
    # not the lost top (-250 m), not the fill value 0, not the floor (-400 m).
    assert -310.0 < top < -265.0, top
    # As ice (draft positive down given by the flag): the gap stays open water.
    side = import_chart(src, frame, tmp_path / "i", cell_m=50.0, kind="ice")
    g = read_asc(tmp_path / "i" / "gap.asc")
    assert np.isnan(g.sample(n_peak, e_peak)) and side["holes"]["policy"] == "nodata"
    assert side["values"]["written"].startswith("elevation")


def test_ice_draft_grid_sign_and_profile_extrusion(tmp_path):
    lat, lon = geographic_grid()
    LAT, LON = np.meshgrid(lat, lon, indexing="ij")
    n, _ = geodesic_ne(LAT, LON)
    draft = 20.0 + 0.002 * (n + 4000.0)  # 12 m at the south edge to 28 m at the north
    src = write_tif(tmp_path / "draft.tif", draft, Affine(0.004, 0, LON0 - 0.08, 0, -0.002,
                                                          LAT0 + 0.04), "EPSG:4326")
    frame = LocalFrame(LAT0, LON0)
    with pytest.raises(ChartError, match="--values"):
        import_chart(src, frame, tmp_path / "o", kind="ice")
    import_chart(src, frame, tmp_path / "o", kind="ice", values="draft", cell_m=100.0)
    g = read_asc(tmp_path / "o" / "draft.asc")
    assert abs(g.sample(1000.0, 0.0) - (-(20.0 + 0.002 * 5000.0))) < 0.2
    # A profile along a track heading north-east: draft 10 m rising to 30 m over ~2.8 km.
    track = tmp_path / "uls.csv"
    pts = [(0.0, 0.0, 10.0), (2000.0, 2000.0, 30.0)]
    rows = ["lat_deg,lon_deg,draft_m"]
    for nn, ee, d in pts:
        la, lo = frame.to_geographic(nn, ee)
        rows.append(f"{float(la):.8f},{float(lo):.8f},{d}")
    track.write_text("\n".join(rows) + "\n")
    side = import_ice_profile(track, frame, tmp_path / "p", width_m=400.0, cell_m=20.0)
    g = read_asc(tmp_path / "p" / "uls.asc")
    # Half-way along the track: 20 m draft; 150 m across it (inside the 200 m half-width):
    # the same draft; 300 m across: open water.
    assert abs(g.sample(1000.0, 1000.0) - (-20.0)) < 0.3
    off = 150.0 / np.sqrt(2.0)
    assert abs(g.sample(1000.0 + off, 1000.0 - off) - (-20.0)) < 0.3
    far = 300.0 / np.sqrt(2.0)
    assert np.isnan(g.sample(1000.0 + far, 1000.0 - far))
    assert side["width_m"] == 400.0 and side["holes"]["holes"] > 0


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "auvsil.terrain", *args], capture_output=True,
                          text=True, cwd=REPO, env={"PYTHONPATH": str(REPO / "tools"),
                                                    "PATH": "/usr/bin:/bin"})


def test_cli_bad_inputs_name_file_and_field(tmp_path):
    src = geographic_tif(tmp_path / "sea.tif")
    (tmp_path / "chart.foo").write_text("1 2 3\n")
    allnan = write_tif(tmp_path / "nan.tif", np.full((5, 5), np.nan),
                       Affine(0.01, 0, LON0 - 0.02, 0, -0.01, LAT0 + 0.02), "EPSG:4326",
                       positive="up")
    cases = [
        (("import", str(tmp_path / "chart.foo"), "--origin", "60,5", "--out", str(tmp_path)),
         "chart.foo: format"),
        (("import", str(src), "--origin", "61,5", "--out", str(tmp_path), "--values",
          "elevation"), "lies outside the source"),
        (("import", str(src), "--origin", "60,5", "--out", str(tmp_path), "--values",
          "elevation", "--crop=0,0,-100,100"), "empty crop"),
        (("import", str(src), "--origin", "60,5", "--out", str(tmp_path), "--values",
          "elevation", "--crop=50000,60000,0,100"), "--crop lies outside"),
        (("import", str(src), "--origin", "60,5", "--out", str(tmp_path)), "give --values"),
        (("import", str(allnan), "--origin", "60,5", "--out", str(tmp_path)), "NODATA"),
        (("import", str(src), "--origin", "sixty,5", "--out", str(tmp_path)), "--origin"),
    ]
    for args, msg in cases:
        r = run_cli(*args)
        assert r.returncode == 2, (args, r.stdout, r.stderr)
        assert msg in r.stderr, (msg, r.stderr)
    assert not list(tmp_path.glob("*.asc"))  # nothing written on an error
    r = run_cli("import", str(src), "--origin", "60.0,5.0", "--out", str(tmp_path / "ok"),
                "--values", "elevation", "--cell-m", "100")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    side = json.loads((tmp_path / "ok" / "sea.json").read_text())
    assert out["shape"] == side["shape"] and side["command"].startswith(
        "python -m auvsil.terrain import")
    for sub in ("import", "ice-profile"):
        h = run_cli(sub, "--help")
        assert h.returncode == 0 and "--origin" in h.stdout


# ---- the real chart ---------------------------------------------------------------------

CHART = REPO / "config" / "charts" / "salish_topobathy.tif"


def test_committed_chart_is_matplotlibs_sample_unchanged(tmp_path):
    sys.path.insert(0, str(CHART.parent))
    try:
        import make_salish_topobathy as make
    finally:
        sys.path.pop(0)
    z, lat, lon = make.sample_grid()
    with rasterio.open(CHART) as ds:
        got = ds.read(1)[::-1]
        t = ds.transform
        assert ds.crs.to_epsg() == 3857
    assert np.array_equal(got, z.astype("float32"))
    # Cell centres of the file against the npz's coordinates: within the npz's float32
    # rounding (7 m), far below the 3.7 km cells.
    x = t.c + t.a * (np.arange(len(lon)) + 0.5)
    y = t.f + t.e * (np.arange(len(lat)) + 0.5)
    to = pyproj.Transformer.from_crs("EPSG:3857", "EPSG:4326", always_xy=True)
    lon_f, _ = to.transform(x, np.full_like(x, y[0]))
    _, lat_f = to.transform(np.full_like(y, x[0]), y)
    assert np.abs(lon_f - lon).max() < 1e-4 and np.abs(lat_f[::-1] - lat).max() < 1e-4
    assert make.write(tmp_path / "again.tif").read_bytes() == CHART.read_bytes()


def test_real_chart_imports_at_its_values():
    out = REPO / "config" / "scenarios" / "terrain" / "salish_strait_bottom.asc"
    side = json.loads(out.with_suffix(".json").read_text())
    g = read_asc(out)
    frame = LocalFrame(side["origin"]["lat_deg"], side["origin"]["lon_deg"])
    sys.path.insert(0, str(CHART.parent))
    try:
        import make_salish_topobathy as make
    finally:
        sys.path.pop(0)
    z, lat, lon = make.sample_grid()
    # Every source node inside the grid: the imported grid holds its value there (bilinear
    # between nodes 3.7 km apart: at a node the value is the node's, within cell offsets).
    LAT, LON = np.meshgrid(lat, lon, indexing="ij")
    n, e = frame.to_local(LAT, LON)
    inside = ((n > g.north[-1] + 200) & (n < g.north[0] - 200) & (e > g.east[0] + 200)
              & (e < g.east[-1] - 200))
    assert inside.sum() >= 4
    got = g.sample(n[inside], e[inside])
    assert np.abs(got - z[inside]).max() < 25.0, np.abs(got - z[inside])
    assert side["source"]["sha256"] == __import__("hashlib").sha256(
        CHART.read_bytes()).hexdigest()
