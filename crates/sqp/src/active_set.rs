//! The QP solved on a predicted active set: one sparse LDL' factorization of the KKT system
//! of the constraints active at the previous QP's solution, checked for optimality.
//!
//! Near a solution the active set of the QP subproblems stops changing, and each QP is then
//! the equality-constrained QP
//!
//! ```text
//! [ P  A_W' ] [ d   ]   [ -q  ]
//! [ A_W  0  ] [ z_W ] = [ b_W ],    z_r = 0 for rows r outside W
//! ```
//!
//! (Clarabel's form: `A d + s = b`, `s` in the zero cone for equality rows and in the
//! nonnegative cone for the others, `P d + q + A'z = 0`). It is factorized by QDLDL's LDL'
//! (the one Clarabel's interior-point iterations use), replayed from its elimination program
//! ([`StaticLdl`]), with static regularization `delta`, then iterative refinement on the
//! unregularized system. The solution is accepted
//! only if it is a KKT point of the whole QP: the refined residual is small, every row outside
//! W is satisfied and every inequality multiplier in W is nonnegative. Since P is positive
//! semidefinite (the convexified Hessian), a KKT point is a minimizer, so the step is the
//! QP's solution; otherwise Clarabel solves the QP from scratch.
//!
//! The rows outside W keep their place in the KKT matrix with zero coefficients and the
//! diagonal -1 (so `z_r = 0`), which keeps the sparsity pattern, and so QDLDL's ordering and
//! symbolic factorization, the same for every working set.

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings};

use crate::csc_layout::CscLayout;
use crate::options::InertiaCorrection;
use crate::static_ldl::StaticLdl;

/// Static regularization of the factorized KKT matrix (primal +delta, dual -delta), removed
/// by iterative refinement.
const STATIC_REGULARIZATION: f64 = 1e-8;
/// Inertia correction of the Lagrangian Hessian's QP (IPOPT's delta_w rule, Wächter &
/// Biegler 2006, Sec. 3.1): when its factorization shows negative curvature on the working
/// rows' null space, the Hessian gets `+ shift I`: first [`SHIFT_FIRST`], or a third of the
/// last shift that gave the right inertia; then larger by the [`ShiftRule`] of the
/// [`InertiaCorrection`], up to its largest shift and number of tries.
const SHIFT_FIRST: f64 = 1e-4;
/// Smallest shift (IPOPT's delta_w_min).
const SHIFT_MIN: f64 = 1e-20;
/// Decrease of the last shift for the next QP (IPOPT's kappa_w^-).
const SHIFT_DECREASE: f64 = 1.0 / 3.0;

/// How the shifts of one try grow ([`InertiaCorrection`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct ShiftRule {
    /// Growth of the shift between tries (IPOPT's kappa_w^+).
    growth: f64,
    /// Largest shift (scaled units).
    max: f64,
    /// Shifted factorizations per working set at most.
    tries: usize,
}

/// [`InertiaCorrection::Limited`]. The largest shift was chosen on the benchmark and SSTO
/// files at N = 25, 50, 100 among 3e-4, 1e-3, 1e-2 and no limit: the largest with no solve
/// taking more iterations than without the correction (commit history, speed-up 9);
/// 3e-4 and 1e-3 give the same iterations. 1e-2 took orbit raising at N = 50 from 19 to 44
/// iterations and SSTO minimum fuel at N = 100 from 38 to 47; no limit orbit raising at
/// N = 50 to 294.
const LIMITED_SHIFTS: ShiftRule = ShiftRule {
    growth: 8.0,
    max: 1e-3,
    tries: 4,
};

/// [`InertiaCorrection::Full`]: IPOPT's rule with a finer growth (3 instead of 8, closer to
/// the smallest shift that gives the inertia of a minimizer) and a largest shift of 1e4
/// (1e-4 * 3^16, the 17th try). Orbit raising with the filter search and least-squares
/// multipliers at N = 25/50/100: growth 8 11/18/20 SQP iterations, 4 19/15/15, 3 13/12/13
/// (IPOPT 21/16/19); the largest shift 1e2, 1e4 or 1e6 the same (docs/performance.md).
const FULL_SHIFTS: ShiftRule = ShiftRule {
    growth: 3.0,
    max: 1e4,
    tries: 17,
};
/// Iterative refinement steps at most.
const REFINEMENT_STEPS: usize = 10;
/// Relative tolerance of the refined KKT residual, of the constraint rows outside the working
/// set and of the sign of the working set's inequality multipliers.
const PREDICTION_TOLERANCE: f64 = 1e-10;
/// Relative violation of a variable's bound outside the working set below which it does not
/// enter (IPOPT relaxes every bound by its `bound_relax_factor`, 1e-8, the same way; the
/// trial point is clamped into the bounds). A bound implied by other rows of the working set
/// (tumor anti-angiogenesis: the state bound y <= 15 at node k + 1 and the control bound
/// u_k >= 0 with y' = u) leaves it for its negative multiplier and is then violated by
/// rounding, 1e-10 to 1e-8: at 1e-10 every prediction failed and the QPs went to Clarabel,
/// whose multipliers split between the dependent rows (84 iterations, linear in the last
/// 60); at 1e-8 30 iterations, robot arm 15 -> 10, the other suite and SSTO files unchanged.
const BOUND_VIOLATION_TOLERANCE: f64 = 1e-8;

/// Working-set revisions (factorizations) per QP at most before Clarabel takes over: about
/// the interior-point iterations Clarabel takes on these QPs (12-15), so a try that runs out
/// costs about one Clarabel solve. Measured: with 3 rounds no Goddard QP got through its
/// revisions, with 15 61 of its 67 plain QPs do (in 1-7 rounds; at most 12 on any file),
/// brachistochrone's 9 of 20 became 19 of 20 (commit history, speed-up 7).
const WORKING_SET_ROUNDS: usize = 15;

/// Rounds of a Lagrangian Hessian try once its Hessian is shifted by a shift from the
/// decrease rule (below [`SHIFT_FIRST`]), before the try again from [`SHIFT_FIRST`] with
/// [`WORKING_SET_ROUNDS`]. Measured on the benchmark and SSTO files at N = 25, 50, 100: such
/// tries end in 2, 3 and 7 rounds when they solve (SSTO minimum time at N = 100, Goddard at
/// N = 50), and 8 of the 9 others drift through all 15 (Goddard), so 7 keeps every solution
/// and spares each drifting try 8 factorizations (commit history, speed-up 36).
const DECREASED_SHIFT_ROUNDS: usize = 7;

/// Rounds for a working set seeded from the rows active at the starting point
/// ([`ActiveSetKkt::seed`]), where no QP has predicted it. Measured with least-squares
/// initial multipliers: the brachistochrone file's seed is its first QP's active set (1
/// round), min-time-to-climb's and Goddard's fail at rounds 2 and 3, and Bryson-Denham's
/// wanders through all 15 rounds without a solution (its state-constrained arc) before
/// Clarabel solves it. So the seed is tried as it is, without revisions: that changes no
/// result (3 rounds neither) and spares Bryson-Denham 14 factorizations (36M -> 27M
/// instructions per solve), Goddard 2 and min-time-to-climb 1.
const SEEDED_ROUNDS: usize = 1;

/// QPs sent to Clarabel without a try after `failures` consecutive failed predictions:
/// none after up to three, then 1, 2 and at most 3 (a degenerate active set, as on
/// Goddard's burnout arc, fails every time; a try costs about as much as three or four of
/// Clarabel's iterations, a success saves 10-40).
fn skipped_after(failures: usize) -> usize {
    failures.saturating_sub(3).min(3)
}

/// How a round revises a working set that is not a KKT point of the whole QP.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Revision {
    /// Every row of negative multiplier out, every violated row in ([`ActiveSetKkt::revision`]).
    Block,
    /// One change ([`ActiveSetKkt::single_revision`]).
    Single,
}

/// What a revision may do to one inequality row ([`ActiveSetKkt::row_changes`]), with the
/// size that ranks it: leave the working set (its multiplier is negative; size `-z_r`), or
/// enter it in place of its partner (it is violated; size `(a_r d - b_r) / (1 + |b_r|)`).
#[derive(Clone, Copy)]
enum RowChange {
    Leaves(f64),
    Enters(f64),
}

