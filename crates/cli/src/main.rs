//! `ascent`: solve and check optimal control problem files (docs/cli.md).
//!
//! Exit codes: 0 converged (or a valid file for `check`), 1 an output could not be
//! written, 2 bad input, 3-8 one per solver failure status (see [`exit_code`]).

mod check;
mod exit_code;
mod plots;
mod solve;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Trajectory optimization from JSON problem files.
#[derive(Parser)]
#[command(name = "ascent", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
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
    },
    /// Validate a problem file and print its dimensions.
    Check {
        /// The problem file.
        problem: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let code = match cli.command {
        Command::Solve {
            problem,
            output,
            plots,
        } => solve::run(&problem, output, plots),
        Command::Check { problem } => check::run(&problem),
    };
    ExitCode::from(code)
}
