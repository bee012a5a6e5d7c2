//! One number type for code that runs both on single `f64`s and on four at once (`f64x4`, one
//! independent problem per lane), so that a formula is written once and each lane of the
//! vector gives the bits of the scalar evaluation.
//!
//! A branch becomes [`Real::select`] of both sides, each computed: that is the scalar branch's
//! value as long as the side not taken has no effect (no side effect, no trap; an infinity or
//! NaN there is discarded). Comparisons are IEEE's ordered ones, false on NaN, like `<` on
//! `f64`. Only correctly rounded operations are used (`+ - * /`, `sqrt`, negation), which SIMD
//! and scalar instructions compute alike; nothing is fused.

use std::ops::{Add, Div, Mul, Neg, Sub};
use wide::{f64x4, CmpGt, CmpLe};

/// `f64` or `f64x4`, with the operations the shared formulas use.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The result of a comparison (`bool`, or a lane mask).
    type Mask: Copy;
    /// `v` in every lane.
    fn splat(v: f64) -> Self;
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    /// `self > o` (false on NaN).
    fn gt(self, o: Self) -> Self::Mask;
    /// `self <= o` (false on NaN).
    fn le(self, o: Self) -> Self::Mask;
    /// `t` where `m` holds, else `f`.
    fn select(m: Self::Mask, t: Self, f: Self) -> Self;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn select(m: bool, t: Self, f: Self) -> Self {
        if m {
            t
        } else {
            f
        }
    }
}

impl Real for f64x4 {
    type Mask = f64x4;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        f64x4::splat(v)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64x4::sqrt(self)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> f64x4 {
        self.cmp_gt(o)
    }
    #[inline(always)]
    fn le(self, o: Self) -> f64x4 {
        self.cmp_le(o)
    }
    #[inline(always)]
    fn select(m: f64x4, t: Self, f: Self) -> Self {
        m.blend(t, f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A formula with both branches and a square root, on both types.
    fn formula<T: Real>(x: T) -> T {
        let beta = x / T::splat(3.0);
        let poly = T::splat(1.0) - beta * T::splat(0.5) + beta * beta * T::splat(0.25);
        let far = T::splat(1.0) / beta;
        let root = x.sqrt();
        T::select(
            x.gt(T::splat(0.0)),
            T::select(beta.le(T::splat(3.0)), poly, far),
            root,
        )
    }

    #[test]
    fn each_lane_is_the_scalar_evaluation_bit_for_bit() {
        let xs = [
            [0.3, 7.5, 9.0, 1e300],
            [-2.0, 0.0, -0.0, f64::NAN],
            [f64::INFINITY, 12.25, 1e-310, 3.0],
        ];
        for x in xs {
            let v = formula(f64x4::new(x)).to_array();
            for l in 0..4 {
                let s = formula(x[l]);
                assert_eq!(
                    v[l].to_bits(),
                    s.to_bits(),
                    "x = {}: {} vs {}",
                    x[l],
                    v[l],
                    s
                );
            }
        }
        // the branches are taken as written: x = 9 is beta = 3 (the polynomial), 12.25 the far
        // side, a negative x the root (NaN), a NaN x the root (NaN)
        assert_eq!(formula(9.0), 1.0 - 1.5 + 2.25);
        assert_eq!(formula(12.25), 1.0 / (12.25 / 3.0));
        assert!(formula(-2.0).is_nan() && formula(f64::NAN).is_nan());
    }
}
