//! Step-response figures, named and defined as python-control's `step_info` names and defines
//! them for a sampled response whose final value is its last sample (python-control 0.10.2,
//! `control.timeresp.step_info` with `RiseTimeLimits = (0.1, 0.9)` and
//! `SettlingTimeThreshold = 0.02`). Written here because no Rust crate offers these
//! definitions on sampled data.
//!
//! With `f` the final value and `s = sign(f)` (−1, 0 or 1):
//!
//! - the rise starts at the first sample with `s·(y − 0.1·f) ≥ 0` and ends at the first with
//!   `s·(y − 0.9·f) ≥ 0`: a sample exactly at 10 % or 90 % of `f` counts as reached, and for a
//!   negative `f` "reaching" means going down to the threshold;
//! - the response is settled from the sample after the last one with `|y/f − 1| ≥ 0.02`;
//! - `settling_min` and `settling_max` are the smallest and largest of `f` and the samples
//!   from the end of the rise on;
//! - overshoot is `100·(max(s·y) − |f|)/|f|` when positive, else 0, and undershoot
//!   `−100·y_u/f` for the sample `y_u` that minimises `s·y`, when `s·y_u < 0`, else 0, so
//!   both are percentages of `|f|` measured away from zero on `f`'s side and on the other;
//! - the peak is the largest `|y|`, at its first occurrence.
//!
//! A final value of zero gives figures as well, as in python-control: `s = 0` makes both rise
//! thresholds hold at the first sample, so the rise time is 0 and `settling_min` and
//! `settling_max` cover the whole response (and 0); every nonzero sample is outside any band
//! relative to 0 while zero samples are inside (`0/0` is NaN, which fails the comparison), so
//! the settling time is the time of the first sample of the final run of exact zeros;
//! overshoot and undershoot are 0; peak and peak time are as usual. A final value that is not
//! finite gives no figures (`None`), where python-control returns NaN figures.

use crate::base::json_number;
use serde::{Deserialize, Serialize};

/// The figures of one step response (see the module documentation for the definitions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "PascalCase")]
pub struct StepInfo {
    /// time from first reaching 10 % of the final value to first reaching 90 % (0 when the
    /// final value is 0), s
    #[serde(deserialize_with = "json_number::number")]
    pub rise_time: f64,
    /// time from which on the response stays within 2 % of the final value (for a final value
    /// of 0: from which on it is exactly 0), s
    #[serde(deserialize_with = "json_number::number")]
    pub settling_time: f64,
    /// smallest of the final value and the samples from the end of the rise on
    #[serde(deserialize_with = "json_number::number")]
    pub settling_min: f64,
    /// largest of the final value and the samples from the end of the rise on
    #[serde(deserialize_with = "json_number::number")]
    pub settling_max: f64,
    /// how far the response goes beyond its final value, percent of `|final|` (0 if it never
    /// does, and when the final value is 0)
    #[serde(deserialize_with = "json_number::number")]
    pub overshoot: f64,
    /// the deepest excursion to the side of zero opposite the final value, percent of
    /// `|final|` (0 if there is none, and when the final value is 0)
    #[serde(deserialize_with = "json_number::number")]
    pub undershoot: f64,
    /// largest `|y|`
    #[serde(deserialize_with = "json_number::number")]
    pub peak: f64,
    /// when the peak first occurs, s
    #[serde(deserialize_with = "json_number::number")]
    pub peak_time: f64,
    /// the final value (last sample)
    #[serde(deserialize_with = "json_number::number")]
    pub steady_state_value: f64,
}

