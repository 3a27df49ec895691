"""Run metrics and the run report.

    python -m auvsil.report LOG [--scenario FILE] [--wall-time-s S] [--out DIR]

prints the metrics of docs/design.md (see ``auvsil.metrics``) as JSON. With ``--out DIR``
it also writes ``DIR/metrics.json``, the plots (``DIR/*.png``) and
``DIR/report.html`` (metrics table and plots on one page, relative image paths:
open the file in a browser, no server) with a link to ``DIR/view3d.html``, the interactive
3-D view (auvsil.viewer). ``write_run_report(run_dir, ...)`` does
the same from Python (the launcher calls it after a run).

Exit status: 0 when the log was read, 2 when it could not be (message on stderr).
"""

from __future__ import annotations

import argparse
import html
import json
import sys
from pathlib import Path

from .logs import Log, LogError, read_log
from .metrics import DESIGN_KEYS, compute_metrics, to_json
from .scenario import ScenarioError, load_scenario

_UNITS = (("_m", "m"), ("_s", "s"), ("_mps", "m/s"), ("_rad", "rad"))
_PLOT_TITLES = (("top", "Top view"), ("lateral", "Lateral view along track"),
                ("timeseries", "Time series"), ("view3d", "3-D view"),
                ("fls", "Forward-looking sonar"),
                ("navigation", "Navigation error with the filter's 3-sigma band"))


def _fmt(v) -> str:
    if v is None:
        return "&ndash;"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.3f}" if abs(v) < 1e5 else f"{v:.4g}"
    if isinstance(v, list):
        return html.escape(", ".join(map(str, v))) or "&ndash;"
    return html.escape(str(v))


def _unit(key: str) -> str:
    for suf, u in _UNITS:
        if key.endswith(suf):
            return u
    return ""


def render_html(metrics: dict, plots: dict[str, str], title: str, log_path: str = "") -> str:
    """The report page: metrics table then the plots (``plots``: name -> relative path)."""
    rows = []
    flag = {"completed": metrics.get("completed") is True,
            "collided": metrics.get("collided") is False}
    keys = [k for k in DESIGN_KEYS if k in metrics] + [
        k for k in metrics if k not in DESIGN_KEYS]
    for k in keys:
        v = metrics[k]
        if isinstance(v, dict):
            inner = "".join(f"<tr><td>{html.escape(str(a))}</td><td>{_fmt(b)}</td></tr>"
                            for a, b in v.items())
            cell = f"<table class='inner'>{inner}</table>"
        else:
            cell = _fmt(v)
        cls = ""
        if k in flag:
            cls = " class='good'" if flag[k] else " class='bad'"
        extra = "" if k in DESIGN_KEYS else " class='extra'"
        rows.append(f"<tr{extra}><th>{html.escape(k)}</th><td{cls}>{cell}</td>"
                    f"<td>{_unit(k)}</td></tr>")
    figs = []
    for name, label in _PLOT_TITLES:
        if name in plots:
            src = html.escape(plots[name])
            figs.append(f"<figure><a href='{src}'><img src='{src}' alt='{label}'></a>"
                        f"<figcaption>{label}</figcaption></figure>")
    viewer = ""
    if "viewer" in plots:
        src = html.escape(plots["viewer"])
        viewer = (f"<p class='viewer'><a href='{src}'>Interactive 3-D view</a>: terrain, ice, "
                  "the path coloured by CAS mode and the FLS fans over time (one self-contained "
                  "file, opened from disk).</p>")
    t = html.escape(title)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>auvsil run: {t}</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; max-width: 1200px; }}
