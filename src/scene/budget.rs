//! Limits checked before anything is allocated or written: the memory a scene needs against
//! what the process may use, the step count, the files and bytes its outputs take against the
//! free space where they go, and a time step at which particles cannot jump past each other.
//! Every estimate lives here, so `polydem check` prints the numbers `run` refuses on.

use super::placement::Origin;
use super::RunPlan;
use crate::error::SceneError;
use crate::particles::ParticleInit;
use glam::DVec3;
use std::mem::size_of;
use std::path::Path;

/// The most time steps a run may take: at 1 ns per particle-step a million-particle scene
/// would take 30 years; a larger count is a mistake in `end_time` or the time step.
pub const MAX_STEPS: u64 = 1_000_000_000_000;

/// The largest share of the smallest radius the fastest particle (the fastest initial particle
/// or moving wall particle, plus free fall across the domain) may move in one step: two such
/// particles meeting head-on then close at most a diameter per step, half of what takes them
/// through each other unseen; a coarser step steps over contacts rather than resolving them
/// (the stability guard still stops a run between, where an overlap grows too large).
pub const MAX_STEP_SHARE: f64 = 1.0;

/// The longest scene `name` (bytes): it names the output folder and every output file.
pub const MAX_NAME_BYTES: usize = 200;

/// The most worker threads `--threads` may ask for: more only costs the time to start them.
pub const MAX_THREADS: usize = 1024;

/// Test hook: a memory limit in bytes that replaces the process's own (cgroup, ulimit,
/// physical memory).
pub const MEMORY_LIMIT_ENV: &str = "POLYDEM_MEMORY_LIMIT";

/// Test hook: the free bytes of the output file system, in place of `statvfs`'s answer.
pub const DISK_FREE_ENV: &str = "POLYDEM_DISK_FREE";

/// Neighbor-list entries per particle the estimate allows for (partner and owner index each):
/// a dense monodisperse packing has about 7 within 2 r + skin on its half list; the rest is
/// room for small particles around large ones.
const LIST_ENTRIES_PER_PARTICLE: u64 = 48;

/// Contacts per particle the estimate allows for (force, torques, history: about 16 words).
const CONTACTS_PER_PARTICLE: u64 = 8;

/// Bytes a run holds per particle: the `Particles` arrays, the build's copy (`ParticleInit`
/// and its origin), the rebuild tracker's reference positions and the sort's permutations, the
/// neighbor list and the contact arrays.
pub const BYTES_PER_PARTICLE: u64 = (5 * size_of::<DVec3>() + 4 * 8 + 2 + 1 + 4) as u64
    + (size_of::<ParticleInit>() + size_of::<Origin>()) as u64
    + (size_of::<DVec3>() + 2 * 4) as u64
    + LIST_ENTRIES_PER_PARTICLE * 8
    + CONTACTS_PER_PARTICLE * 128;

/// Bytes per gas cell of the padded grid: about 50 f64 fields (velocities, void fractions,
/// rates, the stage's copies, the coupling's deposits) and the pressure matrix (7 entries and
/// their indices), rounded up.
pub const BYTES_PER_GAS_CELL: u64 = 640;

/// Bytes of one particle file per particle (position, vertex cell, radius, species, id,
/// velocity and angular velocity: 105 in a `.vtu`, 96 in legacy VTK), of one `.pvd` entry, of
/// one gas snapshot per cell (void fraction, pressure, velocity), and of one time-series or
/// probe row; the headers are in `FILE_OVERHEAD`.
const VTK_BYTES_PER_PARTICLE: u64 = 105;
const PVD_BYTES_PER_ENTRY: u64 = 128;
const VTK_BYTES_PER_GAS_CELL: u64 = 40;
const ROW_BYTES: u64 = 512;
const FILE_OVERHEAD: u64 = 4096;
/// `state.csv` per particle (eleven numbers in text) and a checkpoint per particle (every
/// field, histories).
const STATE_BYTES_PER_PARTICLE: u64 = 256;
const CHECKPOINT_BYTES_PER_PARTICLE: u64 = 512;

/// A limit and where it comes from (for the message).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Limit {
    pub bytes: u64,
    pub source: String,
}

