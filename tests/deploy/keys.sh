#!/usr/bin/env bash
# pamctl keys (deploy/security/pam-keys): what a keystore holds and its modes, signatures that
# verify against its CA, the permissions made from deploy/security/access.conf, atomic creation by
# runs started together, add-dashboard, rotate, clear errors; and a first `pamctl run` on a
# machine without a keystore makes one in the user's state folder (security on by default).
source "$(dirname "$0")/lib.sh" keys
unset PAM_KEYSTORE XDG_STATE_HOME
KS=$WORK/keys

# 1. A keystore and its modes.
"$PAMCTL" keys init --keystore "$KS" > "$WORK/init.out" 2>&1 || { cat "$WORK/init.out"; fail "init failed"; }
grep -q "created the keystore $KS" "$WORK/init.out" || fail "init did not say what it made: $(cat "$WORK/init.out")"
for id in plant controller memory monitor operator dashboard recorder; do
  for f in cert.pem key.pem permissions.p7s; do [ -s "$KS/identities/$id/$f" ] || fail "no $id/$f"; done
  [ "$(stat -c %a "$KS/identities/$id/key.pem")" = 600 ] || fail "$id/key.pem is not 0600"
  [ "$(openssl x509 -in "$KS/identities/$id/cert.pem" -noout -subject -nameopt RFC2253)" = "subject=CN=$id,O=pam-ilc" ] ||
    fail "$id's certificate subject"
  openssl verify -CAfile "$KS/ca/ca.pem" "$KS/identities/$id/cert.pem" > /dev/null 2>&1 || fail "$id's certificate does not verify"
  openssl smime -verify -in "$KS/identities/$id/permissions.p7s" -CAfile "$KS/ca/ca.pem" -out /dev/null 2> /dev/null ||
    fail "$id's permissions do not verify against the CA"
done
[ "$(stat -c %a "$KS.ca/ca.key")" = 600 ] && [ "$(stat -c %a "$KS.ca")" = 700 ] && [ "$(stat -c %a "$KS")" = 700 ] ||
  fail "the CA key, its folder or the keystore folder is open to others"
# Issue 26: the CA's key is not in what the services read, only beside it.
[ -e "$KS/ca/ca.key" ] && fail "the CA's key is in the keystore"
[ "$(ls "$KS/ca" | tr '\n' ' ')" = "ca.pem crl.pem " ] || fail "the keystore's ca/ holds $(ls "$KS/ca")"
openssl crl -in "$KS/ca/crl.pem" -CAfile "$KS/ca/ca.pem" -noout 2> /dev/null || fail "the CRL does not verify against the CA"
[ "$("$PAMCTL" keys path --ca --keystore "$KS")" = "$KS.ca" ] || fail "keys path --ca"
grep -r -l "BEGIN.*PRIVATE KEY" "$KS" | grep -v "/identities/[a-z_]*/key.pem$" && fail "a private key other than an identity's in the keystore"
openssl smime -verify -in "$KS/governance.p7s" -CAfile "$KS/ca/ca.pem" -out /dev/null 2> /dev/null || fail "the governance does not verify"
grep -q "<allow_unauthenticated_participants>false" "$KS/governance.xml" || fail "the governance lets unauthenticated participants in"
# Issue 26: the learned profiles' payloads encrypted for the permitted readers only, by the first rule.
[ "$(grep -o "<topic_expression>[^<]*</topic_expression>" "$KS/governance.xml" | tr '\n' ' ')" = \
  "<topic_expression>pam/*/memory/*</topic_expression> <topic_expression>*</topic_expression> " ] || fail "the governance's topic rules"
grep -A7 "<topic_expression>pam/\*/memory/\*</topic_expression>" "$KS/governance.xml" | grep "<data_protection_kind>ENCRYPT<" > /dev/null ||
  fail "memory/* payloads are not encrypted"
ls -a "$WORK" | grep "keys-new" > /dev/null && fail "a half-made keystore was left behind"
pass "init: CA, governance and seven identities; keys 0600, folder 0700, the CA's key apart in $KS.ca; every certificate and signed document verifies"

