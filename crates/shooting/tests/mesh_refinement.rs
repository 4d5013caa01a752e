//! Mesh refinement against analytic optima, and the error estimate's convergence orders.
//!
//! - Brachistochrone (x' = v sin u, y' = v cos u, v' = g cos u, from rest to x = 1, min tf):
//!   tf* = sqrt(pi / g) (validation/reference/benchmark-optima.md).
//! - Bryson-Denham (x' = v, v' = u, x(0) = x(1) = 0, v(0) = 1, v(1) = -1, x <= 1/9,
//!   min 1/2 integral u^2): J* = 4 / (9 L) = 4 (Bryson & Ho 1975, sec. 3.11), with a boundary
//!   arc on [1/3, 2/3] that piecewise-constant controls overshoot between nodes.

use ascent_ode::{RhsError, Scalar};
use ascent_shooting::{
    solve, Bounds, FinalTime, InitialGuess, MeshRefinement, OcpBounds, OcpModel, OcpSolution,
    OptimalControlProblem, Scaling, SolveOptions, Transcription, TranscriptionOptions,
};

use ascent_sqp::SqpStatus;

mod common;
use common::{
    brachistochrone_guess, brachistochrone_problem, bryson_denham_guess, bryson_denham_problem, G,
};

fn brachistochrone() -> (OptimalControlProblem<common::Brachistochrone>, InitialGuess) {
    (brachistochrone_problem(), brachistochrone_guess())
}

/// Bryson-Denham with the state scaled to the bound (0.1) and the control and objective to
/// their magnitudes (5, 4).
fn bryson_denham() -> (OptimalControlProblem<common::BrysonDenham>, InitialGuess) {
    let mut problem = bryson_denham_problem();
    problem.scaling.state = vec![0.1, 1.0];
    problem.scaling.control = vec![5.0];
    problem.scaling.objective = 4.0;
    (problem, bryson_denham_guess())
}

fn options(intervals: usize, tolerance: Option<f64>) -> SolveOptions {
    SolveOptions {
        transcription: TranscriptionOptions {
            intervals,
            ..Default::default()
        },
        refinement: tolerance.map(MeshRefinement::to_tolerance),
        ..Default::default()
    }
}

fn largest(s: &OcpSolution, f: fn(&ascent_shooting::IntervalError) -> f64) -> f64 {
    s.interval_errors.iter().map(f).fold(0.0, f64::max)
}

/// The control-representation estimate of piecewise-constant controls is O(h^2): halving
/// every interval of the brachistochrone's optimum divides it by 4.
#[test]
fn control_error_estimate_falls_with_the_square_of_the_interval() {
    let (problem, guess) = brachistochrone();
    let coarse = solve(&problem, &guess, &options(20, None), None).unwrap();
    let fine = solve(&problem, &guess, &options(40, None), None).unwrap();
    assert!(coarse.status == SqpStatus::Converged && fine.status == SqpStatus::Converged);
    let ratio = largest(&coarse, |e| e.control) / largest(&fine, |e| e.control);
    let order = ratio.log2();
    assert!(
        (order - 2.0).abs() < 0.2,
        "observed order {order} (ratio {ratio})"
    );
}

/// A nonlinear ODE x' = -x^2 + u with one RK4 step per interval: the integration estimate is
/// RK4's local error, O(h^5).
#[test]
fn integration_error_estimate_has_the_local_order_of_rk4() {
    struct Quadratic;
    impl OcpModel for Quadratic {
        fn state_dim(&self) -> usize {
            1
        }
        fn control_dim(&self) -> usize {
            1
        }
        fn dynamics<D: Scalar>(
            &self,
            _t: D,
            x: &[D],
            u: &[D],
            _p: &[D],
            dx: &mut [D],
        ) -> Result<(), RhsError> {
            dx[0] = -(x[0] * x[0]) + u[0];
            Ok(())
        }
    }
    let mut errors = Vec::new();
    for n in [40, 80] {
        let t = Transcription::new(
            &Quadratic,
            OcpBounds {
                initial_state: Bounds::fixed(&[2.0]),
                final_state: Bounds::free(1),
                state: Bounds::free(1),
                control: Bounds::free(1),
                path: Bounds::free(0),
                boundary: Bounds::free(0),
                parameter: Bounds::free(0),
            },
            FinalTime::Fixed(1.0),
            Scaling {
                state: vec![1.0],
                control: vec![1.0],
                time: 1.0,
                objective: 1.0,
                path: vec![],
                boundary: vec![],
                parameter: vec![],
            },
            TranscriptionOptions {
                intervals: n,
                integrator: ascent_ode::Method::Rk4 { steps: 1 },
                ..Default::default()
            },
        )
        .unwrap();
        let nodes = t
            .guess_nodes(&InitialGuess::Simulation {
                initial: vec![2.0],
                control: vec![0.5],
                parameters: vec![],
            })
            .unwrap();
        // the first interval, where the solution curves most
        errors.push(t.interval_errors(&nodes)[0].integration);
    }
    let order = (errors[0] / errors[1]).log2();
    assert!(
        (order - 5.0).abs() < 0.25,
        "observed order {order} ({errors:?})"
    );
}

