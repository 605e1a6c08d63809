//! The lane type the run step is written against: `f64` (one run) or [`V<N>`] (N runs side by
//! side, one per SIMD lane).
//!
//! Every operation is elementwise and exactly the IEEE 754 operation of the scalar code
//! (`+ - * /`, `sqrt`, `abs`, negation, compares), so a lane of a [`V<N>`] computes the same bits
//! as `f64` whatever the width or the instruction set: correctly rounded `+ - * / sqrt` are the
//! same operation in SSE2, AVX2 and AVX-512, and Rust never contracts `a * b + c` into a fused
//! multiply-add. Branches become masks and [`Lane::select`].
//!
//! [`V<N>`] is a plain `[f64; N]` with `#[inline(always)]` loops over the lanes; instantiated
//! inside a `#[target_feature(enable = "avx512f")]` (or `"avx2"`) function, LLVM turns each loop
//! into one vector instruction (checked in the assembly, see `src/batch/mod.rs`).

// Lane loops index several arrays by the same lane: plain index loops read best here.
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, BitAnd, BitOr, Div, Index, IndexMut, Mul, Neg, Not, Sub};

/// A comparison result per lane: `bool` for `f64`, a lane mask for [`V<N>`].
pub trait Mask: Copy + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self> {
    /// Whether every lane is set.
    fn all(self) -> bool;
    /// Whether lane `i` is set.
    fn test(self, i: usize) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
    #[inline(always)]
    fn test(self, _i: usize) -> bool {
        self
    }
}