# 2. The permissions follow access.conf.
p() { cat "$KS/identities/$1/permissions.xml"; }
p plant | grep "<topic>pam/\*/plant/state</topic>" > /dev/null || fail "the plant may not publish its state"
p dashboard | grep "<publish>" > /dev/null && fail "the dashboard may publish"
p dashboard | grep "memory/request\|memory/upload\|memory/download\|memory/reply" > /dev/null && fail "the dashboard may read memory/*"
p monitor | grep "<publish>" > /dev/null && fail "the monitor may publish something other than its rules say"
p controller | tr -d '\n ' | grep "<publish><topics><topic>pam/\*/memory/upload</topic></topics><partitions><partition>pam.transfer</partition>" > /dev/null ||
  fail "the controller's upload is not in the transfer partition"
p operator | grep "operator/command" > /dev/null || fail "the operator may not clear faults"
for id in plant controller memory monitor dashboard; do
  [ "$id" = operator ] || { p $id | grep -A2 "<publish>" | grep "operator/command" > /dev/null && fail "$id may clear faults"; }
done
p recorder | grep "<publish>" > /dev/null && fail "the recorder may publish"
p recorder | tr -d '\n ' | grep "<subscribe><topics><topic>pam/\*/memory/upload</topic><topic>pam/\*/memory/download</topic></topics><partitions><partition>pam.transfer</partition>" > /dev/null ||
  fail "the recorder may not read the transfers (pamctl record --all)"
pass "permissions: owners only write their topics, the dashboard writes nothing and reads no memory/* but status; the recorder reads all, writes nothing"

# 3. Again: nothing changes. Several at once into a fresh folder: one keystore, complete.
ca=$(md5sum < "$KS/ca/ca.pem")
grep -q "exists" <("$PAMCTL" keys init --keystore "$KS") || fail "a second init did not say the keystore exists"
[ "$(md5sum < "$KS/ca/ca.pem")" = "$ca" ] || fail "a second init changed the CA"
pids=()
for i in 1 2 3 4; do "$PAMCTL" keys init --keystore "$WORK/together" > "$WORK/together.$i" 2>&1 & pids+=($!); done
for pid in "${pids[@]}"; do wait "$pid" || fail "an init started together failed: $(cat "$WORK"/together.*)"; done
[ "$(grep -l "created the keystore" "$WORK"/together.* | wc -l)" = 1 ] || fail "not exactly one init made the keystore: $(cat "$WORK"/together.*)"
for id in plant dashboard; do
  openssl verify -CAfile "$WORK/together/ca/ca.pem" "$WORK/together/identities/$id/cert.pem" > /dev/null 2>&1 ||
    fail "the keystore made together mixes CAs"
done
ls -a "$WORK" | grep "keys-new" > /dev/null && fail "the losers' folders were left behind"
pass "init twice keeps the CA; four inits at once make one complete keystore"

# 4. add-dashboard, and its errors.
"$PAMCTL" keys add-dashboard wall_screen --keystore "$KS" > /dev/null || fail "add-dashboard failed"
[ "$(stat -c %a "$KS/identities/wall_screen/key.pem")" = 600 ] || fail "the new key is not 0600"
diff <(grep "<topic>" "$KS/identities/wall_screen/permissions.xml") <(grep "<topic>" "$KS/identities/dashboard/permissions.xml") > /dev/null ||
  fail "the added dashboard has other rules than the dashboard's"
grep -q "<subject_name>CN=wall_screen,O=pam-ilc</subject_name>" "$KS/identities/wall_screen/permissions.xml" || fail "its subject"
for bad in plant "bad name" wall_screen; do
  "$PAMCTL" keys add-dashboard "$bad" --keystore "$KS" > "$WORK/bad.out" 2>&1 && fail "add-dashboard '$bad' was accepted"
  [ -s "$WORK/bad.out" ] || fail "add-dashboard '$bad' failed without a word"
done
grep -q "^wall_screen .*CN=wall_screen,O=pam-ilc" <("$PAMCTL" keys list --keystore "$KS") || fail "list does not show the dashboard"
pass "add-dashboard: a read-only identity with the dashboard's rules; a builtin name, a bad name and a second one refused"

