# pamctl's `run`: up, follow the experiment, the summary, down
# Sourced by deploy/pamctl, which defines what it uses (ROOT, BIN, binary, die, usage_of, SERVICES,
# RUNS, the options it parsed); not run on its own.

# The lines of FILE into the variable named VAR: its newlines, as wc -l counts them, without starting
# it (0 when FILE is missing).
line_count() {
  local -n _lc_out=$1
  local -a lines=()
  mapfile lines 2> /dev/null < "$2" || true
  _lc_out=${#lines[@]}
  [ "$_lc_out" -gt 0 ] && [[ ${lines[-1]} != *$'\n' ]] && _lc_out=$((_lc_out - 1))
  return 0
}

print_summary() {
  local csv=$1
  awk -F, 'NR == 1 { printf "%5s %10s %6s %7s %10s %10s %10s %9s %9s %8s\n", "iter", "J", "J<b_s", "thm(29)", "max|e1|", "max|e1|t>2", "rms e1", "max|u|", "rms u", "clipped"; next }
           { printf "%5d %10.4g %6s %7s %10.4g %10.4g %10.4g %9.4g %9.4g %8d\n", $1, $2, ($3 ? "yes" : "NO"), ($4 ? "yes" : "NO"), $5, $6, $7, $8, $9, $10 }' "$csv"
}

# The warnings, errors, exits and restarts in the services' logs since the last look, and the live
# page's and Foxglove's addresses once they are there: run's locals dir, watched, look, log_at, log_fd,
# log_part, restarts, shown, page_said and ws_said (bash's dynamic scope); called in run's
# loop and once after it with `all`, so that the last lines (the controller's exit) are shown even when it
# ended between two looks. Each log is read through a descriptor opened on it once (log_fd: no process
# started per look; log_at: the bytes an earlier run left in the folder, skipped at the open), complete
# lines only (a line still being written waits in log_part), at most 64 KiB a look and 5 lines shown per
# service and look. Each look writes a mark file first (.pamctl-look-0 or -1, in turn); a log older than
# the other one, the previous look's, has nothing new, and is not read.
news_re=' (warning|error|critical): |pamctl: .* exited'
page_re='live page on (http://[^ ]*/)'
ws_re='foxglove on (ws://[^ ]*)|no Foxglove server'
show_news() {
  local s since="$dir/.pamctl-look-$((1 - look))"
  for s in "${watched[@]}"; do
    local n; read_first n "$dir/$s.restarts"
    n=${n:-0}
    if [ "$n" != "${restarts[$s]:-0}" ]; then
      [ $shown -eq 1 ] && { printf '\r\033[K'; shown=0; }
      echo "pamctl: $s restarted (restart $n; pamctl logs $s)"
      restarts[$s]=$n
    fi
    [ "${1:-}" != all ] && [ -e "$since" ] && [ "$dir/$s.log" -ot "$since" ] && continue
    if [ -z "${log_fd[$s]:-}" ]; then
      [ -f "$dir/$s.log" ] || continue
      local fd
      exec {fd}< "$dir/$s.log" || continue
      log_fd[$s]=$fd
      # (bytes, not characters: read -N counts characters of the locale)
      [ "${log_at[$s]:-0}" -gt 0 ] && { LC_ALL=C read -r -N "${log_at[$s]}" -u "$fd" _ || true; }
    fi
    local line bytes=0 shown_lines=0
    while [ $bytes -lt 65536 ] && next_line "${log_fd[$s]}" line "log_part[$s]"; do
      bytes=$((bytes + ${#line} + 1))
      # The live page's and the Foxglove server's addresses, as they bound them (or why there is none).
      if [ "$s" = monitor ] && [ $page_said -eq 0 ] && [[ $line =~ $page_re ]]; then
        [ $shown -eq 1 ] && { printf '\r\033[K'; shown=0; }
        echo "pamctl: live page: ${BASH_REMATCH[1]}"
        page_said=1
      elif [ "$s" = foxglove ] && [ $ws_said -eq 0 ] && [[ $line =~ $ws_re ]]; then
        [ $shown -eq 1 ] && { printf '\r\033[K'; shown=0; }
        if [ -n "${BASH_REMATCH[1]}" ]; then echo "pamctl: foxglove: ${BASH_REMATCH[1]}"; else echo "pamctl: foxglove: none (pamctl logs foxglove says why)"; fi
        ws_said=1
      fi
      if [ $shown_lines -lt 5 ] && [[ $line =~ $news_re ]]; then
        [ $shown -eq 1 ] && { printf '\r\033[K'; shown=0; }
        echo "$s: ${line:0:$((198 - ${#s}))}"
        shown_lines=$((shown_lines + 1))
      fi
    done
  done
}

run() {
  # What an earlier run left in the same folder (pamctl run --run-dir DIR again): its rows are not
  # announced as committed now, and its log is not read as this run's.
  local old_rows=0 old_log=0 s
  local -A log_at=() log_fd=() log_part=()
  if [ -n "$run_dir" ]; then
    [ -f "$run_dir/controller_summary.csv" ] && old_rows=$(($(wc -l < "$run_dir/controller_summary.csv") - 1))
    [ "$old_rows" -ge 0 ] || old_rows=0
    [ -f "$run_dir/controller.log" ] && old_log=$(stat -c %s "$run_dir/controller.log" 2> /dev/null || echo 0)
    for s in "${SERVICES[@]}"; do
      [ -f "$run_dir/$s.log" ] && log_at[$s]=$(stat -c %s "$run_dir/$s.log" 2> /dev/null || echo 0)
    done
  fi
  up || exit $?
  local dir; dir=$(readlink -f "${run_dir:-$RUNS/current}")
  local t0=$SECONDS
  trap 'run_dir=$dir; down; exit 130' INT TERM
  echo "pamctl: running; the logs: pamctl logs controller -f (Ctrl-C stops)"
  local last_rows=$old_rows tty=0 shown=0 prev="" prev_t="" last_line=-1000
  [ -t 1 ] && tty=1
  local -A restarts=()
  local page_said=0 ws_said=0 look=0 watched
  read -r -a watched <<< "$(services_of "$dir")"
  while [ ! -f "$dir/controller.exit" ]; do
    # The news below every 0.5 s, the controller's end looked for every 0.1 s (a run ends that much sooner).
    for _ in 1 2 3 4 5; do [ -f "$dir/controller.exit" ] && break; nap 0.1; done
    look=$((1 - look))
    echo > "$dir/.pamctl-look-$look"
    local rows=0
    [ -f "$dir/controller_summary.csv" ] && line_count rows "$dir/controller_summary.csv" && rows=$((rows - 1))
    if [ "$rows" -gt "$last_rows" ]; then
      [ $shown -eq 1 ] && printf '\r\033[K'
      shown=0
      local -a csv=() f
      local row
      mapfile -t -s $((last_rows + 1)) -n $((rows - last_rows)) csv < "$dir/controller_summary.csv"
      for row in "${csv[@]}"; do
        IFS=, read -r -a f <<< "$row"
        printf 'iteration %3d committed  J=%-10.4g max|e1| t>2 s=%-10.4g (%d s)\n' "${f[0]}" "${f[1]}" "${f[5]}" $((SECONDS - t0))
      done
      last_rows=$rows
    fi
    show_news  # warnings, errors and restarts as they happen
    # Within an iteration: the plant's progress (RUN_DIR/progress.txt, written by the monitor from
    # trial/status), its rate and the iteration's ETA; on a terminal one line kept up to date,
    # otherwise a line every PAMCTL_PROGRESS seconds (default 10).
    # (Worked out only when it is to be shown: on a terminal each look, otherwise each PAMCTL_PROGRESS s.)
    local p=""; read_first p "$dir/progress.txt"
    if [ -n "$p" ] && [ "$p" != "$prev" ] && { [ $tty -eq 1 ] || [ $((SECONDS - last_line)) -ge "${PAMCTL_PROGRESS:-10}" ]; }; then
      local line; line=$(awk -v p="$p" -v q="$prev" -v now="$EPOCHREALTIME" -v then_="$prev_t" 'BEGIN {
        split(p, a, " "); split(q, b, " "); if (a[3] == 0 || a[4] != "running") exit
        rate = (b[1] == a[1] && then_ != "" && now > then_) ? (a[2] - b[2]) / (now - then_) : 0
        printf "iteration %d: %3.0f%% (%d of %d samples", a[1], 100 * a[2] / a[3], a[2], a[3]
        if (rate > 0) printf ", %.0f samples/s, ETA %.0f s", rate, (a[3] - a[2]) / rate
        printf ")" }')
      prev=$p prev_t=$EPOCHREALTIME
      if [ -n "$line" ]; then
        if [ $tty -eq 1 ]; then printf '\r\033[K%s' "$line"; shown=1
        elif [ $((SECONDS - last_line)) -ge "${PAMCTL_PROGRESS:-10}" ]; then echo "$line"; last_line=$SECONDS; fi
      fi
    fi
    if [ -e "$dir/.stopping" ]; then
      echo "pamctl: the services of $dir were stopped (pamctl down) after $last_rows committed iterations" >&2
      exit 1
    fi
    for s in "${SERVICES[@]}"; do
      [ "$s" = controller ] && continue
      if [ "$s" = foxglove ]; then  # optional (above)
        local code; read_first code "$dir/$s.exit"
        [ "$code" = 0 ] && continue
      fi
      if [ -f "$dir/$s.exit" ]; then echo "pamctl: $s stopped for good (exit $(cat "$dir/$s.exit")); see pamctl logs $s" >&2; run_dir=$dir; down; exit 1; fi
    done
  done
  [ $shown -eq 1 ] && printf '\r\033[K'
  shown=0
  show_news all
  rm -f "$dir/.pamctl-look-0" "$dir/.pamctl-look-1"
  local rc; read_first rc "$dir/controller.exit"
  # Give the monitor a moment to write its last row (when it runs on this host).
  local here_monitor=0
  case " ${SERVICES[*]} " in *" monitor "*) here_monitor=1 ;; esac
  local tries monitor_rows controller_rows
  for ((tries = 0; tries < 100; tries++)); do
    [ $here_monitor -eq 1 ] || break
    line_count monitor_rows "$dir/summary.csv"
    line_count controller_rows "$dir/controller_summary.csv"
    [ -f "$dir/summary.csv" ] && [ -f "$dir/controller_summary.csv" ] && [ "$monitor_rows" -ge "$controller_rows" ] && break
    nap 0.1
  done
  run_dir=$dir
  down
  # A lineage that already held every iteration asked for: nothing ran (the controller, which cannot
  # tell a new run from its own restart after the last commit, ended cleanly). Said, and exit 5.
  if [ "$rc" = 0 ] && [ -f "$dir/controller.log" ]; then
    local news asked had
    news=$(tail -c +$((old_log + 1)) "$dir/controller.log")
    asked=$(grep -o -m 1 "[0-9]* iterations of [0-9]* samples" <<< "$news" | cut -d' ' -f1)
    had=$(grep -o -m 1 "latest committed iteration [0-9]*" <<< "$news" | awk '{ print $4 }')
    if [ -n "$asked" ] && [ -n "$had" ] && [ "$had" -ge "$asked" ] && [ "$last_rows" = "$old_rows" ]; then
      echo "pamctl: nothing to run: the lineage in $dir already holds all $asked iterations (iteration $had committed); raise trial.iterations to go on from it, or give a new --run-dir (or --database) to start afresh" >&2
      exit 5
    fi
  fi
  echo
  if [ -f "$dir/summary.csv" ]; then
    echo "Summary recomputed by pam-monitor from the wire ($dir/summary.csv), in $((SECONDS - t0)) s:"
    print_summary "$dir/summary.csv"
  elif [ $here_monitor -eq 0 ] && [ -f "$dir/controller_summary.csv" ]; then
    echo "Summary of the controller ($dir/controller_summary.csv; the monitor's is on the dashboard host), in $((SECONDS - t0)) s:"
    print_summary "$dir/controller_summary.csv"
  fi
  if [ -f "$dir/summary.csv" ] && [ -f "$dir/controller_summary.csv" ] && ! cmp -s "$dir/summary.csv" "$dir/controller_summary.csv"; then
    echo "pamctl: WARNING: the monitor's summary differs from the controller's ($dir/controller_summary.csv)" >&2
  fi
  [ "$rc" = 0 ] || echo "pamctl: the controller ended with exit code $rc (2: configuration refused, 3: the law diverged, 4: memory cannot store, its disk is full); see pamctl logs controller" >&2
  exit "$rc"
}
