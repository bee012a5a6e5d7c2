#!/usr/bin/env bash
# Submit a sharded campaign and its merge to Slurm.
#
#   scripts/submit-campaign.sh N [extra generator campaign run arguments...]
#
# Prints the array job id and the merge job id. Build the binary first:
#   cargo build --release -p generator
set -euo pipefail
N=${1:?usage: submit-campaign.sh N [campaign args...]}
shift
export CAMPAIGN_ARGS="${CAMPAIGN_ARGS:-} $*"
here=$(cd "$(dirname "$0")" && pwd)
array=$(sbatch --parsable --array=0-$((N - 1)) "$here/campaign.sbatch")
merge=$(sbatch --parsable --dependency=afterok:"$array" "$here/merge.sbatch")
echo "array job $array ($N shards), merge job $merge"
