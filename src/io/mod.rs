//! Output files: VTK particle snapshots, the CSV time series, the JSON run summary, the
//! final state as CSV and, with the cargo feature `hdf5`, HDF5 snapshots with their XDMF
//! time series.

#[cfg(feature = "hdf5")]
pub mod hdf5;
pub mod series;
pub mod state;
pub mod summary;
pub mod vtk;
#[cfg(feature = "hdf5")]
pub mod xdmf;
