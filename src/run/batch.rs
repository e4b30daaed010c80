//! A batch of replicate runs (`polydem run --replicates R`): one scene run R times with the
//! seeds K, K+1, .., K+R−1 (`--seed`), each into its own folder `DIR/rep-<r>` as a child
//! `polydem run` process (a crash or a guard stop in one leaves the others), as many at once
//! as the threads allow; then the statistics of every probe column across the runs that
//! ended well ([`crate::replicates`]), under `DIR/replicates/`.

use crate::atomic_file::{self, Durability};
use crate::error::SceneError;
use crate::replicates::{Interval, Replicates};
use crate::run::interrupt::Interrupt;
use crate::scene::RunPlan;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// The most replicates one batch may ask for.
pub const MAX_REPLICATES: u32 = 10_000;

/// One run of the batch.
#[derive(Clone, Debug, PartialEq)]
pub struct Replicate {
    /// 1-based: its folder is `rep-<index>`.
    pub index: u32,
    pub seed: u64,
    pub dir: PathBuf,
}

/// How a replicate ended: its exit code (None: ended by a signal) and its last lines of
/// standard error.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub replicate: Replicate,
    pub code: Option<i32>,
    pub stderr: String,
}

impl Outcome {
    pub fn ok(&self) -> bool {
        self.code == Some(0)
    }
}

/// The replicates of a batch: `count` runs from `first_seed` into `dir/rep-1..count`.
pub fn replicates(dir: &Path, count: u32, first_seed: u64) -> Result<Vec<Replicate>, SceneError> {
    if !(2..=MAX_REPLICATES).contains(&count) {
        return Err(SceneError::new(
            "--replicates",
            format!("must be between 2 and {MAX_REPLICATES} (an interval needs two runs), got {count}"),
        ));
    }
    if first_seed.checked_add(u64::from(count) - 1).is_none() {
        return Err(SceneError::new("--seed", format!("{first_seed} + {count} replicates overflows a 64-bit seed")));
    }
    Ok((1..=count)
        .map(|index| Replicate {
            index,
            seed: first_seed + u64::from(index - 1),
            dir: dir.join(format!("rep-{index}")),
        })
        .collect())
}

/// How many runs go at once and how many threads each gets, from `threads` in all: every run
/// gets at least one, and no more runs go at once than there are.
pub fn schedule(count: u32, threads: usize) -> (usize, usize) {
    let at_once = (count as usize).clamp(1, threads.max(1));
    (at_once, (threads / at_once).max(1))
}

