//! `exp`, `ln`, `cos`, `tanh` and `x^y` written out, for the laws that spend most of their step
//! in them (the minimum-time law's two `tanh`, the homogeneous and sliding-mode laws' powers,
//! the universal law's `ln` and `cos`).
//!
//! **Why by hand.** The system's libm gives stable Rust no vector versions, and what it returns
//! may differ between libm builds and CPUs (glibc picks FMA code at run time). These functions
//! are straight-line code on [`Real`]: no branch on the argument (only selects), lookups in two
//! 128-entry tables, exponents moved through the bits with 64-bit integer adds and shifts, and
//! fused multiply-adds only where written (`mul_add`, exact by IEEE on every path). So the same
//! source is the one-run path and, on [`Lanes`](super::Lanes), the vector one, with the same
//! bits on every x86-64 CPU. No crate offers that: `libm` ports fdlibm's branches, and SLEEF
//! bindings need a C library whose results differ by instruction set.
//!
//! **Method.** `e^z`: `z = (128·k' + j)·ln 2/128 + r` with `|r| ≤ ln 2/256`, `e^z =
//! 2^k'·2^(j/128)·e^r`, the table entry kept as a double-double and `e^r − 1` by its Taylor
//! polynomial of degree 5 (truncation below 2⁻⁶⁰). `ln x`: `x = 2^e·m`, `m ∈ [1, 2)` in one of
//! 128 intervals, `d ≈ 1/c` for the interval's centre `c`, `ln x = e·ln 2 − ln d + ln(1 + r)`
//! with `r = m·d − 1` (one rounding, `|r| ≤ 2⁻⁸`) and `ln(1 + r)` by Taylor to degree 6, as a
//! double-double so that `y·ln x` loses nothing when it is large: `x^y = e^(y·ln x)`; `ln`
//! alone rounds that, except within 1/128 of 1, where it sums the series of `ln(1 + f)`.
//! `cos`: see [`cos`].
//! `tanh` follows fdlibm's formulas with `expm1` from the same reduction (`k = 0` near zero
//! and degree 7 there, so that `e^z − 1` has no cancellation): `−t/(t + 2)`, `t =
//! expm1(−2|x|)`, below 1, and `1 − 2/(expm1(2|x|) + 2)` above.
//!
//! **Accuracy**, tested on 10⁷ arguments each against the system libm: `exp`, `ln`, `cos` and
//! `x^y` within 1 ulp, `tanh` within 2 (see the tests).

mod tables;

use super::lanes::{Real, Word};
use tables::{EXP2_BY_128, LN_BY_128};

/// `1.5·2⁵²`: adding it rounds a float below `2⁵¹` in magnitude to an integer, kept in the
/// low bits of the sum.
const SHIFTER: f64 = 6_755_399_441_055_744.0;
/// `128 / ln 2`.
const TABLE_STEPS_PER_UNIT: f64 = 184.664_965_233_787_3;
/// `ln 2 / 128`'s high part (32 significant bits, so its product with `|k| < 2²¹` is exact).
const STEP_HI: f64 = LN2_HI / 128.0;
/// `ln 2 / 128 − STEP_HI`.
const STEP_LO: f64 = LN2_LO / 128.0;
/// `ln 2`'s high part, 32 significant bits: `e·LN2_HI` is exact for every exponent `e`.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
/// `ln 2 − LN2_HI`.
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
/// The bits of 1.0, and the mask of a double's 52 mantissa bits.
const ONE_BITS: u64 = 0x3FF0_0000_0000_0000;
const MANTISSA: u64 = 0x000F_FFFF_FFFF_FFFF;
/// `2⁵²`, to read a biased exponent placed in a mantissa back as a float.
const TWO_52: f64 = 4_503_599_627_370_496.0;

