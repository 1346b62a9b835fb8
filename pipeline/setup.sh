#!/usr/bin/env bash
# Installs what hysph and its tests need on a fresh Debian machine with a Rust toolchain: the OpenVDB build
# dependencies of openvdb-sys and the tests' VDB readers (vdb_print, pyopenvdb under /usr/bin/python3), Python 3
# with the plyfile and OpenEXR packages (the independent PLY and EXR readers of the tests), and the font libraries and a font for the
# preview plots; Blender 4.5 LTS as the Python module bpy (a virtual environment, target/blender-venv) and
# ffmpeg for pipeline/blender/ and its tests; SPlisHSPlasH (pysplishsplash) for the bench's peer comparison and
# its test. Idempotent, non-interactive.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
SUDO=""
if [ "$(id -u)" != "0" ]; then SUDO="sudo"; fi
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

# OpenVDB for openvdb-sys (libboost-dev: OpenVDB's headers need it but libopenvdb-dev does not pull it in;
# libclang-dev: bindgen), vdb_print (libopenvdb-tools), pyopenvdb (python3-openvdb). ~87 MB download,
# ~670 MB installed, ~25 s with fresh package lists.
vdb_missing=()
for pkg in libopenvdb-dev libboost-dev libclang-dev libopenvdb-tools python3-openvdb; do
  installed "$pkg" || vdb_missing+=("$pkg")
done
if [ "${#vdb_missing[@]}" -gt 0 ]; then
  # Update the package lists only when they are missing or too old to have the packages.
  if ! $SUDO apt-get install -y -qq "${vdb_missing[@]}" >/dev/null; then
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq "${vdb_missing[@]}" >/dev/null
  fi
fi
/usr/bin/python3 -c "import pyopenvdb" && command -v vdb_print >/dev/null && echo "setup: OpenVDB, vdb_print, pyopenvdb ready"

if ! command -v python3 >/dev/null 2>&1 || ! python3 -m pip --version >/dev/null 2>&1; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq python3 python3-pip >/dev/null
fi
# plyfile reads PLY and OpenEXR (3.x, the Academy Software Foundation's bindings) the ocean's displacement
# maps in the tests, as outside readers.
if ! python3 -c "import plyfile, OpenEXR" >/dev/null 2>&1; then
  # Debian's own python3 refuses pip installs without --break-system-packages; other interpreters ignore it.
  python3 -m pip install -q plyfile OpenEXR 2>/dev/null ||
    python3 -m pip install -q --break-system-packages plyfile OpenEXR
fi
python3 -c "import plyfile, OpenEXR" && echo "setup: python3 with plyfile and OpenEXR ready"

# Preview plots: plotters' `ttf` feature finds fonts through fontconfig and rasterises them with FreeType.
# The build links both (their -dev packages, found with pkg-config); drawing text needs an installed font.
missing=()
for pkg in pkg-config libfontconfig1-dev libfreetype-dev fonts-dejavu-core; do
  installed "$pkg" || missing+=("$pkg")
done
if [ "${#missing[@]}" -gt 0 ]; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
echo "setup: fontconfig, FreeType and a font ready for the preview plots"

# Blender 4.5 LTS for pipeline/blender/ and the `blender` tests: the PyPI module bpy (Blender as a Python
# module: Cycles with OpenImageDenoise, OpenVDB, the geometry-node importers) in a virtual environment of the
# machine's python3, which must be 3.11 (bpy 4.5's wheels are for 3.11 only). The scripts run as
# `target/blender-venv/bin/python pipeline/blender/import.py -- …`. bpy 4.5.18: 947 MB installed; 11 s to
# install on the 2-core machine from the package registry. Skipped when the environment imports bpy already.
venv="$(cd "$(dirname "$0")/.." && pwd)/target/blender-venv"
if ! "$venv/bin/python" -c "import bpy" >/dev/null 2>&1; then
  if ! python3 -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
    echo "setup: bpy 4.5 needs Python 3.11; python3 is $(python3 --version)" >&2
    exit 1
  fi
  rm -rf "$venv"
  if ! python3 -m venv "$venv" >/dev/null 2>&1; then  # Debian's python3 needs python3-venv for ensurepip
    rm -rf "$venv"
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq python3-venv >/dev/null
    python3 -m venv "$venv"
  fi
  "$venv/bin/python" -m pip install -q --disable-pip-version-check "bpy==4.5.*"
fi
echo "setup: Blender $("$venv/bin/python" -c 'import bpy; print(bpy.app.version_string)') (bpy in $venv) ready"

# ffmpeg assembles rendered frames into an MP4 (pipeline/blender/render.py --mp4; ~5 s with package lists).
if ! command -v ffmpeg >/dev/null 2>&1; then
  if ! $SUDO apt-get install -y -qq ffmpeg >/dev/null; then
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq ffmpeg >/dev/null
  fi
fi
echo "setup: $(ffmpeg -version | head -n 1 | cut -d' ' -f1-3) ready"

# SPlisHSPlasH for `hysph bench --peer splishsplash` and its test (pipeline/peers/setup.sh; ~10 s).
bash "$(dirname "$0")/peers/setup.sh"
