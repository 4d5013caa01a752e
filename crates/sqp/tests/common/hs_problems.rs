//! Hock-Schittkowski test problems with their standard starting points and published
//! optima.
//!
//! Primary source of every statement, starting point and optimum:
//! W. Hock and K. Schittkowski, "Test Examples for Nonlinear Programming Codes",
//! Lecture Notes in Economics and Mathematical Systems 187, Springer, 1981
//! (doi:10.1007/978-3-642-48320-2). Statements were cross-checked against public
//! transcriptions: the JuliaSmoothOptimizers OptimizationProblems.jl files
//! `src/ADNLPProblems/hsNN.jl` (HS46, 78, 79, 81), the TOMLAB `hs` problem list (x* of
//! HS77, 78, 79) and the AMPL file `tp077` of Schittkowski's validated solutions (x* of
//! HS77 to 16 digits, 1.166172189709298, ..., 0.6109201960430908, which agrees with the
//! 1981 values to 2e-7).
//!
//! Each problem: minimize f(x) s.t. c_L <= c(x) <= c_U, x_L <= x <= x_U.

use num_dual::{DualNum, HyperDual64};

use super::Functions;

/// One test problem.
pub struct HsProblem {
    /// Name, e.g. "HS71".
    pub name: &'static str,
    /// Number of variables.
    pub n: usize,
    /// Standard starting point.
    pub x0: Vec<f64>,
    /// Variable lower bounds.
    pub x_lower: Vec<f64>,
    /// Variable upper bounds.
    pub x_upper: Vec<f64>,
    /// Constraint lower bounds.
    pub c_lower: Vec<f64>,
    /// Constraint upper bounds.
    pub c_upper: Vec<f64>,
    /// Published optimal objective.
    pub f_star: f64,
    /// Published solution vector (see the module docs for HS78/HS81).
    pub x_star: Vec<f64>,
    /// For HS78/HS81: the 7-digit vector printed in the 1981 book, accurate to ~2e-6.
    pub x_star_1981: Option<Vec<f64>>,
    /// f and c in hyper-dual numbers.
    pub functions: Functions,
    /// True when the published solution is degenerate (a zero-curvature direction in
    /// the null space of the constraints), where no Newton-type method converges fast.
    pub degenerate: bool,
}

const INF: f64 = f64::INFINITY;

fn free(n: usize) -> (Vec<f64>, Vec<f64>) {
    (vec![-INF; n], vec![INF; n])
}

fn eq(m: usize) -> (Vec<f64>, Vec<f64>) {
    (vec![0.0; m], vec![0.0; m])
}

/// HS6: f = (1 - x1)^2; 10 (x2 - x1^2) = 0. x0 = (-1.2, 1); x* = (1, 1), f* = 0.
fn hs6<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = (x[0] - 1.0).powi(2);
    (f, vec![(x[1] - x[0].powi(2)) * 10.0])
}

/// HS7: f = ln(1 + x1^2) - x2; (1 + x1^2)^2 + x2^2 - 4 = 0. x0 = (2, 2);
/// x* = (0, sqrt 3), f* = -sqrt 3.
fn hs7<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let a = x[0].powi(2) + 1.0;
    (a.ln() - x[1], vec![a.powi(2) + x[1].powi(2) - 4.0])
}

/// HS14: f = (x1 - 2)^2 + (x2 - 1)^2; x1 - 2 x2 + 1 = 0; -x1^2/4 - x2^2 + 1 >= 0.
/// x0 = (2, 2); x* = ((sqrt7 - 1)/2, (sqrt7 + 1)/4), f* = 9 - 23 sqrt7 / 8.
fn hs14<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2);
    let c1 = x[0] - x[1] * 2.0 + 1.0;
    let c2 = -(x[0].powi(2) * 0.25) - x[1].powi(2) + 1.0;
    (f, vec![c1, c2])
}

/// HS21: f = 0.01 x1^2 + x2^2 - 100; 10 x1 - x2 - 10 >= 0; 2 <= x1 <= 50,
/// -50 <= x2 <= 50. x0 = (-1, -1) (outside the bounds; projected); x* = (2, 0), f* = -99.96.
fn hs21<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = x[0].powi(2) * 0.01 + x[1].powi(2) - 100.0;
    (f, vec![x[0] * 10.0 - x[1] - 10.0])
}