/// The memory this process may use: the smallest of the cgroup limit (v2 or v1), the address
/// space ulimit and physical memory, or `POLYDEM_MEMORY_LIMIT` where it is set.
pub fn memory_limit() -> Result<Option<Limit>, SceneError> {
    if let Some(hook) = env_bytes(MEMORY_LIMIT_ENV)? {
        return Ok(Some(hook));
    }
    let read = |path: &str| std::fs::read_to_string(path).ok();
    let number = |text: Option<String>| text.and_then(|t| t.trim().parse::<u64>().ok());
    let candidates = [
        number(read("/sys/fs/cgroup/memory.max")).map(|b| (b, "the cgroup limit (memory.max)")),
        number(read("/sys/fs/cgroup/memory/memory.limit_in_bytes")).map(|b| (b, "the cgroup limit (v1)")),
        read("/proc/self/limits").and_then(|t| address_space_limit(&t)).map(|b| (b, "ulimit -v")),
        read("/proc/meminfo").and_then(|t| mem_total(&t)).map(|b| (b, "physical memory")),
    ];
    Ok(candidates.into_iter().flatten().min_by_key(|c| c.0).map(|(bytes, s)| Limit { bytes, source: s.into() }))
}

/// A byte count from a test hook's environment variable.
fn env_bytes(var: &str) -> Result<Option<Limit>, SceneError> {
    match std::env::var(var) {
        Err(_) => Ok(None),
        Ok(v) => match v.trim().parse::<u64>() {
            Ok(bytes) => Ok(Some(Limit { bytes, source: format!("{var} = {bytes}") })),
            Err(_) => Err(SceneError::new(var, format!("must be a number of bytes, got `{v}`"))),
        },
    }
}

/// The soft `Max address space` of `/proc/self/limits` (None when unlimited).
fn address_space_limit(limits: &str) -> Option<u64> {
    let line = limits.lines().find(|l| l.starts_with("Max address space"))?;
    line["Max address space".len()..].split_whitespace().next()?.parse().ok()
}

/// `MemTotal` of `/proc/meminfo`, in bytes.
fn mem_total(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: u64 = line["MemTotal:".len()..].split_whitespace().next()?.parse().ok()?;
    kb.checked_mul(1024)
}

