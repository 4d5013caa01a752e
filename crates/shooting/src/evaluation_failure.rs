//! A shooting interval's integration failure as a message in the model's own terms: the
//! interval's time span, the point where the dynamics first stopped being finite (found by
//! integrating the interval again and watching every stage), the expression the model names
//! there ([`OcpModel::explain_non_finite`]) and the states and controls by name.

use std::sync::Mutex;

use ascent_ode::{
    integrate, IntegrationError, IntegrationErrorKind, Method, OdeSystem, RhsError, Scalar,
    StepSequence,
};
use ascent_sqp::{EvalError, Nlp};

use crate::model::OcpModel;
use crate::model_labels::describe_point;
use crate::problem::ControlParameterization;
use crate::transcription::{NodeValues, Transcription};

/// An ODE system that records the first point (normalized time, state) where the wrapped
/// system's rates are not finite; the rates themselves pass through unchanged.
struct FirstNonFinite<'s, S> {
    system: &'s S,
    found: Mutex<Option<(f64, Vec<f64>)>>,
}

impl<S: OdeSystem> OdeSystem for FirstNonFinite<'_, S> {
    fn state_dim(&self) -> usize {
        self.system.state_dim()
    }
    fn parameter_dim(&self) -> usize {
        self.system.parameter_dim()
    }
    fn rhs<D: Scalar>(&self, t: D, x: &[D], p: &[D], dxdt: &mut [D]) -> Result<(), RhsError> {
        self.system.rhs(t, x, p, dxdt)?;
        if dxdt.iter().any(|v| !v.re().is_finite()) {
            let mut found = self.found.lock().unwrap_or_else(|e| e.into_inner());
            if found.is_none() {
                *found = Some((t.re(), x.iter().map(|v| v.re()).collect()));
            }
        }
        Ok(())
    }
}

impl<M: OcpModel> Transcription<'_, M> {
    /// Interval k's integration failure `e` at the cached nodes as an evaluation error.
    pub(crate) fn interval_eval_error(&self, k: usize, e: IntegrationError) -> EvalError {
        let Some(nodes) = self.cache.nodes.as_ref() else {
            return EvalError::new(format!("shooting interval {k}: {e}"));
        };
        let tau0 = self.tau[k];
        let tau1 = if self.layout.link[k] {
            tau0
        } else {
            self.tau[k + 1]
        };
        let span = format!(
            "shooting interval {k} (t = {} to {})",
            self.time_at(nodes, k, tau0),
            self.time_at(nodes, k, tau1)
        );
        let model_time = |sigma: f64| self.time_at(nodes, k, tau0 + sigma * (tau1 - tau0));
        let nx = self.layout.nx;
        let nu = nodes.controls[k].len();
        let controls_at = |sigma: f64| -> Vec<f64> {
            let q = &nodes.controls[k];
            if self.layout.controls(k) == ControlParameterization::PiecewiseLinear {
                let q1 = &nodes.controls[k + 1];
                (0..nu).map(|i| q[i] + (q1[i] - q[i]) * sigma).collect()
            } else {
                q.clone()
            }
        };
        let parameters = &nodes.parameters[k];
        match &e.kind {
            IntegrationErrorKind::Rhs(m) => EvalError::new(format!("{span}: {m}")),
            IntegrationErrorKind::InvalidInput(_) => EvalError::new(format!("{span}: {e}")),
            kind => {
                if let Some((sigma, x)) = self.first_non_finite_rate(k) {
                    let (t, u) = (model_time(sigma), controls_at(sigma));
                    let what = if self.layout.phases > 0 {
                        self.model.phase_explain_non_finite(
                            self.layout.node_phase[k],
                            t,
                            &x[..nx],
                            &u,
                            parameters,
                        )
                    } else {
                        self.model.explain_non_finite(t, &x[..nx], &u, parameters)
                    }
                    .unwrap_or_else(|| "the dynamics are not finite".into());
                    return EvalError::new(format!(
                        "{span}: {what} at {}",
                        describe_point(self.model.labels(), t, &x, &u, parameters)
                    ));
                }
                let t = model_time(e.time);
                EvalError::new(format!(
                    "{span}: {kind} after {}",
                    describe_point(
                        self.model.labels(),
                        t,
                        &e.state,
                        &controls_at(e.time),
                        parameters
                    )
                ))
            }
        }
    }

    /// Integrates interval k again (values only, the transcription's integrator) and
    /// returns the first stage point `(sigma in [0, 1], augmented state)` where the rates
    /// are not finite, if there is one.
    fn first_non_finite_rate(&self, k: usize) -> Option<(f64, Vec<f64>)> {
        let nodes = self.cache.nodes.as_ref()?;
        let system = self.interval_system(k);
        let watch = FirstNonFinite {
            system: &system,
            found: Mutex::new(None),
        };
        let (x0, p) = self.interval_point(nodes, k);
        let method = self.interval_method(k);
        let _ = match method {
            _ if self.layout.link[k] => crate::transcription::link_steps()
                .propagate(&watch, 0.0, 1.0, &x0, &p)
                .map(|_| ()),
            Method::Rk4 { steps } => StepSequence::uniform(method.tableau(), steps.max(1))
                .propagate(&watch, 0.0, 1.0, &x0, &p)
                .map(|_| ()),
            _ => integrate(&watch, &method, 0.0, 1.0, &x0, &p).map(|_| ()),
        };
        watch.found.into_inner().unwrap_or_else(|e| e.into_inner())
    }
}

impl<M: OcpModel> Transcription<'_, M> {
    /// Evaluates the objective, the constraints and their first derivatives once at `nodes`
    /// (physical units), as the solver's first iteration does: `None` when all are finite,
    /// else the message that names the first value that is not.
    pub fn evaluate_at(&mut self, nodes: &NodeValues) -> Option<String> {
        let x = self.pack(nodes);
        let st = self.structure();
        let mut c = vec![0.0; st.constraints()];
        let mut g = vec![0.0; st.variables];
        let mut j = vec![0.0; st.jacobian_pattern.len()];
        let first = self
            .objective(&x)
            .and_then(|_| self.constraints(&x, &mut c))
            .and_then(|_| self.gradient(&x, &mut g))
            .and_then(|_| self.jacobian_values(&x, &mut j));
        first.err().map(|e| e.message)
    }
}