/// The step-response figures of samples `y` at times `t`; `None` if `t` and `y` differ in
/// length, are empty, or the final value (the last sample) is not finite.
pub fn step_info(t: &[f64], y: &[f64]) -> Option<StepInfo> {
    let (&final_value, &t_end) = (y.last()?, t.last()?);
    if t.len() != y.len() || !final_value.is_finite() {
        return None;
    }
    // numpy's sign: 0 for a zero final value, so that every sample meets both thresholds.
    let sign = if final_value > 0.0 {
        1.0
    } else if final_value < 0.0 {
        -1.0
    } else {
        0.0
    };
    // The last sample meets both thresholds, so the search always succeeds.
    let first_reaching = |fraction: f64| {
        let threshold = fraction * final_value;
        y.iter().position(|&v| sign * (v - threshold) >= 0.0)
    };
    let (rise_start, rise_end) = (first_reaching(0.1)?, first_reaching(0.9)?);
    let settled = y
        .iter()
        .rposition(|&v| (v / final_value - 1.0).abs() >= 0.02)
        .map_or(0, |i| i + 1);
    // The last sample is inside the band (or, for a zero final value, exactly 0), so
    // `settled` is a sample.
    let settling_time = t.get(settled).copied().unwrap_or(t_end);
    let after_rise = &y[rise_end..];
    let settling_min = after_rise.iter().copied().fold(final_value, f64::min);
    let settling_max = after_rise.iter().copied().fold(final_value, f64::max);
    let beyond = y
        .iter()
        .map(|&v| sign * v)
        .fold(f64::NEG_INFINITY, f64::max);
    let excess = beyond.abs() - final_value.abs();
    let overshoot = if excess > 0.0 {
        (100.0 * excess / final_value).abs()
    } else {
        0.0
    };
    // The first sample that minimises s·y.
    let deepest = y
        .iter()
        .copied()
        .reduce(|best, v| if sign * v < sign * best { v } else { best })?;
    let undershoot = if sign * deepest < 0.0 {
        -100.0 * deepest / final_value
    } else {
        0.0
    };
    let (peak_index, peak) =
        y.iter()
            .map(|v| v.abs())
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (i, v)| if v > best.1 { (i, v) } else { best },
            );
    Some(StepInfo {
        rise_time: t[rise_end] - t[rise_start],
        settling_time,
        settling_min,
        settling_max,
        overshoot,
        undershoot,
        peak,
        peak_time: t[peak_index],
        steady_state_value: final_value,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t)`: overshoot `e^{−πζ/√(1−ζ²)}`, peak at
    /// `π/ω_d`.
    #[test]
    fn second_order_step_response_has_its_textbook_figures() {
        let (zeta, wn) = (0.5_f64, 2.0_f64);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let t: Vec<f64> = (0..=40_000).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                1.0 - (-zeta * wn * t).exp()
                    * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
            })
            .collect();
        let info = step_info(&t, &y).unwrap();
        let overshoot = 100.0 * (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        assert!((info.overshoot - overshoot).abs() < 1e-3, "{info:?}");
        assert!(
            (info.peak_time - std::f64::consts::PI / wd).abs() < 2e-3,
            "{info:?}"
        );
        assert!(info.rise_time > 0.5 && info.rise_time < 1.0, "{info:?}");
        // the 2 % envelope e^{−ζωn t}/√(1−ζ²) = 0.02 bounds the settling time from above
        let envelope = -(0.02 * (1.0 - zeta * zeta).sqrt()).ln() / (zeta * wn);
        assert!(
            info.settling_time <= envelope && info.settling_time > 2.0,
            "{info:?}"
        );
        assert_eq!(info.undershoot, 0.0);
    }

    fn assert_figures(got: StepInfo, want: StepInfo) {
        let pairs = [
            (got.rise_time, want.rise_time, "rise_time"),
            (got.settling_time, want.settling_time, "settling_time"),
            (got.settling_min, want.settling_min, "settling_min"),
            (got.settling_max, want.settling_max, "settling_max"),
            (got.overshoot, want.overshoot, "overshoot"),
            (got.undershoot, want.undershoot, "undershoot"),
            (got.peak, want.peak, "peak"),
            (got.peak_time, want.peak_time, "peak_time"),
            (
                got.steady_state_value,
                want.steady_state_value,
                "steady_state_value",
            ),
        ];
        for (g, w, name) in pairs {
            assert!(
                (g - w).abs() <= 1e-12 * w.abs().max(1.0),
                "{name}: {g} != {w}"
            );
        }
    }

    // The expected figures below were worked out by hand from the definitions and agree with
    // python-control 0.10.2's `step_info(y, T=t)` to the last digit printed.

    #[test]
    fn samples_exactly_at_ten_percent_count_as_reached() {
        // 0.1·5.375 / 5.375 rounds to just below 0.1, but 0.1·5.375 − 0.1·5.375 = 0.
        let f = 5.375;
        let t = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0];
        let y = [0.0, 0.1 * f, 2.0, 0.9 * f, 5.6, 5.3, f];
        let want = StepInfo {
            rise_time: 1.0,     // 0.5 (10 %) to 1.5 (90 %)
            settling_time: 2.5, // 5.6 is 4.2 % off, 5.3 only 1.4 %
            settling_min: 0.9 * f,
            settling_max: 5.6,
            overshoot: 100.0 * (5.6 - f) / f, // 4.186 %
            undershoot: 0.0,
            peak: 5.6,
            peak_time: 2.0,
            steady_state_value: f,
        };
        assert_figures(step_info(&t, &y).unwrap(), want);
    }

    #[test]
    fn negative_final_value_with_a_sample_exactly_at_ninety_percent() {
        // Reaching means going down to 0.1·f = −0.45 and 0.9·f = −4.05; 0.3 is undershoot, on
        // the wrong side of zero. 0.9·(−4.5) / (−4.5) rounds to just below 0.9.
        let f = -4.5;
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let y = [0.0, 0.3, 0.1 * f, 0.9 * f, -4.8, -4.45, f];
        let want = StepInfo {
            rise_time: 1.0,     // 2 (10 %) to 3 (90 %)
            settling_time: 5.0, // −4.8 is 6.7 % off, −4.45 only 1.1 %
            settling_min: -4.8,
            settling_max: 0.9 * f,
            overshoot: 100.0 * (4.8 - 4.5) / 4.5, // 6.667 % beyond −4.5
            undershoot: 100.0 * 0.3 / 4.5,        // 6.667 % on the positive side
            peak: 4.8,
            peak_time: 4.0,
            steady_state_value: f,
        };
        assert_figures(step_info(&t, &y).unwrap(), want);
    }

    #[test]
    fn zero_final_value_gives_figures_as_python_control_does() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [0.0, 0.5, -0.2, 0.1, 0.0, 0.0];
        let want = StepInfo {
            rise_time: 0.0,
            settling_time: 4.0, // first sample of the final run of zeros
            settling_min: -0.2,
            settling_max: 0.5,
            overshoot: 0.0,
            undershoot: 0.0,
            peak: 0.5,
            peak_time: 1.0,
            steady_state_value: 0.0,
        };
        assert_figures(step_info(&t, &y).unwrap(), want);
        let flat = StepInfo {
            settling_time: 0.0,
            settling_min: 0.0,
            settling_max: 0.0,
            peak: 0.0,
            peak_time: 0.0,
            ..want
        };
        assert_figures(step_info(&t, &[0.0; 6]).unwrap(), flat);
    }

    #[test]
    fn unusable_input_gives_none() {
        let t = [0.0, 1.0, 2.0];
        assert!(step_info(&t, &[0.0, 1.0, f64::NAN]).is_none());
        assert!(step_info(&t, &[0.0, 1.0, f64::INFINITY]).is_none());
        assert!(step_info(&t, &[0.0, 1.0]).is_none());
        assert!(step_info(&[], &[]).is_none());
    }
}