/// `e^z` for `z = z_hi + z_lo` (`|z_lo|` below 0.01), taken apart: `e^z = s_hi + (s_hi·p +
/// s_lo)` with `s_hi + s_lo = 2^(k/128)` and `p = e^r − 1`. `bias` is added to the bits of `s`
/// (an integer shifted to the exponent field, in two's complement); `s` must stay a normal
/// number. With `NEAR_ZERO` (for which `z_lo` must be 0), `k = 0` for `|z| < 3·ln 2/256` (so
/// `r = z`), so that `e^z − 1` comes without cancellation there.
#[inline(always)]
fn exp_parts<V: Real, const NEAR_ZERO: bool>(z_hi: V, z_lo: V, bias: V::Word) -> (V, V, V) {
    let splat = V::splat;
    // z only places the reduction, where +0 and −0 act alike: without a low part, skip the add.
    let z = if NEAR_ZERO { z_hi } else { z_hi + z_lo };
    let shifted = z.mul_add(splat(TABLE_STEPS_PER_UNIT), splat(SHIFTER));
    let shifted = if NEAR_ZERO {
        V::select(z.abs().lt(splat(1.5 * STEP_HI)), splat(SHIFTER), shifted)
    } else {
        shifted
    };
    let k = shifted - splat(SHIFTER);
    // The low bits of `shifted` hold k in two's complement: j = k mod 128, and k − j shifted
    // to the exponent field is k' = (k − j)/128 there.
    let k_bits = shifted.to_bits();
    let j = k_bits.and(V::Word::splat(127));
    let exponent = k_bits.wrapping_sub(j).shl(45).wrapping_add(bias);
    // Exact, or off by less than 2⁻⁶⁰ where z is small: k·STEP_HI has at most 50 bits and
    // lies close to z_hi.
    let r = (-k).mul_add(splat(STEP_HI), z_hi) + (-k).mul_add(splat(STEP_LO), z_lo);
    // e^r − 1 by Taylor, in Estrin's order (shorter chains than Horner's): degree 5 for
    // |r| ≤ ln 2/256 (truncation below 2⁻⁶⁰), degree 7 for the wider interval near zero.
    let r2 = r * r;
    let low = r.mul_add(splat(1.0 / 6.0), splat(0.5));
    let mid = r.mul_add(splat(1.0 / 120.0), splat(1.0 / 24.0));
    let tail = if NEAR_ZERO {
        let high = r.mul_add(splat(1.0 / 5040.0), splat(1.0 / 720.0));
        r2.mul_add(r2.mul_add(high, mid), low)
    } else {
        r2.mul_add(mid, low)
    };
    let p = r2.mul_add(tail, r);
    let (t_hi, t_lo) = V::lookup2(&EXP2_BY_128, j);
    let s_hi = V::from_bits(t_hi.to_bits().wrapping_add(exponent));
    let s_lo = t_lo * V::from_bits(V::Word::splat(ONE_BITS).wrapping_add(exponent));
    (s_hi, s_lo, p)
}

/// `e^(z_hi + z_lo)`, 0 below −746 and ∞ above 710.
#[inline(always)]
fn exp_double_double<V: Real>(z_hi: V, z_lo: V) -> V {
    let splat = V::splat;
    let z_hi = V::select(z_hi.gt(splat(710.0)), splat(710.0), z_hi);
    let z_hi = V::select(z_hi.lt(splat(-746.0)), splat(-746.0), z_hi);
    // Near the ends of the range, 2^k' alone would leave the normal numbers: carry 2^±512
    // apart and multiply it in last (one rounding, into the subnormals or to ∞).
    let low = z_hi.lt(splat(-704.0));
    let high = z_hi.gt(splat(704.0));
    let up = splat(f64::from_bits(ONE_BITS + (512 << 52)));
    let down = splat(f64::from_bits(ONE_BITS - (512 << 52)));
    let restore = V::select(low, down, V::select(high, up, splat(1.0)));
    // The bias is the exponent of 1/restore, as bits: restore's exponent field negated.
    let bias = V::splat(1.0).to_bits().wrapping_sub(restore.to_bits());
    let (s_hi, s_lo, p) = exp_parts::<V, false>(z_hi, z_lo, bias);
    (s_hi + s_hi.mul_add(p, s_lo)) * restore
}