/// `WIDTH` f64 values operated on together; see the module docs for the bit-identity rule.
pub trait Lane:
    Copy
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The per-lane comparison result.
    type Mask: Mask;
    /// Number of lanes.
    const WIDTH: usize;
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// Lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// The value of lane `i`.
    fn get(self, i: usize) -> f64;
    /// Sets lane `i` to `v`.
    fn set(&mut self, i: usize, v: f64);
    /// IEEE square root per lane.
    fn sqrt(self) -> Self;
    /// `|x|` per lane (clears the sign bit, as `f64::abs`).
    fn abs(self) -> Self;
    /// `self < other` per lane (false with NaN).
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other` per lane (false with NaN).
    fn le(self, other: Self) -> Self::Mask;
    /// `self > other` per lane (false with NaN).
    fn gt(self, other: Self) -> Self::Mask;
    /// `self >= other` per lane (false with NaN).
    fn ge(self, other: Self) -> Self::Mask;
    /// `if mask { a } else { b }` per lane.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// `2^k` for lanes holding whole numbers `k` in `[-1022, 1023]`, built from the bits.
    fn pow2i(self) -> Self;

    /// `f64::max` for a running peak: the larger of `self` and `v`, `self` if `v` is NaN
    /// (as `f64::max`; the two agree on every input where `self` is not NaN and not both are
    /// zeros of different signs, which the callers' non-negative peaks never are).
    #[inline(always)]
    fn max_peak(self, v: Self) -> Self {
        Self::select(v.gt(self), v, self)
    }

    /// `f64::clamp(self, -limit, limit)`: `-limit` below, `limit` above, NaN stays NaN.
    #[inline(always)]
    fn clamp_sym(self, limit: Self) -> Self {
        let low = -limit;
        let x = Self::select(self.lt(low), low, self);
        Self::select(x.gt(limit), limit, x)
    }

    /// `f64::clamp(self, low, high)` for `low <= high`: `low` below, `high` above, NaN stays
    /// NaN (the semi-active damper's coefficient range).
    #[inline(always)]
    fn clamp_to(self, low: Self, high: Self) -> Self {
        let x = Self::select(self.lt(low), low, self);
        Self::select(x.gt(high), high, x)
    }

    /// `sgn` of [`crate::model::sgn`]: 1, -1, or 0 for zero and NaN.
    #[inline(always)]
    fn sgn(self) -> Self {
        let zero = Self::splat(0.0);
        Self::select(
            self.gt(zero),
            Self::splat(1.0),
            Self::select(self.lt(zero), Self::splat(-1.0), zero),
        )
    }
}

/// A plant's state in lanes: `[L; N]` for a plant of `N` states (the run loop, RK4 and the
/// divergence check are written over it, so a plant with more states reuses them).
pub trait States<L: Lane>: Copy + Index<usize, Output = L> + IndexMut<usize, Output = L> {
    /// Number of states.
    const LEN: usize;
    /// Every state of every lane `v`.
    fn splat(v: f64) -> Self;
}

impl<L: Lane, const N: usize> States<L> for [L; N] {
    const LEN: usize = N;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        [L::splat(v); N]
    }
}

impl Lane for f64 {
    type Mask = bool;
    const WIDTH: usize = 1;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn get(self, _i: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn set(&mut self, _i: usize, v: f64) {
        *self = v;
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        if mask { a } else { b }
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        pow2i_bits(self)
    }
}

/// `2^k` from the bits: adding `2^52 + 1023` puts the biased exponent `k + 1023` in the low
/// mantissa bits (exact for whole `k`), and shifting it left by 52 moves it into the exponent
/// field. Only `+` and an integer shift, so every lane and width agree.
#[inline(always)]
fn pow2i_bits(k: f64) -> f64 {
    const SHIFTER: f64 = 4_503_599_627_370_496.0 + 1023.0; // 2^52 + 1023
    f64::from_bits((k + SHIFTER).to_bits() << 52)
}

/// `N` lanes of f64 (`[f64; N]`, aligned for a 512-bit load).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct V<const N: usize>(pub [f64; N]);

impl<const N: usize> Default for V<N> {
    /// Every lane 0.
    fn default() -> Self {
        V([0.0; N])
    }
}

/// A lane mask of [`V<N>`]: all bits set or clear per lane, as the vector compares give.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C, align(64))]
pub struct M<const N: usize>(pub [u64; N]);

impl<const N: usize> V<N> {
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = f(self.0[i], o.0[i]);
        }
        V(out)
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = f(self.0[i]);
        }
        V(out)
    }

    #[inline(always)]
    fn compare(self, o: Self, f: impl Fn(f64, f64) -> bool) -> M<N> {
        let mut out = [0u64; N];
        for i in 0..N {
            out[i] = if f(self.0[i], o.0[i]) { u64::MAX } else { 0 };
        }
        M(out)
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for V<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.map2(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const N: usize> Neg for V<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|a| -a)
    }
}

macro_rules! mask_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for M<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut out = [0u64; N];
                for i in 0..N {
                    out[i] = self.0[i] $op o.0[i];
                }
                M(out)
            }
        }
    };
}
mask_op!(BitAnd, bitand, &);
mask_op!(BitOr, bitor, |);

impl<const N: usize> Not for M<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        let mut out = [0u64; N];
        for i in 0..N {
            out[i] = !self.0[i];
        }
        M(out)
    }
}

impl<const N: usize> Mask for M<N> {
    #[inline(always)]
    fn all(self) -> bool {
        let mut acc = u64::MAX;
        for i in 0..N {
            acc &= self.0[i];
        }
        acc == u64::MAX
    }
    #[inline(always)]
    fn test(self, i: usize) -> bool {
        self.0[i] != 0
    }
}

impl<const N: usize> Lane for V<N> {
    type Mask = M<N>;
    const WIDTH: usize = N;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        V([v; N])
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        V(std::array::from_fn(f))
    }
    #[inline(always)]
    fn get(self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, v: f64) {
        self.0[i] = v;
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M<N> {
        self.compare(o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> M<N> {
        self.compare(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> M<N> {
        self.compare(o, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> M<N> {
        self.compare(o, |a, b| a >= b)
    }
    #[inline(always)]
    fn select(mask: M<N>, a: Self, b: Self) -> Self {
        // the mask lanes are all ones or all zeros: a select on the sign bit, which LLVM
        // emits as one blend (`vblendvpd`) rather than and/andnot/or
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = if (mask.0[i] as i64) < 0 {
                a.0[i]
            } else {
                b.0[i]
            };
        }
        V(out)
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        self.map(pow2i_bits)
    }
}

/// The road heights under a plant's tyres at one time, the same for every lane of a run: one
/// height (`f64`) for the quarter car, one per wheel (`[f64; C]`) for a car of C wheels
/// (`crate::model::car`).
pub trait WheelHeights: Copy + Default + std::fmt::Debug {
    /// The heights as the lanes of a controller read them: `L`, or `[L; C]`.
    type Lanes<L: Lane>: Copy;
    /// Every lane at these heights.
    fn lanes<L: Lane>(&self) -> Self::Lanes<L>;
    /// The height the divergence check bounds displacements from: the tyre's, or the mean of
    /// the wheels'.
    fn reference_m(&self) -> f64;
    /// The heights a controller's road preview reads ([`crate::sim::Controller::see_tracks`]):
    /// the left and right front wheels' (the tyre's twice for the quarter car, the front
    /// wheel's twice for the half car, whose one track the rear wheel follows).
    fn tracks_m(&self) -> [f64; 2];
}

impl WheelHeights for f64 {
    type Lanes<L: Lane> = L;
    #[inline(always)]
    fn lanes<L: Lane>(&self) -> L {
        L::splat(*self)
    }
    #[inline(always)]
    fn reference_m(&self) -> f64 {
        *self
    }
    #[inline(always)]
    fn tracks_m(&self) -> [f64; 2] {
        [*self; 2]
    }
}

impl<const C: usize> WheelHeights for [f64; C]
where
    [f64; C]: Default,
{
    type Lanes<L: Lane> = [L; C];
    #[inline(always)]
    fn lanes<L: Lane>(&self) -> [L; C] {
        self.map(L::splat)
    }
    #[inline(always)]
    fn reference_m(&self) -> f64 {
        self.iter().sum::<f64>() / C as f64
    }
    #[inline(always)]
    fn tracks_m(&self) -> [f64; 2] {
        // the full car's corners are fl, fr, rl, rr; the half car's front, rear
        [self[0], self[if C == 4 { 1 } else { 0 }]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pow2i_is_exact_over_the_normal_range() {
        for k in -1022..=1023 {
            assert_eq!(f64::from(k).pow2i(), 2f64.powi(k), "k {k}");
        }
        let v = V([-1022.0, -1.0, 0.0, 1.0, 52.0, 1023.0, 7.0, -7.0]).pow2i();
        assert_eq!(
            v.0,
            [-1022, -1, 0, 1, 52, 1023, 7, -7].map(|k| 2f64.powi(k))
        );
    }

    #[test]
    fn selects_and_helpers_match_the_scalar_semantics() {
        let xs = [-2.5, -0.0, 0.0, 3.0, f64::NAN, f64::INFINITY, -1e-300, 7.0];
        let v = V(xs);
        let limit = V([1.0; 8]);
        for (i, &x) in xs.iter().enumerate() {
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
            assert!(same(v.sgn().0[i], crate::model::sgn(x)), "sgn {x}");
            assert!(same(x.sgn(), crate::model::sgn(x)), "sgn {x}");
            assert!(
                same(v.clamp_sym(limit).0[i], x.clamp(-1.0, 1.0)),
                "clamp {x}"
            );
            assert!(same(v.abs().0[i], x.abs()), "abs {x}");
            // a peak is never NaN and never -0 (it starts at +0 and takes |.| values)
            let peak = 2.0;
            assert!(same(V([peak; 8]).max_peak(v).0[i], peak.max(x)), "max {x}");
            assert!(same(peak.max_peak(x), peak.max(x)), "max {x}");
        }
        let m = v.gt(V([0.0; 8]));
        assert!(!m.all() && m.test(3) && !m.test(4));
        assert!(V([1.0; 4]).ge(V([0.5; 4])).all());
    }
}
