#!/bin/bash
# One `wallimpact-dem sweep` split over a SLURM job array: array task K runs shard K/N (every
# N-th impact) with SLURM_CPUS_PER_TASK threads into its own journal beside the table,
# OUT.shard-K-of-N.journal.jsonl. A task resubmitted with the same arguments resumes that
# journal (nothing that finished runs again). merge.sbatch then joins the N journals.
#
# Usage (scripts/slurm/submit.sh does this and submits the merge after it):
#   WALLIMPACT_OUT=$PWD/table.json WALLIMPACT_SHARDS=16 \
#     sbatch --array=1-16 --cpus-per-task=8 scripts/slurm/sweep-array.sbatch [SWEEP OPTIONS...]
# Environment (sbatch passes the submitting shell's environment to the job):
#   WALLIMPACT_OUT     the table the merge writes (required); the journals are named after it
#   WALLIMPACT_SHARDS  N, the shard count (default: the array's size when the array is 1-N;
#                      required when resubmitting some tasks only, e.g. --array=3,7)
#   WALLIMPACT_DEM     the wallimpact-dem binary (default: wallimpact-dem on PATH); it and
#                      WALLIMPACT_OUT must be paths the compute nodes see
# SWEEP OPTIONS: any `wallimpact-dem sweep` options (grid, preset, wall, seeds, and options
# added later, e.g. --carrier-diameter-um LIST), passed through unchanged; the script owns
# --out, --journal, --shard, --threads and --quiet.
#SBATCH --job-name=wallimpact-sweep
#SBATCH --array=1-4
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
#SBATCH --output=wallimpact-sweep-%A_%a.out
set -euo pipefail

die() { echo "sweep-array.sbatch: $*" >&2; exit 2; }

[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || die "not a SLURM array task (submit with sbatch --array=1-N, or use submit.sh)"
out=${WALLIMPACT_OUT:-}
[ -n "$out" ] || die "set WALLIMPACT_OUT to the output table (the journals are named after it)"
n=${WALLIMPACT_SHARDS:-}
if [ -z "$n" ]; then
  # The array's size is N only for a whole 1-N array; a partial resubmission would run the
  # wrong shards, so it must name N.
  if [ "${SLURM_ARRAY_TASK_MIN:-}" = 1 ] && [ "${SLURM_ARRAY_TASK_COUNT:-}" = "${SLURM_ARRAY_TASK_MAX:-}" ]; then
    n=$SLURM_ARRAY_TASK_MAX
  else
    die "set WALLIMPACT_SHARDS (the array ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} is not 1-N)"
  fi
fi
for a in "$@"; do
  case $a in
    --out | --out=* | --journal | --journal=* | --shard | --shard=* | --threads | --threads=* | --quiet)
      die "$a is set by the script (out: WALLIMPACT_OUT, shard: the array task, threads: --cpus-per-task)" ;;
  esac
done
bin=${WALLIMPACT_DEM:-wallimpact-dem}
threads=${SLURM_CPUS_PER_TASK:-1}

echo "shard $SLURM_ARRAY_TASK_ID/$n of $out on $(hostname) with $threads threads: $bin sweep $*"
# srun does not read SLURM_CPUS_PER_TASK in every version (22.05 does not): pass it.
srun --ntasks=1 --cpus-per-task="$threads" \
  "$bin" sweep "$@" --out "$out" --shard "$SLURM_ARRAY_TASK_ID/$n" --threads "$threads" --quiet
