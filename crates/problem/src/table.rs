//! Interpolated tables usable as functions in expressions: 1-D natural cubic spline
//! (C2), monotone cubic (Fritsch-Carlson, C1), linear (C0); 2-D bicubic (tensor product of
//! natural cubic splines, C2) and bilinear (C0). Outside the breakpoints every table
//! extends linearly with the slope at the end (C2 for the natural spline, C1 otherwise).
//! Each cell holds its polynomial in local coordinates, so evaluation is a search and a
//! Horner scheme, on any scalar type.

use ascent_ode::Scalar;

/// Interpolation of a 1-D table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation1d {
    /// Natural cubic spline: C2, zero second derivative at both ends.
    Natural,
    /// Fritsch-Carlson monotone cubic: C1, no overshoot between breakpoints.
    Monotone,
    /// Piecewise linear: C0 (its derivative jumps at the breakpoints).
    Linear,
}

/// Interpolation of a 2-D table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation2d {
    /// Tensor product of natural cubic splines: C2 in each variable.
    Bicubic,
    /// Bilinear: C0.
    Bilinear,
}

/// A 1-D table `f(x)`: cubic `c0 + c1 d + c2 d^2 + c3 d^3`, `d = x - x_k`, on each cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Table1d {
    /// Breakpoints, strictly ascending (argument units).
    pub x: Vec<f64>,
    /// Polynomial coefficients of each of the `x.len() - 1` cells.
    pub cells: Vec<[f64; 4]>,
}

/// A 2-D table `f(x, y)`: bicubic `sum c[a][b] dx^a dy^b` on each cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Table2d {
    /// First-argument breakpoints, strictly ascending.
    pub x: Vec<f64>,
    /// Second-argument breakpoints, strictly ascending.
    pub y: Vec<f64>,
    /// Coefficients of cell (i, j) at `cells[i * (y.len() - 1) + j]`.
    pub cells: Vec<[[f64; 4]; 4]>,
}

/// Natural cubic spline coefficients per cell through `(x, f)`, `x.len() >= 2`.
fn natural_cells(x: &[f64], f: &[f64]) -> Vec<[f64; 4]> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    // Second derivatives m (m_0 = m_{n-1} = 0) from the tridiagonal system (Thomas algorithm).
    let mut m = vec![0.0; n];
    if n > 2 {
        let k = n - 2;
        let mut diag = vec![0.0; k];
        let mut rhs = vec![0.0; k];
        for i in 0..k {
            diag[i] = 2.0 * (h[i] + h[i + 1]);
            rhs[i] = 6.0 * ((f[i + 2] - f[i + 1]) / h[i + 1] - (f[i + 1] - f[i]) / h[i]);
        }
        for i in 1..k {
            let w = h[i] / diag[i - 1];
            diag[i] -= w * h[i];
            rhs[i] -= w * rhs[i - 1];
        }
        m[k] = rhs[k - 1] / diag[k - 1];
        for i in (0..k - 1).rev() {
            m[i + 1] = (rhs[i] - h[i + 1] * m[i + 2]) / diag[i];
        }
    }
    (0..n - 1)
        .map(|i| {
            let c1 = (f[i + 1] - f[i]) / h[i] - h[i] * (2.0 * m[i] + m[i + 1]) / 6.0;
            [f[i], c1, m[i] / 2.0, (m[i + 1] - m[i]) / (6.0 * h[i])]
        })
        .collect()
}

