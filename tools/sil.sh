#!/usr/bin/env bash
# tools/sil.sh: start, log, stop and score auvsil runs.
#
#   tools/sil.sh run SCENARIO [--no-cas] [--speed S] [--realtime] [--faults LOG]
#                             [--out DIR] [--host] [--max-time-s S] [--no-plots] [--lcm-logger]
#                             [--no-images]
#       Starts the logger and every process (clock master, plant, sonar, gnc, cas, and
#       navsensors when the scenario's navigation is ains: docs/navigation.md) on a fresh
#       bus (udpm://239.255.76.N:PORT?ttl=0), waits for the end of the mission (or max_time_s), stops everything, and writes DIR/run.lcmlog,
#       DIR/metrics.json, DIR/report.html and plots, DIR/logs/<process>.log.
#       The logger is auvsil_logger (lcm-logger's format, as a lockstep participant, so
#       nothing is dropped); --lcm-logger uses the stock lcm-logger instead.
#       --host runs every node in one process on memq:// (auvsil_host) instead.
#       --no-images: the sonar renders and publishes no FLS_IMAGE (as the scenario's
#       sonar: {image: {enabled: false}}); ranges, and so the CAS's results, are the same.
#       Exit 0 when the run finished (whatever it scored), non-zero when it could not run.
#   tools/sil.sh demo
#       Runs the default scenario (config/scenarios/rugged_terrain.yaml) and says where
#       the plots are.
#   tools/sil.sh replay LOG [--speed S] [--no-live]
#       Replays a log with lcm-logplayer on a fresh bus and plots it live (auvsil.live).
#   tools/sil.sh spy [--url URL | RUN_DIR]
#       Opens lcm-spy on a bus (a running run's folder holds its bus.url), decoding the
#       auvsil types.
#   tools/sil.sh replay-into NODES LOG [--out DIR] [--scenario FILE]
#       Runs NODES (comma-separated: plant, sonar, gnc, cas) in lockstep with auvsil_replay,
#       which publishes LOG's messages on every channel those nodes do not publish, at
#       their recorded stamps, up to LOG's last tick; records DIR/run.lcmlog and compares
#       the nodes' outputs with LOG's (python -m auvsil.replay compare; docs/replay.md).
#       The scenario: --scenario, else the run folder's scenario.yaml or metrics.json.
#       Exit 0 identical, 1 different, 2 bad input, 3 the replay run failed.
#   tools/sil.sh bench [--json] [--quick] [--record] [--out DIR]
#       Measures the parts (ray casting, sonar update, FLS image, plant, lockstep) and whole
#       rugged-terrain missions (processes with and without images, one process), the log's
#       size, and how the cost grows (python -m auvsil.bench; docs/performance.md).
set -uo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
PRESET=${AUVSIL_PRESET:-release}
# The binaries: $AUVSIL_BUILD_DIR/bin when set (tools/test.sh sets it), else the preset's.
BIN="${AUVSIL_BUILD_DIR:-$ROOT/build/$PRESET}/bin"
PY="$ROOT/.venv/bin/python"
# The lcm wheel's real executables (the .venv/bin entries are Python wrappers that
# do not pass signals on, so a logger behind one would never flush and exit).
lcm_bin() {
  local dir
  dir=$("$PY" -c "import lcm, os; print(os.path.realpath(os.path.join(os.path.dirname(lcm.__file__), '..', 'bin')))") || return 1
  echo "$dir/$1"
}

usage() {
  echo "usage: tools/sil.sh run|demo|replay|spy|replay-into|bench ..."
  awk 'NR >= 3 && !/^#/ { exit } NR >= 3' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
}
die() {
  echo "sil.sh: $*" >&2
  exit 2
}

ensure_built() {
  if [[ ${AUVSIL_NO_BOOTSTRAP:-0} != 1 ]]; then
    "$ROOT/tools/bootstrap.sh" --preset "$PRESET" >&2 || {
      echo "sil.sh: bootstrap/build failed" >&2
      exit 1
    }
  fi
  for b in auvsil_clock auvsil_logger auvsil_plant auvsil_sonar auvsil_navsensors auvsil_gnc auvsil_cas; do
    [[ -x $BIN/$b ]] || { echo "sil.sh: $BIN/$b is missing (build failed?)" >&2; exit 1; }
  done
}

