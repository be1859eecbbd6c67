//! Step-response figures (issue 5, command-step test), named and defined as python-control's
//! `step_info` names and defines them for a sampled response: the final value is the response's
//! last sample, rise time runs from 10 % to 90 % of it, the settling time is the instant after
//! which the response stays within 2 % of it, overshoot and undershoot are in percent of it.
//! Written here because no Rust crate offers these definitions on sampled data.

use serde::Serialize;

/// The figures of one step response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "PascalCase")]
pub struct StepInfo {
    /// time from first reaching 10 % of the final value to first reaching 90 %, s
    pub rise_time: f64,
    /// time after which the response stays within 2 % of the final value, s
    pub settling_time: f64,
    /// smallest value after the rise
    pub settling_min: f64,
    /// largest value after the rise
    pub settling_max: f64,
    /// `(peak − final) / final`, percent (0 if the response never exceeds its final value)
    pub overshoot: f64,
    /// the deepest excursion to the wrong side of zero, percent of the final value
    pub undershoot: f64,
    /// largest `|y|`
    pub peak: f64,
    /// when the peak occurs, s
    pub peak_time: f64,
    /// the final value (last sample)
    pub steady_state_value: f64,
}

/// The step-response figures of samples `y` at times `t`; `None` if the response has no
/// usable final value (empty, non-finite or zero).
pub fn step_info(t: &[f64], y: &[f64]) -> Option<StepInfo> {
    let (&last, &t_end) = (y.last()?, t.last()?);
    if t.len() != y.len() || !last.is_finite() || last == 0.0 {
        return None;
    }
    let final_value = last;
    let scaled = |v: f64| v / final_value;
    let first_reaching = |fraction: f64| {
        y.iter()
            .position(|&v| scaled(v) >= fraction)
            .map(|i| (i, t[i]))
    };
    let (rise_start, t10) = first_reaching(0.1)?;
    let (rise_end, t90) = first_reaching(0.9)?;
    let _ = rise_start;
    let threshold = 0.02;
    let settling_time = match y
        .iter()
        .rposition(|&v| (scaled(v) - 1.0).abs() >= threshold)
    {
        Some(i) if i + 1 < t.len() => t[i + 1],
        Some(_) => t_end,
        None => t[0],
    };
    let after_rise = &y[rise_end..];
    let settling_min = after_rise.iter().copied().fold(f64::INFINITY, f64::min);
    let settling_max = after_rise.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (peak_index, peak) =
        y.iter()
            .map(|v| v.abs())
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (i, v)| if v > best.1 { (i, v) } else { best },
            );
    let largest = y
        .iter()
        .copied()
        .map(scaled)
        .fold(f64::NEG_INFINITY, f64::max);
    let smallest = y.iter().copied().map(scaled).fold(f64::INFINITY, f64::min);
    Some(StepInfo {
        rise_time: t90 - t10,
        settling_time,
        settling_min,
        settling_max,
        overshoot: (100.0 * (largest - 1.0)).max(0.0),
        undershoot: (-100.0 * smallest).max(0.0),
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
        assert!(step_info(&t, &vec![0.0; t.len()]).is_none());
    }
}
