"""auvsil.logs: reading lcm-logger files into numpy columns."""

import random
import struct

import lcm
import numpy as np
import pytest
from auvsil import logs

T = logs.lcm_type


def _random_msg(name, rng):
    cls = T(name)
    m = cls()
    for f, tn, dims in zip(cls.__slots__, cls.__typenames__, cls.__dimensions__, strict=True):
        def val(tn=tn):
            if tn == "double":
                return rng.uniform(-1e3, 1e3)
            if tn == "int8_t":
                return rng.randint(-128, 127)
            if tn == "int16_t":
                return rng.randint(0, 5)  # small: also serves as an array length
            if tn == "int32_t":
                return rng.randint(-(2**31), 2**31 - 1)
            if tn == "int64_t":
                return rng.randint(-(2**63), 2**63 - 1)
            if tn == "string":
                return "".join(rng.choice("abcxyz é") for _ in range(rng.randint(0, 12)))
            raise AssertionError(tn)
        if dims is None:
            setattr(m, f, val())
        elif tn == "byte":
            n = rng.randint(0, 50)
            m.data = bytes(rng.randrange(256) for _ in range(n))
            m.n_bytes = n
        elif isinstance(dims[0], str):  # variable length: the count field came first
            setattr(m, f, [val() for _ in range(getattr(m, dims[0]))])
        else:
            setattr(m, f, [val() for _ in range(dims[0])])
    return m


def test_every_type_decodes_like_the_generated_class(tmp_path):
    rng = random.Random(3)
    events, sent = [], {}
    for ch, tn in logs.CHANNEL_TYPES.items():
        for _ in range(7):
            m = _random_msg(tn, rng)
            events.append((ch, m, 1000 + len(events)))
            sent.setdefault(ch, []).append(m)
    rng.shuffle(events)
    # receive order is the file order; keep per-channel order for the comparison
    sent = {ch: [m for c, m, _ in events if c == ch] for ch in sent}
    log = logs.read_log(logs.write_log(tmp_path / "all.lcmlog", events))
    assert log.n_events == len(events) and not log.truncated
    for ch, msgs in sent.items():
        c = log[ch]
        assert len(c) == len(msgs) and c.n_bad == 0
        cls = T(logs.CHANNEL_TYPES[ch])
        for i, m in enumerate(msgs):
            back = cls.decode(m.encode())
            for f in cls.__slots__:
                got = c[f][i]
                want = getattr(back, f)
                if isinstance(want, (list, tuple)):
                    np.testing.assert_array_equal(got, want)
                else:
                    assert got == want, (ch, f)
        assert c.message(len(msgs) - 1).encode() == msgs[-1].encode()


def _state_events(n, channel="STATE_TRUTH"):
    out = []
    for k in range(n):
        s = T("vehicle_state_t")()
        s.utime = k * 20000
        s.north_m = 0.04 * k
        s.fin_rad = [k, -k, 0.5, 0.25]
        out.append((channel, s, 10_000 + 100 * k))
    return out


def test_skips_self_test_and_truncated_last_event(tmp_path):
    ev = _state_events(50)
    ev.insert(3, ("LCM_SELF_TEST", b"self test", 5))
    path = logs.write_log(tmp_path / "a.lcmlog", ev)
    raw = path.read_bytes()
    cut = tmp_path / "cut.lcmlog"
    cut.write_bytes(raw[:-30])  # a killed logger: half an event at the end
    log = logs.read_log(cut)
    assert log.truncated
    assert log.skipped == {"LCM_SELF_TEST": 1}
    assert log.channels == ["STATE_TRUTH"]
    st = log["STATE_TRUTH"]
    assert len(st) == 49
    np.testing.assert_allclose(st.north_m, 0.04 * np.arange(49))
    assert st.fin_rad.shape == (49, 4)
    np.testing.assert_array_equal(st.fin_rad[7], [7, -7, 0.5, 0.25])
    np.testing.assert_allclose(st.t_s[-1], 48 * 0.02)
    assert st.recv_utime[0] == 10_000
    assert log.wall_time_s == pytest.approx(48 * 100e-6)