/// `e^x`, within 1 ulp of libm.
///
/// ```
/// use naive_control::base::transcendental::exp;
/// assert_eq!(exp(0.0), 1.0);
/// assert!((exp(1.0) - std::f64::consts::E).abs() <= f64::EPSILON * 2.0);
/// assert_eq!(exp(-800.0), 0.0);
/// ```
#[inline(always)]
pub fn exp<V: Real>(x: V) -> V {
    exp_double_double(x, V::splat(0.0))
}

/// `e^z − 1` for `|z| ≤ 50`, as a double-double `hi + lo`; `negative` says where `z ≤ 0` (the
/// caller knows it before `z`, which keeps the test off the dependency chain).
#[inline(always)]
fn expm1_double_double<V: Real>(z: V, negative: V::Mask) -> (V, V) {
    let splat = V::splat;
    let (s_hi, s_lo, p) = exp_parts::<V, true>(z, splat(0.0), V::Word::splat(0));
    // s_hi − 1 with its rounding error kept: s_hi = 2^(k/128) is at most 1 where z ≤ 0 and at
    // least 1 elsewhere, which orders the operands.
    let (big, small) = (
        V::select(negative, splat(-1.0), s_hi),
        V::select(negative, s_hi, splat(-1.0)),
    );
    let (d, d_err) = fast_two_sum(big, small);
    // |d| ≥ 2^(2/128) − 1 > 0.01 unless k = 0 (then d = 0), against |s_hi·p + s_lo| ≤
    // 0.003·s_hi: d is the larger.
    fast_two_sum(d, d_err + s_hi.mul_add(p, s_lo))
}

/// `tanh(x)`, within 2 ulp of libm.
///
/// ```
/// use naive_control::base::transcendental::tanh;
/// assert_eq!(tanh(0.0), 0.0);
/// assert_eq!(tanh(30.0), 1.0);
/// assert_eq!(tanh(-30.0), -1.0);
/// assert!((tanh(0.5) - 0.5f64.tanh()).abs() <= 2.0 * f64::EPSILON);
/// ```
#[inline(always)]
pub fn tanh<V: Real>(x: V) -> V {
    let splat = V::splat;
    // From |x| = 22 on, tanh rounds to ±1, which is also what the formulas below give there:
    // when every lane is that far out (a bang-bang law away from its switching curve), skip
    // them. The clamp lets NaN through.
    let a = x.abs();
    let saturated = a.ge(splat(22.0));
    if V::all(saturated) {
        return splat(1.0).copysign(x);
    }
    let a = V::select(saturated, splat(22.0), a);
    let below_one = a.lt(splat(1.0));
    let two_a = splat(2.0) * a;
    let (t_hi, t_lo) = expm1_double_double(V::select(below_one, -two_a, two_a), below_one);
    // fdlibm's forms: −t/(t + 2) with t = expm1(−2|x|) below one, 1 − 2/(t + 2) with t =
    // expm1(2|x|) above. The quotient n/d is corrected by its exact residual n − q·d (one
    // fused multiply-add), since each rounding on the way would cost up to an ulp.
    let n_hi = V::select(below_one, -t_hi, splat(2.0));
    let n_lo = V::select(below_one, -t_lo, splat(0.0));
    // t + 2, the larger operand first: |t| < 1 below one, t > e² − 1 above.
    let (d_hi, d_err) = fast_two_sum(
        V::select(below_one, splat(2.0), t_hi),
        V::select(below_one, t_hi, splat(2.0)),
    );
    let d_lo = d_err + t_lo;
    let q0 = n_hi / d_hi;
    let inverse = splat(1.0) / d_hi;
    let residual = (-q0).mul_add(d_hi, n_hi) + (-q0).mul_add(d_lo, n_lo);
    let q = residual.mul_add(inverse, q0);
    V::select(below_one, q, splat(1.0) - q).copysign(x)
}

