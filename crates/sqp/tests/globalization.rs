//! Elastic mode, infeasibility detection, evaluation errors, local convergence rate,
//! multiplier signs, input validation, the log sink and determinism.

mod common;

use ascent_sqp::{EvalError, HessianMode, Nlp, NlpStructure, Sqp, SqpOptions, SqpStatus};
use common::hs_problems::hock_schittkowski_problems;
use common::DenseAdNlp;
use num_dual::{DualNum, HyperDual64};

fn quiet(mode: HessianMode) -> SqpOptions {
    SqpOptions {
        hessian_mode: mode,
        verbosity: 0,
        ..SqpOptions::default()
    }
}

/// x1^2 + x2^2 <= 1 and x1 + x2 >= 3 have no common point; the l1 violation
/// max(0, x1^2 + x2^2 - 1) + max(0, 3 - x1 - x2) is least at x1 = x2 = 1/sqrt2 with
/// value 3 - sqrt2 (on the diagonal it is 3 - 2t for t <= 1/sqrt2 and 2t^2 - 2t + 2 beyond).
fn infeasible<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = (x[0] - 0.3).powi(2) + (x[1] + 0.2).powi(2);
    (f, vec![x[0].powi(2) + x[1].powi(2), x[0] + x[1]])
}

#[test]
fn infeasible_problem_is_locally_infeasible_at_least_violation() {
    for mode in [HessianMode::Exact, HessianMode::Bfgs] {
        let mut nlp = DenseAdNlp::new(2, 2, infeasible::<HyperDual64>);
        let structure = nlp.structure(
            vec![f64::NEG_INFINITY; 2],
            vec![f64::INFINITY; 2],
            vec![f64::NEG_INFINITY, 3.0],
            vec![1.0, f64::INFINITY],
        );
        let mut options = quiet(mode);
        options.verbosity = if std::env::var("SQP_LOG").is_ok() {
            2
        } else {
            0
        };
        let r = Sqp::new(structure, options)
            .unwrap()
            .solve_with_log(&mut nlp, &[0.0, 0.0], &mut std::io::stdout())
            .unwrap();
        println!(
            "{mode:?}: {:?} after {} iterations: {} x = {:?}",
            r.status, r.iterations, r.message, r.x
        );
        assert_eq!(
            r.status,
            SqpStatus::LocallyInfeasible,
            "{mode:?}: {}",
            r.message
        );
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (r.x[0] - s).abs() < 1e-4 && (r.x[1] - s).abs() < 1e-4,
            "{mode:?}: x = {:?}",
            r.x
        );
        let violation =
            (r.constraint_values[0] - 1.0).max(0.0) + (3.0 - r.constraint_values[1]).max(0.0);
        assert!(
            (violation - (3.0 - std::f64::consts::SQRT_2)).abs() < 1e-6,
            "{violation}"
        );
    }
}

/// min x1^2 + (x2 - 2)^2 s.t. x1 + x2^2 - 1 = 0, x1 - x2^2 + 1 = 0 from (2, 0): both
/// constraint gradients are (1, 0) there, so the first linearization asks d1 = -1 and
/// d1 = -3 at once (inconsistent), while the violation can still be reduced. The
/// feasible points are (0, 1) and (0, -1); the minimizer is (0, 1) with f* = 1.
fn inconsistent_start<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = x[0].powi(2) + (x[1] - 2.0).powi(2);
    (
        f,
        vec![x[0] + x[1].powi(2) - 1.0, x[0] - x[1].powi(2) + 1.0],
    )
}

#[test]
fn inconsistent_first_qp_converges_through_elastic_mode() {
    for mode in [HessianMode::Exact, HessianMode::Bfgs] {
        let mut nlp = DenseAdNlp::new(2, 2, inconsistent_start::<HyperDual64>);
        let structure = nlp.structure(
            vec![f64::NEG_INFINITY; 2],
            vec![f64::INFINITY; 2],
            vec![0.0; 2],
            vec![0.0; 2],
        );
        let r = Sqp::new(structure, quiet(mode))
            .unwrap()
            .solve(&mut nlp, &[2.0, 0.0])
            .unwrap();
        println!(
            "{mode:?}: {:?} after {} iterations, x = {:?}",
            r.status, r.iterations, r.x
        );
        assert_eq!(r.status, SqpStatus::Converged, "{mode:?}: {}", r.message);
        assert!(
            r.history[1].elastic,
            "the first step must come from the elastic QP"
        );
        assert!(
            r.x[0].abs() < 1e-8 && (r.x[1] - 1.0).abs() < 1e-8,
            "{:?}",
            r.x
        );
        assert!((r.objective - 1.0).abs() < 1e-8);
    }
}

