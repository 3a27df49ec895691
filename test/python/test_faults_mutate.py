"""python -m auvsil.faults mutate: seeded edits of a recorded log, on small synthetic logs."""

from __future__ import annotations

import lcm
import pytest
from auvsil import cas_status_t, faults, logs, sonar_ranges_t, vehicle_state_t

WALL0 = 1_700_000_000_000_000  # event stamps: a wall clock, 1 us per simulated us
DT = 100_000  # [us] 10 Hz


def _state(k: int) -> vehicle_state_t:
    m = vehicle_state_t()
    m.utime, m.north_m, m.depth_m, m.fin_rad = k * DT, float(k), 50.0 + k, [0.01 * k] * 4
    return m


def _ranges(k: int) -> sonar_ranges_t:
    m = sonar_ranges_t()
    m.utime, m.max_range_m = k * DT, 50.0
    m.vertical_altimeter_m, m.vertical_altimeter_status = 20.0 + k, 1
    m.fls_m = [10.0 + b for b in range(45)]
    m.fls_status = [1] * 45
    m.fls_beam_angle_rad = [0.01 * b for b in range(45)]
    return m


def _status(k: int) -> cas_status_t:
    m = cas_status_t()
    m.utime, m.mode_name, m.reason = k * DT, "transit", f"tick {k}"
    return m


def _write(path, n=100, offset=0.0):
    """STATE_EST, SONAR_RANGES and CAS_STATUS at 10 Hz over n ticks and a channel of an
    unknown type (RAW); ``offset`` is added to north_m (to tell a spliced log apart)."""
    events = []
    for k in range(n):
        ts = WALL0 + k * DT
        s = _state(k)
        s.north_m += offset
        events += [("STATE_EST", s, ts), ("SONAR_RANGES", _ranges(k), ts + 10),
                   ("CAS_STATUS", _status(k), ts + 20), ("RAW", bytes([k % 256]) * 5, ts + 30)]
    return logs.write_log(path, events)


def _events(path):
    return [(e.timestamp, e.channel, e.data) for e in lcm.EventLog(str(path), "r")]


def _msgs(path, channel):
    cls = logs.lcm_type(logs.CHANNEL_TYPES[channel])
    return [cls.decode(d) for _, c, d in _events(path) if c == channel]


def _on(events, channel):
    return [(t, d) for t, c, d in events if c == channel]


@pytest.fixture
def src(tmp_path):
    return _write(tmp_path / "in.lcmlog")


def run(*args) -> int:
    return faults.main(["mutate", *map(str, args)])


def test_drop_is_seeded_windowed_and_leaves_other_channels_alone(src, tmp_path, capsys):
    out = tmp_path / "out.lcmlog"
    assert run(src, "-o", out, "--drop", "STATE_EST:0.5:2:6", "--seed", 3) == 0
    line = capsys.readouterr().out
    assert line.count("\n") == 1 and "drop STATE_EST [2, 6] s:" in line and "of 41 dropped" in line
    left = [m.utime for m in _msgs(out, "STATE_EST")]
    gone = sorted(set(k * DT for k in range(100)) - set(left))
    assert gone and all(2_000_000 <= t <= 6_000_000 for t in gone)
    a, b = _events(src), _events(out)
    for ch in ("SONAR_RANGES", "CAS_STATUS", "RAW"):
        assert _on(a, ch) == _on(b, ch)  # byte for byte, same stamps
    kept = {t for t, _ in _on(b, "STATE_EST")}
    assert [x for x in _on(a, "STATE_EST") if x[0] in kept] == _on(b, "STATE_EST")
    # the same seed drops the same messages, another seed others
    again = tmp_path / "again.lcmlog"
    assert run(src, "-o", again, "--drop", "STATE_EST:0.5:2:6", "--seed", 3) == 0
    assert again.read_bytes() == out.read_bytes()
    other = tmp_path / "other.lcmlog"
    assert run(src, "-o", other, "--drop", "STATE_EST:0.5:2:6", "--seed", 4) == 0
    assert [m.utime for m in _msgs(other, "STATE_EST")] != left


