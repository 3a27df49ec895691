"""Plots of a run: ``python -m auvsil.plot LOG --out DIR [--scenario FILE]``.

Writes into DIR (with ``--metrics FILE`` also ``DIR/report.html``, the metrics
table and these plots on one page):

- ``top.png``: top view (east right, north up) over the shaded bottom grid,
  the ice cover, waypoints and circles, the path coloured by CAS mode;
- ``lateral.png``: lateral view along the track (thesis figures 11.2, 11.4, ...):
  bottom profile under the path, ice underside, vehicle depth, the critical
  band over bottom and under ice, RA (reflexive avoidance) and EF (edge
  follower) marks where those modes start;
- ``timeseries.png``: altitude, depth, pitch, heading, fins, clearance, CAS mode;
- ``view3d.png``: 3-D view of the terrain and the path;
- ``fls.png``: contact sheet of FLS images (FLS_IMAGE carries PNG pictures);
- ``navigation.png``: navigation error (truth minus STATE_EST) north, east and down with
  the filter's 3-sigma band from NAV_STATUS, and the time since the last DVL update (runs
  with ``navigation: ains``; docs/navigation.md).
- ``view3d.html``: the interactive 3-D view (auvsil.viewer: terrain, ice, path by CAS
  mode, FLS fans over time), self-contained, opened from disk.

A plot whose data is missing from the log is skipped. The scenario (terrain,
waypoints, critical distance) comes from ``--scenario``, else from
``scenario.yaml`` beside the log when there is one; without it the bottom under
the path is depth + true altitude from CLEARANCE_TRUTH. Latitude and longitude (the top view's
top and right axes) come from the log's own RUN_INFO (auvsil.run_info), not from the scenario:
a run without a geographic origin has none; only a log written before RUN_INFO existed takes
the scenario's origin.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.colors import LightSource  # noqa: E402

from .grid import Grid, read_asc  # noqa: E402
from .logs import Log, LogError, read_log  # noqa: E402
from .metrics import MODE_NAMES, default_critical_distance_m, nav_errors, nav_nees  # noqa: E402
from .scenario import ScenarioError, load_scenario  # noqa: E402

MODE_COLOURS = {0: "#7f7f7f", 1: "#1f77b4", 2: "#d62728", 3: "#9467bd", 4: "#2ca02c",
                5: "#ff7f0e", -1: "#000000"}
MAX_POINTS = 20000


def _decimate(n: int, max_points: int = MAX_POINTS) -> np.ndarray:
    step = max(1, int(math.ceil(n / max_points)))
    idx = np.arange(0, n, step)
    if n and idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    return idx


class RunData:
    """What the plots need, pulled from a log (and a scenario) once."""

    def __init__(self, log: Log, scenario=None):
        self.log = log
        self.scenario = scenario
        st = log.get("STATE_TRUTH")
        if not len(st):
            st = log.get("STATE_EST")
        self.st = st
        self.t = st.t_s
        self.n, self.e, self.d = st.north_m, st.east_m, st.depth_m
        self.cas = log.get("CAS_STATUS")
        self.mode = self._mode_at(self.t)
        self.clr = log.get("CLEARANCE_TRUTH")
        self.gd = log.get("GUIDANCE")
        self.ref = log.get("AUTOPILOT_REF")
        self.bottom = self.ice = None
        self.crit = default_critical_distance_m()
        self.min_surface = None
        self.waypoints = np.zeros((0, 3))
        if scenario is not None:
            self.crit = scenario.cas.critical_distance_m
            self.min_surface = scenario.cas.min_surface_distance_m
            self.waypoints = np.array([[w.north_m, w.east_m, w.altitude_m]
                                       for w in scenario.waypoints]).reshape(-1, 3)
            self.bottom, self.ice = terrain_grids(scenario)
        elif len(self.cas):
            cd = self.cas.critical_distance_m
            cd = cd[cd > 0]
            if len(cd):
                self.crit = float(cd[-1])
        if not len(self.waypoints) and len(self.gd):
            ends = np.stack([self.gd.leg_end_north_m, self.gd.leg_end_east_m,
                             self.gd.altitude_ref_m], axis=1)[self.gd.waypoint_index >= 0]
            if len(ends):
                keep = np.append(True, np.any(np.diff(ends[:, :2], axis=0) != 0, axis=1))
                self.waypoints = ends[keep]
        self.start = (self.n[0], self.e[0]) if len(self.t) else None
        self.run_info, self.origin = run_origin(log, scenario)

    def _mode_at(self, t):
        if not len(self.cas):
            return np.full(len(t), -1)
        k = np.searchsorted(self.cas.t_s, t, side="right") - 1
        return np.where(k >= 0, self.cas.mode[np.maximum(k, 0)], -1).astype(int)

    def along_track(self):
        """Cumulative horizontal distance travelled [m] at each state sample."""
        if not len(self.t):
            return np.zeros(0)
        return np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(self.n), np.diff(self.e)))])

    def bottom_depth(self):
        """Depth of the bottom under the vehicle [m, positive down]."""
        if self.bottom is not None:
            z = self.bottom.sample(self.n, self.e)
            if np.isfinite(z).any():
                return -z
        if len(self.clr):
            return self.d + np.interp(self.t, self.clr.t_s, self.clr.altitude_m)
        return None

    def ice_depth(self):
        if self.ice is not None:
            return -self.ice.sample(self.n, self.e)
        return None

    def mode_starts(self, code):
        """Times when the CAS entered mode ``code``."""
        if not len(self.cas):
            return np.zeros(0)
        m = self.cas.mode
        enter = np.flatnonzero((m == code) & np.append(True, m[1:] != m[:-1]))
        return self.cas.t_s[enter]


def run_origin(log: Log, scenario=None):
    """(RunInfo or None, (lat_deg, lon_deg) or None): the log's RUN_INFO and its origin; a log
    without RUN_INFO (older than it) takes the scenario's origin. Inconsistent RUN_INFO messages
    give no origin and a warning: the plots go on in metres."""
    from .run_info import RunInfoError, read_run_info

    try:
        info = read_run_info(log)
    except RunInfoError as e:
        print(f"warning: {e}; no latitude and longitude in the plots", file=sys.stderr)
        return None, None
    if info is not None:
        return info, info.origin
    origin = getattr(scenario, "origin", None)
    return None, (tuple(origin) if origin else None)


def terrain_grids(scenario) -> tuple[Grid | None, Grid | None]:
    """The scenario's bottom and ice grids (read, or generated by auvsil.terrain)."""
    bottom = ice = None
    t = scenario.terrain
    if t.bottom is not None:
        bottom = read_asc(t.bottom)
    if t.ice is not None:
        ice = read_asc(t.ice)
    if bottom is None and t.generator is not None:
        try:
            import tempfile

            from .scenario import expand_generator

            with tempfile.TemporaryDirectory() as tmp:
                files = expand_generator(t.generator, Path(tmp), scenario.seed)
                bottom = read_asc(files["bottom"])
                if files.get("ice") and ice is None:
                    ice = read_asc(files["ice"])
        except Exception as e:  # noqa: BLE001 - plots go on without terrain
            print(f"warning: terrain generator failed, no terrain in plots: {e}",
                  file=sys.stderr)
    return bottom, ice


