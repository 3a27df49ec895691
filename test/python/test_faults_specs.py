"""auvsil.faults: fault specs, YAML scripts and the checks that mirror the C++ check()."""

from __future__ import annotations

import math

import lcm
import pytest
from auvsil import fault_t, faults
from auvsil.faults import check_fault, make_fault, write_fault_log

PI = math.pi
OK = None  # expected: accepted

# (spec without t_s unless given, expected: None = accepted, else a word of the message)
CASES = [
    # sonars
    ({"target": "fls", "kind": "dropout"}, OK),
    ({"target": "fls", "kind": "dropout", "beams": "0-44"}, OK),
    ({"target": "fls", "kind": "noise", "value": 0.5, "beams": [3, 7]}, OK),
    ({"target": "fls", "kind": "clear", "beams": 44}, "takes no beams"),
    ({"target": "fls", "kind": "stuck", "value": 0}, OK),
    ({"target": "fls", "kind": "stuck", "value": 1000}, OK),
    ({"target": "fls", "kind": "stuck", "value": -0.1}, "value"),
    ({"target": "fls", "kind": "stuck", "value": 1000.1}, "value"),
    ({"target": "vertical_altimeter", "kind": "bias", "value": -1000}, OK),
    ({"target": "vertical_altimeter", "kind": "bias", "value": 1000.5}, "value"),
    ({"target": "forward_altimeter", "kind": "noise", "value": 100}, OK),
    ({"target": "forward_altimeter", "kind": "noise", "value": -0.01}, "value"),
    ({"target": "sss_port", "kind": "scale", "value": 10}, OK),
    ({"target": "sss_port", "kind": "scale", "value": 10.01}, "value"),
    ({"target": "sss_port", "kind": "scale", "value": -0.01}, "value"),
    ({"target": "sss_starboard", "kind": "spurious", "value": 0.01}, OK),
    ({"target": "sss_starboard", "kind": "spurious", "value": 0.009}, "value"),
    ({"target": "sss_starboard", "kind": "spurious", "value": 1000.01}, "value"),
    ({"target": "forward_altimeter", "kind": "max_range", "value": 1e300}, OK),  # unchecked
    ({"target": "fls", "kind": "rate_limit", "value": 1}, "does not apply"),
    ({"target": "fls", "kind": "drift", "value": 1}, "does not apply"),
    # beams
    ({"target": "fls", "kind": "dropout", "beams": "5-3"}, "beam"),
    ({"target": "fls", "kind": "dropout", "beams": "0-45"}, "beam"),
    ({"target": "fls", "kind": "dropout", "beams": [-1, 5]}, "beam"),
    ({"target": "fls", "kind": "dropout", "beams": "3 to 7"}, "beams"),
    ({"target": "vertical_altimeter", "kind": "dropout", "beams": "3-5"}, "fls only"),
    ({"target": "fin_top", "kind": "dropout", "beams": 0}, "fls only"),
    ({"target": "fin_top", "kind": "dropout", "beams": "all"}, OK),  # = no beams
    # fins
    ({"target": "fin_top", "kind": "stuck", "value": 0.5 * PI}, OK),
    ({"target": "fin_top", "kind": "stuck", "value": -1.58}, "value"),
    ({"target": "fin_bottom", "kind": "bias", "value": -1}, OK),
    ({"target": "fin_bottom", "kind": "bias", "value": 1.01}, "value"),
    ({"target": "fin_port", "kind": "noise", "value": 1}, OK),
    ({"target": "fin_port", "kind": "noise", "value": 1.01}, "value"),
    ({"target": "fin_starboard", "kind": "rate_limit", "value": 1e-4}, OK),
    ({"target": "fin_starboard", "kind": "rate_limit", "value": 0}, "value"),
    ({"target": "fin_starboard", "kind": "rate_limit", "value": 100.01}, "value"),
    ({"target": "fin_top", "kind": "scale", "value": 0}, OK),
    ({"target": "fin_top", "kind": "max_range"}, "does not apply"),
    ({"target": "fin_top", "kind": "spurious", "value": 1}, "does not apply"),
    # propeller
    ({"target": "propeller", "kind": "stuck", "value": -100}, OK),
    ({"target": "propeller", "kind": "stuck", "value": 100.1}, "value"),
    ({"target": "propeller", "kind": "bias", "value": 100}, OK),
    ({"target": "propeller", "kind": "bias", "value": -100.1}, "value"),
    ({"target": "propeller", "kind": "noise", "value": 100}, OK),
    ({"target": "propeller", "kind": "noise", "value": -1}, "value"),
    ({"target": "propeller", "kind": "rate_limit", "value": 1}, "does not apply"),
    # navigation sensors (docs/navigation.md)
    ({"target": "imu_gyro", "kind": "bias", "value": 0.1}, OK),
    ({"target": "imu_gyro", "kind": "bias", "value": 0.11}, "rad/s"),
    ({"target": "imu_accel", "kind": "bias", "value": -10}, OK),
    ({"target": "imu_accel", "kind": "noise", "value": 10.5}, "m/s^2"),
    ({"target": "imu_gyro", "kind": "dropout"}, "does not apply"),
    ({"target": "dvl", "kind": "dropout", "duration_s": 300}, OK),
    ({"target": "dvl", "kind": "bias", "value": 10.1}, "m/s"),
    ({"target": "dvl", "kind": "scale", "value": 1.002}, OK),
    ({"target": "dvl", "kind": "stuck", "value": 1}, "does not apply"),
    ({"target": "depth_sensor", "kind": "stuck", "value": 10000}, OK),
    ({"target": "depth_sensor", "kind": "stuck", "value": -101}, "value"),
    ({"target": "depth_sensor", "kind": "bias", "value": 1000.5}, "value"),
    ({"target": "heading_sensor", "kind": "bias", "value": PI}, OK),
    ({"target": "heading_sensor", "kind": "noise", "value": 1.5}, "rad"),
    ({"target": "heading_sensor", "kind": "scale", "value": 1}, "does not apply"),
    # navigation
    ({"target": "nav", "kind": "freeze", "duration_s": 10}, OK),
    ({"target": "nav", "kind": "clear"}, OK),
    ({"target": "nav", "kind": "bias", "value": 3}, "does not apply"),
    ({"target": "nav_position", "kind": "bias", "value": 1e5, "value2": -1e5}, OK),
    ({"target": "nav_position", "kind": "bias", "value": 1, "value2": 1.5e5}, "value2"),
    ({"target": "nav_depth", "kind": "bias", "value": -1.01e5}, "value"),
    ({"target": "nav_position", "kind": "drift", "value": 0.1, "value2": -100}, OK),
    ({"target": "nav_position", "kind": "drift", "value": 0.1, "value2": 100.5}, "value2"),
    ({"target": "nav_depth", "kind": "drift", "value": 100.5}, "value"),
    ({"target": "nav_heading", "kind": "bias", "value": -PI}, OK),
    ({"target": "nav_heading", "kind": "bias", "value": 3.15}, "value"),
    ({"target": "nav_heading", "kind": "drift", "value": 1, "value2": 1e6}, OK),  # value2 free
    ({"target": "nav_heading", "kind": "drift", "value": -1.01}, "value"),
    ({"target": "nav_position", "kind": "freeze"}, "does not apply"),
    ({"target": "nav_heading", "kind": "noise", "value": 0.1}, "does not apply"),
    # channels and nodes
    ({"target": "channel:STATE_EST", "kind": "drop", "value": 1}, OK),
    ({"target": "channel:STATE_EST", "kind": "drop", "value": 1.01}, "value"),
    ({"target": "channel:SONAR_RANGES", "kind": "corrupt", "value": 0}, OK),
    ({"target": "channel:SONAR_RANGES", "kind": "corrupt", "value": -0.01}, "value"),
    ({"target": "channel:STATE_EST@cas", "kind": "delay", "value": 1000}, OK),
    ({"target": "channel:STATE_EST@cas", "kind": "delay", "value": 1}, OK),
    ({"target": "channel:STATE_EST", "kind": "delay", "value": 0}, "value"),
    ({"target": "channel:STATE_EST", "kind": "delay", "value": 1001}, "value"),
    ({"target": "channel:STATE_EST", "kind": "delay", "value": 2.5}, "whole"),
    ({"target": "channel:a-b_C9", "kind": "freeze"}, OK),
    ({"target": "channel:" + "A" * 64, "kind": "freeze"}, OK),
    ({"target": "channel:" + "A" * 65, "kind": "freeze"}, "unknown"),
    ({"target": "channel:", "kind": "drop"}, "unknown"),
    ({"target": "channel:X@", "kind": "drop"}, "unknown"),
    ({"target": "channel:X.Y", "kind": "drop"}, "unknown"),
    ({"target": "channel:X@a@b", "kind": "drop"}, "unknown"),
    ({"target": "channel:X", "kind": "silent"}, "does not apply"),
    ({"target": "channel:X", "kind": "dropout"}, "does not apply"),
    ({"target": "node:gnc", "kind": "silent", "duration_s": 5}, OK),
    ({"target": "node:gnc", "kind": "clear"}, OK),
    ({"target": "node:", "kind": "silent"}, "unknown"),
    ({"target": "node:gnc", "kind": "drop", "value": 0.5}, "does not apply"),
    ({"target": "radar", "kind": "dropout"}, "unknown"),
    ({"target": "FLS", "kind": "dropout"}, "unknown"),
    # every fault
    ({"t_s": 0, "target": "fls", "kind": "dropout"}, OK),
    ({"t_s": -1, "target": "fls", "kind": "dropout"}, "t_s"),
    ({"t_s": "nan", "target": "fls", "kind": "dropout"}, "t_s"),
    ({"t_s": "inf", "target": "fls", "kind": "dropout"}, "t_s"),
    ({"t_s": "soon", "target": "fls", "kind": "dropout"}, "t_s"),
    ({"target": "fls", "kind": "dropout", "duration_s": 1e7}, OK),
    ({"target": "fls", "kind": "dropout", "duration_s": 1.0001e7}, "duration_s"),
    ({"target": "fls", "kind": "dropout", "duration_s": -1}, "duration_s"),
    ({"target": "fls", "kind": "dropout", "duration_s": "nan"}, "duration_s"),
    ({"target": "fls", "kind": "dropout", "value": "nan"}, "value"),
    ({"target": "fls", "kind": "dropout", "value2": "inf"}, "value2"),
    ({"target": "fls", "kind": "explode"}, "kind"),
    ({"target": "fls", "kind": 3}, "kind"),
    ({"target": "fls", "kind": "bias", "colour": "red"}, "colour"),
    ({"target": "fls"}, "kind"),
    ({"kind": "dropout"}, "target"),
    ({"target": "fls", "kind": "bias", "value": True}, "value"),
    ({"target": "fls", "kind": "noise", "value": 1, "seed": "x"}, "seed"),
    ({"target": "fls", "kind": "noise", "value": 1, "seed": 2**63}, "seed"),
]


