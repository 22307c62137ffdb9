#!/usr/bin/env bash
# Installs every Debian package pam-ilc needs to build, test and run. Idempotent: installs only
# what is missing, and runs apt-get update once, only when something is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  lld                      # the linker (CMakeLists.txt: PAM_LINKER), three to four times faster than GNU ld here
  libeigen3-dev            # the math
  libfastrtps-dev fastddsgen libfastcdr-dev  # DDS (Fast DDS 2.9 on Debian 12) and its IDL generator
  libspdlog-dev            # service logs
  libyaml-cpp-dev          # experiment files
  libcli11-dev             # command lines
  libsqlite3-dev sqlite3   # the learning memory
  libzstd-dev              # the learned profiles, stored compressed (common/store/profile_codec); MCAP chunks
  zstd xz-utils bc         # tests/bench/store_bench.sh: what offline compressors reach on the same planes
  libgtest-dev libgmock-dev googletest  # tests
  libbenchmark-dev         # benchmarks
  clang libclang-rt-14-dev # the fuzz harnesses (tests/fuzz): clang 14 and its libFuzzer (libclang_rt.fuzzer)
  clang-format             # Style.format: the committed .clang-format (clang-format 14)
  strace                   # the loopback-only traffic test
  rt-tests                 # cyclictest: the machine's own wake-up latency in the real-time bench
  linux-perf               # perf: the benches that read the scheduler (suite_cpu.py, host_stalls.sh, PAM_BENCH_PERF=1)
  fastdds-tools            # fast-discovery-server: discovery servers for several hosts (pamctl server)
  iproute2 nftables        # the multi-host tests: network namespaces, veth pairs, loss and partitions
  python3                  # tests/docs/links.py: the links between the markdown files
  libmodbus-dev            # the hardware gateway (Modbus TCP) and the rig emulator
  cyclonedds-dev cyclonedds-tools  # another vendor's DDS (C, idlc) for the interop test (tests/interop)
  libsystemd-dev           # sd_notify: READY=1 and the watchdog of the systemd units
  systemd                  # systemd-analyze: Deploy.units checks the units as installed (security, verify)
  openssl                  # pamctl keys: the DDS Security CA, certificates and signed documents
  libcpp-httplib-dev       # the monitor's live page (HTTP + Server-Sent Events)
  libwebsocketpp-dev libasio-dev nlohmann-json3-dev  # pam-foxglove: the Foxglove WebSocket server (as foxglove_bridge)
  libjs-chart.js           # the live page's charts (served from /usr/share/javascript)
  gnuplot-nox              # pamctl report: the paper's figures as PNG
  chromium                 # the headless browser test of the live page
  nodejs                   # drives that Chromium over its DevTools pipe; runs the reference readers of tests/tools
  curl                     # the live page's bench (readers of /events)
  fonts-dejavu-core        # fonts for gnuplot's PNGs and the browser's screenshots
)

# npm: tests/tools installs its reference readers (@mcap/core, Foxglove's) with npm ci (Tools.npm_install).
# Debian's nodejs has no npm (its package is npm); a nodejs that brings its own (NodeSource's) keeps it.
command -v npm > /dev/null 2>&1 || PACKAGES+=(npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
