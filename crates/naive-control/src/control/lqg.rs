//! The LQG compensators, full state (4)-(6) and output feedback (4), (5), (7).
//!
//! $$\dot x_c = (A - BK - LC)x_c + L y, \qquad u = -K x_c, \qquad x_c(0) = 0$$
//! with `A = [[0, 1], [0, 0]]`, `B = [0, 1/m]ᵀ` (the controller's mass model), the LQR gain
//! `K = R⁻¹Bᵀ P` for the state weight `Q = I` and control weight `R = r`, and the Kalman gain
//! `L = Σ Cᵀ V⁻¹` for process noise entering through `B` (covariance `B w Bᵀ`) and measurement
//! noise `V = v·I`. Full state: `C = I`, `r = 1.7`, `v = 1`, `w = 15` (6). Output feedback:
//! `C = [1 0]`, `r = 4.5`, `v = 1`, `w = 15` (7). The compensator is LTI, so its model sees the
//! unsaturated `u` (conventions §2.5). Both are second order and need the mass; unlike a static
//! LQR, the full-state LQG feeds the measured state through the filter.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::riccati::{kalman_gain, lqr_gain};
use super::{Controller, Measurement, Properties, Sensing, SettlingBehaviour, MASS_MODEL};
use crate::error::ConfigError;
use crate::params::{Interval, ParamSpec, Params};
use nalgebra::DMatrix;

/// Tuning parameters of `lqg-fsf`.
pub const PARAMS_FULL_STATE: &[ParamSpec] = &[
    ParamSpec::real("r", 1.7, Interval::POSITIVE, "control weight R (Q = I)")
        .tuned_log(0.01, 100.0),
    ParamSpec::real(
        "w",
        15.0,
        Interval::POSITIVE,
        "process-noise intensity W (through B)",
    )
    .tuned_log(0.01, 1000.0),
    ParamSpec::real(
        "v",
        1.0,
        Interval::POSITIVE,
        "measurement-noise intensity V (V = v·I)",
    )
    .tuned_log(0.001, 100.0),
    MASS_MODEL,
];

/// Tuning parameters of `lqg-of`.
pub const PARAMS_OUTPUT: &[ParamSpec] = &[
    ParamSpec::real("r", 4.5, Interval::POSITIVE, "control weight R (Q = I)")
        .tuned_log(0.01, 100.0),
    ParamSpec::real(
        "w",
        15.0,
        Interval::POSITIVE,
        "process-noise intensity W (through B)",
    )
    .tuned_log(0.01, 1000.0),
    ParamSpec::real(
        "v",
        1.0,
        Interval::POSITIVE,
        "measurement-noise intensity V",
    )
    .tuned_log(0.001, 100.0),
    MASS_MODEL,
];

/// Table 1 row of `lqg-fsf`.
pub const PROPERTIES_FULL_STATE: Properties = Properties {
    name: "LQG Full State",
    equations: "(4)-(6)",
    kind: LawKind::new(Linearity::Lti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 2,
    mass_required: true,
    settling: SettlingBehaviour::Infinite,
    settling_time_choosable: None,
    umax_choosable: false,
};

/// Table 1 row of `lqg-of`.
pub const PROPERTIES_OUTPUT: Properties = Properties {
    name: "LQG Output Feedback",
    equations: "(4), (5), (7)",
    measurements: Measurements::Position,
    ..PROPERTIES_FULL_STATE
};

/// An LQG compensator (4)-(5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lqg {
    /// `A_c = A − BK − LC`
    pub a_c: [[f64; 2]; 2],
    /// `B_c = L` (columns: position, velocity; the velocity column is zero for output feedback)
    pub b_c: [[f64; 2]; 2],
    /// `K` (`u = −K x_c`)
    pub k: [f64; 2],
    /// what `y` is
    pub sensing: Sensing,
}

impl Lqg {
    /// The full-state design (6).
    pub fn full_state(p: &Params) -> Result<Self, ConfigError> {
        Self::design(p, Sensing::FullState)
    }

