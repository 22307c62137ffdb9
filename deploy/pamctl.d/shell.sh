# pamctl's shell helpers that start no process: sourced first by deploy/pamctl, and by the integration
# tests' library (tests/integration/lib.sh); not run on its own.
# The supervisors, their watches and `pamctl run`'s loop start no process to look at a file, a pid or
# the clock, nor to sleep: each `cat`, `sed`, `stat`, `date` or `sleep` is a fork and an exec (about 4 ms
# of CPU here), and they added up to 68 ms of CPU a second for the watches of one idle run and about
# 2 s of CPU for a short `pamctl run`, on the machine that runs the rig's loop (2026-12-24).

# The first line of FILE into the variable named VAR (empty when FILE is missing or empty).
read_first() {
  local -n _rf_out=$1
  _rf_out=""
  IFS= read -r _rf_out 2> /dev/null < "$2" || true
}
# Sleeps SECONDS (fractions too): read's timeout on a pipe that nobody writes (opened once per shell,
# inherited by its subshells).
nap() {
  [ -n "${PAMCTL_NAP_FD:-}" ] || exec {PAMCTL_NAP_FD}<> <(:)
  read -r -t "$1" -u "$PAMCTL_NAP_FD" _ || true
}
# The fields of /proc/PID/stat after the process's name into the array named VAR: [0] its state (Z: a
# zombie), [19] its start time. False once it is gone (even between a test and the read).
proc_fields() {
  local -n _pf_out=$1
  _pf_out=()
  local line
  IFS= read -r line 2> /dev/null < "/proc/$2/stat" || return 1
  line=${line##*) }  # (the name in parentheses may hold spaces; the fields after it do not)
  read -r -a _pf_out <<< "$line"
}
# A process's start time (clock ticks since boot, /proc/PID/stat field 22) into the variable named
# VAR: with its pid, it names one process for good, where a pid alone may be reused after a reboot or
# a long time. Empty once it is gone.
start_time_of() {
  local -n _st_out=$1
  _st_out=""
  local -a f
  proc_fields f "$2" && _st_out=${f[19]:-}
  return 0
}
# The next whole line from descriptor FD (a file opened once and read on as it grows) into the variable
# named VAR; false at the end of what is written so far, a line still being written kept in the variable
# named PART (a line, or an element such as 'parts[monitor]') until its end comes.
next_line() {
  local -n _nl_out=$2 _nl_part=$3
  local _nl_line
  if IFS= read -r -u "$1" _nl_line; then
    _nl_out=$_nl_part$_nl_line
    _nl_part=""
    return 0
  fi
  _nl_part+=$_nl_line
  return 1
}
