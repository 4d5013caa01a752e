//! Smooth blends used wherever the model would otherwise switch branches (documented in
//! docs/vehicle-model.md, "Smoothness"). All are C-infinity except [`smoothstep7`], which is C3.

use num_dual::DualNum;

/// Numerically stable softplus `ln(1 + e^x)` (the same analytic function on both branches, so
/// derivatives are continuous).
pub fn softplus<D: DualNum<Primitive = f64> + Copy>(x: D) -> D {
    if x.re() > 0.0 {
        x + (-x).exp().ln_1p()
    } else {
        x.exp().ln_1p()
    }
}

/// Smooth minimum of `a` and `b` with blend width `w` (same units as `a`, `b`):
/// `b - w ln(1 + exp((b - a)/w))`. Equals `min(a, b)` up to `w e^{-|a-b|/w}`, and `min - w ln 2`
/// at `a = b`.
pub fn smooth_min<D: DualNum<Primitive = f64> + Copy>(a: D, b: D, w: f64) -> D {
    b - softplus((b - a) / w) * w
}

/// Septic smoothstep on `t` in [0, 1] (0 below, 1 above): `35t^4 - 84t^5 + 70t^6 - 20t^7`, C3
/// at both ends.
pub fn smoothstep7<D: DualNum<Primitive = f64> + Copy>(t: D) -> D {
    if t.re() <= 0.0 {
        D::from(0.0)
    } else if t.re() >= 1.0 {
        D::from(1.0)
    } else {
        let t4 = t.powi(4);
        t4 * (t * (t * (t * -20.0 + 70.0) - 84.0) + 35.0)
    }
}

/// `ln(r) r / (r - 1)`, smooth through `r = 1` (series there), for `r > 0`.
pub fn r_ln_r_over_r_minus_1<D: DualNum<Primitive = f64> + Copy>(r: D) -> D {
    let x = r - 1.0;
    if x.re().abs() < 1e-3 {
        // r ln r / (r - 1) = 1 + x/2 - x^2/6 + x^3/12 - x^4/20 + ...
        D::from(1.0)
            + x * (D::from(0.5) + x * (D::from(-1.0 / 6.0) + x * (D::from(1.0 / 12.0) - x / 20.0)))
    } else {
        r * r.ln() / x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooth_min_limits() {
        assert!((smooth_min(1.0f64, 5.0, 0.01) - 1.0).abs() < 1e-12);
        assert!((smooth_min(7.0f64, 5.0, 0.01) - 5.0).abs() < 1e-12);
        assert!((smooth_min(5.0f64, 5.0, 0.01) - (5.0 - 0.01 * 2f64.ln())).abs() < 1e-12);
    }

    #[test]
    fn series_matches_closed_form() {
        for r in [1.0005, 0.9995, 1.00099] {
            let closed: f64 = r * f64::ln(r) / (r - 1.0);
            assert!((r_ln_r_over_r_minus_1(r) - closed).abs() < 1e-12);
        }
        let r: f64 = 1.0011;
        let closed = r * r.ln() / (r - 1.0);
        assert!((r_ln_r_over_r_minus_1(r) - closed).abs() < 1e-13);
    }

    #[test]
    fn smoothstep_ends() {
        assert_eq!(smoothstep7(0.0f64), 0.0);
        assert_eq!(smoothstep7(1.0f64), 1.0);
        assert!((smoothstep7(0.5f64) - 0.5).abs() < 1e-15);
    }
}
