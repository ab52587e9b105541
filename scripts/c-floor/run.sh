#!/bin/bash
# The floor of the 3-axis table call on this machine: plain C trilinear (benches/trilinear_floor.c)
# inlined into a caller's loop and called in a shared library, at -O2 (what benches/per_call.rs
# builds) and -O3 -march=native, beside wi_detachment_fraction of the release library, on the
# same table and the same 1024 in-range impacts (scripts/c-floor/loop.c). Run it idle:
#   cargo build --release --lib && scripts/c-floor/run.sh [TABLE.json]   (default tables/table1-elastic.json)
# Each line: the best of 5 loops of 2e7 independent calls, ns per call; the sums agree to ~1e-12
# when every variant answers the same (the library clamps η to [0, 1], the plain C does not).
set -euo pipefail
cd "$(dirname "$0")/../.."
table=${1:-tables/table1-elastic.json}
lib=target/release/libwallimpact.so
[ -f "$lib" ] || { echo "no $lib: run cargo build --release --lib first" >&2; exit 2; }
out=target/c-floor
mkdir -p "$out"
python3 - "$table" > "$out/table.h" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
ns, na, nw = (len(t[k]) for k in ("speed_m_s", "angle_rad", "spin_y_rad_s"))
eta = t["detached_fraction"][: ns * na * nw]  # the first (full-load, one-carrier) block
arr = lambda name, xs: f"static const double {name}[] = {{{', '.join(repr(float(x)) for x in xs)}}};"
print(f"enum {{ NS = {ns}, NA = {na}, NW = {nw} }};")
print(arr("SPEED", t["speed_m_s"])); print(arr("ANGLE", t["angle_rad"])); print(arr("SPIN", t["spin_y_rad_s"]))
print(arr("ETA", eta))
PY
CC=${CC:-cc}
I="-Iscripts/c-floor -I$out -Iinclude"
$CC -O2 -fPIC -shared -o "$out/libfloor-O2.so" benches/trilinear_floor.c
$CC -O3 -march=native -fPIC -shared -o "$out/libfloor-O3-native.so" benches/trilinear_floor.c
$CC -O2 $I -DINLINE scripts/c-floor/loop.c -o "$out/inline-O2"
$CC -O3 -march=native $I -DINLINE scripts/c-floor/loop.c -o "$out/inline-O3-native"
$CC -O2 $I -DFLOOR scripts/c-floor/loop.c "$out/libfloor-O2.so" -Wl,-rpath,"$PWD/$out" -o "$out/call-O2"
$CC -O2 $I -DFLOOR scripts/c-floor/loop.c "$out/libfloor-O3-native.so" -Wl,-rpath,"$PWD/$out" -o "$out/call-O3-native"
$CC -O2 $I -DLIBRARY scripts/c-floor/loop.c -Ltarget/release -lwallimpact -Wl,-rpath,"$PWD/target/release" -o "$out/library"
echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; commit $(git rev-parse --short HEAD); load before $(cut -d' ' -f1 /proc/loadavg); $table"
# The variants alternate, three rounds; each line keeps a variant's fastest round (a VM's
# neighbours slow some rounds down, never speed one up).
names=(inline-O2 inline-O3-native call-O2 call-O3-native library)
declare -A best line
for round in 1 2 3; do
  for n in "${names[@]}"; do
    if [ "$n" = library ]; then r=$("$out/$n" "$table"); else r=$("$out/$n"); fi
    ns=$(awk '{for (i = 1; i < NF; i++) if ($(i + 1) == "ns") print $i}' <<<"$r")
    if [ -z "${best[$n]:-}" ] || awk -v a="$ns" -v b="${best[$n]}" 'BEGIN { exit !(a < b) }'; then
      best[$n]=$ns; line[$n]=$r
    fi
  done
done
printf '%-17s %s\n' "inline, -O2:" "${line[inline-O2]}" "inline, -O3 native:" "${line[inline-O3-native]}" \
  "call, -O2:" "${line[call-O2]}" "call, -O3 native:" "${line[call-O3-native]}" "library call:" "${line[library]}"
echo "load after $(cut -d' ' -f1 /proc/loadavg)"
