//! VTK XML UnstructuredGrid particle snapshots (`.vtu`), the default particle format, one file
//! per output step. An unstructured grid of one vertex cell per particle rather than polydata
//! because meshio reads no `.vtp` (nor legacy POLYDATA); ParaView, VTK and pyvista read either.
//!
//! Every array is raw binary in one `<AppendedData encoding="raw">` section after the XML,
//! little-endian, each preceded by its byte count as a UInt64 (`header_type="UInt64"`: no
//! 4 GiB limit per array); the XML gives each array's offset into that section (the blocks lie
//! in the reverse of the document's order, for meshio's sake: see `particles`). f64 values are
//! written as their bits, so a reader gets the particles' values exactly.
//!
//! Per particle, in stable-id order: the points (positions), `radius`, `species` (the index),
//! `id`, `velocity` and `angular_velocity`. Field data: `TimeValue` (the simulated time, the
//! name ParaView looks for), `step`, and per species an Int32 array `species:<name>` holding
//! its index, so that the names travel with the indices.

use crate::atomic_file::{self, Durability};
use crate::io::xml::escape;
use crate::particles::Particles;
use glam::DVec3;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

/// VTK's cell type of a single point.
const VTK_VERTEX: u8 = 1;

/// Writes every particle of `p` at `step` and `time` to `path`, atomically; `species` names the
/// species by index.
pub fn write_particles(path: &Path, p: &Particles, step: u64, time: f64, species: &[String]) -> std::io::Result<()> {
    atomic_file::write(path, Durability::Process, |w| particles(w, p, step, time, species))
}

fn particles<W: Write>(w: &mut W, p: &Particles, step: u64, time: f64, species: &[String]) -> std::io::Result<()> {
    let order = p.id_order();
    let n = order.len();
    let mut field =
        vec![Array::new("TimeValue", 1, 1, std::iter::once(time)), Array::new("step", 1, 1, std::iter::once(step))];
    for (k, name) in species.iter().enumerate() {
        // species indices are u16
        field.push(Array::new(format!("species:{name}"), 1, 1, std::iter::once(k as i32)));
    }
    let point = vec![
        Array::new("radius", 1, n, order.iter().map(|&i| p.radius[i])),
        Array::new("species", 1, n, order.iter().map(|&i| i32::from(p.species[i]))),
        Array::new("id", 1, n, order.iter().map(|&i| p.id[i])),
        vectors("velocity", &order, &p.vel),
        vectors("angular_velocity", &order, &p.omega),
    ];
    let points = vec![vectors("position", &order, &p.pos)];
    let cells = vec![
        Array::new("connectivity", 1, n, 0..n as i64),
        Array::new("offsets", 1, n, 1..=n as i64),
        Array::new("types", 1, n, std::iter::repeat_n(VTK_VERTEX, n)),
    ];

    // The blocks go into the appended section in the reverse of the document's order. meshio
    // (5.3.5) turns a raw section into base64 block by block, renumbering each DataArray's offset
    // as it goes and finding the next one by its raw offset, first match in document order: a
    // block whose raw offset equals an already renumbered array's (with four or more species the
    // radius did) was read in its place. Stored in reverse, the array still to be found always
    // precedes the renumbered ones in the document. VTK and ParaView read any order.
    let groups = [field.len(), point.len(), points.len(), cells.len()];
    let arrays: Vec<Array<W>> = field.into_iter().chain(point).chain(points).chain(cells).collect();
    let mut offsets = vec![0; arrays.len()];
    for k in (1..arrays.len()).rev() {
        offsets[k - 1] = offsets[k] + 8 + arrays[k].bytes;
    }
    let mut x = String::new();
    let mut next = 0;
    let mut list = |x: &mut String, count: usize, indent: &str, tuples: bool| {
        for k in next..next + count {
            arrays[k].describe(x, indent, offsets[k], tuples);
        }
        next += count;
    };
    x.push_str(concat!(
        "<?xml version=\"1.0\"?>\n",
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
        "  <UnstructuredGrid>\n",
        "    <FieldData>\n",
    ));
    // field data arrays need their tuple count: VTK reads none without it
    list(&mut x, groups[0], "      ", true);
    x.push_str("    </FieldData>\n");
    let _ = writeln!(x, "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    x.push_str("      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    list(&mut x, groups[1], "        ", false);
    x.push_str("      </PointData>\n      <Points>\n");
    list(&mut x, groups[2], "        ", false);
    x.push_str("      </Points>\n      <Cells>\n");
    list(&mut x, groups[3], "        ", false);
    // meshio reads the raw section from the `_` to the last line break before its end tag
    x.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _");
    w.write_all(x.as_bytes())?;
    for a in arrays.into_iter().rev() {
        w.write_all(&a.bytes.to_le_bytes())?;
        (a.values)(w)?;
    }
    w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")?;
    w.flush()
}

/// A per-particle vector in stable-id order.
fn vectors<'a, W: Write>(name: &str, order: &'a [usize], v: &'a [DVec3]) -> Array<'a, W> {
    Array::new(name, 3, order.len(), order.iter().flat_map(move |&i| v[i].to_array()))
}

/// A VTK XML value type, written little-endian.
trait Value: Copy {
    const TYPE: &'static str;
    const SIZE: u64;
    fn write_to(self, w: &mut impl Write) -> std::io::Result<()>;
}

macro_rules! value {
    ($($t:ty => $name:literal),*) => {$(
        impl Value for $t {
            const TYPE: &'static str = $name;
            const SIZE: u64 = std::mem::size_of::<$t>() as u64;
            fn write_to(self, w: &mut impl Write) -> std::io::Result<()> {
                w.write_all(&self.to_le_bytes())
            }
        }
    )*};
}

value!(f64 => "Float64", i32 => "Int32", u32 => "UInt32", i64 => "Int64", u64 => "UInt64", u8 => "UInt8");

/// Writes an array's values into `W`.
type Fill<'a, W> = Box<dyn FnOnce(&mut W) -> std::io::Result<()> + 'a>;

/// One array: what its `DataArray` element says, and its values, streamed into the appended
/// section once every offset is written.
struct Array<'a, W> {
    name: String,
    ty: &'static str,
    components: usize,
    tuples: usize,
    /// The byte count of the values (the header in front of them).
    bytes: u64,
    values: Fill<'a, W>,
}

