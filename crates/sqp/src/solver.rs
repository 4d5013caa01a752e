//! The SQP iteration: QP step, l1 merit line search with second-order correction,
//! elastic mode, termination on scaled KKT errors.

use std::io::Write;
use std::time::Instant;

use clarabel::solver::DefaultSettings;

use crate::bfgs::DampedBfgs;
use crate::convexification::{
    BlockEigenClipping, Convexification, ConvexificationInput, ConvexificationReport,
};
use crate::filter::{Acceptance, Filter};
use crate::kkt::kkt_errors;
use crate::log::{format_record, scientific, LogSink, HEADER};
use crate::merit::{merit, violation_l1, violation_max};
use crate::options::{
    Globalization, HessianMode, InertiaCorrection, InitialMultipliers, SqpOptions,
};
use crate::problem::{InputError, Nlp, NlpStructure};
use crate::qp::{QpKind, QpOutcome, QpSolution, QpSubproblem};
use crate::result::{
    EvaluationCounts, IterationRecord, KktErrors, SqpResult, SqpStatus, SqpTimings,
};

/// The SQP solver for one NLP structure.
pub struct Sqp {
    structure: NlpStructure,
    options: SqpOptions,
    convexification: Box<dyn Convexification>,
    /// Given starting multipliers (constraint rows, variable bounds), if any.
    initial_multipliers: Option<(Vec<f64>, Vec<f64>)>,
}

impl std::fmt::Debug for Sqp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sqp")
            .field("structure", &self.structure)
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

/// Values at one point.
#[derive(Debug, Clone)]
struct Point {
    x: Vec<f64>,
    objective: f64,
    constraints: Vec<f64>,
}

/// Why an evaluation failed (function name and detail).
struct EvalFailure {
    message: String,
}

fn first_non_finite(values: &[f64]) -> Option<(usize, f64)> {
    values
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
        .map(|(i, &v)| (i, v))
}

impl Sqp {
    /// A solver for `structure` with `options` and the default convexification
    /// [`BlockEigenClipping`]. Fails with a message naming the bad field.
    pub fn new(structure: NlpStructure, options: SqpOptions) -> Result<Self, InputError> {
        structure.validate()?;
        options.validate()?;
        Ok(Sqp {
            structure,
            options,
            convexification: Box::new(BlockEigenClipping::default()),
            initial_multipliers: None,
        })
    }

    /// Starts from these multipliers (of the constraint rows and of the variable bounds, in
    /// the convention of [`SqpResult`]) in place of the estimate of
    /// [`SqpOptions::initial_multipliers`]: a warm start from a related solve, such as the
    /// previous mesh of a refinement. The estimate's QP is still set up (it seeds the
    /// predicted active set); only its multipliers are replaced.
    pub fn with_initial_multipliers(mut self, constraints: Vec<f64>, bounds: Vec<f64>) -> Self {
        self.initial_multipliers = Some((constraints, bounds));
        self
    }

    /// Replaces the convexification strategy (used with [`HessianMode::Exact`]).
    pub fn with_convexification(mut self, convexification: Box<dyn Convexification>) -> Self {
        self.convexification = convexification;
        self
    }

    /// The problem structure.
    pub fn structure(&self) -> &NlpStructure {
        &self.structure
    }

    /// The options.
    pub fn options(&self) -> &SqpOptions {
        &self.options
    }

    /// Solves from `x0` without writing a log.
    pub fn solve(&mut self, nlp: &mut dyn Nlp, x0: &[f64]) -> Result<SqpResult, InputError> {
        self.run(nlp, x0, None)
    }

    /// Solves from `x0`, writing the iteration log (per `options.verbosity`) to `log`.
    pub fn solve_with_log(
        &mut self,
        nlp: &mut dyn Nlp,
        x0: &[f64],
        log: &mut dyn Write,
    ) -> Result<SqpResult, InputError> {
        self.run(nlp, x0, Some(log))
    }

    fn run<'s>(
        &'s mut self,
        nlp: &'s mut dyn Nlp,
        x0: &[f64],
        log: Option<&'s mut dyn Write>,
    ) -> Result<SqpResult, InputError> {
        let st = &self.structure;
        let n = st.variables;
        if x0.len() != n {
            return Err(InputError::new(
                "x0",
                format!("has length {} but the problem has {n} variables", x0.len()),
            ));
        }
        if let Some((j, v)) = first_non_finite(x0) {
            return Err(InputError::new(
                format!("x0[{j}]"),
                format!("= {v}; give a finite starting point"),
            ));
        }
        if let Some((c, b)) = &self.initial_multipliers {
            if c.len() != st.constraints() || b.len() != n {
                return Err(InputError::new(
                    "initial multipliers",
                    format!(
                        "have {} constraint and {} bound values but the problem has {} constraints and {n} variables",
                        c.len(),
                        b.len(),
                        st.constraints()
                    ),
                ));
            }
            if let Some((j, v)) = first_non_finite(c).or_else(|| first_non_finite(b)) {
                return Err(InputError::new(
                    format!("initial multipliers[{j}]"),
                    format!("= {v}; give finite multipliers"),
                ));
            }
        }
        let mut run = Run::new(st, &self.options, &mut *self.convexification, nlp, log);
        run.given_multipliers = self.initial_multipliers.clone();
        Ok(run.solve(x0))
    }
}

/// Iterates whose merit the non-monotone line search may not exceed (1 = monotone).
/// State of one solve.
struct Run<'a> {
    /// Multipliers given for the start ([`Sqp::with_initial_multipliers`]).
    given_multipliers: Option<(Vec<f64>, Vec<f64>)>,
    /// The last accepted step came from Clarabel's interior-point QP (not from a predicted
    /// active set): the QP active set is still changing.
    last_step_interior_point: bool,
    st: &'a NlpStructure,
    opt: &'a SqpOptions,
    convexification: &'a mut dyn Convexification,
    nlp: &'a mut dyn Nlp,
    log: LogSink<'a>,
    timings: SqpTimings,
    counts: EvaluationCounts,
    qp: QpSubproblem,
    /// Position of each user Hessian triplet in the QP Hessian values.
    hessian_position: Vec<usize>,
    hessian_rows: Vec<usize>,
    hessian_cols: Vec<usize>,
    jacobian_rows: Vec<usize>,
    jacobian_cols: Vec<usize>,
    blocks: Vec<std::ops::Range<usize>>,
    bfgs: Option<(DampedBfgs, Vec<usize>)>,
    user_hessian: Vec<f64>,
    /// Storage index of each diagonal entry of the QP Hessian.
    diagonal_positions: Vec<usize>,
    /// The QP Hessian is the convexification's output with no block regularized (exact
    /// mode, after `build_hessian`), so that with the convexification's linear-term
    /// correction the QP is the exact-Hessian QP: its gradient gets the correction and its
    /// multipliers are recovered (`Convexification::gradient_correction`, docs/sqp.md).
    exact_qp: bool,
    /// The constraint constants c0 the current QP was built from.
    qp_constants: Vec<f64>,
    /// The Lagrangian Hessian before convexification, in the QP Hessian's layout, and
    /// whether the convexification regularized it (then the step's QP is first tried with
    /// it on the predicted active set, [`Run::exact_hessian_step`]).
    lagrangian_hessian: Vec<f64>,
    regularized: bool,
    /// The QP gradient with the convexification's correction (buffer).
    corrected_gradient: Vec<f64>,
}

