#!/usr/bin/env bash
# Sets up everything auvsil needs on a Debian 12 machine and builds it:
#   1. apt packages (with sudo when not root), only the missing ones;
#   2. the project virtualenv .venv from requirements.txt (lcm 1.5.3 wheel, numpy, ...),
#      redone only when requirements.txt or tools/pyproject.toml change;
#   3. CMake configure (preset, default release) and build.
# Idempotent: a second run with nothing changed takes seconds.
# Usage: tools/bootstrap.sh [--preset release|debug|asan|fuzz] [--no-build]
#   (fuzz: the libFuzzer targets of test/fuzz, with clang-14; docs/fuzzing.md)
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
PRESET=release
BUILD=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --preset) PRESET=${2:?--preset needs a name}; shift 2 ;;
    --no-build) BUILD=0; shift ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bootstrap.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$PRESET" in release|debug|asan|fuzz) ;; *) echo "bootstrap.sh: unknown preset '$PRESET'" >&2; exit 2 ;; esac

say() { printf '[bootstrap] %s\n' "$*"; }

# ---- 1. system packages -------------------------------------------------------
APT_PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libyaml-cpp-dev libgtest-dev libisal-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libglib2.0-0 default-jdk-headless
  python3 python3-venv clang-format
  chromium  # headless, for the test that opens the run report's 3-D viewer
)
# The fuzz preset builds with clang and links libFuzzer (in libclang-rt-14-dev).
[[ $PRESET == fuzz ]] && APT_PACKAGES+=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  say "installing apt packages: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# ---- 2. virtualenv ------------------------------------------------------------
PY=${AUVSIL_PYTHON:-python3}
if [[ ! -x .venv/bin/python ]]; then
  say "creating .venv with $($PY --version 2>&1)"
  "$PY" -m venv .venv
fi
stamp=$(cat requirements.txt tools/pyproject.toml | sha256sum | cut -d' ' -f1)
if [[ ! -f .venv/.auvsil-stamp || $(cat .venv/.auvsil-stamp) != "$stamp" ]]; then
  say "installing Python requirements into .venv"
  .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements.txt
  .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps -e tools
  echo "$stamp" > .venv/.auvsil-stamp
fi

# ---- 3. build -----------------------------------------------------------------
if [[ $BUILD -eq 1 ]]; then
  export PATH="$ROOT/.venv/bin:$PATH"
  # Configure when there is no build yet or the presets changed (their cache variables apply
  # only at configure time; CMake itself re-runs when a CMakeLists.txt changes).
  if [[ ! -f build/$PRESET/build.ninja || CMakePresets.json -nt build/$PRESET/CMakeCache.txt ]]; then
    say "configuring preset $PRESET"
    cmake --preset "$PRESET" >/dev/null
  fi
  say "building preset $PRESET (log: build/$PRESET/build.log)"
  if ! cmake --build --preset "$PRESET" -- -j"${AUVSIL_JOBS:-$(nproc)}" >"build/$PRESET/build.log" 2>&1; then
    grep -E 'error|Error|FAILED' -A5 "build/$PRESET/build.log" | head -n 80 >&2
    echo "bootstrap.sh: build failed; see build/$PRESET/build.log" >&2
    exit 1
  fi
fi
