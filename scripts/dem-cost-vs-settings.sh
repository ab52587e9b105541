#!/usr/bin/env bash
# DEM cost against its own error: time per impact and η for several time-step safety factors
# and API counts (issue 6 part 1). Prints a markdown table. Usage:
#   scripts/dem-cost-vs-settings.sh [path/to/wallimpact-dem]
# Each impact: table1, elastic, 45°, no spin, η at t_off + 2 µs, seed 1, median of 3 runs.
set -euo pipefail
B=${1:-target/release/wallimpact-dem}
run() { # args → "eta steps wall_s" (median wall time of 3)
  local out walls=()
  for r in 1 2 3; do
    out=$("$B" run --preset table1 --wall elastic --angle-deg 45 --seed 1 --readings-us "" --json "$@")
    walls+=("$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["wall_time_s"])' "$out")")
  done
  python3 - "$out" "${walls[@]}" <<'PY'
import json, sys, statistics
o = json.loads(sys.argv[1]); w = sorted(float(x) for x in sys.argv[2:])
print(f'{o["detached_fraction"]:.4f} {o["steps"]} {statistics.median(w):.3f} {o["dt_s"]:.3e}')
PY
}
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| speed [m/s] | dt_safety | dt [s] | steps | wall per impact [s] | η | Δη against dt_safety 0.25 |"
echo "|---|---|---|---|---|---|---|"
for v in 1 10 20; do
  ref=""
  for s in 0.25 0.5 1.0; do
    read -r eta steps wall dt < <(run --speed "$v" --dt-safety "$s")
    [ -z "$ref" ] && ref=$eta
    d=$(python3 -c "print(f'{abs($eta-$ref):.4f}')")
    echo "| $v | $s | $dt | $steps | $wall | $eta | $d |"
  done
done
echo
echo "| APIs | coverage α | steps | wall per impact [s] | η (10 m/s, 45°) |"
echo "|---|---|---|---|---|"
for n in 0 110 220 441 882; do
  read -r eta steps wall dt < <(run --speed 10 --apis "$n")
  a=$(python3 -c "print(f'{$n*0.25*25/105**2:.3f}')")
  echo "| $n | $a | $steps | $wall | $eta |"
done
echo
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
