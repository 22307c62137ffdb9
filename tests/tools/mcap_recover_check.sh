#!/usr/bin/env bash
# ctest Tools.mcap_recover: a recording cut short (as kill -9 of the recorder leaves it: no summary,
# its last chunk half written) is made whole by `pamctl record --recover`: the copy holds every
# message of the whole chunks before the cut, and the reference reader (@mcap/core's
# McapIndexedReader with @mcap/support's zstd, as the Foxglove app opens a file) finds them all
# through its chunk indexes; the cut file itself is refused by that reader (the check is not vacuous);
# an existing --out is never overwritten.
#   usage: mcap_recover_check.sh PAM_MCAP_SAMPLE BUILD_DIR OUT_DIR
set -uo pipefail
[ $# -eq 3 ] || { echo "usage: $0 PAM_MCAP_SAMPLE BUILD_DIR OUT_DIR" >&2; exit 2; }
SAMPLE=$1 BUILD=$2 OUT=$3
TOOLS=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
PAMCTL=$TOOLS/../../deploy/pamctl
export PAM_BIN=$BUILD/services
fail() { echo "mcap recover check: FAILED: $*" >&2; exit 1; }
rm -rf "$OUT" && mkdir -p "$OUT" || fail "cannot create $OUT"

"$SAMPLE" "$OUT/whole.mcap" 1024 > "$OUT/written.json" || fail "$SAMPLE could not write $OUT/whole.mcap"
size=$(stat -c %s "$OUT/whole.mcap")
head -c $((size / 2)) "$OUT/whole.mcap" > "$OUT/cut.mcap"
node "$TOOLS/mcap_check.js" "$OUT/cut.mcap" > /dev/null 2> "$OUT/cut.err" && fail "the reference reader read the cut file"
# What the cut file holds, by pam-ilc's own reader: the messages of its whole chunks.
"$PAM_BIN/topic/pam-topic" info "$OUT/cut.mcap" > "$OUT/info.txt" || { cat "$OUT/info.txt"; fail "pam-topic info of the cut file"; }
grep -q "(cut short: no summary)" "$OUT/info.txt" || { cat "$OUT/info.txt"; fail "info did not say the file was cut short"; }
kept=$(awk 'NR == 1 { print $2 }' "$OUT/info.txt")
[ "$kept" -gt 0 ] && [ "$kept" -lt 157 ] || fail "the cut file holds $kept of 157 messages (expected some, not all)"

"$PAMCTL" record --recover "$OUT/cut.mcap" > "$OUT/recover.out" 2>&1 || { cat "$OUT/recover.out"; fail "pamctl record --recover"; }
grep -q "^pamctl record --recover: $kept messages of 3 channels from $OUT/cut.mcap (cut short: read up to its last whole chunk) into $OUT/cut.recovered.mcap" "$OUT/recover.out" ||
  { cat "$OUT/recover.out"; fail "pamctl record --recover said that"; }
node "$TOOLS/mcap_check.js" "$OUT/cut.recovered.mcap" > "$OUT/read.json" || fail "the reference reader refused the recovered file"
node - "$OUT/read.json" "$kept" <<'JS' || fail "the recovered file is not what the cut one held"
const r = JSON.parse(require("node:fs").readFileSync(process.argv[2], "utf8"));
const kept = Number(process.argv[3]);
const bad = [];
if (r.messages !== kept) bad.push(`Statistics count ${r.messages}`);
if (r.messagesIndexed !== kept) bad.push(`the indexed reader found ${r.messagesIndexed}`);
if (r.messagesRead !== kept) bad.push(`the stream reader found ${r.messagesRead}`);
if (r.statistics.chunkCount < 1 || r.chunkIndexes !== r.statistics.chunkCount) bad.push(`chunks ${JSON.stringify(r.statistics)}`);
if (r.schemas.length !== 2 || r.channels.length !== 3) bad.push(`${r.schemas.length} schemas, ${r.channels.length} channels`);
for (const b of bad) console.error(`  ${b} (expected ${kept} messages, 2 schemas, 3 channels)`);
process.exit(bad.length ? 1 : 0);
JS
# Never over an existing file.
cp "$OUT/cut.recovered.mcap" "$OUT/before.mcap"
"$PAMCTL" record --recover "$OUT/cut.mcap" > "$OUT/again.out" 2>&1 && fail "a second --recover overwrote $OUT/cut.recovered.mcap"
grep -q "exists: name another file with --out" "$OUT/again.out" || { cat "$OUT/again.out"; fail "a second --recover did not say why"; }
cmp -s "$OUT/before.mcap" "$OUT/cut.recovered.mcap" || fail "a refused --recover changed $OUT/cut.recovered.mcap"
echo "mcap recover check: a recording cut at $((size / 2)) of $size bytes: $kept of 157 messages kept, all found through the chunk indexes of the recovered copy; an existing --out refused"
