#!/usr/bin/env bash
# Submits a sharded `wallimpact-dem sweep` to SLURM: the shard array (sweep-array.sbatch),
# then the merge (merge.sbatch) with --dependency=afterok:<array job id>. Prints both job ids.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: scripts/slurm/submit.sh [OPTIONS] --out TABLE.json [--] [SWEEP OPTIONS...]

Submits a SLURM job array whose task K runs `wallimpact-dem sweep SWEEP OPTIONS --shard K/N`
into the journal TABLE.json.shard-K-of-N.journal.jsonl, and a merge job that runs after the
whole array succeeded and writes TABLE.json. Prints ARRAY_JOB_ID=<id> and MERGE_JOB_ID=<id>.

Options (each has an environment variable; the option wins):
  --out FILE          WALLIMPACT_OUT       table the merge writes (required); journals beside it
  --csv FILE          WALLIMPACT_CSV       also write the table as CSV
  --shards N          WALLIMPACT_SHARDS    shard count = array size [16]
  --tasks LIST        WALLIMPACT_TASKS     submit only these array tasks, e.g. 3,7 (resubmit
                                           killed shards: they resume their journals) [1-N]
  --cpus-per-task C   WALLIMPACT_CPUS      cores per shard task = sweep --threads [8]
  --time T            WALLIMPACT_TIME      time limit per shard task [01:00:00]
  --bin PATH          WALLIMPACT_DEM       wallimpact-dem binary [on PATH, else this checkout's
                                           target/release/wallimpact-dem]
  --logs DIR          WALLIMPACT_LOGS      directory of the job output files [logs]
  --job-name NAME     WALLIMPACT_JOB_NAME  [wallimpact-<table name>]; the merge is NAME-merge
  -h, --help          this text

SWEEP OPTIONS go to every shard unchanged (see `wallimpact-dem sweep --help`), e.g.
  --preset table1 --wall elastic --seeds 1,2 --carrier-diameter-um 80,100,120
except --out, --journal, --shard, --threads and --quiet, which the scripts set.
Other sbatch options through sbatch's own variables, e.g. SBATCH_PARTITION, SBATCH_ACCOUNT,
SBATCH_QOS. Paths (binary, table, logs) must be visible on the compute nodes.

Example:
  scripts/slurm/submit.sh --shards 16 --cpus-per-task 8 --out tables/table1-elastic.json \
      -- --preset table1 --wall elastic --seeds 1,2
EOF
}

die() { echo "submit.sh: $*" >&2; exit 2; }

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
out=${WALLIMPACT_OUT:-}
csv=${WALLIMPACT_CSV:-}
shards=${WALLIMPACT_SHARDS:-16}
tasks=${WALLIMPACT_TASKS:-}
cpus=${WALLIMPACT_CPUS:-8}
time_limit=${WALLIMPACT_TIME:-01:00:00}
bin=${WALLIMPACT_DEM:-}
logs=${WALLIMPACT_LOGS:-logs}
name=${WALLIMPACT_JOB_NAME:-}

need() { [ $# -ge 2 ] || die "$1 needs a value (--help)"; }
while [ $# -gt 0 ]; do
  case $1 in
    -h | --help) usage; exit 0 ;;
    --out) need "$@"; out=$2; shift 2 ;;
    --csv) need "$@"; csv=$2; shift 2 ;;
    --shards) need "$@"; shards=$2; shift 2 ;;
    --tasks) need "$@"; tasks=$2; shift 2 ;;
    --cpus-per-task) need "$@"; cpus=$2; shift 2 ;;
    --time) need "$@"; time_limit=$2; shift 2 ;;
    --bin) need "$@"; bin=$2; shift 2 ;;
    --logs) need "$@"; logs=$2; shift 2 ;;
    --job-name) need "$@"; name=$2; shift 2 ;;
    --) shift; break ;;
    *) break ;; # the first sweep option
  esac
done

[ -n "$out" ] || { usage >&2; die "--out is required"; }
[[ $shards =~ ^[1-9][0-9]*$ ]] || die "--shards must be a positive integer (got '$shards')"
[[ $cpus =~ ^[1-9][0-9]*$ ]] || die "--cpus-per-task must be a positive integer (got '$cpus')"
for a in "$@"; do
  case $a in
    --out | --out=* | --journal | --journal=* | --shard | --shard=* | --threads | --threads=* | --quiet)
      die "sweep option $a is set by the scripts (use --out, --shards, --cpus-per-task here)" ;;
  esac
done
command -v sbatch >/dev/null || die "sbatch not found (is this a SLURM login node?)"

if [ -z "$bin" ]; then
  bin=$(command -v wallimpact-dem || echo "$here/../../target/release/wallimpact-dem")
fi
[ -x "$bin" ] || die "wallimpact-dem binary '$bin' is not executable (--bin, WALLIMPACT_DEM, or cargo build --release)"
# Absolute paths: the jobs run from a spool copy of the script.
bin=$(realpath -- "$bin")
out=$(realpath -m -- "$out")
[ -z "$csv" ] || csv=$(realpath -m -- "$csv")
logs=$(realpath -m -- "$logs")
mkdir -p -- "$(dirname -- "$out")" "$logs"
[ -n "$name" ] || name="wallimpact-$(basename -- "$out" .json)"
[ -n "$tasks" ] || tasks="1-$shards"

export WALLIMPACT_DEM=$bin WALLIMPACT_OUT=$out WALLIMPACT_SHARDS=$shards WALLIMPACT_CSV=$csv

job_id() { local r; r=$("$@") || exit 1; echo "${r%%;*}"; } # --parsable: "id[;cluster]"
array_id=$(job_id sbatch --parsable --export=ALL --job-name="$name" --array="$tasks" \
  --ntasks=1 --cpus-per-task="$cpus" --time="$time_limit" --output="$logs/%x-%A_%a.out" \
  "$here/sweep-array.sbatch" "$@")
merge_id=$(job_id sbatch --parsable --export=ALL --job-name="$name-merge" \
  --dependency=afterok:"$array_id" --output="$logs/%x-%j.out" "$here/merge.sbatch")
echo "ARRAY_JOB_ID=$array_id"
echo "MERGE_JOB_ID=$merge_id"
echo "submit.sh: shards $tasks of $shards of $out (array $array_id), merge $merge_id after it; logs in $logs" >&2