def test_drop_fraction_is_near_the_one_asked(tmp_path, capsys):
    src = logs.write_log(tmp_path / "long.lcmlog",
                         [("STATE_EST", _state(k), WALL0 + k * DT) for k in range(3000)])
    for fraction in (0.1, 0.5, 0.9):
        out = tmp_path / f"d{fraction}.lcmlog"
        assert run(src, "-o", out, "--drop", f"STATE_EST:{fraction}") == 0
        n = len(_events(out))
        assert abs((3000 - n) / 3000 - fraction) < 0.03
    assert run(src, "-o", tmp_path / "all.lcmlog", "--drop", "STATE_EST:1") == 0
    assert _events(tmp_path / "all.lcmlog") == []
    assert run(src, "-o", tmp_path / "none.lcmlog", "--drop", "STATE_EST:0") == 0
    assert (tmp_path / "none.lcmlog").read_bytes() == src.read_bytes()


def test_delay_moves_utime_and_event_stamp_and_keeps_the_log_sorted(src, tmp_path, capsys):
    out = tmp_path / "out.lcmlog"
    assert run(src, "-o", out, "--delay", "SONAR_RANGES:0.25:3:5") == 0
    assert "delay SONAR_RANGES [3, 5] s +0.25 s: 21 delayed" in capsys.readouterr().out
    a, b = _events(src), _events(out)
    assert [t for t, _, _ in b] == sorted(t for t, _, _ in b)
    before = {sonar_ranges_t.decode(d).utime: (t, d) for t, d in _on(a, "SONAR_RANGES")}
    after = [(t, sonar_ranges_t.decode(d)) for t, d in _on(b, "SONAR_RANGES")]
    assert len(after) == 100
    moved = 0
    for t, m in after:
        k = round(m.vertical_altimeter_m - 20)  # the tick it was measured at
        if m.utime == k * DT + 250_000:
            assert 30 <= k <= 50
            t0, _ = before[m.utime - 250_000]
            assert t == t0 + 250_000  # the stamp moves on the log's own clock
            assert list(m.fls_m) == [10.0 + b for b in range(45)]
            moved += 1
        else:
            assert (t, m.encode()) == before[m.utime]
    assert moved == 21
    for ch in ("STATE_EST", "CAS_STATUS", "RAW"):
        assert _on(a, ch) == _on(b, ch)


def test_delay_follows_the_sim_clock_of_a_fast_run(tmp_path):
    # a lockstep run at 10x real time: 1 s simulated = 0.1 s of the logger's wall clock
    from auvsil import sim_clock_t

    events = []
    for k in range(50):
        c = sim_clock_t()
        c.utime, c.tick, c.tick_period_us = k * DT, k, DT
        ts = WALL0 + k * DT // 10
        events += [("SIM_CLOCK", c, ts), ("STATE_EST", _state(k), ts + 5)]
    src = logs.write_log(tmp_path / "fast.lcmlog", events)
    out = tmp_path / "out.lcmlog"
    assert run(src, "-o", out, "--delay", "STATE_EST:1:0:0") == 0
    (t, d), = [(t, d) for t, d in _on(_events(out), "STATE_EST")
               if vehicle_state_t.decode(d).north_m == 0.0]
    assert vehicle_state_t.decode(d).utime == 1_000_000
    assert t == WALL0 + 100_000 + 5  # 1 s simulated later = 10 ticks = 0.1 s of wall clock