impl<'a> Run<'a> {
    /// The lines before the iteration log: the NLP's size, the tolerances and a legend of
    /// the columns and info letters.
    fn log_preamble(&self) -> Vec<String> {
        let st = self.st;
        let o = self.opt;
        let equalities = st
            .constraint_lower
            .iter()
            .zip(&st.constraint_upper)
            .filter(|(l, u)| l == u)
            .count();
        vec![
            format!(
                "NLP: {} variables, {} constraints ({} equalities), Jacobian {} nonzeros, Hessian {} nonzeros (upper triangle)",
                st.variables,
                st.constraint_lower.len(),
                equalities,
                st.jacobian_pattern.len(),
                st.hessian_pattern.len()
            ),
            format!(
                "tolerances: constraint violation {}, stationarity {}, complementarity {}; acceptable {}, {}, {} for {} iterates; at most {} iterations",
                scientific(o.primal_tolerance, 1),
                scientific(o.stationarity_tolerance, 1),
                scientific(o.complementarity_tolerance, 1),
                scientific(o.acceptable_primal_tolerance, 1),
                scientific(o.acceptable_stationarity_tolerance, 1),
                scientific(o.acceptable_complementarity_tolerance, 1),
                o.acceptable_iterations,
                o.max_iterations
            ),
            "columns: objective of the NLP as minimized (scaled), inf_pr constraint violation, inf_du stationarity, compl complementarity, alpha step length, penalty l1 merit penalty, qp_it QP iterations, regul Hessian regularization; info: s second-order correction, e elastic QP, a QP on the predicted active set, x Lagrangian Hessian, c speculative QP".to_string(),
        ]
    }

    fn new(
        st: &'a NlpStructure,
        opt: &'a SqpOptions,
        convexification: &'a mut dyn Convexification,
        nlp: &'a mut dyn Nlp,
        log: Option<&'a mut dyn Write>,
    ) -> Self {
        let n = st.variables;
        let blocks = st.blocks();
        let mut settings = DefaultSettings::<f64> {
            verbose: false,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            tol_gap_abs: opt.qp_tol_gap_abs,
            tol_gap_rel: opt.qp_tol_gap_rel,
            tol_feas: opt.qp_tol_feas,
            max_iter: opt.qp_max_iterations,
            iterative_refinement_enable: opt.qp_iterative_refinement,
            ..DefaultSettings::default()
        };
        settings.max_threads = 1;
        let (entries, bfgs) = match opt.hessian_mode {
            HessianMode::Exact => {
                let mut e = st.hessian_pattern.clone();
                e.extend(convexification.required_pattern(n, &blocks, &st.hessian_pattern));
                (e, None)
            }
            HessianMode::Bfgs => (
                Vec::new(),
                Some(DampedBfgs::new(std::iter::once(0..n).collect())),
            ),
            HessianMode::BlockBfgs => (Vec::new(), Some(DampedBfgs::new(blocks.clone()))),
        };
        let entries = match &bfgs {
            Some(b) => b.pattern(),
            None => entries,
        };
        let mut qp = QpSubproblem::new(st, &entries, settings, opt.qp_active_set_prediction);
        qp.set_inertia_correction(opt.inertia_correction);
        qp.set_speculative(opt.qp_speculation);
        qp.set_seeded_rounds(opt.seeded_qp_rounds);
        let layout = &qp.hessian_layout;
        // the user's Hessian pattern is part of the QP layout only in exact mode
        let hessian_position = if bfgs.is_none() {
            st.hessian_pattern
                .iter()
                .map(|&(r, c)| {
                    layout
                        .position(r, c)
                        .expect("pattern entry is in the layout")
                })
                .collect()
        } else {
            Vec::new()
        };
        let (hessian_rows, hessian_cols) = layout.entries().into_iter().unzip();
        let diagonal_positions = (0..n)
            .map(|j| {
                layout
                    .position(j, j)
                    .expect("the diagonal is in the layout")
            })
            .collect();
        let (jacobian_rows, jacobian_cols) = st.jacobian_pattern.iter().copied().unzip();
        let bfgs = bfgs.map(|b| {
            let pos = b
                .pattern()
                .iter()
                .map(|&(r, c)| layout.position(r, c).expect("BFGS entry is in the layout"))
                .collect();
            (b, pos)
        });
        Run {
            given_multipliers: None,
            last_step_interior_point: false,
            st,
            opt,
            convexification,
            nlp,
            log: LogSink::new(log, opt.verbosity),
            timings: SqpTimings::default(),
            counts: EvaluationCounts::default(),
            qp,
            hessian_position,
            hessian_rows,
            hessian_cols,
            jacobian_rows,
            jacobian_cols,
            blocks,
            bfgs,
            user_hessian: vec![0.0; st.hessian_pattern.len()],
            diagonal_positions,
            exact_qp: false,
            qp_constants: Vec::new(),
            lagrangian_hessian: Vec::new(),
            regularized: false,
            corrected_gradient: vec![0.0; st.variables],
        }
    }

    /// Sets the QP's gradient and right-hand sides from the linearization constants `c0`;
    /// with an exact convexified Hessian the gradient gets the convexification's correction.
    fn set_qp_linearization(&mut self, gradient: &[f64], c0: &[f64], x: &[f64]) {
        if self.exact_qp {
            let linear = &mut self.corrected_gradient;
            linear.fill(0.0);
            self.convexification.gradient_correction(c0, linear);
            for (l, g) in linear.iter_mut().zip(gradient) {
                *l += g;
            }
            self.qp.set_linearization(self.st, linear, c0, x);
        } else {
            self.qp.set_linearization(self.st, gradient, c0, x);
        }
        self.qp_constants.clear();
        self.qp_constants.extend_from_slice(c0);
    }

    fn clamp(&self, x: &mut [f64]) {
        for (j, v) in x.iter_mut().enumerate() {
            *v = v
                .max(self.st.variable_lower[j])
                .min(self.st.variable_upper[j]);
        }
    }

    /// Objective and constraints at x.
    fn evaluate(&mut self, x: &[f64]) -> Result<Point, EvalFailure> {
        let mut c = vec![0.0; self.st.constraints()];
        self.counts.objective += 1;
        let f = self.nlp.objective(x).map_err(|e| EvalFailure {
            message: format!("objective returned an error: {e}"),
        })?;
        if !f.is_finite() {
            return Err(EvalFailure {
                message: format!("objective returned {f}"),
            });
        }
        self.counts.constraints += 1;
        self.nlp.constraints(x, &mut c).map_err(|e| EvalFailure {
            message: format!("constraints returned an error: {e}"),
        })?;
        if let Some((i, v)) = first_non_finite(&c) {
            return Err(EvalFailure {
                message: format!("constraints returned c[{i}] = {v}"),
            });
        }
        Ok(Point {
            x: x.to_vec(),
            objective: f,
            constraints: c,
        })
    }

    /// Gradient and Jacobian at x.
    fn derivatives(
        &mut self,
        x: &[f64],
        gradient: &mut [f64],
        jacobian: &mut [f64],
    ) -> Result<(), EvalFailure> {
        let t = Instant::now();
        self.counts.gradient += 1;
        let r = self.nlp.gradient(x, gradient).map_err(|e| EvalFailure {
            message: format!("gradient returned an error: {e}"),
        });
        let r = r.and_then(|_| match first_non_finite(gradient) {
            Some((j, v)) => Err(EvalFailure {
                message: format!("gradient returned g[{j}] = {v}"),
            }),
            None => Ok(()),
        });
        let r = r.and_then(|_| {
            self.counts.jacobian += 1;
            self.nlp
                .jacobian_values(x, jacobian)
                .map_err(|e| EvalFailure {
                    message: format!("jacobian_values returned an error: {e}"),
                })
        });
        let r = r.and_then(|_| match first_non_finite(jacobian) {
            Some((k, v)) => Err(EvalFailure {
                message: format!(
                    "jacobian_values returned entry {k} (row {}, col {}) = {v}",
                    self.st.jacobian_pattern[k].0, self.st.jacobian_pattern[k].1
                ),
            }),
            None => Ok(()),
        });
        self.timings.derivatives += t.elapsed().as_secs_f64();
        r
    }

