#!/bin/bash
# A study over MPI ranks: one rank per node, each with every core of its node as threads.
# Rank 0 writes OUT (samples.csv, synced at most a second apart; study.json and basin.csv
# at the end) and evaluates samples too; the others evaluate the blocks it hands out.
#
#   sbatch --nodes=64 studies/slurm/mpi.sbatch spin_map out/spin_map
#
# Sizing (docs/studies.md, "Across machines"; reports/studies.md has a worked estimate).
# With P = nodes x cores evaluating and t seconds of one core per sample (study.json of a
# small run: threads / samples_per_second), evaluating takes about samples * t / P; add
# some seconds for mpirun's start and, at the end, rank 0 alone reading back, sorting and
# counting samples.csv (about 250 bytes a sample; some 40 s for 10^7 samples). Rank 0's
# bookkeeping is about 2.5 us per sample, so one rank 0 keeps up with about 4*10^5 samples
# per second (P / t): at t = 17 ms, some 7000 cores. The maps of a large study take minutes
# on rank 0 while every other node waits: this script leaves them out (--no-plot); draw
# them afterwards in a one-core job: softpinch study STUDY [the same --set] --out OUT --plot-only
# If a rank dies (a node fails, the time limit), the job ends; submitting the same script
# again continues from rank 0's samples.csv, redoing at most the samples that were in
# flight. Results are the same bits as on a laptop, whatever the node count.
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
  softpinch study "$study" "$@" --threads "$threads" --quiet --no-plot --out "$out"
