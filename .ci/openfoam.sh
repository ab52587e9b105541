#!/bin/bash
# CI step for the OpenFOAM example (issue 5). As root on Debian 12, from a
# fresh clone, with no network but the Debian and crates registries:
# installs Debian's OpenFOAM v1912 and the build tools, fetches the matching
# source tree (headers + wmake), builds libwallimpact and the adapter, runs the
# case serial and with mpirun -np 2 and checks the totals (check.py).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
export DEBIAN_FRONTEND=noninteractive
start=$SECONDS

need=()
for c in icoUncoupledKinematicParcelFoam mpirun g++ make dpkg-source python3; do
    command -v "$c" >/dev/null || need+=("$c")
done
if [ ${#need[@]} -gt 0 ]; then
    echo "openfoam.sh: installing (missing: ${need[*]})"
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends openfoam g++ make dpkg-dev python3 >/dev/null
fi
echo "openfoam.sh: packages ready after $((SECONDS - start)) s"

"$repo/openfoam-example/fetch-openfoam-source.sh"
echo "openfoam.sh: source ready after $((SECONDS - start)) s"

(cd "$repo" && cargo build --release --lib)
python3 "$repo/openfoam-example/check.py"
echo "openfoam.sh: done in $((SECONDS - start)) s"