/// One solve on a working set.
enum Round {
    /// A KKT point of the whole QP.
    Solved(PredictedSolution),
    /// Not one; the next working set to try, and (for [`Factorization::InertiaCounted`])
    /// the one with a single violated row added instead of all of them, when several were.
    Revise(Vec<bool>, Option<Vec<bool>>),
    /// The factorization or the refinement failed.
    Failed,
    /// [`Factorization::InertiaCounted`]: factorized without a zero pivot but with fewer
    /// than n positive pivots (negative curvature on the working rows' null space).
    WrongInertia,
}

/// How many working-set rounds a sequence may take: `unshifted`, or `shifted` once a
/// factorization has been shifted (at most `unshifted`).
#[derive(Clone, Copy)]
struct Rounds {
    unshifted: usize,
    shifted: usize,
}

impl Rounds {
    fn at_most(rounds: usize) -> Self {
        Rounds {
            unshifted: rounds,
            shifted: rounds,
        }
    }

    fn limit(self, shifted: bool) -> usize {
        if shifted {
            self.shifted.min(self.unshifted)
        } else {
            self.unshifted
        }
    }
}

/// The end of a sequence of working-set rounds.
struct Revised {
    /// A KKT point of the whole QP, if a round found one.
    solution: Option<PredictedSolution>,
    /// The last working set.
    working: Vec<bool>,
    /// No solution within the allowed rounds (not a stop at a failed factorization).
    exhausted: bool,
    /// Some round's Hessian was shifted ([`Factorization::InertiaCounted`]); without a
    /// shift the rounds depend on the working set and the QP alone, not on the shift rule.
    shifted: bool,
}

/// The working set and the KKT factorization for one QP layout.
pub(crate) struct ActiveSetKkt {
    n: usize,
    rows: usize,
    /// Rows `0..equalities` are equality rows (always in the working set).
    equalities: usize,
    /// KKT matrix (upper triangle) pattern and unregularized values.
    layout: CscLayout,
    values: Vec<f64>,
    regularized: Vec<f64>,
    /// KKT position of each Hessian value (Hessian layout order).
    hessian_position: Vec<usize>,
    /// KKT position of each A value (A's layout order), its row and its column.
    a_position: Vec<usize>,
    a_row: Vec<usize>,
    a_column: Vec<usize>,
    /// KKT positions of the diagonal: primal (n), then dual (rows).
    diagonal_position: Vec<usize>,
    /// The other row of the same variable's bounds or the same constraint's range.
    partner: Vec<Option<usize>>,
    /// Upper bound rows of variables fixed by equal bounds: in the working set as equalities
    /// (multiplier of either sign); their lower rows never are.
    fixed_upper: Vec<bool>,
    fixed_lower: Vec<bool>,
    /// First row of the variables' bounds (rows from here on are bounds: a trial point is
    /// clamped into them); `rows` when none are marked ([`Self::set_bound_rows`]).
    first_bound_row: usize,
    /// The predicted working set (per row), if a QP has been solved.
    working: Option<Vec<bool>>,
    /// The prediction an accepted [`Self::try_solve`] replaced, until the next solve.
    replaced: Option<Vec<bool>>,
    /// The working set is a [`Self::seed`], not a previous QP's active set: its solve gets
    /// `seeded_rounds` rounds.
    seeded: bool,
    /// Rounds for a seeded working set ([`SEEDED_ROUNDS`], the seed as it is, unless
    /// [`Self::set_seeded_rounds`] gives more: then one change per round).
    seeded_rounds: usize,
    /// The last [`Self::try_solve`] found no solution and one of its revision sequences ran
    /// through all its rounds: the prediction is far from the QP's active set, and the next
    /// [`Self::solve`] of the same QP (before [`Self::new_linearization`]) leaves it to
    /// Clarabel without revising the same prediction.
    try_drifted: bool,
    /// Consecutive QPs the prediction failed on, and the QPs still to skip before the next
    /// try ([`skipped_after`]).
    failures: usize,
    skip: usize,
    /// The factorizations: `[Factorization::SignsForced, Factorization::InertiaCounted]`.
    factors: [Option<StaticLdl>; 2],
    /// Pivot signs for [`Factorization::SignsForced`]: +1 for the n primal rows, -1 for the
    /// constraint rows.
    signs: Vec<i8>,
    /// Hessian shift of the last [`Factorization::InertiaCounted`] solution (0 if none).
    last_shift: f64,
    /// How the shifts of a try grow.
    shift_rule: ShiftRule,
    /// Numeric factorizations so far (one per working-set round and per shift).
    factorizations: usize,
}

/// How a KKT matrix is factorized and what it must show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Factorization {
    /// The primal pivots positive, the dual ones negative (QDLDL's signs; a pivot of the
    /// other sign fails): a positive semidefinite Hessian and independent working rows.
    SignsForced = 0,
    /// No signs imposed; the factorization must have n positive pivots (Sylvester's law:
    /// the inertia of a minimizer, the Hessian positive definite on the null space of the
    /// working rows) for an indefinite Hessian.
    InertiaCounted = 1,
}

/// What a numeric factorization of the KKT matrix shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pivots {
    /// The pivots [`Factorization`] asks for.
    Accepted,
    /// [`Factorization::InertiaCounted`] without a zero pivot but with fewer than n positive
    /// pivots: negative curvature on the null space of the working rows.
    WrongInertia,
    /// A zero pivot, wrong signs, or too many positive pivots.
    Refused,
}

/// A QP solution found on the working set: step and multipliers in Clarabel's convention.
pub(crate) struct PredictedSolution {
    pub step: Vec<f64>,
    pub z: Vec<f64>,
    /// Shift `delta` of the Hessian `P + delta I` the solution is for (inertia correction).
    pub shift: f64,
}

impl ActiveSetKkt {
    /// Builds the KKT pattern from the Hessian layout (upper triangle with diagonal, n x n),
    /// the constraint matrix layout (rows x n), the number of leading equality rows, the
    /// pairs of rows on the two sides of one variable or constraint, and the rows of
    /// variables fixed by equal bounds.
    pub fn new(
        hessian: &CscLayout,
        a: &CscLayout,
        equalities: usize,
        pairs: &[(usize, usize)],
        fixed_pairs: &[(usize, usize)],
    ) -> Self {
        let (n, rows) = (hessian.cols, a.rows);
        let mut row_entries: Vec<Vec<(usize, usize)>> = vec![Vec::new(); rows];
        for j in 0..n {
            for p in a.colptr[j]..a.colptr[j + 1] {
                row_entries[a.rowval[p]].push((j, p));
            }
        }
        let dim = n + rows;
        let mut colptr = Vec::with_capacity(dim + 1);
        let mut rowval = Vec::new();
        let mut hessian_position = vec![0; hessian.nnz()];
        let mut a_position = vec![0; a.nnz()];
        let mut a_row = vec![0; a.nnz()];
        let mut a_column = vec![0; a.nnz()];
        let mut diagonal_position = vec![usize::MAX; dim];
        colptr.push(0);
        for (c, range) in hessian.colptr.windows(2).enumerate() {
            let (start, end) = (range[0], range[1]);
            for (position, &r) in hessian_position[start..end]
                .iter_mut()
                .zip(&hessian.rowval[start..end])
            {
                if r == c {
                    diagonal_position[c] = rowval.len();
                }
                *position = rowval.len();
                rowval.push(r);
            }
            colptr.push(rowval.len());
        }
        for (r, entries) in row_entries.iter().enumerate() {
            for &(j, p) in entries {
                a_position[p] = rowval.len();
                a_row[p] = r;
                a_column[p] = j;
                rowval.push(j);
            }
            diagonal_position[n + r] = rowval.len();
            rowval.push(n + r);
            colptr.push(rowval.len());
        }
        let nnz = rowval.len();
        // (`subtract_kkt_product` indexes by these rows unchecked; the layout is never
        // changed after this)
        assert!(rowval.iter().all(|&r| r < dim) && colptr.len() == dim + 1);
        let layout = CscLayout {
            rows: dim,
            cols: dim,
            colptr,
            rowval,
        };
        let mut partner = vec![None; rows];
        for &(u, l) in pairs {
            partner[u] = Some(l);
            partner[l] = Some(u);
        }
        let mut fixed_upper = vec![false; rows];
        let mut fixed_lower = vec![false; rows];
        for &(u, l) in fixed_pairs {
            fixed_upper[u] = true;
            fixed_lower[l] = true;
        }
        Self {
            n,
            rows,
            equalities,
            layout,
            values: vec![0.0; nnz],
            regularized: vec![0.0; nnz],
            hessian_position,
            a_position,
            a_row,
            a_column,
            diagonal_position,
            partner,
            fixed_upper,
            first_bound_row: rows,
            fixed_lower,
            working: None,
            replaced: None,
            seeded: false,
            seeded_rounds: SEEDED_ROUNDS,
            try_drifted: false,
            failures: 0,
            skip: 0,
            factors: [None, None],
            signs: std::iter::repeat_n(1i8, n)
                .chain(std::iter::repeat_n(-1i8, rows))
                .collect(),
            last_shift: 0.0,
            shift_rule: LIMITED_SHIFTS,
            factorizations: 0,
        }
    }

