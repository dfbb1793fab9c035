#!/usr/bin/env bash
# One shard of a trafficloop suite per Slurm array task.
#
#   SUITE=/shared/suites/big.toml OUT=/shared/runs/big PREDICTORS=dfrnn,lane-follow \
#     sbatch --array=0-99 docs/slurm/suite.sbatch
#
# or docs/slurm/submit.sh, which also queues the merge. The shard comes from
# the array (`--shard auto` reads SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT
# and SLURM_ARRAY_TASK_MIN, so --array=1-100 works as well as 0-99). Each
# task writes $OUT/shards/<shard>; --resume makes a requeued or restarted
# task keep the runs it had finished. OUT must be on storage every node sees.
#SBATCH --job-name=trafficloop-suite
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --output=trafficloop-%A_%a.log
set -euo pipefail
: "${SUITE:?set SUITE to the suite file (same path on every node)}"
: "${OUT:?set OUT to the output folder on shared storage}"
TRAFFICLOOP=${TRAFFICLOOP:-trafficloop}
shard=$(( SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0} ))
args=(run "$SUITE" --shard auto --resume -q --out "$OUT/shards/$shard" -j "${SLURM_CPUS_PER_TASK:-1}")
if [ -n "${PREDICTORS:-}" ]; then args+=(-p "$PREDICTORS"); fi
# Further flags (--rrd, --checkpoint FILE, ...), word-split on purpose.
# shellcheck disable=SC2206
args+=(${TRAFFICLOOP_ARGS:-})
exec "$TRAFFICLOOP" "${args[@]}"
