//! One shooting interval as an ODE in its normalized time, with the controls, the static
//! parameters and the final time as ODE parameters.
//!
//! Interval k covers normalized time `tau in [tau_k, tau_{k+1}]`, physical time `t = tau T`.
//! With `sigma in [0, 1]` the fraction of the interval, `tau = tau_k + sigma dtau_k` and
//!
//! ```text
//! dx/dsigma = T dtau_k f(t, x, u(sigma), p),   u = q_k (piecewise constant) or
//!                                               u = (1 - sigma) q_k + sigma q_{k+1} (linear),
//! dl/dsigma = T dtau_k L(t, x, u, p)            (running cost as a quadrature state),
//! ```
//!
//! integrated over `sigma in [0, 1]`. The ODE parameters are `(q_k, [q_{k+1}], p_k, T)`, so
//! the derivatives with respect to the static parameters and the final time are ordinary
//! parameter derivatives.

use crate::model::OcpModel;
use arrayvec::ArrayVec;
use ascent_ode::{OdeSystem, RhsError, Scalar};

/// Largest number of controls an interval supports (stack buffer size).
pub const MAX_CONTROLS: usize = 16;

/// The ODE of one shooting interval.
pub(crate) struct ShootingInterval<'a, M> {
    pub model: &'a M,
    pub tau_start: f64,
    pub tau_length: f64,
    pub piecewise_linear: bool,
}

impl<M: OcpModel> ShootingInterval<'_, M> {
    fn running(&self) -> bool {
        self.model.has_running_cost()
    }
}

impl<M: OcpModel> OdeSystem for ShootingInterval<'_, M> {
    fn state_dim(&self) -> usize {
        self.model.state_dim() + usize::from(self.running())
    }

    fn parameter_dim(&self) -> usize {
        let nu = self.model.control_dim();
        let np = self.model.parameter_dim();
        if self.piecewise_linear {
            2 * nu + np + 1
        } else {
            nu + np + 1
        }
    }

    fn rhs<D: Scalar>(&self, sigma: D, x: &[D], p: &[D], dx: &mut [D]) -> Result<(), RhsError> {
        let nx = self.model.state_dim();
        let nu = self.model.control_dim();
        let np = self.model.parameter_dim();
        let tf = p[p.len() - 1];
        let params = &p[p.len() - 1 - np..p.len() - 1];
        // piecewise-constant controls are the parameters themselves; interpolated ones go
        // to a buffer of nu values (a zero-filled [D; MAX_CONTROLS] was 2.7 kB per call on
        // second-order dual numbers, a visible share of the derivative pass)
        let mut interpolated: ArrayVec<D, MAX_CONTROLS> = ArrayVec::new();
        let u = if self.piecewise_linear {
            for i in 0..nu {
                interpolated.push(p[i] + (p[nu + i] - p[i]) * sigma);
            }
            &interpolated[..]
        } else {
            &p[..nu]
        };
        let t = tf * (sigma * self.tau_length + self.tau_start);
        let rate = tf * self.tau_length;
        self.model.dynamics(t, &x[..nx], u, params, &mut dx[..nx])?;
        for d in dx[..nx].iter_mut() {
            *d *= rate;
        }
        if self.running() {
            dx[nx] = self.model.running_cost(t, &x[..nx], u, params) * rate;
        }
        Ok(())
    }
}
