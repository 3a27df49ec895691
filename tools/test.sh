#!/usr/bin/env bash
# Runs every test of auvsil: sets up what is missing (tools/bootstrap.sh), then
# the GoogleTest suites (ctest) and the Python suites (pytest, including the
# closed-loop scenario tests and the style checks). Exits non-zero on any failure.
# With --preset asan (AddressSanitizer and UndefinedBehaviorSanitizer, any report fatal):
# every ctest suite, and the pytest files that run the processes (ASAN_PYTEST below).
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
    -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "test.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

tools/bootstrap.sh --preset "$PRESET" || { echo "test.sh: bootstrap failed" >&2; exit 1; }
export PATH="$ROOT/.venv/bin:$PATH"
export AUVSIL_BUILD_DIR="$ROOT/build/$PRESET"
PYTEST_FILES=(test/python)
if [[ $PRESET == asan ]]; then
  # Every sanitizer report ends the process with an error (all UBSan checks, vptr included).
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
  # The processes on a bus and in the host, on good and bad input, a few closed-loop scenarios
  # and the short soak; the rest of pytest is Python tooling on logs (no sanitized code) or
  # closed-loop acceptance the release run already covers (docs/fuzzing.md "CI").
  PYTEST_FILES=(test/python/test_binaries.py test/python/test_sil.py
    test/python/test_bad_inputs.py test/python/test_foreign_messages.py
    test/python/test_flight_code_inputs.py test/python/test_soak.py
    "test/python/test_scenarios.py::test_rugged_terrain_reflexive_avoidance"
    "test/python/test_scenarios.py::test_level_ice_edge_follows_with_the_ice_depth_within_5_cm_with_an_ideal_sonar")
fi

status=0
echo "== ctest ($PRESET) =="
ctest --preset "$PRESET" -j2 --timeout 300 2>&1 | tee "build/$PRESET/ctest.log" | grep -vE '^ +Start ' 
[[ ${PIPESTATUS[0]} -eq 0 ]] || status=1

echo "== pytest =="
.venv/bin/python -m pytest "${PYTEST_FILES[@]}" -q -p no:cacheprovider --timeout 600 "${PYTEST_ARGS[@]}"
rc=$?
# exit 5 = no tests collected: an error for this suite.
[[ $rc -eq 0 ]] || status=1

echo "== summary =="
grep -E 'tests passed|tests failed' "build/$PRESET/ctest.log" || true
[[ $status -eq 0 ]] && echo "all tests passed" || echo "SOME TESTS FAILED"
exit $status
