//! A run folder holds one run. A run starts in a folder that holds no other run's files (none
//! at all, or only files polydem does not write), continues the run there (`--restart`: the
//! same scene as the manifest's), or replaces it when told to (`--overwrite`: exactly the files
//! its `run.json` lists go, its checkpoint only once the new run has written its own or has
//! ended). Anything else is refused as bad input, naming the folder, what it holds and the
//! flags that would use it. The [`Manifest`] then lists every file the run writes.

use super::io_error;
use super::manifest::{self, Gap, Manifest, Session};
use crate::atomic_file;
use crate::checkpoint;
use crate::error::{RunError, SceneError};
use crate::scene::RunPlan;
use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

/// The files polydem writes at the top of a run folder, besides `probe-<name>.csv`.
const TOP_FILES: [&str; 8] = [
    manifest::FILE_NAME,
    "summary.json",
    "series.csv",
    checkpoint::FILE_NAME,
    "state.csv",
    "decisions.csv",
    "particles.xmf",
    crate::io::pvd::FILE_NAME,
];

/// Its folders of snapshots.
const SNAPSHOT_DIRS: [&str; 3] = ["vtk", "gas", "hdf5"];

/// The final state of a session, gone when the run goes on past it.
const STATE_FILE: &str = "state.csv";

/// How a run means to use its folder (the command line's flags).
#[derive(Clone, Copy, Debug)]
pub enum Claim<'a> {
    /// A new run: the folder must hold no other run's files.
    Fresh,
    /// A new run that replaces the one in the folder (`--overwrite`).
    Overwrite,
    /// Continuing, from its checkpoint `checkpoint` at `step`, the run of this scene (`--restart`).
    Restart { checkpoint: &'a Path, step: u64 },
}

/// A claimed run folder: what the run found there and its manifest.
pub struct RunFolder {
    dir: PathBuf,
    /// The scene's [`crate::sim::Simulation::fingerprint`], which its checkpoints carry.
    fingerprint: u64,
    manifest: Manifest,
    /// Files removed when the run opens the folder: an overwritten run's, or a continued
    /// run's final state.
    replaced: Vec<String>,
    /// What the run it continues wrote.
    continues: Option<Continued>,
}

/// The run a restart continues: its checkpoint's step, the interval of its rows and its files.
struct Continued {
    step: u64,
    interval: u64,
    files: BTreeSet<String>,
}

/// The polydem files in a folder: outputs (relative names, the snapshot folders' files one by
/// one) and the temporary files of writes a killed run left unfinished.
#[derive(Default)]
struct Contents {
    outputs: Vec<String>,
    leftovers: Vec<PathBuf>,
}

impl RunFolder {
    /// Decides whether a run of `plan` (whose scene has `fingerprint`) may write in `dir` as
    /// `claim` says; writes nothing. The error names the folder, what it holds and what to do.
    pub fn claim(dir: &Path, claim: Claim, plan: &RunPlan, fingerprint: u64) -> Result<Self, SceneError> {
        not_a_file(dir)?;
        let found = Contents::scan(dir);
        let refuse = |what: String| SceneError::new("--out", format!("`{}` {what}", dir.display()));
        let hex = format!("{fingerprint:016x}");
        let (from_step, checkpoint_dir) = match claim {
            Claim::Restart { checkpoint, step } => (step, checkpoint.parent()),
            _ => (0, None),
        };
        let session = Session::now(from_step, plan.output_interval);
        let mut folder = RunFolder {
            dir: dir.to_path_buf(),
            fingerprint,
            manifest: Manifest {
                scene: plan.name.clone(),
                fingerprint: hex.clone(),
                seeds: plan.seeds.clone(),
                sessions: vec![session.clone()],
                files: BTreeSet::new(),
                kept: BTreeSet::new(),
                gaps: Vec::new(),
            },
            replaced: Vec::new(),
            continues: None,
        };
        let manifest = Manifest::read(dir);
        if manifest.is_none() && found.outputs.is_empty() {
            return Ok(folder.with_leftovers(found));
        }
        let checkpoint = dir.join(checkpoint::FILE_NAME);
        let restart_hint = match checkpoint.exists() {
            true => format!("continue it with `--restart {}`, ", checkpoint.display()),
            false => String::new(),
        };
        let old = match (manifest, claim) {
            (Some(Err(e)), _) => {
                return Err(refuse(format!(
                    "holds a {} that cannot be read ({e}), so which files are a run's is not known: remove the \
                     folder's polydem files yourself or choose another --out",
                    manifest::FILE_NAME
                )))
            }
            (Some(Ok(old)), Claim::Fresh) => {
                return Err(refuse(format!(
                    "holds another run: {}; {restart_hint}replace it with `--overwrite` (which removes the files \
                     {} lists) or choose another --out",
                    describe_run(&old),
                    manifest::FILE_NAME
                )))
            }
            (None, Claim::Fresh | Claim::Overwrite) => {
                return Err(refuse(format!(
                    "holds the outputs of a run without a {} (an older polydem's?): {}; {restart_hint}or remove them \
                     yourself (--overwrite removes only the files a {0} lists), or choose another --out",
                    manifest::FILE_NAME,
                    describe(&found.outputs)
                )))
            }
            (None, Claim::Restart { .. }) => {
                if !same_dir(checkpoint_dir, dir) {
                    return Err(refuse(format!(
                        "holds the outputs of another run, without a {}: {}; restart into the checkpoint's own \
                         folder or an empty one",
                        manifest::FILE_NAME,
                        describe(&found.outputs)
                    )));
                }
                // a run of an older polydem continued: its outputs become this run's
                let mut m = folder.manifest.clone();
                m.files = found.outputs.iter().cloned().collect();
                m.sessions.clear();
                m
            }
            (Some(Ok(old)), Claim::Overwrite) => {
                let m = &mut folder.manifest;
                for file in old.files.union(&old.kept) {
                    if file == checkpoint::FILE_NAME && checkpoint.exists() {
                        m.kept.insert(file.clone());
                    } else {
                        folder.replaced.push(file.clone());
                    }
                }
                return Ok(folder.with_leftovers(found));
            }
            (Some(Ok(old)), Claim::Restart { .. }) => {
                if old.fingerprint != hex {
                    return Err(refuse(format!(
                        "holds a run of another scene, or of this one before its physics or initial state changed: \
                         {}, scene fingerprint {}, the checkpoint's is {hex}; restart into the checkpoint's \
                         own folder or an empty one",
                        describe_run(&old),
                        old.fingerprint
                    )));
                }
                old
            }
        };
        // a restart: the run goes on with the manifest of the run it continues
        let interval = old.sessions.last().map_or(plan.output_interval, |s| s.output_interval);
        folder.continues = Some(Continued { step: from_step, interval, files: old.files.clone() });
        folder.manifest = old;
        folder.manifest.sessions.push(session);
        // a checkpoint kept from an overwritten run of this scene is now this run's
        let kept = std::mem::take(&mut folder.manifest.kept);
        folder.manifest.files.extend(kept);
        if folder.manifest.files.remove(STATE_FILE) {
            folder.replaced.push(STATE_FILE.into());
        }
        Ok(folder.with_leftovers(found))
    }

