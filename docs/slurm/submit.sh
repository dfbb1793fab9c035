#!/usr/bin/env bash
# Queues a suite as a Slurm job array of N shards and its merge after it:
#   SUITE=/shared/suites/big.toml OUT=/shared/runs/big N=100 docs/slurm/submit.sh
# Exported variables (SUITE, OUT, PREDICTORS, TRAFFICLOOP, TRAFFICLOOP_ARGS)
# reach both jobs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
: "${SUITE:?}" "${OUT:?}" "${N:?set N to the number of shards}"
export SUITE OUT
array=$(sbatch --parsable --export=ALL --array="0-$((N - 1))" "$here/suite.sbatch")
sbatch --export=ALL --dependency="afterok:${array%%;*}" "$here/merge.sbatch"