/// The memory a scene needs, checked block by block as its particles are counted, before
/// each block allocates them.
pub(super) struct Budget {
    limit: Option<Limit>,
    /// The gas grid's bytes and the key that sets its size.
    gas: Option<(u64, &'static str)>,
}

impl Budget {
    pub(super) fn new(limit: Option<Limit>, gas: Option<(u64, &'static str)>) -> Result<Self, SceneError> {
        let b = Budget { limit, gas };
        if let (Some((bytes, key)), Some(l)) = (b.gas, &b.limit) {
            if bytes > l.bytes {
                return Err(SceneError::new(
                    key,
                    format!(
                        "the gas grid alone needs about {} of memory, more than the {} this process may use \
                         ({}): coarsen the grid, or run where more memory is available",
                        human(bytes),
                        human(l.bytes),
                        l.source
                    ),
                ));
            }
        }
        Ok(b)
    }

    /// The estimated bytes of a run with `particles` particles (and this budget's gas).
    pub(super) fn bytes(&self, particles: usize) -> u64 {
        (particles as u64).saturating_mul(BYTES_PER_PARTICLE).saturating_add(self.gas.map_or(0, |g| g.0))
    }

    pub(super) fn limit(&self) -> Option<&Limit> {
        self.limit.as_ref()
    }

    /// Refuses, naming `key`, a scene of `particles` particles plus `extra` transient bytes
    /// (a CSV file's text) that would need more memory than the process may use.
    pub(super) fn admit(&self, particles: usize, extra: u64, key: &str) -> Result<(), SceneError> {
        let Some(l) = &self.limit else { return Ok(()) };
        let need = self.bytes(particles).saturating_add(extra);
        if need <= l.bytes {
            return Ok(());
        }
        let gas = self.gas.map_or(String::new(), |(b, k)| format!(" and {} for the gas grid ({k})", human(b)));
        Err(SceneError::new(
            key,
            format!(
                "the scene would need about {} of memory ({particles} particles at {BYTES_PER_PARTICLE} B each{gas}), \
                 more than the {} this process may use ({}): lower the particle count, or run where more memory \
                 is available",
                human(need),
                human(l.bytes),
                l.source
            ),
        ))
    }
}

/// Reserves room for `n` more items, turning an allocation failure (past the estimate) into
/// an error naming `key` and the bytes asked for instead of an abort.
pub(super) fn reserve<T>(v: &mut Vec<T>, n: usize, key: &str) -> Result<(), SceneError> {
    v.try_reserve_exact(n).map_err(|e| {
        let bytes = (n as u64).saturating_mul(size_of::<T>() as u64);
        SceneError::new(key, format!("cannot allocate {} for {n} particles: {e}", human(bytes)))
    })
}

/// The step count of `end_time` at `dt`, refused where it is not finite or above
/// [`MAX_STEPS`] (the float-to-integer cast would saturate).
pub(super) fn steps_for(end_time: f64, dt: f64) -> Result<u64, SceneError> {
    let n = (end_time / dt).ceil();
    if n.is_finite() && n <= MAX_STEPS as f64 {
        return Ok(n as u64);
    }
    Err(SceneError::new(
        "run.end_time",
        format!(
            "{end_time:e} s at dt = {dt:e} s is {n:e} steps, more than the limit of {MAX_STEPS:e}: lower \
             run.end_time"
        ),
    ))
}

/// Refuses a step count above [`MAX_STEPS`] given by `key`.
pub(super) fn check_steps(steps: u64, key: &str) -> Result<(), SceneError> {
    if steps > MAX_STEPS {
        return Err(SceneError::new(key, format!("{steps} steps is more than the limit of {MAX_STEPS:e}")));
    }
    Ok(())
}

/// Refuses a time step at which a particle at `speed` moves more than [`MAX_STEP_SHARE`] of
/// the smallest radius `r_min` per step. `key` is the setting that chose dt; `stiffness` the
/// key of the limiting pair's stiffness.
pub(super) fn check_step_share(
    speed: f64,
    dt: f64,
    r_min: f64,
    key: &str,
    limiting: &str,
    stiffness: &str,
) -> Result<(), SceneError> {
    let step = speed * dt;
    if step <= MAX_STEP_SHARE * r_min {
        return Ok(());
    }
    Err(SceneError::new(
        key,
        format!(
            "at the fastest speed {speed:.3e} m/s (initial velocities, free fall, moving walls) a particle moves {step:.3e} m per step of dt = {dt:.3e} s, \
             more than {MAX_STEP_SHARE} of the smallest radius {r_min:.3e} m, so contacts would be stepped over: \
             lower dt (run.dt, or raise run.dt_ratio), stiffen the {limiting} pair (its {stiffness}), or lower the \
             speeds (initial velocities and temperature, gravity, moving walls)"
        ),
    ))
}

/// The files and bytes a run's outputs take.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct OutputVolume {
    pub files: u64,
    pub bytes: u64,
}

/// An upper estimate of what `run` writes for `plan`: one snapshot per output step (every
/// `output.interval` steps, and the final state), rows of the series and probes, the state
/// file, the checkpoint (one, replaced) and the summary.
pub fn output_volume(plan: &RunPlan, particles: usize, gas_cells: usize) -> OutputVolume {
    let snapshots = match plan.output_interval {
        0 => 1,
        k => plan.steps / k + 2,
    };
    let n = particles as u64;
    let mut per_snapshot = OutputVolume::default();
    let add = |v: &mut OutputVolume, files: u64, bytes: u64| {
        v.files += files;
        v.bytes = v.bytes.saturating_add(bytes.saturating_add(files * FILE_OVERHEAD));
    };
    if plan.vtk {
        add(&mut per_snapshot, 1, n * VTK_BYTES_PER_PARTICLE);
        if gas_cells > 0 {
            add(&mut per_snapshot, 1, gas_cells as u64 * VTK_BYTES_PER_GAS_CELL);
        }
    }
    if plan.hdf5 {
        add(&mut per_snapshot, 1, n * (VTK_BYTES_PER_PARTICLE + 4));
    }
    let mut total = OutputVolume {
        files: per_snapshot.files.saturating_mul(snapshots),
        bytes: per_snapshot.bytes.saturating_mul(snapshots),
    };
    if plan.vtk && plan.particle_format == crate::io::ParticleFormat::Vtu {
        // the collection, rewritten whole at every snapshot: its last size counts
        add(&mut total, 1, snapshots.saturating_mul(PVD_BYTES_PER_ENTRY));
    }
    let rows = (plan.csv as u64 + plan.probes.len() as u64).saturating_mul(snapshots).saturating_mul(ROW_BYTES);
    add(&mut total, plan.csv as u64 + plan.probes.len() as u64 + 1, rows);
    if plan.state {
        add(&mut total, 1, n * STATE_BYTES_PER_PARTICLE);
    }
    if plan.checkpoint_interval > 0 {
        add(&mut total, 1, n * CHECKPOINT_BYTES_PER_PARTICLE);
    }
    total
}

/// The free bytes of the file system that will hold `dir` (its nearest existing ancestor),
/// or `POLYDEM_DISK_FREE` where it is set; None where the system does not say.
pub fn disk_free(dir: &Path) -> Result<Option<Limit>, SceneError> {
    if let Some(hook) = env_bytes(DISK_FREE_ENV)? {
        return Ok(Some(hook));
    }
    let absolute = std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf());
    let Some(existing) = absolute.ancestors().find(|a| a.exists()) else { return Ok(None) };
    Ok(statvfs_free(existing).map(|bytes| Limit { bytes, source: format!("free on {}", existing.display()) }))
}

