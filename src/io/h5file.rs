//! One HDF5 file written collectively by all ranks through MPI-IO, created atomically.
//!
//! Parallel HDF5's calling rules (HDF5 "Collective Calling Requirements"): every call that
//! changes metadata — creating a group, dataset or attribute, writing an attribute, closing the
//! file — is made by all ranks with identical arguments. Raw data is written with a collective
//! transfer property list (or independent ones, see [`TRANSFER_VARIABLE`]); each rank selects the part it writes (a hyperslab, or nothing).
//! Replicated data (identical on every rank) is written by rank 0 alone inside the collective
//! call, so no two ranks write the same bytes.
//!
//! Atomicity: the file is created as `NAME.tmp`; [`ParallelFile::finish`] closes it, checks
//! that every rank succeeded, and rank 0 renames it to `NAME` (a rename within one directory
//! is atomic on POSIX file systems, Lustre and GPFS included). A failed or interrupted write
//! leaves at most a `.tmp` file, never a half-written file under the final name.
//!
//! Object modification times are not recorded (`obj_track_times = false`), so two files with
//! the same content differ only where their content differs.

use super::error::{Hdf5Context, OutputError};
use decomposition::Comm;
use hdf5::types::VarLenUnicode;
use hdf5::{Dataset, Group, H5Type, Location};
use hdf5_sys::h5d::H5Dwrite;
use hdf5_sys::h5p::{
    H5FD_mpio_xfer_t, H5Pclose, H5Pcreate, H5Pset_dxpl_mpio, H5P_CLS_DATASET_XFER,
};
use hdf5_sys::h5s::{
    H5S_seloper_t, H5Sclose, H5Screate_simple, H5Sselect_hyperslab, H5Sselect_none,
};
use std::path::{Path, PathBuf};

/// An HDF5 file open on every rank of `comm` (MPI-IO driver), under a temporary name.
pub struct ParallelFile<'c> {
    comm: &'c Comm,
    collective: bool,
    file: Option<hdf5::File>,
    tmp: PathBuf,
    path: PathBuf,
}

/// `path` with `.tmp` appended to its file name.
pub fn temporary_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

impl<'c> ParallelFile<'c> {
    /// Collectively creates `path.tmp` (truncating a stale one) on all ranks of `comm`.
    pub fn create(comm: &'c Comm, path: &Path) -> Result<Self, OutputError> {
        let collective = transfer_mode(comm)?;
        let tmp = temporary_path(path);
        let file = hdf5::File::with_options()
            .with_fapl(|p| p.mpio(comm.io_handle(), None))
            .with_fcpl(|p| p.obj_track_times(false))
            .create(&tmp)
            .ctx(|| format!("creating {}", tmp.display()));
        let file = comm.agree(file, || {
            OutputError::OtherRank(format!("creating {}", tmp.display()))
        })?;
        Ok(Self {
            comm,
            collective,
            file: Some(file),
            tmp,
            path: path.to_path_buf(),
        })
    }

    pub fn comm(&self) -> &Comm {
        self.comm
    }

    /// The final path (the file is renamed there by [`ParallelFile::finish`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The root group.
    pub fn root(&self) -> &Group {
        self.file.as_ref().expect("file is open until finish")
    }

    /// Creates group `name` under `parent` (collective).
    pub fn group(&self, parent: &Group, name: &str) -> Result<Group, OutputError> {
        parent
            .create_group_builder()
            .obj_track_times(false)
            .create(name)
            .ctx(|| format!("creating group {name} in {}", self.tmp.display()))
    }

    /// Creates an empty `f64`/`u64`/... dataset of `shape` (collective, contiguous layout).
    pub fn dataset<T: H5Type>(
        &self,
        parent: &Group,
        name: &str,
        shape: &[usize],
    ) -> Result<Dataset, OutputError> {
        parent
            .new_dataset::<T>()
            .shape(shape)
            .obj_track_times(false)
            .create(name)
            .ctx(|| {
                format!(
                    "creating dataset {name} {shape:?} in {}",
                    self.tmp.display()
                )
            })
    }

