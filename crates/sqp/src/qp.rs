//! The QP subproblem and its Clarabel solvers (plain and elastic).
//!
//! In the step d the QP is
//!
//! ```text
//! minimize 1/2 d'Bd + g'd
//! subject to c_L <= c0 + J d <= c_U,   x_L - x <= d <= x_U - x
//! ```
//!
//! with c0 = c(x) (or c(x+d) - J d for a second-order correction). The elastic QP adds
//! slacks p, q >= 0 (two per constraint) with c_L <= c0 + J d + p - q <= c_U and the cost
//! rho * sum(p + q); it is always feasible. Both use a CSC pattern built once: only
//! values change between iterations (Clarabel data updates, presolve off).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, SolverStatus, SupportedConeT};

use crate::active_set::{ActiveSetKkt, PredictedSolution};
use crate::csc_layout::CscLayout;
use crate::options::InertiaCorrection;
use crate::problem::{is_finite_bound, NlpStructure};
use crate::qp_speculation::{self, ClarabelRun, PlainQpData, QpSpeculation};

/// Where a stored value of A comes from.
#[derive(Debug, Clone, Copy)]
enum Term {
    /// sign * (k-th Jacobian pattern value).
    Jacobian { k: usize, sign: f64 },
    /// A constant.
    Constant(f64),
}

/// A sparse matrix with a fixed layout whose values are assembled from terms.
#[derive(Debug, Clone)]
struct AssembledMatrix {
    layout: CscLayout,
    terms: Vec<(usize, Term)>,
    values: Vec<f64>,
}

impl AssembledMatrix {
    fn new(rows: usize, cols: usize, entries: &[(usize, usize, Term)]) -> Self {
        let rc: Vec<(usize, usize)> = entries.iter().map(|&(r, c, _)| (r, c)).collect();
        let (layout, pos) = CscLayout::from_entries(rows, cols, &rc);
        let terms = entries
            .iter()
            .zip(pos)
            .map(|(&(_, _, t), p)| (p, t))
            .collect();
        let values = vec![0.0; layout.nnz()];
        let mut m = AssembledMatrix {
            layout,
            terms,
            values,
        };
        m.assemble(&[]);
        m
    }

    fn assemble(&mut self, jacobian: &[f64]) {
        self.values.fill(0.0);
        for &(p, t) in &self.terms {
            match t {
                Term::Jacobian { k, sign } => {
                    if let Some(v) = jacobian.get(k) {
                        self.values[p] += sign * v;
                    }
                }
                Term::Constant(v) => self.values[p] += v,
            }
        }
    }

    fn csc(&self) -> CscMatrix<f64> {
        CscMatrix::new(
            self.layout.rows,
            self.layout.cols,
            self.layout.colptr.clone(),
            self.layout.rowval.clone(),
            self.values.clone(),
        )
    }
}

/// Which QP to solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum QpKind {
    /// The plain QP (may be inconsistent).
    Plain,
    /// The elastic QP with this l1 penalty on the slacks.
    Elastic(f64),
}

/// Outcome of one QP solve.
#[derive(Debug, Clone)]
pub(crate) enum QpOutcome {
    /// Solved (possibly to reduced accuracy).
    Solved(QpSolution),
    /// Clarabel certified primal infeasibility: the linearization is inconsistent.
    Infeasible,
    /// Clarabel failed; the text says how.
    Failed(String),
}

/// Primal and dual solution of a QP in the crate's sign convention.
#[derive(Debug, Clone)]
pub(crate) struct QpSolution {
    /// Step d (length n).
    pub step: Vec<f64>,
    /// Constraint multipliers (length m): B d + g + J'lambda + nu = 0.
    pub multipliers: Vec<f64>,
    /// Bound multipliers nu (length n).
    pub bound_multipliers: Vec<f64>,
    /// Sum of the elastic slacks (0 for the plain QP).
    pub elastic_slack: f64,
    /// Clarabel iterations.
    pub iterations: u32,
    /// True if Clarabel reported AlmostSolved or the solve needed a relaxed tolerance.
    pub reduced_accuracy: bool,
    /// The retry that succeeded, if the first attempt failed.
    pub retry: Option<QpAttempt>,
    /// Solved on the active set predicted from the previous QP (one KKT factorization,
    /// no Clarabel iterations).
    pub predicted: bool,
    /// Solved with the Lagrangian Hessian itself in place of the convexified one
    /// ([`QpSubproblem::try_on_prediction`]).
    pub lagrangian_hessian: bool,
    /// Shift `delta` of that Hessian, `H + delta I`, by the inertia correction (0 if none;
    /// scaled units).
    pub hessian_shift: f64,
}