    /// Marks the rows from `start` on as the variables' bounds (for
    /// [`BOUND_VIOLATION_TOLERANCE`]).
    pub fn set_bound_rows(&mut self, start: usize) {
        self.first_bound_row = start.min(self.rows);
    }

    /// Predicts the working set from a QP solution: the equality rows, and each inequality
    /// row whose multiplier exceeds its slack (of two rows on one variable or constraint, the
    /// one with the larger multiplier; of a fixed variable, its upper row).
    pub fn predict(&mut self, z: &[f64], s: &[f64]) {
        self.seeded = false;
        self.working = Some(self.working_set(|r| z[r] > s[r], |r, o| z[r] >= z[o]));
    }

    /// The equality rows, the fixed variables' upper rows and the other inequality rows
    /// for which `active(r)`; of two such rows on one variable or constraint (`r`, `o`),
    /// `r` if `keep(r, o)`, else `o`.
    fn working_set(
        &self,
        active: impl Fn(usize) -> bool,
        keep: impl Fn(usize, usize) -> bool,
    ) -> Vec<bool> {
        let mut working: Vec<bool> = (0..self.rows)
            .map(|r| {
                r < self.equalities || self.fixed_upper[r] || (!self.fixed_lower[r] && active(r))
            })
            .collect();
        for r in 0..self.rows {
            if let Some(o) = self.partner[r] {
                if working[r] && working[o] && !self.fixed_upper[r] && !self.fixed_upper[o] {
                    working[if keep(r, o) { o } else { r }] = false;
                }
            }
        }
        working
    }

    /// Without a prediction, a working set from the QP's data alone: the equality rows, the
    /// fixed variables' upper rows and the inequality rows active or violated at `d = 0`
    /// (`b_r <= 0`; of two rows on one variable or constraint, the more violated one).
    pub fn seed(&mut self, b: &[f64]) {
        if self.working.is_some() {
            return;
        }
        self.working = Some(self.working_set(|r| b[r] <= 0.0, |r, o| b[r] <= b[o]));
        self.seeded = true;
    }

    /// Least-squares multiplier estimates (IPOPT's initial multipliers, Waechter & Biegler
    /// 2006, Sec. 3.6): `z` of `[P A_E'; A_E 0] [d; z] = [-q; 0]` on the equality rows and
    /// the fixed variables' rows (with `P = I`, the `z` minimizing `|q + A_E' z|`), zero for
    /// the other rows; `None` if the factorization or the refinement fails.
    pub fn least_squares_multipliers(
        &mut self,
        hessian: &[f64],
        a: &[f64],
        q: &[f64],
    ) -> Option<Vec<f64>> {
        let mode = Factorization::SignsForced;
        let working = self.working_set(|_| false, |_, _| true);
        self.load_hessian(hessian, 0.0);
        self.load_working_set(&working, a);
        if self.factorize(mode) != Pivots::Accepted {
            return None;
        }
        let rhs = self.right_hand_side(&working, q, &vec![0.0; self.rows]);
        let mut solution = self.refined_solve(mode, &rhs)?;
        Some(solution.split_off(self.n))
    }

    /// Solves the QP `min 1/2 d'Pd + q'd, A d + s = b` on the working set, revising it up
    /// to [`WORKING_SET_ROUNDS`] times (rows with a negative multiplier leave, violated rows
    /// enter, as in a primal-dual active-set method); `None` if there is no working set, a
    /// factorization or refinement fails, or no round ends at a KKT point of the whole QP.
    pub fn solve(
        &mut self,
        hessian: &[f64],
        a: &[f64],
        q: &[f64],
        b: &[f64],
    ) -> Option<PredictedSolution> {
        if self.skip > 0 {
            self.skip -= 1;
            return None;
        }
        // after a try that drifted through its rounds the convexified QP's revisions of the
        // same prediction drift too (Goddard's third QP: 11 rounds, then Clarabel): straight
        // to Clarabel (commit history, speed-up 19)
        if std::mem::take(&mut self.try_drifted) {
            return None;
        }
        self.replaced = None;
        let working = self.working.take()?;
        let (rounds, revision) = match std::mem::take(&mut self.seeded) {
            true if self.seeded_rounds > 1 => (self.seeded_rounds, Revision::Single),
            true => (self.seeded_rounds, Revision::Block),
            false => (WORKING_SET_ROUNDS, Revision::Block),
        };
        let Revised {
            solution: result,
            working,
            ..
        } = self.revised_solve(
            Factorization::SignsForced,
            revision,
            working,
            Rounds::at_most(rounds),
            hessian,
            a,
            q,
            b,
        );
        self.working = Some(working);
        if result.is_some() {
            self.failures = 0;
        } else {
            self.failures += 1;
            self.skip = skipped_after(self.failures);
        }
        result
    }

    /// As [`solve`](Self::solve), for a QP with another Hessian tried before the step's own
    /// QP: it neither skips nor counts as a failure, and unless a solution is found and
    /// `accept` takes its step, the predicted working set is left as it was. A solution is a
    /// KKT point with the inertia of a minimizer on its working set (n positive pivots), so
    /// with an indefinite `hessian` it is a local minimizer of the QP.
    pub fn try_solve(
        &mut self,
        hessian: &[f64],
        a: &[f64],
        q: &[f64],
        b: &[f64],
        accept: impl Fn(&[f64]) -> bool,
    ) -> Option<PredictedSolution> {
        let predicted = self.working.clone()?;
        // a try whose shifts started below SHIFT_FIRST (the decrease rule) and found nothing
        // is tried once more from SHIFT_FIRST: on Goddard those with 3.3e-5 drift through
        // all their rounds while 1e-4 ends in 3-4 (commit history, speed-up 16); once
        // shifted it has DECREASED_SHIFT_ROUNDS (speed-up 36)
        let decreased = self.last_shift > 0.0 && SHIFT_DECREASE * self.last_shift < SHIFT_FIRST;
        let mut revised = self.revised_solve(
            Factorization::InertiaCounted,
            Revision::Block,
            predicted.clone(),
            Rounds {
                unshifted: WORKING_SET_ROUNDS,
                shifted: if decreased {
                    DECREASED_SHIFT_ROUNDS
                } else {
                    WORKING_SET_ROUNDS
                },
            },
            hessian,
            a,
            q,
            b,
        );
        let mut exhausted = revised.exhausted;
        // a try that shifted no factorization would repeat itself exactly
        if revised.solution.is_none() && decreased && revised.shifted {
            let last = std::mem::take(&mut self.last_shift);
            revised = self.revised_solve(
                Factorization::InertiaCounted,
                Revision::Block,
                predicted,
                Rounds::at_most(WORKING_SET_ROUNDS),
                hessian,
                a,
                q,
                b,
            );
            exhausted |= revised.exhausted;
            if revised.solution.is_none() {
                self.last_shift = last;
            }
        }
        self.try_drifted = revised.solution.is_none() && exhausted;
        let result = revised.solution.filter(|s| accept(&s.step));
        if result.is_some() {
            self.replaced = self.working.replace(revised.working);
        }
        result
    }

    /// Sets how far the shifts of [`Self::try_solve`] go (default
    /// [`InertiaCorrection::Limited`]).
    pub fn set_inertia_correction(&mut self, correction: InertiaCorrection) {
        self.shift_rule = match correction {
            InertiaCorrection::Limited => LIMITED_SHIFTS,
            InertiaCorrection::Full => FULL_SHIFTS,
        };
    }

    /// Rounds for a working set seeded by [`Self::seed`] (default 1, the seed as it is; more
    /// revise it one change per round, [`Self::single_revision`]: Bryson-Denham's block
    /// revisions alternate between the nodes of its state-constrained arc for all 15 rounds,
    /// one change per round reaches its first QP's solution in 15; commit history,
    /// speed-up 27). At least 1.
    pub fn set_seeded_rounds(&mut self, rounds: usize) {
        self.seeded_rounds = rounds.max(1);
    }

