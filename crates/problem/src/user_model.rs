//! A compiled user model: tapes for the dynamics, costs and constraints, implementing
//! [`OcpModel`] on any scalar type.

use ascent_ode::{RhsError, Scalar};
use ascent_shooting::{dynamics_then_running_cost, ModelLabels, OcpModel};

use ascent_vehicle::{state_rates, VehicleParameters};

use crate::evaluation_error::{explain_non_finite, ExpressionLabels};
use crate::tape::{Tables, Tape};

/// Names of the built-in generic hypersonic vehicle's states and controls, in order.
pub const VEHICLE_STATES: [&str; 4] = ["h", "V", "gamma", "W"];
/// Controls of the built-in vehicle.
pub const VEHICLE_CONTROLS: [&str; 2] = ["alpha", "phi"];
/// Name of the built-in vehicle model in problem files.
pub const VEHICLE_MODEL: &str = "generic-hypersonic-vehicle";

/// Where the built-in vehicle's states (h, V, gamma, W) and controls (alpha, phi) sit in
/// the state and control vectors of a model that has more of them (a phase on the vehicle
/// in a user-model problem); the other states' rates are 0 there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VehicleLayout {
    /// Indices of h, V, gamma, W among the model's states.
    pub states: [usize; 4],
    /// Indices of alpha, phi among the model's controls.
    pub controls: [usize; 2],
}

/// A user model compiled from a problem file. Point tapes take `[t]`, states, controls,
/// static parameters; endpoint tapes take initial states, final states, `[tf]`, static
/// parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct UserModel {
    /// Number of states.
    pub nx: usize,
    /// Number of controls.
    pub nu: usize,
    /// Number of static parameters (`model.static_parameters`; 0 for the built-in vehicle).
    pub np: usize,
    /// The tables the tapes call.
    pub tables: Tables,
    /// `dx/dt` (nx outputs); unused when `vehicle` is set.
    pub dynamics: Tape,
    /// The built-in generic hypersonic vehicle: Eqs. (4)-(7) of Schmidt & Hermann for states
    /// (h ft, V ft/s, gamma rad, W lb) and controls (alpha rad, phi), from `ascent-vehicle`.
    pub vehicle: Option<VehicleParameters>,
    /// Where the vehicle's states and controls are, when they are not the model's first
    /// four states and two controls in order (`None`: they are).
    pub vehicle_layout: Option<VehicleLayout>,
    /// The integrand of the minimized objective (one output), if any.
    pub running: Option<Tape>,
    /// `dynamics` and `running` in one tape (nx + 1 outputs, their common instructions
    /// shared), when there is a running cost and no built-in vehicle.
    pub dynamics_and_running: Option<Tape>,
    /// The endpoint part of the minimized objective (one output).
    pub mayer: Tape,
    /// Path constraints (one output each).
    pub path: Tape,
    /// Boundary constraints (one output each).
    pub boundary: Tape,
    /// The expressions' names as the file spells their paths, for messages.
    pub labels: ExpressionLabels,
    /// A multi-phase problem's phases, each compiled with its own constants, dynamics and
    /// path constraints (its `dynamics`, `running` and `path` tapes are the phase's; empty
    /// for one phase).
    pub phases: Vec<UserModel>,
    /// A multi-phase problem's state jumps at each link (nx outputs each, in the phase's end
    /// state, constants and static parameters; evaluated with no controls).
    pub jumps: Vec<Tape>,
}

