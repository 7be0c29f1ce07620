#!/bin/bash
# Chain assembly of 1024 particles on a cluster, under SLURM.
#
#   sbatch scripts/jobscript_1024.sh [WORK_DIR]          (from the repository root)
#
# The scene comes from the generator of inputs/examples/chains_256.toml with 1024 particles:
# `examples/chain_suspension.rs` at seed 1, END 3 s gives 1024 circles (radius 3 and 4.5 µm)
# and 6 x 3 µm ellipses, 1/8 of them more conductive than the fluid, in a 614.4 µm box of
# 768 x 768 cells of 0.8 µm (the 256-particle scene's density, cell and field E0 = 1 V/150 µm).
#
# Ranks: depsim cuts the grid into slabs of whole columns; each rank needs at least 5 of the
# 768 columns (at most 153 ranks). 16 ranks own 48 columns each. Results are bitwise the same
# for any rank count, so choose it for speed only.
#
# Expected cost, from this scene run to t = 1 s on 2 ranks of a 2-core machine (docs/performance.md,
# "The 1024-particle chain assembly", hand-run 2026-12-22):
#   memory  measured 240 MiB per rank on 2 ranks (peak RSS; `depsim check --ranks 2` estimates
#           277 MiB); ≈ 591 bytes per owned cell + ≈ 33 MiB per rank + the particles' share:
#           591 B × 768² / 16 + 33 MiB ≈ 55 MiB per rank at 16 ranks;
#   time    79 coupled evaluations for the first second, 5.9 CPU-seconds per rank per evaluation
#           on 2 ranks: about 240 evaluations to 3 s, ≈ 2 800 CPU-seconds ≈ 47 core-minutes,
#           3–6 minutes on 16 ranks at an assumed 35–75% parallel efficiency. The limit below
#           leaves a factor of 10 on the slower figure.
#
#SBATCH --job-name=depsim-chains-1024
#SBATCH --ntasks=16
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=512M
#SBATCH --time=01:00:00
#SBATCH --output=depsim-chains-1024-%j.log
# #SBATCH --partition=...          # site specific
# #SBATCH --account=...            # site specific

set -euo pipefail

# Load the MPI and the parallel HDF5 depsim was built against (site specific names), e.g.
# module load openmpi/4.1 hdf5-parallel/1.10
# Build once on a login node with the same modules (jobscripts/slurm.sh explains HDF5_DIR):
#   cargo build --release --bin depsim --example chain_suspension
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 RAYON_NUM_THREADS=1

REPO=$(realpath "${SLURM_SUBMIT_DIR:-$PWD}")
DEPSIM=${DEPSIM:-$REPO/target/release/depsim}
GENERATE=${GENERATE:-$REPO/target/release/examples/chain_suspension}
WORK=${1:-${SCRATCH:-$PWD}/depsim/chains_1024-${SLURM_JOB_ID:-local}}
mkdir -p "$WORK"
if command -v lfs >/dev/null 2>&1; then
    # HDF5 snapshots of 768² fields are ≈ 24 MiB each: stripe them over a few targets.
    lfs setstripe --stripe-count 4 --stripe-size 4M "$WORK" || true
fi
cd "$WORK"

# The scene (deterministic: seed 1 always gives the same file). Its output goes to
# out/chains_1024 under $WORK: trajectories.csv, fields_*.h5 + fields.xmf, snapshot PNGs,
# checkpoints every 0.5 s.
"$GENERATE" chains_1024.toml 1 1024 3
"$DEPSIM" check chains_1024.toml --ranks "$SLURM_NTASKS"

# To continue from the newest checkpoint after a time-out: RESTART=1 sbatch ... (same WORK).
srun --ntasks="$SLURM_NTASKS" --cpu-bind=cores \
    "$DEPSIM" run chains_1024.toml ${RESTART:+--restart out/chains_1024}

# How far chains formed (fraction of particles bonded along the field, against across it):
#   $REPO/target/release/examples/chain_measure chains_1024.toml out/chains_1024/trajectories.csv 2
echo "output under $WORK/out/chains_1024 (fields.xmf opens in ParaView)"