    /// True if every row is an equality (an equality row or a fixed variable's row): the
    /// working set is then the whole QP, and one factorization solves it.
    pub fn equality_constrained(&self) -> bool {
        (self.equalities..self.rows).all(|r| self.fixed_upper[r] || self.fixed_lower[r])
    }

    /// True if a working set is predicted (a QP has been solved or the set seeded).
    pub fn has_prediction(&self) -> bool {
        self.working.is_some()
    }

    /// A new QP (new linearization): a drifted try of the previous one no longer applies.
    pub fn new_linearization(&mut self) {
        self.try_drifted = false;
    }

    /// Back to the working set predicted before the last accepted [`Self::try_solve`].
    pub fn revert_try(&mut self) {
        if let Some(w) = self.replaced.take() {
            self.working = Some(w);
        }
    }

    /// At most `max_rounds` ([`Rounds`]) working-set rounds from `working` ([`Revised`]).
    /// (The QP's four arrays stay separate arguments, as in [`Self::solve`].)
    #[allow(clippy::too_many_arguments)]
    fn revised_solve(
        &mut self,
        mode: Factorization,
        revision: Revision,
        mut working: Vec<bool>,
        max_rounds: Rounds,
        hessian: &[f64],
        a: &[f64],
        q: &[f64],
        b: &[f64],
    ) -> Revised {
        let mut shift = 0.0;
        let mut shifts = 0;
        self.load_hessian(hessian, shift);
        let mut single = None;
        let mut rounds = 0;
        while rounds < max_rounds.limit(shifts > 0) {
            let round = self.solve_on(mode, revision, &working, a, q, b);
            // negative curvature on the working rows' null space: the same working set with
            // the Hessian shifted, while the shift stays small
            if let Round::WrongInertia = round {
                if let Some(next) = self.next_shift(shift, shifts) {
                    (shift, shifts) = (next, shifts + 1);
                    self.load_hessian(hessian, shift);
                    continue;
                }
            }
            rounds += 1;
            match round {
                Round::Solved(mut s) => {
                    self.last_shift = shift;
                    s.shift = shift;
                    return Revised {
                        solution: Some(s),
                        working,
                        exhausted: false,
                        shifted: shifts > 0,
                    };
                }
                Round::Revise(w, one) => {
                    working = w;
                    single = one;
                }
                // the rows added together were dependent or inconsistent: for the Lagrangian
                // Hessian's QP, add only the most violated one (the convexified QP goes to
                // Clarabel instead; there the fallback shuffled the SSTO solves' iterations,
                // 38 -> 46 at N = 25, with no gain elsewhere)
                Round::Failed | Round::WrongInertia => match single.take() {
                    Some(w) => working = w,
                    None => break,
                },
            }
        }
        let shifted = shifts > 0;
        Revised {
            solution: None,
            working,
            exhausted: rounds >= max_rounds.limit(shifted),
            shifted,
        }
    }

    /// The shift after `shift` (from [`SHIFT_FIRST`] up to the [`ShiftRule`]'s largest), if
    /// `tries` shifted factorizations leave room for another.
    fn next_shift(&self, shift: f64, tries: usize) -> Option<f64> {
        let next = if shift > 0.0 {
            self.shift_rule.growth * shift
        } else if self.last_shift > 0.0 {
            (SHIFT_DECREASE * self.last_shift).max(SHIFT_MIN)
        } else {
            SHIFT_FIRST
        };
        let rule = self.shift_rule;
        (tries < rule.tries && next <= rule.max).then_some(next)
    }

    /// Writes the QP Hessian plus `shift` I into the KKT values (the primal block, unchanged
    /// by the working set) with its static regularization.
    fn load_hessian(&mut self, hessian: &[f64], shift: f64) {
        for (&p, &v) in self.hessian_position.iter().zip(hessian) {
            self.values[p] = v;
            self.regularized[p] = v;
        }
        for &p in &self.diagonal_position[..self.n] {
            self.values[p] += shift;
            self.regularized[p] += shift + STATIC_REGULARIZATION;
        }
    }

    /// Writes the constraint block for `working`: rows in W their coefficients and the dual
    /// regularization, rows outside zeros and the diagonal -1.
    fn load_working_set(&mut self, working: &[bool], a: &[f64]) {
        for ((&p, &r), &v) in self.a_position.iter().zip(&self.a_row).zip(a) {
            let v = if working[r] { v } else { 0.0 };
            self.values[p] = v;
            self.regularized[p] = v;
        }
        for (&p, &w) in self.diagonal_position[self.n..].iter().zip(working) {
            self.values[p] = if w { 0.0 } else { -1.0 };
            self.regularized[p] = self.values[p] - STATIC_REGULARIZATION;
        }
    }

    /// Writes the constraint block for `working` ([`Self::load_working_set`]), factorizes
    /// and solves.
    fn solve_on(
        &mut self,
        mode: Factorization,
        revision: Revision,
        working: &[bool],
        a: &[f64],
        q: &[f64],
        b: &[f64],
    ) -> Round {
        let n = self.n;
        self.load_working_set(working, a);
        match self.factorize(mode) {
            Pivots::Accepted => {}
            Pivots::WrongInertia => return Round::WrongInertia,
            Pivots::Refused => return Round::Failed,
        }
        let rhs = self.right_hand_side(working, q, b);
        let Some(mut solution) = self.refined_solve(mode, &rhs) else {
            return Round::Failed;
        };
        let (step, z) = solution.split_at_mut(n);
        let single_fallback = mode == Factorization::InertiaCounted;
        let changes = self.row_changes(working, step, z, a, b);
        let revised = match revision {
            Revision::Block => self.revision(working, &changes, single_fallback),
            Revision::Single => self.single_revision(working, &changes).map(|w| (w, None)),
        };
        match revised {
            Some((w, one)) => Round::Revise(w, one),
            None => {
                for (zr, &fixed) in z.iter_mut().zip(&self.fixed_upper).skip(self.equalities) {
                    if !fixed {
                        *zr = zr.max(0.0);
                    }
                }
                let z = z.to_vec();
                solution.truncate(n);
                Round::Solved(PredictedSolution {
                    step: solution,
                    z,
                    shift: 0.0,
                })
            }
        }
    }

    /// The KKT right-hand side `[-q; b_W]` (zero on the rows outside `working`).
    fn right_hand_side(&self, working: &[bool], q: &[f64], b: &[f64]) -> Vec<f64> {
        let mut rhs = vec![0.0; self.n + self.rows];
        for (r, v) in rhs[..self.n].iter_mut().zip(q) {
            *r = -v;
        }
        for ((r, &w), &br) in rhs[self.n..].iter_mut().zip(working).zip(b) {
            if w {
                *r = br;
            }
        }
        rhs
    }

    /// QDLDL's AMD elimination order of the KKT pattern (its logical factorization);
    /// `None` if QDLDL refuses the pattern.
    fn amd_order(&self) -> Option<Vec<usize>> {
        let k = CscMatrix::new(
            self.layout.rows,
            self.layout.cols,
            self.layout.colptr.clone(),
            self.layout.rowval.clone(),
            self.regularized.clone(),
        );
        let logical = QDLDLSettings {
            logical: true,
            ..QDLDLSettings::default()
        };
        QDLDLFactorisation::new(&k, Some(logical))
            .ok()
            .map(|f| f.perm)
    }

    /// Numeric factorization of the regularized matrix in `mode` (the AMD ordering and the
    /// elimination program on first use). Refused on a zero pivot, in
    /// [`Factorization::SignsForced`] on a pivot of the wrong sign (where QDLDL would
    /// regularize dynamically), in
    /// [`Factorization::InertiaCounted`] on more than n positive pivots; fewer than n there
    /// is [`Pivots::WrongInertia`].
    fn factorize(&mut self, mode: Factorization) -> Pivots {
        let n = self.n;
        if self.factors[mode as usize].is_none() {
            // the elimination order (AMD, as QDLDL computes it) and the program once for
            // the pattern, shared by the two modes
            let program = match self.factors.iter().flatten().next() {
                Some(other) => other.clone(),
                None => match self.amd_order() {
                    Some(perm) => StaticLdl::new(&self.layout, perm),
                    None => return Pivots::Refused,
                },
            };
            self.factors[mode as usize] = Some(program);
        }
        let Some(f) = self.factors[mode as usize].as_mut() else {
            return Pivots::Refused;
        };
        self.factorizations += 1;
        match mode {
            Factorization::SignsForced => match f.factor(&self.regularized, Some(&self.signs)) {
                Ok(_) => Pivots::Accepted,
                Err(_) => Pivots::Refused,
            },
            Factorization::InertiaCounted => match f.factor(&self.regularized, None) {
                Err(_) => Pivots::Refused,
                Ok(_) if !f.pivots().iter().all(|d| d.is_finite()) => Pivots::Refused,
                Ok(p) if p == n => Pivots::Accepted,
                Ok(p) if p < n => Pivots::WrongInertia,
                Ok(_) => Pivots::Refused,
            },
        }
    }