def _spec(case: dict) -> dict:
    return {"t_s": 10.0, **case}


@pytest.mark.parametrize(("case", "refused_for"), CASES,
                         ids=[f"{c.get('target')}-{c.get('kind')}-{i}"
                              for i, (c, _) in enumerate(CASES)])
def test_every_rule_accepts_and_refuses(case, refused_for):
    spec = _spec(case)
    if refused_for is None:
        f = make_fault(spec, index=2)
        assert check_fault(f) == ""
        assert f.target == spec["target"] and f.kind == faults.KINDS[spec["kind"]]
        return
    with pytest.raises(ValueError) as e:
        make_fault(spec, index=2)
    msg = str(e.value)
    assert msg.startswith("fault 3"), msg  # the fault's number in the script
    assert refused_for in msg, msg
    if isinstance(spec.get("target"), str):
        assert f"'{spec['target']}'" in msg, msg


def test_the_table_covers_every_kind_and_both_outcomes():
    kinds = {c["kind"] for c, _ in CASES if c.get("kind") in faults.KINDS}
    assert kinds == set(faults.KINDS)
    assert sum(r is None for _, r in CASES) >= 25 and sum(r is not None for _, r in CASES) >= 25


def _raw(**kw) -> object:
    f = fault_t()
    f.target, f.kind, f.beam_first, f.beam_last = "fls", fault_t.KIND_DROPOUT, -1, -1
    for k, v in kw.items():
        setattr(f, k, v)
    return f


