"""Interactive 3-D view of a run: ``python -m auvsil.viewer LOG --out FILE.html``.

One self-contained HTML file (plotly, with plotly.js inlined: opened from disk, no server,
no network): the bottom and the ice underside as surfaces, the waypoints, the path coloured
by CAS mode (the colours of auvsil.plot), and the forward-looking sonar's fan over time (a
slider and a play button step through the SONAR_RANGES samples; each fan is drawn from the
FLS mount (``fls.position_body_m`` of config/sensors/sonar.yaml, read beside this package;
the scenario's ``sonar`` override is not applied) along the beams' angles in SONAR_RANGES,
with the true position and attitude: valid echoes at their range, no echo at the maximum
range, invalid beams left out).

Decimation, so that a large chart stays light in the browser: a surface keeps every k-th
row and column with k = ceil(longest side / 200) (the source's own nodes, no smoothing),
the path at most 4000 points, the fans at most 120 samples evenly spread over the run.
``plot.make_plots`` writes it as ``view3d.html`` beside the PNGs, and the report links it.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from .logs import LogError, read_log
from .metrics import MODE_NAMES

MAX_SURFACE_SIDE = 200
MAX_PATH_POINTS = 4000
MAX_FANS = 120
VERTICAL_EXAGGERATION = 3.0


def _stride(shape) -> int:
    return max(1, int(math.ceil(max(shape) / MAX_SURFACE_SIDE)))


def _surface(go, grid, name, colorscale, opacity, showscale):
    k = _stride(grid.z.shape)
    z = grid.z[::k, ::k]
    return go.Surface(x=grid.east[::k], y=grid.north[::k], z=z, name=name, colorscale=colorscale,
                      opacity=opacity, showscale=showscale,
                      colorbar={"title": {"text": "elevation [m]"}, "len": 0.6},
                      hovertemplate="east %{x:.0f} m<br>north %{y:.0f} m<br>"
                                    "elevation %{z:.1f} m<extra>" + name + "</extra>")


def rotation_body_to_ned(roll, pitch, yaw):
    """Rotation matrices (n, 3, 3) of zyx Euler angles [rad] (Fossen's R(Theta))."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.stack([
        np.stack([cy * cp, -sy * cr + cy * sp * sr, sy * sr + cy * cr * sp], -1),
        np.stack([sy * cp, cy * cr + sr * sp * sy, -cy * sr + sp * sy * cr], -1),
        np.stack([-sp, cp * sr, cp * cr], -1)], -2)


def fls_mount_body_m() -> np.ndarray:
    """The FLS mount in the body frame [m] from config/sensors/sonar.yaml (zeros without it)."""
    import yaml

    path = Path(__file__).resolve().parents[2] / "config" / "sensors" / "sonar.yaml"
    try:
        pos = yaml.safe_load(path.read_text())["fls"]["position_body_m"]
        mount = np.asarray(pos, float).reshape(3)
    except (OSError, KeyError, TypeError, ValueError, yaml.YAMLError):
        return np.zeros(3)
    return mount if np.all(np.isfinite(mount)) else np.zeros(3)


def fan_points(ranges, truth, mount_body_m=None):
    """Per FLS sample: (t_s, FLS mount NED position, beam end points NED (45, 3), valid
    mask); mount_body_m defaults to the vehicle's origin."""
    if not len(ranges) or not len(truth):
        return []
    mount = np.zeros(3) if mount_body_m is None else np.asarray(mount_body_m, float)
    pick = np.unique(np.linspace(0, len(ranges) - 1, min(MAX_FANS, len(ranges))).round()
                     .astype(int))
    k = np.clip(np.searchsorted(truth.utime, ranges.utime[pick]), 0, len(truth) - 1)
    pos = np.stack([truth.north_m[k], truth.east_m[k], truth.depth_m[k]], -1)
    R = rotation_body_to_ned(truth.roll_rad[k], truth.pitch_rad[k], truth.yaw_rad[k])
    pos = pos + R @ mount
    ang = np.asarray(ranges.fls_beam_angle_rad)[pick]
    rng = np.asarray(ranges.fls_m, float)[pick]
    status = np.asarray(ranges.fls_status)[pick]
    vertical = np.asarray(ranges.fls_configuration)[pick] == 0
    max_r = np.asarray(ranges.max_range_m, float)[pick]
    out = []
    for i in range(len(pick)):
        a = ang[i]
        if vertical[i]:  # fan in the body x-z plane, angle positive nose-up (body z down)
            d = np.stack([np.cos(a), np.zeros_like(a), -np.sin(a)], -1)
        else:  # fan in the body x-y plane, bearing positive to starboard
            d = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], -1)
        r = np.where(status[i] == 1, rng[i], max_r[i])
        ends = pos[i] + (d * r[:, None]) @ R[i].T
        out.append((float(ranges.t_s[pick[i]]), pos[i], ends, status[i] >= 0))
    return out


