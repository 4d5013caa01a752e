//! The optimal control problem's functions, generic over the scalar type.

use ascent_ode::{RhsError, Scalar};

use crate::model_labels::ModelLabels;

/// The functions of an optimal control problem on `t in [0, tf]`:
///
/// ```text
/// minimize  mayer(x(0), x(tf), tf, p) + integral_0^tf running_cost(t, x, u, p) dt
/// subject to  dx/dt = dynamics(t, x, u, p),
///             path_lower <= path(t, x, u, p) <= path_upper   (at the nodes),
///             boundary_lower <= boundary(x(0), x(tf), tf, p) <= boundary_upper,
/// ```
///
/// plus the bounds of [`OcpBounds`](crate::OcpBounds). `p` are the static (constant)
/// parameters: [`parameter_dim`](OcpModel::parameter_dim) values, constant over the whole
/// trajectory and chosen by the optimizer within `OcpBounds::parameter` (empty for models
/// without parameters). Every function is generic over the scalar so the transcription gets
/// exact first and second derivatives. Units are the model's own (for the vehicle problem
/// ft, lb, s, rad): `t` and `tf` in time units, `x` in state units, `u` in control units, `p`
/// in parameter units.
pub trait OcpModel: Sync {
    /// Number of states `nx`.
    fn state_dim(&self) -> usize;
    /// Number of controls `nu`.
    fn control_dim(&self) -> usize;
    /// Number of static parameters `np` (default 0).
    fn parameter_dim(&self) -> usize {
        0
    }
    /// Names of the variables and constraint outputs for messages (default none: indices).
    fn labels(&self) -> Option<&ModelLabels> {
        None
    }
    /// For messages: which of the model's expressions is not finite at `(t, x, u, p)`
    /// (model units) and why, when the model can tell (default: it cannot).
    fn explain_non_finite(&self, t: f64, x: &[f64], u: &[f64], p: &[f64]) -> Option<String> {
        let _ = (t, x, u, p);
        None
    }
    /// [`Self::explain_non_finite`] for the model of `phase` (counted from 0) of a
    /// multi-phase problem (default: the one-phase explanation).
    fn phase_explain_non_finite(
        &self,
        phase: usize,
        t: f64,
        x: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Option<String> {
        let _ = phase;
        self.explain_non_finite(t, x, u, p)
    }
    /// Writes `dx/dt = f(t, x, u, p)` (state units per time unit) into `dxdt`, at time `t`
    /// (time units) with states `x`, controls `u` and static parameters `p` (model units).
    fn dynamics<D: Scalar>(
        &self,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        dxdt: &mut [D],
    ) -> Result<(), RhsError>;

    /// True when the objective has an integral term (integrated as an extra quadrature state).
    fn has_running_cost(&self) -> bool {
        false
    }
    /// The integrand `L(t, x, u, p)` of the Lagrange term (objective units per time unit).
    fn running_cost<D: Scalar>(&self, t: D, x: &[D], u: &[D], p: &[D]) -> D {
        let _ = (x, u, p);
        t * 0.0
    }
    /// [`dynamics`](OcpModel::dynamics) into `out[..nx]` and, with a running cost,
    /// [`running_cost`](OcpModel::running_cost) into `out[nx]` (`out` has `nx + 1` entries
    /// then, else `nx`): one call per point for models that share work between the two
    /// (the default calls both).
    fn dynamics_and_running_cost<D: Scalar>(
        &self,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        out: &mut [D],
    ) -> Result<(), RhsError> {
        dynamics_then_running_cost(self, t, x, u, p, out)
    }
    /// The Mayer term `phi(x(0), x(tf), tf, p)` (objective units; default 0).
    fn mayer_cost<D: Scalar>(&self, x0: &[D], xf: &[D], tf: D, p: &[D]) -> D {
        let _ = (x0, xf, p);
        tf * 0.0
    }

    /// Multi-phase problems: phase `phase`'s dynamics and running cost, as
    /// [`dynamics_and_running_cost`](OcpModel::dynamics_and_running_cost) (default: the same
    /// functions in every phase).
    fn phase_dynamics_and_running_cost<D: Scalar>(
        &self,
        phase: usize,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        out: &mut [D],
    ) -> Result<(), RhsError> {
        let _ = phase;
        self.dynamics_and_running_cost(t, x, u, p, out)
    }
    /// Multi-phase problems: phase `phase`'s path constraints, as
    /// [`path_constraints`](OcpModel::path_constraints) (default: the same in every phase).
    fn phase_path_constraints<D: Scalar>(
        &self,
        phase: usize,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        out: &mut [D],
    ) {
        let _ = phase;
        self.path_constraints(t, x, u, p, out)
    }
    /// Multi-phase problems: the state jump at link `link` (from the end of phase `link` to
    /// the start of phase `link + 1`), `x_start = x_end + jump(x_end, p)` (state units; a
    /// function of the phase's end state and the static parameters). Default: none
    /// (continuous states).
    fn link_jump<D: Scalar>(&self, link: usize, x: &[D], p: &[D], jump: &mut [D]) {
        let _ = (link, x, p);
        jump.iter_mut().for_each(|j| *j = D::zero());
    }

    /// Multi-phase problems: the Mayer term (`out[0]`) and the boundary constraints
    /// (`out[1..]`) of the K phases' start and end states and end times: `starts` and
    /// `ends` hold K state vectors (phase j's at `j nx..(j + 1) nx`), `times` the end times
    /// `t_1..t_K` (time units). Default: the one-phase functions of the first start, the last
    /// end and `t_K`.
    fn phase_endpoint<D: Scalar>(
        &self,
        starts: &[D],
        ends: &[D],
        times: &[D],
        p: &[D],
        out: &mut [D],
    ) {
        let nx = self.state_dim();
        let k = times.len();
        let (x0, xf, tf) = (&starts[..nx], &ends[(k - 1) * nx..k * nx], times[k - 1]);
        out[0] = self.mayer_cost(x0, xf, tf, p);
        self.boundary_constraints(x0, xf, tf, p, &mut out[1..]);
    }

    /// Number of path constraints.
    fn path_dim(&self) -> usize {
        0
    }
    /// Path constraint values `c(t, x, u, p)` (their own units), enforced at every node.
    fn path_constraints<D: Scalar>(&self, t: D, x: &[D], u: &[D], p: &[D], out: &mut [D]) {
        let _ = (t, x, u, p, out);
    }

    /// Number of general boundary constraints.
    fn boundary_dim(&self) -> usize {
        0
    }
    /// Boundary constraint values `g(x(0), x(tf), tf, p)` (their own units).
    fn boundary_constraints<D: Scalar>(&self, x0: &[D], xf: &[D], tf: D, p: &[D], out: &mut [D]) {
        let _ = (x0, xf, tf, p, out);
    }
}

/// [`OcpModel::dynamics_and_running_cost`] by its two calls: [`OcpModel::dynamics`] into
/// `out[..nx]`, then (with a running cost) [`OcpModel::running_cost`] into `out[nx]`.
pub fn dynamics_then_running_cost<M: OcpModel + ?Sized, D: Scalar>(
    model: &M,
    t: D,
    x: &[D],
    u: &[D],
    p: &[D],
    out: &mut [D],
) -> Result<(), RhsError> {
    let nx = x.len();
    model.dynamics(t, x, u, p, &mut out[..nx])?;
    if model.has_running_cost() {
        out[nx] = model.running_cost(t, x, u, p);
    }
    Ok(())
}
