//! Energy-state versus full-dynamic solutions of the scramjet SSTO ascent (the paper's
//! Figs. 6-8): problem set-up, comparison tables, plots and regression baselines.

mod baseline;
mod calibration;
mod comparison;
mod figures;
mod report;
mod ssto_problem;
mod trajectory_features;

pub use baseline::{tolerance, Baselines, ProblemBaseline};
pub use calibration::{
    best_level_energy_rate, calibration_score, paper_envelope_points, peak_axial_acceleration_g,
    zoom_start, CalibrationScore, CalibrationTarget, HEADLINE_TOLERANCE, PAPER_ZOOM_ENERGY_SHARE,
    PEAK_AXIAL_ACCELERATION_G,
};
pub use comparison::{
    run_comparison, run_comparison_reporting, CompareOptions, Comparison, ComparisonRun,
    ComparisonStep, Findings, FullSolve, ProblemComparison, ProblemKind, RefinedMesh, RefinedSolve,
    SSTO_REFINEMENT_TOLERANCE,
};
pub use figures::{
    altitude_velocity_figure, energy_state_polyline, time_history_figure, HistoryPanel,
};
pub use report::{write_outputs, WrittenFiles};
pub use ssto_problem::{
    energy_state_guess, load_embedded_ssto_problem, load_ssto_problem, SstoProblem,
};
pub use trajectory_features::{
    final_climb, initial_segment, speed_leaving_floor, AscentSamples, FinalClimb, InitialSegment,
};
