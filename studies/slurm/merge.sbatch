#!/bin/bash
# Merges the N shards of array.sbatch into PREFIX: samples.csv (sorted), study.json,
# basin.csv and the maps, as one run of the whole study writes them. It refuses, naming
# them, shards that are missing, unfinished (it lists their missing samples: submit those
# array tasks again), or of another design. A few seconds per million samples, one core.
#
#   sbatch --dependency=afterok:JOBID studies/slurm/merge.sbatch STUDY PREFIX N
#
#SBATCH --job-name=softpinch-merge
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=slurm-%j-merge.out
set -euo pipefail
study=${1:?usage: sbatch merge.sbatch STUDY PREFIX N}
prefix=${2:?usage: sbatch merge.sbatch STUDY PREFIX N}
count=${3:?usage: sbatch merge.sbatch STUDY PREFIX N}
shards=()
for i in $(seq 1 "$count"); do shards+=("${prefix}.shard${i}"); done
# The shards' design.json names the study file they ran; --study gives it if it has moved.
exec softpinch study merge "${shards[@]}" --out "$prefix"