    /// Fills the QP Hessian values; returns the convexification report.
    fn build_hessian(
        &mut self,
        iteration: usize,
        point: &Point,
        jacobian: &[f64],
        multipliers: &[f64],
        bound_multipliers: &[f64],
    ) -> Result<ConvexificationReport, (SqpStatus, String)> {
        let t = Instant::now();
        self.exact_qp = false;
        self.regularized = false;
        let result = if let Some((bfgs, pos)) = &self.bfgs {
            self.qp.hessian_values.fill(0.0);
            for (v, &p) in bfgs.upper_values().zip(pos) {
                self.qp.hessian_values[p] = v;
            }
            Ok(ConvexificationReport::default())
        } else {
            self.counts.hessian += 1;
            match self.nlp.lagrangian_hessian_values(
                &point.x,
                1.0,
                multipliers,
                &mut self.user_hessian,
            ) {
                Err(e) => Err((
                    SqpStatus::EvaluationError,
                    format!("lagrangian_hessian_values returned an error: {e}"),
                )),
                Ok(()) => {
                    if let Some((k, v)) = first_non_finite(&self.user_hessian) {
                        Err((
                            SqpStatus::EvaluationError,
                            format!(
                                "lagrangian_hessian_values returned entry {k} (row {}, col {}) = {v}",
                                self.st.hessian_pattern[k].0, self.st.hessian_pattern[k].1
                            ),
                        ))
                    } else {
                        self.qp.hessian_values.fill(0.0);
                        for (v, &p) in self.user_hessian.iter().zip(&self.hessian_position) {
                            self.qp.hessian_values[p] += v;
                        }
                        if self.opt.exact_hessian_on_prediction && self.opt.qp_active_set_prediction
                        {
                            self.lagrangian_hessian.clone_from(&self.qp.hessian_values);
                        }
                        let input = ConvexificationInput {
                            variables: self.st.variables,
                            iteration,
                            hessian_rows: &self.hessian_rows,
                            hessian_cols: &self.hessian_cols,
                            jacobian_rows: &self.jacobian_rows,
                            jacobian_cols: &self.jacobian_cols,
                            jacobian_values: jacobian,
                            constraint_lower: &self.st.constraint_lower,
                            constraint_upper: &self.st.constraint_upper,
                            constraint_values: &point.constraints,
                            multipliers,
                            variable_values: &point.x,
                            variable_lower: &self.st.variable_lower,
                            variable_upper: &self.st.variable_upper,
                            bound_multipliers,
                            blocks: &self.blocks,
                        };
                        self.convexification
                            .convexify(&input, &mut self.qp.hessian_values)
                            .map_err(|e| {
                                (SqpStatus::QpFailed, format!("convexification failed: {e}"))
                            })
                            .and_then(|report| match first_non_finite(&self.qp.hessian_values) {
                                Some((k, v)) => Err((
                                    SqpStatus::QpFailed,
                                    format!("convexification produced Hessian entry {k} = {v}"),
                                )),
                                None => {
                                    self.exact_qp = report.modified_blocks == 0;
                                    self.regularized = report.modified_blocks > 0;
                                    Ok(report)
                                }
                            })
                    }
                }
            }
        };
        self.timings.hessian += t.elapsed().as_secs_f64();
        result
    }

    /// Multiplier estimates for the first exact Hessian ([`InitialMultipliers`]): the
    /// least-squares estimate, or the multipliers of the QP with an identity Hessian at the
    /// starting point (a projected-gradient step), which is also the fallback when the
    /// least-squares factorization fails. Left at zero if that QP is not solved.
    fn initial_multipliers(
        &mut self,
        point: &Point,
        gradient: &[f64],
        jacobian: &[f64],
        lambda: &mut [f64],
        nu: &mut [f64],
    ) {
        let t = Instant::now();
        self.qp.hessian_values.fill(0.0);
        for j in 0..self.st.variables {
            if let Some(p) = self.qp.hessian_layout.position(j, j) {
                self.qp.hessian_values[p] = 1.0;
            }
        }
        self.qp.set_jacobian(jacobian);
        self.exact_qp = false;
        self.set_qp_linearization(gradient, &point.constraints, &point.x);
        self.timings.qp_setup += t.elapsed().as_secs_f64();
        if self.opt.initial_multipliers == InitialMultipliers::LeastSquares {
            if let Some((l, n)) = self.qp.least_squares_multipliers() {
                lambda.copy_from_slice(&l);
                nu.copy_from_slice(&n);
                self.qp.seed_prediction();
                return;
            }
        }
        if self.qp.equality_constrained() {
            // no inequality rows: one factorization of the whole QP solves it exactly,
            // where Clarabel's interior-point method takes several iterations
            self.qp.seed_prediction();
        }
        if let QpOutcome::Solved(s) = self.solve_qp(QpKind::Plain) {
            lambda.copy_from_slice(&s.multipliers);
            nu.copy_from_slice(&s.bound_multipliers);
        }
    }

    /// d'Bd with the current QP Hessian values.
    fn curvature(&self, d: &[f64]) -> f64 {
        quadratic_form(
            &self.hessian_rows,
            &self.hessian_cols,
            &self.qp.hessian_values,
            d,
        )
    }

    /// l1 violation of the linearization c + J d.
    fn linearized_violation(&self, c: &[f64], jacobian: &[f64], d: &[f64]) -> f64 {
        let mut lin = c.to_vec();
        for (k, &(i, j)) in self.st.jacobian_pattern.iter().enumerate() {
            lin[i] += jacobian[k] * d[j];
        }
        violation_l1(self.st, &lin)
    }

    /// After a convexification that regularized the Hessian, the step's QP with the
    /// Lagrangian Hessian itself, solved on the predicted active set: accepted when it ends
    /// at a KKT point whose factorization has the inertia of a minimizer on its working set
    /// (the reduced Hessian positive definite there, which the stage-wise test does not see
    /// when curvature is negative within a stage but positive overall) and, with the limited
    /// [`InertiaCorrection`], the curvature along the step is positive (the merit
    /// function's slope needs it; the full correction, meant for the filter search, asks
    /// for the inertia alone, as IPOPT). The step is then
    /// Newton's, with its multipliers. The caller checks that the Hessian was regularized and
    /// `exact_hessian_on_prediction` is on.
    fn exact_hessian_step(&mut self) -> Option<QpSolution> {
        let t = Instant::now();
        let (rows, cols, hessian) = (
            &self.hessian_rows,
            &self.hessian_cols,
            &self.lagrangian_hessian,
        );
        let curvature_test = self.opt.inertia_correction.curvature_test();
        let accepted = self.qp.try_on_prediction(hessian, |d| {
            !curvature_test || quadratic_form(rows, cols, hessian, d) > 0.0
        });
        self.timings.qp_solve += t.elapsed().as_secs_f64();
        if accepted.is_some() {
            self.log.line(
                2,
                "       QP with the Lagrangian Hessian solved on the predicted active set",
            );
        }
        accepted
    }

