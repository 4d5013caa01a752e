//! Hock-Schittkowski problems (statements, starting points and published optima with
//! their sources in tests/common/hs_problems.rs), solved with the exact Hessian and
//! with dense damped BFGS from the standard starting points.

mod common;

use ascent_sqp::{
    Globalization, HessianMode, InertiaCorrection, InitialMultipliers, Sqp, SqpOptions, SqpResult,
    SqpStatus,
};
use common::hs_problems::{hock_schittkowski_problems, HsProblem};
use common::DenseAdNlp;

/// Relative tolerance on f* and x* (absolute below magnitude 1).
const TOLERANCE: f64 = 1e-6;

/// Problem `p` as an NLP and its solver with `options`.
fn nlp_and_solver(p: &HsProblem, options: SqpOptions) -> (DenseAdNlp, Sqp) {
    let nlp = DenseAdNlp::new(p.n, p.c_lower.len(), p.functions);
    let structure = nlp.structure(
        p.x_lower.clone(),
        p.x_upper.clone(),
        p.c_lower.clone(),
        p.c_upper.clone(),
    );
    let sqp = Sqp::new(structure, options).expect("valid problem");
    (nlp, sqp)
}

fn solve(p: &HsProblem, options: &SqpOptions) -> SqpResult {
    let log_this = std::env::var("HS_LOG").is_ok_and(|v| v == p.name);
    let options = SqpOptions {
        verbosity: if log_this { 2 } else { 0 },
        ..options.clone()
    };
    let (mut nlp, mut sqp) = nlp_and_solver(p, options);
    if log_this {
        sqp.solve_with_log(&mut nlp, &p.x0, &mut std::io::stdout())
            .expect("valid start")
    } else {
        sqp.solve(&mut nlp, &p.x0).expect("valid start")
    }
}

/// Largest relative error of x against x* (absolute for |x*| < 1).
fn x_error(p: &HsProblem, x: &[f64]) -> f64 {
    distance(p, x, &p.x_star)
}

/// Largest relative component error of `x` against `reference`. HS78 and HS81 are
/// unchanged when x4 and x5 both change sign (their objectives and constraints see x4 only
/// in x4 x5, x4^2 and the product x1 x2 x3 x4 x5), so either image of the published x*
/// is a solution.
fn distance(p: &HsProblem, x: &[f64], reference: &[f64]) -> f64 {
    let error = |r: &[f64]| {
        x.iter()
            .zip(r)
            .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
            .fold(0.0, f64::max)
    };
    let mut best = error(reference);
    if p.name == "HS78" || p.name == "HS81" {
        let mut image = reference.to_vec();
        image[3] = -image[3];
        image[4] = -image[4];
        best = best.min(error(&image));
    }
    best
}

fn f_error(p: &HsProblem, f: f64) -> f64 {
    (f - p.f_star).abs() / p.f_star.abs().max(1.0)
}

/// Degenerate problems (HS26, HS46): f* = 0 with a zero-curvature direction at x*, the
/// highest power of a term of f being 4 (HS26: (x2 - x3)^4) and 6 (HS46: (x5 - 1)^6), so a
/// point with objective f can be f^(1/4) or f^(1/6) from x* in that direction (and, through
/// the constraints, in the others). They must reach Converged with f within 1e-6 and x within
/// ten times that bound of x*.
fn degenerate_x_tolerance(p: &HsProblem, f: f64) -> f64 {
    let power = match p.name {
        "HS26" => 4.0,
        "HS46" => 6.0,
        other => panic!("{other} is not one of the degenerate problems"),
    };
    10.0 * f.abs().max(1e-16).powf(1.0 / power)
}

fn run_set(mode: HessianMode) -> Vec<(String, SqpResult)> {
    run_set_with(&SqpOptions {
        hessian_mode: mode,
        ..SqpOptions::default()
    })
}

