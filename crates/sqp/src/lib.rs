//! `ascent-sqp`: a sequential quadratic programming (SQP) solver for smooth nonlinear
//! programs
//!
//! ```text
//! minimize f(x)  subject to  c_L <= c(x) <= c_U,  x_L <= x <= x_U
//! ```
//!
//! Each iteration solves a convex QP with Clarabel (sparse, pattern built once, values
//! updated in place). Globalization: an l1 exact-penalty merit function with an adaptive
//! penalty (default), or a filter line search (Waechter & Biegler) that falls back to it,
//! both with backtracking and a second-order correction; inconsistent QPs switch to an
//! elastic QP. Hessian: the exact Lagrangian Hessian made convex by a
//! client-supplied [`Convexification`] (default [`BlockEigenClipping`]), or damped BFGS
//! (dense or block-diagonal). See `docs/sqp.md` for the method, options, statuses,
//! log columns and the multiplier sign convention.
//!
//! Sign convention: the Lagrangian is `L = f + lambda' c + nu' x`, so at a solution
//! `grad f + J' lambda + nu = 0`; a multiplier is positive when its upper bound is
//! active and negative when its lower bound is active.

mod active_set;
mod bfgs;
mod convexification;
mod csc_layout;
mod filter;
mod interrupt;
mod kkt;
mod log;
pub use log::scientific;
mod merit;
mod options;
mod problem;
mod qp;
mod qp_speculation;
mod result;
mod solver;
mod static_ldl;

pub use convexification::{
    BlockEigenClipping, Convexification, ConvexificationInput, ConvexificationReport,
};
pub use interrupt::{clear_interrupt, interrupt_requested, request_interrupt};
pub use options::{
    Globalization, HessianMode, InertiaCorrection, InitialMultipliers, SqpOptions,
    MAX_SEEDED_QP_ROUNDS,
};
pub use problem::{EvalError, InputError, Nlp, NlpStructure, INFINITE_BOUND};
pub use result::{EvaluationCounts, IterationRecord, KktErrors, SqpResult, SqpStatus, SqpTimings};
pub use solver::Sqp;