    /// The Lagrangian Hessian's step failed its line search: back to the penalty and the
    /// predicted working set from before it.
    fn drop_exact_step(&mut self, penalty: &mut f64, penalty_before: f64) {
        *penalty = penalty_before;
        self.qp.revert_prediction();
        self.log.line(
            2,
            "       line search failed on the Lagrangian Hessian's step: convexified QP",
        );
    }

    fn solve_qp(&mut self, kind: QpKind) -> QpOutcome {
        let t = Instant::now();
        let mut out = self.qp.solve(kind);
        if let (QpKind::Plain, true, QpOutcome::Solved(s)) = (kind, self.exact_qp, &mut out) {
            self.convexification.recover_multipliers(
                &self.qp_constants,
                &s.step,
                &mut s.multipliers,
            );
        }
        self.timings.qp_solve += t.elapsed().as_secs_f64();
        if self.log.enabled(2) {
            let text = match &out {
                QpOutcome::Solved(s) => format!(
                    "       QP {kind:?}: {} in {} iterations, |d| = {:.3e}, elastic slack = {:.3e}",
                    match s.retry {
                        None if s.predicted => "solved on the predicted active set".to_string(),
                        Some(attempt) => format!("solved {}", attempt.label()),
                        None if s.reduced_accuracy => "almost solved".to_string(),
                        None => "solved".to_string(),
                    },
                    s.iterations,
                    s.step.iter().fold(0.0f64, |a, v| a.max(v.abs())),
                    s.elastic_slack
                ),
                QpOutcome::Infeasible => format!("       QP {kind:?}: primal infeasible"),
                QpOutcome::Failed(e) => format!("       QP {kind:?}: failed: {e}"),
            };
            self.log.line(2, &text);
        }
        out
    }

    fn converged(&self, k: &KktErrors) -> bool {
        k.primal_infeasibility <= self.opt.primal_tolerance
            && k.stationarity <= self.opt.stationarity_tolerance
            && k.complementarity <= self.opt.complementarity_tolerance
    }

    fn acceptable(&self, k: &KktErrors) -> bool {
        k.primal_infeasibility <= self.opt.acceptable_primal_tolerance
            && k.stationarity <= self.opt.acceptable_stationarity_tolerance
            && k.complementarity <= self.opt.acceptable_complementarity_tolerance
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &mut self,
        status: SqpStatus,
        message: String,
        point: Point,
        multipliers: Vec<f64>,
        bound_multipliers: Vec<f64>,
        kkt: KktErrors,
        history: Vec<IterationRecord>,
        start: Instant,
    ) -> SqpResult {
        self.timings.total = start.elapsed().as_secs_f64();
        let t = &self.timings;
        if self.log.enabled(1) {
            let lines = [
                String::new(),
                format!("SQP status: {status} ({message})"),
                format!(
                    "iterations {}, objective (scaled, as minimized) {}, inf_pr {}, inf_du {}, compl {}",
                    history.len().saturating_sub(1),
                    scientific(point.objective, 12),
                    scientific(kkt.primal_infeasibility, 2),
                    scientific(kkt.stationarity, 2),
                    scientific(kkt.complementarity, 2)
                ),
                format!(
                    "time [s]: total {} = functions {} + derivatives {} + hessian {} + qp set-up {} + qp solve {} + line search {} (+ rest)",
                    scientific(t.total, 3),
                    scientific(t.function_evaluations, 3),
                    scientific(t.derivatives, 3),
                    scientific(t.hessian, 3),
                    scientific(t.qp_setup, 3),
                    scientific(t.qp_solve, 3),
                    scientific(t.line_search, 3)
                ),
            ];
            for l in lines {
                self.log.line(1, &l);
            }
        }
        SqpResult {
            status,
            message,
            x: point.x,
            objective: point.objective,
            constraint_values: point.constraints,
            constraint_multipliers: multipliers,
            bound_multipliers,
            iterations: history.len().saturating_sub(1),
            kkt,
            history,
            timings: self.timings,
            evaluations: self.counts,
        }
    }

