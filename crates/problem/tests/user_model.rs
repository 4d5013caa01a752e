//! Compiled user models against hand-written Rust: values, exact derivatives (dual numbers
//! vs finite differences), objective translation, result round trip.

use std::path::Path;

use ascent_ode::{RhsError, Scalar};
use ascent_problem::{
    compile_problem, parse_problem_file, write_result, CompiledProblem, ResultFile, Sense,
};
use ascent_shooting::{solve, InitialGuess, OcpModel};
use num_dual::{first_derivative, second_partial_derivative, Dual64, HyperDual64};

fn compiled(text: &str) -> CompiledProblem {
    compile_problem(&parse_problem_file(text).unwrap(), Path::new(".")).unwrap()
}

/// A one-state model whose dynamics is `expr` in x, u and t.
fn one_state(expr: &str) -> CompiledProblem {
    compiled(&format!(
        r#"{{"model": {{"constants": {{"c": 0.7}},
            "states": [{{"name": "x", "unit": "1"}}],
            "controls": [{{"name": "u", "unit": "1"}}],
            "dynamics": {{"x": "{expr}"}}}},
            "initial": {{"x": 0.3}}, "final_time": 1, "objective": {{"minimize": "final(x)"}}}}"#
    ))
}

fn rhs<D: Scalar>(p: &CompiledProblem, t: D, x: D, u: D) -> D {
    let mut dx = [D::from(0.0)];
    p.problem
        .model
        .dynamics(t, &[x], &[u], &[], &mut dx)
        .unwrap();
    dx[0]
}

#[test]
fn every_operator_and_function_matches_rust_with_exact_derivatives() {
    type F = fn(f64, f64, f64) -> f64;
    let cases: &[(&str, F)] = &[
        ("x + u * 2 - t / 3", |x, u, t| x + u * 2.0 - t / 3.0),
        ("-x^2 + x^3 - x^-1 + x^0.5 + x^1.5", |x, _, _| {
            -x.powi(2) + x.powi(3) - 1.0 / x + x.sqrt() + x.powf(1.5)
        }),
        ("x^u + 2^x", |x, u, _| x.powf(u) + 2f64.powf(x)),
        ("sin(x) * cos(u) + tan(x)", |x, u, _| {
            x.sin() * u.cos() + x.tan()
        }),
        ("asin(x) + acos(x) * atan(u) + atan2(x, u)", |x, u, _| {
            x.asin() + x.acos() * u.atan() + x.atan2(u)
        }),
        ("exp(x) * log(u) + sqrt(u) - tanh(x)", |x, u, _| {
            x.exp() * u.ln() + u.sqrt() - x.tanh()
        }),
        ("abs(x - u) + min(x, u) + 3 * max(x, u)", |x, u, _| {
            (x - u).abs() + x.min(u) + 3.0 * x.max(u)
        }),
        ("c * pi * x / (1 + (u - c)^2)", |x, u, _| {
            0.7 * std::f64::consts::PI * x / (1.0 + (u - 0.7).powi(2))
        }),
        ("2^3^2 * x - -x", |x, _, _| 512.0 * x + x),
        ("x * sin(u) - 2 * cos(u) + cos(x) * sin(x)", |x, u, _| {
            x * u.sin() - 2.0 * u.cos() + x.cos() * x.sin()
        }),
    ];
    let (x, u, t) = (0.3, 0.8, 0.45);
    for (expr, f) in cases {
        let p = one_state(expr);
        let value = rhs(&p, t, x, u);
        assert!(
            (value - f(x, u, t)).abs() < 1e-13 * f(x, u, t).abs().max(1.0),
            "{expr}: {value} vs {}",
            f(x, u, t)
        );
        // d/dx on Dual64 against a central difference of the Rust closure.
        let (_, d) = first_derivative(|z: Dual64| rhs(&p, Dual64::from(t), z, Dual64::from(u)), x);
        let fd = (f(x + 1e-6, u, t) - f(x - 1e-6, u, t)) / 2e-6;
        assert!(
            (d - fd).abs() < 1e-6 * fd.abs().max(1.0),
            "{expr}: d/dx {d} vs {fd}"
        );
        let (_, d) = first_derivative(|z: Dual64| rhs(&p, Dual64::from(t), Dual64::from(x), z), u);
        let fd = (f(x, u + 1e-6, t) - f(x, u - 1e-6, t)) / 2e-6;
        assert!(
            (d - fd).abs() < 1e-6 * fd.abs().max(1.0),
            "{expr}: d/du {d} vs {fd}"
        );
        // Mixed second derivative on HyperDual64 against a central difference.
        let (_, _, _, dxu) = second_partial_derivative(
            |(a, b): (HyperDual64, HyperDual64)| rhs(&p, HyperDual64::from(t), a, b),
            (x, u),
        );
        let h = 1e-4;
        let fd = (f(x + h, u + h, t) - f(x + h, u - h, t) - f(x - h, u + h, t)
            + f(x - h, u - h, t))
            / (4.0 * h * h);
        assert!(
            (dxu - fd).abs() < 1e-5 * fd.abs().max(1.0),
            "{expr}: d2/dxdu {dxu} vs {fd}"
        );
    }
}