/// Fritsch-Carlson monotone cubic Hermite coefficients per cell.
fn monotone_cells(x: &[f64], f: &[f64]) -> Vec<[f64; 4]> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|i| (f[i + 1] - f[i]) / h[i]).collect();
    let mut slope = vec![0.0; n];
    slope[0] = delta[0];
    slope[n - 1] = delta[n - 2];
    for i in 1..n - 1 {
        slope[i] = if delta[i - 1] * delta[i] <= 0.0 {
            0.0
        } else {
            (delta[i - 1] + delta[i]) / 2.0
        };
    }
    for i in 0..n - 1 {
        if delta[i] == 0.0 {
            slope[i] = 0.0;
            slope[i + 1] = 0.0;
            continue;
        }
        let a = slope[i] / delta[i];
        let b = slope[i + 1] / delta[i];
        let r = a * a + b * b;
        if r > 9.0 {
            let t = 3.0 / r.sqrt();
            slope[i] = t * a * delta[i];
            slope[i + 1] = t * b * delta[i];
        }
    }
    (0..n - 1)
        .map(|i| {
            let (d0, d1, hi) = (slope[i], slope[i + 1], h[i]);
            [
                f[i],
                d0,
                (3.0 * delta[i] - 2.0 * d0 - d1) / hi,
                (d0 + d1 - 2.0 * delta[i]) / (hi * hi),
            ]
        })
        .collect()
}

fn linear_cells(x: &[f64], f: &[f64]) -> Vec<[f64; 4]> {
    (0..x.len() - 1)
        .map(|i| [f[i], (f[i + 1] - f[i]) / (x[i + 1] - x[i]), 0.0, 0.0])
        .collect()
}

fn cells_1d(kind: Interpolation1d, x: &[f64], f: &[f64]) -> Vec<[f64; 4]> {
    match kind {
        Interpolation1d::Natural => natural_cells(x, f),
        Interpolation1d::Monotone => monotone_cells(x, f),
        Interpolation1d::Linear => linear_cells(x, f),
    }
}

/// The cell of `v` among `grid` and whether `v` lies outside (-1 below, +1 above, 0 inside).
fn locate(grid: &[f64], v: f64) -> (usize, i8) {
    let n = grid.len();
    if v < grid[0] {
        (0, -1)
    } else if v > grid[n - 1] {
        (n - 2, 1)
    } else {
        // NaN lands in the last cell and propagates through the polynomial.
        (grid.partition_point(|&g| g <= v).clamp(1, n - 1) - 1, 0)
    }
}

/// Cubic `c` at local coordinate `d` of a cell of width `h`; outside the grid the linear
/// extension from the end (`side` -1: from d = 0, +1: from d = h).
fn cubic<D: Scalar>(c: [D; 4], d: D, h: f64, side: i8) -> D {
    match side {
        -1 => c[0] + c[1] * d,
        1 => {
            let value = c[0] + c[1] * h + c[2] * (h * h) + c[3] * (h * h * h);
            let slope = c[1] + c[2] * (2.0 * h) + c[3] * (3.0 * h * h);
            value + slope * (d - h)
        }
        _ => ((c[3] * d + c[2]) * d + c[1]) * d + c[0],
    }
}

impl Table1d {
    /// Builds the table; `x` strictly ascending with at least 2 entries, `f` as long.
    pub fn new(kind: Interpolation1d, x: &[f64], f: &[f64]) -> Self {
        Self {
            x: x.to_vec(),
            cells: cells_1d(kind, x, f),
        }
    }

    /// The interpolated value at `v` (any scalar; derivatives are those of the piecewise
    /// polynomial).
    pub fn eval<D: Scalar>(&self, v: D) -> D {
        let (i, side) = locate(&self.x, v.re());
        let c = self.cells[i].map(D::from);
        let d = v - self.x[i];
        cubic(c, d, self.x[i + 1] - self.x[i], side)
    }
}