    fn solve(&mut self, x0: &[f64]) -> SqpResult {
        let start = Instant::now();
        let n = self.st.variables;
        let m = self.st.constraints();
        let nj = self.st.jacobian_pattern.len();
        let mut x = x0.to_vec();
        self.clamp(&mut x);
        let mut lambda = vec![0.0; m];
        let mut nu = vec![0.0; n];
        let mut gradient = vec![0.0; n];
        let mut jacobian = vec![0.0; nj];
        let nan_point = |x: &[f64]| Point {
            x: x.to_vec(),
            objective: f64::NAN,
            constraints: vec![f64::NAN; m],
        };

        if self.log.enabled(1) {
            for line in self.log_preamble() {
                self.log.line(1, &line);
            }
        }
        self.log.line(1, HEADER);
        let t = Instant::now();
        let first = self.evaluate(&x);
        self.timings.function_evaluations += t.elapsed().as_secs_f64();
        let mut point = match first {
            Ok(p) => p,
            Err(e) => {
                let msg = format!("at the starting point: {}", e.message);
                return self.finish(
                    SqpStatus::EvaluationError,
                    msg,
                    nan_point(&x),
                    lambda,
                    nu,
                    KktErrors::not_evaluated(),
                    Vec::new(),
                    start,
                );
            }
        };
        if let Err(e) = self.derivatives(&x, &mut gradient, &mut jacobian) {
            let msg = format!("at the starting point: {}", e.message);
            return self.finish(
                SqpStatus::EvaluationError,
                msg,
                point,
                lambda,
                nu,
                KktErrors::not_evaluated(),
                Vec::new(),
                start,
            );
        }
        if self.bfgs.is_none() && m > 0 {
            self.initial_multipliers(&point, &gradient, &jacobian, &mut lambda, &mut nu);
        }
        if let Some((c, b)) = self.given_multipliers.take() {
            lambda.copy_from_slice(&c);
            nu.copy_from_slice(&b);
        }
        let mut penalty = self.opt.initial_penalty;
        let mut filter = Filter::new(violation_l1(self.st, &point.constraints), self.opt.armijo);
        // (objective, l1 violation) of the last iterates, for the non-monotone reference
        let mut recent: std::collections::VecDeque<(f64, f64)> = std::collections::VecDeque::new();
        let mut elastic = false;
        let mut history: Vec<IterationRecord> = Vec::new();
        let mut acceptable_count = 0usize;
        let mut short_steps = 0usize;
        let mut record = IterationRecord::default();
        let mut iteration = 0usize;
        loop {
            let kkt = kkt_errors(
                self.st,
                &point.x,
                &gradient,
                &point.constraints,
                &jacobian,
                &lambda,
                &nu,
            );
            record.iteration = iteration;
            record.objective = point.objective;
            record.constraint_violation = kkt.primal_infeasibility;
            record.stationarity = kkt.stationarity;
            record.complementarity = kkt.complementarity;
            history.push(record);
            self.log.line(1, &format_record(&record));
            let stop = |s: &mut Self,
                        status: SqpStatus,
                        msg: String,
                        p: Point,
                        l: Vec<f64>,
                        v: Vec<f64>,
                        h: Vec<IterationRecord>| {
                s.finish(status, msg, p, l, v, kkt, h, start)
            };
            if self.converged(&kkt) {
                return stop(
                    self,
                    SqpStatus::Converged,
                    "scaled KKT errors below tolerances".into(),
                    point,
                    lambda,
                    nu,
                    history,
                );
            }
            if self.acceptable(&kkt) {
                acceptable_count += 1;
            } else {
                acceptable_count = 0;
            }
            // a stall at the acceptable level on unregularized steps from the predicted active
            // set (the stationarity not halved over the last two steps): the factorization's
            // accuracy, not the QP, limits the steps (robot arm, docs/sqp.md), so the QPs go to
            // Clarabel from here. Not after a regularized step: Clarabel would solve the
            // convexified QP, where the Lagrangian Hessian's step on the prediction is what
            // converges (alp rider)
            let earlier = history.len().checked_sub(PREDICTION_STALL_ITERATES);
            if acceptable_count >= PREDICTION_STALL_ITERATES
                && record.predicted_active_set
                && record.regularization == 0.0
                && earlier.is_some_and(|k| {
                    kkt.stationarity > PREDICTION_STALL_PROGRESS * history[k].stationarity
                })
                && self.qp.end_prediction()
            {
                self.log.line(
                    1,
                    &format!(
                        "       stall: {acceptable_count} iterates at the acceptable level with \
                         the stationarity not halved in two steps on the predicted active set; \
                         every QP goes to Clarabel from here"
                    ),
                );
            }
            if self.opt.acceptable_iterations > 0
                && acceptable_count >= self.opt.acceptable_iterations
            {
                let msg = format!(
                    "KKT errors at acceptable level for {acceptable_count} consecutive iterates"
                );
                return stop(
                    self,
                    SqpStatus::AcceptableLevel,
                    msg,
                    point,
                    lambda,
                    nu,
                    history,
                );
            }
            if crate::interrupt::interrupt_requested() {
                let msg = format!("interrupted at iteration {iteration}: the current iterate");
                return stop(
                    self,
                    SqpStatus::Interrupted,
                    msg,
                    point,
                    lambda,
                    nu,
                    history,
                );
            }
            if iteration >= self.opt.max_iterations {
                let (status, msg) = if self.acceptable(&kkt) {
                    (
                        SqpStatus::AcceptableLevel,
                        "iteration limit reached at an acceptable point".to_string(),
                    )
                } else {
                    (
                        SqpStatus::MaxIterations,
                        format!("iteration limit {} reached", self.opt.max_iterations),
                    )
                };
                return stop(self, status, msg, point, lambda, nu, history);
            }

            // QP Hessian
            let report = match self.build_hessian(iteration, &point, &jacobian, &lambda, &nu) {
                Ok(r) => r,
                Err((status, msg)) => {
                    let p = if status == SqpStatus::EvaluationError {
                        nan_point(&point.x)
                    } else {
                        point
                    };
                    return stop(self, status, msg, p, lambda, nu, history);
                }
            };
            if report.modified_blocks > 0 && self.log.enabled(2) {
                self.log.line(
                    2,
                    &format!(
                    "       convexification: {} block(s) modified, largest eigenvalue raise {:.3e}",
                    report.modified_blocks, report.regularization
                ),
                );
            }
            let t = Instant::now();
            self.qp.set_jacobian(&jacobian);
            self.set_qp_linearization(&gradient, &point.constraints, &point.x);
            self.timings.qp_setup += t.elapsed().as_secs_f64();

            let violation = violation_l1(self.st, &point.constraints);
            recent.push_back((point.objective, violation));
            if recent.len() > self.opt.nonmonotone_memory {
                recent.pop_front();
            }
            let mut qp_iterations = 0u32;
            let speculations_before = self.qp.speculations_used();
            // the step: solve (plain, then elastic if needed) and line search
            let base_hessian = self.qp.hessian_values.clone();
            let mut shift = 0.0f64;
            let mut shift_retries = 0usize;
            // the Lagrangian Hessian's step is tried once per iteration; if its line search
            // fails, the iteration goes on as if it had not been tried (penalty included)
            let mut exact_allowed = true;
            let penalty_before = penalty;
            let accepted = loop {
                if !elastic {
                    self.qp.speculate();
                }
                let exact_tried = exact_allowed
                    && !elastic
                    && shift == 0.0
                    && kkt.primal_infeasibility <= self.opt.inertia_correction.violation_limit()
                    && self.regularized
                    && self.opt.exact_hessian_on_prediction;
                // after a step from Clarabel's QP the previous active set is a poor guess:
                // the convexified QP first, and the Lagrangian Hessian tried on its active
                // set (Goddard 10/10/18 -> 9/8/17 iterations at N = 25/50/100, every other
                // benchmark, SSTO and compare solve unchanged; docs/performance.md)
                let mut convexified = (exact_tried && self.last_step_interior_point)
                    .then(|| self.solve_qp(QpKind::Plain));
                let exact = match &convexified {
                    Some(QpOutcome::Solved(_)) | None if exact_tried => self.exact_hessian_step(),
                    _ => None,
                };
                let sol: QpSolution = if let Some(s) = exact {
                    s
                } else if !elastic {
                    match convexified
                        .take()
                        .unwrap_or_else(|| self.solve_qp(QpKind::Plain))
                    {
                        QpOutcome::Solved(s) => s,
                        QpOutcome::Infeasible => {
                            self.log
                                .line(2, "       linearization inconsistent: elastic mode");
                            elastic = true;
                            continue;
                        }
                        QpOutcome::Failed(e) => {
                            if kkt.primal_infeasibility > self.opt.primal_tolerance {
                                // an ill-conditioned, nearly inconsistent QP: the elastic QP is better posed
                                self.log.line(2, &format!("       {e}: elastic mode"));
                                elastic = true;
                                continue;
                            }
                            return stop(self, SqpStatus::QpFailed, e, point, lambda, nu, history);
                        }
                    }
                } else {
                    let mut rho = penalty
                        .max(self.opt.elastic_penalty)
                        .min(self.opt.elastic_penalty_max);
                    loop {
                        let s = match self.solve_qp(QpKind::Elastic(rho)) {
                            QpOutcome::Solved(s) => s,
                            QpOutcome::Infeasible => {
                                return stop(self, SqpStatus::QpFailed, "the elastic QP was reported infeasible (bounds on x inconsistent?)".into(), point, lambda, nu, history);
                            }
                            QpOutcome::Failed(e) => {
                                return stop(
                                    self,
                                    SqpStatus::QpFailed,
                                    format!("elastic QP: {e}"),
                                    point,
                                    lambda,
                                    nu,
                                    history,
                                );
                            }
                        };
                        qp_iterations += s.iterations;
                        let reduction = violation
                            - self.linearized_violation(&point.constraints, &jacobian, &s.step);
                        if reduction >= 0.1 * violation || rho >= self.opt.elastic_penalty_max {
                            penalty = penalty.max(rho);
                            if rho >= self.opt.elastic_penalty_max
                                && reduction <= 1e-9 * violation.max(1.0)
                                && kkt.primal_infeasibility > self.opt.primal_tolerance
                                && !self.reduces_violation(&point.x, &s.step, violation)
                            {
                                let msg = format!(
                                    "the elastic QP at penalty {rho:.1e} cannot reduce the constraint violation {violation:.6e} (l1): locally infeasible"
                                );
                                return stop(
                                    self,
                                    SqpStatus::LocallyInfeasible,
                                    msg,
                                    point,
                                    lambda,
                                    nu,
                                    history,
                                );
                            }
                            break s;
                        }
                        rho = (rho * 10.0).min(self.opt.elastic_penalty_max);
                    }
                };
                if sol.predicted {
                    self.qp.cancel_speculation();
                }
                if !elastic {
                    qp_iterations += sol.iterations;
                }
                // converged with the QP multipliers at the current point?
                let kkt_qp = kkt_errors(
                    self.st,
                    &point.x,
                    &gradient,
                    &point.constraints,
                    &jacobian,
                    &sol.multipliers,
                    &sol.bound_multipliers,
                );
                if self.converged(&kkt_qp) {
                    let msg = "scaled KKT errors below tolerances (QP multipliers)".to_string();
                    return self.finish(
                        SqpStatus::Converged,
                        msg,
                        point,
                        sol.multipliers,
                        sol.bound_multipliers,
                        kkt_qp,
                        history,
                        start,
                    );
                }
                let d = &sol.step;
                let lin_violation = self.linearized_violation(&point.constraints, &jacobian, d);
                let gd: f64 = gradient.iter().zip(d).map(|(a, b)| a * b).sum();
                if !elastic {
                    let dbd = self.curvature(d).max(0.0);
                    let mut required = sol.multipliers.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                    let delta = violation - lin_violation;
                    if delta > 1e-12 * violation.max(1.0) {
                        required = required.max((gd + 0.5 * dbd) / (0.5 * delta));
                    }
                    if required > self.opt.elastic_penalty_max {
                        // multipliers beyond the largest elastic penalty: the linearization is
                        // close to inconsistent
                        self.log.line(2, &format!("       required penalty {required:.3e} exceeds elastic_penalty_max: elastic mode"));
                        elastic = true;
                        continue;
                    }
                    // the penalty never decreases: lowered (it was divided by 10 when 10 times
                    // above the required value), orbit raising let the objective run ahead of
                    // feasibility (34 iterations at N = 50 instead of 20, docs/performance.md)
                    if penalty < required {
                        penalty = 1.2 * required + 1e-8;
                        self.log
                            .line(2, &format!("       penalty raised to {penalty:.3e}"));
                    }
                }
                // Non-monotone reference (Grippo, Lampariello & Lucidi 1986): the largest merit,
                // at the current penalty, of the last iterates, so that a step may raise the
                // merit for a few iterations (Maratos effect, curved constraints).
                let phi0 = recent
                    .iter()
                    .map(|&(f, v)| merit(f, penalty, v))
                    .fold(merit(point.objective, penalty, violation), f64::max);
                let allow_shift = shift_retries < MAX_SHIFT_RETRIES;
                if self.opt.globalization == Globalization::FilterLineSearch && !elastic {
                    match self.filter_line_search(
                        &point,
                        &sol,
                        &jacobian,
                        &gradient,
                        &mut filter,
                        allow_shift,
                    ) {
                        Ok(step) => break Some((step, sol)),
                        Err(LineSearchFailure::TooShort) if sol.lagrangian_hessian => {
                            self.drop_exact_step(&mut penalty, penalty_before);
                            exact_allowed = false;
                            continue;
                        }
                        Err(LineSearchFailure::TooShort) => {
                            shift = self.raise_shift(&base_hessian, shift, "filter step length");
                            shift_retries += 1;
                            continue;
                        }
                        Err(_) => self
                            .log
                            .line(2, "       filter line search failed: merit line search"),
                    }
                }
                let slope = (gd + penalty * (lin_violation - violation)).min(0.0);
                match self.line_search(
                    &point,
                    &sol,
                    &jacobian,
                    &gradient,
                    penalty,
                    phi0,
                    slope,
                    elastic,
                    allow_shift,
                ) {
                    Ok(step) => {
                        if self.opt.globalization == Globalization::FilterLineSearch {
                            // a step the filter refused: record the iterate, unblock the new one
                            filter.augment(violation, point.objective);
                            let theta = violation_l1(self.st, &step.point.constraints);
                            filter.release(theta, step.point.objective);
                        }
                        break Some((step, sol));
                    }
                    Err(LineSearchFailure::TooShort | LineSearchFailure::NoDecrease)
                        if sol.lagrangian_hessian =>
                    {
                        self.drop_exact_step(&mut penalty, penalty_before);
                        exact_allowed = false;
                        continue;
                    }
                    Err(LineSearchFailure::TooShort) => {
                        // the QP model is poor (tiny curvature): shift its diagonal and re-solve
                        shift = self.raise_shift(&base_hessian, shift, "step length");
                        shift_retries += 1;
                        continue;
                    }
                    Err(LineSearchFailure::Evaluation(p, msg)) => {
                        return stop(
                            self,
                            SqpStatus::EvaluationError,
                            msg,
                            p,
                            lambda,
                            nu,
                            history,
                        );
                    }
                    Err(LineSearchFailure::NoDecrease) => {
                        if !elastic && kkt.primal_infeasibility > self.opt.primal_tolerance {
                            self.log
                                .line(2, "       line search failed: retrying with the elastic QP");
                            elastic = true;
                            continue;
                        }
                        break None;
                    }
                }
            };
            if let Some((_, s)) = &accepted {
                self.last_step_interior_point = !s.predicted;
            }
            let Some((step, sol)) = accepted else {
                let status = if elastic
                    && penalty >= self.opt.elastic_penalty_max
                    && kkt.primal_infeasibility > self.opt.primal_tolerance
                {
                    SqpStatus::LocallyInfeasible
                } else {
                    SqpStatus::LineSearchFailed
                };
                let msg = format!("no step length >= {:.1e} decreases the l1 merit function (penalty {penalty:.3e})", self.opt.min_step);
                return stop(self, status, msg, point, lambda, nu, history);
            };

            // take the step
            let alpha = step.alpha;
            let old_gradient = gradient.clone();
            let old_jacobian = jacobian.clone();
            let old_x = point.x.clone();
            point = step.point;
            // the multipliers follow the primal step length, except in a stall: after
            // STALL_STEPS accepted steps in a row shorter than STALL_STEP_LENGTH they take the
            // QP's multipliers whole, so that a poor estimate in the Hessian (which keeps the
            // steps short, which keeps the estimate) is replaced (docs/sqp.md)
            short_steps = if alpha < STALL_STEP_LENGTH {
                short_steps + 1
            } else {
                0
            };
            let alpha_multipliers = if short_steps >= STALL_STEPS {
                short_steps = 0;
                self.log.line(
                    1,
                    &format!(
                        "       stall: {STALL_STEPS} steps shorter than {STALL_STEP_LENGTH}; \
                         the multipliers take the QP's"
                    ),
                );
                1.0
            } else {
                alpha
            };
            for (l, s) in lambda.iter_mut().zip(&sol.multipliers) {
                *l += alpha_multipliers * (s - *l);
            }
            for (v, s) in nu.iter_mut().zip(&sol.bound_multipliers) {
                *v += alpha_multipliers * (s - *v);
            }
            let xnew = point.x.clone();
            // a whole step to a feasible point: likely the last iterate (Newton's local
            // convergence), so the NLP may skip its second derivatives there
            let last_likely = alpha == 1.0
                && violation_max(self.st, &point.constraints) <= self.opt.primal_tolerance;
            self.nlp.hessian_expected(!last_likely);
            if let Err(e) = self.derivatives(&xnew, &mut gradient, &mut jacobian) {
                history.push(IterationRecord {
                    iteration: iteration + 1,
                    objective: point.objective,
                    ..record
                });
                return self.finish(
                    SqpStatus::EvaluationError,
                    e.message,
                    point,
                    lambda,
                    nu,
                    KktErrors::default(),
                    history,
                    start,
                );
            }
            if let Some((bfgs, _)) = &mut self.bfgs {
                let t = Instant::now();
                let s: Vec<f64> = xnew.iter().zip(&old_x).map(|(a, b)| a - b).collect();
                let mut y: Vec<f64> = gradient
                    .iter()
                    .zip(&old_gradient)
                    .map(|(a, b)| a - b)
                    .collect();
                for (k, &(i, j)) in self.st.jacobian_pattern.iter().enumerate() {
                    y[j] += (jacobian[k] - old_jacobian[k]) * lambda[i];
                }
                bfgs.update(&s, &y);
                self.timings.hessian += t.elapsed().as_secs_f64();
            }
            if elastic && sol.elastic_slack <= 1e-9 * (1.0 + violation) {
                elastic = false;
            }
            record = IterationRecord {
                iteration: iteration + 1,
                step_length: alpha,
                penalty,
                qp_iterations: qp_iterations + step.qp_iterations,
                regularization: if sol.lagrangian_hessian {
                    sol.hessian_shift
                } else {
                    report.regularization + shift
                },
                second_order_correction: step.second_order_correction,
                elastic: sol.elastic_slack > 0.0 || matches!(step.kind, QpKind::Elastic(_)),
                predicted_active_set: sol.predicted,
                lagrangian_hessian: sol.lagrangian_hessian,
                speculative_qp: self.qp.speculations_used() > speculations_before,
                ..IterationRecord::default()
            };
            iteration += 1;
        }
    }