impl OcpModel for UserModel {
    fn state_dim(&self) -> usize {
        self.nx
    }
    fn control_dim(&self) -> usize {
        self.nu
    }
    fn parameter_dim(&self) -> usize {
        self.np
    }
    fn labels(&self) -> Option<&ModelLabels> {
        Some(&self.labels.model)
    }
    fn explain_non_finite(&self, t: f64, x: &[f64], u: &[f64], p: &[f64]) -> Option<String> {
        let mut out = vec![0.0; self.nx + usize::from(self.has_running_cost())];
        if self
            .dynamics_and_running_cost(t, x, u, p, &mut out)
            .is_err()
        {
            return None;
        }
        explain_non_finite(&self.labels, &self.tables, &out, (t, x, u, p))
    }
    fn dynamics<D: Scalar>(
        &self,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        dxdt: &mut [D],
    ) -> Result<(), RhsError> {
        if let Some(vehicle) = &self.vehicle {
            let layout = self.vehicle_layout.unwrap_or(VehicleLayout {
                states: [0, 1, 2, 3],
                controls: [0, 1],
            });
            let [h, v, gamma, w] = layout.states;
            let [alpha, phi] = layout.controls;
            let (r, _) = state_rates(vehicle, [x[h], x[v], x[gamma], x[w]], [u[alpha], u[phi]])
                .map_err(|e| RhsError(e.to_string()))?;
            if self.vehicle_layout.is_some() {
                dxdt.iter_mut().for_each(|d| *d = D::zero());
            }
            dxdt[h] = r.altitude_rate;
            dxdt[v] = r.velocity_rate;
            dxdt[gamma] = r.flight_path_angle_rate;
            dxdt[w] = r.weight_rate;
            return Ok(());
        }
        self.dynamics
            .eval([std::slice::from_ref(&t), x, u, p], &self.tables, dxdt);
        Ok(())
    }
    fn has_running_cost(&self) -> bool {
        self.running.is_some()
    }
    fn running_cost<D: Scalar>(&self, t: D, x: &[D], u: &[D], p: &[D]) -> D {
        let mut out = [D::from(0.0)];
        if let Some(tape) = &self.running {
            tape.eval([std::slice::from_ref(&t), x, u, p], &self.tables, &mut out);
        }
        out[0]
    }
    fn dynamics_and_running_cost<D: Scalar>(
        &self,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        out: &mut [D],
    ) -> Result<(), RhsError> {
        match &self.dynamics_and_running {
            Some(tape) => {
                tape.eval([std::slice::from_ref(&t), x, u, p], &self.tables, out);
                Ok(())
            }
            None => dynamics_then_running_cost(self, t, x, u, p, out),
        }
    }
    fn mayer_cost<D: Scalar>(&self, x0: &[D], xf: &[D], tf: D, p: &[D]) -> D {
        let mut out = [D::from(0.0)];
        self.mayer.eval(
            [x0, xf, std::slice::from_ref(&tf), p],
            &self.tables,
            &mut out,
        );
        out[0]
    }
    fn path_dim(&self) -> usize {
        self.path.outputs()
    }
    fn path_constraints<D: Scalar>(&self, t: D, x: &[D], u: &[D], p: &[D], out: &mut [D]) {
        self.path
            .eval([std::slice::from_ref(&t), x, u, p], &self.tables, out);
    }
    fn phase_explain_non_finite(
        &self,
        phase: usize,
        t: f64,
        x: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Option<String> {
        match self.phases.get(phase) {
            Some(model) => model.explain_non_finite(t, x, u, p),
            None => self.explain_non_finite(t, x, u, p),
        }
    }
    fn phase_dynamics_and_running_cost<D: Scalar>(
        &self,
        phase: usize,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        out: &mut [D],
    ) -> Result<(), RhsError> {
        match self.phases.get(phase) {
            Some(model) => model.dynamics_and_running_cost(t, x, u, p, out),
            None => self.dynamics_and_running_cost(t, x, u, p, out),
        }
    }
    fn phase_path_constraints<D: Scalar>(
        &self,
        phase: usize,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        out: &mut [D],
    ) {
        match self.phases.get(phase) {
            Some(model) => model.path_constraints(t, x, u, p, out),
            None => self.path_constraints(t, x, u, p, out),
        }
    }
    fn link_jump<D: Scalar>(&self, link: usize, x: &[D], p: &[D], jump: &mut [D]) {
        match self.jumps.get(link) {
            Some(tape) => tape.eval([&[D::zero()], x, &[], p], &self.tables, jump),
            None => jump.iter_mut().for_each(|j| *j = D::zero()),
        }
    }
    fn phase_endpoint<D: Scalar>(
        &self,
        starts: &[D],
        ends: &[D],
        times: &[D],
        p: &[D],
        out: &mut [D],
    ) {
        let inputs = [starts, ends, times, p];
        self.mayer.eval(inputs, &self.tables, &mut out[..1]);
        self.boundary.eval(inputs, &self.tables, &mut out[1..]);
    }
    fn boundary_dim(&self) -> usize {
        self.boundary.outputs()
    }
    fn boundary_constraints<D: Scalar>(&self, x0: &[D], xf: &[D], tf: D, p: &[D], out: &mut [D]) {
        self.boundary
            .eval([x0, xf, std::slice::from_ref(&tf), p], &self.tables, out);
    }
}

impl UserModel {
    /// The definitions' values at `(t, x, u, p)` (model units), in file order.
    pub fn definition_values(&self, t: f64, x: &[f64], u: &[f64], p: &[f64]) -> Vec<f64> {
        (self.labels.definition_tapes.iter())
            .map(|tape| {
                let mut out = [0.0];
                tape.eval([&[t], x, u, p], &self.tables, &mut out);
                out[0]
            })
            .collect()
    }

    /// The path constraints' expressions at `(t, x, u, p)` (model units), in file order.
    pub fn path_values(&self, t: f64, x: &[f64], u: &[f64], p: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.path.outputs()];
        self.path_constraints(t, x, u, p, &mut out);
        out
    }
}