/// Wraps an NLP, makes one of its functions fail and records where it was evaluated.
struct Failing {
    inner: DenseAdNlp,
    /// Gradient calls that succeed before the gradient returns NaN (None: never).
    gradient_calls_before_nan: Option<usize>,
    /// The objective returns NaN everywhere.
    objective_nan: bool,
    gradient_calls: usize,
    last_gradient_x: Vec<f64>,
    /// The largest x0 at which the constraints were evaluated (every trial point).
    largest_x0: f64,
}

impl Nlp for Failing {
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        if self.objective_nan {
            return Ok(f64::NAN);
        }
        self.inner.objective(x)
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.inner.gradient(x, g)?;
        self.gradient_calls += 1;
        self.last_gradient_x = x.to_vec();
        if self
            .gradient_calls_before_nan
            .is_some_and(|k| self.gradient_calls > k)
        {
            g[1] = f64::NAN;
        }
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) -> Result<(), EvalError> {
        self.largest_x0 = self.largest_x0.max(x[0]);
        self.inner.constraints(x, c)
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        self.inner.jacobian_values(x, v)
    }
    fn lagrangian_hessian_values(
        &mut self,
        x: &[f64],
        s: f64,
        l: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        self.inner.lagrangian_hessian_values(x, s, l, v)
    }
}

fn hs71_failing(
    gradient_calls_before_nan: Option<usize>,
    objective_nan: bool,
) -> (Failing, NlpStructure, Vec<f64>) {
    let p = hock_schittkowski_problems()
        .into_iter()
        .find(|p| p.name == "HS71")
        .unwrap();
    let inner = DenseAdNlp::new(p.n, p.c_lower.len(), p.functions);
    let structure = inner.structure(p.x_lower, p.x_upper, p.c_lower, p.c_upper);
    let nlp = Failing {
        inner,
        gradient_calls_before_nan,
        objective_nan,
        gradient_calls: 0,
        last_gradient_x: Vec::new(),
        largest_x0: f64::NEG_INFINITY,
    };
    (nlp, structure, p.x0)
}

#[test]
fn nan_objective_at_start_is_an_evaluation_error() {
    let (mut nlp, structure, x0) = hs71_failing(None, true);
    let r = Sqp::new(structure, quiet(HessianMode::Exact))
        .unwrap()
        .solve(&mut nlp, &x0)
        .unwrap();
    assert_eq!(r.status, SqpStatus::EvaluationError);
    assert!(
        r.message.contains("objective returned NaN"),
        "{}",
        r.message
    );
    assert_eq!(r.x, x0);
}

#[test]
fn nan_gradient_later_is_an_evaluation_error_at_that_iterate() {
    let (mut nlp, structure, x0) = hs71_failing(Some(3), false);
    let r = Sqp::new(structure, quiet(HessianMode::Exact))
        .unwrap()
        .solve(&mut nlp, &x0)
        .unwrap();
    assert_eq!(r.status, SqpStatus::EvaluationError);
    assert!(
        r.message.contains("gradient returned g[1] = NaN"),
        "{}",
        r.message
    );
    // the gradient fails at the 4th point where it is evaluated: iterate 3
    assert_eq!(r.x, nlp.last_gradient_x);
    assert_eq!(r.iterations, 3);
    assert_ne!(r.x, x0);
}