    /// Writes `buf` (row-major, `count` elements per axis) at offset `start` of `ds`, as one
    /// collective transfer; every rank calls this, with its own (possibly empty) block.
    pub fn write_block<T: H5Type>(
        &self,
        ds: &Dataset,
        start: &[usize],
        count: &[usize],
        buf: &[T],
    ) -> Result<(), OutputError> {
        let n: usize = count.iter().product();
        if buf.len() != n || start.len() != count.len() {
            return Err(OutputError::invalid(format!(
                "block of dataset {} holds {} values, its selection {count:?} needs {n}",
                ds.name(),
                buf.len()
            )));
        }
        let dtype = hdf5::Datatype::from_type::<T>().ctx(|| "building a memory type".into())?;
        let fspace = ds
            .space()
            .ctx(|| format!("opening the space of {}", ds.name()))?;
        let what = || format!("writing dataset {} of {}", ds.name(), self.tmp.display());
        let start: Vec<u64> = start.iter().map(|&s| s as u64).collect();
        let count: Vec<u64> = count.iter().map(|&c| c as u64).collect();
        let status = hdf5::sync::sync(|| unsafe {
            // The file space is our copy (H5Dget_space returns a new one): selecting is local.
            let fid = fspace.id();
            let mut rc = if n == 0 {
                H5Sselect_none(fid)
            } else {
                H5Sselect_hyperslab(
                    fid,
                    H5S_seloper_t::H5S_SELECT_SET,
                    start.as_ptr(),
                    std::ptr::null(),
                    count.as_ptr(),
                    std::ptr::null(),
                )
            };
            let mdims: Vec<u64> = if n == 0 { vec![1] } else { count.clone() };
            let mid = H5Screate_simple(mdims.len() as i32, mdims.as_ptr(), std::ptr::null());
            if n == 0 && mid >= 0 {
                rc = rc.min(H5Sselect_none(mid));
            }
            let dxpl = H5Pcreate(*H5P_CLS_DATASET_XFER);
            if dxpl >= 0 {
                let mode = if self.collective {
                    H5FD_mpio_xfer_t::H5FD_MPIO_COLLECTIVE
                } else {
                    H5FD_mpio_xfer_t::H5FD_MPIO_INDEPENDENT
                };
                rc = rc.min(H5Pset_dxpl_mpio(dxpl, mode));
            }
            // Every rank must enter H5Dwrite, or the others wait forever: write even after
            // a local failure above, with nothing selected.
            if rc < 0 || mid < 0 || dxpl < 0 {
                H5Sselect_none(fid);
            }
            let zero = [0.0f64; 1];
            let ptr = if n == 0 {
                zero.as_ptr().cast()
            } else {
                buf.as_ptr().cast()
            };
            let wrc = H5Dwrite(ds.id(), dtype.id(), mid.max(0), fid, dxpl.max(0), ptr);
            if mid >= 0 {
                H5Sclose(mid);
            }
            if dxpl >= 0 {
                H5Pclose(dxpl);
            }
            if mid < 0 || dxpl < 0 {
                -1
            } else {
                rc.min(wrc)
            }
        });
        let local = if status < 0 {
            Err(OutputError::Hdf5Call { context: what() })
        } else {
            Ok(())
        };
        self.comm.agree(local, || OutputError::OtherRank(what()))
    }

    /// A dataset holding `data` (identical on every rank), written by rank 0.
    pub fn replicated<T: H5Type>(
        &self,
        parent: &Group,
        name: &str,
        shape: &[usize],
        data: &[T],
    ) -> Result<Dataset, OutputError> {
        let ds = self.dataset::<T>(parent, name, shape)?;
        let zeros = vec![0; shape.len()];
        if self.comm.is_root() {
            self.write_block(&ds, &zeros, shape, data)?;
        } else {
            self.write_block::<T>(&ds, &zeros, &zeros, &[])?;
        }
        Ok(ds)
    }

    /// Finishes the file: closes it on every rank, then rank 0 renames `NAME.tmp` to `NAME`.
    /// On failure anywhere, no file appears under `NAME` and the `.tmp` file is removed.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        let file = self.file.take().expect("finish is called once");
        let closed = file
            .close()
            .ctx(|| format!("closing {}", self.tmp.display()));
        self.comm.agree(closed, || {
            OutputError::OtherRank(format!("closing {}", self.tmp.display()))
        })?;
        let renamed = if self.comm.is_root() {
            std::fs::rename(&self.tmp, &self.path)
                .map_err(|e| OutputError::io("rename the finished file to", &self.path, e))
        } else {
            Ok(())
        };
        self.comm.agree(renamed, || {
            OutputError::OtherRank(format!("renaming {}", self.tmp.display()))
        })?;
        Ok(self.path.clone())
    }
}

