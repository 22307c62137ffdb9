#!/usr/bin/env bash
# Installs a built pam-ilc for systemd (issue 26; deploy/README.md, "Installing for systemd"):
#   /opt/pam-ilc/bin/pam-*            the services and tools of BUILD/services
#   /opt/pam-ilc/deploy/              pamctl, security/ (pam-keys, access.conf), profiles/, report/
#   /etc/pam-ilc/*.xml                the DDS profiles the units name (an existing one is kept)
#   /etc/systemd/system/pam-*         the units of deploy/systemd, as they are
#   /var/lib/pam-ilc                  0750, the system user pam-ilc's (its keys/ and the run folders)
# and, when installing into / as root, creates the system user and group pam-ilc, which every unit
# runs as. With --destdir DIR everything goes under DIR instead and no user is made (for packaging,
# and the test Deploy.units, which runs systemd-analyze verify on the result).
#   usage: deploy/install.sh [--build BUILD_DIR] [--destdir DIR]
set -euo pipefail
SRC=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$SRC/build
DEST=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD=${2:?--build needs a folder}; shift 2 ;;
    --destdir) DEST=${2:?--destdir needs a folder}; shift 2 ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "install.sh: unknown argument '$1' (--build DIR, --destdir DIR)" >&2; exit 2 ;;
  esac
done
services=(memory plant controller monitor foxglove)
tools=(sim topic operator rig_emulator)
for s in "${services[@]}" "${tools[@]}"; do
  bin=$BUILD/services/$s/pam-${s//_/-}
  [ -x "$bin" ] || { echo "install.sh: $bin is missing: build first (deploy/build.sh)" >&2; exit 2; }
done
if [ -z "$DEST" ] && [ "$(id -u)" != 0 ]; then
  echo "install.sh: installing into / needs root (or --destdir DIR)" >&2
  exit 2
fi
umask 022
install -d "$DEST/opt/pam-ilc/bin" "$DEST/opt/pam-ilc/deploy" "$DEST/etc/pam-ilc" "$DEST/etc/systemd/system"
for s in "${services[@]}" "${tools[@]}"; do
  install -m 0755 "$BUILD/services/$s/pam-${s//_/-}" "$DEST/opt/pam-ilc/bin/"
done
# pamctl and what it runs, at the same places relative to it as in the source tree.
install -m 0755 "$SRC/deploy/pamctl" "$DEST/opt/pam-ilc/deploy/pamctl"
for d in pamctl.d security profiles report; do
  rm -rf "$DEST/opt/pam-ilc/deploy/$d"
  cp -R "$SRC/deploy/$d" "$DEST/opt/pam-ilc/deploy/$d"
done
for f in "$SRC"/deploy/profiles/*.xml; do
  [ -e "$DEST/etc/pam-ilc/$(basename "$f")" ] || install -m 0644 "$f" "$DEST/etc/pam-ilc/"
done
install -m 0644 "$SRC"/deploy/systemd/pam-*.service "$SRC"/deploy/systemd/pam-*.target "$DEST/etc/systemd/system/"
install -m 0644 "$SRC"/deploy/systemd/*.env.example "$DEST/etc/pam-ilc/"
install -d -m 0750 "$DEST/var/lib/pam-ilc"
if [ -z "$DEST" ]; then
  getent group pam-ilc > /dev/null || groupadd --system pam-ilc
  getent passwd pam-ilc > /dev/null ||
    useradd --system --gid pam-ilc --home-dir /var/lib/pam-ilc --no-create-home --shell /usr/sbin/nologin pam-ilc
  chown pam-ilc:pam-ilc /var/lib/pam-ilc
  command -v systemctl > /dev/null && [ -d /run/systemd/system ] && systemctl daemon-reload
fi
echo "installed into ${DEST:-/}: /opt/pam-ilc/bin (${#services[@]} services, ${#tools[@]} tools), /opt/pam-ilc/deploy, /etc/pam-ilc, the units in /etc/systemd/system"
[ -n "$DEST" ] || echo "next: sudo -u pam-ilc PAM_KEYSTORE=/var/lib/pam-ilc/keys /opt/pam-ilc/deploy/pamctl keys init; put the experiment in /etc/pam-ilc/NAME.yaml; systemctl enable --now pam-memory@NAME pam-plant@NAME pam-controller@NAME pam-monitor@NAME pam-foxglove@NAME"
