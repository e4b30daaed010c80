//! The XDMF time series that lets ParaView open the HDF5 snapshots as one particle data set
//! over time: a small XML file (one `Grid` per step in a temporal collection, Polyvertex
//! topology) that points into the `.h5` datasets. It is rewritten whole after each step, to a
//! temporary file renamed over the old one, so a killed run leaves it naming complete steps
//! only.

use crate::atomic_file::{self, Durability};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A per-particle dataset as XDMF describes it.
#[derive(Clone, Copy, Debug)]
pub struct Field {
    /// The dataset's name in its group, also the attribute's name in ParaView.
    pub name: &'static str,
    /// 1 (a scalar) or 3 (a vector).
    pub components: usize,
    /// XDMF's `NumberType`: `Float`, `Int` or `UInt`.
    pub number_type: &'static str,
    /// Bytes per component.
    pub precision: usize,
}

/// One complete step: its number, file (relative to the `.xmf`; a name the writer makes, so
/// plain ASCII that needs no XML escaping), time and particle count.
#[derive(Clone, Debug)]
pub struct Step {
    pub step: u64,
    pub file: String,
    pub time: f64,
    pub particles: usize,
}

/// The `.xmf` file and the steps it names.
pub struct TimeSeries {
    path: PathBuf,
    /// The HDF5 group of every step file that holds the datasets.
    group: &'static str,
    /// The `N×3` f64 dataset of positions.
    geometry: &'static str,
    fields: &'static [Field],
    steps: Vec<Step>,
}

impl TimeSeries {
    pub fn new(path: PathBuf, group: &'static str, geometry: &'static str, fields: &'static [Field]) -> Self {
        Self { path, group, geometry, fields, steps: Vec::new() }
    }

    /// Continues a series whose earlier `steps` (in time order) are complete on disk; the
    /// `.xmf` names them again at the next [`Self::push`].
    pub fn with_steps(mut self, steps: Vec<Step>) -> Self {
        self.steps = steps;
        self
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds a step whose file is complete and rewrites the `.xmf` atomically. A step written
    /// again (a run that fails right after an output writes its state once more) replaces its
    /// entry, so no time appears twice.
    pub fn push(&mut self, step: Step) -> std::io::Result<()> {
        if self.steps.last().is_some_and(|s| s.step == step.step) {
            self.steps.pop();
        }
        self.steps.push(step);
        let mut xml = String::new();
        self.render(&mut xml).expect("formatting into a String cannot fail");
        atomic_file::write_bytes(&self.path, Durability::Process, xml.as_bytes())
    }

    fn render(&self, x: &mut String) -> std::fmt::Result {
        x.push_str(concat!(
            "<?xml version=\"1.0\" ?>\n",
            "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n",
            "<Xdmf Version=\"2.0\">\n",
            "  <Domain>\n",
            "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
        ));
        for s in &self.steps {
            let n = s.particles;
            let item = |x: &mut String, components: usize, number_type: &str, precision: usize, name: &str| {
                let dims = if components == 1 { n.to_string() } else { format!("{n} {components}") };
                writeln!(
                    x,
                    "          <DataItem Dimensions=\"{dims}\" NumberType=\"{number_type}\" Precision=\"{precision}\" \
                     Format=\"HDF\">{}:/{}/{name}</DataItem>",
                    s.file, self.group
                )
            };
            writeln!(x, "      <Grid Name=\"step_{}\" GridType=\"Uniform\">", s.step)?;
            writeln!(x, "        <Time Value=\"{:e}\"/>", s.time)?;
            writeln!(x, "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\"/>")?;
            x.push_str("        <Geometry GeometryType=\"XYZ\">\n");
            item(x, 3, "Float", 8, self.geometry)?;
            x.push_str("        </Geometry>\n");
            for f in self.fields {
                let kind = if f.components == 1 { "Scalar" } else { "Vector" };
                writeln!(x, "        <Attribute Name=\"{}\" AttributeType=\"{kind}\" Center=\"Node\">", f.name)?;
                item(x, f.components, f.number_type, f.precision, f.name)?;
                x.push_str("        </Attribute>\n");
            }
            x.push_str("      </Grid>\n");
        }
        x.push_str("    </Grid>\n  </Domain>\n</Xdmf>\n");
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIELDS: &[Field] = &[Field { name: "radius", components: 1, number_type: "Float", precision: 8 }];

    #[test]
    fn names_every_pushed_step_once_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let mut t = TimeSeries::new(dir.path().join("p.xmf"), "particles", "position", FIELDS);
        t.push(Step { step: 0, file: "hdf5/step_000000000.h5".into(), time: 0.0, particles: 3 }).unwrap();
        t.push(Step { step: 10, file: "hdf5/step_000000010.h5".into(), time: 1e-3, particles: 3 }).unwrap();
        t.push(Step { step: 10, file: "hdf5/step_000000010.h5".into(), time: 1e-3, particles: 3 }).unwrap();
        let x = std::fs::read_to_string(t.path()).unwrap();
        assert_eq!(x.matches("<Grid Name=\"step_").count(), 2);
        assert!(x.contains("<Time Value=\"1e-3\"/>"));
        assert!(x.contains("Dimensions=\"3 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">hdf5/step_000000010.h5:/particles/position<"));
        assert!(x.contains("Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">hdf5/step_000000000.h5:/particles/radius<"));
        assert!(x.trim_end().ends_with("</Xdmf>"));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
