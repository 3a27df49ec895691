"""The layers of docs/design.md ("Layers"), held by the build itself.

Low to high: lcmtypes/ (the message types), common/ (depends on nothing of ours but the
message types), vehicle/ (the vehicle
description shared by the components), the components plant/, sensors/, gnc/ and cas/ (each
depends on the layers below and on no other component), apps/ (programs that assemble
components). A lower layer that links or includes a higher one, or a component that reaches
into another, fails here.

The link graph is CMake's own (its file API, codemodel v2, read from the test build); the
include graph is read from the sources.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
COMPONENTS = ("plant", "sensors", "gnc", "cas")
# Header folder (auvsil/<name>/...) -> the source folder that owns it.
HEADER_OWNER = {
    "config": "common", "math": "common", "faults": "common", "runtime": "common",
    "world": "common", "vehicle": "vehicle", "plant": "plant", "sensors": "sensors",
    "gnc": "gnc", "cas": "cas",
}


def layer_of(part: str) -> int:
    if part == "lcmtypes":
        return 0
    if part == "common":
        return 1
    if part == "vehicle":
        return 2
    if part in COMPONENTS:
        return 3
    if part == "apps":
        return 4
    raise AssertionError(f"{part}: not in the layer table of docs/design.md")


def may_use(user: str, used: str) -> bool:
    """Whether code in folder `user` may link or include code of folder `used`."""
    if user == used:
        return True
    if user in COMPONENTS and used in COMPONENTS:
        return False  # components are peers: they meet on the bus, not in the linker
    return layer_of(used) < layer_of(user)


def part_of(source: Path) -> str | None:
    rel = source.resolve().relative_to(REPO)
    top = rel.parts[0]
    if top == "build":
        return "lcmtypes"  # generated lcm types
    if top in ("test", "tools"):
        return None
    return top


def test_the_layer_rule_refuses_what_it_should():
    assert may_use("gnc", "vehicle") and may_use("plant", "common") and may_use("apps", "cas")
    assert not may_use("gnc", "plant") and not may_use("cas", "gnc")
    assert not may_use("common", "vehicle") and not may_use("vehicle", "plant")
    assert not may_use("sensors", "apps") and not may_use("lcmtypes", "common")
    assert may_use("common", "lcmtypes")


def _codemodel(build: Path) -> list[dict]:
    query = build / ".cmake" / "api" / "v1" / "query" / "codemodel-v2"
    reply = build / ".cmake" / "api" / "v1" / "reply"
    if not query.exists() or not reply.exists():
        query.parent.mkdir(parents=True, exist_ok=True)
        query.touch()
        subprocess.run(["cmake", str(build)], check=True, capture_output=True, timeout=300)
    index = max(reply.glob("index-*.json"))
    model = json.loads((reply / json.loads(index.read_text())["reply"]["codemodel-v2"][
        "jsonFile"]).read_text())
    targets = []
    for t in model["configurations"][0]["targets"]:
        targets.append(json.loads((reply / t["jsonFile"]).read_text()))
    return targets


@pytest.fixture(scope="module")
def targets():
    build = Path(os.environ.get("AUVSIL_BUILD_DIR", REPO / "build" / "release"))
    if not (build / "CMakeCache.txt").exists():
        pytest.skip(f"no configured build in {build}")
    return _codemodel(build)


def test_no_target_links_a_higher_layer_or_a_peer_component(targets):
    by_id = {t["id"]: t for t in targets}

    def part(t):
        src = t.get("paths", {}).get("source", ".")
        top = Path(src).parts[0] if src != "." else "."
        return None if top in ("test", ".") else top

    bad = []
    checked = 0
    for t in targets:
        user = part(t)
        if user is None:
            continue
        for dep in t.get("dependencies", []):
            used = part(by_id[dep["id"]])
            if used is None:
                continue
            checked += 1
            if not may_use(user, used):
                bad.append(f"{t['name']} ({user}) -> {by_id[dep['id']]['name']} ({used})")
    assert checked > 50, "the link graph looks empty: the file API reply was not read"
    assert not bad, "links against the layers:\n" + "\n".join(sorted(bad))


INCLUDE = re.compile(r'^\s*#\s*include\s+"auvsil/([a-z_]+)/', re.M)


def test_no_source_includes_a_higher_layer_or_a_peer_component():
    bad = []
    seen = 0
    for top in ("common", "vehicle", *COMPONENTS, "apps"):
        for f in sorted((REPO / top).rglob("*")):
            if f.suffix not in (".cpp", ".hpp", ".h"):
                continue
            user = part_of(f)
            for folder in INCLUDE.findall(f.read_text(errors="replace")):
                seen += 1
                used = HEADER_OWNER.get(folder)
                assert used is not None, f"{f}: auvsil/{folder}/ has no owner in this test"
                if not may_use(user, used):
                    bad.append(f"{f.relative_to(REPO)} includes auvsil/{folder}/ ({used})")
    assert seen > 100
    assert not bad, "includes against the layers:\n" + "\n".join(bad)


# The pure algorithm libraries (docs/design.md: "pure algorithm libraries, thin LCM nodes"):
# no message type in their link graph or in anything their sources include. The wire lives
# in the nodes (e.g. sensors/src/sonar_wire.cpp, library auvsil_sonar_wire).
PURE_LIBRARIES = ("auvsil_sonar_lib", "auvsil_navsensors_lib", "auvsil_plant_lib",
                  "auvsil_gnc_lib", "auvsil_cas_lib")
QUOTED_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
WIRE_TYPE = re.compile(r"^auvsil/[a-z0-9_]+_t\.hpp$")


def _repo_headers() -> dict[str, Path]:
    """'auvsil/<folder>/<name>.hpp' -> the header in the repository."""
    out = {}
    for top in ("common", "vehicle", *COMPONENTS):
        for h in (REPO / top).rglob("include/auvsil/**/*.hpp"):
            rel = h.relative_to(next(p for p in h.parents if p.name == "include"))
            out[rel.as_posix()] = h
    return out


def _wire_includes(sources: list[Path], headers: dict[str, Path]) -> list[str]:
    """The message-type headers the sources include, directly or through repo headers."""
    bad, seen, todo = [], set(), list(sources)
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        for inc in QUOTED_INCLUDE.findall(f.read_text(errors="replace")):
            if WIRE_TYPE.match(inc):
                bad.append(f"{f.relative_to(REPO)} includes {inc}")
            elif inc in headers:
                todo.append(headers[inc])
            elif (f.parent / inc).exists():
                todo.append((f.parent / inc).resolve())
    return bad


def test_pure_libraries_know_no_message_types(targets):
    by_id = {t["id"]: t for t in targets}
    by_name = {t["name"]: t for t in targets}
    headers = _repo_headers()
    assert "auvsil/sensors/sonar.hpp" in headers
    bad = []
    for name in PURE_LIBRARIES:
        assert name in by_name, f"{name}: no such target (renamed? update PURE_LIBRARIES)"
        t = by_name[name]
        # auvsil_lcmtypes is an INTERFACE library: the codemodel shows it as the dependency
        # on its generator and as the generated headers' folder on the include path.
        deps = {by_id[d["id"]]["name"] for d in t.get("dependencies", [])}
        includes = {i["path"] for g in t.get("compileGroups", []) for i in g.get("includes", [])}
        if deps & {"auvsil_lcmtypes", "auvsil_lcmtypes_gen"} or any(
                Path(i).parts[-2:] == ("lcmtypes", "cpp") for i in includes):
            bad.append(f"{name} links auvsil_lcmtypes")
        sources = [REPO / s["path"] for s in t.get("sources", [])
                   if not s.get("isGenerated") and (REPO / s["path"]).is_file()]
        assert sources, f"{name}: no sources in the codemodel"
        bad += [f"{name}: {b}" for b in _wire_includes(sources, headers)]
    assert not bad, "message types in the pure libraries:\n" + "\n".join(sorted(bad))


FILE_ACCESS = re.compile(r"\b(load_file|LoadFile|[io]?fstream|fopen|std::filesystem)\b")


def test_the_plant_library_opens_no_files(targets):
    """Files are the program's (auvsil_plant_files, the node): the plant library parses."""
    t = next(t for t in targets if t["name"] == "auvsil_plant_lib")
    bad = []
    for s in t.get("sources", []):
        f = REPO / s["path"]
        if f.suffix == ".cpp" and FILE_ACCESS.search(f.read_text(errors="replace")):
            bad.append(s["path"])
    assert not bad, "the plant library opens files: " + ", ".join(bad)


def test_component_headers_know_no_message_types():
    # The components' public headers are the libraries' interface: plain structs only. The
    # conversions to and from messages live beside the nodes (cas/src/node/lcm_convert.hpp)
    # or in the sonar's own wire library (sensors/.../sonar_wire.hpp, auvsil_sonar_wire).
    wire = re.compile(r'#include\s+"auvsil/[a-z0-9_]+_t\.hpp"')
    allowed = {Path("sensors/include/auvsil/sensors/sonar_wire.hpp")}
    found = [str(h.relative_to(REPO)) for comp in ("cas", "gnc", "plant", "sensors", "vehicle")
             for h in sorted((REPO / comp / "include").rglob("*.hpp"))
             if h.relative_to(REPO) not in allowed and wire.search(h.read_text())]
    assert found == [], f"public component headers that include message types: {found}"
