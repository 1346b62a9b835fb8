#!/usr/bin/env bash
# Installs the peer simulators `hysph bench --peer` runs: SPlisHSPlasH's PyPI package (pysplishsplash, the C++
# simulator with Python bindings; a 5.6 MB wheel plus numpy) into target/peers-venv, where the bench looks for
# it. Idempotent, non-interactive; nothing system-wide.
set -euo pipefail
cd "$(dirname "$0")/../.."
export DEBIAN_FRONTEND=noninteractive
SUDO=""
if [ "$(id -u)" != "0" ]; then SUDO="sudo"; fi
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
# The wheel links X11 and GL (libglvnd) from the system; its module is built for the machine's python3.
missing=()
for pkg in libgl1 libglx0 libx11-6 libxext6; do
  installed "$pkg" || missing+=("$pkg")
done
if [ "${#missing[@]}" -gt 0 ]; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
VENV=target/peers-venv
if ! "$VENV/bin/python" pipeline/peers/splishsplash.py --check >/dev/null 2>&1; then
  rm -rf "$VENV"
  if ! python3 -m venv "$VENV" >/dev/null 2>&1; then
    # Debian's own python3 has venv in a package of its own.
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq python3-venv >/dev/null
    rm -rf "$VENV"
    python3 -m venv "$VENV"
  fi
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check pysplishsplash==2.19.0
fi
echo "setup: $("$VENV/bin/python" pipeline/peers/splishsplash.py --check) ready in $VENV"
