//! One way to write every output file: under a temporary name in its folder, renamed over the
//! final name once complete, so that a run killed at any moment leaves each named file whole
//! (the previous version or the new one), never torn.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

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
        if durability == Durability::Crash {
            f.sync_all()?;
        }
        Ok(())
    })();
    match result {
        Ok(()) => commit(&tmp, path, durability),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Renames a finished temporary file (from [`temp_path`], written by a library that wants a
/// path of its own, as HDF5 does) over `path`.
pub fn commit(tmp: &Path, path: &Path, durability: Durability) -> std::io::Result<()> {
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
