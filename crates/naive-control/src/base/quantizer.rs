//! Uniform mid-tread quantisation: what an analog-to-digital converter makes of a measurement
//! and a digital-to-analog converter of a command (conventions §3.11).
//!
//! A converter of `b` bits over `[−R, R]` has the quantum `Δ = 2R / 2^b`; a value `v` is read
//! as `Δ·round(v/Δ)`, rounded half away from zero, and held within `[−R, R]`. Zero is a level
//! (mid-tread), and the levels are symmetric, so a quantised odd loop stays odd; the top code
//! `R` is the one level more than `b` bits hold, kept for that symmetry (a two's-complement
//! converter would stop at `R − Δ`).

/// The most bits a converter may have: beyond 52 the quantum is below a double's resolution
/// of a value near the range, and quantising changes nothing.
pub const MAX_BITS: u32 = 52;

/// A uniform mid-tread quantiser of `bits` bits over `[−range, range]`.
///
/// ```
/// use naive_control::base::Quantizer;
/// let adc = Quantizer::new(3, 1.0).unwrap(); // Δ = 2/8 = 0.25
/// assert_eq!(adc.apply(0.3), 0.25);
/// assert_eq!(adc.apply(-0.13), -0.25);
/// assert_eq!(adc.apply(0.1), 0.0);
/// assert_eq!(adc.apply(7.0), 1.0);
/// assert!(Quantizer::new(0, 1.0).is_none());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantizer {
    bits: u32,
    range: f64,
    quantum: f64,
}

impl Quantizer {
    /// The quantiser of `bits` in `1..=`[`MAX_BITS`] over `[−range, range]`, `range` in
    /// `(0, 1e300]`; `None` otherwise.
    pub fn new(bits: u32, range: f64) -> Option<Quantizer> {
        if !((1..=MAX_BITS).contains(&bits) && range > 0.0 && range <= 1e300) {
            return None;
        }
        let quantum = 2.0 * range / 2f64.powi(bits as i32);
        (quantum > 0.0 && quantum.is_finite()).then_some(Quantizer {
            bits,
            range,
            quantum,
        })
    }

    /// The number of bits.
    pub fn bits(&self) -> u32 {
        self.bits
    }

    /// The range `R` of `[−R, R]`.
    pub fn range(&self) -> f64 {
        self.range
    }

    /// The quantum `Δ = 2R / 2^b`.
    pub fn quantum(&self) -> f64 {
        self.quantum
    }

    /// `value` quantised: `Δ·round(value/Δ)` within `[−R, R]` (NaN stays NaN, so a diverged
    /// run still shows as one).
    #[inline(always)]
    pub fn apply(&self, value: f64) -> f64 {
        let level = (value / self.quantum).round() * self.quantum;
        level.clamp(-self.range, self.range)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_are_symmetric_and_zero_is_one() {
        let q = Quantizer::new(4, 2.0).unwrap();
        assert_eq!(q.quantum(), 0.25);
        for k in -40..=40 {
            let v = f64::from(k) * 0.0371;
            assert_eq!(q.apply(-v), -q.apply(v), "{v}");
            let level = q.apply(v) / q.quantum();
            assert_eq!(level, level.round(), "{v}");
            assert!(q.apply(v).abs() <= 2.0);
            assert!(
                (q.apply(v) - v).abs() <= 0.125 + 1e-15 || v.abs() > 2.0,
                "{v}"
            );
        }
        assert_eq!(q.apply(0.0), 0.0);
        assert_eq!(q.apply(0.125), 0.25); // half away from zero
        assert!(q.apply(f64::NAN).is_nan());
    }

    #[test]
    fn bad_converters_are_refused() {
        assert!(Quantizer::new(0, 1.0).is_none());
        assert!(Quantizer::new(MAX_BITS + 1, 1.0).is_none());
        assert!(Quantizer::new(8, 0.0).is_none());
        assert!(Quantizer::new(8, f64::INFINITY).is_none());
        assert!(Quantizer::new(8, f64::NAN).is_none());
        assert!(Quantizer::new(MAX_BITS, 1e300).is_some());
        assert!(Quantizer::new(8, f64::MAX).is_none());
    }
}