/// Local convergence with the exact Hessian on HS7 (whose Lagrangian Hessian is
/// positive definite at x*, so the default clipping is inactive near the solution):
/// once the KKT error e_k is below 1e-2, e_(k+1) <= C e_k^2 (quadratic), checked on
/// the iteration history.
#[test]
fn exact_hessian_converges_quadratically() {
    let p = hock_schittkowski_problems()
        .into_iter()
        .find(|p| p.name == "HS7")
        .unwrap();
    let mut nlp = DenseAdNlp::new(p.n, p.c_lower.len(), p.functions);
    let structure = nlp.structure(
        p.x_lower.clone(),
        p.x_upper.clone(),
        p.c_lower.clone(),
        p.c_upper.clone(),
    );
    let options = SqpOptions {
        primal_tolerance: 1e-13,
        stationarity_tolerance: 1e-13,
        ..quiet(HessianMode::Exact)
    };
    let r = Sqp::new(structure, options)
        .unwrap()
        .solve(&mut nlp, &p.x0)
        .unwrap();
    assert_eq!(r.status, SqpStatus::Converged, "{}", r.message);
    let e: Vec<f64> = r
        .history
        .iter()
        .map(|h| h.constraint_violation.max(h.stationarity))
        .collect();
    println!("KKT errors: {e:?}");
    let tail: Vec<(f64, f64)> = e
        .windows(2)
        .map(|w| (w[0], w[1]))
        .filter(|(a, _)| *a < 1e-2 && *a > 1e-12)
        .collect();
    assert!(
        tail.len() >= 2,
        "too few iterations in the local phase: {e:?}"
    );
    for (a, b) in &tail {
        println!(
            "e_k = {a:.3e}, e_k+1 = {b:.3e}, e_k+1 / e_k^2 = {:.3e}",
            b / (a * a)
        );
        assert!(*b <= 10.0 * a * a, "not quadratic: {a:.3e} -> {b:.3e}");
    }
    // full steps in the local phase
    assert!(r
        .history
        .iter()
        .rev()
        .take(tail.len())
        .all(|h| h.step_length == 1.0));
}

/// min x1 + x2 s.t. x1^2 + x2^2 <= 2, x2 >= -0.5: x* = (-sqrt 1.75, -0.5); from
/// grad f + lambda grad c + nu = 0: lambda = 1 / (2 sqrt 1.75) > 0 (upper bound of c
/// active) and nu_2 = lambda - 1 < 0 (lower bound of x2 active).
fn disc<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    (x[0] + x[1], vec![x[0].powi(2) + x[1].powi(2)])
}

#[test]
fn multipliers_follow_the_documented_sign_convention() {
    for mode in [HessianMode::Exact, HessianMode::Bfgs] {
        let mut nlp = DenseAdNlp::new(2, 1, disc::<HyperDual64>);
        let structure = nlp.structure(
            vec![f64::NEG_INFINITY, -0.5],
            vec![f64::INFINITY; 2],
            vec![f64::NEG_INFINITY],
            vec![2.0],
        );
        let r = Sqp::new(structure, quiet(mode))
            .unwrap()
            .solve(&mut nlp, &[0.0, 0.0])
            .unwrap();
        assert_eq!(r.status, SqpStatus::Converged, "{}", r.message);
        let s = 1.75f64.sqrt();
        assert!(
            (r.x[0] + s).abs() < 1e-8 && (r.x[1] + 0.5).abs() < 1e-8,
            "{:?}",
            r.x
        );
        let lambda = 1.0 / (2.0 * s);
        assert!(
            (r.constraint_multipliers[0] - lambda).abs() < 1e-7,
            "{:?}",
            r.constraint_multipliers
        );
        assert!(r.bound_multipliers[0].abs() < 1e-7);
        assert!(
            (r.bound_multipliers[1] - (lambda - 1.0)).abs() < 1e-7,
            "{:?}",
            r.bound_multipliers
        );
    }
}

#[test]
fn bad_input_names_the_field() {
    let mut s = NlpStructure::unconstrained(2);
    s.variable_lower[1] = f64::NAN;
    let e = Sqp::new(s, SqpOptions::default()).unwrap_err();
    assert_eq!(e.field, "variable_lower[1]");
    let mut s = NlpStructure::unconstrained(2);
    s.variable_lower[0] = 3.0;
    s.variable_upper[0] = 1.0;
    assert_eq!(
        Sqp::new(s, SqpOptions::default()).unwrap_err().field,
        "variable_lower[0]"
    );
    let mut s = NlpStructure::unconstrained(2);
    s.hessian_pattern = vec![(1, 0)];
    let e = Sqp::new(s, SqpOptions::default()).unwrap_err();
    assert!(e.message.contains("lower triangle"), "{e}");
    let mut s = NlpStructure::unconstrained(3);
    s.variable_blocks = vec![0..1, 2..3];
    assert_eq!(
        Sqp::new(s, SqpOptions::default()).unwrap_err().field,
        "variable_blocks[1]"
    );
    let options = SqpOptions {
        backtracking_factor: 1.5,
        ..SqpOptions::default()
    };
    assert_eq!(
        Sqp::new(NlpStructure::unconstrained(1), options)
            .unwrap_err()
            .field,
        "options.backtracking_factor"
    );
    let mut nlp = DenseAdNlp::new(2, 0, disc::<HyperDual64>);
    let mut sqp = Sqp::new(NlpStructure::unconstrained(2), SqpOptions::default()).unwrap();
    assert_eq!(sqp.solve(&mut nlp, &[0.0]).unwrap_err().field, "x0");
}

