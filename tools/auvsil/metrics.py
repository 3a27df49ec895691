"""Run metrics (docs/design.md ``metrics.json``) computed from a run's LCM log.

``compute_metrics(log, scenario=None, wall_time_s=None) -> dict`` returns the keys
below (JSON-safe: a value that cannot be computed is ``None``). Times are
simulated seconds unless the name says wall. Every message's ``utime`` is the
simulated time; a sampled quantity is held from its sample until the next one
(zero-order hold), the last sample for at most the channel's median period and
never past the end of the run. "Mode at t" is the ``CAS_STATUS.mode`` of the
latest status with ``utime <= t``; the same hold is used for the latest
``GUIDANCE`` and ``AUTOPILOT_REF`` at t.

Keys of docs/design.md:

scenario
    The scenario's ``name`` (``--scenario FILE``), else the run folder's name
    when the log is ``<folder>/run.lcmlog``, else the log file's stem.
completed
    True when any ``GUIDANCE.mission_complete`` is 1 (the last waypoint's circle
    of acceptance was reached), or when the run stopped with the reason
    "mission complete" (gnc ends the run on the 50 Hz tick it reaches the last
    waypoint, which may come before its next 10 Hz GUIDANCE message).
collided
    True when any ``CLEARANCE_TRUTH.contact`` is not CONTACT_NONE.
min_clearance_m
    Least ``CLEARANCE_TRUTH.min_m``: distance from the hull surface to bottom,
    ice or sea surface, over the run.
critical_violation_s
    Time with ``CLEARANCE_TRUTH.min_m`` below the critical distance: the
    scenario's ``cas.critical_distance_m``, else the last non-zero
    ``CAS_STATUS.critical_distance_m``, else config/cas/cas.yaml's (thesis table 11.1). The
    value used is reported as ``critical_distance_m``.
xte_rms_m, xte_max_m
    Cross-track error (eq. 6.1.1, positive to starboard) of the true position
    (``STATE_TRUTH``; ``STATE_EST`` if no truth) to the current leg of the
    latest ``GUIDANCE`` (its ``leg_start``/``leg_end``), time-weighted RMS and
    largest absolute value. Only samples on a waypoint leg
    (``waypoint_index >= 0``, mission not complete, leg longer than 0) while
    the CAS mode is transit (or disabled, or no CAS runs): reflexive
    manoeuvres, edge following, depth limit and safe hold are avoidance
    manoeuvres off the line and are excluded. Without a state channel the
    logged ``GUIDANCE.cross_track_m`` is used.
altitude_error_rms_m
    Time-weighted RMS of true altitude (``CLEARANCE_TRUTH.altitude_m``; the
    measured ``GUIDANCE.altitude_m`` if no truth) minus the leg's
    ``GUIDANCE.altitude_ref_m``, only where altitude control was asked: on a
    waypoint leg, CAS mode transit (or disabled / no CAS), latest
    ``AUTOPILOT_REF.vertical_mode`` VERTICAL_ALTITUDE (assumed when no
    AUTOPILOT_REF is logged) and not depth-limited, i.e. the depth the altitude
    reference asks for (vehicle depth + altitude - altitude_ref) is not
    shallower than ``AUTOPILOT_REF.min_depth_m`` (thesis 10.3: there the
    depth controller holds the vehicle, not the bottom follower).
path_length_m
    3-D distance travelled: sum of the steps between consecutive
    ``STATE_TRUTH`` positions (north, east, depth); ``STATE_EST`` if no truth.
sim_time_s
    Largest ``SIM_CLOCK`` tick utime (command TICK); without SIM_CLOCK the
    largest ``STATE_TRUTH``/``STATE_EST`` utime, else the largest utime of any
    channel.
wall_time_s
    The value passed in (the launcher's stopwatch), else the span of the log's
    receive timestamps (wall clock of the logger).
rt_factor
    sim_time_s / wall_time_s (None when the wall time is 0).
cas_mode_time_s
    Seconds spent in each CAS mode (held ``CAS_STATUS.mode``), one key per mode
    name: disabled, transit, reflexive, depth_limit, edge_follow, safe_hold. All
    zero when no CAS status was logged.
reflexive_count, edge_follow_count
    Largest ``CAS_STATUS.reflexive_count`` / ``edge_follow_count`` (the CAS's
    own counters of manoeuvres started); 0 without CAS status.

Faults and fail-safe reactions (docs/faults.md):

faults_injected
    Number of faults on ``FAULTS`` (each published once by the replayer), and
    ``faults``: each one's ``t_s`` (start), ``target``, ``kind``, ``value``,
    ``value2`` and ``duration_s``.
sonar_faulted_returns, sonar_noise_dropouts, sonar_spurious_echoes
    Sums of ``SONAR_TRUTH.faulted_returns`` / ``noise_dropouts`` /
    ``spurious_echoes``: sonar returns changed by injected faults, lost to the
    sensor model, and replaced by its ghost echoes.
cas_input_faults_s
    Seconds each input fault was seen by the CAS's watchdogs (held
    ``CAS_STATUS.input_faults``, a comma list): state_lost, nav_frozen,
    guidance_lost, sonar_lost, altimeters_lost.
cas_reaction_time_s, cas_reactions, cas_reaction_count
    Seconds in each fail-safe reaction (held ``CAS_STATUS.reaction``:
    nav_lost_hold, guidance_lost_hold, sonar_lost_hold,
    altimeters_lost_depth_hold, mission_abort); each start of a reaction as
    ``{t_s, reaction}``; how many started.
cas_rejected_inputs
    Largest ``CAS_STATUS.rejected_inputs`` (input messages the CAS refused).

Progress monitor (docs/cas.md "Progress monitor"):

cas_progress_escalations, cas_progress_stage_max, cas_progress_stall_max_s, cas_progress_events
    Largest ``CAS_STATUS.progress_escalations`` (escalations of the monitor); the highest
    ``progress_stage`` reached (0 none, 1 other side, 2 waypoint skipped, 3 safe hold); the
    longest time without progress (largest ``progress_stall_s``, s); each
    escalation as ``{t_s, stage, reason}`` (stage by name: other_side, skip_waypoint,
    safe_hold).

Extra keys: ``critical_distance_m``, ``contact`` (none/bottom/ice/surface, the
first contact) and ``first_contact_s``, ``min_clearance_t_s``,
``min_clearance_bottom_m``, ``min_clearance_ice_m``, ``xte_time_s`` and
``altitude_time_s`` (the time the two error metrics cover),
``altitude_error_max_m``, ``path_length_horizontal_m``, ``final_waypoint_index``,
``n_waypoints``, ``skipped_waypoints``, ``stop_reason``, ``log_events``,
``log_truncated``, ``log_corrupt_bytes``, ``log_bad_messages``, ``foreign_messages`` and
``foreign_message_kinds`` (messages no participant of the run can have published,
auvsil.provenance: ``{reason: {channel: count}}``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from . import provenance
from .logs import Log, read_log

MODE_NAMES = {0: "disabled", 1: "transit", 2: "reflexive", 3: "depth_limit",
              4: "edge_follow", 5: "safe_hold"}
MODE_DISABLED, MODE_TRANSIT = 0, 1
CONTACT_NAMES = {0: "none", 1: "bottom", 2: "ice", 3: "surface"}
VERTICAL_ALTITUDE = 0


def default_critical_distance_m() -> float:
    """The CAS's critical distance when neither scenario nor log gives one: cas.yaml's."""
    from .scenario import Cas

    return Cas.from_cas_yaml().critical_distance_m

DESIGN_KEYS = ("scenario", "completed", "collided", "min_clearance_m", "critical_violation_s",
               "xte_rms_m", "xte_max_m", "altitude_error_rms_m", "path_length_m",
               "sim_time_s", "wall_time_s", "rt_factor", "cas_mode_time_s",
               "reflexive_count", "edge_follow_count")


# ---------------------------------------------------------------------------
# helpers on time series


def _sorted(t: np.ndarray):
    """Order of samples by time (stable), to tolerate out-of-order receive."""
    if len(t) < 2 or np.all(np.diff(t) >= 0):
        return None
    return np.argsort(t, kind="stable")


def hold_index(t_src: np.ndarray, t_query: np.ndarray) -> np.ndarray:
    """Index of the latest source sample with t_src <= t_query (-1 if none); t_src sorted."""
    return np.searchsorted(t_src, t_query, side="right") - 1


def hold_durations(t: np.ndarray, t_end: float) -> np.ndarray:
    """How long each sample holds: to the next sample; the last one for at most the
    median period and not past t_end."""
    if len(t) == 0:
        return np.zeros(0)
    d = np.diff(t)
    period = float(np.median(d)) if len(d) else 0.0
    last = min(max(t_end - t[-1], 0.0), period) if len(d) else max(t_end - t[-1], 0.0)
    return np.append(d, last)


def cross_track(n, e, n0, e0, n1, e1):
    """Signed cross-track error of (n, e) to the leg (n0, e0)->(n1, e1), starboard positive
    (eq. 6.1.1: e = -(x - x_k) sin(alpha_k) + (y - y_k) cos(alpha_k))."""
    alpha = np.arctan2(e1 - e0, n1 - n0)
    return -(n - n0) * np.sin(alpha) + (e - e0) * np.cos(alpha)


def _rms(x, w):
    if len(x) == 0 or not np.sum(w) > 0:
        return None
    return float(np.sqrt(np.sum(w * x * x) / np.sum(w)))


def _f(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


# ---------------------------------------------------------------------------


def _state(log: Log):
    for name in ("STATE_TRUTH", "STATE_EST"):
        if log.count(name):
            st = log[name]
            if len(st):
                return st
    return None


def _series(ch):
    """(t_s, order-fixed columns accessor) for a channel."""
    t = ch.t_s
    order = _sorted(t)
    if order is None:
        return t, lambda f: ch[f]
    return t[order], lambda f: ch[f][order]


def sim_time_s(log: Log) -> float:
    clk = log.get("SIM_CLOCK")
    if len(clk):
        ticks = clk.utime[clk.command == 0]
        if len(ticks):
            return float(ticks.max()) * 1e-6
    st = _state(log)
    if st is not None:
        return float(st.utime.max()) * 1e-6
    best = 0
    for c in log.channels:
        ch = log[c]
        if "utime" in ch and len(ch):
            best = max(best, int(ch.utime.max()))
    return best * 1e-6


def _scenario_name(log: Log, scenario) -> str:
    if scenario is not None:
        return scenario.name
    p = Path(log.path)
    if p.stem == "run" and p.parent.name:
        return p.parent.name
    return p.stem


def _mode_ok(cas_t, cas_mode, t):
    """Mask: CAS mode at t is transit or disabled (all True when no CAS ran)."""
    if len(cas_t) == 0:
        return np.ones(len(t), bool)
    k = hold_index(cas_t, t)
    m = cas_mode[np.maximum(k, 0)]
    return (k >= 0) & ((m == MODE_TRANSIT) | (m == MODE_DISABLED))


def compute_metrics(log, scenario=None, wall_time_s: float | None = None,
                    participants=None) -> dict:
    """Metrics of a run (see the module docstring). ``log``: a Log or a path;
    ``participants``: the run's lockstep participants, for ``foreign_messages``."""
    if not isinstance(log, Log):
        log = read_log(log)
    if scenario is not None and not hasattr(scenario, "cas"):
        from .scenario import load_scenario

        scenario = load_scenario(scenario)
    m: dict = {"scenario": _scenario_name(log, scenario)}
    t_end = sim_time_s(log)

    gd = log.get("GUIDANCE")
    g_t, g = _series(gd)
    clr = log.get("CLEARANCE_TRUTH")
    c_t, c = _series(clr)
    cas = log.get("CAS_STATUS")
    s_t, s = _series(cas)
    cas_mode = s("mode").astype(int) if len(cas) else np.zeros(0, int)
    ref = log.get("AUTOPILOT_REF")
    r_t, r = _series(ref)

    m["completed"] = bool(len(gd) and np.any(g("mission_complete") == 1))
    contact = c("contact") if len(clr) else np.zeros(0, int)
    hit = np.flatnonzero(contact != 0)
    m["collided"] = bool(len(hit))
    min_m = c("min_m") if len(clr) else np.zeros(0)
    finite = np.isfinite(min_m)
    m["min_clearance_m"] = _f(np.min(min_m[finite])) if finite.any() else None

    crit = None
    if scenario is not None:
        crit = scenario.cas.critical_distance_m
    elif len(cas):
        cd = s("critical_distance_m")
        cd = cd[np.isfinite(cd) & (cd > 0)]
        if len(cd):
            crit = float(cd[-1])
    if crit is None:
        crit = default_critical_distance_m()
    dur_c = hold_durations(c_t, t_end)
    m["critical_violation_s"] = float(np.sum(dur_c[finite & (min_m < crit)])) if len(clr) else 0.0

    # --- cross-track error on waypoint legs in transit -----------------------
    st = _state(log)
    xte, w_x = np.zeros(0), np.zeros(0)
    mid, w_mid = np.zeros(0), np.zeros(0)
    if len(gd):
        if st is not None:
            x_t, x = _series(st)
            k = hold_index(g_t, x_t)
            kk = np.maximum(k, 0)
            n0, e0 = g("leg_start_north_m")[kk], g("leg_start_east_m")[kk]
            n1, e1 = g("leg_end_north_m")[kk], g("leg_end_east_m")[kk]
            leg = np.hypot(n1 - n0, e1 - e0)
            ok = ((k >= 0) & (g("waypoint_index")[kk] >= 0) & (g("mission_complete")[kk] == 0)
                  & (leg > 0))
            ok &= _mode_ok(s_t, cas_mode, x_t)
            with np.errstate(invalid="ignore", divide="ignore"):
                e_all = cross_track(x("north_m"), x("east_m"), n0, e0, n1, e1)
            ok &= np.isfinite(e_all)
            dur = hold_durations(x_t, t_end)
            # The middle half of legs of 100 m or more: the steady error, turns left out.
            with np.errstate(invalid="ignore", divide="ignore"):
                along = ((x("north_m") - n0) * (n1 - n0) + (x("east_m") - e0) * (e1 - e0)) / leg
            middle = ok & (leg >= 100.0) & (along > 0.25 * leg) & (along < 0.75 * leg)
            mid, w_mid = e_all[middle], dur[middle]
        else:
            e_all = g("cross_track_m")
            ok = (g("waypoint_index") >= 0) & (g("mission_complete") == 0) & np.isfinite(e_all)
            ok &= _mode_ok(s_t, cas_mode, g_t)
            dur = hold_durations(g_t, t_end)
        xte, w_x = e_all[ok], dur[ok]
    m["xte_rms_m"] = _rms(xte, w_x)
    m["xte_max_m"] = _f(np.max(np.abs(xte))) if len(xte) else None
    m["xte_leg_middle_rms_m"] = _rms(mid, w_mid)

    # --- altitude error where altitude control was asked ---------------------
    alt_err, w_a = np.zeros(0), np.zeros(0)
    if len(gd):
        if len(clr):
            a_t, alt = c_t, c("altitude_m")
            dur = dur_c
        else:
            a_t, alt = g_t, g("altitude_m")
            dur = hold_durations(g_t, t_end)
        k = hold_index(g_t, a_t)
        kk = np.maximum(k, 0)
        aref = g("altitude_ref_m")[kk]
        ok = ((k >= 0) & (g("waypoint_index")[kk] >= 0) & (g("mission_complete")[kk] == 0)
              & np.isfinite(alt) & (alt >= 0))
        ok &= _mode_ok(s_t, cas_mode, a_t)
        if len(ref):
            kr = hold_index(r_t, a_t)
            kr0 = np.maximum(kr, 0)
            ok &= (kr >= 0) & (r("vertical_mode")[kr0] == VERTICAL_ALTITUDE)
            min_depth = r("min_depth_m")[kr0]
            if st is not None:
                x_t, x = _series(st)
                depth = np.interp(a_t, x_t, x("depth_m"))
                wanted_depth = depth + alt - aref  # depth that would give the leg's altitude
                ok &= ~(wanted_depth < min_depth)
        alt_err, w_a = (alt - aref)[ok], dur[ok]
    m["altitude_error_rms_m"] = _rms(alt_err, w_a)

    # --- path, time -----------------------------------------------------------
    if st is not None:
        x_t, x = _series(st)
        dn, de, dd = np.diff(x("north_m")), np.diff(x("east_m")), np.diff(x("depth_m"))
        m["path_length_m"] = float(np.nansum(np.sqrt(dn * dn + de * de + dd * dd)))
        horiz = float(np.nansum(np.hypot(dn, de)))
    else:
        m["path_length_m"], horiz = 0.0, 0.0
    m["sim_time_s"] = t_end
    wall = float(wall_time_s) if wall_time_s is not None else log.wall_time_s
    m["wall_time_s"] = wall
    m["rt_factor"] = t_end / wall if wall > 0 else None

    # --- CAS modes --------------------------------------------------------------
    times = dict.fromkeys(MODE_NAMES.values(), 0.0)
    if len(cas):
        dur = hold_durations(s_t, t_end)
        for code, name in MODE_NAMES.items():
            times[name] = float(np.sum(dur[cas_mode == code]))
    m["cas_mode_time_s"] = times
    m["reflexive_count"] = int(s("reflexive_count").max()) if len(cas) else 0
    m["edge_follow_count"] = int(s("edge_follow_count").max()) if len(cas) else 0

    m.update(_fault_metrics(log, t_end, s_t, s))
    m.update(_progress_metrics(cas, s_t, s))

    # --- extras -----------------------------------------------------------------
    m["critical_distance_m"] = crit
    m["contact"] = CONTACT_NAMES.get(int(contact[hit[0]]), "unknown") if len(hit) else "none"
    m["first_contact_s"] = float(c_t[hit[0]]) if len(hit) else None
    m["min_clearance_t_s"] = float(c_t[np.flatnonzero(finite)[np.argmin(min_m[finite])]]) \
        if finite.any() else None
    for key, f in (("min_clearance_bottom_m", "bottom_m"), ("min_clearance_ice_m", "ice_m")):
        v = c(f) if len(clr) else np.zeros(0)
        v = v[np.isfinite(v)]
        m[key] = float(v.min()) if len(v) else None
    m["xte_time_s"] = float(np.sum(w_x))
    m["altitude_time_s"] = float(np.sum(w_a))
    m["altitude_error_max_m"] = _f(np.max(np.abs(alt_err))) if len(alt_err) else None
    m["path_length_horizontal_m"] = horiz
    m["final_waypoint_index"] = int(g("waypoint_index")[-1]) if len(gd) else None
    m["n_waypoints"] = int(g("n_waypoints")[-1]) if len(gd) else (
        len(scenario.waypoints) if scenario is not None else None)
    if len(cas):
        sk = np.unique(s("skipped_waypoint"))
        m["skipped_waypoints"] = [int(v) for v in sk if v >= 0]
    else:
        m["skipped_waypoints"] = []
    m["stop_reason"] = stop_reason(log)
    if m["stop_reason"] == "mission complete":
        m["completed"] = True
    # The plant ends the run on contact ("collided with ..."): a contact the 10 Hz clearance
    # messages might not show (a log cut short) still counts.
    if "collided with" in (m["stop_reason"] or ""):
        m["collided"] = True
    m.update(nav_metrics(log))
    m["log_events"] = log.n_events
    m["log_truncated"] = bool(log.truncated)
    m["log_corrupt_bytes"] = int(log.corrupt_bytes)
    m["log_bad_messages"] = int(log.bad_messages)
    found = provenance.foreign_messages(log, participants)
    m["foreign_messages"] = provenance.total(found)
    m["foreign_message_kinds"] = found
    return m


