//! The harness shared by depsim's tests (`tests/`) and examples: the test scene and key edits
//! of scene text ([`scene`]), the `depsim` binary and the example programs run on 1 rank or
//! under `mpirun` ([`launch`]), commands bounded in time ([`bounded`]), and the comparison of
//! outputs ([`outputs`]).
//!
//! It knows nothing of depsim's types (it drives programs and reads files), so it has no
//! dependency on the depsim library.

pub mod bounded;
pub mod launch;
pub mod outputs;
pub mod scene;

pub use bounded::{kill_tree, output_within, wait_within, Bounded, HANG};
pub use launch::{
    depsim, depsim_bin, depsim_niced, depsim_stderr, depsim_stdout, example, mpirun, profile_dir,
    rank_pids, stdout_of,
};
pub use outputs::{copy_dir, dir_contents, same_h5, trajectory_rows};
pub use scene::{scratch, two_circles, with_keys, TWO_CIRCLES};
