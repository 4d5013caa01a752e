//! A second-order forward-mode dual number on plain fixed-size arrays: value, gradient and
//! the symmetric Hessian stored as a packed triangle.
//!
//! [`SecondOrderDual<M, L>`] carries, for a quantity `f(z)` of `M` differentiated inputs `z`,
//! the value `f`, the gradient `df/dz` (`M` entries) and the Hessian `d^2 f/dz^2` as its upper
//! triangle (`L = M (M + 1)/2` entries). It is the same number as num-dual's `Dual2SVec64<M>`
//! (every operation applies the same second-order chain, product and quotient rules), without
//! its `Option`-wrapped nalgebra matrices and without the redundant lower triangle: a `Copy`
//! type of `8 (1 + M + L)` bytes, no heap, no branches on missing derivatives.
//!
//! Stable Rust cannot compute `L` from `M` in a type, so both are parameters; the aliases
//! [`SecondOrderDual1`] ... [`SecondOrderDual12`] name the valid pairs and [`packed_len`]
//! computes `L`. Any other `L` is rejected at compile time when the type is used:
//!
//! ```compile_fail
//! // L = 5 is not 3 (3 + 1)/2 = 6
//! let x = ascent_ode::SecondOrderDual::<3, 5>::constant(1.0);
//! ```
//!
//! # Packed Hessian order
//! `hessian` holds the upper triangle column by column (LAPACK's packed storage with
//! `UPLO = 'U'`): `(0,0), (0,1), (1,1), (0,2), (1,2), (2,2), (0,3), ...`, so entry `(i, j)` with
//! `i <= j` is at `j (j + 1)/2 + i` ([`SecondOrderDual::packed_index`]). The order does not
//! depend on `M`: the triangle of the first `m` inputs is the first `m (m + 1)/2` entries.
//!
//! # Values
//! The value part of every operation is computed exactly as the `f64` code path computes it
//! (`a / b`, `x.powi(n)`, `x.tan()`, fused `mul_add`, ...), so a pass on this type reproduces a
//! value pass bit for bit; derivative parts agree with num-dual's to rounding.
//!
//! Comparisons (`==`, `<`, ...) act on the value only, as in num-dual, so generic code takes
//! the same branches as on `f64`.

// The Hessian kernels are indexed loops over one packed column and the matching gradient
// entries; they read more clearly than zipped iterators and compile to the same code.
#![allow(clippy::needless_range_loop)]

use std::fmt;
use std::iter::{Product, Sum};
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

use num_dual::{Dual2_64, DualNum, DualStruct, Mappable};
use num_traits::{FloatConst, FromPrimitive, Inv, Num, One, Signed, Zero};

/// Number of entries of the packed upper triangle of an `m x m` symmetric matrix,
/// `m (m + 1)/2`: the `L` of [`SecondOrderDual<M, L>`].
pub const fn packed_len(m: usize) -> usize {
    m * (m + 1) / 2
}

/// Value, gradient and Hessian of a quantity with respect to `M` inputs, for exact second
/// derivatives by forward-mode differentiation. `L` must be `M (M + 1)/2` (checked at compile
/// time); use the aliases [`SecondOrderDual1`] ... [`SecondOrderDual12`].
///
/// Implements [`num_dual::DualNum`] with `Primitive = f64`, so it runs any code generic over
/// [`Scalar`](crate::Scalar).
///
/// ```
/// use ascent_ode::SecondOrderDual2;
/// let x = SecondOrderDual2::variable(5.0, 0);
/// let y = SecondOrderDual2::variable(3.0, 1);
/// let z = x * x * y; // x^2 y
/// assert_eq!(z.re, 75.0);
/// assert_eq!(z.gradient, [30.0, 25.0]); // [2xy, x^2]
/// assert_eq!(z.hessian_entry(0, 0), 6.0); // 2y
/// assert_eq!(z.hessian_entry(1, 0), 10.0); // 2x
/// assert_eq!(z.hessian_entry(1, 1), 0.0);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct SecondOrderDual<const M: usize, const L: usize> {
    /// Value.
    pub re: f64,
    /// Gradient: `gradient[i]` is the derivative with respect to input `i`.
    pub gradient: [f64; M],
    /// Upper triangle of the symmetric Hessian, packed column by column: entry `(i, j)`,
    /// `i <= j`, at index `j (j + 1)/2 + i` (see the module documentation).
    pub hessian: [f64; L],
}

macro_rules! aliases {
    ($($name:ident = $m:literal, $l:literal;)*) => {
        $(
            #[doc = concat!("[`SecondOrderDual`] for ", stringify!($m), " inputs (",
                stringify!($l), " packed Hessian entries).")]
            pub type $name = SecondOrderDual<$m, $l>;
        )*
    };
}

aliases! {
    SecondOrderDual1 = 1, 1;
    SecondOrderDual2 = 2, 3;
    SecondOrderDual3 = 3, 6;
    SecondOrderDual4 = 4, 10;
    SecondOrderDual5 = 5, 15;
    SecondOrderDual6 = 6, 21;
    SecondOrderDual7 = 7, 28;
    SecondOrderDual8 = 8, 36;
    SecondOrderDual9 = 9, 45;
    SecondOrderDual10 = 10, 55;
    SecondOrderDual11 = 11, 66;
    SecondOrderDual12 = 12, 78;
}

impl<const M: usize, const L: usize> SecondOrderDual<M, L> {
    /// Compile-time check of the packed length, evaluated when the type is used.
    const PACKED_LEN_OK: () = assert!(
        L == packed_len(M),
        "SecondOrderDual<M, L> needs L = M (M + 1)/2 (use the SecondOrderDualM aliases)"
    );

    /// A number from its parts (`hessian` packed as documented on the type).
    #[inline]
    pub const fn new(re: f64, gradient: [f64; M], hessian: [f64; L]) -> Self {
        let () = Self::PACKED_LEN_OK;
        Self {
            re,
            gradient,
            hessian,
        }
    }

    /// A constant: zero gradient and Hessian.
    #[inline]
    pub const fn constant(value: f64) -> Self {
        Self::new(value, [0.0; M], [0.0; L])
    }

    /// Input `index` (0-based, `< M`) at `value`: gradient `e_index`, zero Hessian.
    ///
    /// # Panics
    /// If `index >= M` (a programming error: the seeding loop and `M` disagree).
    #[inline]
    pub fn variable(value: f64, index: usize) -> Self {
        assert!(
            index < M,
            "input index {index} out of range for a SecondOrderDual of {M} inputs"
        );
        let mut x = Self::constant(value);
        x.gradient[index] = 1.0;
        x
    }

    /// Index of Hessian entry `(i, j)` (either order) in [`hessian`](Self::hessian).
    #[inline]
    pub const fn packed_index(i: usize, j: usize) -> usize {
        let () = Self::PACKED_LEN_OK;
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        j * (j + 1) / 2 + i
    }

