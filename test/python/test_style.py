"""The repo's own style rules: C++ formatted with .clang-format, Python clean under ruff,
and nothing reaching outside the repo."""

from __future__ import annotations

import shutil
import subprocess

import pytest
from conftest import REPO


def repo_files(*patterns: str) -> list[str]:
    out = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "--", *patterns],
        cwd=REPO, capture_output=True, text=True, check=True,
    ).stdout.split()
    return [f for f in out if (REPO / f).exists()]


def test_cpp_is_clang_formatted():
    if shutil.which("clang-format") is None:
        pytest.fail("clang-format is missing: run tools/bootstrap.sh")
    files = repo_files("*.cpp", "*.hpp", "*.h")
    assert files, "no C++ files found"
    res = subprocess.run(["clang-format", "--dry-run", "--Werror", *files], cwd=REPO,
                         capture_output=True, text=True)
    bad = sorted({line.split(":")[0] for line in res.stderr.splitlines() if ": error:" in line})
    assert res.returncode == 0, "not clang-formatted (run clang-format -i):\n" + "\n".join(bad)


def test_python_passes_ruff():
    ruff = REPO / ".venv" / "bin" / "ruff"
    res = subprocess.run([str(ruff), "check", "tools", "test/python"], cwd=REPO,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout[-4000:]


def test_nothing_reads_outside_the_repo():
    # The product stands alone: nothing may reach into the steering folder beside the repo.
    outside = "../" + "shared"
    hits = subprocess.run(["git", "grep", "-n", "-e", outside, "--", ":!*.md"], cwd=REPO,
                          capture_output=True, text=True).stdout
    assert hits == "", hits
