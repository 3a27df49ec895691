"""The short soak (python -m auvsil.soak, docs/soak.md): a few simulated minutes of the
lawn-mower loop in lockstep and half a minute in real time, with the rules of the long one."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from auvsil import soak
from conftest import BIN, BUILD, REPO

PROCESSES = {"plant", "sonar", "gnc", "cas", "clock", "logger"}
SANITIZED = "asan" in BUILD.name or "ASAN_OPTIONS" in os.environ


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    if not (BIN / "auvsil_plant").exists():
        pytest.skip("no build")
    out = tmp_path_factory.mktemp("soak")
    res = subprocess.run([sys.executable, "-m", "auvsil.soak", "--sim-s", "240", "--realtime-s",
                          "30", "--interval-s", "0.1", "--out", str(out)],
                         capture_output=True, text=True, timeout=900, cwd=REPO)
    print(res.stdout, res.stderr)
    return json.loads((out / "soak.json").read_text()), res


def test_both_parts_run_to_their_end_with_every_process_sampled(figures):
    doc, _ = figures
    for part, sim_s in (("lockstep", 240.0), ("realtime", 30.0)):
        r = doc[part]
        assert r["clock"]["status"] == "ended", r["clock"]
        assert r["clock"]["sim_time_s"] == pytest.approx(sim_s, abs=0.05)
        assert set(r["rss"]) == PROCESSES
        assert all(p["samples"] >= 8 for p in r["rss"].values())
        assert all(p["rss_warm_kb"] > 1000 for p in r["rss"].values())


def test_no_message_is_lost_on_any_periodic_channel(figures):
    doc, _ = figures
    for part in ("lockstep", "realtime"):
        chans = doc[part]["channels"]
        # The periodic channels of a lawn-mower run, each at its rate (docs/design.md).
        assert {"STATE_TRUTH", "SONAR_RANGES", "FLS_IMAGE", "SIM_CLOCK"} <= set(chans)
        assert chans["STATE_TRUTH"]["period_us"] == 20000
        assert chans["FLS_IMAGE"]["period_us"] == 200000
        assert doc[part]["lost"] == 0, {n: c for n, c in chans.items() if c["missing"]}
    ticks = doc["lockstep"]["channels"]["SIM_CLOCK"]["messages"]
    assert ticks == 240 * 50 + 2  # ticks 0..12000 and the stop


@pytest.mark.skipif(SANITIZED, reason="a sanitized process's RSS is its allocator's quarantine")
def test_memory_is_flat_after_warm_up(figures):
    doc, _ = figures
    for part in ("lockstep", "realtime"):
        for prog, r in doc[part]["rss"].items():
            assert r["growth"] < soak.RSS_GROWTH_MAX, (part, prog, r)


def test_real_time_tick_jitter(figures):
    doc, _ = figures
    j = doc["realtime"]["jitter"]
    assert j["ticks"] == 30 * 50 + 1
    assert 0.0 <= j["p50_s"] <= j["p99_s"] <= j["max_s"]
    # The ticks are paced by the wall clock (a lockstep run would be far faster than real
    # time). The 2 ms p99 target is a figure of the soak command on a quiet machine
    # (docs/soak.md), not a timed test: here only that pacing works at all (unpaced, every
    # tick would be about 20 ms early).
    assert j["p50_s"] < 0.005


def test_the_figures_come_from_the_log():
    # The lost-message count and jitter on a synthetic channel: one stamp missing, one twice.
    class Ch:
        def __init__(self, utime, recv=None):
            self.columns = {"utime": np.array(utime)}
            self.recv_utime = np.array(recv if recv is not None else utime)
            self.type, self.n_bad = object, 0

        def __len__(self):
            return len(self.recv_utime)

        def __contains__(self, k):
            return k in self.columns

        def __getitem__(self, k):
            return self.columns[k]

    class Log:
        channels = ["A"]

        def __getitem__(self, name):
            stamps = [20000 * k for k in range(20) if k != 7] + [20000 * 12]
            return Ch(stamps)

    got = soak.lost_messages(Log())["A"]
    assert (got["missing"], got["duplicates"], got["period_us"]) == (1, 1, 20000)
    clock = Ch([0, 20000, 40000, 60000], [0, 21000, 40000, 63000])
    clock.columns["command"] = np.zeros(4, dtype=np.int8)

    class ClockLog:
        def __getitem__(self, name):
            return clock

    j = soak.tick_jitter(ClockLog())
    # intervals 21, 19 and 23 ms: off by 1, 1 and 3 ms
    assert (j["p50_s"], j["max_s"], j["ticks"]) == (pytest.approx(0.001), pytest.approx(0.003), 4)