    /// The output-feedback design (7).
    pub fn output_feedback(p: &Params) -> Result<Self, ConfigError> {
        Self::design(p, Sensing::Position)
    }

    fn design(p: &Params, sensing: Sensing) -> Result<Self, ConfigError> {
        let filter = KalmanFilter::design(p, sensing)?;
        let q = DMatrix::identity(2, 2);
        let k = lqr_gain(
            &filter.a,
            &filter.b,
            &q,
            &DMatrix::from_element(1, 1, p.get("r")),
        )
        .map_err(|e| design_error(p, e))?;
        let a_c = &filter.a - &filter.b * &k - &filter.l * &filter.c;
        Ok(Lqg {
            a_c: [[a_c[(0, 0)], a_c[(0, 1)]], [a_c[(1, 0)], a_c[(1, 1)]]],
            b_c: filter.gain,
            k: [k[(0, 0)], k[(0, 1)]],
            sensing,
        })
    }
}

/// A failed Riccati solve as a design error of the controller `p` belongs to.
pub(super) fn design_error(p: &Params, e: super::riccati::RiccatiError) -> ConfigError {
    ConfigError::Design {
        controller: p.controller().to_string(),
        reason: e.to_string(),
    }
}

/// The plant model and Kalman filter shared by the LQG designs: `A = [[0, 1], [0, 0]]`,
/// `B = [0, 1/m]ᵀ`, `C` by `sensing`, `L` for process noise `B w Bᵀ` and measurement noise
/// `v·I`.
pub(super) struct KalmanFilter {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub l: DMatrix<f64>,
    /// `L` as an array (columns: position, velocity; zero velocity column for position only)
    pub gain: [[f64; 2]; 2],
}

impl KalmanFilter {
    pub(super) fn design(p: &Params, sensing: Sensing) -> Result<Self, ConfigError> {
        let (w, v, m) = (p.get("w"), p.get("v"), p.get("m"));
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / m]);
        let c = match sensing {
            Sensing::Position => DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            Sensing::FullState | Sensing::Outputs(_) => DMatrix::identity(2, 2),
        };
        let outputs = c.nrows();
        let process = &b * w * b.transpose();
        let noise = DMatrix::identity(outputs, outputs) * v;
        let l = kalman_gain(&a, &c, &process, &noise).map_err(|e| design_error(p, e))?;
        let mut gain = [[0.0; 2]; 2];
        for (i, row) in gain.iter_mut().enumerate() {
            for (j, entry) in row.iter_mut().enumerate().take(outputs) {
                *entry = l[(i, j)];
            }
        }
        Ok(KalmanFilter { a, b, c, l, gain })
    }
}

impl Controller for Lqg {
    /// The compensator state (the filter's estimate of `(q1, q2)`).
    type State = [f64; 2];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    fn sensing(&self) -> Sensing {
        self.sensing
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, xc: &[f64; 2], y: &Measurement) -> (f64, [f64; 2]) {
        // Position-only designs have a zero velocity column, and their q2 is NaN by contract:
        // never multiply it in.
        let velocity = match self.sensing {
            Sensing::Position => 0.0,
            Sensing::FullState | Sensing::Outputs(_) => y.q2(),
        };
        let (a, b) = (&self.a_c, &self.b_c);
        let dxc = [
            a[0][0] * xc[0] + a[0][1] * xc[1] + b[0][0] * y.q1() + b[0][1] * velocity,
            a[1][0] * xc[0] + a[1][1] * xc[1] + b[1][0] * y.q1() + b[1][1] * velocity,
        ];
        (-(self.k[0] * xc[0] + self.k[1] * xc[1]), dxc)
    }

    fn is_quiescent(&self, xc: &[f64; 2], bound: f64) -> bool {
        super::all_within(xc, bound)
    }

    /// See [`observer_rate`]: the compensator's own matrix `A − BK − LC` and the observer's
    /// poles `A − LC`.
    fn fastest_rate(&self) -> Option<f64> {
        observer_rate(&self.a_c, &self.b_c)
    }

