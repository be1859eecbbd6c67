//! [`Real`]: the arithmetic a law's straight-line code needs, for one value (`f64`) or for
//! `L` values side by side ([`Lanes`]), so that a law and its transcendentals are written once
//! and give the same bits whether they run one lane at a time or as vectors.
//!
//! **Why by hand.** Every operation of [`Lanes`] is its own loop over `L` values, which the
//! compiler turns into one vector instruction (two on SSE2 for four lanes, one on AVX2), while
//! one loop around a whole law is vectorised only in part or not at all. The crates that offer
//! vector types either choose the instruction set when the crate is compiled (`wide`), so a
//! copy compiled for AVX2 and FMA at run time would still get SSE2 code, or bring their own
//! dispatch and a far larger interface than the dozen operations needed here (`pulp`). Each
//! operation here is one IEEE operation per lane (a fused multiply-add only where `mul_add`
//! is written), so every instruction set gives the same bits.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A real value, or `L` of them side by side, with the IEEE operations and the bit access
/// that straight-line code needs. Every method acts on each lane alone.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Per-lane truth values, from comparisons.
    type Mask: Copy;
    /// The lanes' bit patterns, as 64-bit words.
    type Word: Word;

    /// `value` in every lane.
    fn splat(value: f64) -> Self;
    /// `|self|`.
    fn abs(self) -> Self;
    /// `|self|` with the sign of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// The square root.
    fn sqrt(self) -> Self;
    /// `self·a + b` with one rounding (IEEE fused multiply-add, the same bits on every CPU:
    /// an instruction where the code is compiled for FMA, the C library's `fma` elsewhere).
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self > other`.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self >= other`.
    fn ge(self, other: Self) -> Self::Mask;
    /// `self <= other`.
    fn le(self, other: Self) -> Self::Mask;
    /// `self == other`.
    fn eq(self, other: Self) -> Self::Mask;
    /// Both masks.
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Whether every lane's mask is set: for a branch that all lanes take alike.
    fn all(mask: Self::Mask) -> bool;
    /// `if mask { a } else { b }`, lane by lane.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// The bits of each lane.
    fn to_bits(self) -> Self::Word;
    /// The value with bits `bits` in each lane.
    fn from_bits(bits: Self::Word) -> Self;
    /// `table[index & 127]` in each lane, as two values.
    fn lookup2(table: &[(f64, f64); 128], index: Self::Word) -> (Self, Self);
    /// `table[index & 127]` in each lane, as three values.
    fn lookup3(table: &[(f64, f64, f64); 128], index: Self::Word) -> (Self, Self, Self);
}

/// 64-bit words, one per lane, with wrapping arithmetic and shifts.
pub trait Word: Copy {
    /// `value` in every lane.
    fn splat(value: u64) -> Self;
    /// `self + other`, wrapping.
    fn wrapping_add(self, other: Self) -> Self;
    /// `self − other`, wrapping.
    fn wrapping_sub(self, other: Self) -> Self;
    /// `self << n`.
    fn shl(self, n: u32) -> Self;
    /// `self >> n`, logical.
    fn shr(self, n: u32) -> Self;
    /// `self & other`.
    fn and(self, other: Self) -> Self;
    /// `self | other`.
    fn or(self, other: Self) -> Self;
}

impl Word for u64 {
    #[inline(always)]
    fn splat(value: u64) -> Self {
        value
    }
    #[inline(always)]
    fn wrapping_add(self, other: Self) -> Self {
        u64::wrapping_add(self, other)
    }
    #[inline(always)]
    fn wrapping_sub(self, other: Self) -> Self {
        u64::wrapping_sub(self, other)
    }
    #[inline(always)]
    fn shl(self, n: u32) -> Self {
        self << n
    }
    #[inline(always)]
    fn shr(self, n: u32) -> Self {
        self >> n
    }
    #[inline(always)]
    fn and(self, other: Self) -> Self {
        self & other
    }
    #[inline(always)]
    fn or(self, other: Self) -> Self {
        self | other
    }
}

impl Real for f64 {
    type Mask = bool;
    type Word = u64;

