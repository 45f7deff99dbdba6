#!/bin/bash
#SBATCH --job-name=itersteer-sweep
#SBATCH --array=1-16
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
#SBATCH --output=slurm-%A_%a.out
# One shard of a sweep per array task. What to sweep comes from the
# environment, with these defaults (sbatch exports the submitter's):
#   WORLDS    worlds/                       files or directories
#   SEEDS     1..200
#   SETS      --set supervisor.replan_period=0.1,0.2
#   RESULTS   results                       shard-K/ per task
#   ITERSTEER itersteer                     the binary
# Merge when the array is done (exit codes: 3 = some run not as expected):
#   sbatch --dependency=afterany:<array job id> --wrap \
#     'itersteer merge results/shard-* --junit results/junit.xml --json results/all.json'
set -euo pipefail
# shellcheck disable=SC2086 # WORLDS and SETS are word lists.
"${ITERSTEER:-itersteer}" sweep ${WORLDS:-worlds/} --seeds "${SEEDS:-1..200}" \
    ${SETS:---set supervisor.replan_period=0.1,0.2} \
    --jobs "$SLURM_CPUS_PER_TASK" \
    --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" \
    --out "${RESULTS:-results}/shard-$SLURM_ARRAY_TASK_ID" --quiet
