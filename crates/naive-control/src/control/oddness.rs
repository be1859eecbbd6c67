//! The numerical check of a law's claim to be odd ([`Controller::is_odd`]): studies mirror
//! the runs of an odd law instead of simulating them, so a false claim would copy wrong runs
//! into the results. A law of one's own is checked once, when it is built, at the points of
//! [`oddness_points`]: the command, the states' rates, the initial states and (for a law that
//! restarts) the restarted states at a point and at its mirror image must be exact mirror
//! images.

use super::{Controller, Measurement, Sensing, StateVector};
use crate::error::ConfigError;
use crate::params::format_number;

/// How many points a law's oddness is checked at.
pub const ODDNESS_POINTS: usize = 40;

/// The points `(τ, xc, y)` an odd law is checked at, for a law with `states` states measuring
/// `sensing` and restarting every `period` seconds (if it does): cycle times across `[0, 20]`
/// s (across the period for a law that restarts), the law's states zero for the first ten and
/// then spread over `[−3, 3]`, the measured outputs (as many as the law reads, and at least
/// two) with their first two on the paper's circle of radius 5 and inside it, the others at
/// the same radius. A position-only law's outputs after the first are NaN, as its sensor
/// gives them (conventions §1.1).
pub fn oddness_points(
    states: usize,
    sensing: Sensing,
    period: Option<f64>,
) -> impl Iterator<Item = (f64, Vec<f64>, Vec<f64>)> {
    let span = period.filter(|p| p.is_finite() && *p > 0.0).unwrap_or(20.0);
    (0..ODDNESS_POINTS).map(move |i| {
        let i_f = i as f64;
        let tau = span * i_f / ODDNESS_POINTS as f64;
        let angle = std::f64::consts::TAU * (i_f + 0.5) / 20.0;
        let radius = if i < 20 { 5.0 } else { 0.2 * (i_f - 19.0) };
        let xc = (0..states)
            .map(|k| {
                if i < 10 {
                    0.0
                } else {
                    3.0 * (0.7 * i_f + 1.3 * k as f64).sin()
                }
            })
            .collect();
        let outputs = (0..sensing.outputs().max(2))
            .map(|k| match (k, sensing) {
                (0, _) => radius * angle.cos(),
                (_, Sensing::Position) => f64::NAN,
                (1, _) => radius * angle.sin(),
                _ => radius * (angle * k as f64).cos(),
            })
            .collect();
        (tau, xc, outputs)
    })
}

/// Each state's sign under the mirror, read from the law at the points whose states are zero
/// (where the mirror of the states is the same whichever their signs): `1.0` for a state that
/// stays (an adaptive gain, whose rate is even in the measurement: the same at `y` and `−y`,
/// or whose initial value is the same from `y` and `−y`), `−1.0` for one that is negated (the
/// rest, as the trait's rule has it).
fn state_signs<C: Controller>(law: &C, points: &[(f64, Vec<f64>, Vec<f64>)]) -> Vec<f64> {
    let mut signs = vec![-1.0; C::State::DIM];
    for (tau, xc, outputs) in points
        .iter()
        .filter(|(_, xc, _)| xc.iter().all(|&x| x == 0.0))
    {
        let negated = negated(outputs);
        let (y, y_negated) = (Measurement::new(outputs), Measurement::new(&negated));
        let zero = C::State::from_slice(xc);
        let rates = law.evaluate(*tau, &zero, &y).1;
        let rates_negated = law.evaluate(*tau, &zero, &y_negated).1;
        let start = law.initial_state(&y);
        let start_negated = law.initial_state(&y_negated);
        for (k, sign) in signs.iter_mut().enumerate() {
            let same = |a: &[f64], b: &[f64]| a[k] != 0.0 && a[k] == b[k];
            if same(rates.as_slice(), rates_negated.as_slice())
                || same(start.as_slice(), start_negated.as_slice())
            {
                *sign = 1.0;
            }
        }
    }
    signs
}

