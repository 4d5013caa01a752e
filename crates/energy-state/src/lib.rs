//! Energy-state analysis of the scramjet SSTO ascent of Schmidt & Hermann (JGCD 1998):
//! vertical equilibrium (Eq. 9), the flight envelope and its contours, the characteristic
//! times and weights of Tables 1-3 (Eqs. 12-13), the energy-state minimum-fuel and minimum-time
//! paths (Eqs. 10-11) with their constant-energy zooms, the conversion of a path into an initial
//! guess for the full-dynamic solver, and SVG plots in the style of the paper's Figs. 5-8.
//!
//! The method is generic over [`EnergyStateModel`], implemented for the scramjet vehicle
//! ([`ascent_vehicle::VehicleParameters`]) and for the [`AnalyticVehicle`] used in tests.
//! Units: ft, lb, s, rad. Equations and algorithms: docs/energy-state.md.

mod analysis;
mod analysis_file;
mod analytic;
mod envelope;
mod equilibrium;
mod error;
mod figure_style;
mod initial_guess;
mod mission;
mod model;
mod optimum;
mod paper;
mod path;
mod plots;
pub mod search;
mod time_scale;

pub use analysis::{
    analyze, energy_state_analysis, energy_state_analysis_reporting, time_scale_table_text,
    EnergyStateResult, OutcomeComparison, ANALYSIS_STAGES,
};
pub use analysis_file::{analysis_from_file, analysis_from_value, AnalysisInput};
pub use analytic::AnalyticVehicle;
pub use envelope::{contour_segments, flight_envelope, CellStatus, EnvelopeCell, EnvelopeGrid};
pub use equilibrium::{
    equilibrium_point, point_at_alpha, solve_alpha_for_lift, velocity_at, AlphaSolution,
    EquilibriumPoint,
};
pub use error::EnergyStateError;
pub use figure_style::{
    envelope_boundary, tick_label, CONDITIONS_GREEN, CONSTANT_ENERGY_GREY, CONTOUR_SHADES,
    ENVELOPE_RED, FULL_SOLUTION_BLACK, NODES_ORANGE, PATH_BLUE, REFINED_SOLUTION_PINK,
};
pub use initial_guess::{initial_guess, zoom_duration, GuessSegment, InitialGuess, ZoomStart};
pub use mission::{EnergyStateOptions, EnvelopeOptions, Mission, WeightMode};
pub use model::{flight_path_angle_rate, required_lift, EnergyStateModel, PointForces};
pub use optimum::{
    best_at_altitude, best_at_energy, objective_value, PathObjective, SearchOptions,
};
pub use paper::{paper_data, PaperData, PaperTimeRow, PAPER_RESULTS_JSON};
pub use path::{
    energy_levels, energy_state_path, EnergyStatePath, PathRow, PathStatus, ZoomSegment,
};
pub use plots::write_plots;
pub use time_scale::{
    characteristic_times, time_scale_analysis, CharacteristicTimes, MinimumTimes, StateRanges,
    TimeScaleAnalysis, TimeScaleConclusions, TimeScalePoint, TimeScaleRow,
};