/// Runs every replicate as `exe run SCENE <shared> --seed S --out DIR --threads T`, at most
/// `at_once` together, and waits for them all. The children run in their own process group,
/// so a Ctrl-C reaches this process only: the first SIGINT or SIGTERM (`interrupt`) is passed
/// on to the running children as SIGTERM, which stop after a whole step with a checkpoint, and
/// no further replicate starts. `report` hears each one's end as it comes.
pub fn run_all(
    exe: &Path,
    scene: &Path,
    shared: &[OsString],
    runs: &[Replicate],
    (at_once, threads): (usize, usize),
    interrupt: &Interrupt,
    mut report: impl FnMut(&Outcome),
) -> std::io::Result<Vec<Outcome>> {
    let mut pending = runs.iter();
    let mut running: Vec<(Replicate, Child, StderrReader)> = Vec::new();
    let mut done = Vec::new();
    let mut forwarded = false;
    loop {
        while running.len() < at_once && !interrupt.requested() {
            let Some(r) = pending.next() else { break };
            let mut child = spawn(exe, scene, shared, r, threads)?;
            let reader = read_stderr(&mut child);
            running.push((r.clone(), child, reader));
        }
        if running.is_empty() {
            break;
        }
        if interrupt.requested() && !forwarded {
            for (_, child, _) in &running {
                terminate(child);
            }
            forwarded = true;
        }
        let mut k = 0;
        while k < running.len() {
            match running[k].1.try_wait()? {
                Some(status) => {
                    let (replicate, _, reader) = running.swap_remove(k);
                    let stderr = reader.join().unwrap_or_default();
                    let outcome = Outcome { replicate, code: status.code(), stderr };
                    report(&outcome);
                    done.push(outcome);
                }
                None => k += 1,
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    done.sort_by_key(|o| o.replicate.index);
    Ok(done)
}

fn spawn(exe: &Path, scene: &Path, shared: &[OsString], r: &Replicate, threads: usize) -> std::io::Result<Child> {
    use std::os::unix::process::CommandExt;
    Command::new(exe)
        .arg("run")
        .arg(scene)
        .args(shared)
        .arg("--seed")
        .arg(r.seed.to_string())
        .arg("--out")
        .arg(&r.dir)
        .arg("--threads")
        .arg(threads.to_string())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .process_group(0)
        .spawn()
}

/// Asks a child to stop as `polydem run` stops on SIGTERM.
fn terminate(child: &Child) {
    let Ok(pid) = libc::pid_t::try_from(child.id()) else { return };
    // SAFETY: kill(2) takes no pointers; `pid` is a child this process spawned and has not
    // yet reaped (it is in `running`), so the number cannot name another process.
    unsafe {
        libc::kill(pid, libc::SIGTERM);
    }
}

/// A child's standard error, read to its end as it comes (a full pipe would block the child).
type StderrReader = std::thread::JoinHandle<String>;

fn read_stderr(child: &mut Child) -> StderrReader {
    let pipe = child.stderr.take();
    std::thread::spawn(move || {
        let mut text = String::new();
        if let Some(mut e) = pipe {
            let _ = std::io::Read::read_to_string(&mut e, &mut text);
        }
        text
    })
}

/// The statistics of one probe column (one bin of a bins probe) across the runs.
#[derive(Clone, Debug)]
pub struct ColumnStats {
    pub probe: String,
    pub column: String,
    pub bin: Option<usize>,
    /// The per-step table (`polydem replicates`' CSV).
    pub file: PathBuf,
    /// At the last step every run reached.
    pub step: u64,
    pub time: f64,
    pub last: Interval,
}

/// For every probe of `plan` and each of its value columns (each bin of a bins probe), the
/// per-step mean and interval across the `dirs` (runs that ended well), written to
/// `out/<probe>-<column>[-bin<k>].csv` as `polydem replicates` writes it, and the interval at
/// the last shared step.
pub fn statistics(plan: &RunPlan, dirs: &[PathBuf], out: &Path) -> Result<Vec<ColumnStats>, StatsError> {
    let mut stats = Vec::new();
    if plan.probes.is_empty() {
        return Ok(stats);
    }
    std::fs::create_dir_all(out).map_err(|e| StatsError::Io { path: out.to_path_buf(), source: e })?;
    for probe in &plan.probes {
        let files: Vec<PathBuf> = dirs.iter().map(|d| d.join(format!("probe-{}.csv", probe.name()))).collect();
        let bins: Vec<Option<usize>> = match probe.bin_count() {
            Some(n) => (0..n).map(Some).collect(),
            None => vec![None],
        };
        for column in probe.value_columns(&plan.free_species) {
            for &bin in &bins {
                let key = bin.map(|b| b.to_string());
                let r =
                    Replicates::read(&files, &column, key.as_deref().map(|k| ("bin", k))).map_err(StatsError::Read)?;
                let suffix = bin.map_or(String::new(), |b| format!("-bin{b}"));
                let file = out.join(file_name(&format!("{}-{column}{suffix}.csv", probe.name())));
                atomic_file::write_bytes(&file, Durability::Process, r.csv().as_bytes())
                    .map_err(|e| StatsError::Io { path: file.clone(), source: e })?;
                let k = r.steps.len() - 1;
                let last = Interval::of(&r.values.iter().map(|v| v[k]).collect::<Vec<_>>());
                stats.push(ColumnStats {
                    probe: probe.name().to_string(),
                    column: column.clone(),
                    bin,
                    file,
                    step: r.steps[k],
                    time: r.times[k],
                    last,
                });
            }
        }
    }
    Ok(stats)
}

/// A column name (a species' name may be in it) made a plain file name.
fn file_name(name: &str) -> String {
    name.chars().map(|c| if c.is_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect()
}

/// The table of the last shared step: probe, column, bin, step, time, n, mean, sd and the
/// interval, one row per column.
pub fn last_step_csv(stats: &[ColumnStats]) -> String {
    let mut out = String::from("probe,column,bin,step,time,n,mean,sd,half_width_95\n");
    for s in stats {
        out.push_str(&format!(
            "{},{},{},{},{:e},{},{:e},{:e},{:e}\n",
            crate::csv::field(&s.probe),
            crate::csv::field(&s.column),
            s.bin.map_or(String::new(), |b| b.to_string()),
            s.step,
            s.time,
            s.last.n,
            s.last.mean,
            s.last.sd,
            s.last.half_width
        ));
    }
    out
}

/// Why the statistics could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum StatsError {
    #[error("{0}")]
    Read(SceneError),
    #[error("cannot write `{}`: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_follow_on_from_the_first_and_folders_are_numbered_from_one() {
        let r = replicates(Path::new("d"), 3, 7).unwrap();
        let got: Vec<(u32, u64, PathBuf)> = r.into_iter().map(|r| (r.index, r.seed, r.dir)).collect();
        assert_eq!(got, [(1, 7, "d/rep-1".into()), (2, 8, "d/rep-2".into()), (3, 9, "d/rep-3".into())]);
        assert!(replicates(Path::new("d"), 1, 1).unwrap_err().to_string().contains("--replicates"));
        assert!(replicates(Path::new("d"), 3, u64::MAX - 1).unwrap_err().to_string().contains("--seed"));
    }

    #[test]
    fn the_threads_are_shared_among_the_runs_at_once() {
        assert_eq!(schedule(3, 2), (2, 1));
        assert_eq!(schedule(3, 16), (3, 5));
        assert_eq!(schedule(5, 1), (1, 1));
        assert_eq!(schedule(2, 0), (1, 1));
    }
}
