#!/usr/bin/env bash
# ctest Tools.mcap_reference_reader: pam_mcap_sample writes an MCAP file with pam::io::McapWriter and
# prints what it wrote; tests/tools/mcap_check.js reads the file back with the reference library
# (@mcap/core, with @mcap/support's zstd) and the two JSON descriptions must agree, for zstd-chunked
# files (the indexed reader finds every message through the chunk indexes) and an unchunked one. A
# truncated copy must be refused (the check is not vacuous). Installs @mcap/core (npm ci, versions from package-lock.json) into
# tests/tools/node_modules when it is missing; fails, never skips, without node or npm.
#   usage: mcap_reference_check.sh PAM_MCAP_SAMPLE OUT_DIR
set -uo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 PAM_MCAP_SAMPLE OUT_DIR" >&2
  exit 2
fi
SAMPLE=$1
OUT=$2
TOOLS=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
fail() { echo "mcap reference check: FAILED: $*" >&2; exit 1; }

for tool in node npm; do
  command -v "$tool" >/dev/null || fail "$tool not found: install Node.js and npm (Debian: apt-get install nodejs npm)"
done
if [ ! -f "$TOOLS/node_modules/@mcap/core/package.json" ]; then
  echo "mcap reference check: installing @mcap/core into $TOOLS/node_modules (npm ci)"
  npm ci --prefix "$TOOLS" --no-audit --no-fund >"$OUT.npm.log" 2>&1 ||
    fail "npm ci --prefix $TOOLS failed (registry unreachable?); its output: $(tail -5 "$OUT.npm.log")"
fi
echo "mcap reference check: @mcap/core $(node -p "require('$TOOLS/node_modules/@mcap/core/package.json').version"), node $(node --version)"

rm -rf "$OUT"
mkdir -p "$OUT" || fail "cannot create $OUT"
# Three files: zstd chunks of 1 KiB (several chunks, each with its message indexes), the recorder's
# 1 MiB (one chunk here), and unchunked (chunk size 0: what earlier releases wrote).
for chunk in 1024 1048576 0; do
echo "mcap reference check: chunks of $chunk bytes"
"$SAMPLE" "$OUT/sample.mcap" "$chunk" >"$OUT/written.json" || fail "$SAMPLE could not write $OUT/sample.mcap"
node "$TOOLS/mcap_check.js" "$OUT/sample.mcap" >"$OUT/read.json" || fail "the reference reader refused $OUT/sample.mcap"

# What was written must be found, field by field (the reader's extra fields are not compared).
node - "$OUT/written.json" "$OUT/read.json" <<'JS' || fail "the reference reader disagrees with what was written (above)"
const fs = require("node:fs");
const [written, read] = process.argv.slice(2).map((f) => JSON.parse(fs.readFileSync(f, "utf8")));
const problems = [];
function compare(want, got, where) {
  if (want !== null && typeof want === "object") {
    if (got === null || typeof got !== "object" || Array.isArray(want) !== Array.isArray(got)) {
      problems.push(`${where}: expected ${JSON.stringify(want)}, read ${JSON.stringify(got)}`);
    } else if (Array.isArray(want) && want.length !== got.length) {
      problems.push(`${where}: expected ${want.length} entries, read ${got.length}`);
    } else if (!Array.isArray(want) && Object.keys(want).length === 0 && Object.keys(got).length !== 0) {
      problems.push(`${where}: expected {}, read ${JSON.stringify(got)}`);
    } else {
      for (const key of Object.keys(want)) compare(want[key], got[key], `${where}.${key}`);
    }
  } else if (want !== got) {
    problems.push(`${where}: expected ${JSON.stringify(want)}, read ${JSON.stringify(got)}`);
  }
}
compare(written, read, "file");
if (read.dataSectionCrc.stored === 0 || read.dataSectionCrc.stored !== read.dataSectionCrc.computed)
  problems.push(`data section CRC: ${JSON.stringify(read.dataSectionCrc)}`);
if (read.summaryCrc === 0) problems.push("the Footer has no summary CRC");
if (read.statistics.chunkCount > 0 && read.messagesIndexed !== read.messages)
  problems.push(`the indexed reader found ${read.messagesIndexed} of ${read.messages} messages`);
for (const p of problems) console.error(`  ${p}`);
console.log(`mcap reference check: ${read.schemas.length} schemas, ${read.channels.length} channels, ` +
  `${read.messagesRead} messages read (${read.messages} in Statistics, ${read.messagesIndexed} through the ` +
  `${read.chunkIndexes} chunk indexes); ` +
  `CRCs: data ${read.dataSectionCrc.stored}, summary ${read.summaryCrc}; ${problems.length} differences`);
process.exit(problems.length ? 1 : 0);
JS

done

# A file cut short (no Footer, no trailing magic) must be refused.
size=$(stat -c %s "$OUT/sample.mcap")
head -c $((size - 10)) "$OUT/sample.mcap" >"$OUT/truncated.mcap"
if node "$TOOLS/mcap_check.js" "$OUT/truncated.mcap" >/dev/null 2>"$OUT/truncated.err"; then
  fail "the reference reader accepted a truncated file ($OUT/truncated.mcap)"
fi
echo "mcap reference check: truncated copy refused: $(cat "$OUT/truncated.err")"
echo "mcap reference check: OK"
