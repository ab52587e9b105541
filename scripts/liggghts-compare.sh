#!/usr/bin/env bash
# Side-by-side cost of one agglomerate-wall impact: our DEM engine (wallimpact-dem) against
# LIGGGHTS 3.8 (Debian package `liggghts`) on the same scene (table1, 883 spheres, elastic
# wall, 45 deg), interleaved (ours, theirs, ours, theirs, ...), N repetitions per speed.
#
# Usage: scripts/liggghts-compare.sh [--peer DIR] [--install] [--reps N] [--speeds "1 10 20"] [--out DIR]
#                                    [--peer-gap M] [--lig-dt S] [--readings-us L]
#                                    [--our-args "ARGS"] [--peer-rolling MU]
#   --install     apt-get install -y liggghts first (nothing is installed otherwise)
#   --reps N      repetitions per code and speed (default 3)
#   --speeds L    impact speeds in m/s (default "1 10 20")
#   --out DIR     scratch folder for the runs (default: a new mktemp -d folder)
#   --peer DIR    the LIGGGHTS deck (in.agglo, gen_scene.py); default scripts/liggghts-peer
#   --peer-gap M  initial gap lowest API - wall of the LIGGGHTS scene [m]; default 1e-8, the
#                 gap of our scene (the deck's own gen_scene.py uses 3e-7); "deck" keeps the deck's
#   --lig-dt S    LIGGGHTS time step (default: the deck's 1e-9 s)
#   --readings-us L  our run's readings after t_off (e.g. 2: what a table impact needs, t_off +
#                 settle; default: the run default 0,1,2,5 µs, which lasts to t_off + 5 µs)
#   --our-args A  further options of our run, e.g. "--reading settled --rolling-resistance 0.03"
#                 (the settled end: our run stops when the API layer has settled, and LIGGGHTS
#                 then simulates the same time)
#   --peer-rolling MU  add LIGGGHTS's rolling friction (epsd2, coefficient MU) to the deck's pair
#                 and wall models, so that both codes pay for a rolling resistance
# For each speed, our engine runs first (its outcome tells the simulated time it needs: t_off +
# the last reading), and LIGGGHTS then simulates exactly that time. The table (markdown) goes
# to stdout and to DIR/summary.md; every raw output stays in DIR.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
REPO="$(cd "$HERE/.." && pwd)"
REPS=3
SPEEDS="1 10 20"
OUT=""
PEER="$(dirname "$0")/liggghts-peer"
PEER_GAP=1e-8
LIG_DT=1.0e-9
INSTALL=0
READINGS=""
OUR_ARGS=""
PEER_ROLLING=""
while [ $# -gt 0 ]; do
  case "$1" in
    --install) INSTALL=1 ;;
    --reps) REPS=$2; shift ;;
    --speeds) SPEEDS=$2; shift ;;
    --out) OUT=$2; shift ;;
    --peer) PEER=$2; shift ;;
    --peer-gap) PEER_GAP=$2; shift ;;
    --lig-dt) LIG_DT=$2; shift ;;
    --readings-us) READINGS=$2; shift ;;
    --our-args) OUR_ARGS=$2; shift ;;
    --peer-rolling) PEER_ROLLING=$2; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done

if [ "$INSTALL" = 1 ]; then
  apt-get install -y liggghts
fi
if ! command -v liggghts >/dev/null; then
  echo "liggghts not found: install it (Debian: apt-get install -y liggghts, or rerun with --install)" >&2
  exit 1
fi
if [ ! -f "$PEER/in.agglo" ] || [ ! -f "$PEER/gen_scene.py" ]; then
  echo "peer deck not found at $PEER (expected in.agglo and gen_scene.py; give --peer DIR)" >&2
  exit 1
fi
echo "using the peer deck from $PEER (copied into the scratch folder)" >&2

