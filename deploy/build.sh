#!/usr/bin/env bash
# Installs what is missing (setup.sh), then configures and builds pam-ilc into ./build (Release).
# Prints how long each step took (issue 25: where a fresh build's time goes).
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$SECONDS
./deploy/setup.sh
t1=$SECONDS
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
t2=$SECONDS
cmake --build build -j"$(nproc)"
t3=$SECONDS
echo "build.sh: packages $((t1 - t0)) s, configure $((t2 - t1)) s, compile and link $((t3 - t2)) s ($(nproc) cores)"