    /// Raises the diagonal shift of the QP Hessian `base` after a step of the line search
    /// (`search`) fell below [`SHORT_STEP`]: [`SHIFT_INITIAL`] times the Hessian's scale first,
    /// then [`SHIFT_GROWTH`] times the previous `shift`. Sets the QP Hessian to `base` plus the
    /// new shift on the diagonal and returns the new shift.
    fn raise_shift(&mut self, base: &[f64], shift: f64, search: &str) -> f64 {
        let shift = if shift == 0.0 {
            SHIFT_INITIAL * base_scale(base)
        } else {
            shift * SHIFT_GROWTH
        };
        self.qp.hessian_values.copy_from_slice(base);
        for &p in &self.diagonal_positions {
            self.qp.hessian_values[p] += shift;
        }
        self.log.line(
            2,
            &format!(
                "       {search} below {SHORT_STEP:.0e}: diagonal shift {shift:.3e} and new QP"
            ),
        );
        shift
    }

    /// The filter line search (module `filter`): backtracking from the full step, a
    /// second-order correction when the full step is rejected and raises the violation.
    /// Fails with `TooShort` below [`SHORT_STEP`] when `allow_shift` (the caller shifts the QP
    /// Hessian and re-solves), else with `NoDecrease` below the filter's minimum step.
    fn filter_line_search(
        &mut self,
        point: &Point,
        sol: &QpSolution,
        jacobian: &[f64],
        gradient: &[f64],
        filter: &mut Filter,
        allow_shift: bool,
    ) -> Result<AcceptedStep, LineSearchFailure> {
        let t = Instant::now();
        // the objective's directional derivative g'd
        let slope: f64 = gradient.iter().zip(&sol.step).map(|(a, b)| a * b).sum();
        let theta = violation_l1(self.st, &point.constraints);
        let current = (theta, point.objective);
        let alpha_min = filter.min_step(theta, slope).max(self.opt.min_step);
        let mut alpha = 1.0f64;
        let mut soc_qp_iterations = 0u32;
        let mut result = Err(LineSearchFailure::NoDecrease);
        let whole_only = sol.whole_step_only();
        while alpha >= alpha_min {
            if (allow_shift && alpha < SHORT_STEP) || (whole_only && alpha < 1.0) {
                result = Err(LineSearchFailure::TooShort);
                break;
            }
            let xt = self.trial_point(&point.x, &sol.step, alpha);
            let Ok(trial) = self.evaluate(&xt) else {
                alpha *= self.opt.backtracking_factor;
                continue;
            };
            let theta_t = violation_l1(self.st, &trial.constraints);
            let verdict = filter.judge(current, slope, alpha, (theta_t, trial.objective));
            if self.log.enabled(2) {
                self.log.line(
                    2,
                    &format!(
                        "       alpha {alpha:.3e}: theta {theta_t:.6e} phi {:.10e}: {verdict:?}",
                        trial.objective
                    ),
                );
            }
            if verdict != Acceptance::Rejected {
                result = Ok((trial, alpha, false, verdict));
                break;
            }
            if alpha == 1.0
                && theta_t >= theta
                && self.opt.second_order_correction
                && !trial.constraints.is_empty()
            {
                let (corrected, iterations) =
                    self.second_order_point(point, sol, jacobian, gradient, &trial, QpKind::Plain);
                soc_qp_iterations += iterations;
                if let Some(corrected) = corrected {
                    let theta_c = violation_l1(self.st, &corrected.constraints);
                    let verdict = filter.judge(current, slope, 1.0, (theta_c, corrected.objective));
                    self.log.line(
                        2,
                        &format!(
                            "       second-order correction: theta {theta_c:.6e} phi {:.10e}: {verdict:?}",
                            corrected.objective
                        ),
                    );
                    if verdict != Acceptance::Rejected {
                        result = Ok((corrected, 1.0, true, verdict));
                        break;
                    }
                }
            }
            alpha *= self.opt.backtracking_factor;
        }
        self.timings.line_search += t.elapsed().as_secs_f64();
        let (trial, alpha, corrected, verdict) = result?;
        if verdict == Acceptance::ThetaType {
            filter.augment(theta, point.objective);
        }
        Ok(AcceptedStep {
            point: trial,
            alpha,
            second_order_correction: corrected,
            qp_iterations: soc_qp_iterations,
            kind: QpKind::Plain,
        })
    }