# 95 % two-sided bounds of chi-square with 9 degrees of freedom (the NEES of position,
# velocity and attitude): 2.5 % and 97.5 % quantiles.
NEES_DOF = 9
NEES_BOUNDS = (2.700389, 19.022768)
TICK_US = 20000  # the lockstep's base tick (docs/design.md "Time")


def _rotation(roll, pitch, yaw):
    """Body -> NED rotations (n, 3, 3) for ZYX Euler angles (Fossen eq. 2.18)."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    r = np.empty((len(roll), 3, 3))
    r[:, 0, 0], r[:, 0, 1], r[:, 0, 2] = cy * cp, -sy * cr + cy * sp * sr, sy * sr + cy * cr * sp
    r[:, 1, 0], r[:, 1, 1], r[:, 1, 2] = sy * cp, cy * cr + sr * sp * sy, -cy * sr + sp * sy * cr
    r[:, 2, 0], r[:, 2, 1], r[:, 2, 2] = -sp, cp * sr, cp * cr
    return r


def _rotation_vector(r):
    """Rotation vectors (n, 3) of rotation matrices (n, 3, 3) (the log map)."""
    c = np.clip((np.trace(r, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(c)
    w = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], 1)
    s = np.sin(angle)
    k = np.where(s > 1e-9, angle / (2.0 * np.where(s > 1e-9, s, 1.0)), 0.5)
    return w * k[:, None]


def nav_errors(log: Log) -> dict | None:
    """Estimate against truth at the same instants: every ``STATE_EST`` stamped t refers
    to the truth of the tick before (``NAV_STATUS.valid_utime`` says so where logged; the
    ideal navigation republishes the truth it saw). Returns arrays (t_s, north, east, down
    error [m] as truth minus estimate, horizontal truth distance [m] so far) or None when
    the log lacks either channel."""
    est, tru = log.get("STATE_EST"), log.get("STATE_TRUTH")
    if not len(est) or not len(tru):
        return None
    lag = TICK_US
    ns = log.get("NAV_STATUS")
    if len(ns):
        lag = int(np.median(ns["utime"] - ns["valid_utime"]))
    tu = tru["utime"]
    order = np.argsort(tu, kind="stable")
    tu = tu[order]
    want = est["utime"] - lag
    i = np.searchsorted(tu, want)
    ok = (i < len(tu)) & (tu[np.minimum(i, len(tu) - 1)] == want)
    ei = np.flatnonzero(ok)
    ti = order[i[ok]]
    if not len(ei):
        return None
    tn, te, td = tru["north_m"][ti], tru["east_m"][ti], tru["depth_m"][ti]
    step = np.hypot(np.diff(tn), np.diff(te))
    out = {
        "t_s": est["utime"][ei] * 1e-6,
        "truth_utime": tu[i[ok]],
        "est_index": ei,
        "truth_index": ti,
        "north_m": tn - est["north_m"][ei],
        "east_m": te - est["east_m"][ei],
        "down_m": td - est["depth_m"][ei],
        "distance_m": np.concatenate([[0.0], np.cumsum(step)]),
    }
    good = np.isfinite(out["north_m"]) & np.isfinite(out["east_m"]) & np.isfinite(out["down_m"])
    return {k: v[good] for k, v in out.items()}


def nav_nees(log: Log, err: dict | None = None) -> dict | None:
    """NEES of position, velocity and attitude (9 dof) at each ``NAV_STATUS``: the error
    (truth at ``valid_utime`` minus the ``STATE_EST`` of the same tick; attitude as the
    rotation about the NED axes from estimate to truth) weighed by ``covariance_pva``.
    Returns (t_s, nees, 3-sigma of north, east, down [m]) or None."""
    ns = log.get("NAV_STATUS")
    if err is None:
        err = nav_errors(log)
    if not len(ns) or err is None:
        return None
    est, tru = log["STATE_EST"], log["STATE_TRUTH"]
    eu = est["utime"][err["est_index"]]
    pos = np.searchsorted(eu, ns["utime"])
    ok = (pos < len(eu)) & (eu[np.minimum(pos, len(eu) - 1)] == ns["utime"])
    ok &= ns["initialised"] == 1
    if not np.any(ok):
        return None
    k = pos[ok]
    e_i, t_i = err["est_index"][k], err["truth_index"][k]
    r_t = _rotation(tru["roll_rad"][t_i], tru["pitch_rad"][t_i], tru["yaw_rad"][t_i])
    r_e = _rotation(est["roll_rad"][e_i], est["pitch_rad"][e_i], est["yaw_rad"][e_i])

    def vel(ch, idx, r):
        return np.einsum("nij,nj->ni", r, np.stack([ch["u_mps"][idx], ch["v_mps"][idx],
                                                    ch["w_mps"][idx]], 1))

    e = np.concatenate([
        np.stack([err["north_m"][k], err["east_m"][k], err["down_m"][k]], 1),
        vel(tru, t_i, r_t) - vel(est, e_i, r_e),
        _rotation_vector(np.einsum("nij,nkj->nik", r_t, r_e)),
    ], 1)
    cov = np.asarray(ns["covariance_pva"], dtype=float)[ok].reshape(-1, 9, 9)
    good = np.all(np.isfinite(cov.reshape(len(cov), -1)), 1) & np.all(np.isfinite(e), 1)
    e, cov = e[good], cov[good]
    nees = np.einsum("ni,ni->n", e, np.linalg.solve(cov, e[:, :, None])[:, :, 0])
    sig3 = 3.0 * np.sqrt(np.stack([cov[:, 0, 0], cov[:, 1, 1], cov[:, 2, 2]], 1))
    return {"t_s": ns["utime"][ok][good] * 1e-6, "nees": nees, "sigma3_m": sig3,
            "since_dvl_s": ns["since_dvl_s"][ok][good], "error_m": e[:, :3]}


# The current estimate is scored from this time on: twice the estimator's 30 s time
# constant (config/gnc/gnc.yaml, navigation.current_estimator).
CURRENT_SETTLE_S = 60.0


def nav_metrics(log: Log) -> dict:
    """Navigation error keys (docs/metrics.md "Navigation"); None where not computable."""
    m: dict = {"nav_mode": "ains" if len(log.get("NAV_STATUS")) else "ideal"}
    keys = ("nav_horizontal_error_rms_m", "nav_horizontal_error_max_m",
            "nav_horizontal_error_final_m", "nav_vertical_error_rms_m", "nav_vertical_error_max_m",
            "nav_distance_m", "nav_horizontal_drift_per_distance",
            "nav_horizontal_max_error_per_distance", "nav_vertical_drift_per_distance",
            "nav_nees_mean", "nav_nees_in_bounds_fraction", "nav_nees_above_fraction",
            "nav_horizontal_sigma3_max_m", "nav_within_3sigma_fraction", "nav_dvl_outage_max_s",
            "nav_dvl_updates", "nav_rejected_updates", "nav_gate_resets",
            "nav_current_error_rms_mps", "nav_current_error_max_mps")
    m.update({k: None for k in keys})
    err = nav_errors(log)
    if err is None or not len(err["t_s"]):
        return m
    h = np.hypot(err["north_m"], err["east_m"])
    v = np.abs(err["down_m"])
    d = float(err["distance_m"][-1])
    m["nav_horizontal_error_rms_m"] = _f(np.sqrt(np.mean(h * h)))
    m["nav_horizontal_error_max_m"] = _f(np.max(h))
    m["nav_horizontal_error_final_m"] = _f(h[-1])
    m["nav_vertical_error_rms_m"] = _f(np.sqrt(np.mean(v * v)))
    m["nav_vertical_error_max_m"] = _f(np.max(v))
    m["nav_distance_m"] = _f(d)
    if d > 0:
        m["nav_horizontal_drift_per_distance"] = _f(h[-1] / d)
        m["nav_horizontal_max_error_per_distance"] = _f(np.max(h) / d)
        m["nav_vertical_drift_per_distance"] = _f(v[-1] / d)
    # The current in STATE_EST against the truth's, once the estimator has settled.
    est, tru = log.get("STATE_EST"), log.get("STATE_TRUTH")
    ei, ti = err["est_index"], err["truth_index"]
    ce = np.hypot(tru["current_north_mps"][ti] - est["current_north_mps"][ei],
                  tru["current_east_mps"][ti] - est["current_east_mps"][ei])
    late = (err["t_s"] >= CURRENT_SETTLE_S) & np.isfinite(ce)
    if np.any(late):
        m["nav_current_error_rms_mps"] = _f(np.sqrt(np.mean(ce[late] ** 2)))
        m["nav_current_error_max_mps"] = _f(np.max(ce[late]))
    nn = nav_nees(log, err)
    if nn is not None and len(nn["nees"]):
        x = nn["nees"]
        m["nav_nees_mean"] = _f(np.mean(x))
        inb = (x >= NEES_BOUNDS[0]) & (x <= NEES_BOUNDS[1])
        m["nav_nees_in_bounds_fraction"] = _f(np.mean(inb))
        m["nav_nees_above_fraction"] = _f(np.mean(x > NEES_BOUNDS[1]))
        s3h = np.hypot(nn["sigma3_m"][:, 0], nn["sigma3_m"][:, 1])
        m["nav_horizontal_sigma3_max_m"] = _f(np.max(s3h))
        inside = np.all(np.abs(nn["error_m"]) <= nn["sigma3_m"], 1)
        m["nav_within_3sigma_fraction"] = _f(np.mean(inside))
    ns = log.get("NAV_STATUS")
    if len(ns):
        m["nav_dvl_outage_max_s"] = _f(np.max(ns["since_dvl_s"]))
        m["nav_dvl_updates"] = int(ns["dvl_updates"][-1])
        m["nav_rejected_updates"] = int(ns["rejected_updates"][-1])
        m["nav_gate_resets"] = int(ns["gate_resets"][-1])
    return m


FAULT_KIND_NAMES = ("clear", "dropout", "stuck", "bias", "noise", "scale", "max_range",
                    "spurious", "rate_limit", "drift", "freeze", "drop", "delay", "corrupt",
                    "silent")
INPUT_FAULTS = ("state_lost", "nav_frozen", "guidance_lost", "sonar_lost", "altimeters_lost")
REACTIONS = ("nav_lost_hold", "guidance_lost_hold", "sonar_lost_hold",
             "altimeters_lost_depth_hold", "mission_abort")


def _fault_metrics(log: Log, t_end: float, s_t, s) -> dict:
    m: dict = {}
    fl = log.get("FAULTS")
    faults = []
    if len(fl):
        f_t, f = _series(fl)
        start = f("start_utime") if "start_utime" in fl.fields else fl.utime
        for i in range(len(fl)):
            k = int(f("kind")[i])
            faults.append({"t_s": float(start[i]) * 1e-6, "target": str(f("target")[i]),
                           "kind": FAULT_KIND_NAMES[k] if 0 <= k < len(FAULT_KIND_NAMES)
                           else str(k),
                           "value": _f(f("value")[i]), "value2": _f(f("value2")[i]),
                           "duration_s": _f(f("duration_s")[i])})
    m["faults_injected"] = len(faults)
    m["faults"] = faults
    tr = log.get("SONAR_TRUTH")
    m["sonar_faulted_returns"] = int(np.sum(tr["faulted_returns"])) if len(tr) else 0
    m["sonar_noise_dropouts"] = int(np.sum(tr["noise_dropouts"])) if len(tr) else 0
    m["sonar_spurious_echoes"] = int(np.sum(tr["spurious_echoes"])) if len(tr) else 0
    input_s = dict.fromkeys(INPUT_FAULTS, 0.0)
    reaction_s = dict.fromkeys(REACTIONS, 0.0)
    reactions = []
    cas_ch = log.get("CAS_STATUS")
    if len(cas_ch) and "reaction" in cas_ch.fields:
        dur = hold_durations(s_t, t_end)
        faults_col, react_col = s("input_faults"), s("reaction")
        prev = ""
        for i in range(len(s_t)):
            for name in str(faults_col[i]).split(","):
                if name:
                    input_s[name] = input_s.get(name, 0.0) + float(dur[i])
            r = str(react_col[i])
            if r:
                reaction_s[r] = reaction_s.get(r, 0.0) + float(dur[i])
                if r != prev:
                    reactions.append({"t_s": float(s_t[i]), "reaction": r})
            prev = r
        m["cas_rejected_inputs"] = int(np.max(s("rejected_inputs")))
    else:
        m["cas_rejected_inputs"] = 0
    m["cas_input_faults_s"] = input_s
    m["cas_reaction_time_s"] = reaction_s
    m["cas_reactions"] = reactions
    m["cas_reaction_count"] = len(reactions)
    return m


PROGRESS_STAGE_NAMES = {0: "none", 1: "other_side", 2: "skip_waypoint", 3: "safe_hold"}


def _progress_metrics(cas_ch, s_t, s) -> dict:
    """The CAS's progress monitor (docs/cas.md "Progress monitor"): escalations and stages."""
    m: dict = {"cas_progress_escalations": 0, "cas_progress_stage_max": 0,
               "cas_progress_stall_max_s": 0.0, "cas_progress_events": []}
    if not len(cas_ch) or "progress_escalations" not in cas_ch.fields:
        return m
    count, stage, why = s("progress_escalations"), s("progress_stage"), s("progress_reason")
    m["cas_progress_escalations"] = int(np.max(count))
    m["cas_progress_stage_max"] = int(np.max(stage))
    m["cas_progress_stall_max_s"] = float(np.max(s("progress_stall_s")))
    rises = np.flatnonzero(np.diff(count, prepend=0) > 0)
    m["cas_progress_events"] = [
        {"t_s": float(s_t[i]), "stage": PROGRESS_STAGE_NAMES.get(int(stage[i]), str(stage[i])),
         "reason": str(why[i])} for i in rises]
    return m


def stop_reason(log: Log) -> str | None:
    """Why the run ended: the SIM_CLOCK STOP reason, else the last END_RUN/ERROR ack reason."""
    clk = log.get("SIM_CLOCK")
    if len(clk):
        stops = np.flatnonzero(clk.command == 1)
        if len(stops):
            return str(clk.reason[stops[-1]])
    ack = log.get("SIM_ACK")
    if len(ack):
        ends = np.flatnonzero(ack.status != 0)
        if len(ends):
            i = ends[-1]
            return f"{ack.node[i]}: {ack.reason[i]}"
    return None


def to_json(metrics: dict) -> str:
    def clean(v):
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        if isinstance(v, (float, np.floating)):
            return _f(v)
        if isinstance(v, np.integer):
            return int(v)
        if isinstance(v, np.bool_):
            return bool(v)
        return v

    return json.dumps(clean(metrics), indent=2, allow_nan=False)
