#!/usr/bin/env bash
# Merge the shards of a campaign into tables and plots (run after every shard succeeded).
#
#   sbatch --dependency=afterok:<array job id> scripts/merge.sbatch
#
# Environment: GENERATOR, CAMPAIGN_OUT as in campaign.sbatch; MERGE_OUT (default $CAMPAIGN_OUT/merged).
#SBATCH --job-name=derail-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:20:00
#SBATCH --output=derail-merge-%j.log
set -euo pipefail
GENERATOR=${GENERATOR:-target/release/generator}
CAMPAIGN_OUT=${CAMPAIGN_OUT:-campaign-out}
MERGE_OUT=${MERGE_OUT:-$CAMPAIGN_OUT/merged}
exec "$GENERATOR" campaign merge --out "$MERGE_OUT" "$CAMPAIGN_OUT"/shard-*
