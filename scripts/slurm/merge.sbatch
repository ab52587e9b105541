#!/bin/bash
# Joins the N shard journals of a sweep run by sweep-array.sbatch into the table
# (`wallimpact-dem merge`). Submit it after the array, e.g.
#   WALLIMPACT_OUT=$PWD/table.json WALLIMPACT_SHARDS=16 \
#     sbatch --dependency=afterok:<array job id> scripts/slurm/merge.sbatch
# (scripts/slurm/submit.sh does both). Environment:
#   WALLIMPACT_OUT     the table to write (required); the journals are OUT.shard-K-of-N.journal.jsonl
#   WALLIMPACT_SHARDS  N, the shard count (required)
#   WALLIMPACT_CSV     also write the table as CSV there (optional)
#   WALLIMPACT_DEM     the wallimpact-dem binary (default: wallimpact-dem on PATH)
# A missing journal is named (resubmit that array task); merge itself refuses journals of
# different sweeps and names missing impacts.
#SBATCH --job-name=wallimpact-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:15:00
#SBATCH --output=wallimpact-merge-%j.out
set -euo pipefail

die() { echo "merge.sbatch: $*" >&2; exit 2; }

out=${WALLIMPACT_OUT:-}
n=${WALLIMPACT_SHARDS:-}
[ -n "$out" ] || die "set WALLIMPACT_OUT to the output table"
[[ $n =~ ^[1-9][0-9]*$ ]] || die "set WALLIMPACT_SHARDS to the shard count (got '$n')"
bin=${WALLIMPACT_DEM:-wallimpact-dem}

journals=()
missing=()
for ((k = 1; k <= n; k++)); do
  j="$out.shard-$k-of-$n.journal.jsonl"
  # `--shard 1/1` is the whole sweep: its journal is OUT.journal.jsonl (and it wrote the table)
  [ "$n" != 1 ] || j="$out.journal.jsonl"
  if [ -f "$j" ]; then journals+=("$j"); else missing+=("$k"); fi
done
[ ${#missing[@]} -eq 0 ] || die "no journal for shard(s) ${missing[*]} of $n (expected $out.shard-K-of-$n.journal.jsonl); resubmit those array tasks"

csv=()
[ -z "${WALLIMPACT_CSV:-}" ] || csv=(--csv "$WALLIMPACT_CSV")
echo "merging $n journals into $out"
"$bin" merge --out "$out" "${csv[@]}" "${journals[@]}"