#[test]
fn long_tapes_beyond_the_stack_buffer_evaluate_alike() {
    let expr: Vec<String> = (1..=40).map(|k| format!("sin({k} * x) / {k}")).collect();
    let p = one_state(&expr.join(" + "));
    assert!(p.problem.model.dynamics.registers > ascent_problem::tape::STACK_REGISTERS);
    let x = 0.37;
    let exact: f64 = (1..=40).map(|k| (k as f64 * x).sin() / k as f64).sum();
    let value: f64 = rhs(&p, 0.0, x, 0.0);
    assert!((value - exact).abs() < 1e-13, "{value} vs {exact}");
    let (_, d) = first_derivative(
        |z: Dual64| rhs(&p, Dual64::from(0.0), z, Dual64::from(0.0)),
        x,
    );
    let exact_d: f64 = (1..=40).map(|k| (k as f64 * x).cos()).sum();
    assert!((d - exact_d).abs() < 1e-12, "{d} vs {exact_d}");
}

#[test]
fn constants_fold_and_common_subexpressions_are_shared() {
    let p = one_state("sin(x) * sin(x) + 2 * 3 * c");
    let tape = &p.problem.model.dynamics;
    // input x, sin, mul, add-constant: the constant 4.2 is folded, sin(x) computed once.
    assert_eq!(tape.ops.len(), 4, "{:?}", tape.ops);
    // sin and cos of one argument become one SinCos instruction.
    let p = one_state("sin(u) * x + cos(u)");
    let ops = &p.problem.model.dynamics.ops;
    assert_eq!(
        ops.iter()
            .filter(|o| matches!(o, ascent_problem::tape::Op::SinCos(_)))
            .count(),
        1,
        "{ops:?}"
    );
}

struct Goddard;

impl OcpModel for Goddard {
    fn state_dim(&self) -> usize {
        3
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
        let (h, v, m) = (x[0], x[1], x[2]);
        let drag = v * v * ((h - 1.0) * -500.0).exp() * 310.0;
        dx[0] = v;
        dx[1] = (u[0] - drag) / m - (h * h).recip();
        dx[2] = -u[0] / 0.5;
        Ok(())
    }
}

fn goddard_file() -> CompiledProblem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/benchmarks/goddard.json");
    ascent_problem::load_problem(&path).unwrap()
}

#[test]
fn goddard_user_model_equals_the_rust_model_in_value_and_derivative() {
    let p = goddard_file();
    assert_eq!(p.sense, Sense::Maximize);
    let x = [1.003, 0.07, 0.8];
    let u = [2.1];
    let mut a = [0.0f64; 3];
    let mut b = [0.0f64; 3];
    p.problem.model.dynamics(0.1, &x, &u, &[], &mut a).unwrap();
    Goddard.dynamics(0.1, &x, &u, &[], &mut b).unwrap();
    for i in 0..3 {
        assert!(
            (a[i] - b[i]).abs() <= 1e-14 * b[i].abs().max(1.0),
            "{a:?} vs {b:?}"
        );
    }
    for j in 0..4 {
        let seed = |k: usize, v: f64| {
            if k == j {
                Dual64::from(v).derivative()
            } else {
                Dual64::from(v)
            }
        };
        let xd: Vec<Dual64> = x.iter().enumerate().map(|(k, v)| seed(k, *v)).collect();
        let ud = [seed(3, u[0])];
        let mut da = [Dual64::from(0.0); 3];
        let mut db = [Dual64::from(0.0); 3];
        p.problem
            .model
            .dynamics(Dual64::from(0.1), &xd, &ud, &[], &mut da)
            .unwrap();
        Goddard
            .dynamics(Dual64::from(0.1), &xd, &ud, &[], &mut db)
            .unwrap();
        for i in 0..3 {
            assert!((da[i].eps - db[i].eps).abs() <= 1e-12 * db[i].eps.abs().max(1.0));
        }
    }
    // maximize final(h): the NLP minimizes -h(tf).
    let mayer = p
        .problem
        .model
        .mayer_cost(&[1.0, 0.0, 1.0], &[1.0125, 0.0, 0.6], 0.2, &[]);
    assert_eq!(mayer, -1.0125);
}

#[test]
fn integral_terms_become_the_running_cost() {
    let p = compiled(
        r#"{"model": {"states": [{"name": "x", "unit": "1"}], "controls": [{"name": "u", "unit": "1"}],
            "dynamics": {"x": "u"}},
            "initial": {"x": 1}, "final_time": 2,
            "objective": {"maximize": "3 * final(x) - integral(x^2) / 4 + 2 * integral(u) - tf"}}"#,
    );
    let m = &p.problem.model;
    assert!(m.has_running_cost());
    // maximize => minimize -(3 xf - tf) + integral(x^2/4 - 2 u).
    let (x, u) = (0.6f64, -0.3f64);
    let l = m.running_cost(0.0, &[x], &[u], &[]);
    assert!((l - (x * x / 4.0 - 2.0 * u)).abs() < 1e-15, "{l}");
    let mayer = m.mayer_cost(&[1.0f64], &[0.5], 2.0, &[]);
    assert!((mayer - (-(3.0 * 0.5 - 2.0))).abs() < 1e-15, "{mayer}");
}

