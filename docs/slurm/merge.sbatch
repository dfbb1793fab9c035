#!/usr/bin/env bash
# Joins the shard folders of docs/slurm/suite.sbatch into $OUT, which then
# holds what one machine would have written (summary.json, summary.md,
# forecasts.parquet, tracks.parquet, scenarios/, recording.rrd with --rrd).
# Queue it after the array: sbatch --dependency=afterok:<array job id> ...
# A missing, doubled or foreign shard fails the job with a message naming it.
#SBATCH --job-name=trafficloop-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=01:00:00
#SBATCH --output=trafficloop-merge-%j.log
set -euo pipefail
: "${OUT:?set OUT to the output folder of the array job}"
TRAFFICLOOP=${TRAFFICLOOP:-trafficloop}
exec "$TRAFFICLOOP" merge --overwrite "$OUT" "$OUT"/shards/*
