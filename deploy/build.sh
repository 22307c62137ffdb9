#!/usr/bin/env bash
# Installs what is missing (setup.sh), then configures and builds pam-ilc into ./build (Release).
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