    /// x + alpha d, clamped into the variable bounds.
    fn trial_point(&self, x: &[f64], step: &[f64], alpha: f64) -> Vec<f64> {
        let mut xt: Vec<f64> = x.iter().zip(step).map(|(x, d)| x + alpha * d).collect();
        self.clamp(&mut xt);
        xt
    }

    /// Whether the whole step `d` from `x` lowers the true l1 constraint violation below
    /// `violation` (by the Armijo fraction). A linearization that cannot reduce the violation
    /// makes `x` a first-order stationary point of it, not necessarily a minimizer: where the
    /// constraints' curvature reduces it along the elastic QP's step (the hanging chain from
    /// a constant-slope guess, whose end height and length depend on the sum of the control
    /// changes alone), the step goes to the line search instead of ending the solve as
    /// locally infeasible.
    fn reduces_violation(&mut self, x: &[f64], d: &[f64], violation: f64) -> bool {
        let trial = self.trial_point(x, d, 1.0);
        match self.evaluate(&trial) {
            Ok(p) => {
                let reduced =
                    violation_l1(self.st, &p.constraints) < (1.0 - self.opt.armijo) * violation;
                if reduced {
                    self.log.line(
                        2,
                        "       elastic step lowers the violation its linearization cannot: line search",
                    );
                }
                reduced
            }
            Err(_) => false,
        }
    }

    /// The second-order correction x + d_soc: the QP (`kind`) re-solved with the constraint
    /// values c(x + d) - J d, evaluated; `None` when the QP or the evaluation fails. Also
    /// returns the QP's iterations.
    #[allow(clippy::too_many_arguments)]
    fn second_order_point(
        &mut self,
        point: &Point,
        sol: &QpSolution,
        jacobian: &[f64],
        gradient: &[f64],
        trial: &Point,
        kind: QpKind,
    ) -> (Option<Point>, u32) {
        let mut c0 = trial.constraints.clone();
        for (k, &(i, j)) in self.st.jacobian_pattern.iter().enumerate() {
            c0[i] -= jacobian[k] * sol.step[j];
        }
        let ts = Instant::now();
        self.set_qp_linearization(gradient, &c0, &point.x);
        self.timings.qp_setup += ts.elapsed().as_secs_f64();
        let outcome = self.solve_qp(kind);
        self.set_qp_linearization(gradient, &point.constraints, &point.x);
        let QpOutcome::Solved(s) = outcome else {
            return (None, 0);
        };
        let xs = self.trial_point(&point.x, &s.step, 1.0);
        (self.evaluate(&xs).ok(), s.iterations)
    }