def test_bias_adds_to_scalars_and_each_array_element_in_the_window(src, tmp_path, capsys):
    out = tmp_path / "out.lcmlog"
    assert run(src, "-o", out, "--bias", "SONAR_RANGES.fls_m:-2.0:1:2",
               "--bias", "SONAR_RANGES.vertical_altimeter_m:0.5",
               "--bias", "SONAR_RANGES.fls_status:-1:1.5:1.5") == 0
    line = capsys.readouterr().out
    assert "bias SONAR_RANGES.fls_m [1, 2] s -2: 11 changed" in line
    assert "bias SONAR_RANGES.vertical_altimeter_m +0.5: 100 changed" in line
    for m in _msgs(out, "SONAR_RANGES"):
        k = m.utime // DT
        shift = -2.0 if 10 <= k <= 20 else 0.0
        assert list(m.fls_m) == [10.0 + b + shift for b in range(45)]
        assert m.vertical_altimeter_m == 20.5 + k
        assert list(m.fls_status) == [0 if k == 15 else 1] * 45
        assert list(m.fls_beam_angle_rad) == [0.01 * b for b in range(45)]
    assert _on(_events(src), "STATE_EST") == _on(_events(out), "STATE_EST")


def test_freeze_holds_the_last_message_before_the_window(src, tmp_path, capsys):
    out = tmp_path / "out.lcmlog"
    assert run(src, "-o", out, "--freeze", "STATE_EST", "--from-s", 4, "--to-s", 6) == 0
    assert "freeze STATE_EST [4, 6] s: 21 replaced by the message of 3.9 s" in \
        capsys.readouterr().out
    for m in _msgs(out, "STATE_EST"):
        k = m.utime // DT
        held = 39 if 40 <= k <= 60 else k
        assert (m.north_m, m.depth_m, list(m.fin_rad)) == (held, 50.0 + held, [0.01 * held] * 4)
    a, b = _events(src), _events(out)
    assert [(t, c) for t, c, _ in a] == [(t, c) for t, c, _ in b]  # same events, same stamps
    assert _on(a, "SONAR_RANGES") == _on(b, "SONAR_RANGES")


def test_freeze_from_the_start_holds_the_first_message(src, tmp_path):
    out = tmp_path / "out.lcmlog"
    assert run(src, "-o", out, "--freeze", "CAS_STATUS::0.5") == 0
    got = _msgs(out, "CAS_STATUS")
    assert [m.reason for m in got[:8]] == ["tick 0"] * 6 + ["tick 6", "tick 7"]
    assert [m.utime for m in got[:8]] == [k * DT for k in range(8)]


def test_splice_replaces_the_window_with_the_other_log(src, tmp_path, capsys):
    other = _write(tmp_path / "other.lcmlog", n=100, offset=1000.0)
    out = tmp_path / "out.lcmlog"
    assert run(src, "-o", out, "--splice", f"{other}:2:3") == 0
    assert "splice other.lcmlog [2, 3] s: 33 removed, 33 inserted" in capsys.readouterr().out
    north = [(m.utime, m.north_m) for m in _msgs(out, "STATE_EST")]
    assert north == [(k * DT, k + (1000.0 if 20 <= k <= 30 else 0.0)) for k in range(100)]
    assert _on(_events(src), "RAW") == _on(_events(out), "RAW")  # no utime: never spliced
    # only the channels asked for
    out2 = tmp_path / "out2.lcmlog"
    assert run(src, "-o", out2, "--splice", f"{other}:2:3",
               "--splice-channels", "CAS_STATUS") == 0
    assert _events(out2) == _events(src)  # CAS_STATUS is the same in both logs


def test_operations_apply_in_order_and_the_input_may_be_the_output(src, tmp_path, capsys):
    before = _events(src)
    assert run(src, "-o", src, "--bias", "STATE_EST.north_m:100", "--freeze",
               "STATE_EST:5:5") == 0
    got = [(m.utime, m.north_m) for m in _msgs(src, "STATE_EST")]
    assert got[50] == (5_000_000, 149.0)  # the held message already has the bias
    assert got[49] == (4_900_000, 149.0) and got[51] == (5_100_000, 151.0)
    assert _on(before, "RAW") == _on(_events(src), "RAW")


