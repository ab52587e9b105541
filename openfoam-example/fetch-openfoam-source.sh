#!/bin/bash
# Fetches the source of exactly Debian's openfoam package (v1912) for its
# headers and wmake: Debian ships neither. Needs root and dpkg-dev; adds the
# machine's own Debian entry as deb-src for the download and removes it again.
#   usage: fetch-openfoam-source.sh [DEST]   (default: openfoam-example/build)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dest=${1:-$here/build}
ver=$(dpkg-query -W -f='${source:Upstream-Version}' libopenfoam 2>/dev/null || true)
[ -n "$ver" ] || { echo "libopenfoam is not installed: apt-get install openfoam first" >&2; exit 1; }
if [ -d "$dest/openfoam-$ver/src" ]; then echo "OpenFOAM source present: $dest/openfoam-$ver"; exit 0; fi
[ "$(id -u)" = 0 ] || { echo "apt-get source needs a deb-src entry; run as root, or unpack openfoam-$ver into $dest yourself" >&2; exit 1; }
src_list=/etc/apt/sources.list.d/wallimpact-openfoam-src.sources
[ -f /etc/apt/sources.list.d/debian.sources ] || { echo "no /etc/apt/sources.list.d/debian.sources to derive a deb-src entry from" >&2; exit 1; }
sed 's/^Types: deb$/Types: deb-src/' /etc/apt/sources.list.d/debian.sources > "$src_list"
trap 'rm -f "$src_list"; apt-get update -qq || true' EXIT
apt-get update -qq
mkdir -p "$dest"
(cd "$dest" && apt-get source -qq openfoam 2>&1 | grep -v "unsandboxed as root" || true)
[ -d "$dest/openfoam-$ver/src" ] || { echo "apt-get source openfoam did not produce $dest/openfoam-$ver" >&2; exit 1; }
rm -f "$dest"/openfoam_*.tar.* "$dest"/openfoam_*.dsc
echo "OpenFOAM source: $dest/openfoam-$ver"