    fn with_leftovers(mut self, found: Contents) -> Self {
        self.replaced.extend(found.leftovers.iter().filter_map(|p| Some(relative(p.strip_prefix(&self.dir).ok()?))));
        self
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// Readies the folder: removes the files the run replaces (an overwritten run's, a
    /// continued run's final state, unfinished writes of a killed one) and writes the manifest.
    pub fn open(&mut self) -> Result<(), RunError> {
        std::fs::create_dir_all(&self.dir).map_err(io_error(&self.dir))?;
        for file in std::mem::take(&mut self.replaced) {
            // a name a hand-edited manifest points outside the folder with is not the run's
            let Some(path) = inside(&self.dir, &file) else { continue };
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io_error(&path)(e)),
                _ => {}
            }
            if let Some(parent) = path.parent().filter(|p| *p != self.dir) {
                // the snapshot folder goes with its last file; one that holds others stays
                let _ = std::fs::remove_dir(parent);
            }
        }
        self.save()
    }

    /// Lists `paths` (in the folder) as the run's before they are written.
    pub fn will_write(&mut self, paths: &[&Path]) -> Result<(), RunError> {
        let mut new = false;
        for path in paths {
            new |= self.manifest.files.insert(self.relative(path));
        }
        if new {
            self.save()?;
        }
        Ok(())
    }

    /// `path` has been written: the file of the same name kept from an overwritten run is gone.
    pub fn wrote(&mut self, path: &Path) -> Result<(), RunError> {
        if self.manifest.kept.remove(&self.relative(path)) {
            self.save()?;
        }
        Ok(())
    }

    /// A continued run's files that are gone (snapshots after its checkpoint, removed by the
    /// restart) leave the list.
    pub fn forget_missing(&mut self) -> Result<(), RunError> {
        let before = self.manifest.files.len();
        let dir = &self.dir;
        self.manifest.files.retain(|f| inside(dir, f).is_some_and(|p| p.exists()));
        if self.manifest.files.len() != before {
            self.save()?;
        }
        Ok(())
    }

    /// Whether the time series at `path`, reopened by a restart with its last row at step
    /// `last`, lost rows that the run it continues wrote (every output interval up to its
    /// checkpoint, before it): the warning to give, with the gap recorded in the manifest.
    pub fn lost_rows(&mut self, path: &Path, last: Option<u64>) -> Result<Option<String>, RunError> {
        let file = self.relative(path);
        let Some(c) = self.continues.as_ref().filter(|c| c.files.contains(&file) && c.interval > 0) else {
            return Ok(None);
        };
        let (step, expected) = (c.step, c.step / c.interval * c.interval);
        if expected == 0 || last.is_some_and(|l| l >= expected) {
            return Ok(None);
        }
        self.manifest.gaps.push(Gap { file, after: last, to: expected, restart: step });
        self.save()?;
        let (holds, missing) = match last {
            Some(l) => (format!("ends at step {l}"), format!("after step {l} up to step {expected}")),
            None => ("is missing or holds no rows".into(), format!("up to step {expected}")),
        };
        Ok(Some(format!(
            "`{}` {holds}, but the run restarted at step {step} wrote a row every {} steps: the rows {missing} are \
             lost (the file was cut short or deleted); it goes on from step {step} with that gap, recorded in {}",
            path.display(),
            c.interval,
            manifest::FILE_NAME
        )))
    }

    /// A run that reached its end: files kept from an overwritten run go.
    pub fn finish(&mut self) -> Result<(), RunError> {
        if self.manifest.kept.is_empty() {
            return Ok(());
        }
        for file in std::mem::take(&mut self.manifest.kept) {
            if let Some(path) = inside(&self.dir, &file) {
                match std::fs::remove_file(&path) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io_error(&path)(e)),
                    _ => {}
                }
            }
        }
        self.save()
    }

    fn save(&self) -> Result<(), RunError> {
        let path = self.dir.join(manifest::FILE_NAME);
        self.manifest.write(&self.dir).map_err(io_error(&path))
    }

    /// `path`'s name in the manifest.
    fn relative(&self, path: &Path) -> String {
        relative(path.strip_prefix(&self.dir).unwrap_or(path))
    }
}

