//! `ascent`: solve and check optimal control problem files (docs/cli.md).
//!
//! Exit codes: 0 converged (or a valid file for `check`), 1 an output could not be
//! written, 2 bad input, 3-8 one per solver failure status (see [`exit_code`]).

mod bench;
mod check;
mod compare;
mod energy_state;
mod exit_code;
mod output_paths;
mod plots;
mod progress;
mod solve;
mod sweep;
mod vehicle;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Trajectory optimization from JSON problem files.
#[derive(Parser)]
#[command(name = "ascent", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Replace existing read-only output files (they keep their permissions, owner and group).
    #[arg(long, global = true)]
    force: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Solve a problem file: iteration log on stderr, result JSON (and plots) written.
    Solve {
        /// The problem file (docs/problem-format.md).
        problem: PathBuf,
        /// Result file (default: <problem stem>.result.json in the current directory).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Directory for SVG plots of states and controls vs time (created if missing).
        #[arg(long)]
        plots: Option<PathBuf>,
        #[command(flatten)]
        overrides: solve::Overrides,
    },
    /// Solve every case of a sweep file (a base problem and overrides by JSON Pointer) on
    /// local threads: one result file per case and summary.csv (docs/sweeps.md).
    Sweep {
        /// The sweep file.
        sweep: PathBuf,
        /// Cases solved at once, each on one thread (default: the available cores).
        #[arg(long, short, value_parser = clap::value_parser!(u32).range(1..))]
        jobs: Option<u32>,
        /// Output folder (default: <sweep stem>.sweep; created if missing).
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Solve only the K-th of M parts (e.g. 3/8, for job arrays); the shards' result
        /// files together are the whole sweep's.
        #[arg(long, value_name = "K/M")]
        shard: Option<String>,
        /// No line per case.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate a problem file and print its dimensions.
    Check {
        /// The problem file.
        problem: PathBuf,
    },
    /// Run both methods on the paper's SSTO problems and write the comparison report,
    /// figures and (optionally) regression baselines.
    Compare {
        /// Comma-separated problems: min-fuel, min-time.
        #[arg(long, default_value = "min-fuel,min-time")]
        problems: String,
        /// Directory of ssto-min-fuel.json and ssto-min-time.json [default: problems if it
        /// holds them, else the copies compiled into the binary]
        #[arg(long)]
        problem_dir: Option<PathBuf>,
        /// Directory for comparison.json and the SVG figures.
        #[arg(long, default_value = "validation/report")]
        out: PathBuf,
        /// The Markdown report (figures linked relative to it).
        #[arg(long, default_value = "validation/REPORT.md")]
        report: PathBuf,
        /// Also write the key numbers as regression baselines to this file
        /// (e.g. validation/baselines/ssto.json).
        #[arg(long)]
        write_baselines: Option<PathBuf>,
    },
    /// Solve problem files repeatedly and print iterations, median wall time, time per
    /// iteration and the SQP time split as a Markdown table.
    Bench {
        /// Problem files.
        #[arg(required = true)]
        problems: Vec<PathBuf>,
        /// Comma-separated interval counts overriding the files' (e.g. 25,50,100,200,400).
        #[arg(long)]
        intervals: Option<String>,
        /// Solves per problem and N (the median wall time is reported).
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Refine each file to this tolerance and compare with the coarsest uniform grid
        /// that is as accurate (a different table; docs/performance.md).
        #[arg(long, value_name = "TOL", conflicts_with = "intervals")]
        refine: Option<f64>,
    },
    /// Energy-state analysis: envelope, time-scale tables, min-fuel and min-time paths.
    EnergyState {
        /// The analysis file: {"vehicle": "<file>" or {...}, "mission": {...}, "options": {...}}.
        problem: PathBuf,
        /// Result file (default: <problem stem>.energy-state.json).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Directory for the SVG plots.
        #[arg(long)]
        plots: Option<PathBuf>,
    },
    /// Every force, coefficient, fuel flow, Isp and state rate of the vehicle at one
    /// condition, as JSON on stdout.
    Vehicle {
        /// Altitude (ft).
        #[arg(long)]
        h: f64,
        /// Speed (ft/s).
        #[arg(long)]
        v: f64,
        /// Angle of attack (rad).
        #[arg(long, allow_hyphen_values = true)]
        alpha: f64,
        /// Fuel equivalence ratio (-).
        #[arg(long)]
        phi: f64,
        /// Flight-path angle (rad).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        gamma: f64,
        /// Weight (lb; default the gross weight of the parameter file).
        #[arg(long)]
        weight: Option<f64>,
        /// Vehicle parameter file (default: the built-in vehicle, whose parameters are those
        /// of problems/vehicles/generic-hypersonic.json, compiled in).
        #[arg(long)]
        vehicle: Option<PathBuf>,
    },
}

