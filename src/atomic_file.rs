//! One way to write every output file: under a temporary name in its folder, renamed over the
//! final name once complete, so that a run killed at any moment leaves each named file whole
//! (the previous version or the new one), never torn; a write that fails removes its
//! temporary file. Files that grow by rows (the CSV time series) are [`AppendFile`]s instead:
//! each append lands whole or is cut back.
//!
//! Test hook: with `POLYDEM_FAIL_WRITE=N` in the environment the N-th write of the process
//! (counting [`write`], [`commit`] and [`AppendFile::append`]) fails half-way as on a full disk,
//! so that tests see what a run leaves behind when an output cannot be written
//! (`tests/faults.rs`).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// How far a finished file is pushed towards the disk.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Durability {
    /// Renamed only: safe against a killed process (output snapshots, series indexes).
    Process,
    /// The data and the rename synced too: safe against a machine crash (checkpoints).
    Crash,
}

/// The temporary name `path` is written under: hidden, in the same folder (a rename within
/// one file system is atomic), and never matched by a reader's pattern for finished files.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.part"))
}

/// Whether `name` is a temporary name of [`temp_path`] (a write a killed run left unfinished).
pub fn is_temp_name(name: &str) -> bool {
    name.len() > ".part".len() + 1 && name.starts_with('.') && name.ends_with(".part")
}

/// Writes `path` through `fill`, atomically.
pub fn write(
    path: &Path,
    durability: Durability,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = temp_path(path);
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        injected_fault()?;
        if durability == Durability::Crash {
            f.sync_all()?;
        }
        Ok(())
    })();
    result.and_then(|()| rename(&tmp, path, durability)).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// Renames a finished temporary file (from [`temp_path`], written by a library that wants a
/// path of its own, as HDF5 does) over `path`; on an error the temporary file is removed.
pub fn commit(tmp: &Path, path: &Path, durability: Durability) -> std::io::Result<()> {
    injected_fault().and_then(|()| rename(tmp, path, durability)).inspect_err(|_| {
        let _ = std::fs::remove_file(tmp);
    })
}

fn rename(tmp: &Path, path: &Path, durability: Durability) -> std::io::Result<()> {
    std::fs::rename(tmp, path)?;
    #[cfg(unix)]
    if durability == Durability::Crash {
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        File::open(dir)?.sync_all()?;
    }
    Ok(())
}

/// Writes the bytes `data` to `path` atomically.
pub fn write_bytes(path: &Path, durability: Durability, data: &[u8]) -> std::io::Result<()> {
    write(path, durability, |w| w.write_all(data))
}

/// A file that grows by whole records: an append that fails is cut back, so the file never
/// ends in a part of one that a reader would take for data. (A process killed inside the one
/// `write` of a record can still leave its first part, which a restarted run drops.)
pub struct AppendFile {
    file: File,
    /// The length of the whole records.
    len: u64,
}

impl AppendFile {
    /// A new file holding `head` (written atomically: the file is there whole or not at all).
    pub fn create(path: &Path, head: &[u8]) -> std::io::Result<Self> {
        write_bytes(path, Durability::Process, head)?;
        Self::open_at(path, head.len() as u64)
    }

    /// Goes on with the file at `path` after its first `len` bytes (the rest is dropped).
    pub fn open_at(path: &Path, len: u64) -> std::io::Result<Self> {
        let file = std::fs::OpenOptions::new().write(true).open(path)?;
        file.set_len(len)?;
        let file = std::fs::OpenOptions::new().append(true).open(path)?;
        Ok(Self { file, len })
    }

    /// Appends `record` whole, or leaves the file as it was and returns the error.
    pub fn append(&mut self, record: &[u8]) -> std::io::Result<()> {
        let result = match injected_fault() {
            Ok(()) => self.file.write_all(record),
            // a full disk takes part of the record first
            Err(e) => self.file.write_all(&record[..record.len() / 2]).and(Err(e)),
        };
        match result {
            Ok(()) => {
                self.len += record.len() as u64;
                Ok(())
            }
            Err(e) => {
                let _ = self.file.set_len(self.len);
                Err(e)
            }
        }
    }
}

/// The `POLYDEM_FAIL_WRITE` test hook (module docs): an error for the N-th write, `Ok`
/// otherwise. Without the variable it costs one load of a set `OnceLock`.
fn injected_fault() -> std::io::Result<()> {
    static FAIL_AT: OnceLock<Option<u64>> = OnceLock::new();
    static WRITES: AtomicU64 = AtomicU64::new(0);
    let Some(n) = *FAIL_AT.get_or_init(|| std::env::var("POLYDEM_FAIL_WRITE").ok()?.parse().ok()) else {
        return Ok(());
    };
    if WRITES.fetch_add(1, Ordering::Relaxed) + 1 == n {
        let why = format!("no space left on device (injected by POLYDEM_FAIL_WRITE={n})");
        return Err(std::io::Error::new(std::io::ErrorKind::StorageFull, why));
    }
    Ok(())
}
