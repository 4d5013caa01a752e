//! The optimal control problem's functions, generic over the scalar type.

use ascent_ode::{RhsError, Scalar};

/// The functions of an optimal control problem on `t in [0, tf]`:
///
/// ```text
/// minimize  mayer(x(0), x(tf), tf) + integral_0^tf running_cost(t, x, u) dt
/// subject to  dx/dt = dynamics(t, x, u),
///             path_lower <= path(t, x, u) <= path_upper   (at the nodes),
///             boundary_lower <= boundary(x(0), x(tf), tf) <= boundary_upper,
/// ```
///
/// plus the bounds of [`OcpBounds`](crate::OcpBounds). Every function is generic over the
/// scalar so the transcription gets exact first and second derivatives. Units are the
/// model's own (for the vehicle problem ft, lb, s, rad).
pub trait OcpModel: Sync {
    /// Number of states `nx`.
    fn state_dim(&self) -> usize;
    /// Number of controls `nu`.
    fn control_dim(&self) -> usize;
    /// Writes `dx/dt = f(t, x, u)` into `dxdt`.
    fn dynamics<D: Scalar>(&self, t: D, x: &[D], u: &[D], dxdt: &mut [D]) -> Result<(), RhsError>;

    /// True when the objective has an integral term (integrated as an extra quadrature state).
    fn has_running_cost(&self) -> bool {
        false
    }
    /// The integrand of the Lagrange term.
    fn running_cost<D: Scalar>(&self, t: D, x: &[D], u: &[D]) -> D {
        let _ = (x, u);
        t * 0.0
    }
    /// The Mayer term (default 0).
    fn mayer_cost<D: Scalar>(&self, x0: &[D], xf: &[D], tf: D) -> D {
        let _ = (x0, xf);
        tf * 0.0
    }

    /// Number of path constraints.
    fn path_dim(&self) -> usize {
        0
    }
    /// Path constraint values `c(t, x, u)`, enforced at every node.
    fn path_constraints<D: Scalar>(&self, t: D, x: &[D], u: &[D], out: &mut [D]) {
        let _ = (t, x, u, out);
    }

    /// Number of general boundary constraints.
    fn boundary_dim(&self) -> usize {
        0
    }
    /// Boundary constraint values `g(x(0), x(tf), tf)`.
    fn boundary_constraints<D: Scalar>(&self, x0: &[D], xf: &[D], tf: D, out: &mut [D]) {
        let _ = (x0, xf, tf, out);
    }
}
