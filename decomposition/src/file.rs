//! One file shared by every rank (MPI-IO): each rank writes or reads its own byte ranges.
//!
//! ```text
//!   rank 0 ──write_at(header)──────┐
//!   rank 0 ──write_at_all(cols 0..k)──┤      one file, disjoint byte ranges,
//!   rank 1 ──write_at_all(cols k..n)──┤──▶   then set_size · sync · close (collective)
//!   rank r ──read_at(any range)────┘      reads: any rank, any range, no collective
//! ```
//!
//! A thin wrapper over `MPI_File_*` (MPI 3.1 §13) for file formats whose layout the caller
//! knows: the checkpoint writes each rank's slab of a grid array at its offset, and reads back
//! any slab on any rank count. Open, `set_size`, `sync` and close are collective over the
//! communicator; `write_at_all` is collective (every rank calls it, with an empty range if it
//! has nothing), `write_at` and `read_at` are this rank's only. Errors are returned, never
//! fatal (the default error handler of MPI files is `MPI_ERRORS_RETURN`), and are this rank's:
//! the caller agrees on them ([`crate::Comm::agree_reason`]) before it decides anything, and
//! keeps making the collective calls it has started, so that no rank waits for one that left.
//!
//! Open MPI's OMPIO module is left out by [`crate::Environment::init`] (a killed process left
//! its per-file semaphore taken and blocked every later open of that name); ROMIO does the
//! I/O and keeps no state outside the file.

use crate::Comm;
use mpi::ffi;
use mpi::traits::AsRaw;
use std::ffi::{c_int, c_void, CString};
use std::path::{Path, PathBuf};

/// The largest single MPI-IO transfer: counts are C ints, so larger ranges go in pieces.
const PIECE: usize = 1 << 30;

/// An MPI-IO call failed on this rank.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileError {
    pub path: PathBuf,
    /// What was being done ("opening", "writing 4096 bytes at 48", ...).
    pub action: String,
    /// MPI's error string.
    pub message: String,
}

impl std::fmt::Display for FileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {}: {}",
            self.path.display(),
            self.action,
            self.message
        )
    }
}

impl std::error::Error for FileError {}

/// MPI's text for an error code.
fn error_text(code: c_int) -> String {
    let mut buf = vec![0u8; ffi::MPI_MAX_ERROR_STRING as usize + 1];
    let mut len: c_int = 0;
    // SAFETY: the buffer holds MPI_MAX_ERROR_STRING characters, as MPI_Error_string requires.
    let rc = unsafe { ffi::MPI_Error_string(code, buf.as_mut_ptr().cast(), &mut len) };
    if rc != 0 {
        return format!("MPI error {code}");
    }
    buf.truncate(len.max(0) as usize);
    String::from_utf8_lossy(&buf).into_owned()
}

/// A file open on every rank of a communicator.
pub struct SharedFile<'c> {
    comm: &'c Comm,
    fh: ffi::MPI_File,
    path: PathBuf,
}

impl<'c> SharedFile<'c> {
    fn open_with(comm: &'c Comm, path: &Path, mode: u32) -> Result<Self, FileError> {
        let err = |message: String| FileError {
            path: path.to_path_buf(),
            action: "opening".into(),
            message,
        };
        let name = CString::new(path.as_os_str().as_encoded_bytes())
            .map_err(|_| err("the path holds a NUL byte".into()))?;
        let mut fh: ffi::MPI_File = std::ptr::null_mut();
        // SAFETY: a NUL-terminated name, the communicator of `comm`, and an out-pointer to a
        // handle. Collective; ROMIO agrees on the outcome across the ranks before returning.
        let rc = unsafe {
            ffi::MPI_File_open(
                comm.raw().as_raw(),
                name.as_ptr(),
                mode as c_int,
                ffi::RSMPI_INFO_NULL,
                &mut fh,
            )
        };
        if rc != 0 {
            return Err(err(error_text(rc)));
        }
        Ok(Self {
            comm,
            fh,
            path: path.to_path_buf(),
        })
    }

    /// Creates `path` (or opens it, keeping its bytes until [`SharedFile::set_size`]) for
    /// writing by every rank. Collective.
    pub fn create(comm: &'c Comm, path: &Path) -> Result<Self, FileError> {
        Self::open_with(comm, path, ffi::MPI_MODE_CREATE | ffi::MPI_MODE_WRONLY)
    }

