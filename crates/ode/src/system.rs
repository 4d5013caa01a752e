//! The right-hand side of an ODE system `dx/dt = f(t, x, p)`.

use num_dual::DualNum;

/// A scalar the integrators run on: `f64` for values, num-dual's dual numbers (`Dual64`,
/// `HyperDual64`, `Dual2_64`, ...) for exact derivatives.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<D: DualNum<Primitive = f64> + Copy> Scalar for D {}

/// Why a right-hand side could not be evaluated (reported with the time and state).
#[derive(Clone, Debug, PartialEq)]
pub struct RhsError(pub String);

impl std::fmt::Display for RhsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RhsError {}

/// An ODE system `dx/dt = f(t, x, p)` with `nx` states and `np` constant parameters (for a
/// shooting interval: its controls). `rhs` is generic over the scalar so one implementation
/// gives values and exact first and second derivatives.
pub trait OdeSystem: Sync {
    /// Number of states `nx`.
    fn state_dim(&self) -> usize;
    /// Number of parameters `np`.
    fn parameter_dim(&self) -> usize;
    /// Writes `f(t, x, p)` into `dxdt` (length `nx`).
    fn rhs<D: Scalar>(&self, t: D, x: &[D], p: &[D], dxdt: &mut [D]) -> Result<(), RhsError>;
}
