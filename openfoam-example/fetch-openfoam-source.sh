#!/bin/bash
# Fetches the source of exactly the installed openfoam package (Debian 12: v1912)
# for its headers and wmake: Debian ships neither. Needs dpkg-dev.
#
# The machine's apt configuration is only read, never changed: its entries
# (one-line `sources.list` / `*.list`, or deb822 `*.sources`; deb-src on or off)
# are copied into a private directory with every `deb` turned into `deb-src`,
# and `apt-get update` / `apt-get source` run on that copy with private lists and
# cache (apt's Dir::Etc::sourcelist, Dir::Etc::sourceparts, Dir::State::Lists,
# Dir::Cache). The source is pinned to the installed package's source version.
#
#   usage: fetch-openfoam-source.sh [--print-uris] [-o APT::OPTION=VALUE ...] [DEST]
#     DEST          default: openfoam-example/build
#     --print-uris  resolve the pinned source and print its files, download nothing
#     -o            passed to apt-config and apt-get, e.g. to read another layout:
#                   -o Dir::Etc::sourcelist=$TMP/sources.list -o Dir::Etc::sourceparts=$TMP/d
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
print_uris=false
apt_opts=()
dest=
while [ $# -gt 0 ]; do
    case $1 in
        --print-uris) print_uris=true ;;
        -o) [ $# -ge 2 ] || { echo "fetch-openfoam-source.sh: -o needs a value" >&2; exit 2; }
            apt_opts+=(-o "$2"); shift ;;
        -*) echo "fetch-openfoam-source.sh: unknown option $1" >&2; exit 2 ;;
        *) dest=$1 ;;
    esac
    shift
done
dest=${dest:-$here/build}

# The installed binary package names its source package and version (the
# binNMU suffix of 1912.200626-1+b1 is not part of the source's 1912.200626-1).
pkg=libopenfoam
status=$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null) || status=
[ "$status" = installed ] || { echo "fetch-openfoam-source.sh: $pkg is not installed (dpkg status '${status:-unknown}'): apt-get install openfoam first" >&2; exit 1; }
src_pkg=$(dpkg-query -W -f='${source:Package}' "$pkg")
src_ver=$(dpkg-query -W -f='${source:Version}' "$pkg")
upstream=$(dpkg-query -W -f='${source:Upstream-Version}' "$pkg")
tree=$dest/$src_pkg-$upstream
if ! $print_uris && [ -d "$tree/src" ]; then echo "OpenFOAM source present: $tree"; exit 0; fi

# Where this machine keeps its entries (honours -o and APT_CONFIG).
eval "$(apt-config "${apt_opts[@]}" shell sys_list Dir::Etc::sourcelist/f sys_parts Dir::Etc::sourceparts/d)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/parts" "$work/lists/partial" "$work/cache/archives/partial"
: > "$work/sources.list"
n=0
# one-line format: every deb / deb-src line (options such as [signed-by=...] kept) -> deb-src
oneline() { sed -nE 's/^[[:space:]]*deb(-src)?([[:space:]]+)/deb-src\2/p' "$1" | sort -u; }
# deb822: every stanza's Types (deb, deb-src or both) -> deb-src; Enabled: no is kept
deb822() { sed -E 's/^Types:.*$/Types: deb-src/I' "$1"; }
if [ -f "$sys_list" ]; then oneline "$sys_list" > "$work/parts/00-sources.list.list"; n=$((n + 1)); fi
if [ -d "$sys_parts" ]; then
    for f in "$sys_parts"/*.list "$sys_parts"/*.sources; do
        [ -f "$f" ] || continue
        case $f in
            *.list) oneline "$f" > "$work/parts/$(basename "$f")" ;;
            *.sources) deb822 "$f" > "$work/parts/$(basename "$f")" ;;
        esac
        n=$((n + 1))
    done
fi
[ "$n" -gt 0 ] || { echo "fetch-openfoam-source.sh: no apt sources in $sys_list or $sys_parts/*.{list,sources}" >&2; exit 1; }
echo "fetch-openfoam-source.sh: $src_pkg=$src_ver from the deb-src twins of $n apt source file(s) ($sys_list, $sys_parts)"

apt=(apt-get "${apt_opts[@]}"
    -o Dir::Etc::sourcelist="$work/sources.list"
    -o Dir::Etc::sourceparts="$work/parts"
    -o Dir::State::Lists="$work/lists"
    -o Dir::Cache="$work/cache")
# As root apt downloads as _apt; let it write the private lists.
if [ "$(id -u)" = 0 ] && id _apt >/dev/null 2>&1; then
    chmod 755 "$work"
    chown _apt "$work/lists/partial"
fi
"${apt[@]}" -qq update
if $print_uris; then
    "${apt[@]}" -qq source --print-uris "$src_pkg=$src_ver"
    exit 0
fi
mkdir -p "$dest"
(cd "$dest" && "${apt[@]}" -qq source "$src_pkg=$src_ver")
[ -d "$tree/src" ] || { echo "fetch-openfoam-source.sh: apt-get source $src_pkg=$src_ver did not produce $tree" >&2; exit 1; }
rm -f "$dest/${src_pkg}_"*.tar.* "$dest/${src_pkg}_"*.dsc
echo "OpenFOAM source: $tree"