impl Contents {
    fn scan(dir: &Path) -> Self {
        let mut c = Contents::default();
        for (name, path, is_dir) in entries(dir) {
            if atomic_file::is_temp_name(&name) {
                c.leftovers.push(path);
            } else if is_dir && SNAPSHOT_DIRS.contains(&name.as_str()) {
                for (inner, path, _) in entries(&path) {
                    if atomic_file::is_temp_name(&inner) {
                        c.leftovers.push(path);
                    } else {
                        c.outputs.push(format!("{name}/{inner}"));
                    }
                }
            } else if !is_dir && (TOP_FILES.contains(&name.as_str()) || is_probe_file(&name)) {
                c.outputs.push(name);
            }
        }
        c.outputs.sort();
        c
    }
}

/// Refuses an output folder `dir` (`--out`) that is a file, or lies under one.
pub fn not_a_file(dir: &Path) -> Result<(), SceneError> {
    match dir.ancestors().find(|a| !a.as_os_str().is_empty() && a.exists()) {
        Some(a) if !a.is_dir() => {
            let under = if a == dir { String::new() } else { format!(" (`{}` would be under it)", dir.display()) };
            Err(SceneError::new(
                "--out",
                format!("`{}` is a file, not a folder{under}: name a folder for the outputs", a.display()),
            ))
        }
        _ => Ok(()),
    }
}

/// The entries of `dir` (none when it cannot be read), with whether each is a folder.
fn entries(dir: &Path) -> Vec<(String, PathBuf, bool)> {
    let Ok(read) = std::fs::read_dir(dir) else { return Vec::new() };
    read.flatten()
        .map(|e| (e.file_name().to_string_lossy().into_owned(), e.path(), e.file_type().is_ok_and(|t| t.is_dir())))
        .collect()
}

fn is_probe_file(name: &str) -> bool {
    name.starts_with("probe-") && name.ends_with(".csv")
}

/// A run as its manifest has it, for a refusal.
fn describe_run(m: &Manifest) -> String {
    let started = m.sessions.first().map_or(String::new(), |s| format!(", started {}", s.started));
    format!("{} (scene `{}`{started}) lists {}", manifest::FILE_NAME, m.scene, describe(&m.files))
}

/// A list of a folder's files in a line: the top ones by name, the snapshots counted.
fn describe<'a>(files: impl IntoIterator<Item = &'a String>) -> String {
    let (mut top, mut dirs) = (Vec::new(), std::collections::BTreeMap::new());
    for f in files {
        match f.split_once('/') {
            Some((dir, _)) => *dirs.entry(dir.to_string()).or_insert(0) += 1,
            None => top.push(f.clone()),
        }
    }
    top.extend(dirs.into_iter().map(|(d, n)| format!("{d}/ ({n} file{})", if n == 1 { "" } else { "s" })));
    if top.is_empty() {
        "no files".into()
    } else {
        top.join(", ")
    }
}

/// `file` (a manifest's name) under `dir`, if it names a path inside it.
fn inside(dir: &Path, file: &str) -> Option<PathBuf> {
    let path = Path::new(file);
    path.components().all(|c| matches!(c, Component::Normal(_))).then(|| dir.join(path))
}

fn relative(path: &Path) -> String {
    path.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

/// Whether the folder of a checkpoint is `dir`.
fn same_dir(checkpoint_dir: Option<&Path>, dir: &Path) -> bool {
    let checkpoint_dir = checkpoint_dir.filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    match (std::fs::canonicalize(checkpoint_dir), std::fs::canonicalize(dir)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}
