#!/usr/bin/env bash
# An example SLURM job array for a hierarchical map split across a cluster's nodes:
#   uwsfm map --workspace WS --emit-jobs            # on a login node: clusters + WS/clusters/config.json
#   sbatch --array=0-N scripts/slurm_local_sfm.sh WS # one task per job folder (N: the last NNNN)
#   uwsfm map --workspace WS --collect               # once the array is done (afterok dependency)
# WS must be on the shared file system. A task that fails leaves no report.json in its folder:
# --collect runs that job again itself, and hands it to the weak-area step if it fails again.
#SBATCH --job-name=uwsfm-local-sfm
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=02:00:00
set -euo pipefail
workspace=${1:?usage: sbatch --array=0-N $0 WORKSPACE}
job=$(printf '%s/clusters/%04d' "$workspace" "${SLURM_ARRAY_TASK_ID:?run me as a SLURM array task}")
exec "${UWSFM_BIN:-uwsfm}" --threads "${SLURM_CPUS_PER_TASK:-1}" local-sfm --job "$job"
