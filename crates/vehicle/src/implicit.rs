//! Solving a scalar equation r(x) = 0 so that the result carries exact derivatives.
//!
//! The root is found in f64 (safeguarded Newton on a bracket), then lifted to the generic scalar
//! and refined by two Newton steps evaluated in that scalar. Because the lifted start is exact
//! in value, each Newton step doubles the number of correct derivative orders (implicit function
//! theorem): two steps make first, second and third derivatives exact.

use num_dual::DualNum;

/// Finds the root of the monotone function `r` on `[lo, hi]` (f64) by Newton's method safeguarded
/// with bisection; `r` returns (value, derivative). Returns `None` if `r(lo)` and `r(hi)` have the
/// same sign or `r` is not finite.
pub fn bracketed_root(
    mut r: impl FnMut(f64) -> (f64, f64),
    mut lo: f64,
    mut hi: f64,
) -> Option<f64> {
    let (flo, _) = r(lo);
    let (fhi, _) = r(hi);
    if !(flo.is_finite() && fhi.is_finite()) || flo * fhi > 0.0 {
        return None;
    }
    if flo == 0.0 {
        return Some(lo);
    }
    if fhi == 0.0 {
        return Some(hi);
    }
    let increasing = fhi > flo;
    let mut x = 0.5 * (lo + hi);
    for _ in 0..200 {
        let (f, df) = r(x);
        if !f.is_finite() {
            return None;
        }
        if f == 0.0 {
            return Some(x);
        }
        if (f > 0.0) == increasing {
            hi = x;
        } else {
            lo = x;
        }
        let newton = x - f / df;
        let next = if newton.is_finite() && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 1e-14 * x.abs() + 1e-300 || hi - lo <= 1e-14 * lo.abs().max(hi.abs())
        {
            return Some(next);
        }
        x = next;
    }
    Some(x)
}

/// Lifts the f64 root `x0` of `r` to the scalar `D` by two Newton steps in `D`; `r` returns
/// (value, derivative with respect to x) in `D`.
pub fn lift_root<D: DualNum<Primitive = f64> + Copy>(x0: f64, r: impl Fn(D) -> (D, D)) -> D {
    let mut x = D::from(x0);
    for _ in 0..2 {
        let (f, df) = r(x);
        x -= f / df;
    }
    x
}
