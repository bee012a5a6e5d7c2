#!/usr/bin/env bash
# One shard of a fragility campaign per Slurm array task.
#
#   sbatch --array=0-(N-1) scripts/campaign.sbatch            (see scripts/submit-campaign.sh)
#
# Environment (all optional):
#   GENERATOR      path of the generator binary           (default: target/release/generator)
#   CAMPAIGN_OUT   folder that receives shard-K/ folders  (default: campaign-out)
#   CAMPAIGN_ARGS  extra arguments for `generator campaign run` (e.g. "--records ../shared/records/fema-p695-far-field")
#
# Each task writes its checkpoint, log and settings to $CAMPAIGN_OUT/shard-K/. A task that is
# killed or fails can be resubmitted alone (sbatch --array=K ...): it resumes from its
# checkpoint and the merge gives the same bytes.
#SBATCH --job-name=derail-shard
#SBATCH --cpus-per-task=2
#SBATCH --mem-per-cpu=1G
#SBATCH --time=02:00:00
#SBATCH --output=derail-shard-%A_%a.log
set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?run this script as a Slurm array job (sbatch --array=0-N)}"
GENERATOR=${GENERATOR:-target/release/generator}
CAMPAIGN_OUT=${CAMPAIGN_OUT:-campaign-out}
K=$SLURM_ARRAY_TASK_ID
N=${SLURM_ARRAY_TASK_COUNT:-1}
SHARD_DIR="$CAMPAIGN_OUT/shard-$K"
mkdir -p "$SHARD_DIR"

echo "shard $K/$N on $(hostname) with ${SLURM_CPUS_PER_TASK:-1} cpus"
# shellcheck disable=SC2086  # CAMPAIGN_ARGS is a list of words on purpose
exec "$GENERATOR" campaign run $CAMPAIGN_ARGS \
  --shard "$K/$N" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --no-progress \
  --out "$SHARD_DIR"
