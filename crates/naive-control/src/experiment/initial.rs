//! The initial conditions of the study (conventions §1.3): 20 points on the circle of radius 5
//! in the `(q1, q2)` plane at angles `18°·k`, `k = 0..19`; the first is `(5, 0)`. The second
//! half is the exact negation of the first (angle `18°·k + 180°` to within rounding), so that an
//! odd loop's runs come in mirror pairs that need simulating once (see
//! [`crate::control::Controller::is_odd`]).

use crate::base::InitialPoint;
use crate::error::{ConfigError, Field};
use crate::params::format_number;
use crate::sim::SimConfig;

/// Radius of the circle of initial conditions.
pub const INITIAL_RADIUS: f64 = 5.0;
/// Number of initial conditions.
pub const INITIAL_COUNT: usize = 20;

/// The 20 initial conditions `(q10, q20)`.
pub fn initial_conditions() -> [InitialPoint; INITIAL_COUNT] {
    const HALF: usize = INITIAL_COUNT / 2;
    let point = |k: usize| {
        let angle = (18.0 * k as f64).to_radians();
        [INITIAL_RADIUS * angle.cos(), INITIAL_RADIUS * angle.sin()]
    };
    // `+ 0.0` turns a negated zero into a plain one (JSON prints `-0.0` otherwise).
    std::array::from_fn(|k| {
        if k < HALF {
            InitialPoint::from(point(k))
        } else {
            let [q1, q2] = point(k - HALF);
            InitialPoint::from([-q1 + 0.0, -q2 + 0.0])
        }
    })
}

/// `count` points on the circle of radius `radius` at angles `360°·k/count`, the first on the
/// positive `q1` axis. For an even count the second half is the exact negation of the first
/// (mirror pairs, as in [`initial_conditions`], which is `circle(5, 20)`).
pub fn circle(radius: f64, count: usize) -> Vec<[f64; 2]> {
    let step = 360.0 / count as f64;
    let point = |k: usize| {
        let angle = (step * k as f64).to_radians();
        [radius * angle.cos(), radius * angle.sin()]
    };
    let half = count / 2;
    (0..count)
        .map(|k| {
            if count.is_multiple_of(2) && k >= half {
                let [q1, q2] = point(k - half);
                [-q1 + 0.0, -q2 + 0.0]
            } else {
                point(k)
            }
        })
        .collect()
}

/// The point `x0` as a message writes it: `(1, -2.5, 0)`.
pub(crate) fn point_text(x0: &[f64]) -> String {
    let numbers: Vec<String> = x0.iter().map(|&v| format_number(v)).collect();
    format!("({})", numbers.join(", "))
}

/// Why the initial state `x0` (the whole plant state; `(q1, q2)` on the paper's plants) cannot
/// start a run under `config`, if it cannot: a state whose Euclidean norm is beyond the
/// divergence bound (conventions §1.6) would be reported as diverged at the first step, an
/// answer about the input rather than about the loop.
pub fn initial_state_problem(x0: &[f64], config: &SimConfig) -> Option<String> {
    let norm = x0.iter().fold(0.0, |norm: f64, &v| norm.hypot(v));
    // A NaN component gives a NaN norm, which is not within the bound either.
    let within = norm <= config.divergence_norm;
    let name = if x0.len() == 2 { "(q1, q2)" } else { "x0" };
    (!within).then(|| {
        format!(
            "|{name}| = |{}| = {} is beyond the divergence bound {} (conventions §1.6): a run \
             from there diverges at its first step",
            point_text(x0),
            format_number(norm),
            format_number(config.divergence_norm)
        )
    })
}

