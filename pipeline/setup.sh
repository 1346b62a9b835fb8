#!/usr/bin/env bash
# Installs what hysph and its tests need on a fresh Debian machine with a Rust toolchain: the OpenVDB build
# dependencies of openvdb-sys, the independent VDB readers of the tests (vdb_print, pyopenvdb under
# /usr/bin/python3), and Python 3 with the plyfile package (the independent PLY reader). Idempotent,
# non-interactive.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
SUDO=""
if [ "$(id -u)" != "0" ]; then SUDO="sudo"; fi

# OpenVDB for openvdb-sys (libboost-dev: OpenVDB's headers need it but libopenvdb-dev does not pull it in;
# libclang-dev: bindgen), vdb_print (libopenvdb-tools), pyopenvdb (python3-openvdb). ~87 MB download,
# ~670 MB installed, ~25 s with fresh package lists.
VDB_PACKAGES="libopenvdb-dev libboost-dev libclang-dev libopenvdb-tools python3-openvdb"
missing=""
for p in $VDB_PACKAGES; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then missing="$missing $p"; fi
done
if [ -n "$missing" ]; then
  # Update the package lists only when they are missing or too old to have the packages.
  if ! $SUDO apt-get install -y -qq $missing >/dev/null; then
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq $missing >/dev/null
  fi
fi
/usr/bin/python3 -c "import pyopenvdb" && command -v vdb_print >/dev/null && echo "setup: OpenVDB, vdb_print, pyopenvdb ready"

if ! command -v python3 >/dev/null 2>&1 || ! python3 -m pip --version >/dev/null 2>&1; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq python3 python3-pip >/dev/null
fi
if ! python3 -c "import plyfile" >/dev/null 2>&1; then
  # Debian's own python3 refuses pip installs without --break-system-packages; other interpreters ignore it.
  python3 -m pip install -q plyfile 2>/dev/null || python3 -m pip install -q --break-system-packages plyfile
fi
python3 -c "import plyfile" && echo "setup: python3 with plyfile ready"
