//! A compiled user model: tapes for the dynamics, costs and constraints, implementing
//! [`OcpModel`] on any scalar type.

use ascent_ode::{RhsError, Scalar};
use ascent_shooting::OcpModel;

use crate::tape::{Tables, Tape};

/// A user model compiled from a problem file. Point tapes take `[t]`, states, controls;
/// endpoint tapes take initial states, final states, `[tf]`.
#[derive(Clone, Debug, PartialEq)]
pub struct UserModel {
    /// Number of states.
    pub nx: usize,
    /// Number of controls.
    pub nu: usize,
    /// The tables the tapes call.
    pub tables: Tables,
    /// `dx/dt` (nx outputs).
    pub dynamics: Tape,
    /// The integrand of the minimized objective (one output), if any.
    pub running: Option<Tape>,
    /// The endpoint part of the minimized objective (one output).
    pub mayer: Tape,
    /// Path constraints (one output each).
    pub path: Tape,
    /// Boundary constraints (one output each).
    pub boundary: Tape,
}

impl OcpModel for UserModel {
    fn state_dim(&self) -> usize {
        self.nx
    }
    fn control_dim(&self) -> usize {
        self.nu
    }
    fn dynamics<D: Scalar>(&self, t: D, x: &[D], u: &[D], dxdt: &mut [D]) -> Result<(), RhsError> {
        self.dynamics
            .eval([std::slice::from_ref(&t), x, u], &self.tables, dxdt);
        Ok(())
    }
    fn has_running_cost(&self) -> bool {
        self.running.is_some()
    }
    fn running_cost<D: Scalar>(&self, t: D, x: &[D], u: &[D]) -> D {
        let mut out = [D::from(0.0)];
        if let Some(tape) = &self.running {
            tape.eval([std::slice::from_ref(&t), x, u], &self.tables, &mut out);
        }
        out[0]
    }
    fn mayer_cost<D: Scalar>(&self, x0: &[D], xf: &[D], tf: D) -> D {
        let mut out = [D::from(0.0)];
        self.mayer
            .eval([x0, xf, std::slice::from_ref(&tf)], &self.tables, &mut out);
        out[0]
    }
    fn path_dim(&self) -> usize {
        self.path.outputs()
    }
    fn path_constraints<D: Scalar>(&self, t: D, x: &[D], u: &[D], out: &mut [D]) {
        self.path
            .eval([std::slice::from_ref(&t), x, u], &self.tables, out);
    }
    fn boundary_dim(&self) -> usize {
        self.boundary.outputs()
    }
    fn boundary_constraints<D: Scalar>(&self, x0: &[D], xf: &[D], tf: D, out: &mut [D]) {
        self.boundary
            .eval([x0, xf, std::slice::from_ref(&tf)], &self.tables, out);
    }
}
