//! Angle of attack for vertical equilibrium (Eq. 9) at a condition, by a safeguarded Newton
//! iteration with the exact derivative (a convenience for reports, figures and calibration).

use crate::equations_of_motion::vertical_equilibrium_residual;
use crate::error::VehicleError;
use crate::implicit::bracketed_root;
use crate::parameters::VehicleParameters;
use num_dual::Dual64;

/// The angle of attack (rad) in [alpha_min, alpha_max] solving Eq. (9) at altitude `h` (ft),
/// speed `v` (ft/s), throttle `phi` and weight `weight` (lb); `Ok(None)` if the residual has
/// the same sign at both ends of the range (no equilibrium within the model's validity).
pub fn equilibrium_angle_of_attack(
    p: &VehicleParameters,
    h: f64,
    v: f64,
    phi: f64,
    weight: f64,
) -> Result<Option<f64>, VehicleError> {
    let eval = |a: f64| -> Result<(f64, f64), VehicleError> {
        let r = vertical_equilibrium_residual(
            p,
            Dual64::from(h),
            Dual64::from(v),
            Dual64::new(a, 1.0),
            Dual64::from(phi),
            Dual64::from(weight),
        )?;
        Ok((r.re, r.eps))
    };
    let lo = eval(p.alpha_min_rad)?;
    let hi = eval(p.alpha_max_rad)?;
    if lo.0 * hi.0 > 0.0 {
        return Ok(None);
    }
    let mut failure = None;
    let root = bracketed_root(
        |a| match eval(a) {
            Ok(v) => v,
            Err(e) => {
                failure = Some(e);
                (f64::NAN, f64::NAN)
            }
        },
        p.alpha_min_rad,
        p.alpha_max_rad,
    );
    if let Some(e) = failure {
        return Err(e);
    }
    Ok(root)
}