    /// The value.
    #[inline]
    pub const fn value(&self) -> f64 {
        self.re
    }

    /// Derivative with respect to input `i`.
    ///
    /// # Panics
    /// If `i >= M`.
    #[inline]
    pub const fn gradient_entry(&self, i: usize) -> f64 {
        self.gradient[i]
    }

    /// Second derivative with respect to inputs `i` and `j` (either order).
    ///
    /// # Panics
    /// If `i >= M` or `j >= M`.
    #[inline]
    pub fn hessian_entry(&self, i: usize, j: usize) -> f64 {
        assert!(
            i < M && j < M,
            "Hessian entry ({i}, {j}) out of range for {M} inputs"
        );
        self.hessian[Self::packed_index(i, j)]
    }

    /// The full symmetric `M x M` Hessian, `[row][column]`.
    pub fn full_hessian(&self) -> [[f64; M]; M] {
        let mut h = [[0.0; M]; M];
        for j in 0..M {
            for i in 0..=j {
                let v = self.hessian[Self::packed_index(i, j)];
                h[i][j] = v;
                h[j][i] = v;
            }
        }
        h
    }

    /// Second-order chain rule for `f(self)` with `f0 = f(x)`, `f1 = f'(x)`, `f2 = f''(x)` at
    /// the value `x`: gradient `f1 g`, Hessian `f1 H + f2 g g'`.
    #[inline]
    fn chain_rule(&self, f0: f64, f1: f64, f2: f64) -> Self {
        let mut r = Self::constant(f0);
        for i in 0..M {
            r.gradient[i] = f1 * self.gradient[i];
        }
        for j in 0..M {
            let c = j * (j + 1) / 2;
            let f2gj = f2 * self.gradient[j];
            for i in 0..=j {
                r.hessian[c + i] = f1 * self.hessian[c + i] + f2gj * self.gradient[i];
            }
        }
        r
    }

    /// Second-order chain rule for `f(a, b)` with value `f0`, first partials `fa`, `fb` and
    /// second partials `faa`, `fab`, `fbb` at the values.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn binary_chain_rule(
        a: &Self,
        b: &Self,
        f0: f64,
        fa: f64,
        fb: f64,
        faa: f64,
        fab: f64,
        fbb: f64,
    ) -> Self {
        let mut r = Self::constant(f0);
        for i in 0..M {
            r.gradient[i] = fa * a.gradient[i] + fb * b.gradient[i];
        }
        for j in 0..M {
            let c = j * (j + 1) / 2;
            let (gaj, gbj) = (a.gradient[j], b.gradient[j]);
            // terms of faa ga ga' + fab (ga gb' + gb ga') + fbb gb gb' in column j
            let (wa, wb) = (faa * gaj + fab * gbj, fab * gaj + fbb * gbj);
            for i in 0..=j {
                r.hessian[c + i] = fa * a.hessian[c + i]
                    + fb * b.hessian[c + i]
                    + wa * a.gradient[i]
                    + wb * b.gradient[i];
            }
        }
        r
    }

    /// `self + rhs`.
    #[inline]
    fn sum_with(mut self, rhs: &Self) -> Self {
        self.re += rhs.re;
        for i in 0..M {
            self.gradient[i] += rhs.gradient[i];
        }
        for k in 0..L {
            self.hessian[k] += rhs.hessian[k];
        }
        self
    }

    /// `self - rhs`.
    #[inline]
    fn difference_with(mut self, rhs: &Self) -> Self {
        self.re -= rhs.re;
        for i in 0..M {
            self.gradient[i] -= rhs.gradient[i];
        }
        for k in 0..L {
            self.hessian[k] -= rhs.hessian[k];
        }
        self
    }

    /// `self * rhs` by the product rule: `H = a Hb + b Ha + ga gb' + gb ga'`.
    #[inline]
    fn product_with(&self, rhs: &Self) -> Self {
        let (a, b) = (self, rhs);
        let mut r = Self::constant(a.re * b.re);
        for i in 0..M {
            r.gradient[i] = a.re * b.gradient[i] + b.re * a.gradient[i];
        }
        for j in 0..M {
            let c = j * (j + 1) / 2;
            let (gaj, gbj) = (a.gradient[j], b.gradient[j]);
            for i in 0..=j {
                r.hessian[c + i] = a.re * b.hessian[c + i]
                    + b.re * a.hessian[c + i]
                    + a.gradient[i] * gbj
                    + b.gradient[i] * gaj;
            }
        }
        r
    }

    /// `self / rhs` by the quotient rule, written for `q = a/b` from `a = q b`:
    /// `gq = (ga - q gb)/b`, `Hq = (Ha - q Hb - gq gb' - gb gq')/b`.
    #[inline]
    fn quotient_with(&self, rhs: &Self) -> Self {
        let (a, b) = (self, rhs);
        let inv = 1.0 / b.re;
        let q = a.re * inv;
        let mut r = Self::constant(a.re / b.re);
        for i in 0..M {
            r.gradient[i] = (a.gradient[i] - q * b.gradient[i]) * inv;
        }
        for j in 0..M {
            let c = j * (j + 1) / 2;
            let (gqj, gbj) = (r.gradient[j], b.gradient[j]);
            for i in 0..=j {
                r.hessian[c + i] = (a.hessian[c + i]
                    - q * b.hessian[c + i]
                    - r.gradient[i] * gbj
                    - b.gradient[i] * gqj)
                    * inv;
            }
        }
        r
    }

    /// `self % rhs` (`f64` remainder, sign of `self`): `self - n rhs` with the integer
    /// `n = trunc(self/rhs)` constant, so its derivatives are those of `self - n rhs` (exact
    /// away from the jumps).
    #[inline]
    fn remainder_with(&self, rhs: &Self) -> Self {
        let r = self.re % rhs.re;
        let n = ((self.re - r) / rhs.re).round();
        let mut out = self.difference_with(&rhs.scaled(n));
        out.re = r;
        out
    }

    /// Every part multiplied by `factor`.
    #[inline]
    fn scaled(mut self, factor: f64) -> Self {
        self.re *= factor;
        for i in 0..M {
            self.gradient[i] *= factor;
        }
        for k in 0..L {
            self.hessian[k] *= factor;
        }
        self
    }

    /// Every part divided by `divisor` (the value exactly as `f64` division).
    #[inline]
    fn divided(self, divisor: f64) -> Self {
        let re = self.re / divisor;
        let mut r = self.scaled(1.0 / divisor);
        r.re = re;
        r
    }

    /// `f0` for the value and the derivatives from num-dual's scalar `Dual2_64` evaluation of
    /// the same function at the value (for the spherical Bessel functions).
    #[inline]
    fn chain_from_scalar(&self, f0: f64, d: Dual2_64) -> Self {
        self.chain_rule(f0, d.v1, d.v2)
    }

    #[inline]
    fn scalar_seed(&self) -> Dual2_64 {
        Dual2_64::from_re(self.re).derivative()
    }
}

