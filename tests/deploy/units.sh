#!/usr/bin/env bash
# The systemd units as installed (issue 26): deploy/install.sh into a DESTDIR of the build tree
# (nothing written outside it, no running systemd needed), then each committed unit scores under
# 5.0 (OK) in `systemd-analyze security --offline=yes`, `systemd-analyze verify --root=DESTDIR`
# passes on an instance of each (with a binary removed it fails: the check can fail), and the
# installed pamctl finds the installed binaries and runs `keys` without a build tree.
source "$(dirname "$0")/lib.sh" units
command -v systemd-analyze > /dev/null || fail "systemd-analyze is missing (Debian: systemd)"
DEST=$BUILD/tests/deploy/units-destdir
rm -rf "$DEST"
"$ROOT/deploy/install.sh" --build "$BUILD" --destdir "$DEST" > "$WORK/install.txt" 2>&1 || { cat "$WORK/install.txt"; fail "install.sh"; }
# The host's own units (targets our units name), inside the root verify looks at; their absolute
# symlinks resolve inside it too.
mkdir -p "$DEST/usr/lib/systemd"
cp -a /usr/lib/systemd/system "$DEST/usr/lib/systemd/" || fail "cannot copy the host's units"
scores=""
for unit in "$ROOT"/deploy/systemd/pam-*.service; do
  name=$(basename "$unit")
  [ -f "$DEST/etc/systemd/system/$name" ] && cmp -s "$unit" "$DEST/etc/systemd/system/$name" || fail "$name not installed as it is"
  score=$(systemd-analyze security --offline=yes "$DEST/etc/systemd/system/$name" 2>&1 | sed -n 's/.*Overall exposure level for .*: \([0-9.]*\) .*/\1/p')
  [ -n "$score" ] || fail "no score for $name"
  awk -v s="$score" 'BEGIN { exit !(s < 5.0) }' || fail "$name scores $score (at least 5.0: not OK)"
  scores+="${name%@.service} $score; "
  instance=${name/@./@x.}
  [ "$name" = pam-discovery@.service ] && instance=pam-discovery@0.service
  out=$(cd "$DEST" && systemd-analyze verify --root="$DEST" "$instance" 2>&1) || fail "systemd-analyze verify $instance: $out"
  [ -z "$out" ] || fail "systemd-analyze verify $instance says: $out"
done
for target in pam-rig@x.target pam-control@x.target pam-dashboard@x.target; do
  out=$(systemd-analyze verify --root="$DEST" "$target" 2>&1) || fail "systemd-analyze verify $target: $out"
done
mv "$DEST/opt/pam-ilc/bin/pam-plant" "$WORK/pam-plant"
systemd-analyze verify --root="$DEST" pam-plant@x.service > "$WORK/missing.txt" 2>&1 && fail "verify passed without /opt/pam-ilc/bin/pam-plant"
grep -q "pam-plant is not executable" "$WORK/missing.txt" || { cat "$WORK/missing.txt"; fail "verify did not name the missing binary"; }
mv "$WORK/pam-plant" "$DEST/opt/pam-ilc/bin/pam-plant"
# The installed pamctl: its binaries from /opt/pam-ilc/bin, keys without any build tree.
(unset PAM_BIN; "$DEST/opt/pam-ilc/deploy/pamctl" topics --help) > "$WORK/topics.txt" 2>&1 || { cat "$WORK/topics.txt"; fail "the installed pamctl topics"; }
grep -q "$DEST/opt/pam-ilc/bin/pam-topic" "$WORK/topics.txt" || { cat "$WORK/topics.txt"; fail "the installed pamctl did not run the installed pam-topic"; }
(unset PAM_BIN; "$DEST/opt/pam-ilc/deploy/pamctl" keys init --quiet --keystore "$WORK/keys") || fail "the installed pamctl keys init"
[ -f "$WORK/keys/identities/plant/cert.pem" ] || fail "the installed pamctl keys made no plant identity"
pass "systemd-analyze security: ${scores}verify passes on every unit and fails without a binary; the installed pamctl runs"