fn run_set_with(options: &SqpOptions) -> Vec<(String, SqpResult)> {
    let mode = options.hessian_mode;
    let mut failures = Vec::new();
    let mut results = Vec::new();
    for p in hock_schittkowski_problems() {
        let r = solve(&p, options);
        let (ef, ex) = (f_error(&p, r.objective), x_error(&p, &r.x));
        println!(
            "{mode:?} {:5} {:?} {:4} {:.10e} {:.1e} {:.1e}",
            p.name, r.status, r.iterations, r.objective, ef, ex
        );
        if std::env::var("HS_VERBOSE").is_ok() {
            println!("   x = {:?}\n   kkt = {:?}", r.x, r.kkt);
        }
        let ok = if p.degenerate {
            r.status == SqpStatus::Converged
                && ef <= TOLERANCE
                && ex <= degenerate_x_tolerance(&p, r.objective)
        } else {
            let e1981 = p
                .x_star_1981
                .as_ref()
                .map_or(0.0, |x1981| distance(&p, &r.x, x1981));
            r.status == SqpStatus::Converged && ef <= TOLERANCE && ex <= TOLERANCE && e1981 <= 3e-6
        };
        if !ok {
            failures.push(format!(
                "{} ({:?}, f err {ef:.1e}, x err {ex:.1e}: {})",
                p.name, r.status, r.message
            ));
        }
        results.push((p.name.to_string(), r));
    }
    assert!(failures.is_empty(), "{mode:?}: {failures:#?}");
    results
}

#[test]
fn hock_schittkowski_exact_hessian() {
    let results = run_set(HessianMode::Exact);
    assert!(results.len() >= 15);
}

/// The filter line search (instead of the default l1 merit search) reaches the same
/// published optima.
#[test]
fn hock_schittkowski_filter_line_search() {
    let results = run_set_with(&SqpOptions {
        globalization: Globalization::FilterLineSearch,
        ..SqpOptions::default()
    });
    assert!(results.len() >= 15);
}

/// The non-monotone merit line search (memory 4) reaches the same published optima.
#[test]
fn hock_schittkowski_nonmonotone_line_search() {
    let results = run_set_with(&SqpOptions {
        globalization: Globalization::MeritLineSearch,
        nonmonotone_memory: 4,
        ..SqpOptions::default()
    });
    assert!(results.len() >= 15);
}

/// QP tolerances no interior-point method reaches (1e-30): every Clarabel solve stops early
/// and is solved again at the relaxed tolerances (1e-9, then 1e-6); the published optima are
/// still reached. Without the retries every solve ends with QpFailed.
#[test]
fn hock_schittkowski_with_relaxed_qp_retries() {
    let results = run_set_with(&SqpOptions {
        qp_tol_gap_abs: 1e-30,
        qp_tol_gap_rel: 1e-30,
        qp_tol_feas: 1e-30,
        ..SqpOptions::default()
    });
    assert!(results.len() >= 15);
}

/// Without Clarabel's iterative refinement the published optima are reached, and with
/// unreachable QP tolerances (1e-30) every solve goes down the whole retry ladder (with
/// refinement, then 1e-9, then 1e-6) and still reaches them.
#[test]
fn hock_schittkowski_without_qp_refinement() {
    for tol in [1e-12, 1e-30] {
        let results = run_set_with(&SqpOptions {
            qp_iterative_refinement: false,
            qp_tol_gap_abs: tol,
            qp_tol_gap_rel: tol,
            qp_tol_feas: tol,
            ..SqpOptions::default()
        });
        assert!(results.len() >= 15);
    }
}

/// With every QP solved by Clarabel's interior-point method (no active-set prediction) the
/// published optima are reached too, and with the prediction on they are reached in no more
/// iterations on any problem (the predicted QP solutions are the same QP solutions, to the
/// QP tolerances; measured: the same counts on all 19). The exact-Hessian try on the
/// prediction is off in both: it changes the QPs (next test).
#[test]
fn hock_schittkowski_without_active_set_prediction() {
    let off = run_set_with(&SqpOptions {
        qp_active_set_prediction: false,
        exact_hessian_on_prediction: false,
        ..SqpOptions::default()
    });
    // the least-squares estimate needs the prediction's factorization (without it the
    // identity-QP estimate is used): the same estimate on both sides
    let on = run_set_with(&SqpOptions {
        exact_hessian_on_prediction: false,
        initial_multipliers: InitialMultipliers::IdentityQp,
        ..SqpOptions::default()
    });
    assert!(off.len() >= 15);
    assert_eq!(on.len(), off.len());
    let predicted: usize = on
        .iter()
        .map(|(_, r)| r.history.iter().filter(|h| h.predicted_active_set).count())
        .sum();
    assert!(predicted > 0, "no QP was solved on a predicted active set");
    for ((name, a), (_, b)) in on.iter().zip(&off) {
        assert!(
            a.iterations <= b.iterations,
            "{name}: {} iterations with prediction, {} without",
            a.iterations,
            b.iterations
        );
    }
}