impl<const M: usize, const L: usize> Default for SecondOrderDual<M, L> {
    #[inline]
    fn default() -> Self {
        Self::constant(0.0)
    }
}

impl<const M: usize, const L: usize> From<f64> for SecondOrderDual<M, L> {
    #[inline]
    fn from(value: f64) -> Self {
        Self::constant(value)
    }
}

/* binary operators between dual numbers: by value and by reference */

macro_rules! binary_op {
    ($trt:ident, $mth:ident, $imp:ident) => {
        impl<const M: usize, const L: usize> $trt for SecondOrderDual<M, L> {
            type Output = Self;
            #[inline]
            fn $mth(self, rhs: Self) -> Self {
                self.$imp(&rhs)
            }
        }

        impl<const M: usize, const L: usize> $trt<&SecondOrderDual<M, L>>
            for SecondOrderDual<M, L>
        {
            type Output = Self;
            #[inline]
            fn $mth(self, rhs: &Self) -> Self {
                self.$imp(rhs)
            }
        }

        impl<const M: usize, const L: usize> $trt<SecondOrderDual<M, L>>
            for &SecondOrderDual<M, L>
        {
            type Output = SecondOrderDual<M, L>;
            #[inline]
            fn $mth(self, rhs: SecondOrderDual<M, L>) -> SecondOrderDual<M, L> {
                (*self).$imp(&rhs)
            }
        }

        impl<const M: usize, const L: usize> $trt<&SecondOrderDual<M, L>>
            for &SecondOrderDual<M, L>
        {
            type Output = SecondOrderDual<M, L>;
            #[inline]
            fn $mth(self, rhs: &SecondOrderDual<M, L>) -> SecondOrderDual<M, L> {
                (*self).$imp(rhs)
            }
        }
    };
}

binary_op!(Add, add, sum_with);
binary_op!(Sub, sub, difference_with);
binary_op!(Mul, mul, product_with);
binary_op!(Div, div, quotient_with);
binary_op!(Rem, rem, remainder_with);

macro_rules! assign_op {
    ($trt:ident, $mth:ident, $imp:ident) => {
        impl<const M: usize, const L: usize> $trt for SecondOrderDual<M, L> {
            #[inline]
            fn $mth(&mut self, rhs: Self) {
                *self = (*self).$imp(&rhs);
            }
        }

        impl<const M: usize, const L: usize> $trt<&SecondOrderDual<M, L>>
            for SecondOrderDual<M, L>
        {
            #[inline]
            fn $mth(&mut self, rhs: &Self) {
                *self = (*self).$imp(rhs);
            }
        }
    };
}

assign_op!(AddAssign, add_assign, sum_with);
assign_op!(SubAssign, sub_assign, difference_with);
assign_op!(MulAssign, mul_assign, product_with);
assign_op!(DivAssign, div_assign, quotient_with);
assign_op!(RemAssign, rem_assign, remainder_with);

impl<const M: usize, const L: usize> Neg for SecondOrderDual<M, L> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self.scaled(-1.0)
    }
}

impl<const M: usize, const L: usize> Neg for &SecondOrderDual<M, L> {
    type Output = SecondOrderDual<M, L>;
    #[inline]
    fn neg(self) -> SecondOrderDual<M, L> {
        (*self).scaled(-1.0)
    }
}

/* operators with f64 (the constant on either side) */

impl<const M: usize, const L: usize> AddAssign<f64> for SecondOrderDual<M, L> {
    #[inline]
    fn add_assign(&mut self, rhs: f64) {
        self.re += rhs;
    }
}

impl<const M: usize, const L: usize> SubAssign<f64> for SecondOrderDual<M, L> {
    #[inline]
    fn sub_assign(&mut self, rhs: f64) {
        self.re -= rhs;
    }
}

impl<const M: usize, const L: usize> MulAssign<f64> for SecondOrderDual<M, L> {
    #[inline]
    fn mul_assign(&mut self, rhs: f64) {
        *self = self.scaled(rhs);
    }
}

impl<const M: usize, const L: usize> DivAssign<f64> for SecondOrderDual<M, L> {
    #[inline]
    fn div_assign(&mut self, rhs: f64) {
        *self = self.divided(rhs);
    }
}

impl<const M: usize, const L: usize> RemAssign<f64> for SecondOrderDual<M, L> {
    #[inline]
    fn rem_assign(&mut self, rhs: f64) {
        *self = self.remainder_with(&Self::constant(rhs));
    }
}

macro_rules! scalar_op {
    ($trt:ident, $mth:ident, $assign:ident) => {
        impl<const M: usize, const L: usize> $trt<f64> for SecondOrderDual<M, L> {
            type Output = Self;
            #[inline]
            fn $mth(mut self, rhs: f64) -> Self {
                self.$assign(rhs);
                self
            }
        }

        impl<const M: usize, const L: usize> $trt<f64> for &SecondOrderDual<M, L> {
            type Output = SecondOrderDual<M, L>;
            #[inline]
            fn $mth(self, rhs: f64) -> SecondOrderDual<M, L> {
                let mut r = *self;
                r.$assign(rhs);
                r
            }
        }
    };
}

scalar_op!(Add, add, add_assign);
scalar_op!(Sub, sub, sub_assign);
scalar_op!(Mul, mul, mul_assign);
scalar_op!(Div, div, div_assign);
scalar_op!(Rem, rem, rem_assign);

impl<const M: usize, const L: usize> Add<SecondOrderDual<M, L>> for f64 {
    type Output = SecondOrderDual<M, L>;
    #[inline]
    fn add(self, mut rhs: SecondOrderDual<M, L>) -> SecondOrderDual<M, L> {
        rhs.re += self;
        rhs
    }
}

impl<const M: usize, const L: usize> Sub<SecondOrderDual<M, L>> for f64 {
    type Output = SecondOrderDual<M, L>;
    #[inline]
    fn sub(self, rhs: SecondOrderDual<M, L>) -> SecondOrderDual<M, L> {
        let mut r = -rhs;
        r.re = self - rhs.re;
        r
    }
}

impl<const M: usize, const L: usize> Mul<SecondOrderDual<M, L>> for f64 {
    type Output = SecondOrderDual<M, L>;
    #[inline]
    fn mul(self, rhs: SecondOrderDual<M, L>) -> SecondOrderDual<M, L> {
        let mut r = rhs.scaled(self);
        r.re = self * rhs.re;
        r
    }
}

