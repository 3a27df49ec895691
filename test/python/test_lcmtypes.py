"""The generated LCM bindings: Python classes round-trip, and the Java jar that lcm-spy
needs to decode every auvsil type holds a class for each .lcm file."""

from __future__ import annotations

import zipfile

import pytest
from conftest import BUILD, REPO

TYPES = sorted(p.stem for p in (REPO / "lcmtypes").glob("*.lcm"))


def test_every_type_has_a_python_class_that_round_trips():
    import importlib

    for name in TYPES:
        cls = getattr(importlib.import_module(f"auvsil.{name}"), name)
        msg = cls()
        msg.utime = 123456789
        back = cls.decode(msg.encode())
        assert back.utime == 123456789, name


def test_python_and_cpp_agree_on_fingerprints():
    # Both bindings start from the same base hash of the .lcm definition (C++ -> Python
    # decoding on the bus is exercised by test_faults and the scenario tests).
    import re

    for name in TYPES:
        py = (REPO / "build" / "python" / "auvsil" / f"{name}.py").read_text()
        cpp = (BUILD / "lcmtypes" / "cpp" / "auvsil" / f"{name}.hpp").read_text()
        py_hash = re.search(r"tmphash = \((0x[0-9a-f]+)", py).group(1)
        cpp_hash = re.search(r"uint64_t hash = (0x[0-9a-f]+)LL", cpp).group(1)
        assert int(py_hash, 16) == int(cpp_hash, 16), name


def test_java_jar_for_lcm_spy_holds_every_type():
    jar = BUILD / "lcmtypes" / "auvsil_lcmtypes.jar"
    if not jar.exists():
        pytest.fail(f"{jar} missing: javac not installed? run tools/bootstrap.sh")
    names = set(zipfile.ZipFile(jar).namelist())
    for name in TYPES:
        assert f"auvsil/{name}.class" in names