def _mode_legend(ax, modes_present):
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=MODE_COLOURS[m], lw=2.5,
                      label=MODE_NAMES.get(m, "no CAS status"))
               for m in sorted(modes_present)]
    if handles:
        ax.legend(handles=handles, loc="best", fontsize=8, title="CAS mode", title_fontsize=8)


def _coloured_path(ax, x, y, mode):
    idx = _decimate(len(x))
    x, y, mode = x[idx], y[idx], mode[idx]
    pts = np.stack([x, y], axis=1)
    segs = np.stack([pts[:-1], pts[1:]], axis=1)
    colours = [MODE_COLOURS.get(int(m), "k") for m in mode[:-1]]
    ax.add_collection(LineCollection(segs, colors=colours, linewidths=2.0, zorder=5))
    return set(int(m) for m in mode)


def plot_top(rd: RunData, path: Path):
    fig, ax = plt.subplots(figsize=(9, 8))
    if rd.bottom is not None:
        g = rd.bottom
        ls = LightSource(azdeg=315, altdeg=45)
        z = np.where(np.isfinite(g.z), g.z, np.nanmin(g.z))
        rgb = ls.shade(z, cmap=plt.get_cmap("gist_earth"), vert_exag=2.0, blend_mode="soft",
                       dx=g.cell_m, dy=g.cell_m)
        ax.imshow(rgb, extent=g.extent, origin="upper", zorder=0)
        sm = plt.cm.ScalarMappable(cmap="gist_earth",
                                   norm=plt.Normalize(np.nanmin(g.z), np.nanmax(g.z)))
        geo = rd.origin  # room for the latitude axis
        fig.colorbar(sm, ax=ax, shrink=0.7, label="bottom elevation [m]",
                     pad=0.16 if geo else 0.05)
        cs = ax.contour(g.east, g.north, z, levels=10, colors="k", linewidths=0.3, alpha=0.5)
        ax.clabel(cs, fontsize=6, fmt="%.0f")
        if np.nanmax(g.z) > 0:
            ax.contour(g.east, g.north, z, levels=[0.0], colors="k", linewidths=1.2)
    if rd.ice is not None:
        g = rd.ice
        covered = np.isfinite(g.z).astype(float)
        ax.contourf(g.east, g.north, covered, levels=[0.5, 1.5], colors=["#bfe6ff"],
                    alpha=0.45, zorder=1)
        ax.contour(g.east, g.north, covered, levels=[0.5], colors="#4a90c0", linewidths=1.0)
    present = set()
    if len(rd.t):
        present = _coloured_path(ax, rd.e, rd.n, rd.mode)
        ax.plot(rd.e[0], rd.n[0], "k^", ms=9, label="start", zorder=6)
    if len(rd.waypoints):
        wp = rd.waypoints
        ax.plot(wp[:, 1], wp[:, 0], "k--", lw=0.8, zorder=4)
        ax.plot(wp[:, 1], wp[:, 0], "wo", mec="k", ms=7, zorder=6)
        for i, (n, e, _a) in enumerate(wp):
            ax.annotate(f"WP{i}", (e, n), xytext=(4, 4), textcoords="offset points",
                        fontsize=8, zorder=7)
    if len(rd.t):
        for code, tag in ((2, "RA"), (4, "EF")):
            for ts in rd.mode_starts(code):
                i = min(np.searchsorted(rd.t, ts), len(rd.t) - 1)
                ax.annotate(tag, (rd.e[i], rd.n[i]), xytext=(6, -10), textcoords="offset points",
                            fontsize=8, color=MODE_COLOURS[code], weight="bold", zorder=7)
    _mode_legend(ax, present)
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal")
    if len(rd.t):
        xs = np.concatenate([rd.e, rd.waypoints[:, 1]])
        ys = np.concatenate([rd.n, rd.waypoints[:, 0]])
        pad = max(20.0, 0.08 * max(np.ptp(xs), np.ptp(ys)))
        x0, x1 = xs.min() - pad, xs.max() + pad
        y0, y1 = ys.min() - pad, ys.max() + pad
        # A route along one axis: widen the other to show the terrain beside it (at least
        # 60 % of the long side), and size the figure to the map so that no space is wasted.
        wx, wy = x1 - x0, y1 - y0
        if wx < 0.6 * wy:
            cx, wx = 0.5 * (x0 + x1), 0.6 * wy
            x0, x1 = cx - wx / 2, cx + wx / 2
        elif wy < 0.6 * wx:
            cy, wy = 0.5 * (y0 + y1), 0.6 * wx
            y0, y1 = cy - wy / 2, cy + wy / 2
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        if wx <= wy:
            fig.set_size_inches(8.0 * wx / wy + 2.5, 8.0)
        else:
            fig.set_size_inches(10.5, 9.0 * wy / wx + 1.0)
    _geographic_axes(rd, ax)
    ax.set_title(f"{_title(rd)}: top view")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _geographic_axes(rd: RunData, ax):
    """Latitude and longitude on the top and right axes of a run with a geographic origin (its
    log's RUN_INFO), along the map's centre lines (the local transverse Mercator frame of
    auvsil.charts)."""
    origin = rd.origin
    if not origin:
        return
    from .charts import LocalFrame

    frame = LocalFrame(*origin)
    n_mid, e_mid = float(np.mean(ax.get_ylim())), float(np.mean(ax.get_xlim()))

    def lon_of(e):
        return frame.to_geographic(np.full(np.shape(e), n_mid), e)[1]

    def e_of(lon):
        return frame.to_local(np.full(np.shape(lon), frame.to_geographic(n_mid, e_mid)[0]),
                              lon)[1]

    def lat_of(n):
        return frame.to_geographic(n, np.full(np.shape(n), e_mid))[0]

    def n_of(lat):
        return frame.to_local(lat, np.full(np.shape(lat), frame.to_geographic(n_mid, e_mid)[1]))[0]

    from matplotlib.ticker import FormatStrFormatter, MaxNLocator

    for sec, label in ((ax.secondary_xaxis("top", functions=(lon_of, e_of)), "longitude [deg]"),
                       (ax.secondary_yaxis("right", functions=(lat_of, n_of)),
                        "latitude [deg]")):
        axis = sec.xaxis if label.startswith("longitude") else sec.yaxis
        axis.set_major_locator(MaxNLocator(5))
        axis.set_major_formatter(FormatStrFormatter("%.4f"))
        axis.set_label_text(label)