    /// Opens `path` read-only on every rank. Collective.
    pub fn open(comm: &'c Comm, path: &Path) -> Result<Self, FileError> {
        Self::open_with(comm, path, ffi::MPI_MODE_RDONLY)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn fail(&self, action: String, rc: c_int) -> FileError {
        FileError {
            path: self.path.clone(),
            action,
            message: error_text(rc),
        }
    }

    /// The file's size in bytes.
    pub fn size(&self) -> Result<u64, FileError> {
        let mut size: ffi::MPI_Offset = 0;
        // SAFETY: an open handle and an out-pointer.
        let rc = unsafe { ffi::MPI_File_get_size(self.fh, &mut size) };
        if rc != 0 {
            return Err(self.fail("reading its size".into(), rc));
        }
        Ok(size as u64)
    }

    /// One MPI write of at most [`PIECE`] bytes at `at`, collective or this rank's alone.
    fn write_piece(&self, at: u64, piece: &[u8], collective: bool) -> Result<(), FileError> {
        let write = if collective {
            ffi::MPI_File_write_at_all
        } else {
            ffi::MPI_File_write_at
        };
        // SAFETY: an open handle, a buffer of `piece.len()` (< 2^31) bytes that outlives the
        // call; a collective write is made by every rank the same number of times.
        let rc = unsafe {
            write(
                self.fh,
                at as ffi::MPI_Offset,
                piece.as_ptr().cast::<c_void>(),
                piece.len() as c_int,
                ffi::RSMPI_UINT8_T,
                ffi::RSMPI_STATUS_IGNORE,
            )
        };
        if rc != 0 {
            return Err(self.fail(format!("writing {} bytes at {at}", piece.len()), rc));
        }
        Ok(())
    }

    /// Writes `bytes` at `offset` from this rank alone.
    pub fn write_at(&self, offset: u64, bytes: &[u8]) -> Result<(), FileError> {
        for (k, piece) in bytes.chunks(PIECE).enumerate() {
            self.write_piece(offset + (k * PIECE) as u64, piece, false)?;
        }
        Ok(())
    }

    /// Writes `bytes` at `offset`, every rank its own range (possibly empty), in one
    /// collective call (ranges above 1 GiB in as many rounds as the largest needs).
    pub fn write_at_all(&self, offset: u64, bytes: &[u8]) -> Result<(), FileError> {
        let rounds = self.comm.max(bytes.len().div_ceil(PIECE) as f64) as usize;
        let mut first = Ok(());
        for k in 0..rounds {
            let piece = bytes
                .get(k * PIECE..)
                .map_or(&[][..], |b| &b[..b.len().min(PIECE)]);
            let r = self.write_piece(offset + (k * PIECE) as u64, piece, true);
            if first.is_ok() {
                first = r;
            }
        }
        first
    }

    /// Fills `buf` from `offset`, this rank alone; fewer bytes than asked (the file ends
    /// first) is an error.
    pub fn read_at(&self, offset: u64, buf: &mut [u8]) -> Result<(), FileError> {
        for (k, piece) in buf.chunks_mut(PIECE).enumerate() {
            let at = offset + (k * PIECE) as u64;
            let want = piece.len();
            // SAFETY: a zeroed status is a valid out-parameter.
            let mut status: ffi::MPI_Status = unsafe { std::mem::zeroed() };
            // SAFETY: an open handle and a buffer of `want` bytes.
            let rc = unsafe {
                ffi::MPI_File_read_at(
                    self.fh,
                    at as ffi::MPI_Offset,
                    piece.as_mut_ptr().cast::<c_void>(),
                    want as c_int,
                    ffi::RSMPI_UINT8_T,
                    &mut status,
                )
            };
            if rc != 0 {
                return Err(self.fail(format!("reading {want} bytes at {at}"), rc));
            }
            let mut got: c_int = 0;
            // SAFETY: the status of the read just made.
            unsafe { ffi::MPI_Get_count(&status, ffi::RSMPI_UINT8_T, &mut got) };
            if got as usize != want {
                return Err(FileError {
                    path: self.path.clone(),
                    action: format!("reading {want} bytes at {at}"),
                    message: format!("the file ends after {got} of them"),
                });
            }
        }
        Ok(())
    }

    /// Sets the file's length (cutting off what an earlier file of that name left). Collective.
    pub fn set_size(&self, size: u64) -> Result<(), FileError> {
        // SAFETY: an open handle; every rank passes the same size.
        let rc = unsafe { ffi::MPI_File_set_size(self.fh, size as ffi::MPI_Offset) };
        if rc != 0 {
            return Err(self.fail(format!("setting its size to {size}"), rc));
        }
        Ok(())
    }

    /// Flushes every rank's writes to the storage device (ROMIO: `fsync`). Collective.
    pub fn sync(&self) -> Result<(), FileError> {
        // SAFETY: an open handle.
        let rc = unsafe { ffi::MPI_File_sync(self.fh) };
        if rc != 0 {
            return Err(self.fail("syncing".into(), rc));
        }
        Ok(())
    }

    /// Closes the file on every rank. Collective: every rank that opened it must close it,
    /// whatever happened in between.
    pub fn close(mut self) -> Result<(), FileError> {
        // SAFETY: an open handle, closed once (MPI sets it to MPI_FILE_NULL).
        let rc = unsafe { ffi::MPI_File_close(&mut self.fh) };
        if rc != 0 {
            return Err(self.fail("closing".into(), rc));
        }
        Ok(())
    }
}
