//! `polydem bench`: the same scene run with several neighbor strategies from the same
//! initial state, interleaved, reporting time per step (every repeat, its median, minimum and an
//! interval for the median), its split and the list statistics.

use crate::controller::litmus::LitmusPrediction;
use crate::controller::ControllerReport;
use crate::error::{Failure, SceneError};
use crate::gas::project::SolveTotals;
use crate::scene::{Overrides, Report, Scene};
use crate::stats::Summary;
use crate::timers::Stage;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// One strategy's result: the timings of every repetition, and the split and counts of the
/// best (counts are identical across them).
#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    pub neighbor: String,
    pub particles: usize,
    pub steps: u64,
    pub threads: usize,
    pub repeats: usize,
    /// Best wall time per step over the repetitions (`wall_per_step.min`).
    pub seconds_per_step: f64,
    /// Median wall time per step over the repetitions (`wall_per_step.median`).
    pub median_seconds_per_step: f64,
    /// Least CPU time per step over the repetitions (`cpu_per_step.min`): on a shared machine,
    /// where other work stretches the wall time, the steadier measure.
    pub cpu_seconds_per_step: Option<f64>,
    /// Wall seconds per step of each repetition (the whole timed loop over the steps).
    pub wall_per_step: Summary,
    /// CPU seconds per step of each repetition (every thread of the process; see
    /// [`cpu_seconds`]), `None` where the CPU clock cannot be read.
    pub cpu_per_step: Option<Summary>,
    pub ns_per_particle_step: f64,
    /// Stage times of the best repetition, per step.
    pub stage_seconds: BTreeMap<String, f64>,
    /// List entries at the end.
    pub neighbor_pairs: usize,
    /// Candidate pair tests over the timed steps.
    pub candidate_tests: u64,
    /// List builds in the timed steps (the warm-up step's first build not counted).
    pub rebuilds: u64,
    pub contacts: usize,
    pub state_hash: String,
    /// The binning controller's account of the timed steps (its overhead, regrids, builds;
    /// boxes and types at their end), when there is one.
    pub controller: Option<ControllerReport>,
    /// One list build from the final state timed alone (builds repeated for at least
    /// [`BUILD_TIMING_SECONDS`] a repetition; least wall and CPU over the repetitions): the
    /// search's own cost, which the step time dilutes by the builds' share of it.
    pub build_seconds: f64,
    pub build_cpu_seconds: Option<f64>,
    /// Wall and CPU seconds of one such build, each repetition.
    pub build_wall: Summary,
    pub build_cpu: Option<Summary>,
    /// Candidate pair tests of one such build.
    pub build_candidate_tests: u64,
    /// The pressure solves of the best repetition's timed steps (solves, their iterations
    /// and seconds), when the scene has a gas phase.
    pub pressure: Option<SolveTotals>,
}

/// How long the list builds timed alone after each repetition's steps run (many builds, so
/// that one slowed by other work on the machine weighs little).
pub const BUILD_TIMING_SECONDS: f64 = 0.2;

/// Everything one `bench` run measured.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// One object per strategy, in the order given.
    pub strategies: Vec<BenchResult>,
    /// N_SG / N_MG for each cutoff rule that was run with both grids.
    pub list_ratios: Vec<ListRatio>,
    /// List entries of the paper's rules predicted from the starting state, the scene's initial
    /// state or the `--from` checkpoint (generalized Appendix A, per box and homogeneous).
    pub litmus_prediction: Option<LitmusPrediction>,
    /// The clocks the timings were read from.
    pub clocks: Clocks,
    /// The machine's 1-minute load average before and after the runs (other work competing
    /// for the cores), `None` where `/proc/loadavg` cannot be read.
    pub load_average_1min: LoadAverage,
}

/// The clocks of the timings and their resolutions (from `clock_getres`; `None` off Unix).
#[derive(Clone, Debug, Serialize)]
pub struct Clocks {
    pub wall: &'static str,
    pub wall_resolution_seconds: Option<f64>,
    pub cpu: &'static str,
    pub cpu_resolution_seconds: Option<f64>,
}