impl<const M: usize, const L: usize> Div<SecondOrderDual<M, L>> for f64 {
    type Output = SecondOrderDual<M, L>;
    #[inline]
    fn div(self, rhs: SecondOrderDual<M, L>) -> SecondOrderDual<M, L> {
        SecondOrderDual::constant(self).quotient_with(&rhs)
    }
}

/* num-traits */

impl<const M: usize, const L: usize> Zero for SecondOrderDual<M, L> {
    #[inline]
    fn zero() -> Self {
        Self::constant(0.0)
    }

    /// True when the value is zero (derivatives not considered, as in num-dual).
    #[inline]
    fn is_zero(&self) -> bool {
        self.re == 0.0
    }
}

impl<const M: usize, const L: usize> One for SecondOrderDual<M, L> {
    #[inline]
    fn one() -> Self {
        Self::constant(1.0)
    }

    /// True when the value is one (derivatives not considered, as in num-dual).
    #[inline]
    fn is_one(&self) -> bool {
        self.re == 1.0
    }
}

impl<const M: usize, const L: usize> Num for SecondOrderDual<M, L> {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;

    /// A constant parsed as an `f64`.
    fn from_str_radix(s: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
        <f64 as Num>::from_str_radix(s, radix).map(Self::constant)
    }
}

/// Signs act on the value, as in num-dual: `abs` is `self` or `-self`.
impl<const M: usize, const L: usize> Signed for SecondOrderDual<M, L> {
    #[inline]
    fn abs(&self) -> Self {
        if self.is_positive() {
            *self
        } else {
            -*self
        }
    }

    #[inline]
    fn abs_sub(&self, other: &Self) -> Self {
        if self.re > other.re {
            self - other
        } else {
            Self::zero()
        }
    }

    #[inline]
    fn signum(&self) -> Self {
        if self.is_positive() {
            Self::one()
        } else if self.is_zero() {
            Self::zero()
        } else {
            -Self::one()
        }
    }

    #[inline]
    fn is_positive(&self) -> bool {
        self.re.is_sign_positive()
    }

    #[inline]
    fn is_negative(&self) -> bool {
        self.re.is_sign_negative()
    }
}

impl<const M: usize, const L: usize> Inv for SecondOrderDual<M, L> {
    type Output = Self;
    #[inline]
    fn inv(self) -> Self {
        self.recip()
    }
}

impl<const M: usize, const L: usize> Sum for SecondOrderDual<M, L> {
    #[inline]
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + x)
    }
}

impl<'a, const M: usize, const L: usize> Sum<&'a SecondOrderDual<M, L>> for SecondOrderDual<M, L> {
    #[inline]
    fn sum<I: Iterator<Item = &'a Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + x)
    }
}

impl<const M: usize, const L: usize> Product for SecondOrderDual<M, L> {
    #[inline]
    fn product<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * x)
    }
}

impl<'a, const M: usize, const L: usize> Product<&'a SecondOrderDual<M, L>>
    for SecondOrderDual<M, L>
{
    #[inline]
    fn product<I: Iterator<Item = &'a Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * x)
    }
}

macro_rules! from_primitive {
    ($($mth:ident: $t:ty),*) => {
        /// Constants converted as `f64` converts them.
        impl<const M: usize, const L: usize> FromPrimitive for SecondOrderDual<M, L> {
            $(
                #[inline]
                fn $mth(n: $t) -> Option<Self> {
                    f64::$mth(n).map(Self::constant)
                }
            )*
        }
    };
}

from_primitive!(
    from_isize: isize, from_i8: i8, from_i16: i16, from_i32: i32, from_i64: i64,
    from_i128: i128, from_usize: usize, from_u8: u8, from_u16: u16, from_u32: u32,
    from_u64: u64, from_u128: u128, from_f32: f32, from_f64: f64
);

macro_rules! float_const {
    ($($name:ident),*) => {
        impl<const M: usize, const L: usize> FloatConst for SecondOrderDual<M, L> {
            $(
                #[inline]
                fn $name() -> Self {
                    Self::constant(f64::$name())
                }
            )*
        }
    };
}

float_const!(
    E,
    FRAC_1_PI,
    FRAC_1_SQRT_2,
    FRAC_2_PI,
    FRAC_2_SQRT_PI,
    FRAC_PI_2,
    FRAC_PI_3,
    FRAC_PI_4,
    FRAC_PI_6,
    FRAC_PI_8,
    LN_10,
    LN_2,
    LOG10_E,
    LOG2_E,
    PI,
    SQRT_2,
    TAU,
    LOG10_2,
    LOG2_10
);

/* comparisons: on the value only */

impl<const M: usize, const L: usize> PartialEq for SecondOrderDual<M, L> {
    #[inline]
    fn eq(&self, other: &Self) -> bool {
        self.re == other.re
    }
}

impl<const M: usize, const L: usize> PartialEq<f64> for SecondOrderDual<M, L> {
    #[inline]
    fn eq(&self, other: &f64) -> bool {
        self.re == *other
    }
}

impl<const M: usize, const L: usize> PartialOrd for SecondOrderDual<M, L> {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        self.re.partial_cmp(&other.re)
    }
}

impl<const M: usize, const L: usize> PartialOrd<f64> for SecondOrderDual<M, L> {
    #[inline]
    fn partial_cmp(&self, other: &f64) -> Option<std::cmp::Ordering> {
        self.re.partial_cmp(other)
    }
}

/* num-dual structure traits */

impl<const M: usize, const L: usize> DualStruct for SecondOrderDual<M, L> {
    type Real = f64;
    type Inner = f64;
    #[inline]
    fn re(&self) -> f64 {
        self.re
    }
    #[inline]
    fn from_inner(inner: &f64) -> Self {
        Self::constant(*inner)
    }
}

impl<const M: usize, const L: usize> Mappable<Self> for SecondOrderDual<M, L> {
    type Output<O> = O;
    #[inline]
    fn map_dual<G: Fn(Self) -> O, O>(self, g: G) -> O {
        g(self)
    }
}

/// `re + [gradient]ε + [[Hessian rows]]ε²`; number formatting options (precision, ...) apply
/// to every entry.
impl<const M: usize, const L: usize> fmt::Display for SecondOrderDual<M, L> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.re, f)?;
        f.write_str(" + [")?;
        for (i, g) in self.gradient.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            fmt::Display::fmt(g, f)?;
        }
        f.write_str("]ε + [")?;
        for i in 0..M {
            f.write_str(if i > 0 { ", [" } else { "[" })?;
            for j in 0..M {
                if j > 0 {
                    f.write_str(", ")?;
                }
                fmt::Display::fmt(&self.hessian[Self::packed_index(i, j)], f)?;
            }
            f.write_str("]")?;
        }
        f.write_str("]ε²")
    }
}

/* the elementary functions: one second-order chain rule each */

impl<const M: usize, const L: usize> DualNum for SecondOrderDual<M, L> {
    type Primitive = f64;