table {{ border-collapse: collapse; }}
th, td {{ border-bottom: 1px solid #ddd; padding: 3px 10px; text-align: left; }}
tr.extra th {{ font-weight: normal; color: #555; }}
table.inner td {{ border: none; padding: 0 8px 0 0; }}
td.good {{ color: #0a7a0a; font-weight: bold; }} td.bad {{ color: #c00; font-weight: bold; }}
figure {{ margin: 1.5em 0; }} img {{ max-width: 100%; border: 1px solid #ccc; }}
figcaption {{ color: #444; }}
</style></head><body>
<h1>Run report: {t}</h1>
<p>Log: <code>{html.escape(log_path)}</code></p>
<h2>Metrics</h2>
<table>{''.join(rows)}</table>
<p>Definitions: docs/metrics.md in the repository.</p>
<h2>Plots</h2>
{viewer}
{''.join(figs) or '<p>No plots (the log lacks vehicle states).</p>'}
</body></html>
"""


def write_run_report(run_dir, log_path=None, scenario=None, wall_time_s=None,
                     plots: bool = True, participants=None) -> dict:
    """Write metrics.json, the plots and report.html into run_dir; returns the metrics.

    ``log_path`` defaults to run_dir/run.lcmlog; ``scenario`` is a path or a loaded
    Scenario (default: run_dir/scenario.yaml when present).
    """
    from .plot import make_plots

    run_dir = Path(run_dir)
    log_path = Path(log_path) if log_path else run_dir / "run.lcmlog"
    if scenario is None and (run_dir / "scenario.yaml").exists():
        scenario = run_dir / "scenario.yaml"
    if scenario is not None and not hasattr(scenario, "cas"):
        scenario = load_scenario(scenario)
    log = read_log(log_path)
    m = with_origin(compute_metrics(log, scenario, wall_time_s, participants), scenario, log)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "metrics.json").write_text(to_json(m) + "\n")
    written = make_plots(log, run_dir, scenario) if plots else {}
    write_report_html(run_dir, m, written, str(log_path))
    return m


def with_origin(metrics: dict, scenario, log: Log | None = None) -> dict:
    """Adds ``origin`` (lat_deg, lon_deg and the local frame's PROJ string, docs/charts.md) to
    the metrics of a run that has one. The origin is the log's own (``RUN_INFO``,
    auvsil.run_info) when the log has it, and a given scenario must agree with it (else
    ScenarioError: that scenario is not the one the run flew); a log written before RUN_INFO
    existed takes the scenario's."""
    from .run_info import RunInfoError, read_run_info

    sc_origin = getattr(scenario, "origin", None)
    try:
        info = read_run_info(log) if log is not None else None
    except RunInfoError as e:
        raise LogError(str(e)) from None
    if info is not None:
        if scenario is not None and (tuple(sc_origin) if sc_origin else None) != info.origin:
            def say(o):
                return "none" if o is None else f"{o[0]!r}, {o[1]!r}"

            raise ScenarioError(
                f"{getattr(scenario, 'file', 'the scenario')}: origin {say(sc_origin)} is not "
                f"the origin the run's log carries (RUN_INFO: {say(info.origin)}): not the "
                "scenario this run flew")
        if info.origin is not None:
            metrics["origin"] = info.origin_dict()
        return metrics
    if sc_origin:
        from .charts import LocalFrame

        metrics["origin"] = {"lat_deg": sc_origin[0], "lon_deg": sc_origin[1],
                             "frame": LocalFrame(*sc_origin).proj4}
    return metrics


def write_report_html(out_dir, metrics: dict, plots: dict, log_path: str = "") -> Path:
    """report.html in out_dir; ``plots``: name -> PNG path (made relative to out_dir)."""
    import os

    out_dir = Path(out_dir)
    rel = {k: Path(os.path.relpath(Path(p).absolute(), out_dir.absolute())).as_posix()
           for k, p in plots.items()}
    path = out_dir / "report.html"
    path.write_text(render_html(metrics, rel, str(metrics.get("scenario", "run")), log_path))
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.report",
                                 description="Print the metrics of a run log as JSON.")
    ap.add_argument("log", help="run log (lcm-logger format)")
    ap.add_argument("--scenario", help="scenario YAML (name, critical distance, terrain)")
    ap.add_argument("--wall-time-s", "--wall-time", type=float, dest="wall_time",
                    help="wall time of the run [s] (default: span of the log's receive times)")
    ap.add_argument("--out", help="also write metrics.json, the plots and report.html here")
    ap.add_argument("--no-plots", action="store_true", help="with --out: skip the plots")
    ap.add_argument("--participants", help="the run's lockstep participants (plant,sonar,..): "
                    "messages on channels of absent ones count as foreign_messages")
    a = ap.parse_args(argv)
    parts = [p for p in a.participants.split(",") if p] if a.participants else None
    try:
        if a.out:
            m = write_run_report(a.out, a.log, a.scenario, a.wall_time, plots=not a.no_plots,
                                 participants=parts)
        else:
            sc = load_scenario(a.scenario) if a.scenario else None
            log = read_log(a.log)
            m = with_origin(compute_metrics(log, sc, a.wall_time, parts), sc, log)
    except (LogError, ScenarioError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(to_json(m))
    return 0


def load_metrics(path) -> dict:
    return json.loads(Path(path).read_text())


__all__ = ["Log", "main", "render_html", "write_report_html", "write_run_report",
           "load_metrics"]

if __name__ == "__main__":
    sys.exit(main())