# 4b. A keystore of an earlier release (no recorder, permissions from an older access.conf): init
# adds the identity and signs every permissions document again, with the same CA.
rm -rf "$KS/identities/recorder" "$KS/access.sha256"
sed -i 's|<topic>pam/\*/controller/telemetry_sample</topic>||' "$KS/identities/dashboard/permissions.xml"
"$PAMCTL" keys init --keystore "$KS" > "$WORK/upgrade.out" 2>&1 || { cat "$WORK/upgrade.out"; fail "init of an older keystore failed"; }
grep -q "added the identities recorder" "$WORK/upgrade.out" && grep -q "signed the permissions in $KS again" "$WORK/upgrade.out" ||
  fail "init did not say what it changed: $(cat "$WORK/upgrade.out")"
[ "$(md5sum < "$KS/ca/ca.pem")" = "$ca" ] || fail "the upgrade changed the CA"
p dashboard | grep "controller/telemetry_sample" > /dev/null || fail "the dashboard's permissions were not made again from access.conf"
for id in recorder dashboard wall_screen; do
  openssl smime -verify -in "$KS/identities/$id/permissions.p7s" -CAfile "$KS/ca/ca.pem" -out /dev/null 2> /dev/null ||
    fail "$id's new permissions do not verify"
done
"$PAMCTL" keys init --keystore "$KS" | grep "signed the permissions" > /dev/null && fail "a third init signed the permissions again"
# ... and a governance of an earlier release (no memory/* rule) is signed again.
sed -i '/pam\/\*\/memory\/\*/,+6d' "$KS/governance.xml"
grep -q "signed this release's governance in $KS" <("$PAMCTL" keys init --keystore "$KS" 2>&1) || fail "init did not sign the new governance"
grep -q "<topic_expression>pam/\*/memory/\*</topic_expression>" "$KS/governance.xml" || fail "the governance was not made again"
openssl smime -verify -in "$KS/governance.p7s" -CAfile "$KS/ca/ca.pem" -out /dev/null 2> /dev/null || fail "the new governance does not verify"
pass "an older keystore: init adds the recorder, signs the permissions again from access.conf and this release's governance, same CA"

# 4c. Issue 26: a keystore of an earlier release (the CA's key in ca/ca.key): init moves it out. With
# the CA folder offline, an access.conf change starts with the permissions there, saying how to sign
# them again; adding a dashboard is refused, naming the folder.
mv "$KS.ca/ca.key" "$KS/ca/ca.key" && rm -r "$KS.ca"
"$PAMCTL" keys init --keystore "$KS" > "$WORK/move.out" 2>&1 || { cat "$WORK/move.out"; fail "init of a keystore with its CA key inside"; }
grep -q "moved the CA's key out of the keystore to $KS.ca/ca.key" "$WORK/move.out" || fail "init did not say it moved the key: $(cat "$WORK/move.out")"
[ -e "$KS/ca/ca.key" ] && fail "the CA's key stayed in the keystore"
[ "$(stat -c %a "$KS.ca/ca.key")" = 600 ] && [ "$(stat -c %a "$KS.ca")" = 700 ] || fail "the moved key or its folder is open to others"
mv "$KS.ca" "$WORK/offline-ca"
echo changed > "$KS/access.sha256"
before=$(md5sum < "$KS/identities/plant/permissions.p7s")
"$PAMCTL" keys init --keystore "$KS" > "$WORK/offline.out" 2>&1 || { cat "$WORK/offline.out"; fail "init with the CA offline refused to start"; }
grep -q "starting with the existing permissions; to sign them again, bring $KS.ca back" "$WORK/offline.out" ||
  fail "init with the CA offline did not say what to do: $(cat "$WORK/offline.out")"