@pytest.mark.parametrize(("args", "word"), [
    (["--drop", "STATE_ESTX:0.5"], "no channel 'STATE_ESTX'"),
    (["--drop", "STATE_EST:1.5"], "[0, 1]"),
    (["--drop", "STATE_EST:half"], "not a number"),
    (["--drop", "STATE_EST"], "CHANNEL:FRACTION"),
    (["--drop", "STATE_EST:0.1:3"], "CHANNEL:FRACTION"),
    (["--drop", "STATE_EST:0.1:5:3"], "after"),
    (["--drop", "RAW:0.5"], "no known LCM type"),
    (["--delay", "SONAR_RANGES:-1"], "SECONDS"),
    (["--delay", "SONAR_RANGES:inf"], "finite"),
    (["--bias", "SONAR_RANGES.fls_x:1"], "no field 'fls_x'"),
    (["--bias", "SONAR_RANGES:1"], "CHANNEL.FIELD"),
    (["--bias", "CAS_STATUS.mode_name:1"], "not a number"),
    (["--bias", "SONAR_RANGES.fls_status:0.5"], "whole"),
    (["--bias", "SONAR_RANGES.fls_status:200"], "overflows"),
    (["--bias", "SONAR_RANGES.fls_m:nan"], "finite"),
    (["--freeze", "STATE_EST:1"], "CHANNEL:T0:T1"),
    (["--splice", "missing.lcmlog:1:2"], "no such log"),
    (["--splice", "in.lcmlog:1"], "OTHER.lcmlog:T0:T1"),
    (["--splice", "in.lcmlog:1:2", "--splice-channels", "NOPE"], "NOPE"),
    (["--from-s", "5", "--to-s", "4", "--drop", "STATE_EST:0.5"], "after"),
    ([], "no operation"),
])
def test_bad_operations_exit_2_and_leave_no_output(src, tmp_path, capsys, args, word):
    out = tmp_path / "out.lcmlog"
    args = [a.replace("in.lcmlog", str(src)) if a.startswith("in.lcmlog") else a for a in args]
    assert run(src, "-o", out, *args) == 2
    assert word in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.lcmlog"]


def test_a_failed_mutate_keeps_an_existing_output(src, tmp_path, capsys):
    out = tmp_path / "out.lcmlog"
    out.write_bytes(b"previous")
    assert run(src, "-o", out, "--bias", "SONAR_RANGES.fls_status:500") == 2
    assert out.read_bytes() == b"previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.lcmlog", "out.lcmlog"]


def test_bad_inputs_exit_2(tmp_path, capsys):
    junk = tmp_path / "junk.lcmlog"
    junk.write_bytes(b"this is not an LCM log at all")
    assert run(junk, "-o", tmp_path / "o.lcmlog", "--drop", "X:0.5") == 2
    assert "not an LCM log" in capsys.readouterr().err
    assert run(tmp_path / "none.lcmlog", "-o", tmp_path / "o.lcmlog", "--drop", "X:0.5") == 2
    assert "no such log" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:  # argparse: a window bound that is no number
        run(junk, "-o", tmp_path / "o.lcmlog", "--from-s", "soon", "--drop", "X:0.5")
    assert e.value.code == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["junk.lcmlog"]


def test_mutate_a_fault_log(tmp_path, capsys):
    """A fault log is a log too: delaying its FAULTS moves the publish stamp only."""
    from auvsil import fault_t

    path = tmp_path / "F.lcmlog"
    faults.write_fault_log(path, [{"t_s": 10, "target": "fls", "kind": "dropout"}])
    assert run(path, "-o", path, "--delay", "FAULTS:2") == 0
    (e,) = list(lcm.EventLog(str(path), "r"))
    f = fault_t.decode(e.data)
    assert (e.timestamp, f.utime, f.start_utime) == (12_000_000, 12_000_000, 10_000_000)