def _title(rd: RunData) -> str:
    if rd.scenario is not None:
        return rd.scenario.name
    if rd.run_info is not None and rd.run_info.scenario_name:
        return rd.run_info.scenario_name
    return Path(rd.log.path).parent.name or "run"


def plot_lateral(rd: RunData, path: Path):
    s = rd.along_track()
    idx = _decimate(len(s))
    s, d = s[idx], rd.d[idx]
    fig, ax = plt.subplots(figsize=(11, 5))
    bd = rd.bottom_depth()
    lo = float(np.nanmax(d)) + 10
    if bd is not None:
        bd = bd[idx]
        lo = max(lo, float(np.nanmax(bd)) + 10)
        ax.fill_between(s, bd, lo, color="#a0785a", alpha=0.8, label="bottom", lw=0)
        ax.fill_between(s, bd - rd.crit, bd, color="#ff4040", alpha=0.25,
                        label=f"critical band ({rd.crit:g} m)", lw=0)
    icd = rd.ice_depth()
    if icd is not None:
        icd = icd[idx]
        ax.fill_between(s, 0, icd, where=np.isfinite(icd), color="#bfe6ff", label="ice",
                        lw=0)
        ax.fill_between(s, icd, icd + rd.crit, where=np.isfinite(icd), color="#ff4040",
                        alpha=0.25, lw=0)
    ax.axhline(0.0, color="#4a90c0", lw=1.0)
    ax.plot(s, d, color="k", lw=1.5, label="vehicle depth")
    mode = rd.mode[idx]
    for code, tag in ((2, "RA"), (4, "EF")):
        for ts in rd.mode_starts(code):
            i = min(np.searchsorted(rd.t, ts), len(rd.t) - 1)
            si = rd.along_track()[i]
            ax.axvline(si, color=MODE_COLOURS[code], lw=1.0, ls="--")
            ax.annotate(tag, (si, rd.d[i]), xytext=(3, -14), textcoords="offset points",
                        color=MODE_COLOURS[code], weight="bold", fontsize=9)
    # shade the time in each avoidance mode on the depth line
    for code in (2, 3, 4, 5):
        sel = mode == code
        if sel.any():
            ax.plot(np.where(sel, s, np.nan), np.where(sel, d, np.nan), color=MODE_COLOURS[code],
                    lw=3, alpha=0.8, label=MODE_NAMES[code])
    ax.set_ylim(lo, min(-5.0, float(np.nanmin(d)) - 10))
    ax.set_xlim(s[0], s[-1] if s[-1] > s[0] else s[0] + 1)
    ax.set_xlabel("distance along track [m]")
    ax.set_ylabel("depth [m]")
    ax.set_title(f"{_title(rd)}: lateral view along track")
    ax.legend(loc="lower left", fontsize=8, ncol=3)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_timeseries(rd: RunData, path: Path):
    fig, axes = plt.subplots(7, 1, figsize=(11, 14), sharex=True)
    t = rd.t
    idx = _decimate(len(t))
    ti = t[idx]
    ax = axes[0]
    if len(rd.clr):
        ax.plot(rd.clr.t_s, rd.clr.altitude_m, label="true altitude")
    if len(rd.gd):
        ok = rd.gd.altitude_m >= 0
        ax.plot(rd.gd.t_s[ok], rd.gd.altitude_m[ok], lw=0.8, alpha=0.7, label="measured")
        ax.step(rd.gd.t_s, rd.gd.altitude_ref_m, "k--", where="post", lw=1, label="reference")
    ax.set_ylabel("altitude [m]")
    ax = axes[1]
    ax.plot(ti, rd.d[idx], label="depth")
    if len(rd.ref):
        md = rd.ref.min_depth_m
        if np.any(md > 0):
            ax.step(rd.ref.t_s, md, "r--", where="post", lw=1, label="min depth")
        dm = rd.ref.vertical_mode == 2
        if dm.any():
            ax.plot(rd.ref.t_s[dm], rd.ref.depth_ref_m[dm], "k.", ms=2, label="depth ref")
    ax.invert_yaxis()
    ax.set_ylabel("depth [m]")
    ax = axes[2]
    ax.plot(ti, np.degrees(rd.st.pitch_rad[idx]), label="pitch")
    if len(rd.gd):
        ax.plot(rd.gd.t_s, np.degrees(rd.gd.pitch_ref_rad), "k--", lw=0.8, label="guidance ref")
    if len(rd.ref):
        pm = rd.ref.vertical_mode == 1
        if pm.any():
            ax.plot(rd.ref.t_s[pm], np.degrees(rd.ref.pitch_ref_rad[pm]), "r.", ms=2,
                    label="CAS ref")
    ax.set_ylabel("pitch [deg]")
    ax = axes[3]
    ax.plot(ti, np.degrees(rd.st.yaw_rad[idx]), label="heading")
    if len(rd.ref):
        wrap = np.degrees(np.angle(np.exp(1j * rd.ref.yaw_ref_rad)))
        ax.plot(rd.ref.t_s, wrap, "k.", ms=1.5, label="yaw ref")
    ax.set_ylabel("heading [deg]")
    ax = axes[4]
    if len(t):
        fins = np.degrees(rd.st.fin_rad[idx])
        for j, nm in enumerate(("top", "bottom", "port", "starboard")):
            ax.plot(ti, fins[:, j], lw=0.8, label=nm)
    ax.set_ylabel("fins [deg]")
    ax = axes[5]
    if len(rd.clr):
        ax.plot(rd.clr.t_s, rd.clr.min_m, label="min clearance")
        ax.axhline(rd.crit, color="r", ls="--", lw=1, label="critical")
        ax.set_ylim(0, max(rd.crit * 3, min(float(np.nanmax(rd.clr.min_m)), 100.0)))
    ax.set_ylabel("clearance [m]")
    ax = axes[6]
    if len(rd.cas):
        ax.step(rd.cas.t_s, rd.cas.mode, where="post", color="k")
        ax.set_yticks(list(MODE_NAMES), list(MODE_NAMES.values()), fontsize=8)
        if "progress_escalations" in rd.cas.fields:  # the progress monitor (docs/cas.md)
            rise = np.flatnonzero(np.diff(rd.cas.progress_escalations, prepend=0) > 0)
            for k, i in enumerate(rise):
                ax.axvline(rd.cas.t_s[i], color="m", ls=":", lw=1.2,
                           label="progress escalation" if k == 0 else None)
                ax.annotate(f"P{int(rd.cas.progress_stage[i])}", (rd.cas.t_s[i], 5.0),
                            xytext=(3, -10), textcoords="offset points", color="m",
                            fontsize=8, weight="bold")
    ax.set_ylabel("CAS mode")
    ax.set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper right", fontsize=7, ncol=4)
    axes[0].set_title(f"{_title(rd)}: time series")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_3d(rd: RunData, path: Path):
    fig = plt.figure(figsize=(10, 8))
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    if rd.bottom is not None:
        g = rd.bottom
        step = max(1, int(math.ceil(max(g.z.shape) / 50)))
        E, N = np.meshgrid(g.east[::step], g.north[::step])
        Z = g.z[::step, ::step]
        ax.plot_surface(E, N, Z, cmap="gist_earth", alpha=0.55, linewidth=0, antialiased=False,
                        rstride=1, cstride=1, zorder=1)
    if rd.ice is not None:
        g = rd.ice
        step = max(1, int(math.ceil(max(g.z.shape) / 40)))
        E, N = np.meshgrid(g.east[::step], g.north[::step])
        ax.plot_surface(E, N, g.z[::step, ::step], color="#bfe6ff", alpha=0.35, linewidth=0,
                        zorder=2)
    if len(rd.t):
        idx = _decimate(len(rd.t), 5000)
        e, n, z, mode = rd.e[idx], rd.n[idx], -rd.d[idx], rd.mode[idx]
        for code in sorted(set(mode.tolist())):
            sel = mode == code
            ax.plot(np.where(sel, e, np.nan), np.where(sel, n, np.nan), np.where(sel, z, np.nan),
                    color=MODE_COLOURS.get(code, "k"), lw=2.5, zorder=10,
                    label=MODE_NAMES.get(code, "no CAS status"))
        ax.legend(fontsize=8)
    if len(rd.waypoints) and rd.bottom is not None:
        wz = rd.bottom.sample(rd.waypoints[:, 0], rd.waypoints[:, 1]) + rd.waypoints[:, 2]
        ax.scatter(rd.waypoints[:, 1], rd.waypoints[:, 0], wz, c="k", marker="o", s=20,
                   zorder=11)
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_zlabel("elevation [m]")
    ax.view_init(elev=28, azim=-120)
    ax.set_title(f"{_title(rd)}: 3-D view")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def decode_fls(ch, i):
    """FLS image i as an RGB array (auvsil.fls.picture), or None if not decodable."""
    from . import fls

    try:
        return fls.picture(ch.message(i))
    except Exception:  # noqa: BLE001 - a broken picture is skipped
        return None