RAW_CASES = [
    ({}, True),
    ({"start_utime": -1}, False),
    ({"beam_first": 0, "beam_last": 0}, True),
    ({"beam_first": -1, "beam_last": 5}, False),
    ({"beam_first": 3, "beam_last": -1}, False),
    ({"beam_first": 44, "beam_last": 44}, True),
    ({"target": "fin_top", "beam_first": -1, "beam_last": -1}, True),
    ({"kind": 15}, False),
    ({"kind": -1}, False),
    ({"kind": fault_t.KIND_SILENT}, False),
]


@pytest.mark.parametrize(("fields", "ok"), RAW_CASES)
def test_check_of_raw_messages(fields, ok):
    """check_fault() judges the message as auvsil_faults --check does (no spec parsing)."""
    assert (check_fault(_raw(**fields)) == "") is ok


def test_a_fault_is_stamped_at_its_start_and_written_on_faults(tmp_path):
    path = tmp_path / "f.lcmlog"
    n = write_fault_log(path, [
        {"t_s": 2.5, "target": "fls", "kind": "noise", "value": 0.3, "beams": "4-9",
         "duration_s": 1},
        {"t_s": 0.51, "target": "nav_position", "kind": "bias", "value": 3, "value2": -2},
    ])
    assert n == 2
    events = list(lcm.EventLog(str(path), "r"))
    assert [e.channel for e in events] == ["FAULTS", "FAULTS"]
    got = [fault_t.decode(e.data) for e in events]
    assert [e.timestamp for e in events] == [510000, 2500000]  # in start order
    assert [(f.utime, f.start_utime) for f in got] == [(510000, 510000), (2500000, 2500000)]
    nav, fls = got
    assert (nav.target, nav.kind, nav.value, nav.value2) == ("nav_position", 3, 3.0, -2.0)
    assert (nav.beam_first, nav.beam_last) == (-1, -1)
    assert (fls.kind, fls.beam_first, fls.beam_last, fls.duration_s) == (4, 4, 9, 1.0)
    # seeds: 1 + the index in the script, not in the start order
    assert (fls.seed, nav.seed) == (1, 2)


