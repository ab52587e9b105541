#!/bin/bash
# The runs behind the README's tables (not in CI): the full case's flow once
# (./Allrun), then the particle runs on that flow (-flowFrom) in copies under
# $1 (default: a fresh folder from mktemp -d): the shipped models (the flow's own
# run is the committed settings, the default table), the fines' sensitivity to
# the dispersion and the 4-rank run (closed form, as the README's rows), and
# the cost against standardWallInteraction (serial and 4 ranks). Each run:
# wall time and peak RSS (/usr/bin/time -v, the largest process), the
# solver's ExecutionTime and ClockTime, the dose.
#   usage: bench.sh [DIR]    (~10 min on 2 busy cores)
set -e
here=$(cd "${0%/*}" && pwd)
runs=${1:-$(mktemp -d -t wallimpact-ip-bench.XXXXXX)}
mkdir -p "$runs"; echo "bench.sh: runs in $runs"
export WALLIMPACT_EXAMPLE=$(cd "$here/.." && pwd)
run() {  # run <name> <Allrun args...>
    local name=$1; shift
    rm -rf "$runs/$name"; mkdir -p "$runs/$name"
    cp -r "$here/." "$runs/$name/"
    (cd "$runs/$name" && ./Allclean && /usr/bin/time -v ./Allrun "$@" > allrun.out 2> allrun.time) || {
        echo "$name: FAILED (see $runs/$name)"; return 1; }
    local log=$runs/$name/log.icoUncoupledFineReleaseFoam
    printf '%-14s %-40s wall %6.1f s  maxRSS %4d MB  %s  |  %s\n' "$name" "$*" \
        "$(awk -F': ' '/Elapsed/{n=split($2,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; print s}' "$runs/$name/allrun.time")" \
        "$(awk '/Maximum resident/{print int($NF/1024)}' "$runs/$name/allrun.time")" \
        "$(grep '^ExecutionTime' "$log" | tail -1)" \
        "$(grep 'fineDeposition: fines airborne' "$log" | tail -1 | sed 's/^ *//')"
}
export WALLIMPACT_SKIP_BUILD=${WALLIMPACT_SKIP_BUILD:-}
[ -n "$WALLIMPACT_SKIP_BUILD" ] || "$WALLIMPACT_EXAMPLE/Allwmake"
export WALLIMPACT_SKIP_BUILD=1
[ -f "$runs/flow/0/phi" ] || run flow
f=$runs/flow
run closedForm -flowFrom "$f" -model closedForm
run table -flowFrom "$f" -model table
run t2us -flowFrom "$f" -model t2us
run t25us -flowFrom "$f" -model t25us
run noDispersion -flowFrom "$f" -model closedForm -noDispersion
run np4 -flowFrom "$f" -model closedForm -np 4
run stock -flowFrom "$f" -stock
run stock-np4 -flowFrom "$f" -stock -np 4