def plot_fls(rd: RunData, path: Path, n_max: int = 16) -> bool:
    ch = rd.log.get("FLS_IMAGE")
    if not len(ch):
        return False
    pick = np.unique(np.linspace(0, len(ch) - 1, min(n_max, len(ch))).round().astype(int))
    imgs = [(i, decode_fls(ch, i)) for i in pick]
    imgs = [(i, im) for i, im in imgs if im is not None]
    if not imgs:
        return False
    cols = min(4, len(imgs))
    rows = int(math.ceil(len(imgs) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.0 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (i, im) in zip(axes.ravel(), imgs, strict=False):
        ax.imshow(im, cmap="copper" if im.ndim == 2 else None)
        conf = "vertical" if int(ch.fls_configuration[i]) == 0 else "horizontal"
        ax.set_title(f"t = {ch.t_s[i]:.1f} s, {conf}", fontsize=8)
    fig.suptitle(f"{_title(rd)}: forward-looking sonar ({len(ch)} images, {len(imgs)} shown)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return True


def plot_navigation(rd: RunData, path: Path) -> bool:
    """Estimate against truth with the filter's 3-sigma band (needs NAV_STATUS)."""
    if not len(rd.log.get("NAV_STATUS")):
        return False
    err = nav_errors(rd.log)
    nn = nav_nees(rd.log, err)
    if err is None or nn is None or not len(nn["t_s"]):
        return False
    fig, axes = plt.subplots(4, 1, figsize=(11, 10), sharex=True)
    idx = _decimate(len(err["t_s"]))
    t = err["t_s"][idx]
    for k, (ax, key, name) in enumerate(zip(axes[:3], ("north_m", "east_m", "down_m"),
                                            ("north", "east", "down"), strict=True)):
        ax.fill_between(nn["t_s"], -nn["sigma3_m"][:, k], nn["sigma3_m"][:, k], color="C0",
                        alpha=0.25, lw=0, label="filter 3-sigma")
        ax.plot(t, err[key][idx], "C3", lw=0.9, label="truth - estimate")
        lim = 1.2 * max(float(np.max(nn["sigma3_m"][:, k])), float(np.max(np.abs(err[key]))))
        ax.set_ylim(-lim, lim)
        ax.set_ylabel(f"{name} error [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper left", fontsize=8)
    ax = axes[3]
    ax.plot(nn["t_s"], np.maximum(nn["since_dvl_s"], 0.0), "k", lw=0.9)
    ax.set_ylabel("DVL outage [s]")
    ax2 = ax.twinx()
    ax2.semilogy(nn["t_s"], np.maximum(nn["nees"], 1e-3), "C2", lw=0.5, alpha=0.6)
    ax2.axhline(19.02, color="C2", ls="--", lw=0.8)
    ax2.set_ylabel("NEES (9 dof), 97.5 % bound", color="C2")
    ax.set_xlabel("time [s]")
    ax.grid(alpha=0.3)
    fig.suptitle(_title(rd) + ": navigation (aided inertial)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return True


PLOTS = (("top", plot_top), ("lateral", plot_lateral), ("timeseries", plot_timeseries),
         ("view3d", plot_3d), ("fls", plot_fls), ("navigation", plot_navigation))


def make_plots(log, out_dir, scenario=None) -> dict[str, Path]:
    """Write every plot the log has data for into out_dir; returns name -> PNG path."""
    if not isinstance(log, Log):
        log = read_log(log)
    if scenario is not None and not hasattr(scenario, "cas"):
        scenario = load_scenario(scenario)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rd = RunData(log, scenario)
    written = {}
    for name, fn in PLOTS:
        if name != "fls" and len(rd.t) < 2:
            continue
        p = out / f"{name}.png"
        try:
            ok = fn(rd, p)
        except Exception as e:  # noqa: BLE001 - one bad plot must not lose the others
            plt.close("all")
            print(f"warning: plot {name} failed: {type(e).__name__}: {e}", file=sys.stderr)
            continue
        if ok is not False:
            written[name] = p
    if len(rd.t) >= 2:  # the interactive 3-D view (auvsil.viewer), linked from the report
        try:
            from .viewer import write_viewer

            written["viewer"] = write_viewer(log, out / "view3d.html", scenario)
        except Exception as e:  # noqa: BLE001 - the PNGs stand without it
            print(f"warning: 3-D viewer failed: {type(e).__name__}: {e}", file=sys.stderr)
    return written


def find_scenario(log_path) -> Path | None:
    p = Path(log_path).parent / "scenario.yaml"
    return p if p.exists() else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.plot", description=__doc__.split("\n")[0])
    ap.add_argument("log", help="run log (lcm-logger format)")
    ap.add_argument("--out", required=True, help="folder for the PNGs")
    ap.add_argument("--scenario", help="scenario YAML (terrain, waypoints, critical distance)")
    ap.add_argument("--metrics", help="metrics.json of the run: also write OUT/report.html")
    a = ap.parse_args(argv)
    try:
        log = read_log(a.log)
        sc = a.scenario or find_scenario(a.log)
        scenario = load_scenario(sc) if sc else None
    except (LogError, ScenarioError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    written = make_plots(log, a.out, scenario)
    for p in written.values():
        print(p)
    if a.metrics:
        import json

        from .report import write_report_html

        try:
            metrics = json.loads(Path(a.metrics).read_text())
        except (OSError, ValueError) as e:
            print(f"error: {a.metrics}: cannot read metrics: {e}", file=sys.stderr)
            return 2
        print(write_report_html(a.out, metrics, written, str(a.log)))
    return 0 if written else 1


if __name__ == "__main__":
    sys.exit(main())
