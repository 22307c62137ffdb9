# Shared by the tests of deploy/ tools that may start services: paths, a work folder of the test's
# own (kept when it fails), its own runs/ (PAMCTL_RUNS), and on exit every process it started stopped.
#   source "$(dirname "$0")/lib.sh" NAME
set -uo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD=${PAM_BUILD_DIR:-$ROOT/build}
PAMCTL=$ROOT/deploy/pamctl
WORK=$(mktemp -d "/tmp/pam-$1-test.XXXXXX")
RUN=$WORK/run
export PAMCTL_RUNS=$WORK/runs PAM_BIN=$BUILD/services
cleanup() {
  "$PAMCTL" down --run-dir "$RUN" > /dev/null 2>&1 || true
  pkill -KILL -f -- "--run-dir $WORK/" 2> /dev/null || true
  [ "${FAILED:-0}" = 1 ] && echo "files kept in $WORK" || rm -rf "$WORK"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; FAILED=1; exit 1; }
pass() { echo "PASS: $*"; }
