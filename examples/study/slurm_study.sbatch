#!/bin/bash
# A cluster: the cases of a study as a Slurm job array, one `ase run` per array task
# (docs/scale-out.md). Generate first, on the login node:
#
#   mkdir -p study/cases study/results study/logs
#   ase_study generate base.json study.json study
#   sbatch --array=1-$(wc -l < study/cases.txt)%64 examples/study/slurm_study.sbatch study
#
# (%64: at most 64 tasks at a time), and merge when the array has finished, e.g. with a
# dependent job:  sbatch --dependency=afterany:<array job id> --wrap "ase_study merge study"
#SBATCH --job-name=ase-study
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=%x-%A_%a.out
set -u
dir=${1:?usage: sbatch --array=1-N slurm_study.sbatch DIR}
ASE=${ASE:-ase}
model=$(sed -n "${SLURM_ARRAY_TASK_ID}p" "$dir/cases.txt")
id=$(basename "$model" .json)
"$ASE" run "$model" -o "$dir/results/$id.json" --quiet --threads "${SLURM_CPUS_PER_TASK:-1}" \
  2>"$dir/logs/$id.log"
rc=$?
echo "$rc" >"$dir/results/$id.rc"
exit "$rc"