#[cfg(unix)]
fn statvfs_free(dir: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    let mut s = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: `c` is a NUL-terminated path and `s` is written by statvfs before it is read
    // (only when it returns 0).
    let s = unsafe {
        if libc::statvfs(c.as_ptr(), s.as_mut_ptr()) != 0 {
            return None;
        }
        s.assume_init()
    };
    (s.f_bavail as u64).checked_mul(s.f_frsize as u64)
}

#[cfg(not(unix))]
fn statvfs_free(_: &Path) -> Option<u64> {
    None
}

/// Refuses outputs of `volume` that would not fit in the free space where `out` goes.
pub fn check_disk(volume: OutputVolume, out: &Path) -> Result<(), SceneError> {
    let Some(free) = disk_free(out)? else { return Ok(()) };
    if volume.bytes <= free.bytes {
        return Ok(());
    }
    Err(SceneError::new(
        "output.interval",
        format!(
            "the run would write about {} in {} files to `{}`, more than the {} there ({}): raise output.interval, \
             turn off output.vtk, run fewer steps, or choose another --out",
            human(volume.bytes),
            volume.files,
            out.display(),
            human(free.bytes),
            free.source
        ),
    ))
}

/// Bytes in words a person reads (GB are 10⁹ bytes).
pub fn human(bytes: u64) -> String {
    let b = bytes as f64;
    match bytes {
        0..1_000_000 => format!("{:.1} kB", b / 1e3),
        1_000_000..1_000_000_000 => format!("{:.1} MB", b / 1e6),
        _ => format!("{:.2} GB", b / 1e9),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_overflow_is_refused_not_saturated() {
        assert_eq!(steps_for(1.0, 0.25).unwrap(), 4);
        let e = steps_for(1e300, 1e-5).unwrap_err();
        assert_eq!(e.key, "run.end_time");
        assert!(e.message.contains("more than the limit"), "{}", e.message);
    }

    #[test]
    fn proc_files_are_read() {
        let limits = "Limit                     Soft Limit           Hard Limit           Units\n\
                      Max address space         4294967296           unlimited            bytes\n";
        assert_eq!(address_space_limit(limits), Some(4294967296));
        let unlimited = "Max address space         unlimited            unlimited            bytes\n";
        assert_eq!(address_space_limit(unlimited), None);
        assert_eq!(mem_total("MemTotal:       24683768 kB\nMemFree: 1 kB\n"), Some(24683768 * 1024));
    }

    #[test]
    fn budget_refuses_above_the_limit_with_the_estimate() {
        let b = Budget::new(Some(Limit { bytes: 1_000_000_000, source: "test".into() }), None).unwrap();
        assert!(b.admit(1000, 0, "init[0]").is_ok());
        let e = b.admit(40_000_000, 0, "init[0].region").unwrap_err();
        assert_eq!(e.key, "init[0].region");
        assert!(e.message.contains("GB of memory"), "{}", e.message);
        let gas = Budget::new(Some(Limit { bytes: 1000, source: "test".into() }), Some((10_000, "gas.cells")));
        assert_eq!(gas.err().unwrap().key, "gas.cells");
    }
}