[ -n "$OUT" ] || OUT="$(mktemp -d -t liggghts-compare.XXXXXX)"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
cp "$PEER/in.agglo" "$PEER/gen_scene.py" "$OUT/"
if [ "$PEER_GAP" != deck ]; then
  # Same initial gap as our scene (DemSettings::initial_gap_m), so that both codes simulate
  # the same approach before the first contact.
  sed -i "s/^GAP0 = .*/GAP0 = $PEER_GAP   # set by liggghts-compare.sh/" "$OUT/gen_scene.py"
fi
(cd "$OUT" && python3 gen_scene.py > gen_scene.out)
if [ -n "$PEER_ROLLING" ]; then
  # LIGGGHTS 3.8's rolling friction (elastic-plastic spring-dashpot, epsd2) on every contact
  sed -i -e 's/^\(pair_style gran model hertz tangential history cohesion sjkr\)$/\1 rolling_friction epsd2/' \
    -e 's/^\(fix wall all wall\/gran model hertz tangential history cohesion sjkr\) primitive/\1 rolling_friction epsd2 primitive/' \
    -e "s/^\\(fix m5 .*\\)\$/\\1\\nfix m6 all property\\/global coefficientRollingFriction peratomtypepair 2 $PEER_ROLLING $PEER_ROLLING $PEER_ROLLING $PEER_ROLLING/" \
    "$OUT/in.agglo"
  grep -q coefficientRollingFriction "$OUT/in.agglo" && grep -q 'sjkr rolling_friction epsd2$' "$OUT/in.agglo" \
    || { echo "could not add rolling friction to the deck (its pair_style / fix m5 lines changed?)" >&2; exit 1; }
fi

export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$REPO/target}"
(cd "$REPO" && cargo build --release --bin wallimpact-dem >&2)
OURS="$CARGO_TARGET_DIR/release/wallimpact-dem"
export OMP_NUM_THREADS=1
unset WALLIMPACT_DEM_DEV || true

{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "host: $(nproc --all) x $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
  dpkg-query -W -f='${Package} ${Version}\n' liggghts libliggghts3 2>/dev/null || true
  echo "ours: $(cd "$REPO" && git rev-parse --short HEAD)$(cd "$REPO" && git diff --quiet HEAD -- src || echo '+dirty')"
  echo "peer gap: $PEER_GAP, LIGGGHTS dt: $LIG_DT, reps: $REPS, speeds: $SPEEDS, our readings: ${READINGS:-default (0,1,2,5 us)}"
  echo "our extra options: ${OUR_ARGS:-none}; peer rolling friction: ${PEER_ROLLING:-none}"
} > "$OUT/versions.txt"

now() { date +%s.%N; }
for r in $(seq 1 "$REPS"); do
  for v in $SPEEDS; do
    tag="v${v}_r$r"
    load=$(cut -d' ' -f1 /proc/loadavg)
    t0=$(now)
    "$OURS" run --preset table1 --speed "$v" --angle-deg 45 --spin-y 0 --wall elastic ${READINGS:+--readings-us "$READINGS"} $OUR_ARGS --json > "$OUT/ours.$tag.json"
    t1=$(now)
    echo "{\"process_s\": $(awk "BEGIN{printf \"%.6f\", $t1 - $t0}"), \"load1\": $load}" > "$OUT/ours.$tag.time"
    tsim=$(python3 -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['simulated_time_s']))" "$OUT/ours.$tag.json")
    load=$(cut -d' ' -f1 /proc/loadavg)
    t0=$(now)
    (cd "$OUT" && liggghts -in in.agglo -var v "$v" -var tsim "$tsim" -var dt "$LIG_DT" -var tag "$tag" \
      -var odir "$OUT" -log "$OUT/log.lig.$tag" > "$OUT/screen.lig.$tag")
    t1=$(now)
    echo "{\"process_s\": $(awk "BEGIN{printf \"%.6f\", $t1 - $t0}"), \"load1\": $load}" > "$OUT/lig.$tag.time"
    echo "rep $r v $v done (tsim $tsim s)" >&2
  done
done
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$OUT/versions.txt"
python3 "$HERE/liggghts_compare_table.py" "$OUT" | tee "$OUT/summary.md"
echo "raw outputs in $OUT" >&2