impl QpSolution {
    /// A step of the inertia-corrected Lagrangian Hessian (`H + delta I`, delta > 0) is kept
    /// only whole (step length 1 or its second-order correction): cut back, such steps crept
    /// (Goddard with the merit search: 250 steps of alpha 2e-3 to the iteration limit).
    pub fn whole_step_only(&self) -> bool {
        self.lagrangian_hessian && self.hessian_shift > 0.0
    }
}

/// One Clarabel attempt of the retry ladder: its tolerances and whether each KKT solve is
/// iteratively refined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct QpAttempt {
    /// Gap and feasibility tolerance, or `None` for the solver's (`qp_tol_*`).
    pub relaxed_tolerance: Option<f64>,
    /// Clarabel's iterative refinement of the KKT solves.
    pub refine: bool,
}

impl QpAttempt {
    /// How a retry differs from the first attempt, e.g. "at the relaxed tolerance 1e-9".
    pub fn label(&self) -> String {
        match self.relaxed_tolerance {
            Some(t) => format!("at the relaxed tolerance {t:.0e}"),
            None => "with iterative refinement".to_string(),
        }
    }
}

/// The QP subproblem: layouts, value buffers and the two Clarabel solvers.
pub(crate) struct QpSubproblem {
    n: usize,
    m: usize,
    /// Hessian layout (n x n, upper triangle).
    pub hessian_layout: CscLayout,
    /// Hessian values in `hessian_layout` order.
    pub hessian_values: Vec<f64>,
    a_plain: AssembledMatrix,
    a_elastic: AssembledMatrix,
    equality_rows: Vec<usize>,
    upper_rows: Vec<usize>,
    lower_rows: Vec<usize>,
    bound_upper_rows: Vec<usize>,
    bound_lower_rows: Vec<usize>,
    b_plain: Vec<f64>,
    b_elastic: Vec<f64>,
    q_plain: Vec<f64>,
    q_elastic: Vec<f64>,
    p_elastic_values: Vec<f64>,
    settings: DefaultSettings<f64>,
    /// The attempts in order: the solver's settings first, then the retries.
    attempts: Vec<QpAttempt>,
    /// Clarabel solvers, set up on first use: `[plain, elastic][attempt]`.
    solvers: [Vec<Option<DefaultSolver<f64>>>; 2],
    /// The plain QP solved on the active set predicted from the previous plain QP
    /// (`None` when the option is off).
    active_set: Option<ActiveSetKkt>,
    /// Start the plain QP's Clarabel solve on rayon's pool while the predicted active set
    /// is tried ([`Self::speculate`]).
    speculative: bool,
    /// The plain QP's Clarabel solve in flight, with the level-0 plain solver.
    speculation: Option<QpSpeculation>,
    /// Clarabel solved a plain QP since the last Jacobian, and before it.
    interior_point_used: [bool; 2],
    /// Speculative solves whose answer was used.
    speculations_used: usize,
    /// The prediction was ended ([`Self::end_prediction`]): every plain QP goes to Clarabel.
    prediction_ended: bool,
}

/// Clarabel gap and feasibility tolerances of the retries after a failed QP solve (Clarabel
/// stops with InsufficientProgress on degenerate QPs, e.g. a state bound active or nearly
/// active at many consecutive nodes). Their solutions count as reduced accuracy.
const RELAXED_TOLERANCES: [f64; 2] = [1e-9, 1e-6];

/// The retry ladder for a first attempt with or without iterative refinement: without it,
/// the same tolerances with refinement come first; every relaxed retry refines.
fn attempt_ladder(refine_first: bool) -> Vec<QpAttempt> {
    let mut ladder = vec![QpAttempt {
        relaxed_tolerance: None,
        refine: refine_first,
    }];
    if !refine_first {
        ladder.push(QpAttempt {
            relaxed_tolerance: None,
            refine: true,
        });
    }
    ladder.extend(RELAXED_TOLERANCES.iter().map(|&t| QpAttempt {
        relaxed_tolerance: Some(t),
        refine: true,
    }));
    ladder
}