impl Table2d {
    /// Builds the table from `f[i][j] = f(x_i, y_j)`; both grids strictly ascending with at
    /// least 2 entries.
    pub fn new(kind: Interpolation2d, x: &[f64], y: &[f64], f: &[Vec<f64>]) -> Self {
        let kind1 = match kind {
            Interpolation2d::Bicubic => Interpolation1d::Natural,
            Interpolation2d::Bilinear => Interpolation1d::Linear,
        };
        let (nx, ny) = (x.len(), y.len());
        // Spline each row in y: rows[i][j] = coefficients (in dy) of row i on y-cell j.
        let rows: Vec<Vec<[f64; 4]>> = f.iter().map(|row| cells_1d(kind1, y, row)).collect();
        let mut cells = vec![[[0.0; 4]; 4]; (nx - 1) * (ny - 1)];
        // The x-spline is linear in its data: spline each dy-coefficient column in x.
        for j in 0..ny - 1 {
            for b in 0..4 {
                let column: Vec<f64> = (0..nx).map(|i| rows[i][j][b]).collect();
                for (i, c) in cells_1d(kind1, x, &column).iter().enumerate() {
                    for a in 0..4 {
                        cells[i * (ny - 1) + j][a][b] = c[a];
                    }
                }
            }
        }
        Self {
            x: x.to_vec(),
            y: y.to_vec(),
            cells,
        }
    }

