"""Shared fixtures of the pytest suites: the repo, the build and a fresh bus."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from auvsil import bus

REPO = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("AUVSIL_BUILD_DIR", REPO / "build" / "release"))
BIN = BUILD / "bin"


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture
def bin_dir() -> Path:
    return BIN


@pytest.fixture
def bus_url() -> str:
    """A fresh isolated LCM URL (even port: port + 1 is the control bus)."""
    return bus.fresh_url()