impl QpSubproblem {
    /// Builds the layouts for `structure` with the Hessian pattern `hessian_entries`
    /// (upper triangle; the diagonal is added).
    pub fn new(
        structure: &NlpStructure,
        hessian_entries: &[(usize, usize)],
        settings: DefaultSettings<f64>,
        active_set_prediction: bool,
    ) -> Self {
        let n = structure.variables;
        let m = structure.constraints();
        let mut entries: Vec<(usize, usize)> = hessian_entries.to_vec();
        entries.extend((0..n).map(|j| (j, j)));
        let (hessian_layout, _) = CscLayout::from_entries(n, n, &entries);
        let hessian_values = vec![0.0; hessian_layout.nnz()];
        let p_elastic_values = hessian_values.clone();

        let (cl, cu) = (&structure.constraint_lower, &structure.constraint_upper);
        let mut equality_rows = Vec::new();
        let mut upper_rows = Vec::new();
        let mut lower_rows = Vec::new();
        for i in 0..m {
            if cl[i] == cu[i] {
                equality_rows.push(i);
            } else {
                if is_finite_bound(cu[i]) {
                    upper_rows.push(i);
                }
                if is_finite_bound(cl[i]) {
                    lower_rows.push(i);
                }
            }
        }
        let bound_upper_rows: Vec<usize> = (0..n)
            .filter(|&j| is_finite_bound(structure.variable_upper[j]))
            .collect();
        let bound_lower_rows: Vec<usize> = (0..n)
            .filter(|&j| is_finite_bound(structure.variable_lower[j]))
            .collect();
        // row index of each constraint's rows (usize::MAX when absent)
        let ne = equality_rows.len();
        let mut eq_row = vec![usize::MAX; m];
        let mut up_row = vec![usize::MAX; m];
        let mut lo_row = vec![usize::MAX; m];
        for (r, &i) in equality_rows.iter().enumerate() {
            eq_row[i] = r;
        }
        for (r, &i) in upper_rows.iter().enumerate() {
            up_row[i] = ne + r;
        }
        let nu = upper_rows.len();
        for (r, &i) in lower_rows.iter().enumerate() {
            lo_row[i] = ne + nu + r;
        }
        let nl = lower_rows.len();
        let bu0 = ne + nu + nl;
        let bl0 = bu0 + bound_upper_rows.len();
        let rows = bl0 + bound_lower_rows.len();

        let mut terms: Vec<(usize, usize, Term)> = Vec::new();
        for (k, &(i, j)) in structure.jacobian_pattern.iter().enumerate() {
            if eq_row[i] != usize::MAX {
                terms.push((eq_row[i], j, Term::Jacobian { k, sign: 1.0 }));
            }
            if up_row[i] != usize::MAX {
                terms.push((up_row[i], j, Term::Jacobian { k, sign: 1.0 }));
            }
            if lo_row[i] != usize::MAX {
                terms.push((lo_row[i], j, Term::Jacobian { k, sign: -1.0 }));
            }
        }
        for (r, &j) in bound_upper_rows.iter().enumerate() {
            terms.push((bu0 + r, j, Term::Constant(1.0)));
        }
        for (r, &j) in bound_lower_rows.iter().enumerate() {
            terms.push((bl0 + r, j, Term::Constant(-1.0)));
        }
        let a_plain = AssembledMatrix::new(rows, n, &terms);
        let active_set = active_set_prediction.then(|| {
            let mut pairs: Vec<(usize, usize)> = (0..m)
                .filter(|&i| up_row[i] != usize::MAX && lo_row[i] != usize::MAX)
                .map(|i| (up_row[i], lo_row[i]))
                .collect();
            let mut fixed_pairs = Vec::new();
            let mut lower_row_of = vec![usize::MAX; n];
            for (r, &j) in bound_lower_rows.iter().enumerate() {
                lower_row_of[j] = bl0 + r;
            }
            for (r, &j) in bound_upper_rows.iter().enumerate() {
                if lower_row_of[j] != usize::MAX {
                    let pair = (bu0 + r, lower_row_of[j]);
                    if structure.variable_lower[j] == structure.variable_upper[j] {
                        fixed_pairs.push(pair);
                    } else {
                        pairs.push(pair);
                    }
                }
            }
            let mut kkt =
                ActiveSetKkt::new(&hessian_layout, &a_plain.layout, ne, &pairs, &fixed_pairs);
            kkt.set_bound_rows(bu0);
            kkt
        });
        // elastic: slack columns n + i (p_i) and n + m + i (q_i), rows `rows + ...`
        let mut hard = vec![false; m];
        for &i in &structure.hard_rows {
            hard[i] = true;
        }
        for i in 0..m {
            let (p, q) = (n + i, n + m + i);
            // a hard row's slacks stay out of it (their cost keeps them at 0)
            let relaxed = |row: usize| row != usize::MAX && !hard[i];
            if relaxed(eq_row[i]) {
                terms.push((eq_row[i], p, Term::Constant(1.0)));
                terms.push((eq_row[i], q, Term::Constant(-1.0)));
            }
            if relaxed(up_row[i]) {
                terms.push((up_row[i], p, Term::Constant(1.0)));
                terms.push((up_row[i], q, Term::Constant(-1.0)));
            }
            if relaxed(lo_row[i]) {
                terms.push((lo_row[i], p, Term::Constant(-1.0)));
                terms.push((lo_row[i], q, Term::Constant(1.0)));
            }
            terms.push((rows + i, p, Term::Constant(-1.0)));
            terms.push((rows + m + i, q, Term::Constant(-1.0)));
        }
        let a_elastic = AssembledMatrix::new(rows + 2 * m, n + 2 * m, &terms);
        let attempts = attempt_ladder(settings.iterative_refinement_enable);
        QpSubproblem {
            n,
            m,
            hessian_layout,
            hessian_values,
            a_plain,
            a_elastic,
            equality_rows,
            upper_rows,
            lower_rows,
            bound_upper_rows,
            bound_lower_rows,
            b_plain: vec![0.0; rows],
            b_elastic: vec![0.0; rows + 2 * m],
            q_plain: vec![0.0; n],
            q_elastic: vec![0.0; n + 2 * m],
            p_elastic_values,
            solvers: std::array::from_fn(|_| (0..attempts.len()).map(|_| None).collect()),
            attempts,
            settings,
            active_set,
            speculative: false,
            speculation: None,
            interior_point_used: [false; 2],
            speculations_used: 0,
            prediction_ended: false,
        }
    }