    #[inline(always)]
    fn splat(value: f64) -> Self {
        value
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f64::mul_add(self, a, b)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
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
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn all(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        if mask {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn to_bits(self) -> u64 {
        f64::to_bits(self)
    }
    #[inline(always)]
    fn from_bits(bits: u64) -> Self {
        f64::from_bits(bits)
    }
    #[inline(always)]
    fn lookup2(table: &[(f64, f64); 128], index: u64) -> (Self, Self) {
        table[(index & 127) as usize]
    }
    #[inline(always)]
    fn lookup3(table: &[(f64, f64, f64); 128], index: u64) -> (Self, Self, Self) {
        table[(index & 127) as usize]
    }
}

/// `L` values side by side.
///
/// ```
/// use naive_control::base::{Lanes, Real};
/// let x = Lanes([1.0, -4.0, 9.0, 0.25]);
/// assert_eq!((x.abs().sqrt() * Lanes::splat(2.0)).0, [2.0, 4.0, 6.0, 1.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes<const L: usize>(pub [f64; L]);

/// `L` 64-bit words side by side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Words<const L: usize>(pub [u64; L]);

/// A loop over the lanes building a new array (a plain loop, not `array::from_fn`, whose
/// closure is not always inlined).
macro_rules! per_lane {
    ($zero:expr, $l:ident => $value:expr) => {{
        let mut out = [$zero; L];
        for $l in 0..L {
            out[$l] = $value;
        }
        out
    }};
}

impl<const L: usize> Lanes<L> {
    /// [`f64::max`] lane by lane.
    #[inline(always)]
    pub fn max(self, other: Self) -> Self {
        Lanes(per_lane!(0.0, l => self.0[l].max(other.0[l])))
    }
}

impl<const L: usize> Word for Words<L> {
    #[inline(always)]
    fn splat(value: u64) -> Self {
        Words([value; L])
    }
    #[inline(always)]
    fn wrapping_add(self, other: Self) -> Self {
        Words(per_lane!(0, l => self.0[l].wrapping_add(other.0[l])))
    }
    #[inline(always)]
    fn wrapping_sub(self, other: Self) -> Self {
        Words(per_lane!(0, l => self.0[l].wrapping_sub(other.0[l])))
    }
    #[inline(always)]
    fn shl(self, n: u32) -> Self {
        Words(per_lane!(0, l => self.0[l] << n))
    }
    #[inline(always)]
    fn shr(self, n: u32) -> Self {
        Words(per_lane!(0, l => self.0[l] >> n))
    }
    #[inline(always)]
    fn and(self, other: Self) -> Self {
        Words(per_lane!(0, l => self.0[l] & other.0[l]))
    }
    #[inline(always)]
    fn or(self, other: Self) -> Self {
        Words(per_lane!(0, l => self.0[l] | other.0[l]))
    }
}

macro_rules! lane_operator {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const L: usize> $trait for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                Lanes(per_lane!(0.0, l => self.0[l] $op other.0[l]))
            }
        }
    };
}

lane_operator!(Add, add, +);
lane_operator!(Sub, sub, -);
lane_operator!(Mul, mul, *);
lane_operator!(Div, div, /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Lanes(per_lane!(0.0, l => -self.0[l]))
    }
}

impl<const L: usize> Real for Lanes<L> {
    type Mask = [bool; L];
    type Word = Words<L>;

    #[inline(always)]
    fn splat(value: f64) -> Self {
        Lanes([value; L])
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Lanes(per_lane!(0.0, l => self.0[l].abs()))
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        Lanes(per_lane!(0.0, l => self.0[l].copysign(sign.0[l])))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Lanes(per_lane!(0.0, l => self.0[l].sqrt()))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Lanes(per_lane!(0.0, l => self.0[l].mul_add(a.0[l], b.0[l])))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> [bool; L] {
        per_lane!(false, l => self.0[l] < other.0[l])
    }
    #[inline(always)]
    fn gt(self, other: Self) -> [bool; L] {
        per_lane!(false, l => self.0[l] > other.0[l])
    }
    #[inline(always)]
    fn ge(self, other: Self) -> [bool; L] {
        per_lane!(false, l => self.0[l] >= other.0[l])
    }
    #[inline(always)]
    fn le(self, other: Self) -> [bool; L] {
        per_lane!(false, l => self.0[l] <= other.0[l])
    }
    #[inline(always)]
    fn eq(self, other: Self) -> [bool; L] {
        per_lane!(false, l => self.0[l] == other.0[l])
    }
    #[inline(always)]
    fn and(a: [bool; L], b: [bool; L]) -> [bool; L] {
        per_lane!(false, l => a[l] & b[l])
    }
    #[inline(always)]
    fn all(mask: [bool; L]) -> bool {
        mask.iter().all(|&set| set)
    }
    #[inline(always)]
    fn select(mask: [bool; L], a: Self, b: Self) -> Self {
        Lanes(per_lane!(0.0, l => if mask[l] { a.0[l] } else { b.0[l] }))
    }
    #[inline(always)]
    fn to_bits(self) -> Words<L> {
        Words(per_lane!(0, l => self.0[l].to_bits()))
    }
    #[inline(always)]
    fn from_bits(bits: Words<L>) -> Self {
        Lanes(per_lane!(0.0, l => f64::from_bits(bits.0[l])))
    }
    #[inline(always)]
    fn lookup2(table: &[(f64, f64); 128], index: Words<L>) -> (Self, Self) {
        let mut a = [0.0; L];
        let mut b = [0.0; L];
        for l in 0..L {
            (a[l], b[l]) = table[(index.0[l] & 127) as usize];
        }
        (Lanes(a), Lanes(b))
    }
    #[inline(always)]
    fn lookup3(table: &[(f64, f64, f64); 128], index: Words<L>) -> (Self, Self, Self) {
        let mut a = [0.0; L];
        let mut b = [0.0; L];
        let mut c = [0.0; L];
        for l in 0..L {
            (a[l], b[l], c[l]) = table[(index.0[l] & 127) as usize];
        }
        (Lanes(a), Lanes(b), Lanes(c))
    }
}
