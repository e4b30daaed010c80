//! Output files: VTK particle snapshots, the CSV time series, the JSON run summary and the
//! final state as CSV.

pub mod series;
pub mod state;
pub mod summary;
pub mod vtk;