def _fan_trace(go, fan):
    """A fan as a mesh: triangles from the vehicle to neighbouring valid beam ends."""
    if fan is None:
        return go.Mesh3d(x=[], y=[], z=[], i=[], j=[], k=[], name="FLS fan")
    _t, pos, ends, ok = fan
    xs = [pos[1]] + list(ends[:, 1])
    ys = [pos[0]] + list(ends[:, 0])
    zs = [-pos[2]] + list(-ends[:, 2])
    tri = [(0, b + 1, b + 2) for b in range(len(ends) - 1) if ok[b] and ok[b + 1]]
    i, j, k = (list(v) for v in zip(*tri, strict=True)) if tri else ([], [], [])
    return go.Mesh3d(x=xs, y=ys, z=zs, i=i, j=j, k=k, color="#ff7f0e", opacity=0.45,
                     name="FLS fan", showlegend=True, hoverinfo="skip")


def _vehicle_trace(go, fan):
    if fan is None:
        return go.Scatter3d(x=[], y=[], z=[], mode="markers", name="vehicle")
    _t, pos, _e, _ok = fan
    return go.Scatter3d(x=[pos[1]], y=[pos[0]], z=[-pos[2]], mode="markers", name="vehicle",
                        marker={"size": 5, "color": "black"})


def build_figure(log, scenario=None):
    import plotly.graph_objects as go

    from .plot import MODE_COLOURS, RunData, _title

    rd = RunData(log, scenario)
    traces = []
    if rd.bottom is not None:
        traces.append(_surface(go, rd.bottom, "bottom", "deep_r", 1.0, True))
    if rd.ice is not None:
        traces.append(_surface(go, rd.ice, "ice underside", [[0, "#bfe6ff"], [1, "#e8f6ff"]],
                               0.5, False))
    if len(rd.t):
        step = max(1, int(math.ceil(len(rd.t) / MAX_PATH_POINTS)))
        idx = np.arange(0, len(rd.t), step)
        e, n, z, mode = rd.e[idx], rd.n[idx], -rd.d[idx], rd.mode[idx]
        for code in sorted(set(mode.tolist())):
            # Each mode a trace; points of other modes are gaps, and each run of the mode
            # keeps the point after it so that the coloured segments join.
            sel = (mode == code) | np.append(False, mode[:-1] == code)
            traces.append(go.Scatter3d(
                x=np.where(sel, e, np.nan), y=np.where(sel, n, np.nan),
                z=np.where(sel, z, np.nan), mode="lines", connectgaps=False,
                line={"color": MODE_COLOURS.get(code, "#000000"), "width": 6},
                name=f"path: {MODE_NAMES.get(code, 'no CAS status')}",
                hovertemplate="east %{x:.0f} m<br>north %{y:.0f} m<br>elevation %{z:.1f} m"))
    if len(rd.waypoints):
        wp = rd.waypoints
        wz = (rd.bottom.sample(wp[:, 0], wp[:, 1]) + wp[:, 2] if rd.bottom is not None
              else np.zeros(len(wp)))
        traces.append(go.Scatter3d(x=wp[:, 1], y=wp[:, 0], z=wz, mode="markers+text",
                                   text=[f"WP{i}" for i in range(len(wp))], name="waypoints",
                                   marker={"size": 4, "color": "white",
                                           "line": {"color": "black", "width": 2}}))
    fans = fan_points(log.get("SONAR_RANGES"), log.get("STATE_TRUTH"), fls_mount_body_m())
    fan_index = len(traces)
    traces.append(_fan_trace(go, fans[0] if fans else None))
    traces.append(_vehicle_trace(go, fans[0] if fans else None))
    fig = go.Figure(data=traces)
    if fans:
        fig.frames = [go.Frame(data=[_fan_trace(go, f), _vehicle_trace(go, f)],
                               traces=[fan_index, fan_index + 1], name=f"{f[0]:.1f}")
                      for f in fans]
        steps = [{"label": f"{f[0]:.1f} s", "method": "animate",
                  "args": [[f"{f[0]:.1f}"], {"mode": "immediate", "frame": {"duration": 0},
                                            "transition": {"duration": 0}}]} for f in fans]
        fig.update_layout(
            sliders=[{"steps": steps, "currentvalue": {"prefix": "FLS fan at t = "},
                      "pad": {"t": 30}, "font": {"size": 8}, "ticklen": 3}],
            updatemenus=[{"type": "buttons", "showactive": False, "x": 0.0, "y": 0.0,
                          "buttons": [{"label": "play", "method": "animate",
                                       "args": [None, {"frame": {"duration": 150},
                                                       "fromcurrent": True}]},
                                      {"label": "pause", "method": "animate",
                                       "args": [[None], {"mode": "immediate",
                                                         "frame": {"duration": 0}}]}]}])
    # Horizontal axes to scale, the vertical exaggerated so that relief shows.
    xs = [t.x for t in traces if getattr(t, "x", None) is not None and len(t.x)]
    ys = [t.y for t in traces if getattr(t, "y", None) is not None and len(t.y)]
    zs = [np.asarray(t.z, float) for t in traces if getattr(t, "z", None) is not None
          and np.size(t.z)]
    aspect = {"x": 1.0, "y": 1.0, "z": 0.4}
    if xs and ys and zs:
        span_x = np.nanmax([np.nanmax(v) for v in xs]) - np.nanmin([np.nanmin(v) for v in xs])
        span_y = np.nanmax([np.nanmax(v) for v in ys]) - np.nanmin([np.nanmin(v) for v in ys])
        span_z = np.nanmax([np.nanmax(v) for v in zs]) - np.nanmin([np.nanmin(v) for v in zs])
        big = max(span_x, span_y, 1.0)
        aspect = {"x": span_x / big, "y": span_y / big,
                  "z": min(1.0, max(0.1, VERTICAL_EXAGGERATION * span_z / big))}
    title = _title(rd)
    sub = f" (vertical x{VERTICAL_EXAGGERATION:g} at most)"
    origin = rd.origin  # the log's RUN_INFO (auvsil.plot.run_origin)
    if origin:
        sub += f"; origin {origin[0]:.5f}, {origin[1]:.5f} deg"
    fig.update_layout(
        title={"text": f"{title}: 3-D view{sub}"}, height=800,
        scene={"xaxis": {"title": {"text": "east [m]"}},
               "yaxis": {"title": {"text": "north [m]"}},
               "zaxis": {"title": {"text": "elevation [m]"}, "nticks": 4},
               "aspectmode": "manual", "aspectratio": aspect},
        legend={"x": 0.0, "y": 1.0})
    return fig