def test_seed_default_explicit_and_offsets(tmp_path):
    a = make_fault({"t_s": 1, "target": "fls", "kind": "noise", "value": 1})
    b = make_fault({"t_s": 1, "target": "fls", "kind": "noise", "value": 1}, index=1)
    c = make_fault({"t_s": 1, "target": "fls", "kind": "noise", "value": 1, "seed": 42},
                   index=1, seed_offset=100)
    assert (a.seed, b.seed, c.seed) == (1, 2, 142)
    script = tmp_path / "s.yaml"
    script.write_text("seed: 1000\nfaults:\n"
                      "  - {t_s: 5, target: fls, kind: noise, value: 1}\n"
                      "  - {t_s: 1, target: fin_top, kind: noise, value: 0.1, seed: 7}\n")
    got = faults.load_script(script)
    assert [f.seed for f in got] == [1001, 1007]
    assert [f.seed for f in faults.load_script(script, seed=5)] == [1006, 1012]


def test_yaml_script_and_cli_write_one_log(tmp_path, capsys):
    script = tmp_path / "script.yaml"
    script.write_text(
        "description: two sensors fail\n"
        "faults:\n"
        "  - {t_s: 60, target: fls, kind: noise, value: 0.5, duration_s: 20, beams: 10-20}\n"
        "  - {t_s: 90, target: nav_position, kind: drift, value: 0.1, value2: -0.05}\n"
        "  - {t_s: 120, target: 'channel:STATE_EST@cas', kind: delay, value: 5}\n")
    out = tmp_path / "F.lcmlog"
    rc = faults.main(["--spec", str(script), "--out", str(out),
                      "--fault", "t_s=30,target=fin_top,kind=stuck,value=0.1,duration_s=5"])
    assert rc == 0 and "wrote 4 faults" in capsys.readouterr().out
    got = [fault_t.decode(e.data) for e in lcm.EventLog(str(out), "r")]
    assert [f.target for f in got] == ["fin_top", "fls", "nav_position", "channel:STATE_EST@cas"]
    assert [f.seed for f in got] == [4, 1, 2, 3]  # --fault numbered after the script
    assert (got[1].beam_first, got[1].beam_last) == (10, 20)
    assert got[3].kind == fault_t.KIND_DELAY and got[3].value == 5.0


def test_old_cli_form_still_works(tmp_path, capsys):
    out = tmp_path / "F.lcmlog"
    assert faults.main(["--out", str(out), "--fault",
                        "t_s=60,target=fls,kind=dropout,duration_s=20"]) == 0
    (e,) = list(lcm.EventLog(str(out), "r"))
    f = fault_t.decode(e.data)
    assert (e.timestamp, f.target, f.kind, f.duration_s, f.seed) == (60_000_000, "fls", 1, 20, 1)


@pytest.mark.parametrize(("text", "word"), [
    ("faults:\n  - {t_s: 1, target: fls, kind: bias, value: 5000}\n", "fault 1 of s.yaml"),
    ("faults:\n  - {t_s: 1, target: fls, kind: dropout}\n  - {t_s: 1, target: fls}\n",
     "fault 2 of s.yaml"),
    ("faults:\n  - [1, fls, dropout]\n", "mapping"),
    ("fault:\n  - {t_s: 1, target: fls, kind: dropout}\n", "'faults' list"),
    ("faults: []\nsead: 3\n", "sead"),
    ("- {t_s: 1, target: fls, kind: dropout}\n", "'faults' list"),
    ("faults: [\n", "YAML"),
])
def test_bad_scripts_are_refused_and_nothing_is_written(tmp_path, capsys, text, word):
    script = tmp_path / "s.yaml"
    script.write_text(text)
    out = tmp_path / "F.lcmlog"
    out.write_bytes(b"old")
    with pytest.raises(SystemExit) as e:
        faults.main(["--spec", str(script), "--out", str(out)])
    assert e.value.code == 2
    assert word in capsys.readouterr().err
    assert out.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["F.lcmlog", "s.yaml"]