new_url() {
  # even port: port + 1 carries the lockstep control channels (SIM_JOIN, SIM_ACK); both
  # below the ephemeral range, where no process's LCM sender can hold them (auvsil.bus)
  "$PY" -m auvsil.bus fresh
}

# Reads name, max_time_s, cas.enabled or geographic (lat/lon positions) from a scenario
# file (validated fully by the nodes).
scenario_field() {
  "$PY" - "$1" "$2" "${AUVSIL_CONFIG_DIR:-$ROOT/config}/gnc/gnc.yaml" <<'EOF'
import sys, yaml
try:
    doc = yaml.safe_load(open(sys.argv[1]))
except Exception as e:  # noqa: BLE001
    sys.exit(f"{sys.argv[1]}: not a readable YAML file: {e}")
if not isinstance(doc, dict):
    sys.exit(f"{sys.argv[1]}: a scenario must be a YAML map")
key = sys.argv[2]
if key == "name":
    print(doc.get("name") or sys.argv[1].rsplit("/", 1)[-1].rsplit(".", 1)[0])
elif key == "max_time_s":
    print(doc.get("max_time_s", 600))
elif key == "cas_enabled":
    print("false" if (doc.get("cas") or {}).get("enabled", True) is False else "true")
elif key == "navigation":
    from auvsil.scenario import navigation_mode  # as gnc decides (navigation_mode_for)
    print(navigation_mode(doc, sys.argv[3]))
elif key == "geographic":
    items = [doc.get("start")] + list(doc.get("waypoints") or [])
    print("true" if any(isinstance(i, dict) and ("lat_deg" in i or "lon_deg" in i)
                        for i in items) else "false")
EOF
}

# ---------------------------------------------------------------------------
PIDS=()
NAMES=()
CLOCK_PID=""
LOGGER_PID=""
INTERRUPTED=0

stop_all() {
  # The clock master publishes the STOP on SIGTERM; nodes exit on it.
  [[ -n $CLOCK_PID ]] && kill -TERM "$CLOCK_PID" 2>/dev/null
  local deadline=$((SECONDS + 5))
  for pid in "${PIDS[@]}"; do
    while kill -0 "$pid" 2>/dev/null && ((SECONDS < deadline)); do sleep 0.05; done
    kill -TERM "$pid" 2>/dev/null
  done
  sleep 0.2
  for pid in "${PIDS[@]}" $CLOCK_PID; do kill -KILL "$pid" 2>/dev/null; done
  wait "${PIDS[@]}" $CLOCK_PID 2>/dev/null
  if [[ -n $LOGGER_PID ]]; then
    # auvsil_logger exits by itself on the STOP tick; lcm-logger needs SIGINT.
    local deadline=$((SECONDS + 3))
    while kill -0 "$LOGGER_PID" 2>/dev/null && ((SECONDS < deadline)); do sleep 0.05; done
    kill -INT "$LOGGER_PID" 2>/dev/null
    # Never hang on it: a logger that does not close its log in 5 s is killed, and said so.
    deadline=$((SECONDS + 5))
    while kill -0 "$LOGGER_PID" 2>/dev/null && ((SECONDS < deadline)); do sleep 0.05; done
    if kill -0 "$LOGGER_PID" 2>/dev/null; then
      echo "sil.sh: the logger did not stop; killed (the log may lack its last events)" >&2
      kill -KILL "$LOGGER_PID" 2>/dev/null
    fi
    wait "$LOGGER_PID" 2>/dev/null
    LOGGER_PID=""
  fi
}

on_signal() {
  INTERRUPTED=1
  echo "sil.sh: interrupted, stopping the run" >&2
  stop_all
  exit 130
}

