# pamctl's tools that join a run: the topic tools' run, `pamctl record` and `pamctl replay`
# Sourced by deploy/pamctl, which defines what it uses (ROOT, BIN, binary, die, usage_of, SERVICES,
# RUNS, the options it parsed); not run on its own.

# What a tool that joins a run takes from its folder $1: its domain (unless $2, a domain the user
# gave, is set), its keystore or security off, and in run_rig / run_args its rig and how it started.
join_run() {
  local dir=$1 given=$2
  run_rig="" run_args=""
  if [ -z "$given" ] && [ -f "$dir/pamctl.domain" ]; then export PAM_DDS_DOMAIN=$(cat "$dir/pamctl.domain"); fi
  if [ -f "$dir/pamctl.keystore" ]; then
    # The run's keystore, or an empty line: that run has security off (and so do its tools).
    local ks; ks=$(cat "$dir/pamctl.keystore")
    if [ -n "$ks" ] && [ -z "${PAM_KEYSTORE:-}" ]; then export PAM_KEYSTORE=$ks; fi
    if [ -z "$ks" ] && [ -z "${PAM_SECURITY:-}" ]; then export PAM_SECURITY=off; fi
  fi
  # A host of several (pamctl up --role): its profiles, address and peers or servers.
  if [ -f "$dir/pamctl.network" ]; then
    local line; while IFS= read -r line; do [ -n "$line" ] && export "${line?}"; done < "$dir/pamctl.network"
  fi
  if [ -f "$dir/pamctl.args" ]; then
    local saved=(); mapfile -t saved < "$dir/pamctl.args"
    run_args=$(printf '%s\n' "${saved[@]}")
    run_rig=$("$(binary controller)" "${saved[@]}" --get rig 2> /dev/null)
  fi
}