[ "$(md5sum < "$KS/identities/plant/permissions.p7s")" = "$before" ] || fail "the permissions changed without the CA's key"
out=$("$PAMCTL" keys add-dashboard laptop --keystore "$KS" 2>&1) && fail "add-dashboard with the CA offline: $out"
grep -q "$KS.ca" <<< "$out" || fail "add-dashboard with the CA offline said: $out"
mv "$WORK/offline-ca" "$KS.ca"
# Four inits at once on a keystore of the earlier layout (the tests' first run on such a machine).
cp -a "$KS" "$WORK/old-layout" && cp "$KS.ca/ca.key" "$WORK/old-layout/ca/ca.key" && rm -f "$WORK/old-layout/ca/crl.pem"
pids=()
for i in 1 2 3 4; do "$PAMCTL" keys init --keystore "$WORK/old-layout" > "$WORK/old.$i" 2>&1 & pids+=($!); done
for pid in "${pids[@]}"; do wait "$pid" || fail "an init of an old keystore started together failed: $(cat "$WORK"/old.*)"; done
[ -r "$WORK/old-layout.ca/ca.key" ] && [ ! -e "$WORK/old-layout/ca/ca.key" ] && [ -s "$WORK/old-layout/ca/crl.pem" ] ||
  fail "four inits at once did not move the key out and make the CRL"
grep -q "signed the permissions in $KS again" <("$PAMCTL" keys init --keystore "$KS") || fail "init with the CA back did not sign again"
pass "the CA's key of an older keystore moved out to $KS.ca; with it offline an access.conf change starts and says how to sign again"

# 4d. Issue 26: revoke puts the certificate in the CRL and the identity aside; the next init makes a
# builtin one again with a new key; certificates last two years; list flags one that expires soon.
"$PAMCTL" keys add-dashboard tablet --keystore "$KS" > /dev/null || fail "add-dashboard tablet"
serial=$(openssl x509 -in "$KS/identities/tablet/cert.pem" -noout -serial | sed 's/serial=//')
old_key=$(md5sum < "$KS/identities/monitor/key.pem")
"$PAMCTL" keys revoke tablet --keystore "$KS" > /dev/null || fail "revoke tablet"
"$PAMCTL" keys revoke monitor --keystore "$KS" > /dev/null || fail "revoke monitor"
grep -qi "Serial Number: $serial" <(openssl crl -in "$KS/ca/crl.pem" -noout -text) || fail "the CRL does not list tablet's certificate"
[ -e "$KS/identities/tablet" ] || [ -e "$KS/identities/monitor" ] && fail "a revoked identity stayed in the keystore"
grep -qx tablet "$KS/dashboards.txt" && fail "the revoked dashboard is still listed for rotate"
"$PAMCTL" keys init --keystore "$KS" > "$WORK/remake.out" 2>&1
grep -q "added the identities monitor" "$WORK/remake.out" || fail "init did not make the revoked monitor again: $(cat "$WORK/remake.out")"
[ "$(md5sum < "$KS/identities/monitor/key.pem")" != "$old_key" ] || fail "the monitor's new identity has the revoked one's key"
"$PAMCTL" keys list --keystore "$KS" > "$WORK/list.out"
grep -q "^revoked:" "$WORK/list.out" && [ "$(grep -c "  serial " "$WORK/list.out")" = 2 ] || { cat "$WORK/list.out"; fail "list does not show the 2 revoked"; }
end=$(openssl x509 -in "$KS/identities/plant/cert.pem" -noout -enddate | sed 's/notAfter=//')
days=$(( ($(date -d "$end" +%s) - $(date +%s)) / 86400 ))
[ "$days" -ge 700 ] && [ "$days" -le 731 ] || fail "an identity's certificate lasts $days days, expected two years"
grep -q "EXPIRES SOON" "$WORK/list.out" && fail "list flags a certificate of two years"
PAM_KEYS_DAYS=5 "$PAMCTL" keys renew operator --keystore "$KS" > /dev/null || fail "renew operator"
"$PAMCTL" keys list --keystore "$KS" > "$WORK/list2.out"
grep -q "^operator .*EXPIRES SOON (pamctl keys renew operator)" "$WORK/list2.out" || fail "list does not flag the operator"
"$PAMCTL" keys renew --keystore "$KS" > /dev/null || fail "renew all"
"$PAMCTL" keys list --keystore "$KS" > "$WORK/list3.out"
grep -q "EXPIRES SOON" "$WORK/list3.out" && fail "renew left one expiring"
pass "revoke: in the CRL, out of the keystore, made again with a new key; certificates of two years; list flags one expiring, renew extends it"

