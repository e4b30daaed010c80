//! The `polydem` command line: `run`, `bench`, `accuracy`, `replicates`, `check`.

use clap::{Parser, Subcommand};
use polydem::error::{Failure, RunError, SceneError};
use polydem::run::folder::{Claim, RunFolder};
use polydem::run::interrupt::Interrupt;
use polydem::scene::{human_bytes, Overrides, Report, Scene};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "polydem", version, about = "Polydisperse DEM / CFD-DEM with multi-grid neighbor search")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene; writes DIR/summary.json, DIR/series.csv, DIR/vtk/*.vtu and DIR/particles.pvd.
    Run(RunArgs),
    /// Run a scene with each of several neighbor strategies from the same initial state
    /// (interleaved repetitions) and report time per step and list statistics.
    Bench {
        scene: PathBuf,
        /// Comma-separated strategy names; `multi-grid:BINNING` or `dynamic:BINNING` picks a
        /// binning strategy for one entry.
        #[arg(long, default_value = "single-grid")]
        neighbor: String,
        /// Binning strategy of the `multi-grid` and `dynamic` entries without their own.
        #[arg(long, long_help = binning_help("of the `multi-grid` and `dynamic` entries without their own"))]
        binning: Option<String>,
        #[arg(long, default_value_t = 1000)]
        steps: u64,
        #[arg(long)]
        threads: Option<usize>,
        /// Repetitions per strategy, interleaved (each timing reports its median with an interval
        /// and its minimum; the JSON holds every repetition). Six, the fewest whose [min, max]
        /// holds the median with 95% confidence (96.9%; five reach 93.75%).
        #[arg(long, default_value_t = 6)]
        repeat: usize,
        /// Also write the results as JSON to this file.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Start every run from this checkpoint of the scene (a developed flow) instead of its
        /// initial state.
        #[arg(long)]
        from: Option<PathBuf>,
        /// The binning controller's costs from this file (`polydem calibrate`; overrides
        /// neighbor.controller.calibration).
        #[arg(long, value_name = "FILE")]
        calibration: Option<PathBuf>,
    },
    /// Sweep numerical knobs (dt ratio, integrator, contact timing, skin, neighbor strategy,
    /// rebuild policy) against a tight reference run: wall time and error of a quantity of
    /// interest per setting, the Pareto front marked; writes DIR/accuracy.csv, DIR/samples.csv and
    /// DIR/timings.csv.
    Accuracy {
        spec: PathBuf,
        /// Output folder (default: out/accuracy/<spec name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Repetitions of every setting, interleaved (overrides the spec's `repeats`; each row
        /// reports the median with an interval and the minimum, timings.csv every repetition).
        #[arg(long)]
        repeat: Option<usize>,
    },
    /// Mean and 95% Student-t interval of a CSV column (a probe's or the time series') across
    /// replicate runs, at every step they share; with --from, also of each run's average
    /// over the window [from, to].
    Replicates {
        /// One CSV per run (e.g. out/run-r1/probe-segregation.csv out/run-r2/...).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// The column (e.g. `s`).
        #[arg(long)]
        column: String,
        /// Only rows whose column COL holds VALUE (e.g. `bin=3` of a bins probe).
        #[arg(long, value_name = "COL=VALUE")]
        r#where: Option<String>,
        /// Start of the averaging window (s).
        #[arg(long)]
        from: Option<f64>,
        /// End of the averaging window (s; default: the last shared step).
        #[arg(long)]
        to: Option<f64>,
        /// Write the per-step table here (default: standard output).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Time list builds of built-in gases (one size to a size ratio of 40) with every kind of
    /// search and write the costs per counted operation: a calibration file, which runs load
    /// with --calibration to decide their neighbor grids from counts alone (reproducibly).
    Calibrate {
        /// The calibration file to write.
        #[arg(long, default_value = "calibration.toml")]
        out: PathBuf,
        /// Particles of each gas.
        #[arg(long, default_value_t = 20000)]
        particles: usize,
        /// Timed rounds, each building every search once, interleaved (the least of each is kept),
        /// after one untimed round.
        #[arg(long, default_value_t = 5)]
        repeat: usize,
        /// Worker threads (default: all cores): calibrate with the threads the runs will use.
        #[arg(long)]
        threads: Option<usize>,
        /// Also write every timed build, measured and predicted, as CSV to this file.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Validate a scene and print derived quantities (counts, volume fractions, tcoll, dt).
    Check {
        scene: PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// `polydem run`'s arguments.
#[derive(clap::Args, Clone)]
struct RunArgs {
    scene: PathBuf,
    /// Number of steps (overrides the scene's run.steps / run.end_time).
    #[arg(long)]
    steps: Option<u64>,
    /// Output folder (default: out/<scene name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Neighbor search strategy (overrides neighbor.method): a static one or `dynamic`;
    /// `multi-grid:BINNING` or `dynamic:BINNING` also picks the binning strategy.
    #[arg(long)]
    neighbor: Option<String>,
    /// Binning strategy of `multi-grid` or `dynamic` (overrides neighbor.binning).
    #[arg(long, long_help = binning_help("overrides neighbor.binning"))]
    binning: Option<String>,
    /// Debug: check the neighbor list against brute force at every step and stop at the
    /// first missed pair (O(N²) per step).
    #[arg(long)]
    verify_neighbors: bool,
    /// Run with the error-controlled adaptive time step at this tolerance (overrides run.dt;
    /// docs/adaptive-dt.md).
    #[arg(long, value_name = "TOL")]
    dt_tolerance: Option<f64>,
    /// Also write the final state as DIR/state.csv (a `kind = "csv"` init reads it back).
    #[arg(long)]
    write_state: bool,
    /// The binning controller's costs from this file (`polydem calibrate`; overrides
    /// neighbor.controller.calibration): decisions from counts alone, the same in every run.
    #[arg(long, value_name = "FILE")]
    calibration: Option<PathBuf>,
    /// Write DIR/checkpoint.bin every N steps and at the end (overrides
    /// output.checkpoint_interval; 0: none).
    #[arg(long, value_name = "N")]
    checkpoint_every: Option<u64>,
    /// Continue the run of this scene from a checkpoint it wrote, appending to its outputs
    /// (DIR defaults to the checkpoint's folder).
    #[arg(long, value_name = "CHECKPOINT")]
    restart: Option<PathBuf>,
    /// Replace the run in DIR: removes the files its run.json lists (its checkpoint only
    /// once this run has written its own, or has ended).
    #[arg(long, conflicts_with = "restart")]
    overwrite: bool,
    /// Seed every generated [[init]] block with K (the scene as if `seed = K` were written in
    /// each block).
    #[arg(long, value_name = "K")]
    seed: Option<u64>,
    /// Run R replicates, seeds K..K+R-1 (K: --seed, default 1), into DIR/rep-1..R, as many at
    /// once as the threads allow, then the statistics of every probe column across them
    /// (DIR/replicates/).
    #[arg(long, value_name = "R", conflicts_with = "restart")]
    replicates: Option<u32>,
}

/// `--binning`'s long help: every registered strategy with what it does.
fn binning_help(role: &str) -> String {
    let strategies: Vec<String> = polydem_strategies::REGISTRY
        .iter()
        .map(|r| {
            let settings: Vec<&str> = r.params.iter().map(|p| p.name).collect();
            let reads = if settings.is_empty() { String::new() } else { format!(" [{}]", settings.join(", ")) };
            format!("  {:<12} {}{reads}", r.name, r.what)
        })
        .collect();
    format!("Binning strategy ({role}), with its settings of [neighbor.controller]:\n{}", strategies.join("\n"))
}

/// A timing in milliseconds: `median [low, high] (confidence), min`.
fn ms_summary(s: &polydem::stats::Summary) -> String {
    format!(
        "{:.4} [{:.4}, {:.4}] ({:.2}%), min {:.4}",
        s.median * 1e3,
        s.interval[0] * 1e3,
        s.interval[1] * 1e3,
        s.interval_confidence * 100.0,
        s.min * 1e3
    )
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run(args) => run_command(args),
        Command::Calibrate { out, particles, repeat, threads, csv } => {
            calibrate_command(&out, particles, repeat, threads, csv.as_deref())
        }
        Command::Bench { scene, neighbor, binning, steps, threads, repeat, json, from, calibration } => {
            if repeat == 0 {
                return bad_input(&SceneError::new("--repeat", "must be at least 1"));
            }
            let pool = match worker_pool(threads) {
                Ok(p) => p,
                Err(code) => return code,
            };
            let names: Vec<String> =
                neighbor.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect();
            let scene = match Scene::from_file(&scene) {
                Ok(s) => s,
                Err(e) => return bad_input(&e),
            };
            let report = match pool.install(|| {
                let ov = Overrides { steps: Some(steps), binning, calibration, ..Default::default() };
                polydem::bench::bench(&scene, &names, &ov, repeat, from.as_deref())
            }) {
                Ok(r) => r,
                Err(e) => return failed(&e),
            };
            println!(
                "{:<24} {:>9} {:>12} {:>11} {:>10} {:>10} {:>15} {:>10} {:>10} {:>11} {:>9} {:>8}  state_hash",
                "neighbor",
                "particles",
                "min ms/step",
                "min cpu ms",
                "ns/p-step",
                "neigh ms",
                "contact+kick ms",
                "gas ms",
                "other ms",
                "list pairs",
                "rebuilds",
                "contacts"
            );
            for r in &report.strategies {
                println!(
                    "{:<24} {:>9} {:>12.4} {:>11} {:>10.2} {:>10.4} {:>15.4} {:>10.4} {:>10.4} {:>11} {:>9} {:>8}  {}",
                    r.neighbor,
                    r.particles,
                    r.seconds_per_step * 1e3,
                    r.cpu_seconds_per_step.map_or_else(|| "-".into(), |c| format!("{:.4}", c * 1e3)),
                    r.ns_per_particle_step,
                    r.stage_seconds["neighbor"] * 1e3,
                    r.stage_seconds["contact"] * 1e3,
                    r.stage_seconds["gas"] * 1e3,
                    // the integrator's passes run fused into the contact gather; what is left is
                    // velocity Verlet's first opening kick, outputs and the step's own overhead
                    (r.seconds_per_step
                        - r.stage_seconds["neighbor"]
                        - r.stage_seconds["contact"]
                        - r.stage_seconds["gas"])
                        * 1e3,
                    r.neighbor_pairs,
                    r.rebuilds,
                    r.contacts,
                    r.state_hash
                );
            }
            let load = |l: Option<f64>| l.map_or_else(|| "-".into(), |l| format!("{l:.2}"));
            println!(
                "time per step over {} interleaved repetitions: median [interval for the median, its confidence], \
                 min; 1-min load average {} before, {} after",
                repeat,
                load(report.load_average_1min.before),
                load(report.load_average_1min.after)
            );
            for r in &report.strategies {
                let cpu = r.cpu_per_step.as_ref().map_or_else(|| "-".into(), ms_summary);
                println!("{:<24} wall ms/step {}; cpu ms/step {cpu}", r.neighbor, ms_summary(&r.wall_per_step));
            }
            let single = report.strategies.iter().find(|r| r.neighbor == "single-grid");
            for r in &report.strategies {
                let over = single.and_then(|s| Some(s.build_cpu_seconds? / r.build_cpu_seconds?));
                let cpu = r.build_cpu.as_ref().map_or_else(|| "-".into(), ms_summary);
                println!(
                    "one list build alone (from the final state, {} s of builds a repetition): {}: wall ms {}; cpu \
                     ms {cpu}; {} candidate tests{}",
                    polydem::bench::BUILD_TIMING_SECONDS,
                    r.neighbor,
                    ms_summary(&r.build_wall),
                    r.build_candidate_tests,
                    over.map_or(String::new(), |x| format!(", {x:.2}x single-grid's least cpu"))
                );
            }
            for r in &report.strategies {
                if let Some(c) = &r.controller {
                    let run_s = r.seconds_per_step * r.steps as f64;
                    println!(
                        "{}: {} boxes {:?}, {} decisions, {} regrids, per-box grids in {} and the hierarchical grid in {} of {} builds, \
                         overhead {:.4} s ({:.2}% of the timed run; the first {} builds calibrate)",
                        r.neighbor,
                        c.boxes,
                        c.box_dims,
                        c.controls,
                        c.regrids,
                        c.boxed_builds,
                        c.hierarchy_builds,
                        c.builds,
                        c.overhead_s,
                        100.0 * c.overhead_s / run_s.max(f64::MIN_POSITIVE),
                        c.trial_builds
                    );
                }
            }
            for q in &report.list_ratios {
                let predicted = q.eq3_predicted.map_or(String::new(), |p| format!(", seed Eq. (3) predicts {p:.3}"));
                println!(
                    "N_SG/N_MG ({} rule): {} / {} = {:.3} measured{predicted}",
                    q.rule, q.single_grid_pairs, q.multi_grid_pairs, q.measured
                );
            }
            if let Some(p) = &report.litmus_prediction {
                println!(
                    "paper rule, generalized Appendix A from the starting state: per box ({} boxes) N_SG {:.4e}, N_MG \
                     {:.4e}, ratio {:.3}; homogeneous N_SG {:.4e}, N_MG {:.4e}, ratio {:.3}",
                    p.boxes,
                    p.single_grid,
                    p.multi_grid,
                    p.single_grid / p.multi_grid.max(f64::MIN_POSITIVE),
                    p.single_grid_homogeneous,
                    p.multi_grid_homogeneous,
                    p.single_grid_homogeneous / p.multi_grid_homogeneous.max(f64::MIN_POSITIVE)
                );
            }
            if let Some(path) = json {
                let text = serde_json::to_string_pretty(&report).expect("results serialize");
                if let Err(e) = std::fs::write(&path, text + "\n") {
                    eprintln!("error: cannot write `{}`: {e}", path.display());
                    return ExitCode::from(1);
                }
            }
            ExitCode::SUCCESS
        }
        Command::Accuracy { spec, out, threads, repeat } => {
            let pool = match worker_pool(threads) {
                Ok(p) => p,
                Err(code) => return code,
            };
            let mut spec = match polydem::accuracy::AccuracySpec::from_file(&spec) {
                Ok(s) => s,
                Err(e) => return bad_input(&e),
            };
            match repeat {
                Some(0) => return bad_input(&SceneError::new("--repeat", "must be at least 1")),
                Some(r) => spec.repeats = r,
                None => {}
            }
            let out = out.unwrap_or_else(|| Path::new("out").join("accuracy").join(&spec.name));
            if let Err(e) = polydem::run::folder::not_a_file(&out) {
                return bad_input(&e);
            }
            eprintln!(
                "polydem: accuracy of {:?} on {}: reference + {} settings, {} interleaved repeats; output in {}",
                spec.quantity,
                spec.scene.name,
                spec.settings.len(),
                spec.repeats,
                out.display()
            );
            let report = match pool.install(|| polydem::accuracy::run(&spec, |label| eprintln!("{label}"))) {
                Ok(r) => r,
                Err(e) => return failed(&e),
            };
            print!("{}", report.table());
            let write = || -> std::io::Result<()> {
                std::fs::create_dir_all(&out)?;
                std::fs::write(out.join("accuracy.csv"), report.csv())?;
                std::fs::write(out.join("samples.csv"), report.samples_csv())?;
                std::fs::write(out.join("timings.csv"), report.timings_csv())
            };
            if let Err(e) = write() {
                eprintln!("error: cannot write the results in `{}`: {e}", out.display());
                return ExitCode::from(1);
            }
            ExitCode::SUCCESS
        }
        Command::Replicates { files, column, r#where, from, to, out } => {
            let filter = match r#where.as_deref().map(|w| w.split_once('=')) {
                None => None,
                Some(Some(f)) => Some(f),
                Some(None) => return bad_input(&SceneError::new("--where", "must read COL=VALUE, e.g. bin=3")),
            };
            let r = match polydem::replicates::Replicates::read(&files, &column, filter) {
                Ok(r) => r,
                Err(e) => return bad_input(&e),
            };
            if let Some(from) = from {
                let to = to.unwrap_or(f64::INFINITY);
                match r.window(from, to) {
                    Some((means, i)) => eprintln!(
                        "{column} averaged over t in [{from}, {to}] s, {} runs: {:.4} ± {:.4} (95% t-interval; \
                         runs: {})",
                        i.n,
                        i.mean,
                        i.half_width,
                        means.iter().map(|m| format!("{m:.4}")).collect::<Vec<_>>().join(", ")
                    ),
                    None => return bad_input(&SceneError::new("--from", "no step the runs share lies in the window")),
                }
            }
            match out {
                Some(path) => {
                    if let Err(e) = std::fs::write(&path, r.csv()) {
                        eprintln!("error: cannot write `{}`: {e}", path.display());
                        return ExitCode::from(1);
                    }
                }
                None => print!("{}", r.csv()),
            }
            ExitCode::SUCCESS
        }
        Command::Check { scene, json } => match Scene::from_file(&scene).and_then(|s| s.build(&Overrides::default())) {
            Ok(b) => {
                if json {
                    println!("{}", serde_json::to_string_pretty(&b.report).expect("report serializes"));
                } else {
                    print_report(&b.report);
                }
                ExitCode::SUCCESS
            }
            Err(e) => bad_input(&e),
        },
    }
}

/// `polydem run`: one run, or with `--replicates` a batch of them.
fn run_command(args: RunArgs) -> ExitCode {
    if let Some(r) = args.replicates {
        return replicates_command(args, r);
    }
    let RunArgs {
        scene,
        steps,
        out,
        threads,
        neighbor,
        binning,
        verify_neighbors,
        dt_tolerance,
        write_state,
        calibration,
        checkpoint_every,
        restart,
        overwrite,
        seed,
        replicates: _,
    } = args;
    let pool = match worker_pool(threads) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let mut built = match Scene::from_file(&scene).and_then(|mut s| {
        if let Some(k) = seed {
            s.reseed(k)?;
        }
        s.build(&Overrides { steps, neighbor, binning, verify_neighbors, dt_tolerance, calibration })
    }) {
        Ok(b) => b,
        Err(e) => return bad_input(&e),
    };
    built.plan.state |= write_state;
    if let Some(n) = checkpoint_every {
        built.plan.checkpoint_interval = n;
    }
    let resumed = match &restart {
        None => None,
        Some(path) => match pool.install(|| polydem::checkpoint::resume(path, &mut built)) {
            Ok(r) => Some(r),
            Err(e) => return bad_input(&e),
        },
    };
    let default_out = match &restart {
        Some(path) => path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new(".")).into(),
        None => Path::new("out").join(&built.plan.name),
    };
    let out = out.unwrap_or(default_out);
    // (the scene's estimate: an adaptive run to an end time counts the fixed step's outputs)
    if let Err(e) = polydem::scene::check_disk(built.report.output, &out) {
        return bad_input(&e);
    }
    let claim = match (&restart, resumed) {
        (Some(checkpoint), Some(r)) => Claim::Restart { checkpoint, step: r.step },
        _ if overwrite => Claim::Overwrite,
        _ => Claim::Fresh,
    };
    let fingerprint = resumed.map_or_else(|| built.sim.fingerprint(), |r| r.fingerprint);
    let folder = match RunFolder::claim(&out, claim, &built.plan, fingerprint) {
        Ok(f) => f,
        Err(e) => return bad_input(&e),
    };
    if let (Some(r), Some(path)) = (resumed, &restart) {
        eprintln!("polydem: restarting at step {} from {}", r.step, path.display());
    }
    eprintln!(
        "polydem: {} particles, dt = {:.4e} s, {} steps, neighbor {} (rebuilt {}); output in {}",
        built.report.particles,
        built.report.dt,
        built.plan.steps,
        built.report.neighbor,
        built.report.rebuild,
        out.display()
    );
    for w in overlap_warnings(&built.report) {
        eprintln!("{w}");
    }
    // from here on the first SIGINT or SIGTERM ends the run after a whole step
    let interrupt = match Interrupt::on_signals() {
        Ok(i) => i,
        Err(e) => {
            eprintln!("error: cannot catch SIGINT and SIGTERM: {e}");
            return ExitCode::from(1);
        }
    };
    match pool.install(|| polydem::run::run(built, folder, resumed, &interrupt)) {
        Ok(s) => {
            let per = s.wall_seconds / (s.steps.max(1) as f64 * s.particles.max(1) as f64);
            println!(
                "done: {} steps in {:.3} s ({:.1} ns per particle-step), {} contacts, {} rebuilds, state_hash {}",
                s.steps,
                s.wall_seconds,
                per * 1e9,
                s.contacts,
                s.rebuilds,
                s.state_hash
            );
            ExitCode::SUCCESS
        }
        Err(e @ RunError::Interrupted { .. }) => {
            let checkpoint = out.join(polydem::checkpoint::FILE_NAME);
            eprintln!(
                "polydem: {e}; continue with `--restart {}` (summary.json, status \"interrupted\")",
                checkpoint.display()
            );
            ExitCode::from(e.exit_code())
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// `polydem calibrate`: times the built-in gases, prints each build against the fit, writes
/// the file.
fn calibrate_command(
    out: &Path,
    particles: usize,
    repeat: usize,
    threads: Option<usize>,
    csv: Option<&Path>,
) -> ExitCode {
    use polydem::atomic_file::{self, Durability};
    use std::io::Write;
    let pool = match worker_pool(threads) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let outcome = match pool.install(|| polydem::calibrate::calibrate(particles, repeat)) {
        Ok(o) => o,
        Err(e) => return bad_input(&e),
    };
    println!(
        "{:<12} {:>9} {:<10} {:>5} {:>12} {:>12} {:>7}",
        "gas", "particles", "search", "grids", "measured ms", "predicted ms", "error"
    );
    for r in &outcome.rows {
        println!(
            "{:<12} {:>9} {:<10} {:>5} {:>12.4} {:>12.4} {:>+6.1}%",
            r.gas,
            r.particles,
            r.search,
            r.grids,
            r.measured_s * 1e3,
            r.predicted_s * 1e3,
            (r.predicted_s / r.measured_s - 1.0) * 100.0
        );
    }
    let c = &outcome.calibration;
    println!(
        "fit over {} binned and {} hierarchical builds and {} binned and {} hierarchical boxes of per-box builds: median \
         error {:.1}%, largest {:.1}%",
        c.fit.binned_builds,
        c.fit.hierarchy_builds,
        c.fit.boxes,
        c.fit.box_hierarchies,
        c.fit.median_error * 100.0,
        c.fit.max_error * 100.0
    );
    let text = polydem::calibrate::file_text(c);
    if let Err(e) = atomic_file::write(out, Durability::Process, |f| f.write_all(text.as_bytes())) {
        eprintln!("error: cannot write `{}`: {e}", out.display());
        return ExitCode::from(1);
    }
    if let Some(path) = csv {
        let written = atomic_file::write(path, Durability::Process, |f| {
            writeln!(f, "gas,particles,search,grids,boxes,measured_s,predicted_s")?;
            for r in &outcome.rows {
                writeln!(
                    f,
                    "{},{},{},{},{},{:e},{:e}",
                    r.gas, r.particles, r.search, r.grids, r.boxes, r.measured_s, r.predicted_s
                )?;
            }
            Ok(())
        });
        if let Err(e) = written {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            return ExitCode::from(1);
        }
    }
    println!("calibration for {} thread(s) on {} written to {}", c.threads, c.machine, out.display());
    ExitCode::SUCCESS
}

/// `polydem run --replicates R`: the batch's runs as child processes, then the statistics of
/// every probe column across them (`polydem::run::batch`).
fn replicates_command(args: RunArgs, count: u32) -> ExitCode {
    use polydem::run::batch;
    // the scene with the first seed, built to refuse bad input before anything runs
    let first_seed = args.seed.unwrap_or(1);
    let ov = Overrides {
        steps: args.steps,
        neighbor: args.neighbor.clone(),
        binning: args.binning.clone(),
        verify_neighbors: args.verify_neighbors,
        dt_tolerance: args.dt_tolerance,
        calibration: args.calibration.clone(),
    };
    let built = match Scene::from_file(&args.scene).and_then(|mut s| {
        s.reseed(first_seed)?;
        s.build(&ov)
    }) {
        Ok(b) => b,
        Err(e) => return bad_input(&e),
    };
    let threads = match args.threads {
        Some(n) => match worker_pool(Some(n)) {
            Ok(_) => n,
            Err(code) => return code,
        },
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let dir = args.out.clone().unwrap_or_else(|| Path::new("out").join(&built.plan.name));
    let runs = match batch::replicates(&dir, count, first_seed) {
        Ok(r) => r,
        Err(e) => return bad_input(&e),
    };
    let claim = if args.overwrite { Claim::Overwrite } else { Claim::Fresh };
    for r in &runs {
        if let Err(e) = RunFolder::claim(&r.dir, claim, &built.plan, built.sim.fingerprint()) {
            return bad_input(&e);
        }
    }
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: cannot find the polydem executable to run the replicates: {e}");
            return ExitCode::from(1);
        }
    };
    let mut shared: Vec<std::ffi::OsString> = Vec::new();
    if let Some(n) = args.steps {
        shared.extend(["--steps".into(), n.to_string().into()]);
    }
    if let Some(n) = &args.neighbor {
        shared.extend(["--neighbor".into(), n.into()]);
    }
    if let Some(b) = &args.binning {
        shared.extend(["--binning".into(), b.into()]);
    }
    if let Some(n) = args.checkpoint_every {
        shared.extend(["--checkpoint-every".into(), n.to_string().into()]);
    }
    if let Some(t) = args.dt_tolerance {
        shared.extend(["--dt-tolerance".into(), t.to_string().into()]);
    }
    if let Some(c) = &args.calibration {
        shared.extend(["--calibration".into(), c.into()]);
    }
    for (on, flag) in [
        (args.verify_neighbors, "--verify-neighbors"),
        (args.write_state, "--write-state"),
        (args.overwrite, "--overwrite"),
    ] {
        if on {
            shared.push(flag.into());
        }
    }
    let schedule = batch::schedule(count, threads);
    eprintln!(
        "polydem: {count} replicates of {} (seeds {}..={}), {} at once on {} thread(s) each; output in {}/rep-1..{count}",
        built.plan.name,
        first_seed,
        runs[runs.len() - 1].seed,
        schedule.0,
        schedule.1,
        dir.display()
    );
    let interrupt = match Interrupt::on_signals() {
        Ok(i) => i,
        Err(e) => {
            eprintln!("error: cannot catch SIGINT and SIGTERM: {e}");
            return ExitCode::from(1);
        }
    };
    let said = |o: &batch::Outcome| {
        let how = match o.code {
            Some(0) => "done".to_string(),
            Some(c) => format!("exit code {c}"),
            None => "killed by a signal".to_string(),
        };
        eprintln!("polydem: rep-{} (seed {}): {how}", o.replicate.index, o.replicate.seed);
        if !o.ok() {
            for line in o.stderr.lines().filter(|l| l.starts_with("error") || l.starts_with("polydem: run")) {
                eprintln!("  {line}");
            }
        }
    };
    let outcomes = match batch::run_all(&exe, &args.scene, &shared, &runs, schedule, &interrupt, said) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: cannot start a replicate run: {e}");
            return ExitCode::from(1);
        }
    };
    let good: Vec<PathBuf> = outcomes.iter().filter(|o| o.ok()).map(|o| o.replicate.dir.clone()).collect();
    let failed: Vec<String> =
        outcomes.iter().filter(|o| !o.ok()).map(|o| format!("rep-{}", o.replicate.index)).collect();
    if let Some((_, code)) = interrupt.signal() {
        eprintln!(
            "polydem: interrupted; {} of {count} replicates ended, the others stopped with a checkpoint (continue each \
             with `polydem run SCENE --seed S --restart DIR/rep-R/checkpoint.bin`) or never started",
            good.len()
        );
        return ExitCode::from(code);
    }
    let stats_dir = dir.join("replicates");
    if good.len() >= 2 {
        match batch::statistics(&built.plan, &good, &stats_dir) {
            Ok(stats) if stats.is_empty() => {
                eprintln!("polydem: the scene has no [[probe]]: no statistics (each run's series.csv is in its folder)")
            }
            Ok(stats) => {
                let table = stats_dir.join("last-step.csv");
                let written = polydem::atomic_file::write_bytes(
                    &table,
                    polydem::atomic_file::Durability::Process,
                    batch::last_step_csv(&stats).as_bytes(),
                );
                if let Err(e) = written {
                    eprintln!("error: cannot write `{}`: {e}", table.display());
                    return ExitCode::from(1);
                }
                println!("probe,column,bin: mean ± 95% t-interval over {} runs at the last shared step", good.len());
                for s in &stats {
                    let bin = s.bin.map_or(String::new(), |b| format!(" bin {b}"));
                    println!(
                        "{} {}{bin}: {:.6e} ± {:.3e} (sd {:.3e}) at step {}, t = {:.6e} s",
                        s.probe, s.column, s.last.mean, s.last.half_width, s.last.sd, s.step, s.time
                    );
                }
                println!("per-step tables and {} in {}", table.display(), stats_dir.display());
            }
            Err(e) => {
                eprintln!("error: the statistics across the replicates: {e}");
                return ExitCode::from(1);
            }
        }
    }
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "error: {} of {count} replicates failed ({}); the statistics are of the {} that ended well",
            failed.len(),
            failed.join(", "),
            good.len()
        );
        ExitCode::from(1)
    }
}

/// The pool a run executes inside (all cores when `threads` is not given): parallel stages
/// called from a worker thread cost far less than stages injected from outside it.
fn worker_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, ExitCode> {
    match threads {
        Some(0) => return Err(bad_input(&SceneError::new("--threads", "must be at least 1"))),
        Some(n) if n > polydem::scene::MAX_THREADS => {
            return Err(bad_input(&SceneError::new(
                "--threads",
                format!("{n} is more than the limit of {} worker threads", polydem::scene::MAX_THREADS),
            )))
        }
        _ => {}
    }
    rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build().map_err(|e| {
        eprintln!("error: cannot start the worker threads: {e}");
        ExitCode::from(1)
    })
}

fn bad_input(e: &SceneError) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(2)
}

/// Bad input exits 2, a run that failed 1.
fn failed(e: &Failure) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(e.exit_code())
}

/// Pairs whose peak overlap at the estimated impact speed exceeds the run's overlap guard.
fn overlap_warnings(r: &Report) -> Vec<String> {
    r.pairs
        .iter()
        .filter(|p| p.sets_dt && p.peak_overlap_ratio > r.max_overlap)
        .map(|p| {
            format!(
                "warning: {}–{} would overlap by {:.3} of the smaller radius at the estimated impact speed \
                 {:.3e} m/s, above run.max_overlap = {}: the run will likely stop; raise {} or lower the speeds",
                p.between[0],
                p.between[1],
                p.peak_overlap_ratio,
                r.estimated_impact_speed,
                r.max_overlap,
                if p.young_eff.is_some() { "young_modulus" } else { "kn" }
            )
        })
        .collect()
}

fn print_report(r: &Report) {
    println!("particles: {}", r.particles);
    println!("{:<16} {:>9} {:>10} {:>12} {:>12}", "species", "count", "phi", "r_min (m)", "r_max (m)");
    for s in &r.species {
        println!(
            "{:<16} {:>9} {:>10.4} {:>12.4e} {:>12.4e}{}",
            s.name,
            s.count,
            s.volume_fraction,
            s.radius_min,
            s.radius_max,
            if s.fixed { "  (fixed)" } else { "" }
        );
    }
    println!("estimated impact speed: {:.4} m/s", r.estimated_impact_speed);
    println!("contact model: {} (collision time and peak overlap at the estimated impact speed)", r.contact_model);
    let stiffness = if r.pairs.iter().any(|p| p.young_eff.is_some()) { "E* (Pa)" } else { "kn (N/m)" };
    println!("{:<28} {:>11} {:>7} {:>6} {:>12} {:>14}", "pair", stiffness, "e", "mu", "tcoll (s)", "peak overlap/r");
    for p in &r.pairs {
        println!(
            "{:<28} {:>11.4e} {:>7.3} {:>6.3} {:>12.4e} {:>14.4}{}",
            format!("{}–{}", p.between[0], p.between[1]),
            p.kn.or(p.young_eff).unwrap_or(f64::NAN),
            p.restitution,
            p.friction,
            p.tcoll,
            p.peak_overlap_ratio,
            if p.sets_dt { "" } else { "  (never touch)" }
        );
    }
    println!("dt = {:.4e} s = tcoll({}) / {}", r.dt, r.limiting_pair, r.dt_ratio);
    if r.dt_counting_wall_pairs < r.dt {
        println!(
            "a rule counting pairs of wall particles (which never touch) would take dt = {:.4e} s (tcoll({})): \
             {:.3}x the steps",
            r.dt_counting_wall_pairs,
            r.limiting_pair_counting_wall_pairs,
            r.dt / r.dt_counting_wall_pairs
        );
    }
    if let Some(a) = &r.adaptive {
        println!(
            "adaptive dt: starts at the fixed dt above; tolerance {:e} (local error per step, relative to |v| + {:.4e} \
             m/s), at least {} steps per collision at each pair's own collision time (tcoll({}) / {} = {:.4e} s for \
             pairs not yet seen), bounded by the near-contact share of the skin, within [{:.4e}, {:.4e}] s",
            a.tolerance,
            a.v_ref,
            a.resolution,
            r.limiting_pair,
            a.resolution,
            a.unseen,
            a.min,
            a.max
        );
    }
    for w in overlap_warnings(r) {
        println!("{w}");
    }
    if r.adaptive.is_some() && r.steps == polydem::scene::MAX_STEPS {
        println!("steps: as many as the adaptive step needs to reach run.end_time");
    } else {
        println!("steps: {} (simulated time {:.4e} s)", r.steps, r.sim_time);
    }
    let limit = r
        .memory_limit
        .as_ref()
        .map_or(String::new(), |l| format!(" of {} the process may use ({})", human_bytes(l.bytes), l.source));
    println!("estimated memory: {}{limit}", human_bytes(r.memory_bytes));
    println!("outputs: {} files, about {}", r.output.files, human_bytes(r.output.bytes));
    println!("neighbor: {}, skin {:.4e} m, rebuilt {}", r.neighbor, r.skin, r.rebuild);
}
