"""The run's identity and geographic origin as its log carries them (``RUN_INFO``).

The plant publishes ``run_info_t`` on ``RUN_INFO`` at tick 0 and every 10 s of simulated
time, from the scenario the run flies (docs/design.md "Channels"): scenario name, seed, grid
file names, and the scenario's ``origin`` with the PROJ string of its local frame
(docs/charts.md), or "no geographic origin". So a log alone places a run on a chart::

    info = read_run_info("runs/x/run.lcmlog")    # None: the log has no RUN_INFO
    if info and info.frame:                       # None: the run has no geographic origin
        lat, lon = info.frame.to_geographic(north_m, east_m)

or from the shell, ``python -m auvsil.run_info LOG`` (JSON; exit 1 when the log has no
RUN_INFO, 2 when it cannot be read or its RUN_INFO messages disagree).

Every message is checked as the plant checks it before publishing it
(common/runtime/src/run_info.cpp): a known ``origin_kind``, a finite origin in
[-85, 85] x [-180, 360] deg, a ``frame_proj`` that is the origin's, and no origin with
ORIGIN_NONE. Bad messages are skipped and counted (``RunInfo.n_bad``); a log whose good
messages disagree (two runs spliced, or a foreign publisher) raises :class:`RunInfoError`.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import asdict, dataclass

from .logs import Log, LogError, read_log

CHANNEL = "RUN_INFO"
ORIGIN_NONE, ORIGIN_WGS84 = 0, 1
LAT_RANGE_DEG = (-85.0, 85.0)  # those of auvsil.charts.LocalFrame and the scenario loaders
LON_RANGE_DEG = (-180.0, 360.0)


class RunInfoError(ValueError):
    """RUN_INFO messages in one log that do not agree; the message says which fields."""


@dataclass(frozen=True)
class RunInfo:
    scenario_name: str
    seed: int
    bottom_grid: str  # file name of the bottom grid ("" = none)
    ice_grid: str  # file name of the ice grid ("" = no ice)
    origin: tuple[float, float] | None  # (lat_deg, lon_deg), None = no geographic origin
    frame_proj: str | None  # PROJ string of the local frame, None without an origin
    first_utime: int = 0  # [us] stamp of the first good message
    n_messages: int = 0  # good messages in the log
    n_bad: int = 0  # messages skipped by the checks (or undecodable)

    @property
    def frame(self):
        """The local frame (auvsil.charts.LocalFrame) of the origin, None without one."""
        if self.origin is None:
            return None
        from .charts import LocalFrame

        return LocalFrame(*self.origin)

    def origin_dict(self) -> dict | None:
        """``{"lat_deg", "lon_deg", "frame"}`` as metrics.json writes ``origin``."""
        if self.origin is None:
            return None
        return {"lat_deg": self.origin[0], "lon_deg": self.origin[1], "frame": self.frame_proj}


def message_problem(m) -> str:
    """"" when a decoded run_info_t is well formed, else what is wrong, naming the field."""
    lat, lon = float(m.origin_lat_deg), float(m.origin_lon_deg)
    if m.origin_kind == ORIGIN_NONE:
        if lat != 0.0 or lon != 0.0 or m.frame_proj:
            return (f"origin_kind ORIGIN_NONE with an origin (origin_lat_deg {lat!r}, "
                    f"origin_lon_deg {lon!r}, frame_proj {m.frame_proj!r})")
        return ""
    if m.origin_kind != ORIGIN_WGS84:
        return f"origin_kind {m.origin_kind} is neither ORIGIN_NONE (0) nor ORIGIN_WGS84 (1)"
    for name, v, (lo, hi) in (("origin_lat_deg", lat, LAT_RANGE_DEG),
                              ("origin_lon_deg", lon, LON_RANGE_DEG)):
        if not (math.isfinite(v) and lo <= v <= hi):
            return f"{name} {v!r} is outside [{lo:g}, {hi:g}] deg"
    from .charts import LocalFrame

    want = LocalFrame(lat, lon).proj4  # the one definition of the frame's text
    if m.frame_proj != want:
        return f"frame_proj {m.frame_proj!r} is not the origin's frame {want!r}"
    return ""


def _key(m) -> tuple:
    origin = None if m.origin_kind == ORIGIN_NONE else (float(m.origin_lat_deg),
                                                        float(m.origin_lon_deg))
    return (m.scenario_name, int(m.seed), m.bottom_grid, m.ice_grid, origin,
            m.frame_proj or None)


_FIELDS = ("scenario_name", "seed", "bottom_grid", "ice_grid", "origin", "frame_proj")


def read_run_info(log) -> RunInfo | None:
    """The RUN_INFO of a log (a :class:`auvsil.logs.Log` or a path); None when it has none
    or none of its messages passes the checks."""
    if not isinstance(log, Log):
        log = read_log(log, channels=[CHANNEL])
    if CHANNEL not in log:
        return None
    ch = log[CHANNEL]
    n_bad = ch.n_bad
    first, first_utime, n = None, 0, 0
    for i in range(len(ch)):
        m = ch.message(i)
        if message_problem(m):
            n_bad += 1
            continue
        k = _key(m)
        if first is None:
            first, first_utime = k, int(m.utime)
        elif k != first:
            diff = [f"{f} {a!r} then {b!r}" for f, a, b in zip(_FIELDS, first, k, strict=True)
                    if a != b]
            raise RunInfoError(f"{log.path}: {CHANNEL} changes within the log at "
                               f"t = {m.utime * 1e-6:g} s: {'; '.join(diff)}")
        n += 1
    if first is None:
        return None
    name, seed, bottom, ice, origin, proj = first
    return RunInfo(name, seed, bottom, ice, origin, proj, first_utime, n, n_bad)


def run_info_problems(log) -> list[str]:
    """What is wrong with each bad RUN_INFO message of a log (for diagnostics and tests)."""
    if not isinstance(log, Log):
        log = read_log(log, channels=[CHANNEL])
    if CHANNEL not in log:
        return []
    ch = log[CHANNEL]
    out = [f"{ch.n_bad} messages that are not a whole run_info_t"] if ch.n_bad else []
    for i in range(len(ch)):
        why = message_problem(ch.message(i))
        if why:
            out.append(f"t = {ch.message(i).utime * 1e-6:g} s: {why}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.run_info",
                                 description="Print a run log's RUN_INFO (scenario, seed, grids, "
                                             "geographic origin and local frame) as JSON.")
    ap.add_argument("log", help="run log (lcm-logger format)")
    a = ap.parse_args(argv)
    try:
        info = read_run_info(a.log)
    except (LogError, RunInfoError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if info is None:
        print(f"error: {a.log}: no valid {CHANNEL} message (a log older than it, or a run "
              "without the plant)", file=sys.stderr)
        return 1
    d = asdict(info)
    d["origin"] = info.origin_dict()
    print(json.dumps(d, indent=1))
    return 0


__all__ = ["CHANNEL", "ORIGIN_NONE", "ORIGIN_WGS84", "RunInfo", "RunInfoError",
           "main", "message_problem", "read_run_info", "run_info_problems"]

if __name__ == "__main__":
    sys.exit(main())