# Waits for the clock master (CLOCK_PID) while watching the nodes (PIDS, NAMES): a node that
# exits early ends the run at once, naming it in DEAD. Returns the clock master's exit code.
DEAD=""
watch_run() {
  local out=$1 i rc
  DEAD=""
  while kill -0 "$CLOCK_PID" 2>/dev/null; do
    for i in "${!PIDS[@]}"; do
      if ! kill -0 "${PIDS[$i]}" 2>/dev/null; then
        wait "${PIDS[$i]}"
        rc=$?
        # 0 = stopped by the clock's STOP; anything else is a failure of that node.
        if [[ $rc -ne 0 ]] && kill -0 "$CLOCK_PID" 2>/dev/null; then
          DEAD="${NAMES[$i]} exited with code $rc"
          echo "sil.sh: $DEAD; see $out/logs/${NAMES[$i]}.log" >&2
          tail -n 5 "$out/logs/${NAMES[$i]}.log" >&2
          kill -TERM "$CLOCK_PID" 2>/dev/null
        fi
        break 2
      fi
    done
    sleep 0.1
  done
  wait "$CLOCK_PID"
  rc=$?
  CLOCK_PID=""
  return $rc
}

cmd_run() {
  local scenario="" out="" speed="0" realtime=0 no_cas=0 faults="" host=0 max_time="" plots=1
  local stock_logger=0 no_images=0
  while [[ $# -gt 0 ]]; do
    case "$1" in
      --no-cas) no_cas=1; shift ;;
      --speed) speed=${2:-}; [[ $speed =~ ^[0-9]+([.][0-9]+)?$ ]] || die "--speed needs a number >= 0"; shift 2 ;;
      --realtime) realtime=1; shift ;;
      --faults) faults=${2:-}; [[ -f $faults ]] || die "--faults: no log file '$faults'"; shift 2 ;;
      --out) out=${2:-}; [[ -n $out ]] || die "--out needs a folder"; shift 2 ;;
      --host) host=1; shift ;;
      --max-time-s) max_time=${2:-}; [[ $max_time =~ ^[0-9]+([.][0-9]+)?$ ]] || die "--max-time-s needs a number"; shift 2 ;;
      --no-plots) plots=0; shift ;;
      --lcm-logger) stock_logger=1; shift ;;
      --no-images) no_images=1; shift ;;
      -h|--help) usage; exit 0 ;;
      -*) usage >&2; die "run: unknown option '$1'" ;;
      *) [[ -z $scenario ]] || die "run: one scenario only ('$1')"; scenario=$1; shift ;;
    esac
  done
  [[ -n $scenario ]] || { usage >&2; die "run: give a scenario file"; }
  [[ -f $scenario ]] || die "run: no scenario file '$scenario'"
  [[ $realtime -eq 1 && $host -eq 1 ]] && die "run: --realtime and --host do not go together"
  scenario=$(cd "$(dirname "$scenario")" && pwd)/$(basename "$scenario")
  ensure_built
  if [[ -n $faults ]]; then
    # Every fault is checked before anything starts: a bad one is a clear error, not a run.
    local fault_check
    fault_check=$("$BIN/auvsil_faults" --log "$faults" --check 2>&1) || die "run: --faults: $fault_check"
  fi
  local name cas_enabled
  name=$(scenario_field "$scenario" name) || die "run: bad scenario"
  [[ -n $max_time ]] || max_time=$(scenario_field "$scenario" max_time_s)
  cas_enabled=$(scenario_field "$scenario" cas_enabled)
  [[ $cas_enabled == false ]] && no_cas=1
  local navigation
  navigation=$(scenario_field "$scenario" navigation)
  [[ -n $out ]] || out="$ROOT/runs/$name-$(date +%Y%m%d-%H%M%S)"
  mkdir -p "$out/logs" || die "run: cannot create $out"
  out=$(cd "$out" && pwd)
  rm -f "$out/run.lcmlog" "$out/metrics.json" "$out/clock.json"
  # A scenario with lat_deg/lon_deg positions: the nodes read its metric copy in the run
  # folder (python -m auvsil.scenario resolve, the local frame of docs/charts.md).
  if [[ $(scenario_field "$scenario" geographic) == true ]]; then
    local resolved
    resolved=$("$PY" -m auvsil.scenario resolve "$scenario" --out "$out/scenario.yaml" 2>&1) ||
      die "run: ${resolved#error: }"
    scenario="$out/scenario.yaml"
  fi

  trap on_signal INT TERM
  local wall_start
  wall_start=$(date +%s.%N)
  local status_json clock_rc participants
  if [[ $host -eq 1 ]]; then
    participants="plant,sonar,gnc"
    [[ $navigation == ains ]] && participants+=",navsensors"
    [[ $no_cas -eq 1 ]] || participants+=",cas"
    [[ -n $faults ]] && participants+=",faults"
    local host_args=(--scenario "$scenario" --log "$out/run.lcmlog" --max-time-s "$max_time" --summary "$out/clock.json")
    [[ $no_cas -eq 1 ]] && host_args+=(--no-cas)
    [[ $no_images -eq 1 ]] && host_args+=(--no-image)
    [[ -n $faults ]] && host_args+=(--faults "$faults")
    "$BIN/auvsil_host" "${host_args[@]}" >"$out/logs/host.log" 2>&1 &
    CLOCK_PID=$!
    wait "$CLOCK_PID"
    clock_rc=$?
    CLOCK_PID=""
    if [[ $clock_rc -ne 0 && $clock_rc -ne 1 ]]; then
      # 2: refused its arguments or configuration; anything else: it died
      echo "sil.sh: auvsil_host exited with code $clock_rc; see $out/logs/host.log" >&2
      tail -n 5 "$out/logs/host.log" >&2
    fi
  else
    local url
    url=$(new_url)
    echo "$url" >"$out/bus.url"
    local nodes=(plant sonar gnc)
    [[ $navigation == ains ]] && nodes+=(navsensors)
    [[ $no_cas -eq 0 ]] && nodes+=(cas)
    participants=$(IFS=,; echo "${nodes[*]}")
    if [[ $stock_logger -eq 1 ]]; then
      # Stock lcm-logger: not a lockstep participant, and liblcm drops its messages
      # once it falls 30 behind (likely at full speed on a busy machine).
      "$(lcm_bin lcm-logger)" --lcm-url="$url&recv_buf_size=4194304" -f -q "$out/run.lcmlog" \
        >"$out/logs/lcm-logger.log" 2>&1 &
    else
      # auvsil_logger writes the same format as a lockstep participant: complete logs.
      "$BIN/auvsil_logger" --url "$url" --log "$out/run.lcmlog" >"$out/logs/logger.log" 2>&1 &
      participants+=",logger"
    fi
    LOGGER_PID=$!
    sleep 0.2
    kill -0 "$LOGGER_PID" 2>/dev/null || { cat "$out"/logs/*logger.log >&2; die "the logger did not start"; }
    for n in "${nodes[@]}"; do
      local args=(--url "$url" --scenario "$scenario")
      [[ $n == gnc && $no_cas -eq 1 ]] && args+=(--no-cas)
      [[ $n == sonar && $no_images -eq 1 ]] && args+=(--no-image)
      "$BIN/auvsil_$n" "${args[@]}" >"$out/logs/$n.log" 2>&1 &
      PIDS+=($!)
      NAMES+=("$n")
    done
    if [[ -n $faults ]]; then
      "$BIN/auvsil_faults" --url "$url" --log "$faults" >"$out/logs/faults.log" 2>&1 &
      PIDS+=($!)
      NAMES+=(faults)
      participants+=",faults"
    fi
    local clock_args=(--url "$url" --participants "$participants" --max-time-s "$max_time" --summary "$out/clock.json")
    if [[ $realtime -eq 1 ]]; then clock_args+=(--realtime); else clock_args+=(--speed "$speed"); fi
    "$BIN/auvsil_clock" "${clock_args[@]}" >"$out/logs/clock.log" 2>&1 &
    CLOCK_PID=$!
    # Watch the processes: a node that exits early ends the run at once, naming it.
    local dead=""
    watch_run "$out"
    clock_rc=$?
    dead=$DEAD
    stop_all
    if [[ -n $dead ]]; then
      local ticks  # how far the clock master got
      ticks=$("$PY" -c "import json, sys; print(int(json.load(open(sys.argv[1]))['ticks']))" \
        "$out/clock.json" 2>/dev/null) || ticks=0
      echo "{\"status\": \"failed\", \"reason\": \"$dead\", \"ticks\": $ticks}" >"$out/clock.json"
      clock_rc=1
    fi
  fi
  trap - INT TERM
  if [[ ! -s $out/clock.json && -f $out/logs/clock.log ]]; then
    # the clock master writes a summary even for a failed start: none means it died
    echo "sil.sh: the clock master left no summary; the end of $out/logs/clock.log:" >&2
    tail -n 5 "$out/logs/clock.log" >&2
  fi
  status_json=$(cat "$out/clock.json" 2>/dev/null || echo '{"status": "failed", "reason": "no summary"}')
  # Wall time of the run itself (tick 0 to the stop) from the clock master's summary;
  # the launcher's own span (with start-up) if there is none.
  local wall_s
  wall_s=$("$PY" -c "import json, sys
try:
    print(float(json.loads(sys.argv[1])['wall_time_s']))
except (ValueError, KeyError):
    print(round(float(sys.argv[3]) - float(sys.argv[2]), 3))" "$status_json" "$wall_start" "$(date +%s.%N)")

  # A run that never published tick 0 is not scored: no metrics.json.
  if ! "$PY" -c "import json, sys; sys.exit(int(json.loads(sys.argv[1])['ticks']) <= 0)" \
      "$status_json" 2>/dev/null; then
    echo "sil.sh: the run never started ($status_json); nothing scored" >&2
    return 1
  fi
  if [[ ! -s $out/run.lcmlog ]]; then
    echo "sil.sh: the run wrote no log ($status_json)" >&2
    return 1
  fi
  if ! "$PY" -m auvsil.report "$out/run.lcmlog" --scenario "$scenario" --wall-time-s "$wall_s" \
      --participants "$participants" >"$out/metrics.json" 2>"$out/logs/report.log"; then
    echo "sil.sh: scoring failed: $(tail -n 3 "$out/logs/report.log")" >&2
    return 1
  fi
  if [[ $plots -eq 1 ]]; then
    "$PY" -m auvsil.plot "$out/run.lcmlog" --scenario "$scenario" --out "$out" \
      --metrics "$out/metrics.json" >"$out/logs/plot.log" 2>&1 ||
      echo "sil.sh: plotting failed (see $out/logs/plot.log)" >&2
  fi
  "$PY" - "$out/metrics.json" "$status_json" "$out" <<'EOF'
import json, sys
m = json.load(open(sys.argv[1]))
s = json.loads(sys.argv[2])
def num(key, default=float("nan")):  # a metric may be null (e.g. a run that barely ran)
    v = m.get(key)
    return default if v is None else float(v)
print(f"{m.get('scenario')}: {s.get('status')} ({s.get('reason')}); completed={m.get('completed')} "
      f"collided={m.get('collided')} min_clearance={num('min_clearance_m'):.1f} m "
      f"critical_violation={num('critical_violation_s', 0):.1f} s; "
      f"sim {num('sim_time_s', 0):.0f} s in {num('wall_time_s', 0):.1f} s "
      f"({num('rt_factor', 0):.1f}x); {sys.argv[3]}")
if m.get("foreign_messages"):
    kinds = "; ".join(f"{r}: " + ", ".join(f"{c} {n}" for c, n in sorted(per.items()))
                      for r, per in sorted(m["foreign_message_kinds"].items()))
    print(f"sil.sh: warning: {m['foreign_messages']} messages on the run's channels that no "
          f"participant published ({kinds}): another process on the bus?", file=sys.stderr)
EOF
  [[ $clock_rc -eq 0 ]] || { echo "sil.sh: the run did not finish normally: $status_json" >&2; return 1; }
  return 0
}

cmd_demo() {
  [[ $# -eq 0 ]] || die "demo takes no arguments"
  local out="$ROOT/runs/demo"
  cmd_run "$ROOT/config/scenarios/rugged_terrain.yaml" --out "$out" &&
    echo "plots and report: $out/report.html"
}

cmd_replay() {
  local log="" speed=1 live=1
  while [[ $# -gt 0 ]]; do
    case "$1" in
      --speed) speed=${2:-}; [[ $speed =~ ^[0-9]+([.][0-9]+)?$ ]] || die "--speed needs a number"; shift 2 ;;
      --no-live) live=0; shift ;;
      -*) die "replay: unknown option '$1'" ;;
      *) log=$1; shift ;;
    esac
  done
  [[ -f $log ]] || die "replay: no log file '$log'"
  local url
  url=$(new_url)
  echo "replaying $log on $url at speed $speed"
  local live_pid=""
  if [[ $live -eq 1 ]]; then
    "$PY" -m auvsil.live --url "$url" &
    live_pid=$!
    sleep 1
  fi
  "$(lcm_bin lcm-logplayer)" --lcm-url="$url" --speed="$speed" "$log"
  [[ -n $live_pid ]] && { sleep 1; kill -INT "$live_pid" 2>/dev/null; wait "$live_pid" 2>/dev/null; }
  return 0
}

cmd_spy() {
  local url=""
  case "${1:-}" in
    --url) url=${2:-}; "$PY" -m auvsil.bus check "$url" || exit 2 ;;
    "") url=$(new_url); echo "no bus given; opening an empty one: $url" ;;
    *) [[ -f $1/bus.url ]] || die "spy: $1 has no bus.url (not a run folder)"; url=$(cat "$1/bus.url") ;;
  esac
  local jar="$ROOT/build/$PRESET/lcmtypes/auvsil_lcmtypes.jar"
  [[ -f $jar ]] || die "spy: $jar missing; run tools/bootstrap.sh"
  CLASSPATH="$jar${CLASSPATH:+:$CLASSPATH}" exec "$(lcm_bin lcm-spy)" --lcm-url="$url"
}

# Drives chosen nodes from a run log (auvsil_replay) and compares their outputs with it.
cmd_replay_into() {
  local nodes="" log="" out="" scenario=""
  while [[ $# -gt 0 ]]; do
    case "$1" in
      --out) out=${2:-}; [[ -n $out ]] || die "--out needs a folder"; shift 2 ;;
      --scenario) scenario=${2:-}; [[ -f $scenario ]] || die "replay-into: no scenario file '$scenario'"; shift 2 ;;
      --host) die "replay-into: --host is not supported (the nodes run as processes on udpm)" ;;
      -h|--help) usage; exit 0 ;;
      -*) usage >&2; die "replay-into: unknown option '$1'" ;;
      *)
        if [[ -z $nodes ]]; then nodes=$1
        elif [[ -z $log ]]; then log=$1
        else die "replay-into: one node list and one log ('$1')"; fi
        shift ;;
    esac
  done
  [[ -n $nodes && -n $log ]] || { usage >&2; die "replay-into: give the nodes and a log (replay-into gnc,cas runs/X/run.lcmlog)"; }
  [[ -f $log ]] || die "replay-into: no log file '$log'"
  log=$(cd "$(dirname "$log")" && pwd)/$(basename "$log")
  # The test suite's build (tools/test.sh exports AUVSIL_BUILD_DIR), else the preset's.
  local bin=$BIN
  if [[ -n ${AUVSIL_BUILD_DIR:-} ]]; then bin=$AUVSIL_BUILD_DIR/bin; else ensure_built; fi
  for b in auvsil_clock auvsil_logger auvsil_replay; do
    [[ -x $bin/$b ]] || { echo "sil.sh: $bin/$b is missing (build failed?)" >&2; exit 1; }
  done
  local plan
  plan=$("$PY" -m auvsil.replay plan "$log" --nodes "$nodes" --bin "$bin" ${scenario:+--scenario "$scenario"} 2>&1) ||
    die "replay-into: ${plan#error: }"
  local key value max_time="" skip_channels="" skip_nodes="" periodic="" compare="" gnc_no_cas=0
  while IFS='=' read -r key value; do
    case "$key" in
      nodes) nodes=$value ;;
      scenario) scenario=$value ;;
      max_time_s) max_time=$value ;;
      skip_channels) skip_channels=$value ;;
      skip_nodes) skip_nodes=$value ;;
      periodic) periodic=$value ;;
      compare_channels) compare=$value ;;
      gnc_no_cas) gnc_no_cas=$value ;;
      note) echo "replay-into: $value" >&2 ;;
    esac
  done <<<"$plan"
  [[ -n $out ]] || out="$ROOT/runs/replay-${nodes//,/+}-$(date +%Y%m%d-%H%M%S)"
  mkdir -p "$out/logs" || die "replay-into: cannot create $out"
  out=$(cd "$out" && pwd)
  [[ $out/run.lcmlog -ef $log ]] && die "replay-into: --out $out would overwrite the log it replays"
  [[ -e $out/run.lcmlog && ! -e $out/compare.txt ]] &&
    die "replay-into: --out $out holds a run's log (not a replay's): choose another folder"
  rm -f "$out/run.lcmlog" "$out/clock.json" "$out/compare.txt"

  trap on_signal INT TERM
  local url
  url=$(new_url)
  echo "$url" >"$out/bus.url"
  "$bin/auvsil_logger" --url "$url" --log "$out/run.lcmlog" >"$out/logs/logger.log" 2>&1 &
  LOGGER_PID=$!
  sleep 0.2
  kill -0 "$LOGGER_PID" 2>/dev/null || { cat "$out/logs/logger.log" >&2; die "the logger did not start"; }
  local n
  for n in ${nodes//,/ }; do
    # The repo's config also for binaries built outside it ($AUVSIL_BUILD_DIR).
    local args=(--url "$url" --scenario "$scenario" --config-dir "${AUVSIL_CONFIG_DIR:-$ROOT/config}")
    [[ $n == gnc && $gnc_no_cas == 1 ]] && args+=(--no-cas)
    "$bin/auvsil_$n" "${args[@]}" >"$out/logs/$n.log" 2>&1 &
    PIDS+=($!)
    NAMES+=("$n")
  done
  "$bin/auvsil_replay" --url "$url" --log "$log" --skip-channels "$skip_channels" \
    --skip-nodes "$skip_nodes" --periodic "$periodic" >"$out/logs/replay.log" 2>&1 &
  PIDS+=($!)
  NAMES+=(replay)
  "$bin/auvsil_clock" --url "$url" --participants "$nodes,replay,logger" --max-time-s "$max_time" \
    --summary "$out/clock.json" >"$out/logs/clock.log" 2>&1 &
  CLOCK_PID=$!
  local dead clock_rc
  watch_run "$out"
  clock_rc=$?
  dead=$DEAD
  stop_all
  trap - INT TERM
  local status_json
  status_json=$(cat "$out/clock.json" 2>/dev/null || echo '{"status": "failed", "reason": "no summary"}')
  [[ -n $dead ]] && { status_json="{\"status\": \"failed\", \"reason\": \"$dead\"}"; clock_rc=1; }
  echo "replay-into $nodes from $log: $status_json"
  [[ -s $out/run.lcmlog ]] || { echo "sil.sh: the replay wrote no log" >&2; return 3; }
  "$PY" -m auvsil.replay compare "$out/run.lcmlog" "$log" --channels "$compare" | tee "$out/compare.txt"
  local cmp_rc=${PIPESTATUS[0]}
  echo "recorded: $out/run.lcmlog"
  if [[ $clock_rc -ne 0 ]]; then
    echo "sil.sh: the replay run did not finish normally: $status_json (logs: $out/logs)" >&2
    return 3
  fi
  return "$cmp_rc"
}

case "${1:-}" in
  run) shift; cmd_run "$@"; exit $? ;;
  bench) shift; ensure_built; PYTHONPATH="$ROOT/tools${PYTHONPATH:+:$PYTHONPATH}" exec "$PY" -m auvsil.bench --bin "$BIN" "$@" ;;
  demo) shift; cmd_demo "$@" ;;
  replay) shift; cmd_replay "$@" ;;
  spy) shift; cmd_spy "$@" ;;
  replay-into) shift; cmd_replay_into "$@"; exit $? ;;
  -h|--help|help) usage ;;
  "") usage >&2; exit 2 ;;
  *) usage >&2; die "unknown command '$1'" ;;
esac