def test_cli_fault_errors_name_the_fault(tmp_path, capsys):
    with pytest.raises(SystemExit):
        faults.main(["--out", str(tmp_path / "F"), "--fault", "t_s=1,target=fls,kind=dropout",
                     "--fault", "t_s=2,target=fin_top,kind=stuck,value=2"])
    err = capsys.readouterr().err
    assert "fault 2 (--fault) on 'fin_top' (stuck): value 2 must be in" in err
    assert not (tmp_path / "F").exists()


def test_list_and_help(capsys):
    assert faults.main(["--list"]) == 0
    table = capsys.readouterr().out
    for word in ("fin_starboard", "nav_heading", "channel:NAME", "node:NAME", "rate_limit",
                 "[0.01, 1000] m", "[1, 1000] ticks"):
        assert word in table
    with pytest.raises(SystemExit) as e:
        faults.main(["--help"])
    assert e.value.code == 0
    helptext = capsys.readouterr().out
    assert "mutate IN.lcmlog" in helptext and "--fault" in helptext


def test_seeded_draws_match_the_cpp_definitions():
    assert faults._splitmix(0) == 0xE220A8397B1DCDAF  # splitmix64's first output from 0
    # FNV-1a 64, as faults.cpp: the published test vectors
    assert faults.hash_string("") == 0xCBF29CE484222325
    assert faults.hash_string("a") == 0xAF63DC4C8601EC8C
    assert faults.hash_string("foobar") == 0x85944171F73967E8
    u = [faults.uniform01(7, 1, b) for b in range(2000)]
    assert all(0.0 <= x < 1.0 for x in u) and abs(sum(u) / len(u) - 0.5) < 0.03
    assert faults.uniform01(7, 1, 5) == faults.uniform01(7, 1, 5) != faults.uniform01(8, 1, 5)


def _unchecked(spec: dict):
    """The fault_t a spec describes, not checked (None when it cannot even be a message)."""
    keys = {"t_s", "target", "kind", "value", "value2", "duration_s", "beams", "seed"}
    if set(spec) - keys or not isinstance(spec.get("target"), str) or \
            spec.get("kind") not in faults.KINDS:
        return None  # a spec-level refusal
    if any(isinstance(v, bool) for v in spec.values()) or not isinstance(spec.get("seed", 1), int) \
            or not -(2**63) <= spec.get("seed", 1) < 2**63:
        return None
    beams = spec.get("beams")
    try:
        if beams is None:
            first, last = -1, -1
        elif isinstance(beams, int):
            first = last = beams
        elif isinstance(beams, str):
            first, last = (int(x) for x in beams.split("-"))
        else:
            first, last = (int(x) for x in beams)
        vals = [float(spec.get(k, 0.0)) for k in ("t_s", "value", "value2", "duration_s")]
    except (TypeError, ValueError):
        return None
    if not all(-(2**15) <= b < 2**15 for b in (first, last)) or not math.isfinite(vals[0]):
        return None
    return _raw(target=spec["target"], kind=faults.KINDS[spec["kind"]],
                start_utime=int(round(vals[0] * 1e6)), value=vals[1], value2=vals[2],
                duration_s=vals[3], beam_first=first, beam_last=last)


def test_python_and_cpp_checkers_agree(tmp_path):
    """Every table case, and every raw message, through the C++ checker (auvsil_faults
    --check): the same faults accepted and refused."""
    import subprocess

    from conftest import BIN

    msgs = [(_unchecked(_spec(c)), r is None) for c, r in CASES]
    msgs += [(_raw(**fields), ok) for fields, ok in RAW_CASES]
    checked = 0
    for i, (msg, ok) in enumerate(msgs):
        if msg is None:
            continue  # refused before it can be a message (unknown kind, bad beams)
        assert (check_fault(msg) == "") is ok, (i, msg.target, msg.kind)
        log = tmp_path / f"f{i}.lcmlog"
        faults.write_faults(log, [msg])
        res = subprocess.run([BIN / "auvsil_faults", "--log", log, "--check"],
                             capture_output=True, text=True, timeout=10)
        assert (res.returncode == 0) is ok, (i, msg.target, msg.kind, res.stderr)
        checked += 1
    assert checked >= 100