/// The step's QP with the Lagrangian Hessian itself on the predicted active set (default on)
/// keeps every published optimum and is taken on some problems. With its limited reach, the
/// merit line search and the identity-QP estimate (where it was measured over the 19: 145
/// iterations with it, 147 without) it takes no more iterations in all; on the defaults
/// (filter, full correction, least-squares estimate) 150 with it, 149 without.
#[test]
fn hock_schittkowski_with_the_lagrangian_hessian_on_the_prediction() {
    let limited = SqpOptions {
        globalization: Globalization::MeritLineSearch,
        inertia_correction: InertiaCorrection::Limited,
        initial_multipliers: InitialMultipliers::IdentityQp,
        ..SqpOptions::default()
    };
    let without = run_set_with(&SqpOptions {
        exact_hessian_on_prediction: false,
        ..limited.clone()
    });
    let with = run_set_with(&limited);
    run_set_with(&SqpOptions::default());
    assert_eq!(with.len(), without.len());
    let taken: usize = with
        .iter()
        .map(|(_, r)| r.history.iter().filter(|h| h.lagrangian_hessian).count())
        .sum();
    assert!(taken > 0, "no step used the Lagrangian Hessian");
    let total = |set: &[(String, SqpResult)]| set.iter().map(|(_, r)| r.iterations).sum::<usize>();
    assert!(
        total(&with) <= total(&without),
        "{} iterations with the Lagrangian Hessian, {} without",
        total(&with),
        total(&without)
    );
}

/// The l1 merit penalty never decreases along a solve (it used to be divided by 10 when far
/// above the required value, which let HS27 with BFGS take 40 iterations instead of 27).
#[test]
fn merit_penalty_never_decreases() {
    for mode in [HessianMode::Exact, HessianMode::Bfgs] {
        for (name, r) in run_set(mode) {
            let penalties: Vec<f64> = r
                .history
                .iter()
                .skip(1)
                .map(|h| h.penalty)
                .filter(|p| p.is_finite())
                .collect();
            for w in penalties.windows(2) {
                assert!(
                    w[1] >= w[0],
                    "{name} ({mode:?}): penalty {} -> {}",
                    w[0],
                    w[1]
                );
            }
        }
    }
}

#[test]
fn hock_schittkowski_bfgs() {
    let results = run_set(HessianMode::Bfgs);
    assert!(results.len() >= 15);
}

/// Block-diagonal BFGS on problems whose Lagrangian Hessian is block-diagonal in the
/// given variable blocks (HS6, HS21, HS42 separable; HS48 with blocks {x1}, {x2, x3},
/// {x4, x5}): each block's BFGS matrix can learn the exact curvature.
#[test]
fn block_bfgs_on_block_separable_problems() {
    let cases: [(&str, Vec<std::ops::Range<usize>>); 4] = [
        ("HS6", vec![0..1, 1..2]),
        ("HS21", vec![0..1, 1..2]),
        ("HS42", vec![0..1, 1..2, 2..3, 3..4]),
        ("HS48", vec![0..1, 1..3, 3..5]),
    ];
    let problems = hock_schittkowski_problems();
    for (name, blocks) in cases {
        let p = problems.iter().find(|p| p.name == name).unwrap();
        let mut nlp = DenseAdNlp::new(p.n, p.c_lower.len(), p.functions);
        let mut structure = nlp.structure(
            p.x_lower.clone(),
            p.x_upper.clone(),
            p.c_lower.clone(),
            p.c_upper.clone(),
        );
        structure.variable_blocks = blocks;
        let options = SqpOptions {
            hessian_mode: HessianMode::BlockBfgs,
            verbosity: 0,
            ..SqpOptions::default()
        };
        let r = Sqp::new(structure, options)
            .unwrap()
            .solve(&mut nlp, &p.x0)
            .unwrap();
        println!("BlockBfgs {name} {:?} {}", r.status, r.iterations);
        assert_eq!(r.status, SqpStatus::Converged, "{}: {}", p.name, r.message);
        assert!(
            f_error(p, r.objective) <= TOLERANCE && x_error(p, &r.x) <= TOLERANCE,
            "{}",
            p.name
        );
    }
}

