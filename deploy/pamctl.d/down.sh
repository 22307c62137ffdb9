# pamctl's `down` and `status`
# Sourced by deploy/pamctl, which defines what it uses (ROOT, BIN, binary, die, usage_of, SERVICES,
# RUNS, the options it parsed); not run on its own.

# SIGTERM to these services of DIR; each ends by itself (pam-plant after its safe output) within
# STOP_WAIT s, or is killed, and said so.
stop_group() {
  local dir=$1; shift
  local pid
  for s in "$@"; do
    ours "$dir/$s.super" && read_first pid "$dir/$s.super" && kill -TERM "$pid" 2>/dev/null
    ours "$dir/$s.pid" && read_first pid "$dir/$s.pid" && kill -TERM "$pid" 2>/dev/null
  done
  local deadline=$((SECONDS + STOP_WAIT))
  while [ $SECONDS -lt $deadline ]; do
    local left=0
    for s in "$@"; do
      for f in "$dir/$s.super" "$dir/$s.pid"; do [ -f "$f" ] && ours "$f" && left=1; done
    done
    [ $left -eq 0 ] && break
    nap 0.1
  done
  for s in "$@"; do
    for f in "$dir/$s.super" "$dir/$s.pid"; do
      if [ -f "$f" ] && ours "$f"; then
        echo "pamctl: $s did not stop within $STOP_WAIT s of SIGTERM: killed" >&2
        read_first pid "$f"
        kill -KILL "$pid" 2>/dev/null
      fi
    done
  done
}

down() {
  local dir; dir=$(current_dir) || exit 2
  touch "$dir/.stopping"
  local all; read -r -a all <<< "$(services_of "$dir")"
  # The services first, the emulated rig last: pam-plant's last act is the safe output, which needs
  # the (emulated) I/O module still there, as a real one would be.
  local services=() rig=()
  for s in "${all[@]}"; do if [ "$s" = emulator ]; then rig+=("$s"); else services+=("$s"); fi; done
  stop_group "$dir" "${services[@]}"
  [ ${#rig[@]} -gt 0 ] && stop_group "$dir" "${rig[@]}"
  # A rig's plant says it left the valves at the safe output; if it did not, the operator hears it.
  if [[ " ${all[*]} " == *" plant "* ]] && [ -f "$dir/plant.log" ]; then
    local last; last=$(grep -E "safe output written|safe output could not be written" "$dir/plant.log" | tail -n 1)
    case "$last" in
      *"could not be written"*) echo "pamctl: pam-plant could not write the safe output when it stopped: $last" >&2 ;;
    esac
  fi
  # The recorder (pamctl up --record) closes its file by itself once .stopping is there.
  if [ -f "$dir/record.pid" ] && ours "$dir/record.pid"; then
    for _ in $(seq 1 100); do alive "$(cat "$dir/record.pid")" || break; sleep 0.1; done
    alive "$(cat "$dir/record.pid")" && kill -INT "$(cat "$dir/record.pid")" 2> /dev/null
    for _ in $(seq 1 50); do alive "$(cat "$dir/record.pid")" || break; sleep 0.1; done
    alive "$(cat "$dir/record.pid")" && kill -KILL "$(cat "$dir/record.pid")" 2> /dev/null
  fi
  [ -f "$dir/record.pid" ] && { grep "recorded" "$dir/record.log" 2> /dev/null | tail -n 1; rm -f "$dir/record.pid" "$dir/record.pid.start"; }
  echo "pamctl: stopped the services of $dir"
}

status() {
  local dir; dir=$(current_dir) || exit 2
  printf "%-11s %-6s %-8s %-9s %-6s %s\n" service state pid restarts exit "last warning or error"
  local all; read -r -a all <<< "$(services_of "$dir")"
  for s in "${all[@]}"; do
    local pid="" state=stopped
    [ -f "$dir/$s.pid" ] && pid=$(cat "$dir/$s.pid")
    ours "$dir/$s.pid" && state=alive
    local last; last=$(grep -E " (warning|error|critical): |pamctl: " "$dir/$s.log" 2>/dev/null | tail -n 1 | cut -c1-90)
    printf "%-11s %-6s %-8s %-9s %-6s %s\n" "$s" "$state" "${pid:--}" "$(cat "$dir/$s.restarts" 2>/dev/null || echo 0)" \
      "$(cat "$dir/$s.exit" 2>/dev/null || echo -)" "$last"
  done
  local done_rows=0
  [ -f "$dir/controller_summary.csv" ] && done_rows=$(($(wc -l < "$dir/controller_summary.csv") - 1))
  echo "committed iterations: $done_rows (run folder $dir)"
}
