//! The solver's failure statuses on small constructed problems: each one ends with its
//! documented status and says why (docs/sqp.md, "Status").

use ascent_sqp::{EvalError, Nlp, NlpStructure, Sqp, SqpOptions, SqpStatus};

/// min (x - 1)^2 with no constraints; `gradient_sign` -1 gives the gradient the wrong sign,
/// so that the QP's step points uphill and no step length decreases the objective.
struct Parabola {
    gradient_sign: f64,
}

impl Nlp for Parabola {
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok((x[0] - 1.0).powi(2))
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = self.gradient_sign * 2.0 * (x[0] - 1.0);
        Ok(())
    }
    fn constraints(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn jacobian_values(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn lagrangian_hessian_values(
        &mut self,
        _: &[f64],
        objective_factor: f64,
        _: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        values[0] = 2.0 * objective_factor;
        Ok(())
    }
}

fn parabola_solver() -> Sqp {
    let mut structure = NlpStructure::unconstrained(1);
    structure.hessian_pattern = vec![(0, 0)];
    let options = SqpOptions {
        verbosity: 0,
        ..SqpOptions::default()
    };
    Sqp::new(structure, options).unwrap()
}

#[test]
fn an_uphill_step_ends_in_line_search_failed() {
    let r = parabola_solver()
        .solve(
            &mut Parabola {
                gradient_sign: -1.0,
            },
            &[0.0],
        )
        .unwrap();
    assert_eq!(r.status, SqpStatus::LineSearchFailed, "{}", r.message);
    assert!(!r.message.is_empty());
    // the solver stays at (or returns) a point no worse than the start: f(0) = 1
    assert!((r.x[0] - 1.0).powi(2) <= 1.0 + 1e-12, "x = {:?}", r.x);
}

#[test]
fn an_iteration_limit_ends_in_max_iterations_at_the_last_iterate() {
    // min (x - 1)^2 + (y - x^2)^2 (Rosenbrock-like) with correct derivatives, one
    // iteration allowed from far away: MaxIterations, one iteration recorded
    struct Banana;
    impl Nlp for Banana {
        fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
            Ok((x[0] - 1.0).powi(2) + 10.0 * (x[1] - x[0] * x[0]).powi(2))
        }
        fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            let r = x[1] - x[0] * x[0];
            g[0] = 2.0 * (x[0] - 1.0) - 40.0 * x[0] * r;
            g[1] = 20.0 * r;
            Ok(())
        }
        fn constraints(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Ok(())
        }
        fn jacobian_values(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Ok(())
        }
        fn lagrangian_hessian_values(
            &mut self,
            x: &[f64],
            s: f64,
            _: &[f64],
            v: &mut [f64],
        ) -> Result<(), EvalError> {
            let r = x[1] - x[0] * x[0];
            v[0] = s * (2.0 - 40.0 * r + 80.0 * x[0] * x[0]);
            v[1] = s * (-40.0 * x[0]);
            v[2] = s * 20.0;
            Ok(())
        }
    }
    let mut structure = NlpStructure::unconstrained(2);
    structure.hessian_pattern = vec![(0, 0), (0, 1), (1, 1)];
    let options = SqpOptions {
        verbosity: 0,
        max_iterations: 1,
        ..SqpOptions::default()
    };
    let r = Sqp::new(structure, options)
        .unwrap()
        .solve(&mut Banana, &[-1.5, 2.0])
        .unwrap();
    assert_eq!(r.status, SqpStatus::MaxIterations, "{}", r.message);
    assert_eq!(r.iterations, 1);
    assert_eq!(r.history.len(), 2, "the start and one iterate");
    let f = |x: &[f64]| (x[0] - 1.0).powi(2) + 10.0 * (x[1] - x[0] * x[0]).powi(2);
    assert!(f(&r.x) < f(&[-1.5, 2.0]), "the one step decreased f");
}

/// A convexification that cannot make the QP Hessian usable (here: it always refuses)
/// stops the solve with QpFailed, its reason in the message, at the last iterate.
struct Refusing;

impl ascent_sqp::Convexification for Refusing {
    fn convexify(
        &mut self,
        _: &ascent_sqp::ConvexificationInput<'_>,
        _: &mut [f64],
    ) -> Result<ascent_sqp::ConvexificationReport, String> {
        Err("the stage matrix is not finite".into())
    }
}

#[test]
fn a_failing_convexification_ends_in_qp_failed_with_its_reason() {
    let r = parabola_solver()
        .with_convexification(Box::new(Refusing))
        .solve(&mut Parabola { gradient_sign: 1.0 }, &[3.0])
        .unwrap();
    assert_eq!(r.status, SqpStatus::QpFailed, "{}", r.message);
    assert!(
        r.message.contains("the stage matrix is not finite"),
        "{}",
        r.message
    );
    assert_eq!(r.x, vec![3.0], "stopped at the start, which it keeps");
}