    const NDERIV: usize = 2;

    type InnerDual = f64;

    #[inline]
    fn from_re(re: f64) -> Self {
        Self::constant(re)
    }

    #[inline]
    fn scale(self, factor: &f64) -> Self {
        self * *factor
    }

    #[inline]
    fn recip(&self) -> Self {
        let f0 = 1.0 / self.re;
        let f1 = -f0 * f0;
        self.chain_rule(f0, f1, -2.0 * f1 * f0)
    }

    #[inline]
    fn powi(&self, n: i32) -> Self {
        match n {
            0 => Self::one(),
            1 => *self,
            _ => {
                let x = self.re;
                let nf = f64::from(n);
                self.chain_rule(
                    x.powi(n),
                    nf * x.powi(n - 1),
                    nf * (nf - 1.0) * x.powi(n - 2),
                )
            }
        }
    }

    #[inline]
    fn powf(&self, n: f64) -> Self {
        if n == 0.0 {
            Self::one()
        } else if n == 1.0 {
            *self
        } else {
            let x = self.re;
            let pow2 = x.powf(n - 2.0);
            self.chain_rule(x.powf(n), n * pow2 * x, n * (n - 1.0) * pow2)
        }
    }

    #[inline]
    fn sqrt(&self) -> Self {
        let rec = 1.0 / self.re;
        let f0 = self.re.sqrt();
        let f1 = 0.5 * f0 * rec;
        self.chain_rule(f0, f1, -0.5 * f1 * rec)
    }

    #[inline]
    fn cbrt(&self) -> Self {
        let rec = 1.0 / self.re;
        let f0 = self.re.cbrt();
        let f1 = f0 * rec * (1.0 / 3.0);
        self.chain_rule(f0, f1, f1 * rec * (1.0 / 3.0 - 1.0))
    }

    #[inline]
    fn exp(&self) -> Self {
        let f = self.re.exp();
        self.chain_rule(f, f, f)
    }

    #[inline]
    fn exp2(&self) -> Self {
        let ln2 = std::f64::consts::LN_2;
        let f0 = self.re.exp2();
        self.chain_rule(f0, f0 * ln2, f0 * ln2 * ln2)
    }

    #[inline]
    fn exp_m1(&self) -> Self {
        let f1 = self.re.exp();
        self.chain_rule(self.re.exp_m1(), f1, f1)
    }

    #[inline]
    fn ln(&self) -> Self {
        let rec = 1.0 / self.re;
        self.chain_rule(self.re.ln(), rec, -rec * rec)
    }

    #[inline]
    fn log(&self, base: f64) -> Self {
        let rec = 1.0 / self.re;
        let f1 = rec / base.ln();
        self.chain_rule(self.re.log(base), f1, -f1 * rec)
    }

    #[inline]
    fn log2(&self) -> Self {
        let rec = 1.0 / self.re;
        let f1 = rec / std::f64::consts::LN_2;
        self.chain_rule(self.re.log2(), f1, -f1 * rec)
    }

    #[inline]
    fn log10(&self) -> Self {
        let rec = 1.0 / self.re;
        let f1 = rec / std::f64::consts::LN_10;
        self.chain_rule(self.re.log10(), f1, -f1 * rec)
    }

    #[inline]
    fn ln_1p(&self) -> Self {
        let rec = 1.0 / (self.re + 1.0);
        self.chain_rule(self.re.ln_1p(), rec, -rec * rec)
    }

    #[inline]
    fn sin(&self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain_rule(s, c, -s)
    }

    #[inline]
    fn cos(&self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain_rule(c, -s, -c)
    }

    #[inline]
    fn tan(&self) -> Self {
        let t = self.re.tan();
        let f1 = 1.0 + t * t;
        self.chain_rule(t, f1, 2.0 * t * f1)
    }