/// The one-tape dynamics and integrand (one call per integrator stage) give the dynamics'
/// and the integrand's values and derivatives bit for bit, here on second derivatives
/// (HyperDual64 in x and u) of a model whose two share subexpressions and a definition; a
/// model without an integral term has no such tape.
#[test]
fn dynamics_and_running_cost_in_one_tape_equal_the_separate_tapes() {
    let p = compiled(
        r#"{"model": {"constants": {"c": 0.7},
            "definitions": [{"name": "q", "expr": "sin(c * x) * u", "unit": "1"}],
            "states": [{"name": "x", "unit": "1"}, {"name": "y", "unit": "1"}],
            "controls": [{"name": "u", "unit": "1"}],
            "dynamics": {"x": "-x^3 + q", "y": "x * y - u^2"}},
            "initial": {"x": 1, "y": 0}, "final_time": 2,
            "objective": {"minimize": "integral(0.5 * (x^2 + u^2) + q * y)"}}"#,
    );
    let m = &p.problem.model;
    assert!(m.dynamics_and_running.is_some());
    let x = [
        HyperDual64::from_re(0.8).derivative1(),
        HyperDual64::from_re(-0.4),
    ];
    let u = [HyperDual64::from_re(0.3).derivative2()];
    let t = HyperDual64::from_re(0.5);
    let mut separate = [HyperDual64::from_re(0.0); 3];
    m.dynamics(t, &x, &u, &[], &mut separate[..2]).unwrap();
    separate[2] = m.running_cost(t, &x, &u, &[]);
    let mut combined = [HyperDual64::from_re(0.0); 3];
    m.dynamics_and_running_cost(t, &x, &u, &[], &mut combined)
        .unwrap();
    assert_eq!(combined, separate);
    // d^2 L / dx du of 0.5 (x^2 + u^2) + sin(c x) u y at (0.8, -0.4, 0.3): c cos(c x) y
    let expected = 0.7 * (0.7f64 * 0.8).cos() * -0.4;
    assert!((combined[2].eps1eps2 - expected).abs() < 1e-15);
    assert!(one_state("u").problem.model.dynamics_and_running.is_none());
}

#[test]
fn tables_in_expressions_interpolate_the_data() {
    let p = compiled(
        r#"{"model": {"states": [{"name": "x", "unit": "1"}], "controls": [{"name": "u", "unit": "1"}],
            "tables": [
              {"name": "f", "x": [0, 1, 2, 3], "values": [0, 1, 8, 27], "interpolation": "monotone"},
              {"name": "g", "x": [0, 1, 2], "y": [0, 10], "values": [[0, 10], [1, 11], [2, 12]]}],
            "dynamics": {"x": "f(x) + 100 * g(u, 5)"}},
            "initial": {"x": 1}, "final_time": 2, "objective": {"minimize": "final(x)"}}"#,
    );
    // Breakpoints are reproduced; g is linear in both arguments so bicubic is exact.
    let v: f64 = rhs(&p, 0.0, 2.0, 1.5);
    assert!((v - (8.0 + 100.0 * (1.5 + 5.0))).abs() < 1e-10, "{v}");
}

#[test]
fn a_result_file_round_trips_into_a_guess() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems/benchmarks/brachistochrone.json");
    let mut p = ascent_problem::load_problem(&path).unwrap();
    p.options.sqp.verbosity = 0;
    let sol = solve(&p.problem, &p.guess, &p.options, None).unwrap();
    let result = ResultFile::new(&p, &sol);
    let dir = std::env::temp_dir().join(format!("ascent-problem-roundtrip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_result(&dir.join("brachistochrone.result.json"), &result).unwrap();
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace(
            "\"method\": \"linear\",",
            "\"method\": \"result\", \"file\": \"brachistochrone.result.json\",",
        )
        .replace("\"final\": { \"x\": 1, \"y\": 0.5, \"v\": 5 },", "");
    let file = parse_problem_file(&text).unwrap();
    let q = compile_problem(&file, &dir).unwrap();
    let InitialGuess::Trajectory { times, states, .. } = &q.guess else {
        panic!("expected a trajectory guess, got {:?}", q.guess)
    };
    assert_eq!(times.len(), 51);
    assert_eq!(times[50], sol.final_time);
    assert_eq!(states[50], sol.states[50]);
    // Solving from the optimum converges at once to the same final time.
    let again = solve(&q.problem, &q.guess, &p.options, None).unwrap();
    assert!(again.iterations <= 2, "{} iterations", again.iterations);
    assert!((again.final_time - sol.final_time).abs() < 1e-9);
}
