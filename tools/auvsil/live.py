"""Live plot of a running (or replayed) run: ``python -m auvsil.live [--url URL]``.

Subscribes STATE_TRUTH (position, depth; STATE_EST when no truth is heard),
CLEARANCE_TRUTH and GUIDANCE (altitude and its reference), CAS_STATUS (mode),
FLS_IMAGE (the latest picture) and RUN_INFO (scenario name and geographic origin, repeated
every 10 s of simulated time, so a viewer that joins late still gets it), and redraws a
matplotlib figure a few times a second: top view with the path coloured by CAS mode, altitude
and depth over simulated time, the CAS mode timeline and the latest FLS image.

Replaying a log on a fresh bus:

    .venv/bin/python -m auvsil.live --url 'udpm://239.255.76.9:7667?ttl=0' &
    .venv/bin/lcm-logplayer --lcm-url 'udpm://239.255.76.9:7667?ttl=0' run.lcmlog

Headless (tests, CI): ``--save out.png`` with ``--frames N``, ``--duration S``
or ``--idle-exit S`` draws with the Agg backend, writes the last frame and
exits; ``--summary`` prints what was received as JSON. It prints
``listening on URL`` once subscribed. Ctrl-C or closing the window stops it.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from .bus import DEFAULT_URL, BusUrlError, accept_url
from .logs import lcm_type
from .metrics import MODE_NAMES

MODE_COLOURS = {0: "#7f7f7f", 1: "#1f77b4", 2: "#d62728", 3: "#9467bd", 4: "#2ca02c",
                5: "#ff7f0e", -1: "#000000"}


class LiveState:
    """What has been heard so far (decoded messages), independent of any plotting."""

    def __init__(self):
        self.counts: dict[str, int] = {}
        self.bad = 0
        self.t, self.n, self.e, self.d, self.mode_at = [], [], [], [], []
        self.state_channel = None
        self.alt_t, self.alt = [], []
        self.ref_t, self.alt_ref = [], []
        self.mode_t, self.mode = [], []
        self.mode_name = ""
        self.reason = ""
        self.fls = None  # (utime, sonar_image_t, configuration)
        self.last_msg_wall = None
        self.scenario_name = None
        self.origin = None  # (lat_deg, lon_deg) from RUN_INFO
        self.T = {k: lcm_type(v) for k, v in (
            ("state", "vehicle_state_t"), ("clearance", "clearance_t"),
            ("guidance", "guidance_t"), ("cas", "cas_status_t"), ("image", "sonar_image_t"),
            ("run_info", "run_info_t"))}

    def handle(self, channel: str, data: bytes):
        self.counts[channel] = self.counts.get(channel, 0) + 1
        self.last_msg_wall = time.monotonic()
        try:
            if channel in ("STATE_TRUTH", "STATE_EST"):
                if self.state_channel is None or (channel == "STATE_TRUTH"
                                                  and self.state_channel == "STATE_EST"):
                    if self.state_channel != channel:
                        self.t, self.n, self.e, self.d, self.mode_at = [], [], [], [], []
                    self.state_channel = channel
                if channel != self.state_channel:
                    return
                m = self.T["state"].decode(data)
                self.t.append(m.utime * 1e-6)
                self.n.append(m.north_m)
                self.e.append(m.east_m)
                self.d.append(m.depth_m)
                self.mode_at.append(self.mode[-1] if self.mode else -1)
            elif channel == "CLEARANCE_TRUTH":
                m = self.T["clearance"].decode(data)
                self.alt_t.append(m.utime * 1e-6)
                self.alt.append(m.altitude_m)
            elif channel == "GUIDANCE":
                m = self.T["guidance"].decode(data)
                self.ref_t.append(m.utime * 1e-6)
                self.alt_ref.append(m.altitude_ref_m)
                if "CLEARANCE_TRUTH" not in self.counts and m.altitude_m >= 0:
                    self.alt_t.append(m.utime * 1e-6)
                    self.alt.append(m.altitude_m)
            elif channel == "CAS_STATUS":
                m = self.T["cas"].decode(data)
                self.mode_t.append(m.utime * 1e-6)
                self.mode.append(int(m.mode))
                self.mode_name, self.reason = m.mode_name, m.reason
            elif channel == "RUN_INFO":
                from .run_info import ORIGIN_WGS84, message_problem

                m = self.T["run_info"].decode(data)
                if message_problem(m):
                    self.bad += 1
                    return
                self.scenario_name = m.scenario_name
                self.origin = ((m.origin_lat_deg, m.origin_lon_deg)
                               if m.origin_kind == ORIGIN_WGS84 else None)
            elif channel == "FLS_IMAGE":
                m = self.T["image"].decode(data)
                if m.encoding.lower() in ("png", "png-polar"):
                    self.fls = (m.utime, m, int(m.fls_configuration))
        except (ValueError, Exception):  # noqa: BLE001 - a bad message is counted, not fatal
            self.bad += 1

    def summary(self) -> dict:
        s = {"counts": dict(sorted(self.counts.items())), "bad": self.bad,
             "state_channel": self.state_channel, "samples": len(self.t)}
        if self.t:
            s.update(last_t_s=self.t[-1], last_north_m=self.n[-1], last_east_m=self.e[-1],
                     last_depth_m=self.d[-1])
        if self.alt:
            s["last_altitude_m"] = self.alt[-1]
        s["modes_seen"] = sorted({MODE_NAMES.get(m, str(m)) for m in self.mode})
        s["fls_utime"] = self.fls[0] if self.fls else None
        s["scenario"] = self.scenario_name
        s["origin"] = list(self.origin) if self.origin else None
        return s


class LiveFigure:
    def __init__(self, plt, max_points=4000):
        self.plt = plt
        self.max_points = max_points
        self.fig = plt.figure(figsize=(12, 8))
        gs = self.fig.add_gridspec(3, 2, height_ratios=[2.2, 1, 0.6])
        self.ax_top = self.fig.add_subplot(gs[0, 0])
        self.ax_fls = self.fig.add_subplot(gs[0, 1])
        self.ax_alt = self.fig.add_subplot(gs[1, :])
        self.ax_mode = self.fig.add_subplot(gs[2, :], sharex=self.ax_alt)
        self.ax_dep = self.ax_alt.twinx()
        self._fls_shown = None

    def draw(self, s: LiveState):
        from matplotlib.collections import LineCollection

        plt = self.plt
        ax = self.ax_top
        ax.cla()
        if len(s.t) >= 2:
            step = max(1, len(s.t) // self.max_points)
            e = np.asarray(s.e[::step])
            n = np.asarray(s.n[::step])
            mode = np.asarray(s.mode_at[::step])
            pts = np.stack([e, n], axis=1)
            segs = np.stack([pts[:-1], pts[1:]], axis=1)
            ax.add_collection(LineCollection(
                segs, colors=[MODE_COLOURS.get(int(m), "k") for m in mode[:-1]], linewidths=2))
            ax.plot(s.e[-1], s.n[-1], "ko", ms=6)
            ax.autoscale()
            ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("east [m]")
        ax.set_ylabel("north [m]")
        ax.set_title((f"{s.scenario_name}: " if s.scenario_name else "")
                     + f"{s.state_channel or 'no state yet'}"
                     + (f"  t = {s.t[-1]:.1f} s" if s.t else "")
                     + (f"\norigin {s.origin[0]:.5f}, {s.origin[1]:.5f} deg" if s.origin
                        else ""), fontsize=9)
        ax.grid(alpha=0.3)

        ax = self.ax_alt
        ax.cla()
        self.ax_dep.cla()
        self.ax_dep.yaxis.tick_right()
        self.ax_dep.yaxis.set_label_position("right")
        if s.alt:
            ax.plot(s.alt_t, s.alt, color="#1f77b4", label="altitude")
        if s.alt_ref:
            ax.step(s.ref_t, s.alt_ref, "k--", where="post", lw=1, label="altitude ref")
        ax.set_ylabel("altitude [m]")
        if s.t:
            step = max(1, len(s.t) // self.max_points)
            self.ax_dep.plot(s.t[::step], s.d[::step], color="#ff7f0e", label="depth")
            self.ax_dep.invert_yaxis()
        self.ax_dep.set_ylabel("depth [m]", color="#ff7f0e")
        if s.alt or s.alt_ref:
            ax.legend(loc="upper left", fontsize=8)
        ax.grid(alpha=0.3)

        ax = self.ax_mode
        ax.cla()
        if s.mode:
            ax.step(s.mode_t, s.mode, where="post", color="k")
        ax.set_yticks(list(MODE_NAMES), list(MODE_NAMES.values()), fontsize=7)
        ax.set_xlabel("simulated time [s]")
        ax.set_title(f"CAS: {s.mode_name or '-'}" + (f" ({s.reason})" if s.reason else ""),
                     fontsize=9, loc="left")

        if s.fls is not None and s.fls[0] != self._fls_shown:
            from . import fls

            try:
                img = fls.picture(s.fls[1])
                self.ax_fls.cla()
                self.ax_fls.imshow(img)
                conf = "vertical" if s.fls[2] == 0 else "horizontal"
                self.ax_fls.set_title(f"FLS ({conf}) t = {s.fls[0] * 1e-6:.1f} s")
                self._fls_shown = s.fls[0]
            except Exception:  # noqa: BLE001 - keep the last good picture
                s.bad += 1
        self.ax_fls.axis("off")
        self.fig.tight_layout()
        self.fig.canvas.draw_idle()
        plt.pause(0.001) if plt.get_backend().lower() != "agg" else self.fig.canvas.draw()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.live",
                                 description="Live plot of a run or a replayed log.")
    ap.add_argument("--url", default=os.environ.get("LCM_DEFAULT_URL", ""),
                    help=f"LCM URL (default: $LCM_DEFAULT_URL or {DEFAULT_URL}); ttl > 0 "
                         "is refused")
    ap.add_argument("--allow-ttl", action="store_true",
                    help="accept a udpm URL with ttl > 0 (traffic leaves the host; warns)")
    ap.add_argument("--rate", type=float, default=4.0, help="redraws per second (default 4)")
    ap.add_argument("--frames", type=int, help="stop after this many redraws")
    ap.add_argument("--duration", type=float, help="stop after this many wall seconds")
    ap.add_argument("--idle-exit", type=float, dest="idle_exit",
                    help="stop when nothing was heard for this many seconds (after a message)")
    ap.add_argument("--save", help="write the last frame to this PNG")
    ap.add_argument("--headless", action="store_true",
                    help="no window (Agg backend); implied by --save without a display")
    ap.add_argument("--summary", action="store_true", help="print what was received as JSON")
    a = ap.parse_args(argv)
    if a.rate <= 0:
        ap.error("--rate must be > 0")
    a.url = a.url or DEFAULT_URL
    try:
        accept_url("auvsil.live", a.url, a.allow_ttl)
    except BusUrlError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    import lcm
    import matplotlib

    has_display = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    headless = a.headless or not has_display
    if headless and not a.headless:
        print("auvsil.live: no display, drawing headless"
              + ("" if a.save else " (give --save PNG to see the result)"), file=sys.stderr)
    if headless:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not headless:
        plt.ion()
    try:
        lc = lcm.LCM(a.url)
    except Exception as e:  # noqa: BLE001 - lcm raises a plain error for bad URLs
        print(f"error: cannot open LCM {a.url!r}: {e}", file=sys.stderr)
        return 2
    state = LiveState()
    for ch in ("STATE_TRUTH", "STATE_EST", "CLEARANCE_TRUTH", "GUIDANCE", "CAS_STATUS",
               "FLS_IMAGE", "RUN_INFO"):
        sub = lc.subscribe(ch, state.handle)
        # LCM drops past 30 queued messages per subscription; a redraw takes longer than that
        # at 50 Hz under a fast replay
        sub.set_queue_capacity(100000)
    fig = LiveFigure(plt)
    if not headless:
        plt.show(block=False)
    print(f"listening on {a.url}", flush=True)
    t0 = time.monotonic()
    frames = 0
    period = 1.0 / a.rate
    try:
        while True:
            t_next = time.monotonic() + period
            while (left := t_next - time.monotonic()) > 0:
                lc.handle_timeout(max(1, int(left * 1000)))
            fig.draw(state)
            frames += 1
            now = time.monotonic()
            if a.frames is not None and frames >= a.frames:
                break
            if a.duration is not None and now - t0 >= a.duration:
                break
            if (a.idle_exit is not None and state.last_msg_wall is not None
                    and now - state.last_msg_wall >= a.idle_exit):
                break
            if not headless and not plt.fignum_exists(fig.fig.number):
                break
    except KeyboardInterrupt:
        pass
    fig.draw(state)
    if a.save:
        fig.fig.savefig(a.save, dpi=90)
    if a.summary:
        print(json.dumps(state.summary()), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