/// The binary's allocator: mimalloc, whose thread-local free lists make the many small
/// short-lived vectors of a solve cheaper than glibc's malloc (measured per SQP iteration,
/// medians of three `bench --repeat 7` runs: hypersensitive 1.49 -> 1.28 ms, Bryson-Denham
/// 2.20 -> 2.00, brachistochrone 0.89 -> 0.82, orbit raising 1.15 -> 1.06, Goddard 2.01 ->
/// 1.93, the SSTO files unchanged; commit history, speed-up 12). Results do not depend
/// on it.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Makes the main thread one of rayon's global workers, so that a parallel map over the
/// shooting intervals called from it does its share here and wakes one worker, instead of
/// handing all the work to the pool and waiting (measured: 8-30% less solve time on the
/// benchmark and SSTO files, commit history, speed-up 10). Results are the same bit for
/// bit: the intervals' results are collected by index.
fn join_rayon_pool() {
    // fails only if the global pool exists already, and then it is used as it is
    let _ = rayon::ThreadPoolBuilder::new()
        .use_current_thread()
        .build_global();
}

/// The first SIGINT or SIGTERM asks the running solves to stop at their next iteration (each
/// then writes its result with status Interrupted, exit code 10); a second one exits at once
/// with 130.
fn handle_interrupts() {
    let result = ctrlc::set_handler(|| {
        if ascent_sqp::interrupt_requested() {
            eprintln!("interrupted again: exiting now");
            std::process::exit(130);
        }
        eprintln!(
            "interrupt: stopping after the current iteration and writing the result (interrupt \
             again to exit at once)"
        );
        ascent_sqp::request_interrupt();
    });
    if let Err(e) = result {
        eprintln!("warning: no interrupt handler ({e}): an interrupt ends the program at once");
    }
}

fn main() -> ExitCode {
    join_rayon_pool();
    handle_interrupts();
    let cli = Cli::parse();
    output_paths::set_force(cli.force);
    let code = match cli.command {
        Command::Solve {
            problem,
            output,
            plots,
            overrides,
        } => solve::run(&problem, output, plots, &overrides),
        Command::Check { problem } => check::run(&problem),
        Command::Sweep {
            sweep,
            jobs,
            out,
            shard,
            quiet,
        } => {
            let jobs = jobs.map_or_else(
                || std::thread::available_parallelism().map_or(1, |n| n.get()),
                |j| j as usize,
            );
            let out = out.unwrap_or_else(|| sweep::default_out(&sweep));
            sweep::run(&sweep, jobs, &out, shard.as_deref(), quiet)
        }
        Command::Compare {
            problems,
            problem_dir,
            out,
            report,
            write_baselines,
        } => compare::run(&compare::CompareArgs {
            problems,
            out,
            report,
            problem_dir,
            write_baselines,
        }),
        Command::EnergyState {
            problem,
            output,
            plots,
        } => energy_state::run(&problem, output, plots),
        Command::Bench {
            problems,
            intervals,
            repeat,
            refine,
        } => bench::run(&bench::BenchArgs {
            problems,
            intervals,
            repeat,
            refine,
        }),
        Command::Vehicle {
            h,
            v,
            alpha,
            phi,
            gamma,
            weight,
            vehicle,
        } => vehicle::run(
            vehicle.as_deref(),
            &vehicle::Condition {
                h,
                v,
                alpha,
                phi,
                gamma,
                weight,
            },
        ),
    };
    ExitCode::from(code)
}
