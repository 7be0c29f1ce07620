#!/bin/bash
# Run one depsim scene on N MPI ranks under PBS Pro / Torque.
#
#   qsub -v SCENE=inputs/paper/2c.toml[,WORK=/scratch/me/run2c] jobscripts/pbs.sh
#
# depsim decomposes the grid into slabs of whole columns, one slab per rank: use at most
# (cells in x) / 5 ranks. Results do not depend on the rank count (bitwise), so pick it for
# speed only. One rank per core; depsim does not use threads.
#
#PBS -N depsim
#PBS -l select=1:ncpus=4:mpiprocs=4     # 4 MPI ranks on one node (PBS Pro syntax)
# #PBS -l nodes=1:ppn=4                 # Torque syntax instead
#PBS -l walltime=02:00:00
#PBS -j oe
# #PBS -q ...                           # site specific
# #PBS -A ...                           # site specific

set -euo pipefail
cd "${PBS_O_WORKDIR:-$PWD}"

SCENE=${SCENE:?pass the scene: qsub -v SCENE=path/to/scene.toml jobscripts/pbs.sh}

# --- Software environment -------------------------------------------------------------
# Load the MPI and the *parallel* HDF5 that depsim was built against (site specific names;
# the HDF5 build must have --enable-parallel):
# module load openmpi/4.1 hdf5-parallel/1.10
#
# Building on the cluster (once, with the same modules loaded):
#   export HDF5_DIR=$(dirname "$(dirname "$(command -v h5pcc)")")   # prefix of parallel HDF5
#   export MPICC=mpicc             # the MPI compiler wrapper rsmpi probes for flags
#   cargo build --release
# HDF5_DIR in the environment overrides the Debian default in .cargo/config.toml.

# One thread per rank.
export OMP_NUM_THREADS=1
export OPENBLAS_NUM_THREADS=1
export RAYON_NUM_THREADS=1

# Number of ranks: one per line of the node file PBS wrote.
NP=$(wc -l < "${PBS_NODEFILE:?not inside a PBS job}")

# --- Output on the parallel file system ------------------------------------------------
# Every rank writes into the same HDF5 file: output must go to a file system all nodes share
# (Lustre/GPFS scratch), not node-local /tmp. The scene's `[output] directory` is taken
# relative to the working directory, so the job runs in a directory on scratch.
WORK=${WORK:-${SCRATCH:-$PWD}/depsim/$(basename "${SCENE%.toml}")-${PBS_JOBID:-local}}
SCENE=$(realpath "$SCENE")
DEPSIM=${DEPSIM:-$PWD/target/release/depsim}
mkdir -p "$WORK"
# Lustre: stripe the directory before output appears in it (files and subdirectories
# inherit the striping).
if command -v lfs >/dev/null 2>&1; then
    lfs setstripe --stripe-count 4 --stripe-size 4M "$WORK" || true
fi
cd "$WORK"

# HDF5 raw data goes through MPI-IO collective buffering by default (right for Lustre/GPFS);
# on a single node with a local disk, independent writes are faster:
# export DEPSIM_HDF5_TRANSFER=independent
# To continue from the newest checkpoint: qsub -v SCENE=...,RESTART=path/to/output/dir
mpirun -n "$NP" --hostfile "$PBS_NODEFILE" --bind-to core \
    "$DEPSIM" run "$SCENE" ${RESTART:+--restart "$RESTART"}

echo "output under $WORK (open OUTPUT_DIR/fields.xmf in ParaView)"
