//! Explicit Runge-Kutta integrators with exact sensitivities for the small, smooth ODE systems
//! of trajectory optimization (3-10 states), used by multiple shooting on every SQP iteration.
//!
//! - Methods ([`Method`]): classical RK4 with a fixed number of steps, Dormand-Prince 5(4) with
//!   error control, and DOP853 for reference solutions.
//! - The right-hand side ([`OdeSystem::rhs`]) is generic over the scalar ([`Scalar`]: `f64` or a
//!   num-dual dual number), so one implementation gives values and exact derivatives.
//! - Sensitivities of an interval's end state with respect to the initial state, the parameters
//!   and the interval length are computed by replaying the accepted step sequence
//!   ([`StepSequence`]) on dual numbers: they are the exact derivatives of the computed map
//!   (internal numerical differentiation), first order ([`StepSequence::first_order`]), the
//!   Hessian of a weighted sum of end-state components ([`StepSequence::second_order`], for an
//!   exact Lagrangian Hessian) and directional second derivatives
//!   ([`StepSequence::directional`]).
//! - Failures are errors ([`IntegrationError`]) naming the time and state, never panics.
//!
//! Time inside an interval is `t = t0 + s * length`, `s` in [0, 1]; step sizes are stored as
//! fractions of the length, so the derivative with respect to the length is exact.

mod adaptive;
mod dense_matrix;
mod error;
mod integrate;
mod method;
mod rk_step;
mod second_order_dual;
mod sensitivity;
mod step_sequence;
mod system;
pub mod tableau;
mod trajectory;

pub use adaptive::StepStatistics;
pub use dense_matrix::DenseMatrix;
pub use error::{IntegrationError, IntegrationErrorKind};
pub use integrate::{integrate, Integration};
pub use method::{AdaptiveOptions, Method};
pub use second_order_dual::{
    packed_len, SecondOrderDual, SecondOrderDual1, SecondOrderDual10, SecondOrderDual11,
    SecondOrderDual12, SecondOrderDual2, SecondOrderDual3, SecondOrderDual4, SecondOrderDual5,
    SecondOrderDual6, SecondOrderDual7, SecondOrderDual8, SecondOrderDual9,
};
pub use sensitivity::{
    first_order_sensitivity, second_order_sensitivity, DirectionalSensitivity,
    FirstOrderSensitivity, SecondOrderSensitivity, SecondOrderTensor, MAX_VECTOR_INPUTS,
};
pub use step_sequence::StepSequence;
pub use system::{OdeSystem, RhsError, Scalar};
pub use trajectory::{sample_trajectory, Trajectory};
