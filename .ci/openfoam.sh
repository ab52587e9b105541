#!/bin/bash
# CI step for the OpenFOAM example (issues 5, 12). As root on Debian 12, from
# a fresh clone, with no network but the Debian and crates registries:
# installs Debian's OpenFOAM v1912, the build tools and libscotch-dev (Debian's
# scotchDecomp is a stub; Allwmake builds the real one), fetches the matching
# source tree (headers + wmake), builds libwallimpact, the parcel library and
# icoUncoupledWallImpactParcelFoam and DPMWallImpactFoam (Allwmake, timed
# apart); the cases and their checks (check.py: serial, 2 and 4 ranks,
# restart; check_dpm.py: the transient case serial and on 2 ranks) run in
# cargo test (tests/openfoam_case.rs, tests/openfoam_dpm_case.rs).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
export DEBIAN_FRONTEND=noninteractive
start=$SECONDS

need=()
for c in icoUncoupledKinematicParcelFoam mpirun g++ make dpkg-source python3; do
    command -v "$c" >/dev/null || need+=("$c")
done
[ -f /usr/include/scotch/scotch.h ] || need+=(libscotch-dev)
if [ ${#need[@]} -gt 0 ]; then
    echo "openfoam.sh: installing (missing: ${need[*]})"
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends openfoam g++ make dpkg-dev python3 libscotch-dev >/dev/null
fi
echo "openfoam.sh: packages ready after $((SECONDS - start)) s"

"$repo/openfoam-example/fetch-openfoam-source.sh"
echo "openfoam.sh: source ready after $((SECONDS - start)) s"

(cd "$repo" && cargo build --release --lib)
build=$SECONDS
"$repo/openfoam-example/Allwmake"
echo "openfoam.sh: Allwmake (parcel library, solver, scotchDecomp) took $((SECONDS - build)) s"
# the cases and checks run again in cargo test (tests/openfoam_case.rs)
echo "openfoam.sh: done in $((SECONDS - start)) s"
