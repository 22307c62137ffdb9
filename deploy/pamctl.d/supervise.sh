# pamctl's supervisor: run folders, pid files, the heartbeat watch and the restart loop
# Sourced by deploy/pamctl, which defines what it uses (ROOT, BIN, binary, die, usage_of, SERVICES,
# RUNS, the options it parsed, shell.sh's helpers); not run on its own.

current_dir() {
  if [ -n "$run_dir" ]; then
    [ -d "$run_dir" ] || die "no run folder $run_dir"
    readlink -f "$run_dir"
    return
  fi
  [ -e "$RUNS/current" ] || die "no run folder: nothing was started (pamctl up)"
  [ -d "$RUNS/current" ] || die "$RUNS/current points at $(readlink "$RUNS/current"), which is gone"
  readlink -f "$RUNS/current"
}


# The services of a run folder: the emulator too if that run started one.
services_of() {
  local list=("${SERVICES[@]}")
  [ -f "$1/pamctl.services" ] && read -r -a list < "$1/pamctl.services"
  if [ -f "$1/emulator.super" ]; then echo emulator "${list[@]}"; else echo "${list[@]}"; fi
}

# Alive: there and not a zombie. A supervisor outlives the `pamctl up` that started it, so its parent
# is then PID 1, which may reap late: a supervisor that had exited stayed a zombie for 1-2 s in a
# Firecracker VM (its PID 1 a process API, not an init), and `kill -0` alone made every `pamctl down`
# wait those seconds out (2.4 s instead of 0.6). (No process started per check: shell.sh.)
alive() {
  [ -n "${1:-}" ] && kill -0 "$1" 2>/dev/null || return 1
  local -a f
  proc_fields f "$1" && [ "${f[0]}" != Z ]
}
# Writes PID to FILE, and its start time to FILE.start.
record_pid() { local t; echo "$2" > "$1"; start_time_of t "$2"; echo "$t" > "$1.start" 2> /dev/null || true; }
# The process FILE names is alive and is the one pamctl started (not another that got its pid
# since: a stale pid file after a reboot must not make `pamctl down` signal a stranger).
ours() {
  local pid want
  local -a f
  read_first pid "$1"
  # alive, and its start time, from one read of /proc/PID/stat
  [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null && proc_fields f "$pid" && [ "${f[0]}" != Z ] || return 1
  [ -f "$1.start" ] || return 0  # a run folder of an earlier release: the pid alone
  read_first want "$1.start"
  [ "${f[19]:-}" = "$want" ]
}

# What a hung service's threads are doing, for its log before it is killed: per thread its name,
# state, scheduling (policy and real-time priority), last CPU, CPU used over one second, and where
# it sleeps (wchan) or the system call it is in; as root, each running thread's kernel stack; and
# with PAMCTL_HANG_GDB=1 and gdb installed, a backtrace of all threads (20 s at most: off by
# default, so that the restart is not held up). Written to NAME.hang (the last hang) and summed up
# in the log: a spinning thread shows about 100 % (95 % at most under SCHED_FIFO's throttling).
hang_report() {
  local pid=$1 out=$2 t
  declare -A before=()
  for t in /proc/"$pid"/task/*; do
    before[${t##*/}]=$(sed 's/.*) //' "$t/stat" 2> /dev/null | awk '{ print $12 + $13 }')
  done
  sleep 1
  local hz; hz=$(getconf CLK_TCK 2> /dev/null || echo 100)
  {
    echo "pid $pid at $(date '+%F %T'): thread, name, state, policy/priority, CPU, CPU % over 1 s, wchan"
    for t in /proc/"$pid"/task/*; do
      local tid=${t##*/} st
      st=$(sed 's/.*) //' "$t/stat" 2> /dev/null) || continue
      read -r state ticks cpu prio policy <<< "$(awk '{ print $1, $12 + $13, $37, $38, $39 }' <<< "$st")"
      local pct=$(( (ticks - ${before[$tid]:-$ticks}) * 100 / hz ))
      local pol=other; [ "$policy" = 1 ] && pol=FIFO; [ "$policy" = 2 ] && pol=RR
      echo "  $tid $(cat "$t/comm" 2> /dev/null) $state $pol/$prio cpu$cpu ${pct}% wchan $(cat "$t/wchan" 2> /dev/null) syscall $(cut -d' ' -f1 "$t/syscall" 2> /dev/null)"
      if [ "$state" = R ] && [ -r "$t/stack" ]; then sed 's/^/      /' "$t/stack" 2> /dev/null; fi
    done
    if [ "${PAMCTL_HANG_GDB:-0}" = 1 ] && command -v gdb > /dev/null; then
      echo "gdb backtrace:"
      timeout 20 gdb -p "$pid" -batch -ex 'thread apply all bt' 2>&1 | grep -E '^(Thread|#)' | head -400
    fi
  } > "$out" 2>&1
}