impl Drop for ParallelFile<'_> {
    /// An unfinished file (an error on the way) is closed and its `.tmp` removed.
    fn drop(&mut self) {
        if let Some(file) = self.file.take() {
            drop(file);
            self.comm.barrier();
            if self.comm.is_root() {
                let _ = std::fs::remove_file(&self.tmp);
            }
        }
    }
}

/// Name of the environment variable choosing the raw-data transfer mode.
pub const TRANSFER_VARIABLE: &str = "DEPSIM_HDF5_TRANSFER";

/// Raw-data transfer: `collective` (default; MPI-IO two-phase I/O turns each rank's strided
/// column block into large contiguous writes, which parallel file systems need) or
/// `independent` (each rank writes its own strips; faster on a local disk). Rank 0's
/// setting holds for all ranks, so they cannot disagree.
fn transfer_mode(comm: &Comm) -> Result<bool, OutputError> {
    let local = std::env::var(TRANSFER_VARIABLE).unwrap_or_default();
    let mode = broadcast_text(comm, &local);
    match mode.as_bytes() {
        b"" | b"collective" => Ok(true),
        b"independent" => Ok(false),
        other => Err(OutputError::invalid(format!(
            "{TRANSFER_VARIABLE} must be \"collective\" or \"independent\", not {:?}",
            String::from_utf8_lossy(other)
        ))),
    }
}

/// A dataset name: non-empty ASCII letters, digits, `_` or `-` (`kind` names it in the error).
pub(crate) fn check_name(kind: &str, name: &str) -> Result<(), OutputError> {
    let ok = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if ok {
        Ok(())
    } else {
        Err(OutputError::invalid(format!(
            "{kind} name {name:?} must be non-empty ASCII letters, digits, '_' or '-'"
        )))
    }
}

/// Rank 0's `text` on every rank.
pub(crate) fn broadcast_text(comm: &Comm, text: &str) -> String {
    String::from_utf8_lossy(&comm.broadcast_bytes(0, text.as_bytes())).into_owned()
}

/// Scalar and string attributes on any object (collective: every rank, same values).
pub trait Attributes {
    fn attr_f64(&self, name: &str, value: f64) -> Result<(), OutputError>;
    fn attr_u64(&self, name: &str, value: u64) -> Result<(), OutputError>;
    fn attr_str(&self, name: &str, value: &str) -> Result<(), OutputError>;
    fn attr_f64s(&self, name: &str, values: &[f64]) -> Result<(), OutputError>;
}

impl Attributes for Location {
    fn attr_f64(&self, name: &str, value: f64) -> Result<(), OutputError> {
        self.new_attr::<f64>()
            .create(name)
            .and_then(|a| a.write_scalar(&value))
            .ctx(|| format!("writing attribute {name} of {}", self.name()))
    }

    fn attr_u64(&self, name: &str, value: u64) -> Result<(), OutputError> {
        self.new_attr::<u64>()
            .create(name)
            .and_then(|a| a.write_scalar(&value))
            .ctx(|| format!("writing attribute {name} of {}", self.name()))
    }

    fn attr_str(&self, name: &str, value: &str) -> Result<(), OutputError> {
        let v: VarLenUnicode = value.parse().map_err(|e| {
            OutputError::invalid(format!("attribute {name} is not a valid string: {e}"))
        })?;
        self.new_attr::<VarLenUnicode>()
            .create(name)
            .and_then(|a| a.write_scalar(&v))
            .ctx(|| format!("writing attribute {name} of {}", self.name()))
    }

    fn attr_f64s(&self, name: &str, values: &[f64]) -> Result<(), OutputError> {
        self.new_attr_builder()
            .with_data(values)
            .create(name)
            .map(|_| ())
            .ctx(|| format!("writing attribute {name} of {}", self.name()))
    }
}
