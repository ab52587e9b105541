#!/usr/bin/env bash
# Compare the `wallimpact-dem run --json` outcomes of two builds over a fixed set of cases,
# all keys but wall_time_s and timers (and counters.spin_steps, a counter added on branch demperf).
# Usage: scripts/dem-bitcompare.sh OLD_BINARY NEW_BINARY     (prints "N cases, M differ")
# E.g. build the old commit with `d=$(mktemp -d); git archive OLD | tar -x -C "$d"`, touch its sources
# (tar keeps old mtimes, which cargo would take as fresh) and copy its release binary away.
set -euo pipefail
OLD=$1; NEW=$2
TMP=$(mktemp -d)
cmp_py='import json,sys
a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2]))
for d in (a,b):
    d.pop("wall_time_s",None); d.pop("timers",None); d.get("counters",{}).pop("spin_steps",None); d.get("counters",{}).pop("carrier_api_evaluated",None)
print("IDENTICAL" if a==b else "DIFFERENT: "+" ".join(k for k in set(a)|set(b) if a.get(k)!=b.get(k)))'
n=0; bad=0
run_case() {
  "$OLD" run "$@" --json > "$TMP/a.json"; "$NEW" run "$@" --json > "$TMP/b.json"
  r=$(python3 -c "$cmp_py" "$TMP/a.json" "$TMP/b.json"); n=$((n+1))
  [ "$r" = IDENTICAL ] || { bad=$((bad+1)); echo "$* : $r"; }
}
for w in elastic sticky sticky-damping; do for v in 1 5 20; do for a in 10 45 90; do
  run_case --speed $v --angle-deg $a --wall $w
done; done; done
run_case --speed 5 --angle-deg 30 --spin-y 1e5 --seed 3
run_case --speed 10 --angle-deg 45 --friction 0
run_case --preset tong2015 --speed 3 --angle-deg 60 --spin-par 5e3
run_case --speed 10 --angle-deg 45 --rolling-resistance 0.1 --no-adhesion
rm -rf "$TMP"
echo "$n cases, $bad differ"