    #[inline]
    fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain_rule(s, c, -s), self.chain_rule(c, -s, -c))
    }

    #[inline]
    fn asin(&self) -> Self {
        let x = self.re;
        let rec = 1.0 / (1.0 - x * x);
        let f1 = rec.sqrt();
        self.chain_rule(x.asin(), f1, x * f1 * rec)
    }

    #[inline]
    fn acos(&self) -> Self {
        let x = self.re;
        let rec = 1.0 / (1.0 - x * x);
        let f1 = -rec.sqrt();
        self.chain_rule(x.acos(), f1, x * f1 * rec)
    }

    #[inline]
    fn atan(&self) -> Self {
        let x = self.re;
        let rec = 1.0 / (1.0 + x * x);
        self.chain_rule(x.atan(), rec, -2.0 * x * rec * rec)
    }

    /// `atan2(self, other)` (`self` = y, `other` = x) by the two-argument chain rule with
    /// `d/dy = x/r^2`, `d/dx = -y/r^2`: defined everywhere but the origin, including `x = 0`.
    #[inline]
    fn atan2(&self, other: Self) -> Self {
        let (y, x) = (self.re, other.re);
        let inv = 1.0 / (x * x + y * y);
        let inv2 = inv * inv;
        let (fyy, fxy) = (-2.0 * x * y * inv2, (y * y - x * x) * inv2);
        Self::binary_chain_rule(self, &other, y.atan2(x), x * inv, -y * inv, fyy, fxy, -fyy)
    }

    #[inline]
    fn sinh(&self) -> Self {
        let (s, c) = (self.re.sinh(), self.re.cosh());
        self.chain_rule(s, c, s)
    }

    #[inline]
    fn cosh(&self) -> Self {
        let (s, c) = (self.re.sinh(), self.re.cosh());
        self.chain_rule(c, s, c)
    }

    /// `tanh' = 1/cosh^2` (no cancellation in `1 - tanh^2` for large arguments).
    #[inline]
    fn tanh(&self) -> Self {
        let t = self.re.tanh();
        let c = self.re.cosh();
        let f1 = 1.0 / (c * c);
        self.chain_rule(t, f1, -2.0 * t * f1)
    }

    #[inline]
    fn asinh(&self) -> Self {
        let x = self.re;
        let rec = 1.0 / (1.0 + x * x);
        let f1 = rec.sqrt();
        self.chain_rule(x.asinh(), f1, -x * f1 * rec)
    }

    #[inline]
    fn acosh(&self) -> Self {
        let x = self.re;
        let rec = 1.0 / (x * x - 1.0);
        let f1 = rec.sqrt();
        self.chain_rule(x.acosh(), f1, -x * f1 * rec)
    }

    #[inline]
    fn atanh(&self) -> Self {
        let x = self.re;
        let rec = 1.0 / (1.0 - x * x);
        self.chain_rule(x.atanh(), rec, 2.0 * x * rec * rec)
    }

    /// Value as `f64::sph_j0`; derivatives from num-dual's scalar second-order evaluation.
    #[inline]
    fn sph_j0(&self) -> Self {
        self.chain_from_scalar(self.re.sph_j0(), self.scalar_seed().sph_j0())
    }

    /// Value as `f64::sph_j1`; derivatives from num-dual's scalar second-order evaluation.
    #[inline]
    fn sph_j1(&self) -> Self {
        self.chain_from_scalar(self.re.sph_j1(), self.scalar_seed().sph_j1())
    }

    /// Value as `f64::sph_j2`; derivatives from num-dual's scalar second-order evaluation.
    #[inline]
    fn sph_j2(&self) -> Self {
        self.chain_from_scalar(self.re.sph_j2(), self.scalar_seed().sph_j2())
    }

    /// `self * a + b`, the value fused as `f64::mul_add`.
    #[inline]
    fn mul_add(&self, a: Self, b: Self) -> Self {
        let mut r = self.product_with(&a).sum_with(&b);
        r.re = self.re.mul_add(a.re, b.re);
        r
    }

    /// `self^exp` for a dual exponent (`self > 0`) by the two-argument chain rule.
    #[inline]
    fn powd(&self, exp: Self) -> Self {
        let (x, y) = (self.re, exp.re);
        let f0 = x.powf(y);
        let (ln, inv) = (x.ln(), 1.0 / x);
        let fx = y * f0 * inv;
        Self::binary_chain_rule(
            self,
            &exp,
            f0,
            fx,
            f0 * ln,
            (y - 1.0) * fx * inv,
            f0 * inv * (1.0 + y * ln),
            f0 * ln * ln,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::Method;
    use crate::step_sequence::StepSequence;
    use crate::system::{OdeSystem, RhsError, Scalar};
    use num_dual::{Derivative, Dual2SVec64};

    const N: usize = 4;
    type Ours = SecondOrderDual4;
    type Reference = Dual2SVec64<N>;

    /// Value, gradient and full Hessian.
    type Parts = (f64, [f64; N], [[f64; N]; N]);

    fn parts_of_reference(d: &Reference) -> Parts {
        let mut g = [0.0; N];
        let mut h = [[0.0; N]; N];
        if let Derivative(Some(v)) = &d.v1 {
            for i in 0..N {
                g[i] = v[i];
            }
        }
        if let Derivative(Some(v)) = &d.v2 {
            for i in 0..N {
                for j in 0..N {
                    h[i][j] = v[(i, j)];
                }
            }
        }
        (d.re, g, h)
    }

    fn parts_of_ours(d: &Ours) -> Parts {
        (d.re, d.gradient, d.full_hessian())
    }

    fn seeded<D: Scalar>(x: &[f64; N], seed: impl Fn(f64, usize) -> D) -> [D; N] {
        std::array::from_fn(|i| seed(x[i], i))
    }

    fn reference_at(f: fn(&[Reference]) -> Reference, x: &[f64; N]) -> Parts {
        let z = seeded(x, |v, i| Reference::from_re(v).derivative(i));
        parts_of_reference(&f(&z))
    }

    fn ours_at(f: fn(&[Ours]) -> Ours, x: &[f64; N]) -> Parts {
        let z = seeded(x, Ours::variable);
        parts_of_ours(&f(&z))
    }

    /// `|a - b| <= tol |b|` (entry by entry; a zero entry must be exactly zero).
    fn assert_close(what: &str, a: f64, b: f64, tol: f64) {
        assert!(
            (a - b).abs() <= tol * b.abs(),
            "{what}: {a:e} vs {b:e} (difference {:e})",
            (a - b).abs()
        );
    }

    fn assert_parts_close(name: &str, ours: &Parts, reference: &Parts, tol: f64) {
        assert_close(&format!("{name} value"), ours.0, reference.0, tol);
        let gscale = reference.1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let hscale = reference
            .2
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            gscale > 0.1 && hscale > 0.1,
            "{name}: trivial test function"
        );
        for i in 0..N {
            assert_close(
                &format!("{name} gradient {i}"),
                ours.1[i],
                reference.1[i],
                tol,
            );
            for j in 0..N {
                assert_close(
                    &format!("{name} Hessian ({i}, {j})"),
                    ours.2[i][j],
                    reference.2[i][j],
                    tol,
                );
            }
        }
    }

    /// The test point: x0, x1 in (-1, 1) with x0 x3, x1 x3 in (-1, 1); x2 > 1.
    const X: [f64; N] = [0.4, -0.3, 1.7, 0.25];

    /// Every operator, assignment, conversion, sum/product, power and sign function.
    #[allow(clippy::op_ref)] // the operators taking `&D` are part of what is tested
    fn arithmetic<D: Scalar>(x: &[D]) -> D {
        let (a, b, c, d) = (x[0], x[1], x[2], x[3]);
        let mut s = a * b + c / d - a * c.recip();
        s = s + &b - &c;
        s = s * &d / &a;
        s = s + a * 2.5 - b / 3.0 + (c + 1.5) - (d - 0.5);
        s += c * b;
        s -= a / c;
        s *= d + 2.0;
        s /= a + 1.0;
        s += 1.0;
        s -= 0.25;
        s *= 1.5;
        s /= 2.0;
        s = s + a.powi(0) + b.powi(1) + c.powi(2) + d.powi(3) + c.powi(-3) + a.powi(5);
        s = s + c.powf(0.0) * a + c.powf(1.0) * b + c.powf(2.0) + c.powf(2.5);
        s = s + (c * d * d).powf(-1.3) + c.powf(0.5) * d;
        s = s + c.sqrt() * a + (a * b).cbrt() + c.cbrt() + a.mul_add(b, c) + d * 3.0;
        s = s + (c * a).inv() + (a - c).abs() * b + a.abs() * d + b.abs() * c;
        s = s + b.signum() * c + a.signum() * d + a.abs_sub(&b) * c + b.abs_sub(&a);
        s = s + x.iter().copied().sum::<D>() * a + x.iter().copied().product::<D>();
        s = s + D::from(2.0) * a + D::from_f64(0.5).unwrap() * b + D::from_i32(3).unwrap() * c;
        s = s + D::one() * d - D::zero() + (-a) * b;
        // comparisons act on the value: both types take the same branches
        if a > b && c > 1.0 && d < 0.5 && a != b {
            s *= a;
        } else {
            s *= b;
        }
        s
    }

    fn exponentials_and_logarithms<D: Scalar>(x: &[D]) -> D {
        let (a, b, c, d) = (x[0], x[1], x[2], x[3]);
        (a * b).exp()
            + (b * c).exp2()
            + (c * d).exp_m1()
            + (c * a).ln()
            + (c * d).log(3.0)
            + (c + d).log2() * a
            + (d * c).log10() * b
            + (a * b).ln_1p()
            + c.powd(d)
            + (c + a).powd(b * d)
            + (a * c).powd(D::from(2.0))
    }

    fn trigonometric<D: Scalar>(x: &[D]) -> D {
        let (a, b, c, d) = (x[0], x[1], x[2], x[3]);
        let (s, co) = (a * b + c).sin_cos();
        a.sin() * b.cos()
            + (c * d).tan()
            + c.tan() * a
            + s * co * d
            + (a * d).asin() * c
            + (b * d).acos() * c
            + (c * d).atan() * b
            + b.atan2(a) * c
            + a.atan2(b * d)
            + b.atan2(-c) * d
            + (-a).atan2(-c * b)
    }

    fn hyperbolic<D: Scalar>(x: &[D]) -> D {
        let (a, b, c, d) = (x[0], x[1], x[2], x[3]);
        (a * c).sinh() * b.cosh()
            + (c * d).tanh()
            + (c * 4.0).tanh() * a
            + (a * b).asinh()
            + (c + d).acosh() * b
            + (a * d).atanh() * c
            + (b * c * 0.3).atanh()
    }

    fn spherical_bessel<D: Scalar>(x: &[D]) -> D {
        let (a, b, c, d) = (x[0], x[1], x[2], x[3]);
        // the closed forms (sin x / x, ...) cancel badly for small |x| (to ~1e-11 at
        // x = 0.15 in both implementations), so the arguments are >= 1 in magnitude, except z,
        // which is exactly zero at X: the small-argument branches
        let z = (a - 0.4) * c + (b + 0.3) * d * 10.0;
        (c * d * 4.0).sph_j0()
            + (a * c * 3.0).sph_j1() * b
            + (c + d).sph_j2()
            + (a * b * 10.0).sph_j0() * d
            + z.sph_j0() * c
            + z.sph_j1() * d
            + z.sph_j2() * a
    }

    /// A smooth mix (used for the finite-difference check).
    fn mixed<D: Scalar>(x: &[D]) -> D {
        let (a, b, c, d) = (x[0], x[1], x[2], x[3]);
        let rho = (a * (-0.7)).exp() * 1.2;
        let (sa, ca) = (b * 0.5).sin_cos();
        rho * c * c / (d + 1.0) * sa + (c * ca).sqrt() * a.atan() - (b * d).tanh() / c
            + (a * a + c).ln() * d.powi(3)
    }

    #[test]
    fn agrees_with_num_dual_dual2svec() {
        type Case = (
            &'static str,
            fn(&[Reference]) -> Reference,
            fn(&[Ours]) -> Ours,
        );
        let cases: [Case; 6] = [
            ("arithmetic", arithmetic, arithmetic),
            (
                "exponentials",
                exponentials_and_logarithms,
                exponentials_and_logarithms,
            ),
            ("trigonometric", trigonometric, trigonometric),
            ("hyperbolic", hyperbolic, hyperbolic),
            ("spherical Bessel", spherical_bessel, spherical_bessel),
            ("mixed", mixed, mixed),
        ];
        let other_point = [0.2, 0.6, 2.3, 0.35]; // takes the other branch in `arithmetic`
        for (name, f_ref, f_ours) in cases {
            for x in [X, other_point] {
                let reference = reference_at(f_ref, &x);
                let ours = ours_at(f_ours, &x);
                assert_parts_close(name, &ours, &reference, 1e-13);
            }
        }
    }

    #[test]
    fn atan2_on_the_vertical_axis() {
        // num-dual's atan2 is atan(y/x), undefined derivatives at x = 0; compare with
        // atan2(y, x) = pi/2 - atan(x/y) for y > 0 there.
        fn ours<D: Scalar>(x: &[D]) -> D {
            (x[0] * x[2]).atan2(x[1] - 0.3) * x[3]
        }
        fn reference<D: Scalar>(x: &[D]) -> D {
            (-((x[1] - 0.3) / (x[0] * x[2])).atan() + std::f64::consts::FRAC_PI_2) * x[3]
        }
        let x = [0.4, 0.3, 1.7, 0.25]; // x[1] - 0.3 == 0 exactly
        let ours = ours_at(ours, &x);
        let reference = reference_at(reference, &x);
        assert_parts_close("atan2 at x = 0", &ours, &reference, 1e-13);
    }

    #[test]
    #[allow(clippy::op_ref)] // `Rem<&Self>` is part of what is tested
    fn remainder_is_the_shifted_argument() {
        // u % v = u - n v with n = trunc(u/v), so the derivatives are those of u - n v
        fn u<D: Scalar>(x: &[D]) -> D {
            x[0] * x[2] * 20.0 + x[1].exp()
        }
        fn v<D: Scalar>(x: &[D]) -> D {
            x[2].sin() + x[3]
        }
        let z = seeded(&X, Ours::variable);
        let (uz, vz) = (u(&z), v(&z));
        let n = (uz.re / vz.re).trunc();
        assert!(n >= 5.0, "the remainder is not trivial: n = {n}");
        let shifted = parts_of_ours(&(uz - vz * n));
        for (name, r) in [
            ("rem", uz % vz),
            ("rem by reference", uz % &vz),
            ("rem_assign", {
                let mut w = uz;
                w %= vz;
                w
            }),
        ] {
            assert_eq!(r.re, uz.re % vz.re, "{name} value");
            assert_parts_close(name, &parts_of_ours(&r), &shifted, 1e-15);
        }
        // by a constant: the derivatives are those of u
        let r = uz % 0.3;
        assert_eq!(r.re, uz.re % 0.3);
        assert_eq!(r.gradient, uz.gradient);
        assert_eq!(r.hessian, uz.hessian);
    }

    #[test]
    fn hessian_matches_finite_differences_of_the_gradient() {
        let hstep = 1e-5;
        let at = |x: &[f64; N]| ours_at(mixed, x);
        let (f, g, h) = at(&X);
        let hscale = h.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let gscale = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for j in 0..N {
            let mut xp = X;
            let mut xm = X;
            xp[j] += hstep;
            xm[j] -= hstep;
            let (fp, gp, _) = at(&xp);
            let (fm, gm, _) = at(&xm);
            let fd = (fp - fm) / (2.0 * hstep);
            assert!(
                (fd - g[j]).abs() <= 1e-7 * (1.0 + gscale),
                "gradient {j}: {} vs finite difference {fd} (value {f})",
                g[j]
            );
            for i in 0..N {
                let fd = (gp[i] - gm[i]) / (2.0 * hstep);
                assert!(
                    (fd - h[i][j]).abs() <= 1e-7 * (1.0 + hscale),
                    "Hessian ({i}, {j}): {} vs finite difference {fd}",
                    h[i][j]
                );
            }
        }
    }

    #[test]
    fn packed_layout_and_accessors() {
        type D3 = SecondOrderDual3;
        let (x, y, z) = (
            D3::variable(2.0, 0),
            D3::variable(3.0, 1),
            D3::variable(5.0, 2),
        );
        assert_eq!(x.gradient, [1.0, 0.0, 0.0]);
        assert_eq!(x.hessian, [0.0; 6]);
        assert_eq!(D3::constant(4.0).gradient, [0.0; 3]);
        // order (0,0), (0,1), (1,1), (0,2), (1,2), (2,2)
        assert_eq!((x * y).hessian, [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!((y * z).hessian, [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        assert_eq!((z * z).hessian, [0.0, 0.0, 0.0, 0.0, 0.0, 2.0]);
        let w = x * x * y * z; // x^2 y z
        assert_eq!(w.value(), 60.0);
        assert_eq!(w.gradient_entry(0), 60.0); // 2 x y z
        assert_eq!(w.hessian_entry(0, 1), 20.0); // 2 x z
        assert_eq!(w.hessian_entry(1, 0), 20.0);
        assert_eq!(w.hessian_entry(2, 0), 12.0); // 2 x y
        assert_eq!(w.hessian_entry(1, 2), 4.0); // x^2
        assert_eq!(w.hessian_entry(0, 0), 30.0); // 2 y z
        assert_eq!(w.full_hessian()[2][1], 4.0);
        assert_eq!(D3::packed_index(2, 1), 4);
        assert_eq!(packed_len(7), 28);
        assert_eq!(packed_len(12), 78);
        assert_eq!(
            format!("{}", x * y),
            "6 + [3, 2, 0]ε + [[0, 1, 0], [1, 0, 0], [0, 0, 0]]ε²"
        );
        assert_eq!(
            format!("{:.1}", SecondOrderDual1::variable(0.25, 0)),
            "0.2 + [1.0]ε + [[0.0]]ε²"
        );
    }

    #[test]
    fn copy_size_is_the_plain_arrays() {
        assert_eq!(
            std::mem::size_of::<SecondOrderDual<7, 28>>(),
            8 * (1 + 7 + 28)
        );
        assert_eq!(std::mem::size_of::<SecondOrderDual12>(), 8 * (1 + 12 + 78));
    }

    #[test]
    fn constants_on_the_left_and_traits() {
        let a = Ours::variable(0.5, 0) * Ours::variable(2.5, 1);
        for (name, ours, reference) in [
            ("f64 + d", 2.0 + a, a + 2.0),
            ("f64 - d", 2.0 - a, -a + 2.0),
            ("f64 * d", 2.0 * a, a * 2.0),
            ("f64 / d", 2.0 / a, a.recip() * 2.0),
        ] {
            assert_parts_close(
                name,
                &parts_of_ours(&ours),
                &parts_of_ours(&reference),
                1e-15,
            );
        }
        // comparisons and predicates act on the value only
        let b = Ours::constant(1.25);
        assert!(a == b && a == 1.25 && a > Ours::constant(1.0));
        assert!(a >= 1.25);
        assert!(a < 1.3 && a != 1.3);
        assert!(Ours::zero().is_zero() && Ours::one().is_one() && !a.is_zero());
        assert!((-a).is_negative() && a.is_positive());
        assert_eq!((-a).abs().gradient, a.gradient);
        assert_eq!((-a).signum().re, -1.0);
        assert_eq!(Ours::from_u8(7).unwrap().re, 7.0);
        assert_eq!(Ours::from_f32(0.5).unwrap().re, 0.5);
        assert_eq!(Ours::from_str_radix("2.5", 10).unwrap().re, 2.5);
        assert!(Ours::from_str_radix("x", 10).is_err());
        assert_eq!(Ours::PI().re, std::f64::consts::PI);
        assert_eq!(Ours::from_inner(&3.0).re(), 3.0);
        assert_eq!(a.scale(&3.0).hessian, (a * 3.0).hessian);
        assert_eq!(a.map_dual(|d| d.re), a.re);
        let v = [a, b, a];
        assert_eq!(v.iter().sum::<Ours>().re, (a + b + a).re);
        assert_eq!(v.iter().product::<Ours>().gradient, (a * b * a).gradient);
    }

    /// A stiff-ish nonlinear system: 3 states, 1 parameter (with the length: 4 inputs).
    struct Pendulum;

    impl OdeSystem for Pendulum {
        fn state_dim(&self) -> usize {
            3
        }
        fn parameter_dim(&self) -> usize {
            1
        }
        fn rhs<D: Scalar>(&self, t: D, x: &[D], p: &[D], dx: &mut [D]) -> Result<(), RhsError> {
            dx[0] = x[1];
            dx[1] = -x[0].sin() * p[0] - x[1] * x[2].powi(2) * 0.1 + (t * 0.5).cos();
            dx[2] = (x[0] * x[1]).tanh() / (x[2] + 2.0) - x[2].sqrt() * 0.2;
            Ok(())
        }
    }

    #[test]
    fn rk4_pass_reproduces_the_value_pass_and_num_dual() {
        let steps = StepSequence::uniform(Method::Rk4 { steps: 4 }.tableau(), 4);
        let (x0, p, length) = ([0.7, -0.2, 1.3], [2.5], 1.2);
        let values = steps.propagate(&Pendulum, 0.1, length, &x0, &p).unwrap();
        let inputs = [x0[0], x0[1], x0[2], p[0]];
        let z = seeded(&inputs, Ours::variable);
        let (z_ours, z_ours_p) = (z[..3].to_vec(), z[3..].to_vec());
        let ours = steps
            .propagate(&Pendulum, 0.1, Ours::constant(length), &z[..3], &z[3..])
            .unwrap();
        let z = seeded(&inputs, |v, i| Reference::from_re(v).derivative(i));
        let reference = steps
            .propagate(&Pendulum, 0.1, Reference::from_re(length), &z[..3], &z[3..])
            .unwrap();
        for k in 0..3 {
            // the value part is the f64 computation itself
            assert_eq!(ours[k].re, values[k], "state {k} value");
            assert_parts_close(
                &format!("state {k}"),
                &parts_of_ours(&ours[k]),
                &parts_of_reference(&reference[k]),
                1e-12,
            );
        }
        // a fixed length scales the steps by its value: the same numbers bit for bit as the
        // product rule with a constant length, value, gradient and Hessian
        let fixed = steps
            .propagate_fixed_length(&Pendulum, 0.1, length, &z_ours, &z_ours_p)
            .unwrap();
        for k in 0..3 {
            assert_eq!(fixed[k].re.to_bits(), ours[k].re.to_bits(), "state {k}");
            for (a, b) in fixed[k].gradient.iter().zip(&ours[k].gradient) {
                assert_eq!(a.to_bits(), b.to_bits(), "state {k} gradient");
            }
            for (a, b) in fixed[k].hessian.iter().zip(&ours[k].hessian) {
                assert_eq!(a.to_bits(), b.to_bits(), "state {k} Hessian");
            }
        }
    }
}
