"""Golden-log regression of gnc and cas, and tools/sil.sh replay-into (docs/replay.md).

test/golden/smoke_flat_30s.lcmlog is 30 s of config/scenarios/smoke_flat.yaml (FLS_IMAGE
stripped). Replaying gnc and cas from it (``tools/sil.sh replay-into gnc,cas``: the two
nodes driven in lockstep by the log's STATE_TRUTH and SONAR_RANGES) must reproduce their
STATE_EST, ACTUATOR_CMD, GUIDANCE, AUTOPILOT_REF and CAS_STATUS byte for byte.

When gnc's or cas's behaviour (code or config/gnc, config/cas, the scenario) changes on
purpose, the golden log is out of date: regenerate it, check the new behaviour in its
plots or metrics, and commit test/golden/ with the change:

    tools/bootstrap.sh && .venv/bin/python -m auvsil.replay make-golden

(It runs the scenario with build/release/bin, or $AUVSIL_BUILD_DIR/bin, strips FLS_IMAGE,
writes test/golden/smoke_flat_30s.lcmlog and golden.json, and checks that gnc,cas replay
from the new log identically.)
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest
from conftest import BIN, BUILD, REPO

SIL = REPO / "tools" / "sil.sh"
PY = REPO / ".venv" / "bin" / "python"
GOLDEN = REPO / "test" / "golden"
META = json.loads((GOLDEN / "golden.json").read_text())
GOLDEN_LOG = GOLDEN / META["log"]
SCENARIO = REPO / META["scenario"]
ENV = {**os.environ, "AUVSIL_NO_BOOTSTRAP": "1", "AUVSIL_BUILD_DIR": str(BUILD)}
UPDATE = (f"If this change of gnc/cas behaviour is intended, regenerate the golden log with "
          f"`{META['regenerate']}` and commit test/golden/ (see docs/replay.md).")


def sil(*args, timeout=180):
    return subprocess.run([str(SIL), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=ENV)


def tool(*args, timeout=120):
    return subprocess.run([str(PY), "-m", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=ENV, cwd=REPO)


def test_golden_log_is_small_and_described():
    assert GOLDEN_LOG.stat().st_size < 3_000_000
    assert META["nodes"] == "gnc,cas"
    assert set(META["channels"]) == {"STATE_EST", "ACTUATOR_CMD", "GUIDANCE", "AUTOPILOT_REF",
                                     "CAS_STATUS"}
    assert "FLS_IMAGE" not in META["counts"]


def test_gnc_and_cas_reproduce_the_golden_log(tmp_path):
    out = tmp_path / "replay"
    res = sil("replay-into", META["nodes"], GOLDEN_LOG, "--scenario", SCENARIO, "--out", out)
    assert res.returncode == 0, (
        f"gnc,cas no longer reproduce {GOLDEN_LOG}:\n{res.stdout}\n"
        f"{res.stderr[-2000:]}\n{UPDATE}")
    assert "result: identical" in res.stdout
    # The replay ran to the golden log's last tick, and every compared channel is complete.
    clock = json.loads((out / "clock.json").read_text())
    assert clock["status"] == "ended" and clock["sim_time_s"] == pytest.approx(
        META["max_time_s"])
    cmp = tool("auvsil.replay", "compare", out / "run.lcmlog", GOLDEN_LOG, "--channels",
               ",".join(META["channels"]), "--json")
    assert cmp.returncode == 0, cmp.stdout + cmp.stderr
    for c in json.loads(cmp.stdout)["channels"]:
        assert c["recorded"] == c["reference"] == c["identical"] == META["counts"][c["channel"]]


def test_mutated_sonar_changes_cas_status(tmp_path):
    # The FLS sees the bottom 25 m nearer than it is: cas must react differently.
    mutated = tmp_path / "fls_near.lcmlog"
    res = tool("auvsil.faults", "mutate", GOLDEN_LOG, "-o", mutated, "--bias",
               "SONAR_RANGES.fls_m:-25")
    assert res.returncode == 0, res.stderr
    out = tmp_path / "replay"
    res = sil("replay-into", "cas", mutated, "--scenario", SCENARIO, "--out", out)
    assert res.returncode == 1, res.stdout + res.stderr
    assert "different on" in res.stdout and "CAS_STATUS" in res.stdout
    cmp = tool("auvsil.replay", "compare", out / "run.lcmlog", mutated, "--channels",
               "CAS_STATUS,AUTOPILOT_REF", "--json")
    assert cmp.returncode == 1
    status = {c["channel"]: c for c in json.loads(cmp.stdout)["channels"]}["CAS_STATUS"]
    assert status["recorded"] == status["reference"] == META["counts"]["CAS_STATUS"]
    assert status["identical"] < status["reference"]
    first = status["first_difference"]
    assert first["utime"] > 0 and first["field"]
    assert first["recorded"] != first["reference"]
    # The text report names the same stamp and field.
    line = next(x for x in res.stdout.splitlines() if x.strip().startswith("CAS_STATUS"))
    assert f"utime {first['utime']}" in line and first["field"] in line


def test_dropped_messages_do_not_stall_the_replay(tmp_path):
    # Stamps the log lacks are announced as null messages: the nodes go on without them.
    mutated = tmp_path / "dropped.lcmlog"
    res = tool("auvsil.faults", "mutate", GOLDEN_LOG, "-o", mutated, "--drop",
               "SONAR_RANGES:0.3", "--drop", "STATE_TRUTH:0.1")
    assert res.returncode == 0, res.stderr
    out = tmp_path / "replay"
    res = sil("replay-into", "gnc,cas", mutated, "--scenario", SCENARIO, "--out", out,
              timeout=120)
    assert res.returncode == 1, res.stdout + res.stderr  # ran to the end, outputs differ
    clock = json.loads((out / "clock.json").read_text())
    assert clock["status"] == "ended" and clock["reason"] == "max_time_s reached"
    replay_log = (out / "logs" / "replay.log").read_text()
    assert "SONAR_RANGES:" in replay_log and "null messages" in replay_log


def test_replay_into_gnc_on_aided_inertial_navigation(tmp_path):
    """A 40 s lawnmower_ains run (the filter on IMU, DVL, depth and attitude messages):
    gnc and the CAS driven from its log reproduce every output byte for byte, the filter's
    NAV_STATUS included (gnc's interface is read in the scenario's navigation mode)."""
    import yaml

    src = REPO / "config" / "scenarios" / "lawnmower_ains.yaml"
    doc = yaml.safe_load(src.read_text())
    doc["terrain"]["bottom"] = str(src.parent / doc["terrain"]["bottom"])
    doc["max_time_s"] = 40
    scen = tmp_path / "lawnmower_ains.yaml"
    scen.write_text(yaml.safe_dump(doc))
    run = tmp_path / "run"
    res = sil("run", scen, "--no-plots", "--out", run)
    assert res.returncode == 0, res.stdout + res.stderr
    out = tmp_path / "replay"
    res = sil("replay-into", "gnc,cas", run / "run.lcmlog", "--scenario", scen, "--out", out)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "result: identical (6 channels)" in res.stdout
    for ch in ("STATE_EST", "NAV_STATUS", "ACTUATOR_CMD", "CAS_STATUS"):
        assert f"  {ch} " in res.stdout, res.stdout


def test_scenario_comes_from_the_run_folder(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(GOLDEN_LOG, run / "run.lcmlog")
    res = tool("auvsil.replay", "plan", run / "run.lcmlog", "--nodes", "gnc,cas", "--bin", BIN)
    assert res.returncode == 2 and "give --scenario" in res.stderr
    (run / "metrics.json").write_text(json.dumps({"scenario": "smoke_flat"}))
    res = tool("auvsil.replay", "plan", run / "run.lcmlog", "--nodes", "cas,gnc", "--bin", BIN)
    assert res.returncode == 0, res.stderr
    plan = dict(x.split("=", 1) for x in res.stdout.splitlines() if not x.startswith("note="))
    assert plan["scenario"] == str(SCENARIO)
    assert plan["nodes"] == "gnc,cas"
    assert float(plan["max_time_s"]) == META["max_time_s"]
    assert set(plan["compare_channels"].split(",")) == set(META["channels"])
    assert set(plan["skip_channels"].split(",")) == set(META["channels"])
    assert {p.split(":")[0] for p in plan["periodic"].split(",")} == {"STATE_TRUTH",
                                                                      "SONAR_RANGES"}


def _no_sonar_log(tmp_path):
    path = tmp_path / "no_sonar.lcmlog"
    res = tool("auvsil.replay", "strip", GOLDEN_LOG, "-o", path, "--drop-channels",
               "SONAR_RANGES")
    assert res.returncode == 0, res.stderr
    return path


def _junk_log(tmp_path):
    path = tmp_path / "junk.lcmlog"
    path.write_bytes(b"this is not an lcm log\n" * 10)
    return path


@pytest.mark.parametrize("make_args,needle", [
    (lambda t: ["replay-into"], "give the nodes and a log"),
    (lambda t: ["replay-into", "gnc,cas", t / "missing.lcmlog"], "no log file"),
    (lambda t: ["replay-into", "gnc,nav", GOLDEN_LOG, "--scenario", SCENARIO],
     "unknown node 'nav'"),
    (lambda t: ["replay-into", "gnc,cas", _no_sonar_log(t), "--scenario", SCENARIO],
     "no message on SONAR_RANGES"),
    (lambda t: ["replay-into", "gnc,cas", _junk_log(t), "--scenario", SCENARIO],
     "not an LCM log"),
    (lambda t: ["replay-into", "gnc", GOLDEN_LOG, "--scenario", t / "none.yaml"],
     "no scenario file"),
    (lambda t: ["replay-into", "gnc", GOLDEN_LOG, "--host"], "not supported"),
], ids=["no-args", "missing-log", "unknown-node", "no-sonar", "junk-log", "no-scenario",
        "host"])
def test_bad_input_is_refused(tmp_path, make_args, needle):
    res = sil(*make_args(tmp_path), timeout=60)
    assert res.returncode == 2, res.stdout + res.stderr
    assert needle in res.stderr, res.stderr


def test_replay_never_overwrites_its_log(tmp_path):
    shutil.copy(GOLDEN_LOG, tmp_path / "run.lcmlog")
    res = sil("replay-into", "gnc", tmp_path / "run.lcmlog", "--scenario", SCENARIO, "--out",
              tmp_path, timeout=60)
    assert res.returncode == 2 and "would overwrite" in res.stderr, res.stderr
    assert (tmp_path / "run.lcmlog").read_bytes() == GOLDEN_LOG.read_bytes()


# ---------------------------------------------------------------------------
# compare and strip on small crafted logs


def _crafted(path, ranges):
    from auvsil import cas_status_t, vehicle_state_t
    from auvsil.logs import write_log

    events = []
    for i, r in enumerate(ranges):
        s = cas_status_t()
        s.utime = i * 100000
        s.mode_name, s.reason, s.input_faults, s.reaction = "transit", "start", "", ""
        s.closest_range_m = r
        events.append(("CAS_STATUS", s, i))
        v = vehicle_state_t()
        v.utime = i * 100000
        events.append(("STATE_EST", v, i))
    return write_log(path, events)


def test_compare_reports_counts_and_the_first_difference(tmp_path):
    a = _crafted(tmp_path / "a.lcmlog", [10.0, 11.0, 12.0, 13.0])
    b = _crafted(tmp_path / "b.lcmlog", [10.0, 11.0, 12.5, 13.5, 14.0])
    res = tool("auvsil.replay", "compare", a, a, "--channels", "CAS_STATUS,STATE_EST")
    assert res.returncode == 0 and "result: identical (2 channels)" in res.stdout
    res = tool("auvsil.replay", "compare", a, b, "--channels", "CAS_STATUS,STATE_EST", "--json")
    assert res.returncode == 1
    chans = {c["channel"]: c for c in json.loads(res.stdout)["channels"]}
    cas = chans["CAS_STATUS"]
    assert (cas["recorded"], cas["reference"], cas["identical"]) == (4, 5, 2)
    assert cas["first_difference"] == {"utime": 200000, "t_s": 0.2, "field": "closest_range_m",
                                       "recorded": "12.0", "reference": "12.5"}
    st = chans["STATE_EST"]
    assert (st["recorded"], st["reference"], st["identical"]) == (4, 5, 4)
    assert st["first_difference"]["field"] == "(message)"
    assert st["first_difference"]["recorded"] == "absent"


@pytest.mark.parametrize("args,needle", [
    (["MISSING", "B", "--channels", "CAS_STATUS"], "no such log file"),
    (["A", "B", "--channels", "NO_SUCH_CHANNEL"], "no message on NO_SUCH_CHANNEL"),
    (["A", "B", "--channels", ","], "no channel to compare"),
    (["A", "B"], "required"),
])
def test_compare_refuses_bad_input(tmp_path, args, needle):
    a = _crafted(tmp_path / "A", [1.0])
    _crafted(tmp_path / "B", [1.0])
    args = [str(tmp_path / x) if x in ("A", "B", "MISSING") else x for x in args]
    res = tool("auvsil.replay", "compare", *args)
    assert res.returncode == 2, res.stdout + res.stderr
    assert needle in res.stderr
    assert a.exists()


def test_strip_drops_channels_and_copies_the_rest(tmp_path):
    import lcm

    out = tmp_path / "s.lcmlog"
    res = tool("auvsil.replay", "strip", GOLDEN_LOG, "-o", out, "--drop-channels",
               "SONAR_TRUTH,CLEARANCE_TRUTH")
    assert res.returncode == 0, res.stderr
    src = [(e.channel, e.data, e.timestamp) for e in lcm.EventLog(str(GOLDEN_LOG), "r")]
    got = [(e.channel, e.data, e.timestamp) for e in lcm.EventLog(str(out), "r")]
    assert got == [e for e in src if e[0] not in ("SONAR_TRUTH", "CLEARANCE_TRUTH")]
    # --sim-timestamps: receive times are the messages' stamps (the golden log is made so)
    res = tool("auvsil.replay", "strip", GOLDEN_LOG, "-o", out, "--drop-channels", "SIM_CLOCK",
               "--sim-timestamps")
    assert res.returncode == 0, res.stderr
    for e in lcm.EventLog(str(out), "r"):
        assert e.timestamp == int.from_bytes(e.data[8:16], "big", signed=True)
    res = tool("auvsil.replay", "strip", tmp_path / "none", "-o", out, "--drop-channels", "X")
    assert res.returncode == 2 and "no such log file" in res.stderr


def test_replayer_binary_answers_help_and_interface():
    for flag in ("--help", "--interface"):
        res = subprocess.run([str(BIN / "auvsil_replay"), flag], capture_output=True, text=True,
                             timeout=30)
        assert res.returncode == 0, res.stderr
    assert "publishes" in res.stdout and "FAULTS" in res.stdout and "[us]" in res.stdout
    res = subprocess.run([str(BIN / "auvsil_replay"), "--url", "memq://"], capture_output=True,
                         text=True, timeout=30)
    assert res.returncode == 2 and "--log FILE is required" in res.stderr


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-v"]))