impl Clocks {
    fn read() -> Clocks {
        Clocks {
            wall: "std::time::Instant (CLOCK_MONOTONIC on Linux) over the whole timed loop",
            wall_resolution_seconds: resolution(Clock::Wall),
            cpu: "clock_gettime(CLOCK_PROCESS_CPUTIME_ID) over the whole timed loop, every thread",
            cpu_resolution_seconds: resolution(Clock::Cpu),
        }
    }
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct LoadAverage {
    pub before: Option<f64>,
    pub after: Option<f64>,
}

/// The 1-minute load average (Linux's `/proc/loadavg`), `None` where it cannot be read.
pub fn load_average_1min() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg").ok()?.split_whitespace().next()?.parse().ok()
}

/// The litmus ratio of the seed's Eq. (3): single-grid over multi-grid list entries.
#[derive(Clone, Debug, Serialize)]
pub struct ListRatio {
    /// `paper` or `size-aware`.
    pub rule: &'static str,
    pub single_grid_pairs: usize,
    pub multi_grid_pairs: usize,
    pub measured: f64,
    /// Eq. (3) for two size classes spread homogeneously over the domain (paper rule, two
    /// species only).
    pub eq3_predicted: Option<f64>,
}

/// Eq. (3) from the scene's two species (count and volume fraction over the whole domain).
fn eq3_prediction(report: &Report) -> Option<f64> {
    use polydem_strategies::{litmus, SizeClass};
    let classes: Vec<SizeClass> = report
        .species
        .iter()
        .filter(|s| s.count > 0)
        .map(|s| SizeClass { radius: s.radius_max, count: s.count as f64, volume_fraction: s.volume_fraction })
        .collect();
    match classes[..] {
        [a, b] if a.radius >= b.radius => Some(litmus::bidisperse_ratio(a, b)),
        [a, b] => Some(litmus::bidisperse_ratio(b, a)),
        _ => None,
    }
}

fn list_ratios(report: &Report, results: &[BenchResult]) -> Vec<ListRatio> {
    let pairs = |name: &str| results.iter().find(|r| r.neighbor == name).map(|r| r.neighbor_pairs);
    let mut out = Vec::new();
    for (rule, sg, mg) in
        [("paper", "single-grid-paper", "multi-grid-paper"), ("size-aware", "single-grid", "multi-grid")]
    {
        if let (Some(s), Some(m)) = (pairs(sg), pairs(mg)) {
            out.push(ListRatio {
                rule,
                single_grid_pairs: s,
                multi_grid_pairs: m,
                measured: s as f64 / m.max(1) as f64,
                eq3_predicted: if rule == "paper" { eq3_prediction(report) } else { None },
            });
        }
    }
    out
}

#[derive(Clone, Copy)]
enum Clock {
    Wall,
    Cpu,
}

#[cfg(unix)]
impl Clock {
    fn id(self) -> libc::clockid_t {
        match self {
            Clock::Wall => libc::CLOCK_MONOTONIC,
            Clock::Cpu => libc::CLOCK_PROCESS_CPUTIME_ID,
        }
    }
}

/// Seconds of a `timespec` that `f` fills, `None` when it fails.
#[cfg(unix)]
fn timespec_of(f: impl FnOnce(*mut libc::timespec) -> libc::c_int) -> Option<f64> {
    let mut t = std::mem::MaybeUninit::<libc::timespec>::uninit();
    if f(t.as_mut_ptr()) != 0 {
        return None;
    }
    // SAFETY: `f` returned 0, so the call it made wrote the timespec
    let t = unsafe { t.assume_init() };
    Some(t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9)
}

#[cfg(unix)]
fn resolution(clock: Clock) -> Option<f64> {
    // SAFETY: clock_getres writes only the timespec it is given
    timespec_of(|t| unsafe { libc::clock_getres(clock.id(), t) })
}