# Set on the page once plotly has drawn it, or an error seen: what the browser test reads.
_POST_SCRIPT = """
var gd = document.getElementById('{plot_id}');
document.body.setAttribute('data-auvsil-rendered',
  (gd && gd._fullLayout && gd._fullData && gd._fullData.length) ? String(gd._fullData.length)
                                                                  : 'no');
"""
_ERROR_HOOK = """<script>
(function () {
  function note(msg) {
    var el = document.documentElement, old = el.getAttribute('data-auvsil-error');
    el.setAttribute('data-auvsil-error', (old ? old + ' | ' : '') + String(msg));
  }
  window.addEventListener('error', function (e) { note(e.message); });
  window.addEventListener('unhandledrejection', function (e) { note(e.reason); });
  var error = console.error;
  console.error = function () { note(Array.prototype.join.call(arguments, ' '));
                                return error.apply(console, arguments); };
})();
</script>"""


def write_viewer(log, out_path, scenario=None) -> Path:
    """Writes the self-contained HTML 3-D view; returns its path."""
    fig = build_figure(log, scenario)
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    html = fig.to_html(include_plotlyjs=True, full_html=True, auto_play=False,
                       post_script=_POST_SCRIPT, config={"responsive": True})
    html = html.replace("<head>", "<head><meta charset=\"utf-8\">" + _ERROR_HOOK, 1)
    out_path.write_text(html)
    return out_path


def main(argv=None) -> int:
    from .scenario import ScenarioError, load_scenario

    ap = argparse.ArgumentParser(prog="python -m auvsil.viewer",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("log", help="run log (lcm-logger format)")
    ap.add_argument("--out", required=True, help="HTML file to write")
    ap.add_argument("--scenario", help="scenario YAML (terrain, waypoints); default: the run "
                                       "folder's scenario.yaml")
    a = ap.parse_args(argv)
    try:
        log = read_log(a.log)
        sc = a.scenario or (Path(a.log).parent / "scenario.yaml")
        scenario = load_scenario(sc) if Path(sc).exists() else None
    except (LogError, ScenarioError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(write_viewer(log, a.out, scenario))
    return 0


if __name__ == "__main__":
    sys.exit(main())