/// IPOPT's least-squares initial multipliers (`initial_multipliers = LeastSquares`) in place
/// of the identity-Hessian QP's reach every published optimum as well.
#[test]
fn hock_schittkowski_with_least_squares_initial_multipliers() {
    let results = run_set_with(&SqpOptions {
        initial_multipliers: InitialMultipliers::LeastSquares,
        ..SqpOptions::default()
    });
    assert!(results.len() >= 15);
    let total: usize = results.iter().map(|(_, r)| r.iterations).sum();
    println!("least-squares initial multipliers: {total} iterations");
}

/// IPOPT's inertia correction everywhere (`inertia_correction = Full`) with the filter line
/// search and least-squares multipliers, the combination the orbit-raising file uses,
/// reaches every published optimum as well.
#[test]
fn hock_schittkowski_with_the_full_inertia_correction() {
    let results = run_set_with(&SqpOptions {
        inertia_correction: InertiaCorrection::Full,
        globalization: Globalization::FilterLineSearch,
        initial_multipliers: InitialMultipliers::LeastSquares,
        ..SqpOptions::default()
    });
    assert!(results.len() >= 15);
    let total: usize = results.iter().map(|(_, r)| r.iterations).sum();
    println!("full inertia correction: {total} iterations");
}

/// HS39 from x0 = (2, 2, 2, 2) on the defaults: the least-squares estimate weights the
/// constraints' curvature so that the filter accepts only steps of 2e-3 to 1e-1, and with
/// the multipliers following the step length the estimate hardly changes (87 iterations).
/// The stall rule gives the multipliers the QP's whole after three such steps: the log
/// says so and the solve reaches the published optimum in 18.
#[test]
fn a_stalled_line_search_resets_the_multipliers() {
    let problems = hock_schittkowski_problems();
    let p = problems.iter().find(|p| p.name == "HS39").unwrap();
    let (mut nlp, mut sqp) = nlp_and_solver(p, SqpOptions::default());
    let mut log = Vec::new();
    let r = sqp.solve_with_log(&mut nlp, &p.x0, &mut log).unwrap();
    let log = String::from_utf8(log).unwrap();
    assert_eq!(r.status, SqpStatus::Converged);
    assert!(f_error(p, r.objective) <= TOLERANCE && x_error(p, &r.x) <= TOLERANCE);
    assert!(log.contains("stall: 3 steps shorter than 0.1"), "{log}");
    assert_eq!(r.iterations, 18, "{log}");
}

/// The full correction acts on the Lagrangian Hessian's try: with the try switched off it
/// has no effect, and the solves equal the limited correction's bit for bit.
#[test]
fn full_inertia_correction_without_the_lagrangian_hessian_try_changes_nothing() {
    let off = |inertia_correction| {
        run_set_with(&SqpOptions {
            inertia_correction,
            exact_hessian_on_prediction: false,
            ..SqpOptions::default()
        })
    };
    let full = off(InertiaCorrection::Full);
    let limited = off(InertiaCorrection::Limited);
    assert_eq!(full.len(), limited.len());
    for ((name, a), (_, b)) in full.iter().zip(&limited) {
        assert_eq!(a.x, b.x, "{name}");
        assert_eq!(a.history, b.history, "{name}");
    }
}

/// The least-squares estimate needs the active-set solver's factorization; without it the
/// identity-QP estimate is used, so the solves equal that estimate's bit for bit (and reach
/// the published optima, which run_set_with asserts).
#[test]
fn least_squares_initial_multipliers_fall_back_without_the_active_set_solver() {
    let without = |initial_multipliers| {
        run_set_with(&SqpOptions {
            initial_multipliers,
            qp_active_set_prediction: false,
            exact_hessian_on_prediction: false,
            ..SqpOptions::default()
        })
    };
    let least_squares = without(InitialMultipliers::LeastSquares);
    let identity = without(InitialMultipliers::IdentityQp);
    assert_eq!(least_squares.len(), identity.len());
    for ((name, a), (_, b)) in least_squares.iter().zip(&identity) {
        assert_eq!(a.x, b.x, "{name}");
        assert_eq!(a.history, b.history, "{name}");
    }
}

