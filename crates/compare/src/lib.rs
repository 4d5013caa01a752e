//! Energy-state versus full-dynamic solutions of the scramjet SSTO ascent (the paper's
//! Figs. 6-8): problem set-up, comparison tables, plots and regression baselines.

mod baseline;
mod comparison;
mod figures;
mod report;
mod ssto_problem;
mod trajectory_features;

pub use baseline::{tolerance, Baselines, ProblemBaseline};
pub use comparison::{
    run_comparison, CompareOptions, Comparison, ComparisonRun, Findings, FullSolve,
    ProblemComparison, ProblemKind,
};
pub use figures::{
    altitude_velocity_figure, energy_state_polyline, time_history_figure, HistoryPanel,
};
pub use report::{write_outputs, WrittenFiles};
pub use ssto_problem::{energy_state_guess, load_ssto_problem, SstoProblem};
pub use trajectory_features::{
    final_climb, initial_segment, speed_leaving_floor, AscentSamples, FinalClimb, InitialSegment,
};
