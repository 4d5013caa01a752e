//! JSON problem files for ascent (reference: docs/problem-format.md; schema:
//! docs/problem.schema.json).
//!
//! - [`parse_problem_file`] / [`load_problem`]: serde structs ([`ProblemFile`]) with every
//!   error naming its JSON field path ([`InputError`]).
//! - The expression language ([`expression`]): parsed once, compiled to a register
//!   [`Tape`] that runs on f64 and on dual numbers; tables ([`table`]) with natural or
//!   monotone cubic (1-D) and bicubic (2-D) interpolation.
//! - [`compile_problem`]: a [`UserModel`] implementing `ascent_shooting::OcpModel`, with the
//!   bounds, scales, options and guess of a [`CompiledProblem`], ready for
//!   `ascent_shooting::solve`.
//! - [`ResultFile`] and [`write_result`]: the result JSON, written atomically.
//! - [`SolveOverrides`]: settings replacing a file's for one solve; [`bundle_problem`]: a
//!   problem with the files it refers to inlined.

mod bundle;
pub mod compile;
mod convert;
mod display_unit;
mod error;
mod evaluation_error;
pub mod expression;
pub mod format;
mod non_smooth;
mod overrides;
mod phases;
mod result;
pub mod table;
pub mod tape;
mod user_model;

pub use bundle::{bundle_problem, bundle_value, guess_part};
pub use convert::{
    compile_problem, load_problem, load_problem_edited, load_problem_value, parse_problem_file,
    parse_problem_value, CompiledProblem, PhaseUses, Sense,
};
pub use display_unit::{display_factor, DISPLAY_CONVERSIONS};
pub use error::InputError;
pub use evaluation_error::ExpressionLabels;
pub use format::{GuessMethod, ProblemFile};
pub use non_smooth::{non_smooth_terms, NonSmoothTerm};
pub use overrides::SolveOverrides;
pub use result::{
    write_atomically, write_result, ConstraintInfo, ConstraintViolations, IntervalErrorRow,
    IterationRow, MeshRow, MeshSection, Multipliers, NamedUnit, PhaseRow, RefinementRow,
    ResultFile, TrajectorySamples,
};
pub use tape::{Tables, Tape};
pub use user_model::{UserModel, VehicleLayout};
