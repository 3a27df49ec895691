#!/usr/bin/env bash
# Runs every test of auvsil: sets up what is missing (tools/bootstrap.sh), then
# the GoogleTest suites (ctest) and the Python suites (pytest, including the
# closed-loop scenario tests and the style checks). Exits non-zero on any failure.
# Usage: tools/test.sh [--preset release|asan] [-k PYTEST_EXPR]
set -uo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
PRESET=release
PYTEST_ARGS=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --preset) PRESET=${2:?}; shift 2 ;;
    -k) PYTEST_ARGS+=(-k "${2:?}"); shift 2 ;;
    -h|--help) sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "test.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

tools/bootstrap.sh --preset "$PRESET" || { echo "test.sh: bootstrap failed" >&2; exit 1; }
export PATH="$ROOT/.venv/bin:$PATH"
export AUVSIL_BUILD_DIR="$ROOT/build/$PRESET"

status=0
echo "== ctest ($PRESET) =="
ctest --preset "$PRESET" -j2 --timeout 300 2>&1 | tee "build/$PRESET/ctest.log" | grep -vE '^ +Start ' 
[[ ${PIPESTATUS[0]} -eq 0 ]] || status=1

echo "== pytest =="
.venv/bin/python -m pytest test/python -q -p no:cacheprovider --timeout 600 "${PYTEST_ARGS[@]}"
rc=$?
# exit 5 = no tests collected: an error for this suite.
[[ $rc -eq 0 ]] || status=1

echo "== summary =="
grep -E 'tests passed|tests failed' "build/$PRESET/ctest.log" || true
[[ $status -eq 0 ]] && echo "all tests passed" || echo "SOME TESTS FAILED"
exit $status