# pamctl record: pam-topic record with the run started last's (or --run-dir's) domain, keystore and rig.
record_cmd() {
  local out="" all=() seconds=() rig="" dir="" recover="" a
  while [ $# -gt 0 ]; do
    case "$1" in
      -h|--help) usage_of "$cmd"; exit 0 ;;
      --out) [ $# -ge 2 ] || die "--out needs a file"; out=$2; shift 2 ;;
      --all) all=(--all); shift ;;
      --seconds) [ $# -ge 2 ] || die "--seconds needs a value"; seconds=(--seconds "$2"); shift 2 ;;
      --rig) [ $# -ge 2 ] || die "--rig needs a value"; rig=$2; shift 2 ;;
      --run-dir) [ $# -ge 2 ] || die "--run-dir needs a folder"; dir=$2; [ -d "$dir" ] || die "no run folder $dir"; shift 2 ;;
      --recover) [ $# -ge 2 ] || die "--recover needs the recording"; recover=$2; shift 2 ;;
      *) die "unknown option '$1' of pamctl record (pamctl --help)" ;;
    esac
  done
  if [ -n "$recover" ]; then  # a whole, indexed copy of a recording cut short; nothing is recorded
    [ -f "$recover" ] || die "no recording $recover"
    exec "$(binary topic)" recover "$recover" ${out:+--out "$out"}
  fi
  [ -n "$dir" ] || { [ -d "$RUNS/current" ] && dir=$RUNS/current; }
  local until=() args=""
  if [ -n "$dir" ]; then
    dir=$(readlink -f "$dir")
    join_run "$dir" "$user_domain"
    args=$run_args
    [ -n "$rig" ] || rig=$run_rig
    [ -n "$out" ] || out=$dir/record.mcap
    # Stop once the run is over: the controller finished, or pamctl down ran.
    [ -f "$dir/controller.exit" ] || [ -f "$dir/.stopping" ] || until=(--until-file "$dir/controller.exit" --until-file "$dir/.stopping")
  fi
  [ -n "$out" ] || out=pam-record-$(date +%Y%m%d-%H%M%S).mcap
  [ -n "$rig" ] || rig=sim_rig
  [ ${#until[@]} -gt 0 ] || [ ${#seconds[@]} -gt 0 ] || echo "pamctl: recording until Ctrl-C (no run going on to wait for)" >&2
  exec "$(binary topic)" record --out "$out" --rig "$rig" "${all[@]}" "${seconds[@]}" "${until[@]}" --args "$args"
}

# pamctl replay: a pam-monitor of its own on the replay's domain (plain DDS), then pam-topic replay.
replay_cmd() {
  local file="" rdomain="" rate=(--rate 1) dir="" port="" monitor=1 sets=()
  while [ $# -gt 0 ]; do
    case "$1" in
      -h|--help) usage_of "$cmd"; exit 0 ;;
      --domain) [ $# -ge 2 ] || die "--domain needs a value"; rdomain=$2; shift 2 ;;
      --rate) [ $# -ge 2 ] || die "--rate needs a value"; rate=(--rate "$2"); shift 2 ;;
      --run-dir) [ $# -ge 2 ] || die "--run-dir needs a folder"; dir=$2; shift 2 ;;
      --http-port) [ $# -ge 2 ] || die "--http-port needs a value"; port=$2; shift 2 ;;
      --no-monitor) monitor=0; shift ;;
      --set) [ $# -ge 2 ] || die "--set needs key=value"; [[ "$2" == ?*=* ]] || die "--set expects key=value, got '$2'"; sets+=(--set "$2"); shift 2 ;;
      -*) die "unknown option '$1' of pamctl replay (pamctl --help)" ;;
      *) [ -z "$file" ] || die "one recording at a time (got '$file' and '$1')"; file=$1; shift ;;
    esac
  done
  [ -n "$file" ] || die "pamctl replay needs the recording: pamctl replay FILE --domain N"
  [ -f "$file" ] || die "no recording $file"
  [ -n "$rdomain" ] || die "pamctl replay needs --domain N: a domain of its own, not the live rig's"
  [[ "$rdomain" =~ ^[0-9]+$ ]] && [ "$rdomain" -le 232 ] || die "--domain must be a whole number in [0, 232], got '$rdomain'"
  local live=()
  if [ -d "$RUNS/current" ] && [ -f "$RUNS/current/pamctl.domain" ] && [ ! -f "$RUNS/current/controller.exit" ] &&
     [ -f "$RUNS/current/controller.super" ] && ours "$RUNS/current/controller.super"; then
    live=(--live-domain "$(cat "$RUNS/current/pamctl.domain")")
  fi
  local mon=""
  if [ $monitor -eq 1 ]; then
    [ -x "$(binary monitor)" ] || die "$(binary monitor) is missing: build first (deploy/build.sh)"
    dir=${dir:-$RUNS/replay-$(date +%Y%m%d-%H%M%S)}
    mkdir -p "$dir" || die "cannot create $dir"
    dir=$(readlink -f "$dir")
    local recorded=(); mapfile -t recorded < <("$(binary topic)" info "$file" --args | grep -v '^$')
    # No --http-port: the first port from 8790 on where nothing listens on 127.0.0.1 (8787, 8788, ...
    # are the rigs' pages; a fixed 8788 was a second rig's).
    if [ -z "$port" ]; then
      local p
      for p in $(seq 8790 8889); do
        (exec 3<> "/dev/tcp/127.0.0.1/$p") 2> /dev/null || { port=$p; break; }
      done
      [ -n "$port" ] || die "no free port in 8790-8889 for the replay's live page: give --http-port P (0: none)"
    fi
    # The monitor is started like the recorded run's, on the replay's domain, without security.
    PAM_DDS_DOMAIN=$rdomain "$(binary monitor)" --run-dir "$dir" "${recorded[@]}" "${sets[@]}" --set security.enabled=false \
      --http-port "$port" > "$dir/monitor.log" 2>&1 &
    mon=$!
    record_pid "$dir/monitor.pid" "$mon"
    # The page's address as the monitor bound it, once it says so (--http-port 0: no page).
    local url=""
    [ "$port" = 0 ] && url="no live page: --http-port 0"
    for _ in $(seq 1 200); do  # (at most 10 s)
      [ -n "$url" ] && break
      url=$(grep -o "live page on http://[^ ]*/" "$dir/monitor.log" 2> /dev/null | head -n 1)
      [ -n "$url" ] && break
      alive "$mon" || break
      grep -q "without the live page" "$dir/monitor.log" 2> /dev/null && break
      sleep 0.05
    done
    echo "pamctl: replaying $file on domain $rdomain into a monitor in $dir (${url:-no live page: see $dir/monitor.log})"
  fi
  "$(binary topic)" replay "$file" --domain "$rdomain" "${rate[@]}" "${live[@]}" &
  local rp=$! rc=0
  trap 'kill -INT "$rp" 2> /dev/null' INT TERM  # Ctrl-C ends the replay, then the monitor below
  while alive "$rp"; do wait "$rp"; rc=$?; done
  trap - INT TERM
  if [ -n "$mon" ]; then
    sleep 1  # the last samples reach the monitor
    kill -TERM "$mon" 2> /dev/null
    wait "$mon"
    [ -f "$dir/summary.csv" ] && { print_summary "$dir/summary.csv"; echo "pamctl: the replay's files are in $dir"; }
  fi
  return $rc
}