    /// Solves K x = rhs with the regularized factors and iterative refinement against the
    /// unregularized K; `None` if the residual does not reach the tolerance.
    fn refined_solve(&mut self, mode: Factorization, rhs: &[f64]) -> Option<Vec<f64>> {
        let factor = self.factors[mode as usize].as_mut()?;
        let scale = 1.0 + rhs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let mut x = rhs.to_vec();
        factor.solve(&mut x);
        let mut residual = vec![0.0; rhs.len()];
        let mut previous = f64::INFINITY;
        let mut step = 0;
        loop {
            residual.copy_from_slice(rhs);
            // SAFETY: the layout `new` built, with the values of its entries
            unsafe { subtract_kkt_product(&self.layout, &self.values, &x, &mut residual) };
            let norm = residual.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if !norm.is_finite() {
                return None;
            }
            if norm <= 1e-3 * PREDICTION_TOLERANCE * scale {
                return Some(x);
            }
            // stalled (a singular KKT matrix) or out of steps: accept only at the tolerance
            if step == REFINEMENT_STEPS || norm > 0.5 * previous {
                return (norm <= PREDICTION_TOLERANCE * scale).then_some(x);
            }
            previous = norm;
            step += 1;
            factor.solve(&mut residual);
            for (xi, ri) in x.iter_mut().zip(&residual) {
                *xi += ri;
            }
        }
    }

    /// As [`Self::revision`] with one of the `changes` ([`Self::row_changes`]): `None` at a
    /// KKT point of the whole QP (no changes); otherwise the working set without its row of
    /// the most negative multiplier if it has one, else with the most violated row outside
    /// it (relative to `1 + |b_r|`, in place of its partner). Removing first: on
    /// Bryson-Denham's seed it takes 15 rounds, adding first 39.
    fn single_revision(
        &self,
        working: &[bool],
        changes: &[(usize, RowChange)],
    ) -> Option<Vec<bool>> {
        let leaving = largest(changes.iter().filter_map(|&(r, c)| match c {
            RowChange::Leaves(size) => Some((r, size)),
            RowChange::Enters(_) => None,
        }));
        let entering = largest(changes.iter().filter_map(|&(r, c)| match c {
            RowChange::Enters(size) => Some((r, size)),
            RowChange::Leaves(_) => None,
        }));
        let mut revised = working.to_vec();
        match (leaving, entering) {
            (Some(r), _) => revised[r] = false,
            (None, Some(r)) => {
                revised[r] = true;
                if let Some(o) = self.partner[r] {
                    revised[o] = false;
                }
            }
            (None, None) => return None,
        }
        Some(revised)
    }

    /// The inequality rows a revision of `working` may change after the step `step` with
    /// multipliers `z`, in row order: rows in it whose multiplier is below
    /// `-PREDICTION_TOLERANCE` times the largest, rows outside it violated by more than
    /// `PREDICTION_TOLERANCE (1 + |b_r|)`; fixed variables' rows never change. Empty at a
    /// KKT point of the whole QP.
    fn row_changes(
        &self,
        working: &[bool],
        step: &[f64],
        z: &[f64],
        a: &[f64],
        b: &[f64],
    ) -> Vec<(usize, RowChange)> {
        let mut ad = vec![0.0; self.rows];
        for ((&r, &j), &v) in self.a_row.iter().zip(&self.a_column).zip(a) {
            ad[r] += v * step[j];
        }
        let zmax = z.iter().fold(1.0f64, |acc, v| acc.max(v.abs()));
        let violation_tolerance = |r: usize| {
            if r >= self.first_bound_row {
                BOUND_VIOLATION_TOLERANCE
            } else {
                PREDICTION_TOLERANCE
            }
        };
        (self.equalities..self.rows)
            .filter(|&r| !self.fixed_upper[r] && !self.fixed_lower[r])
            .filter_map(|r| {
                if working[r] && z[r] < -PREDICTION_TOLERANCE * zmax {
                    Some((r, RowChange::Leaves(-z[r])))
                } else if !working[r] && ad[r] - b[r] > violation_tolerance(r) * (1.0 + b[r].abs())
                {
                    Some((r, RowChange::Enters((ad[r] - b[r]) / (1.0 + b[r].abs()))))
                } else {
                    None
                }
            })
            .collect()
    }

    /// From `working`'s [`Self::row_changes`]: `None` if there are none (every row outside
    /// the working set holds, A d <= b, and every inequality multiplier in it is
    /// nonnegative, to the tolerance); otherwise the revised working set:
    /// without the rows of negative multipliers, with the violated rows (in place of their
    /// partners); and, if `single_fallback` and several rows are violated, the same set with
    /// only the most violated of them (relative to `1 + |b_r|`) added.
    fn revision(
        &self,
        working: &[bool],
        changes: &[(usize, RowChange)],
        single_fallback: bool,
    ) -> Option<(Vec<bool>, Option<Vec<bool>>)> {
        if changes.is_empty() {
            return None;
        }
        let mut revised = working.to_vec();
        let mut added: Vec<(usize, f64)> = Vec::new();
        for &(r, change) in changes {
            match change {
                RowChange::Leaves(_) => revised[r] = false,
                RowChange::Enters(size) => {
                    revised[r] = true;
                    if let Some(o) = self.partner[r] {
                        revised[o] = false;
                    }
                    added.push((r, size));
                }
            }
        }
        let single = (single_fallback && added.len() > 1).then(|| {
            let worst = largest(added.iter().copied()).unwrap_or(0);
            // the other added rows out again, their partners as they were
            let mut one = revised.clone();
            for &(r, _) in &added {
                if r != worst {
                    one[r] = false;
                    if let Some(o) = self.partner[r] {
                        one[o] = working[o];
                    }
                }
            }
            one
        });
        Some((revised, single))
    }
}

/// The row of the largest size, the first of equal ones; `None` for no rows.
fn largest(rows: impl Iterator<Item = (usize, f64)>) -> Option<usize> {
    rows.fold(None, |best: Option<(usize, f64)>, e| match best {
        Some(m) if m.1 >= e.1 => Some(m),
        _ => Some(e),
    })
    .map(|(r, _)| r)
}