    /// Stops solving QPs on the predicted active set: from now on every plain QP goes to
    /// Clarabel (the least-squares multiplier estimates stay available). Returns false if
    /// there was no prediction to end (the option is off, the prediction already ended, or
    /// the QP has no inequality rows, where the working set is the whole QP).
    pub fn end_prediction(&mut self) -> bool {
        if self.prediction_ended || self.active_set.is_none() || self.equality_constrained() {
            return false;
        }
        self.prediction_ended = true;
        true
    }

    /// Working-set rounds for the first QP on the seeded working set
    /// ([`ActiveSetKkt::set_seeded_rounds`]; default 1).
    pub fn set_seeded_rounds(&mut self, rounds: usize) {
        if let Some(kkt) = self.active_set.as_mut() {
            kkt.set_seeded_rounds(rounds);
        }
    }

    /// Whether [`Self::speculate`] starts Clarabel early (default off).
    pub fn set_speculative(&mut self, on: bool) {
        self.speculative = on;
    }

    /// When the last Jacobian's plain QP went to Clarabel, the predicted active set is
    /// likely to fail again: starts the current plain QP's Clarabel solve on rayon's pool
    /// (if it has two threads or more), to be taken by [`Self::solve`] if the prediction
    /// fails. Does nothing when a solve of the same values is already in flight.
    pub fn speculate(&mut self) {
        let has_prediction = !self.prediction_ended
            && self
                .active_set
                .as_ref()
                .is_some_and(ActiveSetKkt::has_prediction);
        if !(self.speculative && self.interior_point_used[1] && has_prediction)
            || rayon::current_num_threads() < 2
        {
            return;
        }
        let (p, a, q, b) = (
            &self.hessian_values,
            &self.a_plain.values,
            &self.q_plain,
            &self.b_plain,
        );
        let solver = match self.speculation.take() {
            Some(s) if s.solves(p, a, q, b) => {
                self.speculation = Some(s);
                return;
            }
            // of other values: cancelled by `finish`
            Some(s) => s.finish(p, a, q, b).0,
            None => match self.solvers[0][0].take() {
                Some(solver) => solver,
                None => return,
            },
        };
        let data = PlainQpData {
            p: p.clone(),
            a: a.clone(),
            q: q.clone(),
            b: b.clone(),
        };
        self.speculation = Some(QpSpeculation::start(solver, data));
    }