/// HS26: f = (x1 - x2)^2 + (x2 - x3)^4; (1 + x2^2) x1 + x3^4 - 3 = 0.
/// x0 = (-2.6, 2, 2); x* = (1, 1, 1), f* = 0 (degenerate: quartic term).
fn hs26<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = (x[0] - x[1]).powi(2) + (x[1] - x[2]).powi(4);
    (f, vec![(x[1].powi(2) + 1.0) * x[0] + x[2].powi(4) - 3.0])
}

/// HS27: f = 0.01 (x1 - 1)^2 + (x2 - x1^2)^2; x1 + x3^2 + 1 = 0. x0 = (2, 2, 2);
/// x* = (-1, 1, 0), f* = 0.04.
fn hs27<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = (x[0] - 1.0).powi(2) * 0.01 + (x[1] - x[0].powi(2)).powi(2);
    (f, vec![x[0] + x[2].powi(2) + 1.0])
}

/// HS28: f = (x1 + x2)^2 + (x2 + x3)^2; x1 + 2 x2 + 3 x3 - 1 = 0. x0 = (-4, 1, 1);
/// x* = (0.5, -0.5, 0.5), f* = 0.
fn hs28<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = (x[0] + x[1]).powi(2) + (x[1] + x[2]).powi(2);
    (f, vec![x[0] + x[1] * 2.0 + x[2] * 3.0 - 1.0])
}

/// HS35: f = 9 - 8 x1 - 6 x2 - 4 x3 + 2 x1^2 + 2 x2^2 + x3^2 + 2 x1 x2 + 2 x1 x3;
/// 3 - x1 - x2 - 2 x3 >= 0; x >= 0. x0 = (0.5, 0.5, 0.5); x* = (4/3, 7/9, 4/9), f* = 1/9.
fn hs35<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = -(x[0] * 8.0) - x[1] * 6.0 - x[2] * 4.0
        + x[0].powi(2) * 2.0
        + x[1].powi(2) * 2.0
        + x[2].powi(2)
        + x[0] * x[1] * 2.0
        + x[0] * x[2] * 2.0
        + 9.0;
    (f, vec![-x[0] - x[1] - x[2] * 2.0 + 3.0])
}

/// HS39: f = -x1; x2 - x1^3 - x3^2 = 0; x1^2 - x2 - x4^2 = 0. x0 = (2, 2, 2, 2);
/// x* = (1, 1, 0, 0), f* = -1.
fn hs39<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let c1 = x[1] - x[0].powi(3) - x[2].powi(2);
    let c2 = x[0].powi(2) - x[1] - x[3].powi(2);
    (-x[0], vec![c1, c2])
}

/// HS40: f = -x1 x2 x3 x4; x1^3 + x2^2 - 1 = 0; x1^2 x4 - x3 = 0; x4^2 - x2 = 0.
/// x0 = (0.8, 0.8, 0.8, 0.8); x* = (2^(-1/3), 2^(-1/2), 2^(-11/12), 2^(-1/4)), f* = -0.25.
fn hs40<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = -(x[0] * x[1] * x[2] * x[3]);
    let c1 = x[0].powi(3) + x[1].powi(2) - 1.0;
    let c2 = x[0].powi(2) * x[3] - x[2];
    let c3 = x[3].powi(2) - x[1];
    (f, vec![c1, c2, c3])
}

/// HS42: f = (x1 - 1)^2 + (x2 - 2)^2 + (x3 - 3)^2 + (x4 - 4)^2; x1 - 2 = 0;
/// x3^2 + x4^2 - 2 = 0. x0 = (1, 1, 1, 1); x* = (2, 2, 0.6 sqrt2, 0.8 sqrt2),
/// f* = 28 - 10 sqrt2.
fn hs42<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f =
        (x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2) + (x[2] - 3.0).powi(2) + (x[3] - 4.0).powi(2);
    (f, vec![x[0] - 2.0, x[2].powi(2) + x[3].powi(2) - 2.0])
}

/// HS46: f = (x1 - x2)^2 + (x3 - 1)^2 + (x4 - 1)^4 + (x5 - 1)^6;
/// x1^2 x4 + sin(x4 - x5) - 1 = 0; x2 + x3^4 x4^2 - 2 = 0.
/// x0 = (sqrt2/2, 1.75, 0.5, 2, 2); x* = (1, 1, 1, 1, 1), f* = 0 (degenerate).
fn hs46<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f =
        (x[0] - x[1]).powi(2) + (x[2] - 1.0).powi(2) + (x[3] - 1.0).powi(4) + (x[4] - 1.0).powi(6);
    let c1 = x[0].powi(2) * x[3] + (x[3] - x[4]).sin() - 1.0;
    let c2 = x[1] + x[2].powi(4) * x[3].powi(2) - 2.0;
    (f, vec![c1, c2])
}