#[cfg(not(unix))]
fn resolution(_: Clock) -> Option<f64> {
    None
}

/// CPU seconds every thread of this process has run so far, to the nanosecond
/// (`clock_gettime(CLOCK_PROCESS_CPUTIME_ID)`: the kernel brings a running thread's count up to
/// date as it is read, where `/proc/self/task/*/schedstat` lags it by up to a scheduler tick,
/// 4 ms at 250 Hz), or `None` off Unix. Public for the criterion benches that time CPU rather
/// than wall time on a shared machine.
#[cfg(unix)]
pub fn cpu_seconds() -> Option<f64> {
    // SAFETY: clock_gettime writes only the timespec it is given
    timespec_of(|t| unsafe { libc::clock_gettime(Clock::Cpu.id(), t) })
}

#[cfg(not(unix))]
pub fn cpu_seconds() -> Option<f64> {
    None
}

/// Runs one warm-up step and then `steps` timed steps of the scene for each strategy, `repeats` times, interleaved
/// (strategy a, b, ..., a, b, ...) so that machine noise hits all strategies alike.
/// An entry `NAME:BINNING` sets its own binning strategy; `binning` is that of the others.
/// With `from`, every run starts from that checkpoint of the scene (a developed flow, e.g. a
/// fluidized bed) instead of its initial state.
/// A refused strategy or checkpoint is [`Failure::Input`]; a run the stability guard stops is
/// [`Failure::Run`], naming the strategy.
pub fn bench(
    scene: &Scene,
    neighbors: &[String],
    overrides: &Overrides,
    repeats: usize,
    from: Option<&std::path::Path>,
) -> Result<BenchReport, Failure> {
    let steps = overrides.steps.unwrap_or(1000);
    if neighbors.is_empty() {
        return Err(
            SceneError::new("--neighbor", "lists no strategy: give one or more, e.g. single-grid,multi-grid").into()
        );
    }
    let repeats = repeats.max(1);
    let load_before = load_average_1min();
    // per strategy, one entry per repetition: wall and CPU per step, wall and CPU per build
    let mut times: Vec<[Vec<Option<f64>>; 4]> = vec![Default::default(); neighbors.len()];
    let mut best: Vec<Option<BenchResult>> = vec![None; neighbors.len()];
    let mut report = None;
    let mut prediction = None;
    for _ in 0..repeats {
        for (k, name) in neighbors.iter().enumerate() {
            // the scene reads an entry's own `:BINNING` (and reports it under `--neighbor`)
            let takes_binning = ["multi-grid", "dynamic"].contains(&name.as_str());
            let mut built = scene.build(&Overrides {
                neighbor: Some(name.clone()),
                binning: overrides.binning.clone().filter(|_| takes_binning),
                ..overrides.clone()
            })?;
            if let Some(path) = from {
                built.plan.steps = u64::MAX; // the checkpoint's step only starts the timed steps
                crate::checkpoint::resume(path, &mut built)?;
            }
            report.get_or_insert(built.report);
            let mut sim = built.sim;
            if prediction.is_none() {
                prediction = Some(crate::controller::litmus::predict(sim.particles(), sim.domain(), sim.config().skin));
            }
            let failed = |e| Failure::run(format!("the run with `{name}`"), e);
            // one untimed warm-up step holds the setup (first list build and forces), as
            // LAMMPS's loop time leaves out its setup; what is timed is the steady state
            sim.advance(1).map_err(failed)?;
            sim.reset_timers();
            let controller0 = sim.search_report().map(|r| r.summary);
            let (tests0, rebuilds0) = (sim.counters().candidate_tests, sim.rebuilds());
            let pressure_totals = |sim: &crate::sim::Simulation| sim.gas().map(|g| g.gas.pressure_totals());
            let pressure0 = pressure_totals(&sim);
            let (start, cpu0) = (Instant::now(), cpu_seconds());
            sim.advance(steps).map_err(failed)?;
            let wall = start.elapsed().as_secs_f64();
            let per = wall / steps.max(1) as f64;
            // the controller's account of the timed steps (the build timing below decides too)
            let controller = sim.search_report().map(|r| r.summary).zip(controller0).map(|(r, r0)| r.since(&r0));
            let cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| (b - a) / steps.max(1) as f64);
            let state_hash = sim.state_hash();
            let pressure = pressure_totals(&sim).zip(pressure0).map(|(after, before)| after.since(before));
            let (start, cpu0) = (Instant::now(), cpu_seconds());
            let mut scratch = crate::neighbor::NeighborList::default();
            let (mut build, mut n_builds) = (sim.build_list_into(&mut scratch), 1u32);
            while start.elapsed().as_secs_f64() < BUILD_TIMING_SECONDS || n_builds < 3 {
                build = sim.build_list_into(&mut scratch);
                n_builds += 1;
            }
            let build_wall = start.elapsed().as_secs_f64() / f64::from(n_builds);
            let build_cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| (b - a) / f64::from(n_builds));
            for (list, t) in times[k].iter_mut().zip([Some(per), cpu, Some(build_wall), build_cpu]) {
                list.push(t);
            }
            if best[k].as_ref().is_none_or(|b| per < b.seconds_per_step) {
                let mut stage_seconds = BTreeMap::new();
                for s in [Stage::Neighbor, Stage::Contact, Stage::Integrate, Stage::Gas] {
                    stage_seconds.insert(s.name().to_string(), sim.timers().seconds(s) / steps.max(1) as f64);
                }
                best[k] = Some(BenchResult {
                    neighbor: name.clone(),
                    particles: sim.particles().len(),
                    steps,
                    threads: rayon::current_num_threads(),
                    repeats,
                    seconds_per_step: per,
                    median_seconds_per_step: 0.0,
                    cpu_seconds_per_step: None,
                    wall_per_step: Summary::default(),
                    cpu_per_step: None,
                    ns_per_particle_step: per / sim.particles().len().max(1) as f64 * 1e9,
                    stage_seconds,
                    neighbor_pairs: sim.neighbor_pairs(),
                    candidate_tests: sim.counters().candidate_tests - tests0,
                    rebuilds: sim.rebuilds() - rebuilds0,
                    contacts: sim.contacts(),
                    state_hash,
                    controller,
                    build_seconds: 0.0,
                    build_cpu_seconds: None,
                    build_wall: Summary::default(),
                    build_cpu: None,
                    build_candidate_tests: build.candidate_tests,
                    pressure,
                });
            }
        }
    }
    let load_average_1min = LoadAverage { before: load_before, after: load_average_1min() };
    // a clock that failed in any repetition gives no summary
    let summary = |t: Vec<Option<f64>>| Summary::of(t.into_iter().collect::<Option<Vec<f64>>>()?);
    let strategies: Vec<BenchResult> = best
        .into_iter()
        .zip(times)
        .map(|(b, [wall, cpu, build_wall, build_cpu])| {
            let mut b = b.expect("every strategy ran at least once");
            b.wall_per_step = summary(wall).expect("the wall clock reads every repetition");
            b.cpu_per_step = summary(cpu);
            b.build_wall = summary(build_wall).expect("the wall clock reads every repetition");
            b.build_cpu = summary(build_cpu);
            b.median_seconds_per_step = b.wall_per_step.median;
            b.cpu_seconds_per_step = b.cpu_per_step.as_ref().map(|s| s.min);
            (b.build_seconds, b.build_cpu_seconds) = (b.build_wall.min, b.build_cpu.as_ref().map(|s| s.min));
            b
        })
        .collect();
    let list_ratios = report.map_or_else(Vec::new, |r| list_ratios(&r, &strategies));
    Ok(BenchReport {
        strategies,
        list_ratios,
        litmus_prediction: prediction,
        clocks: Clocks::read(),
        load_average_1min,
    })
}