/// Refuse a law named `name` that claims to be odd ([`Controller::is_odd`]) but is not at one
/// of the points of [`oddness_points`]: the error names the point and what differs. At the
/// mirrored point the measurement is negated and so is each state, except the states that
/// stay under the mirror ([`state_signs`]: gains, whose runs from `x0` and `−x0` are the
/// same). A law that makes no claim passes unchecked.
pub fn check_oddness<C: Controller>(name: &str, law: &C) -> Result<(), ConfigError> {
    if !law.is_odd() {
        return Ok(());
    }
    let points: Vec<_> =
        oddness_points(C::State::DIM, law.sensing(), law.restart_period()).collect();
    let signs = state_signs(law, &points);
    let mirror = |x: &[f64]| -> Vec<f64> { x.iter().zip(&signs).map(|(x, s)| s * x).collect() };
    // `b` is the mirror image of `a` (a NaN answering a NaN)
    let mirrors = |a: &[f64], b: &[f64]| {
        mirror(a)
            .iter()
            .zip(b)
            .position(|(&x, &z)| !(x == z || (x.is_nan() && z.is_nan())))
    };
    let refuse = |what: String| {
        Err(ConfigError::NotOdd {
            controller: name.to_string(),
            point: what,
        })
    };
    let list = |values: &[f64]| {
        let shown: Vec<String> = values.iter().map(|&v| format_number(v)).collect();
        format!("({})", shown.join(", "))
    };
    let restarts = law.restart_period().is_some();
    for (tau, xc, outputs) in &points {
        let at = format!(
            "at τ = {}, xc = {}, y = {}",
            format_number(*tau),
            list(xc),
            list(outputs)
        );
        let negated = negated(outputs);
        let (y, y_mirrored) = (&Measurement::new(outputs), Measurement::new(&negated));
        let start = law.initial_state(y);
        let start_mirrored = law.initial_state(&y_mirrored);
        if let Some(k) = mirrors(start.as_slice(), start_mirrored.as_slice()) {
            return refuse(format!(
                "{at}, its initial state {k} is {} but {} from −y",
                format_number(start.as_slice()[k]),
                format_number(start_mirrored.as_slice()[k])
            ));
        }
        let plus = C::State::from_slice(xc);
        let minus = C::State::from_slice(&mirror(xc));
        let (u, rates) = law.evaluate(*tau, &plus, y);
        let (u_mirrored, rates_mirrored) = law.evaluate(*tau, &minus, &y_mirrored);
        if !(u_mirrored == -u || (u.is_nan() && u_mirrored.is_nan())) {
            return refuse(format!(
                "{at}, its command is {} but {} at the mirrored point",
                format_number(u),
                format_number(u_mirrored)
            ));
        }
        if let Some(k) = mirrors(rates.as_slice(), rates_mirrored.as_slice()) {
            return refuse(format!(
                "{at}, the rate of its state {k} is {} but {} at the mirrored point",
                format_number(rates.as_slice()[k]),
                format_number(rates_mirrored.as_slice()[k])
            ));
        }
        if restarts {
            let restarted = law.restart(&plus, y);
            let restarted_mirrored = law.restart(&minus, &y_mirrored);
            if let Some(k) = mirrors(restarted.as_slice(), restarted_mirrored.as_slice()) {
                return refuse(format!(
                    "{at}, its state {k} after a restart is {} but {} at the mirrored point",
                    format_number(restarted.as_slice()[k]),
                    format_number(restarted_mirrored.as_slice()[k])
                ));
            }
        }
    }
    Ok(())
}