/// HS48: f = (x1 - 1)^2 + (x2 - x3)^2 + (x4 - x5)^2; x1 + ... + x5 - 5 = 0;
/// x3 - 2 (x4 + x5) + 3 = 0. x0 = (3, 5, -3, 2, -2); x* = (1, 1, 1, 1, 1), f* = 0.
fn hs48<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = (x[0] - 1.0).powi(2) + (x[1] - x[2]).powi(2) + (x[3] - x[4]).powi(2);
    let c1 = x[0] + x[1] + x[2] + x[3] + x[4] - 5.0;
    let c2 = x[2] - (x[3] + x[4]) * 2.0 + 3.0;
    (f, vec![c1, c2])
}

/// HS71: f = x1 x4 (x1 + x2 + x3) + x3; x1 x2 x3 x4 - 25 >= 0;
/// x1^2 + x2^2 + x3^2 + x4^2 - 40 = 0; 1 <= x <= 5. x0 = (1, 5, 5, 1);
/// x* = (1, 4.7429994, 3.8211503, 1.3794082), f* = 17.0140173.
fn hs71<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    let c1 = x[0] * x[1] * x[2] * x[3] - 25.0;
    let c2 = x[0].powi(2) + x[1].powi(2) + x[2].powi(2) + x[3].powi(2) - 40.0;
    (f, vec![c1, c2])
}

/// HS76: f = x1^2 + 0.5 x2^2 + x3^2 + 0.5 x4^2 - x1 x3 + x3 x4 - x1 - 3 x2 + x3 - x4;
/// 5 - x1 - 2 x2 - x3 - x4 >= 0; 4 - 3 x1 - x2 - 2 x3 + x4 >= 0; x2 + 4 x3 - 1.5 >= 0;
/// x >= 0. x0 = (0.5, 0.5, 0.5, 0.5); x* = (0.2727273, 2.090909, 0, 0.5454545)
/// = (3/11, 23/11, 0, 6/11), f* = -4.681818181.
fn hs76<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let f = x[0].powi(2) + x[1].powi(2) * 0.5 + x[2].powi(2) + x[3].powi(2) * 0.5 - x[0] * x[2]
        + x[2] * x[3]
        - x[0]
        - x[1] * 3.0
        + x[2]
        - x[3];
    let c1 = -x[0] - x[1] * 2.0 - x[2] - x[3] + 5.0;
    let c2 = -(x[0] * 3.0) - x[1] - x[2] * 2.0 + x[3] + 4.0;
    let c3 = x[1] + x[2] * 4.0 - 1.5;
    (f, vec![c1, c2, c3])
}

/// HS77: f = (x1 - 1)^2 + (x1 - x2)^2 + (x3 - 1)^2 + (x4 - 1)^4 + (x5 - 1)^6;
/// x1^2 x4 + sin(x4 - x5) - 2 sqrt2 = 0; x2 + x3^4 x4^2 - 8 - sqrt2 = 0.
/// x0 = (2, 2, 2, 2, 2); x* = (1.166172, 1.182111, 1.380257, 1.506036, 0.6109203),
/// f* = 0.24150513.
fn hs77<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let s2 = std::f64::consts::SQRT_2;
    let f = (x[0] - 1.0).powi(2)
        + (x[0] - x[1]).powi(2)
        + (x[2] - 1.0).powi(2)
        + (x[3] - 1.0).powi(4)
        + (x[4] - 1.0).powi(6);
    let c1 = x[0].powi(2) * x[3] + (x[3] - x[4]).sin() - 2.0 * s2;
    let c2 = x[1] + x[2].powi(4) * x[3].powi(2) - 8.0 - s2;
    (f, vec![c1, c2])
}

/// HS78 constraints (shared with HS81): sum x^2 - 10 = 0; x2 x3 - 5 x4 x5 = 0;
/// x1^3 + x2^3 + 1 = 0.
fn hs78_constraints<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
    let c1 = x
        .iter()
        .map(|v| v.powi(2))
        .fold(D::from(-10.0), |a, b| a + b);
    let c2 = x[1] * x[2] - x[3] * x[4] * 5.0;
    let c3 = x[0].powi(3) + x[1].powi(3) + 1.0;
    vec![c1, c2, c3]
}