#[test]
fn log_goes_to_the_sink_and_results_are_deterministic() {
    let p = hock_schittkowski_problems()
        .into_iter()
        .find(|p| p.name == "HS71")
        .unwrap();
    let run = |verbosity: u8| {
        let mut nlp = DenseAdNlp::new(p.n, p.c_lower.len(), p.functions);
        let structure = nlp.structure(
            p.x_lower.clone(),
            p.x_upper.clone(),
            p.c_lower.clone(),
            p.c_upper.clone(),
        );
        let options = SqpOptions {
            verbosity,
            ..SqpOptions::default()
        };
        let mut log = Vec::new();
        let r = Sqp::new(structure, options)
            .unwrap()
            .solve_with_log(&mut nlp, &p.x0, &mut log)
            .unwrap();
        (r, String::from_utf8(log).unwrap())
    };
    let (a, log) = run(1);
    let (b, silent) = run(0);
    assert!(silent.is_empty());
    // the preamble: the NLP's size (HS71: 4 variables, 2 constraints, 1 equality) and the
    // tolerances, then the column header
    assert!(
        log.starts_with("NLP: 4 variables, 2 constraints (1 equalities)"),
        "{log}"
    );
    assert!(
        log.contains("tolerances: constraint violation 1.0e-08"),
        "{log}"
    );
    assert!(log.contains("\niter         objective    inf_pr"), "{log}");
    assert_eq!(
        log.lines()
            .filter(|l| l.trim_start().starts_with(char::is_numeric))
            .count(),
        a.history.len()
    );
    assert!(log.contains("SQP status: Converged"));
    assert_eq!(a.x, b.x, "same input, same output bit for bit");
    assert_eq!(a.constraint_multipliers, b.constraint_multipliers);
    assert_eq!(a.history, b.history);
}

/// min (x0 - 3)^2 s.t. x0^2 = 1 and 0.01 x0 <= 0.02 (a linear row, scaled so that relaxing it
/// is cheap in the l1 penalty). From x0 = 0.1 the linearization of x0^2 = 1 wants
/// x0 = 5.05, beyond the linear row: the QP is inconsistent and the elastic QP runs.
fn hard_row_problem<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    ((x[0] - 3.0).powi(2), vec![x[0].powi(2), x[0] * 0.01])
}

#[test]
fn hard_rows_hold_at_every_trial_point_of_elastic_steps() {
    for hard in [false, true] {
        let mut nlp = Failing {
            inner: DenseAdNlp::new(1, 2, hard_row_problem::<HyperDual64>),
            gradient_calls_before_nan: None,
            objective_nan: false,
            gradient_calls: 0,
            last_gradient_x: Vec::new(),
            largest_x0: f64::NEG_INFINITY,
        };
        let mut structure = nlp.inner.structure(
            vec![f64::NEG_INFINITY],
            vec![f64::INFINITY],
            vec![1.0, f64::NEG_INFINITY],
            vec![1.0, 0.02],
        );
        if hard {
            structure.hard_rows = vec![1];
        }
        let r = Sqp::new(structure, quiet(HessianMode::Exact))
            .unwrap()
            .solve(&mut nlp, &[0.1])
            .unwrap();
        assert_eq!(r.status, SqpStatus::Converged, "hard {hard}: {}", r.message);
        assert!((r.x[0] - 1.0).abs() < 1e-8, "hard {hard}: x = {:?}", r.x);
        if hard {
            assert!(
                nlp.largest_x0 <= 2.0 + 1e-12,
                "x0 reached {}",
                nlp.largest_x0
            );
        } else {
            // the relaxed row lets the first elastic step past x0 = 2
            assert!(nlp.largest_x0 > 2.0, "x0 stayed below {}", nlp.largest_x0);
        }
    }
    // a hard row must be a constraint
    let nlp = DenseAdNlp::new(1, 2, hard_row_problem::<HyperDual64>);
    let mut structure = nlp.structure(vec![-1.0], vec![1.0], vec![1.0, -1.0], vec![1.0, 1.0]);
    structure.hard_rows = vec![2];
    let e = Sqp::new(structure, quiet(HessianMode::Exact))
        .err()
        .unwrap();
    assert!(e.to_string().contains("hard_rows[0]"), "{e}");
}