impl<'a, W: Write> Array<'a, W> {
    /// `tuples` tuples of `components` values each, from `values`.
    fn new<T: Value>(
        name: impl Into<String>,
        components: usize,
        tuples: usize,
        values: impl Iterator<Item = T> + 'a,
    ) -> Self {
        let count = components * tuples;
        let write = move |w: &mut W| {
            let mut written = 0;
            for v in values {
                v.write_to(w)?;
                written += 1;
            }
            debug_assert_eq!(written, count, "the values of an array fill its declared length");
            Ok(())
        };
        Self {
            name: name.into(),
            ty: T::TYPE,
            components,
            tuples,
            bytes: count as u64 * T::SIZE,
            values: Box::new(write),
        }
    }

    /// Its `DataArray` element, whose values start at `offset` in the appended section.
    fn describe(&self, x: &mut String, indent: &str, offset: u64, tuples: bool) {
        let _ = write!(x, "{indent}<DataArray type=\"{}\" Name=\"{}\"", self.ty, escape(&self.name));
        if self.components > 1 {
            let _ = write!(x, " NumberOfComponents=\"{}\"", self.components);
        }
        if tuples {
            let _ = write!(x, " NumberOfTuples=\"{}\"", self.tuples);
        }
        let _ = writeln!(x, " format=\"appended\" offset=\"{offset}\"/>");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::xml::attribute;
    use crate::particles::{flags, ParticleInit};

    /// One `DataArray` as the file describes it, and its values' bytes from the appended section.
    struct Read {
        name: String,
        ty: String,
        components: usize,
        bytes: Vec<u8>,
    }

    /// A reader of what [`particles`] writes, which checks the layout as it goes: the header,
    /// every offset and byte count, the blocks in the reverse of the document's order, and that
    /// they fill the section exactly.
    fn read(file: &[u8]) -> (String, Vec<Read>) {
        let mark = b"<AppendedData encoding=\"raw\">\n   _";
        let start = file.windows(mark.len()).position(|w| w == mark).expect("an appended section") + mark.len();
        let xml = std::str::from_utf8(&file[..start]).unwrap().to_string();
        assert!(xml.starts_with(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n"
        ));
        let mut arrays = Vec::new();
        let mut at = start;
        let tags: Vec<&str> = xml.split("<DataArray ").skip(1).map(|t| &t[..t.find("/>").unwrap()]).collect();
        for tag in tags.into_iter().rev() {
            let offset: usize = attribute(&format!(" {tag}"), "offset").unwrap().parse().unwrap();
            assert_eq!(start + offset, at, "the arrays are contiguous, in the reverse of the order the XML names them");
            assert!(tag.contains("format=\"appended\""));
            let len = u64::from_le_bytes(file[at..at + 8].try_into().unwrap()) as usize;
            let attr = |name: &str| attribute(&format!(" {tag}"), name).map(|v| v.into_owned());
            arrays.push(Read {
                name: attr("Name").unwrap(),
                ty: attr("type").unwrap(),
                components: attr("NumberOfComponents").map_or(1, |c| c.parse().unwrap()),
                bytes: file[at + 8..at + 8 + len].to_vec(),
            });
            at += 8 + len;
        }
        assert_eq!(&file[at..], b"\n  </AppendedData>\n</VTKFile>\n", "the section ends the file");
        (xml, arrays)
    }

    fn get<'a>(arrays: &'a [Read], name: &str) -> &'a Read {
        arrays.iter().find(|a| a.name == name).unwrap_or_else(|| panic!("no array {name}"))
    }

    fn decode<const N: usize, T>(a: &Read, ty: &str, f: fn([u8; N]) -> T) -> Vec<T> {
        assert_eq!(a.ty, ty, "{}", a.name);
        assert_eq!(a.bytes.len() % N, 0);
        a.bytes.chunks_exact(N).map(|c| f(c.try_into().unwrap())).collect()
    }

    fn f64s(a: &Read) -> Vec<u64> {
        decode(a, "Float64", u64::from_le_bytes)
    }

    /// The particles stored out of id order, with values whose bits a decimal round trip could
    /// lose, come back bit for bit in id order, with the time, step and species names.
    #[test]
    fn a_written_snapshot_decodes_to_the_particles_bit_for_bit() {
        let mut p = Particles::default();
        let third = 1.0 / 3.0;
        for k in 0..5 {
            let f = k as f64;
            p.push(&ParticleInit {
                species: (k % 3) as u16,
                radius: 1e-3 * (1.0 + third * f),
                density: 2500.0,
                position: DVec3::new(third * f, -f * 1e-300, f64::MIN_POSITIVE * f),
                velocity: DVec3::new(0.1 * f, -std::f64::consts::PI, 1e300),
                omega: DVec3::new(-f, f * f, third),
                flags: if k == 4 { flags::FIXED } else { 0 },
            });
        }
        // storage order is not id order
        for field in [&mut p.pos, &mut p.vel, &mut p.omega] {
            field.swap(0, 3);
        }
        p.radius.swap(0, 3);
        p.species.swap(0, 3);
        p.id.swap(0, 3);
        let names = ["glass".to_string(), "sand & \"grit\" <1>".to_string(), "floor".to_string()];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s_000000007.vtu");
        write_particles(&path, &p, 7, 1.25e-3 + third * 1e-9, &names).unwrap();
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary left");
        let file = std::fs::read(&path).unwrap();
        let (xml, arrays) = read(&file);
        assert!(xml.contains("<Piece NumberOfPoints=\"5\" NumberOfCells=\"5\">"), "{xml}");
        assert!(xml.contains("Name=\"species:sand &amp; &quot;grit&quot; &lt;1&gt;\""), "{xml}");
        for name in ["TimeValue", "step", "species:glass"] {
            assert!(xml.contains(&format!("Name=\"{name}\" NumberOfTuples=\"1\"")), "{name}: {xml}");
        }

        let order = p.id_order();
        let bits =
            |v: &[DVec3]| -> Vec<u64> { order.iter().flat_map(|&i| v[i].to_array().map(f64::to_bits)).collect() };
        for (name, field) in [("position", &p.pos), ("velocity", &p.vel), ("angular_velocity", &p.omega)] {
            assert_eq!(get(&arrays, name).components, 3, "{name}");
            assert_eq!(f64s(get(&arrays, name)), bits(field), "{name}");
        }
        let radius: Vec<u64> = order.iter().map(|&i| p.radius[i].to_bits()).collect();
        assert_eq!(f64s(get(&arrays, "radius")), radius);
        assert_eq!(decode(get(&arrays, "species"), "Int32", i32::from_le_bytes), [0, 1, 2, 0, 1]);
        assert_eq!(decode(get(&arrays, "id"), "UInt32", u32::from_le_bytes), [0, 1, 2, 3, 4]);
        assert_eq!(decode(get(&arrays, "connectivity"), "Int64", i64::from_le_bytes), [0, 1, 2, 3, 4]);
        assert_eq!(decode(get(&arrays, "offsets"), "Int64", i64::from_le_bytes), [1, 2, 3, 4, 5]);
        assert_eq!(decode(get(&arrays, "types"), "UInt8", u8::from_le_bytes), [VTK_VERTEX; 5]);

        assert_eq!(f64s(get(&arrays, "TimeValue")), [(1.25e-3 + third * 1e-9).to_bits()]);
        assert_eq!(decode(get(&arrays, "step"), "UInt64", u64::from_le_bytes), [7]);
        for (k, name) in names.iter().enumerate() {
            let a = get(&arrays, &format!("species:{name}"));
            assert_eq!(decode(a, "Int32", i32::from_le_bytes), [k as i32]);
        }
        assert_eq!(arrays.len(), 2 + 3 + 5 + 1 + 3, "field, point, points and cell arrays, no others");
    }
}