/// HS78: f = x1 x2 x3 x4 x5 with the constraints of [`hs78_constraints`].
/// x0 = (-2, 1.5, 2, -1, -1); x* = (-1.717142, 1.595708, 1.827248, -0.7636429,
/// -0.7636435), f* = -2.91970041.
fn hs78<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    (x[0] * x[1] * x[2] * x[3] * x[4], hs78_constraints(x))
}

/// HS79: f = (x1 - 1)^2 + (x1 - x2)^2 + (x2 - x3)^2 + (x3 - x4)^4 + (x4 - x5)^4;
/// x1 + x2^2 + x3^3 - 2 - 3 sqrt2 = 0; x2 - x3^2 + x4 + 2 - 2 sqrt2 = 0; x1 x5 - 2 = 0.
/// x0 = (2, 2, 2, 2, 2); x* = (1.191127, 1.362603, 1.472818, 1.635017, 1.679081),
/// f* = 0.0787768209.
fn hs79<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let s2 = std::f64::consts::SQRT_2;
    let f = (x[0] - 1.0).powi(2)
        + (x[0] - x[1]).powi(2)
        + (x[1] - x[2]).powi(2)
        + (x[2] - x[3]).powi(4)
        + (x[3] - x[4]).powi(4);
    let c1 = x[0] + x[1].powi(2) + x[2].powi(3) - 2.0 - 3.0 * s2;
    let c2 = x[1] - x[2].powi(2) + x[3] + 2.0 - 2.0 * s2;
    let c3 = x[0] * x[4] - 2.0;
    (f, vec![c1, c2, c3])
}

/// HS81: f = exp(x1 x2 x3 x4 x5) - 0.5 (x1^3 + x2^3 + 1)^2 with the constraints of HS78;
/// -2.3 <= x1, x2 <= 2.3, -3.2 <= x3, x4, x5 <= 3.2. x0 = (-2, 2, 2, -1, -1);
/// x* as HS78, f* = 0.0539498478.
fn hs81<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> (D, Vec<D>) {
    let p = x[0] * x[1] * x[2] * x[3] * x[4];
    let q = x[0].powi(3) + x[1].powi(3) + 1.0;
    (p.exp() - q.powi(2) * 0.5, hs78_constraints(x))
}

#[allow(clippy::too_many_arguments)]
fn problem(
    name: &'static str,
    x0: Vec<f64>,
    bounds: (Vec<f64>, Vec<f64>),
    constraint_bounds: (Vec<f64>, Vec<f64>),
    f_star: f64,
    x_star: Vec<f64>,
    functions: Functions,
    degenerate: bool,
) -> HsProblem {
    HsProblem {
        name,
        n: x0.len(),
        x0,
        x_lower: bounds.0,
        x_upper: bounds.1,
        c_lower: constraint_bounds.0,
        c_upper: constraint_bounds.1,
        f_star,
        x_star,
        x_star_1981: None,
        functions,
        degenerate,
    }
}

