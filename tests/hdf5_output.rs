//! HDF5 + XDMF output (`output.hdf5`): with the cargo feature `hdf5`, a run writes one
//! complete `.h5` per output step whose last step equals the final state bit for bit, and a
//! `particles.xmf` that is XML and names only datasets that exist with the shapes it gives;
//! without the feature, the key is refused with a scene error that names the feature.

mod common;

use polydem::scene::{Overrides, Scene};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scenes").join(name)
}

/// `tiny-box.toml` (27 particles, 20 steps, output every 10) with `extra` appended to its
/// `[output]` table.
fn tiny_box(output: &str, extra: &str) -> Scene {
    let text = std::fs::read_to_string(fixture("tiny-box.toml")).unwrap();
    let text = text.replace("[output]\n", &format!("[output]\n{output}\n")) + extra;
    Scene::parse(&text, fixture(""), "tiny-box").unwrap_or_else(|e| panic!("{e}"))
}

#[cfg(not(feature = "hdf5"))]
#[test]
fn without_the_feature_the_key_is_refused_by_name() {
    let e = tiny_box("hdf5 = true", "").build(&Overrides::default()).err().expect("refused");
    assert_eq!(e.key, "output.hdf5");
    assert!(e.message.contains("cargo feature `hdf5`") && e.message.contains("--features hdf5"), "{}", e.message);
}

#[cfg(feature = "hdf5")]
mod with_hdf5 {
    use super::*;
    use common::run_in as run;
    use std::sync::{Mutex, MutexGuard};

    /// Held for the whole of every test here: HDF5 opens its files without `O_CLOEXEC`, so a
    /// child (`h5dump`, `python3`) spawned while another test's run holds a file open inherits
    /// that file's lock, and the run's next open of it fails with EAGAIN (`unable to lock
    /// file`) until the child exits: seen in CI.
    fn one_at_a_time() -> MutexGuard<'static, ()> {
        static FILES: Mutex<()> = Mutex::new(());
        FILES.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The final state as `state.csv` wrote it, one row of numbers per particle in id order
    /// (the species column dropped).
    fn state_rows(out: &Path) -> Vec<Vec<f64>> {
        let text = std::fs::read_to_string(out.join("state.csv")).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').enumerate().filter(|&(k, _)| k != 4).map(|(_, v)| v.parse().unwrap()).collect())
            .collect()
    }