    /// How many speculative solves have given a QP's answer.
    pub fn speculations_used(&self) -> usize {
        self.speculations_used
    }

    /// Stops a speculative solve that is no longer needed (its solver comes back later).
    pub fn cancel_speculation(&self) {
        if let Some(s) = &self.speculation {
            s.cancel();
        }
    }

    /// The level-0 plain solver back from a speculative solve, with its answer if that was
    /// a solve of the current values.
    fn speculated_run(&mut self) -> Option<Result<ClarabelRun, String>> {
        let spec = self.speculation.take()?;
        let (solver, run) = spec.finish(
            &self.hessian_values,
            &self.a_plain.values,
            &self.q_plain,
            &self.b_plain,
        );
        self.solvers[0][0] = Some(solver);
        self.speculations_used += usize::from(run.is_some());
        run
    }

    /// Number of constraint rows of the plain QP (constraints and finite bounds).
    pub fn rows(&self) -> usize {
        self.b_plain.len()
    }

    /// Sets the Jacobian values (user pattern order) into A.
    pub fn set_jacobian(&mut self, jacobian: &[f64]) {
        self.cancel_speculation();
        self.interior_point_used = [false, self.interior_point_used[0]];
        self.a_plain.assemble(jacobian);
        self.a_elastic.assemble(jacobian);
    }

    /// Sets the gradient and the right-hand sides from the linearization constant c0,
    /// the iterate x and the bounds.
    pub fn set_linearization(
        &mut self,
        structure: &NlpStructure,
        gradient: &[f64],
        c0: &[f64],
        x: &[f64],
    ) {
        self.q_plain.copy_from_slice(gradient);
        let (cl, cu) = (&structure.constraint_lower, &structure.constraint_upper);
        let mut r = 0;
        for &i in &self.equality_rows {
            self.b_plain[r] = cl[i] - c0[i];
            r += 1;
        }
        for &i in &self.upper_rows {
            self.b_plain[r] = cu[i] - c0[i];
            r += 1;
        }
        for &i in &self.lower_rows {
            self.b_plain[r] = c0[i] - cl[i];
            r += 1;
        }
        for &j in &self.bound_upper_rows {
            self.b_plain[r] = structure.variable_upper[j] - x[j];
            r += 1;
        }
        for &j in &self.bound_lower_rows {
            self.b_plain[r] = x[j] - structure.variable_lower[j];
            r += 1;
        }
        self.b_elastic[..r].copy_from_slice(&self.b_plain);
        // slack rows -p <= 0, -q <= 0 keep b = 0
        if let Some(kkt) = self.active_set.as_mut() {
            kkt.new_linearization();
        }
    }

