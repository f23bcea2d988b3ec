#!/bin/bash
# A study over MPI ranks: one rank per node, each with every core of its node as threads.
# Rank 0 writes OUT (samples.csv, synced at most a second apart; study.json, basin.csv and
# the maps at the end); the others evaluate the blocks of samples it hands out.
#
#   sbatch --nodes=64 studies/slurm/mpi.sbatch spin_map out/spin_map
#
# Sizing (docs/studies.md, "Across machines"; reports/studies.md has a worked estimate).
# With P = nodes x cores evaluating and t seconds per sample (on one core), the run takes
# about samples * t / P, plus the last blocks (a few samples per thread) and MPI's start
# (seconds). Rank 0's bookkeeping is some microseconds per sample: one rank 0 keeps up with
# P / t well beyond 10^5 samples per second, so at t = 20 ms some thousands of cores are
# fine. If a rank dies (a node fails, the time limit), the job ends; submitting the same
# script again continues from rank 0's samples.csv, redoing at most the samples that were
# in flight. Results are the same bits as on a laptop, whatever the node count.
#
# Binding: Open MPI binds each rank to one core when it starts one or two ranks, and
# softpinch's default --threads is the cores a rank may use, so give each rank its node's
# cores (--map-by ppr:1:node:PE=N, or --bind-to none) or it runs one thread.
#
#SBATCH --job-name=softpinch-study-mpi
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --exclusive
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%j.out
set -euo pipefail
study=${1:?usage: sbatch mpi.sbatch STUDY OUT [--set NAME=VALUE ...]}
out=${2:?usage: sbatch mpi.sbatch STUDY OUT [--set NAME=VALUE ...]}
shift 2
threads=${SLURM_CPUS_PER_TASK:-32}
# srun --mpi=pmix works as well where Slurm's PMIx plugin matches the Open MPI.
exec mpirun -n "${SLURM_NNODES}" --map-by "ppr:1:node:PE=${threads}" \
  softpinch study "$study" "$@" --threads "$threads" --quiet --out "$out"