    fn read_f64(f: &hdf5::File, name: &str) -> (Vec<usize>, Vec<f64>) {
        let ds = f.dataset(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        (ds.shape(), ds.read_raw::<f64>().unwrap())
    }

    /// Every `FILE:/DATASET` the `.xmf` names, with the dimensions it gives.
    fn xmf_items(xmf: &str) -> Vec<(Vec<usize>, String, String)> {
        xmf.split("<DataItem Dimensions=\"")
            .skip(1)
            .map(|s| {
                let dims = s[..s.find('"').unwrap()].split(' ').map(|d| d.parse().unwrap()).collect();
                let text = &s[s.find('>').unwrap() + 1..s.find("</DataItem>").unwrap()];
                let (file, ds) = text.split_once(":/").unwrap();
                (dims, file.to_string(), ds.to_string())
            })
            .collect()
    }

    #[test]
    fn writes_every_step_and_the_last_is_the_final_state_bit_for_bit() {
        let _files = one_at_a_time();
        let built = tiny_box("hdf5 = true\nstate = true", "").build(&Overrides::default()).unwrap();
        let n = built.sim.particles().len();
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path();
        run(built, out, None).unwrap();

        let mut files: Vec<String> = std::fs::read_dir(out.join("hdf5"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        files.sort();
        assert_eq!(
            files,
            ["step_000000000.h5", "step_000000010.h5", "step_000000020.h5"],
            "one file per output (the initial state first), no temporaries"
        );

        let last = hdf5::File::open(out.join("hdf5/step_000000020.h5")).unwrap();
        assert_eq!(last.attr("step").unwrap().read_scalar::<u64>().unwrap(), 20);
        let state = state_rows(out);
        assert_eq!(state.len(), n);
        let (shape, pos) = read_f64(&last, "particles/position");
        assert_eq!(shape, [n, 3]);
        let (_, vel) = read_f64(&last, "particles/velocity");
        let (_, omega) = read_f64(&last, "particles/angular_velocity");
        let (shape, radius) = read_f64(&last, "particles/radius");
        assert_eq!(shape, [n]);
        for (i, row) in state.iter().enumerate() {
            // state.csv: x,y,z,radius,vx,vy,vz,wx,wy,wz (shortest decimals that parse to the bits)
            let h5 =
                [&pos[3 * i..3 * i + 3], &[radius[i]][..], &vel[3 * i..3 * i + 3], &omega[3 * i..3 * i + 3]].concat();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&h5), bits(row), "particle {i}");
        }
        let id = last.dataset("particles/id").unwrap().read_raw::<u32>().unwrap();
        assert_eq!(id, (0..n as u32).collect::<Vec<_>>());
        // no binning controller: the type is the species
        let species = last.dataset("particles/species").unwrap().read_raw::<i32>().unwrap();
        assert_eq!(last.dataset("particles/type").unwrap().read_raw::<i32>().unwrap(), species);
        assert!(species.contains(&0) && species.contains(&1));

        // the .xmf: XML, three steps in time order, naming only datasets that exist as it says
        let xmf = std::fs::read_to_string(out.join("particles.xmf")).unwrap();
        assert!(xmf.contains("CollectionType=\"Temporal\"") && xmf.contains("TopologyType=\"Polyvertex\""));
        assert_eq!(xmf.matches("<Grid Name=\"step_").count(), 3);
        let items = xmf_items(&xmf);
        assert_eq!(items.len(), 3 * 7, "position and six attributes per step");
        for (dims, file, name) in &items {
            let f = hdf5::File::open(out.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
            assert_eq!(&f.dataset(name).unwrap_or_else(|e| panic!("{file}:/{name}: {e}")).shape(), dims);
        }
        let initial = hdf5::File::open(out.join("hdf5/step_000000000.h5")).unwrap();
        assert_eq!(initial.attr("time").unwrap().read_scalar::<f64>().unwrap(), 0.0);
        let first = hdf5::File::open(out.join("hdf5/step_000000010.h5")).unwrap();
        for (f, step) in [(&initial, 0), (&first, 10), (&last, 20)] {
            let time = f.attr("time").unwrap().read_scalar::<f64>().unwrap();
            assert!(xmf.contains(&format!(
                "<Grid Name=\"step_{step}\" GridType=\"Uniform\">\n        <Time Value=\"{time:e}\"/>"
            )));
        }
        if let Ok(py) = std::process::Command::new("python3")
            .args(["-c", "import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])"])
            .arg(out.join("particles.xmf"))
            .output()
        {
            assert!(py.status.success(), "particles.xmf is not XML: {}", String::from_utf8_lossy(&py.stderr));
        }
        if let Ok(dump) =
            std::process::Command::new("h5dump").arg("-H").arg(out.join("hdf5/step_000000020.h5")).output()
        {
            let text = String::from_utf8_lossy(&dump.stdout);
            assert!(dump.status.success(), "h5dump -H failed: {}", String::from_utf8_lossy(&dump.stderr));
            assert!(text.contains("DATASET \"position\"") && text.contains(&format!("( {n}, 3 )")), "{text}");
        }
    }

    #[test]
    fn with_a_binning_controller_the_type_is_the_size_class() {
        let _files = one_at_a_time();
        // glass (species 0) is 0.8 mm, sand (species 1) 0.4-0.6 mm: the edge at 0.7 mm makes
        // sand type 0 and glass type 1
        let scene = tiny_box("hdf5 = true", "\n[neighbor.controller]\nedges = [7.0e-4]\n");
        let ov = Overrides { neighbor: Some("multi-grid".into()), binning: Some("fixed".into()), ..Default::default() };
        let tmp = tempfile::tempdir().unwrap();
        run(scene.build(&ov).unwrap(), tmp.path(), None).unwrap();
        let f = hdf5::File::open(tmp.path().join("hdf5/step_000000020.h5")).unwrap();
        let species = f.dataset("particles/species").unwrap().read_raw::<i32>().unwrap();
        let ty = f.dataset("particles/type").unwrap();
        assert_eq!(ty.read_raw::<i32>().unwrap(), species.iter().map(|&s| 1 - s).collect::<Vec<_>>());
        // the edge as the controller holds it: moved onto the histogram's bin floor below glass
        let edges = ty.attr("binning_edges").unwrap().read_raw::<f64>().unwrap();
        assert!(edges.len() == 1 && edges[0] > 6.0e-4 && edges[0] <= 8.0e-4, "{edges:?}");
    }

    /// A run stopped after its checkpoint at step 20 (with a file written after it, at 30,
    /// that the restart writes again) and restarted to step 40 leaves the same files and the same
    /// `.xmf`, byte for byte, as the run that never stopped.
    #[test]
    fn a_restarted_run_appends_to_the_series_of_the_run_it_continues() {
        let _files = one_at_a_time();
        let scene = || tiny_box("hdf5 = true\ncheckpoint_interval = 20", "");
        let steps = |n| Overrides { steps: Some(n), ..Default::default() };
        let whole = tempfile::tempdir().unwrap();
        run(scene().build(&steps(40)).unwrap(), whole.path(), None).unwrap();

        // stopped after step 30's file, with step 20's checkpoint its last (a kill at 30)
        let split = tempfile::tempdir().unwrap();
        run(scene().build(&steps(20)).unwrap(), split.path(), None).unwrap();
        let late = "hdf5/step_000000030.h5";
        std::fs::copy(whole.path().join(late), split.path().join(late)).unwrap();
        let mut restarted = scene().build(&steps(40)).unwrap();
        let resumed = polydem::checkpoint::resume(&split.path().join("checkpoint.bin"), &mut restarted).unwrap();
        assert_eq!(resumed.step, 20);
        run(restarted, split.path(), Some(resumed)).unwrap();

        let listing = |dir: &Path| {
            let mut v: Vec<String> = std::fs::read_dir(dir.join("hdf5"))
                .unwrap()
                .map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect();
            v.sort();
            v
        };
        assert_eq!(listing(split.path()), listing(whole.path()));
        assert_eq!(listing(whole.path()).len(), 5);
        let xmf = |dir: &Path| std::fs::read_to_string(dir.join("particles.xmf")).unwrap();
        assert_eq!(xmf(split.path()), xmf(whole.path()));
        assert_eq!(xmf(whole.path()).matches("<Grid Name=\"step_").count(), 5);
    }
}