/// Refuse the first of `initial` that cannot start a run of a plant whose initial points have
/// `dimension` components ([`Plant::initial_dimension`](crate::plant::Plant::initial_dimension))
/// under `config`: a point of another length, or one beyond the divergence bound
/// ([`initial_state_problem`]). The error names the point and its place.
pub fn check_initial_conditions(
    initial: &[InitialPoint],
    dimension: usize,
    config: &SimConfig,
) -> Result<(), ConfigError> {
    for (k, point) in initial.iter().enumerate() {
        let x0 = point.as_slice();
        let problem = if x0.len() == dimension {
            initial_state_problem(x0, config)
        } else {
            let plural = if x0.len() == 1 { "" } else { "s" };
            Some(format!(
                "it has {} component{plural}, and an initial point of this plant has \
                 {dimension} (one per state)",
                x0.len()
            ))
        };
        if let Some(problem) = problem {
            return Err(ConfigError::Malformed {
                what: Field::named("initial condition"),
                text: point_text(x0),
                reason: format!("point {} of {}: {problem}", k + 1, initial.len()),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn initial_states_beyond_the_divergence_bound_are_refused() {
        let config = SimConfig::default();
        let bound = config.divergence_norm;
        assert_eq!(initial_state_problem(&[bound, 0.0], &config), None);
        assert_eq!(
            initial_state_problem(&[0.6 * bound, -0.8 * bound], &config),
            None
        );
        let beyond = initial_state_problem(&[0.0, -1e20], &config).unwrap();
        assert_eq!(
            beyond,
            "|(q1, q2)| = |(0, -1e20)| = 1e20 is beyond the divergence bound 1e6 (conventions \
             §1.6): a run from there diverges at its first step"
        );
        assert!(initial_state_problem(&[1e308, 1e308], &config).is_some());
        assert!(check_initial_conditions(&initial_conditions(), 2, &config).is_ok());
        let error = check_initial_conditions(&[[5.0, 0.0].into(), [1e300, 0.0].into()], 2, &config)
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with("malformed initial condition '(1e300, 0)': point 2 of 2: "),
            "{error}"
        );
    }

    #[test]
    fn a_point_of_any_length_is_judged_by_its_whole_norm_and_its_plants_dimension() {
        let config = SimConfig::default();
        let bound = config.divergence_norm;
        // (0.6, 0, 0.8)·bound lies on the bound; a third component pushes (0.6, 0.8) beyond
        assert_eq!(
            initial_state_problem(&[0.6 * bound, 0.0, 0.8 * bound], &config),
            None
        );
        let beyond = initial_state_problem(&[0.6 * bound, 0.8 * bound, 1.0], &config).unwrap();
        assert!(
            beyond.starts_with("|x0| = |(600000, 800000, 1)| = "),
            "{beyond}"
        );
        assert!(initial_state_problem(&[0.0, f64::NAN, 0.0], &config).is_some());
        let three = |v: [f64; 3]| InitialPoint::new(&v).unwrap();
        let points = [three([1.0, 0.0, 0.0]), [1.0, 2.0].into()];
        let error = check_initial_conditions(&points, 3, &config)
            .unwrap_err()
            .to_string();
        assert_eq!(
            error,
            "malformed initial condition '(1, 2)': point 2 of 2: it has 2 components, and an \
             initial point of this plant has 3 (one per state)"
        );
        assert!(check_initial_conditions(&points[..1], 3, &config).is_ok());
        assert!(check_initial_conditions(&points[..1], 2, &config).is_err());
    }

    #[test]
    fn the_circle_of_twenty_is_the_studys_initial_conditions() {
        assert_eq!(
            circle(INITIAL_RADIUS, INITIAL_COUNT),
            initial_conditions().map(|p| p.first_two()).to_vec()
        );
        let odd = circle(2.0, 3);
        assert_eq!(odd[0], [2.0, 0.0]);
        assert!((odd[1][0] + 1.0).abs() < 1e-12);
    }

    #[test]
    fn twenty_points_on_the_circle_starting_at_5_0() {
        let ics = initial_conditions().map(|p| p.first_two());
        assert!(initial_conditions().iter().all(|p| p.len() == 2));
        assert_eq!(ics[0], [5.0, 0.0]);
        for ic in ics {
            assert!((ic[0].hypot(ic[1]) - 5.0).abs() < 1e-12);
        }
        assert!((ics[5][0]).abs() < 1e-12 && (ics[5][1] - 5.0).abs() < 1e-12);
        for (k, ic) in ics.iter().enumerate() {
            let angle = (18.0 * k as f64).to_radians();
            assert!((ic[0] - 5.0 * angle.cos()).abs() < 1e-14, "{k}");
            assert!((ic[1] - 5.0 * angle.sin()).abs() < 1e-14, "{k}");
        }
        for k in 0..10 {
            assert_eq!(ics[k + 10], [-ics[k][0], -ics[k][1]]);
        }
        assert!(ics
            .iter()
            .flatten()
            .all(|v| !(*v == 0.0 && v.is_sign_negative())));
    }
}