# 5. rotate: a new CA, the old keystore aside, the added dashboard made again.
"$PAMCTL" keys rotate --keystore "$KS" > "$WORK/rotate.out" 2>&1 || { cat "$WORK/rotate.out"; fail "rotate failed"; }
[ "$(md5sum < "$KS/ca/ca.pem")" != "$ca" ] || fail "rotate kept the CA"
ls -d "$KS".old-* > /dev/null 2>&1 || fail "rotate did not keep the old keystore aside"
openssl verify -CAfile "$KS/ca/ca.pem" "$KS/identities/wall_screen/cert.pem" > /dev/null 2>&1 || fail "rotate lost the added dashboard"
openssl verify -CAfile "$KS/ca/ca.pem" "$(ls -d "$KS".old-* | head -1)/identities/plant/cert.pem" > /dev/null 2>&1 &&
  fail "an old certificate verifies against the new CA"
pass "rotate: a new CA, the old keystore kept aside, added dashboards made again"

# 6. Errors: an incomplete keystore, an unknown command.
rm "$KS/identities/memory/key.pem"
"$PAMCTL" keys init --keystore "$KS" > "$WORK/inc.out" 2>&1 && fail "init accepted an incomplete keystore"
grep -q "incomplete (identities/memory/key.pem is missing)" "$WORK/inc.out" || fail "the message: $(cat "$WORK/inc.out")"
"$PAMCTL" keys frobnicate > /dev/null 2>&1; [ $? = 2 ] || fail "an unknown keys command did not exit 2"
# Nowhere to put a keystore (no --keystore, PAM_KEYSTORE, XDG_STATE_HOME or HOME): refused, nothing made
# (it went on with an empty path before).
(cd "$WORK" && env -u HOME -u PAM_KEYSTORE -u XDG_STATE_HOME "$PAMCTL" keys init > "$WORK/nohome.out" 2>&1); rc=$?
[ $rc = 2 ] || fail "keys init without HOME exited $rc: $(cat "$WORK/nohome.out")"
grep -q "neither PAM_KEYSTORE nor HOME is set" "$WORK/nohome.out" || fail "keys init without HOME said: $(cat "$WORK/nohome.out")"
[ "$(wc -l < "$WORK/nohome.out")" = 1 ] || fail "keys init without HOME went on: $(cat "$WORK/nohome.out")"
for h in "--help" "export --help" "-h"; do
  # shellcheck disable=SC2086
  "$PAMCTL" keys $h > "$WORK/help.out" 2>&1 || fail "pamctl keys $h did not exit 0: $(cat "$WORK/help.out")"
  grep -q "pamctl keys export --role" "$WORK/help.out" || fail "pamctl keys $h printed no usage: $(cat "$WORK/help.out")"
done
pass "an incomplete keystore, an unknown command and no place for a keystore are refused with a reason; keys --help prints the usage"

# 6b. One keystore per host of several (pamctl keys export --role): the CA's certificate, never its
# key, and that role's identities only; it is a keystore init accepts, and that cannot sign.
KS2=$WORK/keys-export
"$PAMCTL" keys init --quiet --keystore "$KS2" || fail "init of the keystore to export"
for role in rig control dashboard; do
  "$PAMCTL" keys export --quiet --role $role --out "$WORK/host-$role" --keystore "$KS2" || fail "export --role $role"
  [ -s "$WORK/host-$role/ca/ca.pem" ] && [ ! -e "$WORK/host-$role/ca/ca.key" ] || fail "the $role keystore has no CA certificate, or the CA's key"
  [ "$(cat "$WORK/host-$role/role.txt")" = $role ] || fail "the $role keystore does not say its role"
  [ "$(stat -c %a "$WORK/host-$role")" = 700 ] || fail "the $role keystore folder is open to others"
  "$PAMCTL" keys init --quiet --keystore "$WORK/host-$role" || fail "init refuses the exported $role keystore"
