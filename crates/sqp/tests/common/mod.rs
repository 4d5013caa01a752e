//! Shared test and benchmark support: a dense-derivative NLP wrapper whose gradient,
//! Jacobian and Lagrangian Hessian come from hyper-dual numbers (exact to rounding),
//! and the Hock-Schittkowski problems (`hock_schittkowski_problems`).
#![allow(dead_code)]

pub mod hs_problems;

use ascent_sqp::{EvalError, Nlp, NlpStructure};
use num_dual::HyperDual64;

/// Objective and constraints of a test problem, evaluated in hyper-dual numbers.
pub type Functions = fn(&[HyperDual64]) -> (HyperDual64, Vec<HyperDual64>);

/// (row, col) triplets of a sparsity pattern.
pub type Pattern = Vec<(usize, usize)>;

/// A small NLP with dense derivative patterns computed by hyper-dual numbers.
pub struct DenseAdNlp {
    /// Number of variables.
    pub n: usize,
    /// Number of constraints.
    pub m: usize,
    /// The functions.
    pub functions: Functions,
}

impl DenseAdNlp {
    /// The wrapper for `functions` with n variables and m constraints.
    pub fn new(n: usize, m: usize, functions: Functions) -> Self {
        DenseAdNlp { n, m, functions }
    }

    /// Dense Jacobian pattern (row-major) and dense upper-triangle Hessian pattern.
    pub fn patterns(&self) -> (Pattern, Pattern) {
        let jac = (0..self.m)
            .flat_map(|i| (0..self.n).map(move |j| (i, j)))
            .collect();
        let hess = (0..self.n)
            .flat_map(|j| (0..=j).map(move |i| (i, j)))
            .collect();
        (jac, hess)
    }

    /// A structure with these patterns and the given bounds.
    pub fn structure(
        &self,
        variable_lower: Vec<f64>,
        variable_upper: Vec<f64>,
        constraint_lower: Vec<f64>,
        constraint_upper: Vec<f64>,
    ) -> NlpStructure {
        let (jacobian_pattern, hessian_pattern) = self.patterns();
        NlpStructure {
            variables: self.n,
            variable_lower,
            variable_upper,
            constraint_lower,
            constraint_upper,
            jacobian_pattern,
            hessian_pattern,
            variable_blocks: Vec::new(),
            hard_rows: Vec::new(),
        }
    }

    fn eval(
        &self,
        x: &[f64],
        i: Option<usize>,
        j: Option<usize>,
    ) -> (HyperDual64, Vec<HyperDual64>) {
        let xs: Vec<HyperDual64> = x
            .iter()
            .enumerate()
            .map(|(k, &v)| {
                let e1 = if Some(k) == i { 1.0 } else { 0.0 };
                let e2 = if Some(k) == j { 1.0 } else { 0.0 };
                HyperDual64::new(v, e1, e2, 0.0)
            })
            .collect();
        (self.functions)(&xs)
    }
}

impl Nlp for DenseAdNlp {
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(self.eval(x, None, None).0.re)
    }

    fn gradient(&mut self, x: &[f64], gradient: &mut [f64]) -> Result<(), EvalError> {
        for (j, g) in gradient.iter_mut().enumerate() {
            *g = self.eval(x, Some(j), None).0.eps1;
        }
        Ok(())
    }

    fn constraints(&mut self, x: &[f64], constraints: &mut [f64]) -> Result<(), EvalError> {
        for (c, v) in constraints.iter_mut().zip(self.eval(x, None, None).1) {
            *c = v.re;
        }
        Ok(())
    }

    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        for j in 0..self.n {
            let c = self.eval(x, Some(j), None).1;
            for i in 0..self.m {
                values[i * self.n + j] = c[i].eps1;
            }
        }
        Ok(())
    }

    fn lagrangian_hessian_values(
        &mut self,
        x: &[f64],
        objective_factor: f64,
        multipliers: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let mut k = 0;
        for j in 0..self.n {
            for i in 0..=j {
                let (f, c) = self.eval(x, Some(i), Some(j));
                let mut h = objective_factor * f.eps1eps2;
                for (l, ci) in multipliers.iter().zip(&c) {
                    h += l * ci.eps1eps2;
                }
                values[k] = h;
                k += 1;
            }
        }
        Ok(())
    }
}
