//! placeholder
use num_dual::DualNum;
pub fn sq<D: DualNum<Primitive = f64> + Copy>(x: D) -> D { x * x + x.sin() * 2.0 }
#[test]
fn t() { let d = sq(num_dual::Dual64::from_re(1.0).derivative()); assert!((d.eps - (2.0 + 2.0*1f64.cos())).abs() < 1e-14); assert_eq!(sq(1.0f64), 1.0 + 2.0*1f64.sin()); let h = sq(num_dual::HyperDual64::from_re(1.0).derivative1().derivative2()); println!("{}", h.eps1eps2);}
