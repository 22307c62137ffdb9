#!/usr/bin/env bash
# ctest Tools.npm_install (the fixture of every test that runs a node reference reader): installs
# the packages of tests/tools/package.json (versions from package-lock.json) into
# tests/tools/node_modules with npm ci, unless they are all there. Fails, never skips, without
# node or npm or the registry.
set -uo pipefail
TOOLS=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
for tool in node npm; do
  command -v "$tool" > /dev/null || { echo "npm install: $tool not found: install Node.js and npm (deploy/setup.sh)" >&2; exit 1; }
done
missing=$(node -e '
  const p = require(process.argv[1] + "/package.json"), fs = require("fs");
  console.log(Object.keys(p.dependencies).filter((d) => !fs.existsSync(`${process.argv[1]}/node_modules/${d}/package.json`)).join(" "));' "$TOOLS")
if [ -z "$missing" ]; then echo "npm install: every package is there"; exit 0; fi
echo "npm install: installing into $TOOLS/node_modules (npm ci; missing: $missing)"
log=$(mktemp)
npm ci --prefix "$TOOLS" --no-audit --no-fund > "$log" 2>&1 || { tail -5 "$log" >&2; rm -f "$log"; echo "npm install: npm ci failed (registry unreachable?)" >&2; exit 1; }
rm -f "$log"
