#!/bin/bash
# A study as a Slurm job array: task I of N runs shard I/N (the samples i with
# i mod N = I - 1) into a folder of its own; a second job, started once every task has
# ended well, merges the shards (checked: one design, every sample once) and draws the maps.
#
#   sbatch --array=1-16 studies/slurm/array.sbatch spin_map out/spin_map
#
# then, with the array's job id:
#
#   sbatch --dependency=afterok:JOBID studies/slurm/merge.sbatch spin_map out/spin_map 16
#
# Sizing. Each task is one process on one node with --cpus-per-task threads (softpinch's
# --threads; its results do not depend on them). Wall time of a task is about
#   samples / N / cpus-per-task * (seconds per sample) * 1.1
# where a dry run gives the sample count (softpinch study FILE --dry-run) and one sample's
# cost is measured with `softpinch study FILE --sample I` (or from study.json's
# samples_per_second of a small run: seconds per sample = threads / samples_per_second).
# Give --time some 30 % more; a task stopped by its time limit keeps every finished sample
# (synced at most a second apart) and continues where it stopped when submitted again with
# the same index (sbatch --array=I ...). Prefer many tasks of a node each over few long
# ones: a task that fails costs only its own shard, and the scheduler fits short jobs sooner.
# Samples are dealt out round-robin, so every shard gets its share of cheap and costly
# regions of the design.
#
#SBATCH --job-name=softpinch-study
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=32
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
study=${1:?usage: sbatch --array=1-N array.sbatch STUDY OUT_PREFIX [--set NAME=VALUE ...]}
prefix=${2:?usage: sbatch --array=1-N array.sbatch STUDY OUT_PREFIX [--set NAME=VALUE ...]}
shift 2
count=${SLURM_ARRAY_TASK_COUNT:?run as a job array (sbatch --array=1-N)}
index=${SLURM_ARRAY_TASK_ID}
# An array written --array=0-(N-1) is shifted to 1..N.
if [ "${SLURM_ARRAY_TASK_MIN:-1}" = 0 ]; then index=$((index + 1)); fi
# --threads as Slurm gave them; --quiet: progress lines every 10 s would fill the log.
exec softpinch study "$study" "$@" --shard "${index}/${count}" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --no-plot --quiet --out "${prefix}.shard${index}"