/// From 20 intervals to every interval within 1e-5: the analytic optimum to 5e-6 relative
/// (the uniform grid: 2.6e-4), each later mesh warm-started (a few SQP iterations each).
#[test]
fn refinement_reaches_the_analytic_brachistochrone_time() {
    let (problem, guess) = brachistochrone();
    let tolerance = 1e-5;
    let s = solve(&problem, &guess, &options(20, Some(tolerance)), None).unwrap();
    let r = s.refinement.as_ref().expect("a refinement outcome");
    assert!(r.tolerance_met, "{}", r.message);
    assert!(s.interval_errors.iter().all(|e| e.max() <= tolerance));
    let exact = (std::f64::consts::PI / G).sqrt();
    let relative = (s.final_time - exact).abs() / exact;
    assert!(
        relative < 5e-6,
        "tf {} against {exact}: {relative:e}",
        s.final_time
    );
    let uniform = solve(&problem, &guess, &options(20, None), None).unwrap();
    assert!((uniform.final_time - exact).abs() / exact > 10.0 * relative);
    assert!(r.meshes.len() >= 2);
    assert_eq!(r.meshes[0].intervals, 20);
    assert_eq!(r.meshes.last().unwrap().intervals, s.interval_errors.len());
    for m in &r.meshes[1..] {
        assert!(
            m.iterations <= 5,
            "warm-started mesh took {} iterations",
            m.iterations
        );
    }
    let total: f64 = s.grid.iter().sum();
    assert!((total - 1.0).abs() < 1e-12);
}

/// The state bound x <= 1/9 of Bryson-Denham, enforced at the nodes only, is exceeded between
/// them at N = 20; refinement splits those intervals until the violation sampled between nodes
/// is within the tolerance, and the objective reaches 4 to 1e-5.
#[test]
fn refinement_meets_a_state_bound_between_nodes() {
    let (problem, guess) = bryson_denham();
    let tolerance = 1e-5;
    let uniform = solve(&problem, &guess, &options(20, None), None).unwrap();
    assert!(
        largest(&uniform, |e| e.path) > 10.0 * tolerance,
        "the uniform grid should overshoot the bound between nodes"
    );
    let s = solve(&problem, &guess, &options(20, Some(tolerance)), None).unwrap();
    let r = s.refinement.as_ref().unwrap();
    assert!(r.tolerance_met, "{}", r.message);
    assert!(largest(&s, |e| e.path) <= tolerance);
    assert!(
        (s.objective - 4.0).abs() / 4.0 < 1e-5,
        "objective {}",
        s.objective
    );
}

/// Refinement stops at its limits and says so; the solution of the last mesh is kept.
#[test]
fn refinement_reports_the_limit_that_stopped_it() {
    let (problem, guess) = brachistochrone();
    let mut o = options(20, Some(1e-12));
    o.refinement.as_mut().unwrap().max_meshes = 2;
    let s = solve(&problem, &guess, &o, None).unwrap();
    let r = s.refinement.as_ref().unwrap();
    assert!(!r.tolerance_met);
    assert_eq!(r.meshes.len(), 2);
    assert!(r.message.contains("max_meshes = 2"), "{}", r.message);
    assert_eq!(s.status, SqpStatus::Converged);

    let mut o = options(20, Some(1e-12));
    o.refinement.as_mut().unwrap().max_intervals = 60;
    let s = solve(&problem, &guess, &o, None).unwrap();
    let r = s.refinement.as_ref().unwrap();
    assert!(!r.tolerance_met);
    assert!(r.meshes.iter().all(|m| m.intervals <= 60));
    assert!(r.message.contains("max_intervals = 60"), "{}", r.message);
}

/// A given non-uniform grid is the grid of the solution, and bad grids name their field.
#[test]
fn a_given_grid_is_used_and_checked() {
    let (problem, guess) = brachistochrone();
    let mut o = options(4, None);
    o.transcription.grid = vec![0.1, 0.2, 0.3, 0.4];
    let s = solve(&problem, &guess, &o, None).unwrap();
    let expected = [0.0, 0.1, 0.3, 0.6, 1.0];
    for (t, e) in s.node_times.iter().zip(expected) {
        assert!((t / s.final_time - e).abs() < 1e-12);
    }
    for (grid, field) in [
        (vec![0.5, 0.5], "transcription.grid"),
        (vec![0.5, 0.5, 0.5, -0.5], "transcription.grid[3]"),
        (vec![0.25, 0.25, 0.25, 0.3], "transcription.grid"),
    ] {
        o.transcription.grid = grid;
        let e = solve(&problem, &guess, &o, None).unwrap_err();
        assert_eq!(e.field, field, "{e}");
    }
}
