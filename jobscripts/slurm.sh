#!/bin/bash
# Run one depsim scene on N MPI ranks under SLURM.
#
#   sbatch --ntasks=8 jobscripts/slurm.sh inputs/paper/2c.toml [WORK_DIR]
#
# depsim decomposes the grid into slabs of whole columns, one slab per rank: use at most
# (cells in x) / 5 ranks. Results do not depend on the rank count (bitwise), so pick it for
# speed only. One rank per core; depsim does not use threads.
#
#SBATCH --job-name=depsim
#SBATCH --ntasks=4                 # MPI ranks (override on the sbatch command line)
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=depsim-%j.log
# #SBATCH --partition=...          # site specific
# #SBATCH --account=...            # site specific

set -euo pipefail

SCENE=${1:?usage: sbatch jobscripts/slurm.sh SCENE.toml [WORK_DIR]}

# --- Software environment -------------------------------------------------------------
# Load the MPI and the *parallel* HDF5 that depsim was built against (module names are site
# specific; the HDF5 build must have --enable-parallel, i.e. H5_HAVE_PARALLEL):
# module load openmpi/4.1 hdf5-parallel/1.10
#
# Building on the cluster (once, on a login node, with the same modules loaded):
#   export HDF5_DIR=$(dirname "$(dirname "$(command -v h5pcc)")")   # prefix of parallel HDF5
#   export MPICC=mpicc             # the MPI compiler wrapper rsmpi probes for flags
#   cargo build --release
# HDF5_DIR in the environment overrides the Debian default in .cargo/config.toml.

# One thread per rank: no library underneath should start its own thread pool.
export OMP_NUM_THREADS=1
export OPENBLAS_NUM_THREADS=1
export RAYON_NUM_THREADS=1

# --- Output on the parallel file system ------------------------------------------------
# All ranks write each HDF5 snapshot collectively into one file: put the output directory on
# the parallel file system (Lustre/GPFS scratch), not on $HOME or node-local /tmp, which the
# other nodes cannot see.
# The scene's `[output] directory` is taken relative to the working directory, so the job
# runs in a directory on scratch: a relative `directory = "out/2c"` lands in $WORK/out/2c.
WORK=${2:-${SCRATCH:-$PWD}/depsim/$(basename "${SCENE%.toml}")-${SLURM_JOB_ID:-local}}
SCENE=$(realpath "$SCENE")
# SLURM runs a copy of this script from its spool directory: find the binary from the
# directory the job was submitted from (the repository root).
DEPSIM=${DEPSIM:-$(realpath "${SLURM_SUBMIT_DIR:-$PWD}/target/release/depsim")}
mkdir -p "$WORK"
# Lustre: stripe the working directory before output appears in it (new files and
# subdirectories inherit its striping), so each snapshot is spread over several storage
# targets. A 1024^2 field is 8 MiB; 4 stripes of 4 MiB suit snapshots of tens of MiB.
if command -v lfs >/dev/null 2>&1; then
    lfs setstripe --stripe-count 4 --stripe-size 4M "$WORK" || true
fi
cd "$WORK"
# HDF5 raw data goes through MPI-IO collective buffering by default (right for Lustre/GPFS);
# on a single node with a local disk, independent writes are faster:
# export DEPSIM_HDF5_TRANSFER=independent
# ROMIO (MPI-IO inside OpenMPI/MPICH) collective buffering is on by default for collective
# writes; with many ranks per node, one aggregator per node is usually best:
# export ROMIO_HINTS=$PWD/romio_hints    # file with e.g. "cb_nodes 4"

# srun starts one depsim per task with SLURM's PMI; `mpirun -n $SLURM_NTASKS` works as well
# with an MPI built with SLURM support.
# To continue a run from its newest checkpoint: RESTART=path/to/output/dir sbatch ...
srun --ntasks="$SLURM_NTASKS" --cpu-bind=cores \
    "$DEPSIM" run "$SCENE" ${RESTART:+--restart "$RESTART"}

echo "output under $WORK (open OUTPUT_DIR/fields.xmf in ParaView)"