    /// `xc' = A_c xc + B_c y`; a position-only design reads `q1` alone.
    fn linear_dynamics(&self) -> Option<super::LinearDynamics> {
        let inputs = match self.sensing {
            Sensing::Position => 1,
            Sensing::FullState | Sensing::Outputs(_) => 2,
        };
        Some(super::LinearDynamics {
            a: DMatrix::from_fn(2, 2, |i, j| self.a_c[i][j]),
            b: DMatrix::from_fn(2, inputs, |i, j| self.b_c[i][j]),
        })
    }
}

/// The fastest mode an LQG compensator with own matrix `a_c` and Kalman gain `l` (columns:
/// position, velocity) puts in its loop, rad/s: the larger `|λ|` of `a_c`, by which its states
/// move while the plant's input is saturated (the compensator is driven by its own command,
/// conventions §2.5), and of the observer's error dynamics `A − LC`, which the loop shows
/// while it is linear (separation principle). `LC` is `l` as a 2 × 2 matrix for both
/// sensings, since an output-feedback gain has a zero velocity column.
pub(super) fn observer_rate(a_c: &[[f64; 2]; 2], l: &[[f64; 2]; 2]) -> Option<f64> {
    let own = DMatrix::from_fn(2, 2, |i, j| a_c[i][j]);
    let plant = [[0.0, 1.0], [0.0, 0.0]];
    let observer = DMatrix::from_fn(2, 2, |i, j| plant[i][j] - l[i][j]);
    Some(super::fastest_mode(&own)?.max(super::fastest_mode(&observer)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;
    use nalgebra::Matrix4;

    /// The closed loop of the unsaturated plant and the compensator, `z = (q1, q2, xc1, xc2)`.
    fn closed_loop(c: &Lqg) -> Matrix4<f64> {
        let l = c.b_c;
        let mut m = Matrix4::zeros();
        m[(0, 1)] = 1.0;
        m[(1, 2)] = -c.k[0];
        m[(1, 3)] = -c.k[1];
        for i in 0..2 {
            m[(2 + i, 0)] = l[i][0];
            m[(2 + i, 1)] = l[i][1];
            m[(2 + i, 2)] = c.a_c[i][0];
            m[(2 + i, 3)] = c.a_c[i][1];
        }
        m
    }

    #[test]
    fn lqr_gain_matches_the_closed_form_of_the_double_integrator() {
        for id in [ControllerId::LqgFullState, ControllerId::LqgOutput] {
            let p = id.nominal_params();
            let c = match id {
                ControllerId::LqgFullState => Lqg::full_state(&p).unwrap(),
                _ => Lqg::output_feedback(&p).unwrap(),
            };
            let r = id.nominal_params().get("r");
            let expected = [1.0 / r.sqrt(), ((2.0 * r.sqrt() + 1.0) / r).sqrt()];
            assert!((c.k[0] - expected[0]).abs() < 1e-10 * expected[0], "{id}");
            assert!((c.k[1] - expected[1]).abs() < 1e-10 * expected[1], "{id}");
            // Separation principle: the closed loop's eigenvalues are those of A − BK and
            // A − LC, all in the open left half-plane.
            let eig = closed_loop(&c).complex_eigenvalues();
            assert!(eig.iter().all(|e| e.re < 0.0), "{id}: {eig}");
        }
    }

    #[test]
    fn output_feedback_gain_has_no_velocity_column() {
        let c = Lqg::output_feedback(&ControllerId::LqgOutput.nominal_params()).unwrap();
        assert_eq!(c.b_c[0][1], 0.0);
        assert_eq!(c.b_c[1][1], 0.0);
        // Kalman gain of the double integrator with C = [1 0], W through B, V = v:
        // L = [√2 (w/v)^¼, √(w/v)].
        let (w, v) = (15.0_f64, 1.0_f64);
        assert!((c.b_c[0][0] - 2f64.sqrt() * (w / v).powf(0.25)).abs() < 1e-9);
        assert!((c.b_c[1][0] - (w / v).sqrt()).abs() < 1e-9);
    }
}
