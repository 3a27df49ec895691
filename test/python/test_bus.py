"""Run bus URLs: drawn clear of the ephemeral ports, and a bus that cannot be opened is a
clear failed start (the clock master's summary says why), not a run without a summary."""

from __future__ import annotations

import json
import random
import socket
import subprocess

import pytest
from auvsil import bus
from conftest import BIN


def _port(url: str) -> int:
    return int(url.rsplit(":", 1)[1].split("?")[0])


@pytest.mark.parametrize("ephemeral_min", [32768, 49152, 20000])
def test_fresh_urls_stay_below_the_ephemeral_range(ephemeral_min):
    rng = random.Random(3)
    ports = set()
    for _ in range(2000):
        url = bus.fresh_url(rng, ephemeral_min)
        assert bus.check_url(url) == 0
        port = _port(url)
        assert port % 2 == 0
        assert bus.FRESH_PORT_MIN <= port and port + 1 < ephemeral_min
        ports.add(port)
    assert len(ports) > 1000  # spread over the band, not a handful of ports


def test_a_host_with_a_low_ephemeral_range_still_gets_valid_urls():
    url = bus.fresh_url(random.Random(1), 11000)
    assert bus.check_url(url) == 0 and _port(url) % 2 == 0


def test_the_ephemeral_range_is_read_from_the_kernel(tmp_path):
    f = tmp_path / "range"
    f.write_text("40000\t60999\n")
    assert bus.ephemeral_port_min(f) == 40000
    f.write_text("garbage")
    assert bus.ephemeral_port_min(f) == 32768
    assert bus.ephemeral_port_min(tmp_path / "missing") == 32768


def test_the_cli_prints_a_fresh_url(capsys):
    assert bus.main(["fresh"]) == 0
    assert bus.check_url(capsys.readouterr().out.strip()) == 0


def test_a_control_port_held_by_another_socket_is_a_failed_start_with_a_summary(tmp_path):
    # What happened in CI: the port pair inside the ephemeral range, port + 1 taken by some
    # process's autobound LCM sender. The clock cannot bind and must say so in its summary.
    for _ in range(50):  # the control port is odd: autobind until the kernel gives one
        held = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        held.sendto(b"x", ("127.0.0.1", 9))  # an ephemeral port, no SO_REUSEADDR
        control = held.getsockname()[1]
        if control % 2:
            break
        held.close()
    try:
        url = f"udpm://239.255.76.{random.randint(1, 254)}:{control - 1}?ttl=0"
        summary = tmp_path / "clock.json"
        res = subprocess.run([BIN / "auvsil_clock", "--url", url, "--participants", "plant",
                              "--summary", summary], capture_output=True, text=True, timeout=30)
    finally:
        held.close()
    assert res.returncode == 1
    assert "Address already in use" in res.stderr
    doc = json.loads(summary.read_text())
    assert doc["status"] == "failed" and doc["ticks"] == 0
    assert "bind" in doc["reason"] and str(control) in doc["reason"]
