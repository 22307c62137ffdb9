# pamctl's `up` (start the services of a run) and `clear-fault`
# Sourced by deploy/pamctl, which defines what it uses (ROOT, BIN, binary, die, usage_of, SERVICES,
# RUNS, the options it parsed); not run on its own.

up() {
  for s in "${SERVICES[@]}"; do [ -x "$(binary "$s")" ] || die "$(binary "$s") is missing: build first (deploy/build.sh)"; done
  local dir=${run_dir:-$RUNS/$(date +%Y%m%d-%H%M%S)}
  dir=$(readlink -m "$dir")  # (absolute; the folder is made only once every check below has passed)
  for s in "${SERVICES[@]}"; do
    if [ -f "$dir/$s.super" ] && ours "$dir/$s.super"; then die "$s is already running in $dir (pamctl down first)"; fi
  done
  local db=${database:-$dir/memory.sqlite}
  local common=(--run-dir "$dir" "${sets[@]}")
  [ -n "$config" ] && common+=(--config "$(readlink -f "$config")")
  # DDS Security (security.enabled, on by default): the keystore is made on first use.
  # (Asked of this host's first service: on a host of several, the keystore holds only its identities.)
  local first=${SERVICES[0]} security
  security=$("$(binary "$first")" "${common[@]}" --get security.enabled 2>&1) \
    || { echo "$security" >&2; die "the configuration is not valid (nothing started)"; }
  if [ -n "$servers" ] && [ "$security" = true ]; then
    die "discovery servers (--servers) run without DDS Security on Fast DDS 2.9.1 (a secure discovery server came with 2.10): add --set security.enabled=false to run unsecured, or use --peers (SIMPLE discovery, secured)"
  fi
  local keystore=""
  if [ "$security" = true ]; then
    keystore=$("$ROOT/deploy/security/pam-keys" path) || die "no keystore path"
    if [ -n "$role" ]; then
      # A host of several joins the others' CA: a keystore made here would have a CA of its own,
      # and this host would authenticate with nobody.
      [ -d "$keystore/identities" ] || die "no keystore at $keystore: copy this host's there (made where the CA is: pamctl keys export --role $role --out DIR), or give --keystore DIR (nothing started)"
      if [ -f "$keystore/role.txt" ] && [ "$(cat "$keystore/role.txt")" != "$role" ]; then
        die "the keystore $keystore is the $(cat "$keystore/role.txt") host's, not the $role host's (pamctl keys export --role $role; nothing started)"
      fi
    fi
    "$ROOT/deploy/security/pam-keys" init --quiet --keystore "$keystore" || die "cannot create the DDS Security keystore $keystore (nothing started)"
    keystore=$(readlink -f "$keystore")
    export PAM_KEYSTORE=$keystore
  fi
  # Check the configuration once, so a bad value is reported here and nothing starts.
  "$(binary "$first")" "${common[@]}" --check-config || die "the configuration is not valid (nothing started)"
  # Only now the run folder, and runs/current pointing at it: a refused run leaves neither (issue 29).
  mkdir -p "$dir" || die "cannot create $dir (nothing started)"
  # A run folder that cannot be written (read-only, full, not ours) is said here, not found later.
  { : > "$dir/.pamctl-write-test"; } 2>/dev/null && rm -f "$dir/.pamctl-write-test" \
    || die "cannot write the run folder $dir (read-only, full, or not yours): nothing started"
  local previous=""
  [ -d "$RUNS/current" ] && previous=$(readlink -f "$RUNS/current")
  mkdir -p "$RUNS" 2> /dev/null && ln -sfn "$dir" "$RUNS/current"  # the run started last, --run-dir or not
  rm -f "$dir"/.stopping "$dir"/*.exit "$dir"/emulator.super
  # A rig's latched fault (or "armed": pam-plant was lost while the rig moved) belongs to the rig, not
  # to one run folder: a new run folder takes the last run's plant.safety, so that pam-plant stays
  # safe in it until pamctl clear-fault (common/rig/README.md, "Faults that survive restarts").
  if [[ " ${SERVICES[*]} " == *" plant "* ]] && [ -n "$previous" ] && [ "$previous" != "$dir" ] &&
    [ -s "$previous/plant.safety" ] && [ ! -e "$dir/plant.safety" ] &&
    [ "$("$(binary plant)" "${common[@]}" --get plant.backend 2> /dev/null)" = gateway ]; then
    cp "$previous/plant.safety" "$dir/plant.safety" || die "cannot copy $previous/plant.safety into $dir (nothing started)"
    echo "pamctl: the rig's latched state of $previous ($(head -n 1 "$previous/plant.safety")) carried over: pam-plant stays safe until pamctl clear-fault" >&2
  fi
  # What pamctl clear-fault needs to reach this run's plant.
  printf '%s\n' "${common[@]:2}" > "$dir/pamctl.args"
  echo "${SERVICES[*]}" > "$dir/pamctl.services"
  rm -f "$dir/pamctl.network"
  if [ -n "$role" ]; then
    printf '%s\n' "PAM_DDS_PROFILES=$PAM_DDS_PROFILES" "PAM_DDS_PARTICIPANT=$PAM_DDS_PARTICIPANT" "PAM_DDS_ADDRESS=$PAM_DDS_ADDRESS" \
      "PAM_DDS_PEERS=$PAM_DDS_PEERS" "PAM_DDS_SERVERS=$PAM_DDS_SERVERS" > "$dir/pamctl.network"
  fi
  echo "$PAM_DDS_DOMAIN" > "$dir/pamctl.domain"
  echo "$keystore" > "$dir/pamctl.keystore"
  if [ $emulator -eq 1 ]; then
    [ -x "$(binary emulator)" ] || die "$(binary emulator) is missing: build first (deploy/build.sh)"
    local eargs=("${sets[@]}" --record "$dir/emulator_record.csv" "${emulator_args[@]}")
    [ -n "$config" ] && eargs+=(--config "$(readlink -f "$config")")
    supervise emulator "$dir" "$(binary emulator)" "${eargs[@]}" &
    record_pid "$dir/emulator.super" $!
    for _ in $(seq 1 50); do grep -q "listening on" "$dir/emulator.log" 2>/dev/null && break; sleep 0.1; done
    grep -q "listening on" "$dir/emulator.log" 2>/dev/null || die "pam-rig-emulator did not start: see $dir/emulator.log"
  fi
  rm -f "$dir/record.pid" "$dir/record.pid.start"
  if [ ${#record[@]} -gt 0 ]; then
    # The recorder first, so that it is there from the first sample; it stops by itself 1 s after
    # the run ends (controller.exit) or pamctl down (.stopping), and closes record.mcap.
    [ -x "$(binary topic)" ] || die "$(binary topic) is missing: build first (deploy/build.sh)"
    local rig; rig=$("$(binary controller)" "${common[@]}" --get rig) || die "no rig in the configuration"
    ( [ -n "$keystore" ] || export PAM_SECURITY=off
      exec "$(binary topic)" "${record[@]}" --wait-for-run --out "$dir/record.mcap" --rig "$rig" --until-file "$dir/controller.exit" \
        --until-file "$dir/.stopping" --args "$(cat "$dir/pamctl.args")" ) > "$dir/record.log" 2>&1 &
    record_pid "$dir/record.pid" $!
    for _ in $(seq 1 100); do grep -q "recording" "$dir/record.log" 2> /dev/null && break; alive "$(cat "$dir/record.pid")" || break; sleep 0.05; done
    grep -q "recording" "$dir/record.log" 2> /dev/null || { cat "$dir/record.log" >&2; die "the recorder did not start (nothing else started)"; }
  fi
  for s in "${SERVICES[@]}"; do
    local args=("${common[@]}")
    [ "$s" = memory ] && args+=(--database "$db")
    if [ "$s" = controller ]; then
      # Before its first iteration the controller waits (at most 10 s) for these readers of its telemetry
      # by name, not for any reader: a Foxglove client's reader in pam-foxglove could match first, and
      # the monitor then missed the start of iteration 1.
      case " ${SERVICES[*]} " in *" monitor "*) args+=(--wait-for pam-monitor) ;; esac
      [ ${#record[@]} -gt 0 ] && args+=(--wait-readers 2 --wait-for "pam-topic record")  # and the recorder
    fi
    supervise "$s" "$dir" "$(binary "$s")" "${args[@]}" &
    record_pid "$dir/$s.super" $!
  done
  local where=""
  [ -n "$role" ] && where=", role $role at $address, ${peers:+peers $peers}${servers:+discovery servers $servers}"
  local dbnote=""
  case " ${SERVICES[*]} " in *" memory "*) dbnote=", database $db" ;; esac
  echo "pamctl: started $(services_of "$dir") in $dir (domain $PAM_DDS_DOMAIN$dbnote, security ${keystore:-off}$where)"
  [ ${#record[@]} -gt 0 ] && echo "pamctl: recording the run into $dir/record.mcap"
  return 0
}

clear_fault() {
  local dir; dir=$(current_dir) || exit 2
  [ -f "$dir/pamctl.args" ] || die "$dir was not started by pamctl up"
  local args=(); mapfile -t args < "$dir/pamctl.args"
  local ks; ks=$(cat "$dir/pamctl.keystore" 2>/dev/null)
  [ -n "$ks" ] && export PAM_KEYSTORE=$ks
  # On a host of several: the run's LAN profile, address and peers or servers (pamctl.network).
  if [ -f "$dir/pamctl.network" ]; then
    local line; while IFS= read -r line; do [ -n "$line" ] && export "${line?}"; done < "$dir/pamctl.network"
  fi
  "$(binary operator)" clear-fault --run-dir "$dir" --domain "$(cat "$dir/pamctl.domain")" "${args[@]}"
}