/// The test set, in problem-number order.
pub fn hock_schittkowski_problems() -> Vec<HsProblem> {
    let s2 = std::f64::consts::SQRT_2;
    let s7 = 7.0f64.sqrt();
    let hs78_star_1981 = vec![-1.717142, 1.595708, 1.827248, -0.7636429, -0.7636435];
    let hs78_star = vec![
        -1.717143501952599,
        1.595709610928535,
        1.827245880097156,
        -0.763643103133572,
        -0.763643068453300,
    ];
    let mut set = vec![
        problem(
            "HS6",
            vec![-1.2, 1.0],
            free(2),
            eq(1),
            0.0,
            vec![1.0, 1.0],
            hs6::<HyperDual64>,
            false,
        ),
        problem(
            "HS7",
            vec![2.0, 2.0],
            free(2),
            eq(1),
            -(3.0f64.sqrt()),
            vec![0.0, 3.0f64.sqrt()],
            hs7::<HyperDual64>,
            false,
        ),
        problem(
            "HS14",
            vec![2.0, 2.0],
            free(2),
            (vec![0.0, 0.0], vec![0.0, INF]),
            9.0 - 23.0 * s7 / 8.0,
            vec![0.5 * (s7 - 1.0), 0.25 * (s7 + 1.0)],
            hs14::<HyperDual64>,
            false,
        ),
        problem(
            "HS21",
            vec![-1.0, -1.0],
            (vec![2.0, -50.0], vec![50.0, 50.0]),
            (vec![0.0], vec![INF]),
            -99.96,
            vec![2.0, 0.0],
            hs21::<HyperDual64>,
            false,
        ),
        problem(
            "HS26",
            vec![-2.6, 2.0, 2.0],
            free(3),
            eq(1),
            0.0,
            vec![1.0; 3],
            hs26::<HyperDual64>,
            true,
        ),
        problem(
            "HS27",
            vec![2.0, 2.0, 2.0],
            free(3),
            eq(1),
            0.04,
            vec![-1.0, 1.0, 0.0],
            hs27::<HyperDual64>,
            false,
        ),
        problem(
            "HS28",
            vec![-4.0, 1.0, 1.0],
            free(3),
            eq(1),
            0.0,
            vec![0.5, -0.5, 0.5],
            hs28::<HyperDual64>,
            false,
        ),
        problem(
            "HS35",
            vec![0.5; 3],
            (vec![0.0; 3], vec![INF; 3]),
            (vec![0.0], vec![INF]),
            1.0 / 9.0,
            vec![4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0],
            hs35::<HyperDual64>,
            false,
        ),
        problem(
            "HS39",
            vec![2.0; 4],
            free(4),
            eq(2),
            -1.0,
            vec![1.0, 1.0, 0.0, 0.0],
            hs39::<HyperDual64>,
            false,
        ),
        problem(
            "HS40",
            vec![0.8; 4],
            free(4),
            eq(3),
            -0.25,
            vec![
                2f64.powf(-1.0 / 3.0),
                2f64.powf(-0.5),
                2f64.powf(-11.0 / 12.0),
                2f64.powf(-0.25),
            ],
            hs40::<HyperDual64>,
            false,
        ),
        problem(
            "HS42",
            vec![1.0; 4],
            free(4),
            eq(2),
            28.0 - 10.0 * s2,
            vec![2.0, 2.0, 0.6 * s2, 0.8 * s2],
            hs42::<HyperDual64>,
            false,
        ),
        problem(
            "HS46",
            vec![0.5 * s2, 1.75, 0.5, 2.0, 2.0],
            free(5),
            eq(2),
            0.0,
            vec![1.0; 5],
            hs46::<HyperDual64>,
            true,
        ),
        problem(
            "HS48",
            vec![3.0, 5.0, -3.0, 2.0, -2.0],
            free(5),
            eq(2),
            0.0,
            vec![1.0; 5],
            hs48::<HyperDual64>,
            false,
        ),
        problem(
            "HS71",
            vec![1.0, 5.0, 5.0, 1.0],
            (vec![1.0; 4], vec![5.0; 4]),
            (vec![0.0, 0.0], vec![INF, 0.0]),
            17.0140173,
            vec![1.0, 4.7429994, 3.8211503, 1.3794082],
            hs71::<HyperDual64>,
            false,
        ),
        problem(
            "HS76",
            vec![0.5; 4],
            (vec![0.0; 4], vec![INF; 4]),
            (vec![0.0; 3], vec![INF; 3]),
            -4.681818181,
            vec![3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0],
            hs76::<HyperDual64>,
            false,
        ),
        problem(
            "HS77",
            vec![2.0; 5],
            free(5),
            eq(2),
            0.24150513,
            vec![1.166172, 1.182111, 1.380257, 1.506036, 0.6109203],
            hs77::<HyperDual64>,
            false,
        ),
        problem(
            "HS78",
            vec![-2.0, 1.5, 2.0, -1.0, -1.0],
            free(5),
            eq(3),
            -2.91970041,
            hs78_star.clone(),
            hs78::<HyperDual64>,
            false,
        ),
        problem(
            "HS79",
            vec![2.0; 5],
            free(5),
            eq(3),
            0.0787768209,
            vec![1.191127, 1.362603, 1.472818, 1.635017, 1.679081],
            hs79::<HyperDual64>,
            false,
        ),
        problem(
            "HS81",
            vec![-2.0, 2.0, 2.0, -1.0, -1.0],
            (
                vec![-2.3, -2.3, -3.2, -3.2, -3.2],
                vec![2.3, 2.3, 3.2, 3.2, 3.2],
            ),
            eq(3),
            0.0539498478,
            hs78_star,
            hs81::<HyperDual64>,
            false,
        ),
    ];
    for p in set
        .iter_mut()
        .filter(|p| p.name == "HS78" || p.name == "HS81")
    {
        p.x_star_1981 = Some(hs78_star_1981.clone());
    }
    set
}