/// `ln x` for a positive finite `x` (subnormals included), as a double-double `hi + lo`
/// accurate to about 2⁻⁵⁸ in absolute terms, or 2⁻⁶² with `PRECISE` (for `ln` itself, whose
/// result may be as small as 2⁻⁷ here).
#[inline(always)]
fn ln_double_double<V: Real, const PRECISE: bool>(x: V) -> (V, V) {
    let splat = V::splat;
    let word = V::Word::splat;
    let subnormal = x.lt(splat(f64::MIN_POSITIVE));
    let x = V::select(subnormal, x * splat(TWO_52 * 4.0), x);
    let bits = x.to_bits();
    // The biased exponent as a float, through the bits: 2⁵² + e_biased, minus 2⁵².
    let biased = V::from_bits(bits.shr(52).or(word(0x4330_0000_0000_0000))) - splat(TWO_52);
    let e = biased - V::select(subnormal, splat(1023.0 + 54.0), splat(1023.0));
    let j = bits.shr(45).and(word(127));
    let m = V::from_bits(bits.and(word(MANTISSA)).or(word(ONE_BITS)));
    // ln m = −ln d + ln(1 + r), r = m·d − 1 rounded once, |r| ≤ 2⁻⁸ (d ≈ 1/c, c the centre of
    // m's interval).
    let (inverse, ln_hi, ln_lo) = V::lookup3(&LN_BY_128, j);
    let r = m.mul_add(inverse, splat(-1.0));
    // ln(1 + r) by Taylor to degree 6, or 8 with PRECISE (truncation below 2⁻⁵⁸ or 2⁻⁷⁰ for
    // |r| ≤ 2⁻⁸), in Estrin's order.
    let r2 = r * r;
    let low = r.mul_add(splat(1.0 / 3.0), splat(-0.5));
    let mid = r.mul_add(splat(0.2), splat(-0.25));
    let top = if PRECISE {
        r2.mul_add(
            splat(-1.0 / 8.0),
            r.mul_add(splat(1.0 / 7.0), splat(-1.0 / 6.0)),
        )
    } else {
        splat(-1.0 / 6.0)
    };
    let log1p = r2.mul_add(r2.mul_add(r2.mul_add(top, mid), low), r);
    let (hi, hi_err) = two_sum(e * splat(LN2_HI), ln_hi);
    (hi, hi_err + (e.mul_add(splat(LN2_LO), ln_lo) + log1p))
}

/// The polynomial with `coefficients` (highest degree first) at `z`, by Horner's rule in fused
/// multiply-adds.
#[inline(always)]
fn horner<V: Real, const N: usize>(z: V, coefficients: [f64; N]) -> V {
    let mut p = V::splat(coefficients[0]);
    for &c in &coefficients[1..] {
        p = z.mul_add(p, V::splat(c));
    }
    p
}

