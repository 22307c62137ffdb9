# pamctl's discovery server, `pamctl server`
# Sourced by deploy/pamctl, which defines what it uses (ROOT, BIN, binary, die, usage_of, SERVICES,
# RUNS, the options it parsed); not run on its own.

# One Fast DDS discovery server in the foreground (what the systemd unit pam-discovery@.service
# runs). fast-discovery-server itself, not the fastdds wrapper, which leaves the server running when
# it is sent SIGTERM.
server_cmd() {
  sid="" saddr="" sport=11811
  while [ $# -gt 0 ]; do
    case "$1" in
      -h|--help) usage_of "$cmd"; exit 0 ;;
      --id) [ $# -ge 2 ] || die "--id needs a value"; sid=$2; shift 2 ;;
      --address) [ $# -ge 2 ] || die "--address needs a value"; saddr=$2; shift 2 ;;
      --port) [ $# -ge 2 ] || die "--port needs a value"; sport=$2; shift 2 ;;
      *) die "unknown option '$1' of pamctl server (pamctl --help)" ;;
    esac
  done
  [[ "$sid" =~ ^[0-9]+$ ]] && [ "$sid" -le 255 ] || die "pamctl server needs --id N (0..255): its place in the hosts' --servers lists"
  [[ "$saddr" =~ ^[0-9]+\.[0-9]+\.[0-9]+\.[0-9]+$ ]] || die "pamctl server needs --address IPv4 (this host's address on the rig network), got '$saddr'"
  [[ "$sport" =~ ^[0-9]+$ ]] && [ "$sport" -ge 1 ] && [ "$sport" -le 65535 ] || die "--port must be in [1, 65535], got '$sport'"
  command -v fast-discovery-server > /dev/null || die "fast-discovery-server is missing (Debian: fastdds-tools; deploy/setup.sh installs it)"
  unset ROS_DISCOVERY_SERVER ROS_SUPER_CLIENT FASTDDS_DEFAULT_PROFILES_FILE FASTRTPS_DEFAULT_PROFILES_FILE FASTDDS_ENVIRONMENT_FILE
  # The server's profile from deploy/profiles/pam_lan_server.xml.in: UDP bound to this address only.
  sxml=$(mktemp --suffix=.xml "${TMPDIR:-/tmp}/pam-discovery-server-$sid.XXXXXX") || die "cannot write in ${TMPDIR:-/tmp}"
  sed -e "s/@ADDRESS@/$saddr/g" -e "s/@PORT@/$sport/g" -e "s/@PREFIX@/44.53.$(printf '%02x' "$sid").5f.45.50.52.4f.53.49.4d.41/g" \
    "$ROOT/deploy/profiles/pam_lan_server.xml.in" > "$sxml" || die "cannot write $sxml"
  echo "pamctl: discovery server $sid on $saddr:$sport (unsecured: Fast DDS 2.9.1 has no secure discovery server)" >&2
  exec fast-discovery-server -x "$sxml"
}