    #[allow(clippy::too_many_arguments)]
    fn line_search(
        &mut self,
        point: &Point,
        sol: &QpSolution,
        jacobian: &[f64],
        gradient: &[f64],
        penalty: f64,
        phi0: f64,
        slope: f64,
        elastic: bool,
        allow_shift: bool,
    ) -> Result<AcceptedStep, LineSearchFailure> {
        let t = Instant::now();
        let kind = if elastic {
            QpKind::Elastic(penalty.min(self.opt.elastic_penalty_max))
        } else {
            QpKind::Plain
        };
        let eta = self.opt.armijo;
        let slack = 1e-14 * phi0.abs().max(1.0);
        let mut alpha = 1.0f64;
        let mut tried_soc = false;
        let mut last_failure: Option<(Vec<f64>, String)> = None;
        let mut all_failed = true;
        let mut soc_qp_iterations = 0u32;
        let whole_only = sol.whole_step_only();
        let result = loop {
            let xt = self.trial_point(&point.x, &sol.step, alpha);
            match self.evaluate(&xt) {
                Ok(trial) => {
                    all_failed = false;
                    let phi = merit(
                        trial.objective,
                        penalty,
                        violation_l1(self.st, &trial.constraints),
                    );
                    if self.log.enabled(2) {
                        self.log.line(
                            2,
                            &format!(
                                "       alpha {alpha:.3e}: merit {phi:.10e} vs {:.10e}",
                                phi0 + eta * alpha * slope
                            ),
                        );
                    }
                    if phi <= phi0 + eta * alpha * slope + slack {
                        break Ok(AcceptedStep {
                            point: trial,
                            alpha,
                            second_order_correction: false,
                            qp_iterations: soc_qp_iterations,
                            kind,
                        });
                    }
                    if alpha == 1.0
                        && !tried_soc
                        && self.opt.second_order_correction
                        && !trial.constraints.is_empty()
                    {
                        tried_soc = true;
                        let (corrected, iterations) =
                            self.second_order_point(point, sol, jacobian, gradient, &trial, kind);
                        soc_qp_iterations += iterations;
                        if let Some(corrected) = corrected {
                            let phis = merit(
                                corrected.objective,
                                penalty,
                                violation_l1(self.st, &corrected.constraints),
                            );
                            self.log.line(
                                2,
                                &format!("       second-order correction: merit {phis:.10e}"),
                            );
                            if phis <= phi0 + eta * slope + slack {
                                break Ok(AcceptedStep {
                                    point: corrected,
                                    alpha: 1.0,
                                    second_order_correction: true,
                                    qp_iterations: soc_qp_iterations,
                                    kind,
                                });
                            }
                        }
                    }
                }
                Err(e) => {
                    self.log
                        .line(2, &format!("       alpha {alpha:.3e}: {}", e.message));
                    last_failure = Some((xt, e.message));
                }
            }
            alpha *= self.opt.backtracking_factor;
            if (allow_shift && alpha < SHORT_STEP && !all_failed) || whole_only {
                break Err(LineSearchFailure::TooShort);
            }
            if alpha < self.opt.min_step {
                break Err(match last_failure.take() {
                    Some((xf, msg)) if all_failed => {
                        // every trial failed to evaluate down to min_step: report where
                        LineSearchFailure::Evaluation(
                            Point {
                                x: xf,
                                objective: f64::NAN,
                                constraints: vec![f64::NAN; self.st.constraints()],
                            },
                            format!(
                                "at every line-search trial point down to the minimum step: {msg}"
                            ),
                        )
                    }
                    _ => LineSearchFailure::NoDecrease,
                });
            }
        };
        self.timings.line_search += t.elapsed().as_secs_f64();
        result
    }
}

/// A step accepted by the line search.
struct AcceptedStep {
    point: Point,
    alpha: f64,
    second_order_correction: bool,
    qp_iterations: u32,
    kind: QpKind,
}

/// Step length below which the QP is re-solved with a diagonal shift.
const SHORT_STEP: f64 = 1e-3;
/// Accepted step length below which a step counts toward a stall.
const STALL_STEP_LENGTH: f64 = 0.1;
/// Consecutive short steps that make a stall: the multipliers then take the QP's whole.
const STALL_STEPS: usize = 3;
/// Consecutive iterates at the acceptable level, but not converged, after which a step
/// from the predicted active set that made no progress ([`PREDICTION_STALL_PROGRESS`]) ends
/// the prediction ([`QpSubproblem::end_prediction`]).
const PREDICTION_STALL_ITERATES: usize = 3;
/// Factor by which the stationarity must fall over the last two steps so that a run at the
/// acceptable level is progress, not a stall ([`PREDICTION_STALL_ITERATES`]).
const PREDICTION_STALL_PROGRESS: f64 = 0.5;
/// First diagonal shift, relative to max(1, largest diagonal entry of the QP Hessian).
const SHIFT_INITIAL: f64 = 1e-4;
/// Growth factor of the shift between retries.
const SHIFT_GROWTH: f64 = 100.0;
/// Retries with a growing shift before the line search backtracks to `min_step`.
const MAX_SHIFT_RETRIES: usize = 5;

/// Largest scaled constraint violation at which the step's QP is tried with the Lagrangian
/// Hessian itself ([`Run::exact_hessian_step`]). Chosen among 1e-3, 3e-2, 1e-1, 3e-1 and no
/// limit on the benchmark and SSTO files at N = 25, 50, 100 (24 solves): the largest with
/// no solve taking more iterations than at 1e-3 (446 iterations in all, 458 at 1e-3); at
/// 1e-1 min-time-to-climb (N = 50) took 28 instead of 26, without a limit SSTO minimum time
/// (N = 50) 22 instead of 19 (commit history, performance item 8).
const EXACT_STEP_VIOLATION: f64 = 3e-2;

impl InertiaCorrection {
    /// Largest scaled constraint violation at which the Lagrangian Hessian's step is tried:
    /// [`EXACT_STEP_VIOLATION`] for the limited correction, none for the full one.
    fn violation_limit(self) -> f64 {
        match self {
            InertiaCorrection::Limited => EXACT_STEP_VIOLATION,
            InertiaCorrection::Full => f64::INFINITY,
        }
    }

    /// Whether the Lagrangian Hessian's step must also have positive curvature `d'Hd > 0`
    /// (the merit search's slope needs it); the full correction, as IPOPT, asks for the
    /// inertia alone.
    fn curvature_test(self) -> bool {
        self == InertiaCorrection::Limited
    }
}

/// d'Hd for the upper-triangle values `h` at (`rows`, `cols`).
fn quadratic_form(rows: &[usize], cols: &[usize], h: &[f64], d: &[f64]) -> f64 {
    let mut s = 0.0;
    for ((&r, &c), &v) in rows.iter().zip(cols).zip(h) {
        s += if r == c {
            v * d[r] * d[r]
        } else {
            2.0 * v * d[r] * d[c]
        };
    }
    s
}

fn base_scale(hessian_values: &[f64]) -> f64 {
    hessian_values.iter().fold(1.0f64, |a, v| a.max(v.abs()))
}

enum LineSearchFailure {
    /// The step length fell below [`SHORT_STEP`]: regularize the QP and retry.
    TooShort,
    /// The user's functions failed at every trial point.
    Evaluation(Point, String),
    /// No trial point decreased the merit function.
    NoDecrease,
}