    fn cones(&self, kind: QpKind) -> Vec<SupportedConeT<f64>> {
        let ne = self.equality_rows.len();
        let mut nonneg = self.rows() - ne;
        if let QpKind::Elastic(_) = kind {
            nonneg += 2 * self.m;
        }
        let mut cones = Vec::new();
        if ne > 0 {
            cones.push(SupportedConeT::ZeroConeT(ne));
        }
        if nonneg > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(nonneg));
        }
        cones
    }

    /// The plain QP with `hessian` in place of the current Hessian values, solved on the
    /// predicted active set only ([`ActiveSetKkt::try_solve`]); `None` without a prediction,
    /// when no KKT point with the inertia of a minimizer is found, or when `accept` refuses
    /// its step.
    pub fn try_on_prediction(
        &mut self,
        hessian: &[f64],
        accept: impl Fn(&[f64]) -> bool,
    ) -> Option<QpSolution> {
        if self.prediction_ended {
            return None;
        }
        let kkt = self.active_set.as_mut()?;
        let p = kkt.try_solve(
            hessian,
            &self.a_plain.values,
            &self.q_plain,
            &self.b_plain,
            accept,
        )?;
        Some(self.predicted_solution(p, true))
    }

    /// Least-squares multiplier estimates with the current Hessian values and linearization
    /// ([`ActiveSetKkt::least_squares_multipliers`]), in the crate's convention (constraint
    /// multipliers, bound multipliers); `None` without the active-set solver or when its
    /// factorization fails.
    pub fn least_squares_multipliers(&mut self) -> Option<(Vec<f64>, Vec<f64>)> {
        let kkt = self.active_set.as_mut()?;
        let z = kkt.least_squares_multipliers(
            &self.hessian_values,
            &self.a_plain.values,
            &self.q_plain,
        )?;
        Some(self.crate_multipliers(&z))
    }

    /// Without a prediction, seeds the active-set solver's working set from the current
    /// linearization ([`ActiveSetKkt::seed`]).
    pub fn seed_prediction(&mut self) {
        if let Some(kkt) = self.active_set.as_mut() {
            kkt.seed(&self.b_plain);
        }
    }

    /// True if the QP has no inequality rows (only equality rows and fixed variables), so
    /// the active-set solver's working set is the whole QP
    /// ([`ActiveSetKkt::equality_constrained`]); false without the active-set solver.
    pub fn equality_constrained(&self) -> bool {
        self.active_set
            .as_ref()
            .is_some_and(ActiveSetKkt::equality_constrained)
    }

    /// How far the shifts of [`Self::try_on_prediction`] go.
    pub fn set_inertia_correction(&mut self, correction: InertiaCorrection) {
        if let Some(kkt) = self.active_set.as_mut() {
            kkt.set_inertia_correction(correction);
        }
    }

    /// Restores the prediction from before the last accepted [`Self::try_on_prediction`].
    pub fn revert_prediction(&mut self) {
        if let Some(kkt) = self.active_set.as_mut() {
            kkt.revert_try();
        }
    }

    /// A solution found on the predicted active set, in the crate's convention.
    fn predicted_solution(&self, p: PredictedSolution, lagrangian_hessian: bool) -> QpSolution {
        let (multipliers, bound_multipliers) = self.crate_multipliers(&p.z);
        QpSolution {
            hessian_shift: p.shift,
            step: p.step,
            multipliers,
            bound_multipliers,
            elastic_slack: 0.0,
            iterations: 0,
            reduced_accuracy: false,
            retry: None,
            predicted: true,
            lagrangian_hessian,
        }
    }

    /// Solves the plain or elastic QP with the current values; when Clarabel fails, again
    /// with each retry of the ladder in turn (refinement, then each of
    /// [`RELAXED_TOLERANCES`]); a failure message names every attempt.
    pub fn solve(&mut self, kind: QpKind) -> QpOutcome {
        if let (QpKind::Plain, Some(kkt), false) =
            (kind, self.active_set.as_mut(), self.prediction_ended)
        {
            if let Some(p) = kkt.solve(
                &self.hessian_values,
                &self.a_plain.values,
                &self.q_plain,
                &self.b_plain,
            ) {
                return QpOutcome::Solved(self.predicted_solution(p, false));
            }
        }
        let mut failures = match self.solve_at(kind, 0) {
            QpOutcome::Failed(e) => e,
            other => return other,
        };
        for level in 1..self.attempts.len() {
            let attempt = self.attempts[level];
            match self.solve_at(kind, level) {
                QpOutcome::Failed(e) => {
                    failures.push_str(&format!("; {}: {e}", attempt.label()));
                }
                QpOutcome::Solved(mut s) => {
                    s.reduced_accuracy |= attempt.relaxed_tolerance.is_some();
                    s.retry = Some(attempt);
                    return QpOutcome::Solved(s);
                }
                other => return other,
            }
        }
        QpOutcome::Failed(failures)
    }

    /// One Clarabel solve with attempt `level` of the ladder.
    fn solve_at(&mut self, kind: QpKind, level: usize) -> QpOutcome {
        let n = self.n;
        let m = self.m;
        // the elastic QP is solved divided by rho (cost (1/2 d'Bd + g'd)/rho + sum(p + q)),
        // which keeps it well scaled for large penalties; its duals are scaled back below
        let scale = match kind {
            QpKind::Plain => 1.0,
            QpKind::Elastic(rho) => {
                for (qe, g) in self.q_elastic[..n].iter_mut().zip(&self.q_plain) {
                    *qe = g / rho;
                }
                self.q_elastic[n..].fill(1.0);
                for (pe, p) in self.p_elastic_values.iter_mut().zip(&self.hessian_values) {
                    *pe = p / rho;
                }
                rho
            }
        };
        let speculated = match (kind, level) {
            (QpKind::Plain, 0) => self.speculated_run(),
            _ => None,
        };
        let p_values = match kind {
            QpKind::Plain => &self.hessian_values,
            QpKind::Elastic(_) => &self.p_elastic_values,
        };
        let cones = self.cones(kind);
        let (a, b, q) = match kind {
            QpKind::Plain => (&self.a_plain, &self.b_plain, &self.q_plain),
            QpKind::Elastic(_) => (&self.a_elastic, &self.b_elastic, &self.q_elastic),
        };
        let run = match speculated {
            Some(run) => run,
            None => {
                let slot = match kind {
                    QpKind::Plain => &mut self.solvers[0][level],
                    QpKind::Elastic(_) => &mut self.solvers[1][level],
                };
                match slot {
                    Some(solver) => {
                        qp_speculation::update_and_solve(solver, p_values, &a.values, q, b)
                    }
                    None => {
                        let p_layout = match kind {
                            QpKind::Plain => self.hessian_layout.clone(),
                            QpKind::Elastic(_) => self.hessian_layout.with_empty_columns(2 * m),
                        };
                        let p = CscMatrix::new(
                            p_layout.rows,
                            p_layout.cols,
                            p_layout.colptr,
                            p_layout.rowval,
                            p_values.clone(),
                        );
                        let mut settings = self.settings.clone();
                        let attempt = self.attempts[level];
                        settings.iterative_refinement_enable = attempt.refine;
                        if let Some(t) = attempt.relaxed_tolerance {
                            settings.tol_gap_abs = settings.tol_gap_abs.max(t);
                            settings.tol_gap_rel = settings.tol_gap_rel.max(t);
                            settings.tol_feas = settings.tol_feas.max(t);
                        }
                        match DefaultSolver::new(&p, q, &a.csc(), b, &cones, settings) {
                            Ok(s) => Ok(qp_speculation::solve(slot.insert(s))),
                            Err(e) => {
                                return QpOutcome::Failed(format!("Clarabel set-up failed: {e}"))
                            }
                        }
                    }
                }
            }
        };
        let run = match run {
            Ok(run) => run,
            Err(e) => return QpOutcome::Failed(e),
        };
        if kind == QpKind::Plain {
            self.interior_point_used[0] = true;
        }
        let reduced_accuracy = match run.status {
            SolverStatus::Solved => false,
            SolverStatus::AlmostSolved => true,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return QpOutcome::Infeasible
            }
            other => {
                return QpOutcome::Failed(format!(
                    "Clarabel returned {other:?} after {} iterations",
                    run.iterations
                ))
            }
        };
        let x = &run.x;
        let z: Vec<f64> = run.z.iter().map(|v| v * scale).collect();
        if x.iter().chain(z.iter()).any(|v| !v.is_finite()) {
            return QpOutcome::Failed("Clarabel returned a non-finite solution".into());
        }
        if let (QpKind::Plain, Some(kkt)) = (kind, self.active_set.as_mut()) {
            kkt.predict(&z, &run.s);
        }
        let iterations = run.iterations;
        let step = x[..n].to_vec();
        let elastic_slack = match kind {
            QpKind::Plain => 0.0,
            QpKind::Elastic(_) => x[n..].iter().map(|v| v.max(0.0)).sum(),
        };
        let (multipliers, bound_multipliers) = self.crate_multipliers(&z);
        QpOutcome::Solved(QpSolution {
            step,
            multipliers,
            bound_multipliers,
            elastic_slack,
            iterations,
            reduced_accuracy,
            retry: None,
            predicted: false,
            lagrangian_hessian: false,
            hessian_shift: 0.0,
        })
    }

    /// Constraint and bound multipliers in the crate's sign convention from Clarabel's z
    /// (the plain QP's rows first; an elastic QP's slack rows are ignored).
    fn crate_multipliers(&self, z: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let (n, m) = (self.n, self.m);
        let mut multipliers = vec![0.0; m];
        let mut bound_multipliers = vec![0.0; n];
        let mut r = 0;
        for &i in &self.equality_rows {
            multipliers[i] = z[r];
            r += 1;
        }
        for &i in &self.upper_rows {
            multipliers[i] += z[r];
            r += 1;
        }
        for &i in &self.lower_rows {
            multipliers[i] -= z[r];
            r += 1;
        }
        for &j in &self.bound_upper_rows {
            bound_multipliers[j] += z[r];
            r += 1;
        }
        for &j in &self.bound_lower_rows {
            bound_multipliers[j] -= z[r];
            r += 1;
        }
        (multipliers, bound_multipliers)
    }
}
