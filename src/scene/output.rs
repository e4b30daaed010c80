//! The `[output]` table's checks and the names that become files.

use super::spec::*;
use crate::error::SceneError;

/// Whether `n` can name a file or folder: not empty, no path separators or control characters.
pub(super) fn plain_name(n: &str) -> bool {
    !(n.trim().is_empty() || n == "." || n == ".." || n.contains(['/', '\\']) || n.chars().any(char::is_control))
}

/// HDF5 output needs a system library, so it is an optional cargo feature: a build without
/// it refuses the key rather than silently writing less.
pub(super) fn check_output(o: &OutputSpec) -> Result<(), SceneError> {
    if o.hdf5 && !cfg!(feature = "hdf5") {
        return Err(SceneError::new(
            "output.hdf5",
            "this polydem was built without HDF5 output: rebuild it with the cargo feature `hdf5` \
             (`cargo build --release --features hdf5`, needs the system package libhdf5-dev), or set \
             output.hdf5 = false (VTK output needs nothing)",
        ));
    }
    Ok(())
}