def test_cross_check_with_lcm_eventlog(tmp_path):
    path = logs.write_log(tmp_path / "a.lcmlog", _state_events(20))
    ev = list(lcm.EventLog(str(path), "r"))
    log = logs.read_log(path)
    st = log["STATE_TRUTH"]
    assert [e.timestamp for e in ev] == st.recv_utime.tolist()
    assert [e.data for e in ev] == [st.raw(i) for i in range(len(st))]


def test_damaged_bytes_are_skipped_and_resynchronised(tmp_path):
    path = logs.write_log(tmp_path / "a.lcmlog", _state_events(10))
    raw = bytearray(path.read_bytes())
    size = len(raw) // 10
    raw[3 * size + 2: 3 * size + 12] = b"\xff" * 10  # smash the header of event 3
    path.write_bytes(bytes(raw))
    log = logs.read_log(path)
    assert log.corrupt_bytes > 0
    np.testing.assert_array_equal(log["STATE_TRUTH"].utime // 20000, [0, 1, 2, 4, 5, 6, 7, 8, 9])


def test_wrong_type_on_a_channel_is_dropped_and_unknown_channel_by_fingerprint(tmp_path):
    ev = _state_events(5)
    bad = T("clearance_t")()
    ev.append(("STATE_TRUTH", bad, 99_999))           # wrong fingerprint
    short = T("vehicle_state_t")().encode()[:-8]
    ev.append(("STATE_TRUTH", short, 99_999))         # right fingerprint, too short
    c = T("clearance_t")()
    c.min_m = 4.5
    ev.append(("MY_CLEARANCE", c, 100_000))           # not in the table
    ev.append(("NOISE", b"\x01\x02", 100_001))        # not an LCM type at all
    log = logs.read_log(logs.write_log(tmp_path / "a.lcmlog", ev))
    assert len(log["STATE_TRUTH"]) == 5 and log["STATE_TRUTH"].n_bad == 2
    assert log["MY_CLEARANCE"].type is T("clearance_t")
    assert log["MY_CLEARANCE"].min_m.tolist() == [4.5]
    assert log["NOISE"].type is None and len(log["NOISE"]) == 1
    assert len(log.get("CAS_STATUS")) == 0 and "mode" in log.get("CAS_STATUS")


def test_not_a_log_and_missing_file(tmp_path):
    p = tmp_path / "x.lcmlog"
    p.write_bytes(b"this is not an lcm log at all" * 4)
    with pytest.raises(logs.LogError):
        logs.read_log(p)
    with pytest.raises(logs.LogError):
        logs.read_log(tmp_path / "missing.lcmlog")
    empty = tmp_path / "empty.lcmlog"
    empty.write_bytes(b"")
    assert logs.read_log(empty).n_events == 0


def test_header_layout_matches_lcm():
    assert logs._HEADER.size == 28
    assert struct.pack(">I", logs._SYNC) == b"\xed\xa1\xda\x01"


def test_summary_cli(tmp_path):
    import subprocess
    import sys

    path = logs.write_log(tmp_path / "a.lcmlog", _state_events(5))
    out = subprocess.run([sys.executable, "-m", "auvsil.logs", str(path)], capture_output=True,
                         text=True, timeout=60, check=True).stdout
    assert "5 events" in out and "STATE_TRUTH" in out and "vehicle_state_t" in out


def test_log_cut_inside_the_first_event_is_an_empty_log(tmp_path):
    path = logs.write_log(tmp_path / "a.lcmlog", _state_events(1))
    path.write_bytes(path.read_bytes()[:20])
    log = logs.read_log(path)
    assert log.truncated and log.n_events == 0 and log.channels == []