/// The outputs `y` negated.
fn negated(y: &[f64]) -> Vec<f64> {
    y.iter().map(|v| -v).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{ControllerId, LawSink};

    /// Checks every built-in law through the sink, as a law of one's own would be checked.
    struct Check(&'static str);

    impl LawSink for Check {
        type Output = Result<(), ConfigError>;

        fn accept<C: Controller + 'static>(self, law: C) -> Self::Output {
            check_oddness(self.0, &law)
        }
    }

    /// Every built-in law that says it is odd passes the check: the points and the comparison
    /// accept what the mirror test proves bit for bit.
    #[test]
    fn every_built_in_odd_law_passes() {
        let mut odd = 0;
        for &id in ControllerId::ALL {
            let law_is_odd = id.construct(&id.nominal_params(), IsOdd).unwrap();
            id.construct(&id.nominal_params(), Check(id.as_str()))
                .unwrap()
                .unwrap_or_else(|e| panic!("{id}: {e}"));
            odd += usize::from(law_is_odd);
        }
        assert!(odd > 10, "only {odd} built-in laws are odd");
    }

    struct IsOdd;

    impl LawSink for IsOdd {
        type Output = bool;

        fn accept<C: Controller + 'static>(self, law: C) -> bool {
            law.is_odd()
        }
    }

    /// A law `u = −q1 − q2 + bias` that claims to be odd.
    #[derive(Clone)]
    struct Biased(f64);

    impl Controller for Biased {
        type State = [f64; 0];

        fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
            (-y.q1() - y.q2() + self.0, [])
        }

        fn is_odd(&self) -> bool {
            true
        }
    }

    #[test]
    fn a_false_claim_is_refused_with_its_point() {
        let error = check_oddness("biased", &Biased(0.25))
            .unwrap_err()
            .to_string();
        // the first point: τ = 0, y on the circle at 9°
        let angle = std::f64::consts::TAU * 0.5 / 20.0;
        let (q1, q2) = (5.0 * angle.cos(), 5.0 * angle.sin());
        let expected = format!(
            "controller 'biased' claims to be odd, but is not: at τ = 0, xc = (), y = ({}, {}), \
             its command is {} but {} at the mirrored point",
            format_number(q1),
            format_number(q2),
            format_number(-q1 - q2 + 0.25),
            format_number(q1 + q2 + 0.25),
        );
        assert_eq!(error, expected);
        assert!(check_oddness("unbiased", &Biased(0.0)).is_ok());
    }

    /// A law with a state whose rate is even (`xc' = q1²`, so the state stays under the
    /// mirror, as a gain does) but whose command treats it as odd (`u = −q1 − xc`).
    #[derive(Clone)]
    struct EvenRate;

    impl Controller for EvenRate {
        type State = [f64; 1];

        fn evaluate(&self, _tau: f64, xc: &[f64; 1], y: &Measurement) -> (f64, [f64; 1]) {
            (-y.q1() - xc[0], [y.q1() * y.q1()])
        }

        fn is_odd(&self) -> bool {
            true
        }
    }

    /// The same state used as a gain (`u = −xc·q1`): odd, as the adaptive laws are.
    #[derive(Clone)]
    struct Gain;

    impl Controller for Gain {
        type State = [f64; 1];

        fn evaluate(&self, _tau: f64, xc: &[f64; 1], y: &Measurement) -> (f64, [f64; 1]) {
            (-xc[0] * y.q1(), [y.q1() * y.q1()])
        }

        fn is_odd(&self) -> bool {
            true
        }
    }

    #[test]
    fn a_state_that_stays_under_the_mirror_is_checked_as_a_gain() {
        let error = check_oddness("even-rate", &EvenRate)
            .unwrap_err()
            .to_string();
        // the first point with a state: the eleventh, xc = 3 sin 7
        let xc = format_number(3.0 * 7.0_f64.sin());
        assert!(
            error.contains(&format!("xc = ({xc})")) && error.contains("its command is"),
            "unexpected message: {error}"
        );
        assert!(check_oddness("gain", &Gain).is_ok());
    }

    /// A law handed over already built (as a Python law is) is checked once, and every
    /// build of it refused.
    #[test]
    fn a_fixed_law_with_a_false_claim_cannot_be_built() {
        let definition: crate::engine::LawDefinition =
            crate::engine::LawDefinition::fixed("biased-fixed", Biased(0.25)).unwrap();
        for _ in 0..2 {
            let error = definition.build_nominal().unwrap_err();
            assert!(
                matches!(&error, ConfigError::NotOdd { controller, .. } if controller == "biased-fixed"),
                "{error}"
            );
        }
        let unbiased: crate::engine::LawDefinition =
            crate::engine::LawDefinition::fixed("unbiased-fixed", Biased(0.0)).unwrap();
        assert!(unbiased.build_nominal().is_ok());
    }

    #[test]
    fn a_law_that_makes_no_claim_is_not_checked() {
        #[derive(Clone)]
        struct Even;
        impl Controller for Even {
            type State = [f64; 0];
            fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
                (y.q1() * y.q1(), [])
            }
        }
        assert!(check_oddness("even", &Even).is_ok());
    }
}