done
[ "$(ls "$WORK/host-rig/identities" | tr '\n' ' ')" = "operator plant " ] || fail "the rig keystore holds $(ls "$WORK/host-rig/identities")"
[ "$(ls "$WORK/host-control/identities" | tr '\n' ' ')" = "controller memory " ] || fail "the control keystore holds $(ls "$WORK/host-control/identities")"
for id in monitor dashboard; do [ -d "$WORK/host-dashboard/identities/$id" ] || fail "the dashboard keystore has no $id"; done
# Issue 26: the recorder reads memory/* (the learned profiles): only with --with-recorder.
[ -e "$WORK/host-dashboard/identities/recorder" ] && fail "the dashboard keystore holds the recorder without --with-recorder"
"$PAMCTL" keys export --quiet --role dashboard --with-recorder --out "$WORK/host-dashboard-rec" --keystore "$KS2" || fail "export --with-recorder"
[ -d "$WORK/host-dashboard-rec/identities/recorder" ] || fail "export --with-recorder left the recorder out"
"$PAMCTL" keys init --quiet --keystore "$WORK/host-dashboard-rec" || fail "init refuses the dashboard keystore with the recorder"
[ -e "$WORK/host-dashboard/identities/plant" ] && fail "the dashboard keystore holds the plant's identity"
cmp -s "$KS2/identities/plant/key.pem" "$WORK/host-rig/identities/plant/key.pem" || fail "the exported plant key is not the keystore's"
out=$("$PAMCTL" keys export --role rig --out "$WORK/host-rig" --keystore "$KS2" 2>&1) && fail "export over an existing folder: $out"
grep -q "exists: export makes a new folder" <<< "$out" || fail "export over an existing folder said: $out"
out=$("$PAMCTL" keys export --role robot --out "$WORK/host-x" --keystore "$KS2" 2>&1) && fail "export --role robot: $out"
grep -q "rig, control or dashboard" <<< "$out" || fail "a bad role said: $out"
out=$("$PAMCTL" keys export --role rig --out "$WORK/host-y" --keystore "$WORK/host-control" 2>&1) && fail "export from a host's keystore: $out"
grep -q "is itself a host's keystore" <<< "$out" || fail "export from a host's keystore said: $out"
out=$("$PAMCTL" keys add-dashboard laptop --keystore "$WORK/host-dashboard" 2>&1) && fail "add-dashboard without the CA key: $out"
grep -q "CA's key" <<< "$out" || fail "add-dashboard without the CA key said: $out"
pass "export: one keystore per role, the CA's certificate without its key, only that role's identities (the recorder only when asked); bad roles, existing folders and host keystores refused"

# 7. On a machine without a keystore, the first run makes one in the user's state folder.
export HOME=$WORK/home
export PAM_BUILD_DIR=$BUILD PAM_DDS_DOMAIN=97
mkdir -p "$HOME"
"$PAMCTL" run --run-dir "$RUN" --set rig=keys_test --set trial.duration=0.2 --set trial.iterations=1 > "$WORK/run.out" 2>&1 ||
  { cat "$WORK/run.out"; fail "the first secured run failed"; }
[ -s "$HOME/.local/state/pam-ilc/keys/identities/plant/cert.pem" ] || fail "no keystore in ~/.local/state/pam-ilc/keys"
grep -q "security $HOME/.local/state/pam-ilc/keys" "$WORK/run.out" || fail "pamctl did not say which keystore secures the run"
# The same run without security makes nothing and says so.
rm -rf "$RUN"
HOME=$WORK/home2 "$PAMCTL" run --run-dir "$RUN" --set rig=keys_test --set trial.duration=0.2 --set trial.iterations=1 \
  --set security.enabled=false > "$WORK/run2.out" 2>&1 || { cat "$WORK/run2.out"; fail "the plain run failed"; }
[ -e "$WORK/home2" ] && fail "a run with security.enabled=false made a keystore"
grep -q "security off" "$WORK/run2.out" || fail "pamctl did not say security is off"
pass "the first pamctl run makes the keystore in ~/.local/state/pam-ilc/keys; security.enabled=false makes none"