/// `(a + b)` as a rounded sum and its exact error.
#[inline(always)]
fn two_sum<V: Real>(a: V, b: V) -> (V, V) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `(a + b)` as a rounded sum and its exact error when `|a| ≥ |b|` or `a = 0` (Dekker's
/// order condition): half of [`two_sum`]'s operations, and a shorter chain.
#[inline(always)]
fn fast_two_sum<V: Real>(a: V, b: V) -> (V, V) {
    let s = a + b;
    (s, b - (s - a))
}

/// `a·b` as a rounded product and its exact error.
#[inline(always)]
fn two_product<V: Real>(a: V, b: V) -> (V, V) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// `x^y` for `x ≥ 0` and `y > 0` (0 for `x = 0`, ∞ for `x = ∞`, NaN for NaN), within 1 ulp
/// of libm.
///
/// ```
/// use naive_control::base::transcendental::powf;
/// assert_eq!(powf(4.0, 0.5), 2.0);
/// assert_eq!(powf(0.0, 0.8), 0.0);
/// assert!((powf(10.0, 0.3) - 10f64.powf(0.3)).abs() <= 2.0 * f64::EPSILON);
/// ```
#[inline(always)]
pub fn powf<V: Real>(x: V, y: V) -> V {
    let splat = V::splat;
    let finite_positive = V::and(x.gt(splat(0.0)), x.le(splat(f64::MAX)));
    let (l_hi, l_lo) = ln_double_double::<V, false>(V::select(finite_positive, x, splat(1.0)));
    let (z_hi, z_err) = two_product(y, l_hi);
    let power = exp_double_double(z_hi, y.mul_add(l_lo, z_err));
    // 0 for 0, and x itself for ∞ and NaN.
    let special = V::select(x.eq(splat(0.0)), splat(0.0), x);
    V::select(finite_positive, power, special)
}

/// `ln x`, within 1 ulp of libm: −∞ for 0, NaN below 0 and for NaN, ∞ for ∞.
///
/// ```
/// use naive_control::base::transcendental::ln;
/// assert_eq!(ln(1.0), 0.0);
/// assert!((ln(std::f64::consts::E) - 1.0).abs() <= f64::EPSILON);
/// assert_eq!(ln(0.0), f64::NEG_INFINITY);
/// assert!(ln(-1.0).is_nan());
/// ```
#[inline(always)]
pub fn ln<V: Real>(x: V) -> V {
    let splat = V::splat;
    let finite_positive = V::and(x.gt(splat(0.0)), x.le(splat(f64::MAX)));
    let (hi, lo) = ln_double_double::<V, true>(V::select(finite_positive, x, splat(1.0)));
    // Within 1/128 of 1 the table's form cancels (−ln d against ln(1 + r)): there, the series
    // of ln(1 + f) in f = x − 1 (exact for x ∈ [½, 2]) to degree 9, truncated below 2⁻⁶⁶·|f|.
    let f = x - splat(1.0);
    let p = horner(
        f,
        [
            1.0 / 9.0,
            -1.0 / 8.0,
            1.0 / 7.0,
            -1.0 / 6.0,
            1.0 / 5.0,
            -1.0 / 4.0,
            1.0 / 3.0,
            -1.0 / 2.0,
        ],
    );
    let series = (f * f).mul_add(p, f);
    let value = V::select(f.abs().lt(splat(1.0 / 128.0)), series, hi + lo);
    let special = V::select(
        x.eq(splat(0.0)),
        splat(f64::NEG_INFINITY),
        V::select(x.eq(splat(f64::INFINITY)), x, splat(f64::NAN)),
    );
    V::select(finite_positive, value, special)
}

/// `π/2` in three parts: the first two of 33 significant bits, so that `n` times either is
/// exact for `|n| < 2²⁰`, the third the rest rounded.
const HALF_PI_1: f64 = 1.570_796_326_734_125_6;
const HALF_PI_2: f64 = 6.077_100_506_303_966e-11;
const HALF_PI_3: f64 = 2.022_266_248_795_950_6e-21;
/// The largest `|x|` [`cos`] reduces exactly.
const COS_LIMIT: f64 = 1.0e6;

/// `cos x` for `|x| ≤ 10⁶`, within 1 ulp of libm (NaN beyond, and for ∞ and NaN).
///
/// `x = n·π/2 + r`, `|r| ≤ π/4`, by the three-part `π/2` (exact but for the last part's
/// rounding, `r` kept as a double-double), then the Taylor polynomials of `cos r` (degree 16)
/// or `sin r` (degree 17) by the quadrant `n mod 4`, both truncated below 2⁻⁵⁸ relative.
///
/// ```
/// use naive_control::base::transcendental::cos;
/// assert_eq!(cos(0.0), 1.0);
/// assert!((cos(1.0) - 1f64.cos()).abs() <= f64::EPSILON);
/// assert!((cos(std::f64::consts::PI) + 1.0).abs() <= f64::EPSILON);
/// assert!(cos(2e6).is_nan());
/// ```
#[inline(always)]
pub fn cos<V: Real>(x: V) -> V {
    let splat = V::splat;
    let word = V::Word::splat;
    let shifted = x.mul_add(splat(std::f64::consts::FRAC_2_PI), splat(SHIFTER));
    let n = shifted - splat(SHIFTER);
    // x − n·π/2: the first part's difference is exact (x and n·HALF_PI_1 are close), the
    // second part's product too, and their sum is kept with its error.
    let t = (-n).mul_add(splat(HALF_PI_1), x);
    let (r, r_err) = two_sum(t, -(n * splat(HALF_PI_2)));
    // The third part's product reaches 2⁻⁴⁹ for large n: fold it in, so that the low part is
    // below half an ulp of `r` and first-order terms in it suffice.
    let (r, r_lo) = two_sum(r, (-n).mul_add(splat(HALF_PI_3), r_err));
    let z = r * r;
    let half_z = splat(0.5) * z;
    // cos r = 1 − z/2 + z²·(1/4! − z/6! + …), the leading difference with its rounding
    // error kept, and −sin r·r_lo for the low part.
    let pc = horner(
        z,
        [
            1.0 / 20_922_789_888_000.0,
            -1.0 / 87_178_291_200.0,
            1.0 / 479_001_600.0,
            -1.0 / 3_628_800.0,
            1.0 / 40_320.0,
            -1.0 / 720.0,
            1.0 / 24.0,
        ],
    );
    let w = splat(1.0) - half_z;
    let cos_tail = ((splat(1.0) - w) - half_z) + (z * z).mul_add(pc, -(r * r_lo));
    let cos_r = w + cos_tail;
    // sin r = r + r·z·(−1/3! + z/5! − …), and cos r·r_lo for the low part.
    let ps = horner(
        z,
        [
            1.0 / 355_687_428_096_000.0,
            -1.0 / 1_307_674_368_000.0,
            1.0 / 6_227_020_800.0,
            -1.0 / 39_916_800.0,
            1.0 / 362_880.0,
            -1.0 / 5_040.0,
            1.0 / 120.0,
            -1.0 / 6.0,
        ],
    );
    let sin_r = r + r_lo.mul_add(w, (r * z) * ps);
    // The quadrant from the low bits of `shifted`: sin r in the odd ones, negated in the
    // second and third.
    let bits = shifted.to_bits();
    let as_float = |w: V::Word| V::from_bits(w.or(word(0x4330_0000_0000_0000))) - splat(TWO_52);
    let odd = as_float(bits.and(word(1))).gt(splat(0.5));
    let sign = splat(1.0) - as_float(bits.wrapping_add(word(1)).and(word(2)));
    let value = V::select(odd, sin_r, cos_r) * sign;
    V::select(x.abs().le(splat(COS_LIMIT)), value, splat(f64::NAN))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::Lanes;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The distance in units in the last place between two floats of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b || (a.is_nan() && b.is_nan()) {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
        a.to_bits().abs_diff(b.to_bits())
    }

    /// The worst distance of `ours` from `theirs` over `n` arguments drawn by `draw`, and
    /// where it was.
    fn worst_ulps(
        n: usize,
        draw: impl Fn(&mut ChaCha8Rng) -> (f64, f64),
        ours: impl Fn(f64, f64) -> f64,
        theirs: impl Fn(f64, f64) -> f64,
    ) -> (u64, f64, f64) {
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        let mut worst = (0, f64::NAN, f64::NAN);
        for _ in 0..n {
            let (x, y) = draw(&mut rng);
            let d = ulps(ours(x, y), theirs(x, y));
            if d > worst.0 {
                worst = (d, x, y);
            }
        }
        worst
    }

    const ARGUMENTS: usize = 10_000_000;

    #[test]
    fn tables_hold_their_values() {
        for (j, &(hi, lo)) in EXP2_BY_128.iter().enumerate() {
            let libm = (j as f64 / 128.0).exp2();
            assert!(ulps(hi, libm) <= 1, "2^({j}/128)");
            assert!(
                lo.abs() <= 0.5 * f64::EPSILON * hi,
                "2^({j}/128)'s low part"
            );
        }
        for (j, &(inverse, hi, lo)) in LN_BY_128.iter().enumerate() {
            let centre = 1.0 + (j as f64 + 0.5) / 128.0;
            assert_eq!(inverse, 1.0 / centre, "1/c_{j}");
            assert!(ulps(hi, -inverse.ln()) <= 1, "−ln d_{j}");
            assert!(lo.abs() <= 0.5 * f64::EPSILON * hi, "−ln d_{j}'s low part");
        }
    }

    #[test]
    fn exp_is_within_one_ulp_of_libm() {
        let worst = worst_ulps(
            ARGUMENTS,
            |rng| (rng.random_range(-708.0..709.7), 0.0),
            |x, _| exp(x),
            |x, _| x.exp(),
        );
        assert!(worst.0 <= 1, "{worst:?}");
        let small = worst_ulps(
            ARGUMENTS / 10,
            |rng| (rng.random_range(-1e-3..1e-3), 0.0),
            |x, _| exp(x),
            |x, _| x.exp(),
        );
        assert!(small.0 <= 1, "{small:?}");
    }

    #[test]
    fn powers_are_within_one_ulp_of_libm() {
        let worst = worst_ulps(
            ARGUMENTS,
            |rng| {
                let x = 10f64.powf(rng.random_range(-300.0..300.0));
                (x, rng.random_range(0.0..2.0))
            },
            powf,
            f64::powf,
        );
        assert!(worst.0 <= 1, "{worst:?}");
        // The laws' own range: |s| near the settling radius and below, exponents in (0, 1).
        let laws = worst_ulps(
            ARGUMENTS,
            |rng| {
                let x = 10f64.powf(rng.random_range(-12.0..4.0));
                (x, rng.random_range(0.05..0.95))
            },
            powf,
            f64::powf,
        );
        assert!(laws.0 <= 1, "{laws:?}");
    }

    #[test]
    fn tanh_is_within_two_ulp_of_libm() {
        // Uniform where the minimum-time law's slope puts its arguments, and log-uniform down
        // to the subnormals.
        let draw = |rng: &mut ChaCha8Rng| {
            let x = if rng.random_bool(0.5) {
                rng.random_range(0.0..25.0)
            } else {
                10f64.powf(rng.random_range(-310.0..1.5))
            };
            (if rng.random_bool(0.5) { x } else { -x }, 0.0)
        };
        let worst = worst_ulps(ARGUMENTS, draw, |x, _| tanh(x), |x, _| x.tanh());
        assert!(worst.0 <= 2, "{worst:?}");
    }

    #[test]
    fn ln_is_within_one_ulp_of_libm() {
        let worst = worst_ulps(
            ARGUMENTS,
            |rng| (10f64.powf(rng.random_range(-320.0..308.0)), 0.0),
            |x, _| ln(x),
            |x, _| x.ln(),
        );
        assert!(worst.0 <= 1, "{worst:?}");
        // Around 1, where the universal law's gain starts, on both sides of the series' edge.
        let near_one = worst_ulps(
            ARGUMENTS,
            |rng| {
                (
                    1.0 + rng.random_range(-0.02..0.02) * 10f64.powf(rng.random_range(-12.0..0.0)),
                    0.0,
                )
            },
            |x, _| ln(x),
            |x, _| x.ln(),
        );
        assert!(near_one.0 <= 1, "{near_one:?}");
    }

    #[test]
    fn half_pi_parts_are_exact_in_products_and_add_up() {
        for part in [HALF_PI_1, HALF_PI_2] {
            assert_eq!(
                part.to_bits() & ((1 << 20) - 1),
                0,
                "{part}: 33 significant bits"
            );
        }
        assert_eq!(HALF_PI_1 + HALF_PI_2, std::f64::consts::FRAC_PI_2);
        assert!(HALF_PI_3 < HALF_PI_2 * 2f64.powi(-32));
    }

    #[test]
    fn cos_is_within_one_ulp_of_libm() {
        // The universal law's arguments, √ln k ≤ √710, then the whole domain.
        for range in [0.0..30.0, -1.0e6..1.0e6] {
            let worst = worst_ulps(
                ARGUMENTS,
                |rng| (rng.random_range(range.clone()), 0.0),
                |x, _| cos(x),
                |x, _| x.cos(),
            );
            assert!(worst.0 <= 1, "{range:?}: {worst:?}");
        }
    }

    #[test]
    fn lanes_give_the_bits_of_one_lane_at_a_time() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..100_000 {
            let x: [f64; 4] = std::array::from_fn(|_| 10f64.powf(rng.random_range(-320.0..308.0)));
            let t: [f64; 4] = std::array::from_fn(|_| rng.random_range(-30.0..30.0));
            let y = rng.random_range(0.01..2.0);
            let (xs, ts) = (Lanes(x), Lanes(t));
            let (powers, exps) = (powf(xs, Lanes::splat(y)), exp(ts * Lanes::splat(25.0)));
            let tanhs = tanh(ts);
            let (logs, cosines) = (ln(xs), cos(ts * Lanes::splat(1000.0)));
            for l in 0..4 {
                assert_eq!(logs.0[l].to_bits(), ln(x[l]).to_bits(), "ln {}", x[l]);
                assert_eq!(
                    cosines.0[l].to_bits(),
                    cos(t[l] * 1000.0).to_bits(),
                    "cos {}",
                    t[l] * 1000.0
                );
                assert_eq!(tanhs.0[l].to_bits(), tanh(t[l]).to_bits(), "tanh {}", t[l]);
                assert_eq!(
                    powers.0[l].to_bits(),
                    powf(x[l], y).to_bits(),
                    "{}^{y}",
                    x[l]
                );
                assert_eq!(
                    exps.0[l].to_bits(),
                    exp(t[l] * 25.0).to_bits(),
                    "exp {}",
                    t[l]
                );
            }
        }
    }

    #[test]
    fn edge_values() {
        assert_eq!(exp(-800.0), 0.0);
        assert_eq!(exp(800.0), f64::INFINITY);
        assert!(exp(f64::NAN).is_nan());
        for x in [-709.0, -720.0, -740.0, -745.0, 709.5, 709.78] {
            assert!(ulps(exp(x), x.exp()) <= 1, "exp({x})");
        }
        assert_eq!(powf(0.0, 0.5), 0.0);
        assert_eq!(powf(f64::INFINITY, 0.5), f64::INFINITY);
        assert!(powf(f64::NAN, 0.5).is_nan());
        for x in [5e-324, 1e-310, f64::MIN_POSITIVE, f64::MAX] {
            for y in [0.05, 0.5, 0.95, 1.0, 1.5] {
                assert!(ulps(powf(x, y), x.powf(y)) <= 1, "{x}^{y}");
            }
        }
        assert_eq!(powf(1.0, 0.7), 1.0);
        assert_eq!(powf(7.0, 1.0), 7.0);
        assert_eq!(ln(f64::INFINITY), f64::INFINITY);
        assert!(ln(f64::NAN).is_nan());
        assert!(ln(f64::NEG_INFINITY).is_nan());
        assert_eq!(ln(1.0).to_bits(), 0);
        for x in [
            5e-324,
            1e-310,
            f64::MIN_POSITIVE,
            f64::MAX,
            0.5,
            2.0,
            1.0 - 1.0 / 128.0,
        ] {
            assert!(ulps(ln(x), x.ln()) <= 1, "ln({x})");
        }
        assert!(cos(f64::INFINITY).is_nan() && cos(f64::NAN).is_nan());
        assert_eq!(cos(-0.0), 1.0);
        for x in [
            1e-300,
            1e-8,
            0.785,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            1e6,
            -1e6,
        ] {
            let (ours, theirs) = (cos(x), x.cos());
            assert!(ours == theirs || ulps(ours, theirs) <= 1, "cos({x})");
        }
        assert!(tanh(f64::NAN).is_nan());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(tanh(1e-310), 1e-310);
        assert_eq!(tanh(-5e-324), -5e-324);
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        for x in [1.0, -1.0, 1.0 - f64::EPSILON, 0.5, 1e-8, 19.0, 21.9, 22.0] {
            assert!(ulps(tanh(x), x.tanh()) <= 2, "tanh({x})");
        }
    }
}