/// The first QP of a solve with the identity-QP initial multipliers, as the verbosity-2 log
/// reports it.
fn first_qp_line(p: &HsProblem) -> (SqpResult, String) {
    let options = SqpOptions {
        verbosity: 2,
        initial_multipliers: InitialMultipliers::IdentityQp,
        ..SqpOptions::default()
    };
    let (mut nlp, mut sqp) = nlp_and_solver(p, options);
    let mut log = Vec::new();
    let r = sqp
        .solve_with_log(&mut nlp, &p.x0, &mut log)
        .expect("valid start");
    let log = String::from_utf8(log).unwrap();
    let line = log
        .lines()
        .find(|l| l.trim_start().starts_with("QP "))
        .unwrap_or_default()
        .to_string();
    (r, line)
}

/// With only equality constraints and no finite bounds, the identity-Hessian QP of the
/// initial multipliers is one KKT system: it is solved by one factorization, not by
/// Clarabel's iterations, and every such problem still reaches its published optimum. A
/// problem with inequality rows (HS71) still sends that QP to Clarabel.
#[test]
fn equality_constrained_initial_multipliers_take_one_factorization() {
    let problems = hock_schittkowski_problems();
    let equality_only: Vec<&HsProblem> = problems
        .iter()
        .filter(|p| {
            !p.c_lower.is_empty()
                && p.c_lower == p.c_upper
                && p.x_lower.iter().all(|v| v.is_infinite())
                && p.x_upper.iter().all(|v| v.is_infinite())
        })
        .collect();
    assert!(equality_only.len() >= 8, "{}", equality_only.len());
    for p in equality_only {
        let (r, line) = first_qp_line(p);
        assert!(
            line.contains("solved on the predicted active set in 0 iterations"),
            "{}: {line}",
            p.name
        );
        assert!(
            f_error(p, r.objective) <= TOLERANCE,
            "{}: {} against {}",
            p.name,
            r.objective,
            p.f_star
        );
    }
    let hs71 = problems.iter().find(|p| p.name == "HS71").unwrap();
    let (r, line) = first_qp_line(hs71);
    assert!(
        line.contains("QP Plain: solved in ") && !line.contains("predicted"),
        "{line}"
    );
    assert!(f_error(hs71, r.objective) <= TOLERANCE);
}

/// Restarted at its optimum with its own multipliers (`Sqp::with_initial_multipliers`), every
/// non-degenerate problem is converged at iteration 0; from the standard starting points,
/// the optimum's multipliers in place of the least-squares estimate (the first exact
/// Hessian is then the optimum's Lagrangian curvature) take fewer iterations over the set.
/// Multipliers of the wrong length are refused naming them.
#[test]
fn given_multipliers_are_the_starting_multipliers() {
    let options = SqpOptions {
        verbosity: 0,
        ..SqpOptions::default()
    };
    let (mut warm_total, mut cold_total) = (0, 0);
    for p in hock_schittkowski_problems()
        .into_iter()
        .filter(|p| !p.degenerate)
    {
        let r = solve(&p, &options);
        assert_eq!(r.status, SqpStatus::Converged, "{}", p.name);
        let given = |sqp: Sqp| {
            sqp.with_initial_multipliers(
                r.constraint_multipliers.clone(),
                r.bound_multipliers.clone(),
            )
        };
        let (mut nlp, sqp) = nlp_and_solver(&p, options.clone());
        let restart = given(sqp).solve(&mut nlp, &r.x).unwrap();
        assert_eq!(restart.status, SqpStatus::Converged, "{}", p.name);
        assert_eq!(restart.iterations, 0, "{}: {}", p.name, restart.message);
        let (mut nlp, sqp) = nlp_and_solver(&p, options.clone());
        let warm = given(sqp).solve(&mut nlp, &p.x0).unwrap();
        assert_eq!(warm.status, SqpStatus::Converged, "{}", p.name);
        assert!(f_error(&p, warm.objective) <= TOLERANCE, "{}", p.name);
        warm_total += warm.iterations;
        cold_total += r.iterations;
    }
    assert!(
        warm_total < cold_total,
        "{warm_total} against {cold_total} iterations"
    );
    let p = &hock_schittkowski_problems()[0];
    let (mut nlp, sqp) = nlp_and_solver(p, options.clone());
    let e = sqp
        .with_initial_multipliers(vec![0.0; p.c_lower.len() + 1], vec![0.0; p.n])
        .solve(&mut nlp, &p.x0)
        .unwrap_err();
    assert_eq!(e.field, "initial multipliers");
}