/// `residual -= K x` for the symmetric K stored as its upper triangle in `layout` with
/// `values`, in the order of a column sweep.
///
/// # Safety
/// `layout` has `cols + 1` nondecreasing column pointers ending at `rowval.len()` and every
/// row index below `cols`, as the KKT layout [`ActiveSetKkt::new`] builds (it asserts the
/// row indices) and never changes.
unsafe fn subtract_kkt_product(
    layout: &CscLayout,
    values: &[f64],
    x: &[f64],
    residual: &mut [f64],
) {
    let n = layout.cols;
    assert!(
        layout.colptr.len() == n + 1
            && x.len() == n
            && residual.len() == n
            && values.len() == layout.rowval.len()
    );
    for c in 0..n {
        let (start, end) = (
            *layout.colptr.get_unchecked(c),
            *layout.colptr.get_unchecked(c + 1),
        );
        let xc = *x.get_unchecked(c);
        for e in start..end {
            let r = *layout.rowval.get_unchecked(e);
            let v = *values.get_unchecked(e);
            *residual.get_unchecked_mut(r) -= v * xc;
            if r != c {
                *residual.get_unchecked_mut(c) -= v * *x.get_unchecked(r);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min 1/2 (d1^2 + d2^2 + d3^2) + q'd, q = (-1, -2, 0), subject to
    /// row 0: d1 + d2 + d3 = 1 (equality), row 1: d2 <= 0.25, row 2: -d2 <= 10 (the two sides
    /// of one variable's bounds), row 3: d1 <= 5.
    /// Solution: d2 = 0.25 (row 1 active), d1 = d3 + 1 (stationarity in d1 and d3 with the
    /// equality multiplier), d1 + d3 = 0.75, so d1 = 0.875, d3 = -0.125; equality multiplier
    /// z0 = -d3 = 0.125, row 1: d2 - 2 + z0 + z1 = 0 -> z1 = 1.625.
    fn example() -> (ActiveSetKkt, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let (hessian, _) = CscLayout::from_entries(3, 3, &[(0, 0), (1, 1), (2, 2)]);
        let a_entries = [(0, 0), (0, 1), (0, 2), (1, 1), (2, 1), (3, 0)];
        let (a, pos) = CscLayout::from_entries(4, 3, &a_entries);
        let mut a_values = vec![0.0; a.nnz()];
        for (&p, v) in pos.iter().zip([1.0, 1.0, 1.0, 1.0, -1.0, 1.0]) {
            a_values[p] = v;
        }
        let kkt = ActiveSetKkt::new(&hessian, &a, 1, &[(1, 2)], &[]);
        let p_values = vec![1.0; 3];
        let q = vec![-1.0, -2.0, 0.0];
        let b = vec![1.0, 0.25, 10.0, 5.0];
        (kkt, p_values, a_values, q, b)
    }

    const SOLUTION: [f64; 3] = [0.875, 0.25, -0.125];

    #[test]
    fn exact_solution_on_the_right_working_set() {
        let (mut kkt, p, a, q, b) = example();
        assert!(kkt.solve(&p, &a, &q, &b).is_none(), "no working set yet");
        // as from an interior-point solution: row 1's multiplier above its slack
        kkt.predict(&[0.125, 1.625, 1e-9, 1e-9], &[0.0, 1e-9, 10.25, 4.1]);
        let s = kkt.solve(&p, &a, &q, &b).expect("the prediction is right");
        for (d, e) in s.step.iter().zip(SOLUTION) {
            assert!((d - e).abs() < 1e-12, "{:?}", s.step);
        }
        for (z, e) in s.z.iter().zip([0.125, 1.625, 0.0, 0.0]) {
            assert!((z - e).abs() < 1e-12, "{:?}", s.z);
        }
    }

    #[test]
    fn least_squares_multipliers_minimize_the_lagrangian_gradient() {
        let (mut kkt, p, a, q, _) = example();
        // one equality row a = (1, 1, 1): z = -a'q / a'a = 1 (Clarabel's sign, P d + q + A'z
        // = 0), the inequality rows 0
        let z = kkt
            .least_squares_multipliers(&p, &a, &q)
            .expect("one independent row");
        for (z, e) in z.iter().zip([1.0, 0.0, 0.0, 0.0]) {
            assert!((z - e).abs() < 1e-12, "{z:?}");
        }
    }

    #[test]
    fn seeded_working_set_holds_the_rows_active_at_the_start() {
        let (mut kkt, p, a, q, mut b) = example();
        // row 1 (d1 <= 0) active at d = 0, its partner row 2 (-d1 <= 10) not: the seed is
        // the right working set and the first solve is the QP's solution
        b[1] = 0.0;
        kkt.seed(&b);
        let s = kkt
            .solve(&p, &a, &q, &b)
            .expect("the seed is the active set");
        // min 1/2|d|^2 + q'd, d0 + d1 + d2 = 1, d1 = 0: d = (1, 0, 0), z = (0, 2, 0, 0)
        for (d, e) in s.step.iter().zip([1.0, 0.0, 0.0]) {
            assert!((d - e).abs() < 1e-12, "{:?}", s.step);
        }
        for (z, e) in s.z.iter().zip([0.0, 2.0, 0.0, 0.0]) {
            assert!((z - e).abs() < 1e-12, "{:?}", s.z);
        }
    }

    #[test]
    fn wrong_working_set_is_revised() {
        let (mut kkt, p, a, q, b) = example();
        // predicted: row 3 active, row 1 not (both wrong); the unconstrained minimizer on
        // the equality has d2 = 1 > 0.25 and d1's multiplier negative, so one revision
        // drops row 3 and adds row 1
        kkt.predict(&[0.0, 0.0, 0.0, 1.0], &[0.0, 1.0, 1.0, 0.0]);
        let s = kkt
            .solve(&p, &a, &q, &b)
            .expect("revised within the rounds");
        for (d, e) in s.step.iter().zip(SOLUTION) {
            assert!((d - e).abs() < 1e-12, "{:?}", s.step);
        }
    }

    /// The discrete obstacle problem: min 1/2 d'Ld - sum(d), L the tridiagonal (2, -1)
    /// Laplacian of 40 points, subject to d_i <= 3 + 40 (t_i - 1/2)^2 (t_i = i/39). From an
    /// empty working set the primal-dual revisions need 6 rounds (the contact region grows
    /// a few points per round), more than the 3 rounds once allowed.
    #[test]
    fn many_revisions_reach_the_obstacle_solution() {
        let n = 40;
        let mut h_entries: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        h_entries.extend((1..n).map(|i| (i - 1, i)));
        let (hessian, h_pos) = CscLayout::from_entries(n, n, &h_entries);
        let mut p = vec![0.0; hessian.nnz()];
        for (k, &pos) in h_pos.iter().enumerate() {
            p[pos] = if k < n { 2.0 } else { -1.0 };
        }
        let (a, a_values) = identity_rows(n);
        let q = vec![-1.0; n];
        let obstacle: Vec<f64> = (0..n)
            .map(|i| 3.0 + 40.0 * (i as f64 / (n - 1) as f64 - 0.5).powi(2))
            .collect();
        // reference: projected Gauss-Seidel, d_i = min(obstacle_i, (1 + d_{i-1} + d_{i+1}) / 2)
        let mut reference = vec![0.0; n];
        for _ in 0..200_000 {
            for i in 0..n {
                let left = if i > 0 { reference[i - 1] } else { 0.0 };
                let right = if i + 1 < n { reference[i + 1] } else { 0.0 };
                reference[i] = obstacle[i].min(0.5 * (1.0 + left + right));
            }
        }
        let mut kkt = ActiveSetKkt::new(&hessian, &a, 0, &[], &[]);
        kkt.predict(&vec![0.0; n], &vec![1.0; n]);
        let s = kkt
            .solve(&p, &a_values, &q, &obstacle)
            .expect("revised within the rounds");
        for (d, e) in s.step.iter().zip(&reference) {
            assert!((d - e).abs() < 1e-9, "{d} vs {e}");
        }
        assert!(s
            .step
            .iter()
            .zip(&obstacle)
            .any(|(d, o)| (d - o).abs() < 1e-12));
    }

    /// The rows `d_i <= b_i`: an n x n identity pattern and its values.
    fn identity_rows(n: usize) -> (CscLayout, Vec<f64>) {
        let a_entries: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        let (a, a_pos) = CscLayout::from_entries(n, n, &a_entries);
        let mut a_values = vec![0.0; a.nnz()];
        for &pos in &a_pos {
            a_values[pos] = 1.0;
        }
        (a, a_values)
    }

    /// A QP `min 1/2 d'Pd + q'd, A d <= b` with its solver and the dense Hessian (row-major).
    struct DenseCheckedQp {
        kkt: ActiveSetKkt,
        p: Vec<f64>,
        a: Vec<f64>,
        q: Vec<f64>,
        b: Vec<f64>,
        dense: Vec<f64>,
    }

    /// min 1/2 d'(D'D - lowered I)d + q'd, d_i <= 1 with D the second difference (zero
    /// ends): the pentadiagonal Hessian of a state constraint of order two, as
    /// Bryson-Denham's arc, its diagonal lowered by `lowered`.
    fn second_difference_obstacle(n: usize, lowered: f64) -> DenseCheckedQp {
        let second_difference = |i: usize, j: usize| -> f64 {
            // (D'D)_ij with D_kk = -2, D_k,k+-1 = 1
            (0..n)
                .map(|k| {
                    let dk = |m: usize| match k.abs_diff(m) {
                        0 => -2.0,
                        1 => 1.0,
                        _ => 0.0,
                    };
                    dk(i) * dk(j)
                })
                .sum::<f64>()
                - if i == j { lowered } else { 0.0 }
        };
        let h_entries: Vec<(usize, usize)> = (0..n)
            .flat_map(|j| (j.saturating_sub(2)..=j).map(move |i| (i, j)))
            .collect();
        let (hessian, h_pos) = CscLayout::from_entries(n, n, &h_entries);
        let mut p = vec![0.0; hessian.nnz()];
        for (&(i, j), &pos) in h_entries.iter().zip(&h_pos) {
            p[pos] = second_difference(i, j);
        }
        let (a, a_values) = identity_rows(n);
        let q = vec![-0.02; n];
        let b = vec![1.0; n];
        let dense: Vec<f64> = (0..n * n)
            .map(|k| second_difference(k / n, k % n))
            .collect();
        DenseCheckedQp {
            kkt: ActiveSetKkt::new(&hessian, &a, 0, &[], &[]),
            p,
            a: a_values,
            q,
            b,
            dense,
        }
    }

    #[test]
    fn one_change_per_round_reaches_a_second_order_state_constraint_solution() {
        let n = 30;
        let DenseCheckedQp {
            mut kkt,
            p,
            a,
            q,
            b,
            dense,
        } = second_difference_obstacle(n, 0.0);
        // the unconstrained minimizer rises far above the bound (d_15 = 0.02 * 15^4 / 24 ~ 42)
        kkt.set_seeded_rounds(60);
        kkt.seed(&b);
        let s = kkt
            .solve(&p, &a, &q, &b)
            .expect("solved within 60 one-change rounds");
        // the KKT conditions of the strictly convex QP, its unique minimizer: H d + q + z = 0,
        // z >= 0, d <= 1, z_i (1 - d_i) = 0
        for i in 0..n {
            let hd: f64 = (0..n).map(|j| dense[i * n + j] * s.step[j]).sum();
            assert!(
                (hd + q[i] + s.z[i]).abs() < 1e-10,
                "stationarity {i}: {}",
                hd + q[i] + s.z[i]
            );
            assert!(
                s.z[i] >= 0.0 && s.step[i] <= 1.0 + 1e-12,
                "{i}: z {} d {}",
                s.z[i],
                s.step[i]
            );
            assert!(
                (s.z[i] * (1.0 - s.step[i])).abs() < 1e-10,
                "complementarity {i}"
            );
        }
        assert!(s.z.iter().filter(|&&z| z > 0.0).count() >= 2);
    }

    #[test]
    fn of_two_sides_only_the_larger_multiplier_enters() {
        let (mut kkt, p, a, q, b) = example();
        kkt.predict(&[0.1, 2.0, 1.0, 0.0], &[0.0, 0.0, 0.0, 1.0]);
        let w = kkt.working.clone().unwrap();
        assert_eq!(w, vec![true, true, false, false]);
        assert!(kkt.solve(&p, &a, &q, &b).is_some());
    }

    /// The example with P = diag(1, -1, c): negative curvature in d2, which row 1 fixes. On
    /// the working set {equality, row 1} the null space is (1, 0, -1), curvature 1 + c. With
    /// c = 1 the reduced Hessian is positive definite and the KKT point of the convex case
    /// stays (d1 = 1 - z0, d3 = -z0, z0 = 1/8; row 1: -d2 - 2 + z0 + z1 = 0, z1 = 2.125), a
    /// local minimizer of the nonconvex QP; with c = -3 it is a saddle and is refused.
    #[test]
    fn indefinite_hessian_is_accepted_with_the_inertia_of_a_minimizer() {
        let (mut kkt, _, a, q, b) = example();
        kkt.predict(&[0.125, 2.125, 0.0, 0.0], &[0.0, 0.0, 10.25, 4.1]);
        let s = kkt
            .try_solve(&[1.0, -1.0, 1.0], &a, &q, &b, |_| true)
            .expect("reduced Hessian positive definite");
        for (d, e) in s.step.iter().zip(SOLUTION) {
            assert!((d - e).abs() < 1e-12, "{:?}", s.step);
        }
        for (z, e) in s.z.iter().zip([0.125, 2.125, 0.0, 0.0]) {
            assert!((z - e).abs() < 1e-12, "{:?}", s.z);
        }
        let (mut kkt, _, a, q, b) = example();
        kkt.predict(&[0.125, 2.125, 0.0, 0.0], &[0.0, 0.0, 10.25, 4.1]);
        assert!(kkt
            .try_solve(&[1.0, -1.0, -3.0], &a, &q, &b, |_| true)
            .is_none());
        // a failed try leaves the prediction for the step's own QP, and is not a failure
        assert_eq!(kkt.working, Some(vec![true, true, false, false]));
        assert_eq!(kkt.failures, 0);
    }

    /// The example with P = diag(1, -1, c), c = -1 - 5e-5, and row 3 at d1 <= 5000: on the
    /// working set {0, 1} (null space (1, 0, -1)) the reduced Hessian is 1 + c = -5e-5, so
    /// the factorization has one positive pivot too few. With the first shift, delta = 1e-4,
    /// it is 1 + c + 2 delta > 0 and the solution is that of P + delta I: d2 = 0.25,
    /// d1 + d3 = 0.75 and (1 + delta) d1 - 1 = (c + delta) d3, so
    /// d1 = (1 + 0.75 (c + delta)) / (1 + c + 2 delta) = 1666.9166..., inside row 3. With
    /// c = -2 (reduced Hessian -1) no shift up to the limited rule's largest helps, and the try is refused.
    #[test]
    fn slight_negative_curvature_is_shifted_away() {
        let (mut kkt, _, a, q, mut b) = example();
        b[3] = 5000.0;
        kkt.predict(&[0.125, 2.125, 0.0, 0.0], &[0.0, 0.0, 10.25, 4999.0]);
        let c = -1.0 - 5e-5;
        let s = kkt
            .try_solve(&[1.0, -1.0, c], &a, &q, &b, |_| true)
            .expect("shifted to the inertia of a minimizer");
        let delta = SHIFT_FIRST;
        assert_eq!(s.shift, delta);
        let d1 = (1.0 + 0.75 * (c + delta)) / (1.0 + c + 2.0 * delta);
        let expected = [d1, 0.25, 0.75 - d1];
        for (d, e) in s.step.iter().zip(expected) {
            assert!((d - e).abs() < 1e-8 * d1, "{:?} vs {expected:?}", s.step);
        }
        // the next try starts from a third of the shift that worked
        assert_eq!(kkt.next_shift(0.0, 0), Some(delta / 3.0));
        let (mut kkt, _, a, q, b) = example();
        kkt.predict(&[0.125, 2.125, 0.0, 0.0], &[0.0, 0.0, 10.25, 4.1]);
        assert!(kkt
            .try_solve(&[1.0, -1.0, -2.0], &a, &q, &b, |_| true)
            .is_none());
    }

    /// The example with P = diag(1, -1, -2) and row 3 at d1 <= 5000: on the working set
    /// {0, 1} the reduced Hessian of P + delta I along (1, 0, -1) is -1 + 2 delta, so a
    /// minimizer needs delta > 1/2, beyond the limited rule's 1e-3. The full rule's shifts
    /// are 1e-4 * 3^k; the first above 1/2 is 1e-4 * 3^8 = 0.6561, and the solution is that
    /// of P + delta I: d2 = 0.25, d1 = (1 + 0.75 (c + delta)) / (1 + c + 2 delta),
    /// d3 = 0.75 - d1, z0 = -(c + delta) d3 and z1 = 2 - z0 - (delta - 1) / 4 > 0.
    #[test]
    fn full_inertia_correction_shifts_until_the_inertia_is_right() {
        let c = -2.0;
        let (mut kkt, _, a, q, mut b) = example();
        b[3] = 5000.0;
        let predict = |kkt: &mut ActiveSetKkt| {
            kkt.predict(&[0.125, 2.125, 0.0, 0.0], &[0.0, 0.0, 10.25, 4999.0])
        };
        predict(&mut kkt);
        assert!(kkt
            .try_solve(&[1.0, -1.0, c], &a, &q, &b, |_| true)
            .is_none());
        kkt.set_inertia_correction(InertiaCorrection::Full);
        predict(&mut kkt);
        let s = kkt
            .try_solve(&[1.0, -1.0, c], &a, &q, &b, |_| true)
            .expect("shifted to the inertia of a minimizer");
        let delta = SHIFT_FIRST * 3f64.powi(8);
        assert!((s.shift - delta).abs() < 1e-12 * delta, "shift {}", s.shift);
        let d1 = (1.0 + 0.75 * (c + delta)) / (1.0 + c + 2.0 * delta);
        let z0 = -(c + delta) * (0.75 - d1);
        let z1 = 2.0 - z0 - (delta - 1.0) / 4.0;
        for (d, e) in s.step.iter().zip([d1, 0.25, 0.75 - d1]) {
            assert!((d - e).abs() < 1e-10, "{:?}", s.step);
        }
        for (z, e) in s.z.iter().zip([z0, z1, 0.0, 0.0]) {
            assert!((z - e).abs() < 1e-10, "{:?} vs {z0} {z1}", s.z);
        }
        // a curvature beyond the largest shift 1e4 is refused
        let (mut kkt, _, a, q, b) = example();
        kkt.set_inertia_correction(InertiaCorrection::Full);
        kkt.predict(&[0.125, 2.125, 0.0, 0.0], &[0.0, 0.0, 10.25, 4.1]);
        assert!(kkt
            .try_solve(&[1.0, -1.0, -3e4], &a, &q, &b, |_| true)
            .is_none());
    }

    /// min 1/2 |d|^2 - d1 - d2 (unconstrained minimizer (1, 1)) subject to row A:
    /// d1 + d2 <= 0 and row B: 2 d1 + 2 d2 <= 1, parallel. Both are violated at (1, 1) (by 2
    /// and, relative to 1 + |b|, by 1.5); with both in the working set the KKT matrix is
    /// singular and its rows inconsistent. Adding only the most violated, A, gives the
    /// solution d = 0, z_A = 1, z_B = 0 (stationarity d - 1 + z_A = 0), where B holds.
    #[test]
    fn inconsistent_additions_fall_back_to_the_most_violated_row() {
        let make = || {
            let (hessian, _) = CscLayout::from_entries(2, 2, &[(0, 0), (1, 1)]);
            let (a, pos) = CscLayout::from_entries(2, 2, &[(0, 0), (0, 1), (1, 0), (1, 1)]);
            let mut a_values = vec![0.0; a.nnz()];
            for (&p, v) in pos.iter().zip([1.0, 1.0, 2.0, 2.0]) {
                a_values[p] = v;
            }
            let mut kkt = ActiveSetKkt::new(&hessian, &a, 0, &[], &[]);
            kkt.predict(&[0.0, 0.0], &[1.0, 1.0]);
            (kkt, a_values)
        };
        let (q, b) = ([-1.0, -1.0], [0.0, 1.0]);
        let (mut kkt, a) = make();
        let s = kkt
            .try_solve(&[1.0, 1.0], &a, &q, &b, |_| true)
            .expect("solved after the single addition");
        assert!(s.step.iter().all(|d| d.abs() < 1e-12), "{:?}", s.step);
        assert!(
            (s.z[0] - 1.0).abs() < 1e-12 && s.z[1].abs() < 1e-12,
            "{:?}",
            s.z
        );
        // the convexified QP's solve has no fallback: Clarabel takes such a QP
        let (mut kkt, a) = make();
        assert!(kkt.solve(&[1.0, 1.0], &a, &q, &b).is_none());
    }

    /// A try whose shifts would start from the decrease rule (the last solution's shift
    /// 1e-4, so 3.3e-5) but that ends without shifting: P = 0 on the working set {equality}
    /// leaves the KKT matrix singular, the factorization fails at round 1, and the same try
    /// from [`SHIFT_FIRST`] would repeat it exactly, so there is none: one factorization.
    #[test]
    fn a_failed_try_without_a_shift_is_not_repeated() {
        let (mut kkt, _, a, q, b) = example();
        kkt.last_shift = SHIFT_FIRST;
        kkt.predict(&[0.1, 0.0, 0.0, 0.0], &[0.0, 1.0, 1.0, 1.0]);
        assert!(kkt.try_solve(&[0.0; 3], &a, &q, &b, |_| true).is_none());
        assert_eq!(kkt.factorizations, 1);
        assert_eq!(kkt.last_shift, SHIFT_FIRST);
    }

    /// The second-difference obstacle (n = 30) with P = D'D - 1.5e-4 I: D'D's smallest
    /// eigenvalue is (4 sin^2(pi / 62))^2 = 1.05e-4, so P has one eigenvalue of -4.5e-5,
    /// which a shift of 3.3e-5 leaves negative and 8 * 3.3e-5 = 2.67e-4 cures. From the empty
    /// working set its block revisions take 6 rounds.
    fn shifted_obstacle() -> DenseCheckedQp {
        let n = 30;
        let mut qp = second_difference_obstacle(n, 1.5e-4);
        qp.kkt.predict(&vec![0.0; n], &vec![1.0; n]);
        qp
    }

    /// KKT conditions of min 1/2 d'(P + shift I)d + q'd, d <= b for the dense P.
    fn assert_obstacle_kkt(qp: &DenseCheckedQp, s: &PredictedSolution) {
        let n = qp.q.len();
        for i in 0..n {
            let hd: f64 = (0..n).map(|j| qp.dense[i * n + j] * s.step[j]).sum();
            let r = hd + s.shift * s.step[i] + qp.q[i] + s.z[i];
            assert!(r.abs() < 1e-10, "stationarity {i}: {r}");
            assert!(s.z[i] >= 0.0 && s.step[i] <= qp.b[i] + 1e-12, "{i}");
            assert!(
                (s.z[i] * (qp.b[i] - s.step[i])).abs() < 1e-10,
                "complementarity {i}"
            );
        }
    }

    /// [`Rounds`]: the shifted limit applies once a factorization is shifted, and only then.
    #[test]
    fn rounds_once_shifted_are_the_shifted_limit() {
        let capped = Rounds {
            unshifted: 15,
            shifted: 2,
        };
        let mut qp = shifted_obstacle();
        qp.kkt.last_shift = SHIFT_FIRST;
        let working = qp.kkt.working.clone().unwrap();
        let (p, a, q, b) = (qp.p.clone(), qp.a.clone(), qp.q.clone(), qp.b.clone());
        let run = |kkt: &mut ActiveSetKkt, rounds: Rounds, p: &[f64]| {
            kkt.revised_solve(
                Factorization::InertiaCounted,
                Revision::Block,
                working.clone(),
                rounds,
                p,
                &a,
                &q,
                &b,
            )
        };
        let stopped = run(&mut qp.kkt, capped, &p);
        assert!(stopped.solution.is_none() && stopped.exhausted && stopped.shifted);
        let solved = run(&mut qp.kkt, Rounds::at_most(15), &p);
        let s = solved.solution.expect("6 rounds");
        assert!(solved.shifted && (s.shift - 8.0 * SHIFT_FIRST / 3.0).abs() < 1e-18);
        assert_obstacle_kkt(&qp, &s);
        // the convex obstacle needs no shift: the shifted limit never applies
        let convex = second_difference_obstacle(30, 0.0);
        let s = run(&mut qp.kkt, capped, &convex.p)
            .solution
            .expect("unshifted, 15 rounds");
        assert_eq!(s.shift, 0.0);
        assert_obstacle_kkt(&convex, &s);
    }

    /// A try whose shifts start from the decrease rule and that solves within
    /// [`DECREASED_SHIFT_ROUNDS`] keeps its solution (the shifted obstacle: 6 rounds at
    /// 2.67e-4 after 3.3e-5, two factorizations for the shifts).
    #[test]
    fn a_try_from_a_decreased_shift_solves_within_its_rounds() {
        let mut qp = shifted_obstacle();
        qp.kkt.last_shift = SHIFT_FIRST;
        let (p, a, q, b) = (qp.p.clone(), qp.a.clone(), qp.q.clone(), qp.b.clone());
        let s = qp
            .kkt
            .try_solve(&p, &a, &q, &b, |_| true)
            .expect("within 7 rounds");
        assert!(
            (s.shift - 8.0 * SHIFT_FIRST / 3.0).abs() < 1e-18,
            "{}",
            s.shift
        );
        assert_eq!(qp.kkt.factorizations, 8);
        assert_obstacle_kkt(&qp, &s);
    }

    #[test]
    fn singular_kkt_is_refused() {
        // P = 0 and no active rows besides the equality: the KKT matrix is singular (d3 - d1
        // direction is free), no prediction is accepted
        let (mut kkt, _, a, q, b) = example();
        kkt.predict(&[0.0; 4], &[0.0, 1.0, 1.0, 1.0]);
        assert!(kkt.solve(&[0.0; 3], &a, &q, &b).is_none());
    }
}