# Kills a service whose main loop stopped beating: its heartbeat file NAME.alive (touched every
# second by the loop, services/common/liveness.hpp) older than LIVENESS seconds. Before the first
# beat (start-up) nothing is checked. Ends with the service.
# (The heartbeat's age without `stat`: each second the watch writes its mark, .NAME.alive-seen, and a
# heartbeat newer than the mark of the second before is a beat seen now; the age counts from the last
# beat seen, at most a second later than the file's mtime.)
watch_liveness() {
  local name=$1 dir=$2 child=$3 f="$2/$1.alive" mark="$2/.$1.alive-seen" now seen=-1
  while kill -0 "$child" 2>/dev/null; do
    nap 1
    [ -e "$dir/.stopping" ] && return 0
    [ -f "$f" ] || continue
    printf -v now '%(%s)T' -1
    if [ "$seen" -lt 0 ] || [ "$f" -nt "$mark" ]; then seen=$now; fi
    echo > "$mark"
    local age=$((now - seen))
    if [ "$age" -ge "$LIVENESS" ]; then
      echo "pamctl: $name made no progress for $age s (its heartbeat $name.alive); killing it to restart it" >> "$dir/$name.log"
      hang_report "$child" "$dir/$name.hang"
      echo "pamctl: what $name's threads were doing ($name.hang):" >> "$dir/$name.log"
      sed -n '1,/^gdb backtrace:/p' "$dir/$name.hang" | grep -v '^gdb backtrace:' | grep -v '^      ' >> "$dir/$name.log"
      kill -KILL "$child" 2>/dev/null
      return 0
    fi
  done
}

# Runs one service, restarting it after a crash or a hang (watch_liveness). Files: NAME.log,
# NAME.pid (the service), NAME.restarts, NAME.exit (its last exit code, once it is over for good),
# NAME.alive (its heartbeat).
supervise() {
  local name=$1 dir=$2; shift 2
  local restarts=0 in_a_row=0 delay=0.5 child="" watcher=""
  trap '[ -n "$child" ] && kill -TERM "$child" 2>/dev/null; [ -n "$watcher" ] && kill "$watcher" 2>/dev/null; wait "$child" 2>/dev/null; rm -f "$dir/.$name.alive-seen"; exit 0' TERM INT
  echo 0 > "$dir/$name.restarts"
  while true; do
    [ -e "$dir/$name.alive" ] || [ -e "$dir/.$name.alive-seen" ] && rm -f "$dir/$name.alive" "$dir/.$name.alive-seen"
    if [ -n "${PAMCTL_NAP_FD:-}" ]; then  # (nap's pipe is pamctl's, not the service's)
      "$@" {PAMCTL_NAP_FD}>&- >> "$dir/$name.log" 2>&1 &
    else
      "$@" >> "$dir/$name.log" 2>&1 &
    fi
    child=$!
    record_pid "$dir/$name.pid" "$child"
    watch_liveness "$name" "$dir" "$child" &
    watcher=$!
    local started=$SECONDS
    { wait "$child"; } 2> /dev/null  # (no "Killed" line from bash when the liveness watch killed it)
    local rc=$?
    kill "$watcher" 2>/dev/null
    wait "$watcher" 2>/dev/null
    [ -e "$dir/.$name.alive-seen" ] && rm -f "$dir/.$name.alive-seen"
    [ -e "$dir/.stopping" ] && exit 0
    if [ $rc -eq 0 ] || [ $rc -eq 2 ] || [ $rc -eq 3 ] || [ $rc -eq 4 ]; then
      echo "$rc" > "$dir/$name.exit"
      echo "pamctl: $name exited with $rc (not restarted)" >> "$dir/$name.log"
      exit 0
    fi
    restarts=$((restarts + 1))
    echo "$restarts" > "$dir/$name.restarts"  # all of them, for status and the tests
    # A service that ran for a minute before it failed was healthy: the back-off and the count
    # towards giving up start afresh (a rig that runs for days is not given up after 20 crashes
    # spread over them, nor made to wait 8 s after each).
    if [ $((SECONDS - started)) -ge 60 ]; then delay=0.5; in_a_row=0; fi
    in_a_row=$((in_a_row + 1))
    if [ $in_a_row -gt "$MAX_RESTARTS" ]; then
      echo "$rc" > "$dir/$name.exit"
      echo "pamctl: $name exited with $rc; gave up after $MAX_RESTARTS restarts in a row (each less than 60 s after the last)" >> "$dir/$name.log"
      exit 0
    fi
    echo "pamctl: $name exited with $rc; restart $restarts in $delay s" >> "$dir/$name.log"
    sleep "$delay"
    delay=$(awk -v d="$delay" -v m="$MAX_BACKOFF" 'BEGIN { d *= 2; if (d > m) d = m; print d }')
  done
}