    /// The interpolated value at `(u, v)` (any scalar).
    pub fn eval<D: Scalar>(&self, u: D, v: D) -> D {
        let (i, side_x) = locate(&self.x, u.re());
        let (j, side_y) = locate(&self.y, v.re());
        let c = &self.cells[i * (self.y.len() - 1) + j];
        let dy = v - self.y[j];
        let hy = self.y[j + 1] - self.y[j];
        // Coefficients of the cubic in dx at this y.
        let a: [D; 4] = std::array::from_fn(|k| cubic(c[k].map(D::from), dy, hy, side_y));
        cubic(a, u - self.x[i], self.x[i + 1] - self.x[i], side_x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{first_derivative, second_partial_derivative, Dual64, HyperDual64};

    #[test]
    fn natural_spline_reproduces_a_line_and_interpolates() {
        let x = [0.0, 1.0, 2.5, 4.0];
        let f: Vec<f64> = x.iter().map(|v| 3.0 * v - 1.0).collect();
        let t = Table1d::new(Interpolation1d::Natural, &x, &f);
        for v in [-1.0f64, 0.3, 1.7, 3.9, 6.0] {
            assert!((t.eval(v) - (3.0 * v - 1.0)).abs() < 1e-12);
        }
        let g = [1.0, -2.0, 0.5, 4.0];
        let t = Table1d::new(Interpolation1d::Natural, &x, &g);
        for (xi, gi) in x.iter().zip(g) {
            assert!((t.eval(*xi) - gi).abs() < 1e-12);
        }
        // C2 at the interior breakpoints: one-sided second derivatives agree.
        for k in 1..3 {
            let left = &t.cells[k - 1];
            let h = x[k] - x[k - 1];
            let m_left = 2.0 * left[2] + 6.0 * left[3] * h;
            let m_right = 2.0 * t.cells[k][2];
            assert!((m_left - m_right).abs() < 1e-12);
        }
        // Natural ends.
        assert!(t.cells[0][2].abs() < 1e-15);
    }

    #[test]
    fn natural_spline_converges_at_fourth_order_inside() {
        // Largest error for sin on [0, pi] (natural ends are exact for sin): ratio ~16 per halving.
        let err = |n: usize| {
            let x: Vec<f64> = (0..=n)
                .map(|i| std::f64::consts::PI * i as f64 / n as f64)
                .collect();
            let f: Vec<f64> = x.iter().map(|v| v.sin()).collect();
            let t = Table1d::new(Interpolation1d::Natural, &x, &f);
            (0..=1000)
                .map(|k| {
                    let v = std::f64::consts::PI * k as f64 / 1000.0;
                    (t.eval(v) - v.sin()).abs()
                })
                .fold(0.0, f64::max)
        };
        let ratio = err(20) / err(40);
        assert!(ratio > 12.0 && ratio < 20.0, "ratio {ratio}");
    }

    #[test]
    fn monotone_cubic_does_not_overshoot() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let f = [0.0, 0.0, 1.0, 1.0, 1.0];
        let t = Table1d::new(Interpolation1d::Monotone, &x, &f);
        let mut prev = -1.0;
        for k in 0..=400 {
            let v = t.eval(k as f64 * 0.01);
            assert!((-1e-15..=1.0 + 1e-15).contains(&v) && v >= prev - 1e-15);
            prev = v;
        }
        let n = Table1d::new(Interpolation1d::Natural, &x, &f);
        assert!((0..=400).any(|k| n.eval(k as f64 * 0.01) > 1.0 + 1e-3));
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let x = [0.0, 0.4, 0.8, 0.9, 1.0, 1.2];
        let f = [3.44, 3.44, 3.44, 3.58, 4.44, 3.44];
        for kind in [Interpolation1d::Natural, Interpolation1d::Monotone] {
            let t = Table1d::new(kind, &x, &f);
            for v in [-0.2, 0.3, 0.85, 0.95, 1.1, 1.5] {
                let (_, d) = first_derivative(|z: Dual64| t.eval(z), v);
                let fd = (t.eval(v + 1e-6) - t.eval(v - 1e-6)) / 2e-6;
                assert!((d - fd).abs() < 1e-5, "{kind:?} at {v}: {d} vs {fd}");
            }
        }
    }

    #[test]
    fn bicubic_reproduces_bilinear_products_and_data() {
        let x = [0.0, 0.5, 1.5, 2.0];
        let y = [0.0, 1.0, 3.0];
        let f: Vec<Vec<f64>> = x
            .iter()
            .map(|a| y.iter().map(|b| 2.0 + a - 3.0 * b + 0.5 * a * b).collect())
            .collect();
        let t = Table2d::new(Interpolation2d::Bicubic, &x, &y, &f);
        for (u, v) in [(0.2f64, 0.4f64), (1.7, 2.9), (2.5, -1.0), (-0.5, 4.0)] {
            let exact = 2.0 + u - 3.0 * v + 0.5 * u * v;
            assert!((t.eval(u, v) - exact).abs() < 1e-12, "({u}, {v})");
        }
        let g: Vec<Vec<f64>> = x
            .iter()
            .map(|a| y.iter().map(|b| (a * b).sin() + a * a).collect())
            .collect();
        let t = Table2d::new(Interpolation2d::Bicubic, &x, &y, &g);
        for (i, a) in x.iter().enumerate() {
            for (j, b) in y.iter().enumerate() {
                assert!((t.eval(*a, *b) - g[i][j]).abs() < 1e-12);
            }
        }
        let (u, v) = (0.7, 1.9);
        let du = first_derivative(|z: Dual64| t.eval(z, Dual64::from(v)), u).1;
        let fd = (t.eval(u + 1e-6, v) - t.eval(u - 1e-6, v)) / 2e-6;
        assert!((du - fd).abs() < 1e-6);
        let dv = first_derivative(|z: Dual64| t.eval(Dual64::from(u), z), v).1;
        let fd = (t.eval(u, v + 1e-6) - t.eval(u, v - 1e-6)) / 2e-6;
        assert!((dv - fd).abs() < 1e-6);
        // Mixed second derivative, inside and outside the grid (linear extension).
        for (u, v) in [(0.7f64, 1.9f64), (2.3, 0.4), (-0.2, 3.5)] {
            let (_, _, _, duv) = second_partial_derivative(
                |(a, b): (HyperDual64, HyperDual64)| t.eval(a, b),
                (u, v),
            );
            let h = 1e-4;
            let fd = (t.eval(u + h, v + h) - t.eval(u + h, v - h) - t.eval(u - h, v + h)
                + t.eval(u - h, v - h))
                / (4.0 * h * h);
            assert!((duv - fd).abs() < 1e-5, "({u}, {v}): {duv} vs {fd}");
        }
    }
}
