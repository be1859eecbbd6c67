//! The LQG compensators with integral action (conventions §4.3, the paper's "Integral
//! Control"): the LQR is designed for the plant augmented with the integral of the position
//! error, `ż = y1`, `x_a = (z, q1, q2)`, `A_a = [[0, 1, 0], [0, 0, 1], [0, 0, 0]]`,
//! `B_a = [0, 0, 1/m]ᵀ`, `Q = I₃`, `R = r`, giving `u = −k_z z − K_x x̂`; the Kalman filter
//! estimates the plant's `(q1, q2)` exactly as in (4)-(7) (process noise through `B`,
//! measurement noise `V = v·I`). The compensator's states are `(z, x̂1, x̂2)`:
//! `ż = y1`, `x̂' = (A − B K_x − L C) x̂ − B k_z z + L y`; LTI, so its model sees the
//! unsaturated `u`. Third order; needs the mass. The paper gives no tuning: the nominal values
//! come from the tuner (command next to each table; conventions §4.8).

use super::lqg::{design_error, KalmanFilter};
use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::riccati::lqr_gain;
use super::{Controller, Measurement, Properties, Sensing, SettlingBehaviour, MASS_MODEL};
use crate::error::ConfigError;
use crate::params::{Interval, ParamSpec, Params};
use nalgebra::DMatrix;

/// Tuning parameters of `lqg-fsf-i`. The nominal values are the tuner's, from
/// `naive-control tune --controller lqg-fsf-i --seed 0 --set lqg-fsf-i.r=1.7 --set lqg-fsf-i.w=15
/// --set lqg-fsf-i.v=1` (starting from the `lqg-fsf` weights).
pub const PARAMS_FULL_STATE: &[ParamSpec] = &[
    ParamSpec::real(
        "r",
        77.39905936919693,
        Interval::POSITIVE,
        "control weight R (Q = I₃)",
    )
    .tuned_log(0.01, 100.0),
    ParamSpec::real(
        "w",
        1.4120704850101236,
        Interval::POSITIVE,
        "process-noise intensity W (through B)",
    )
    .tuned_log(0.01, 1000.0),
    ParamSpec::real(
        "v",
        91.11826379630216,
        Interval::POSITIVE,
        "measurement-noise intensity V (V = v·I)",
    )
    .tuned_log(0.001, 100.0),
    MASS_MODEL,
];

/// Tuning parameters of `lqg-of-i`. The nominal values are the tuner's, from
/// `naive-control tune --controller lqg-of-i --seed 0 --set lqg-of-i.r=4.5 --set lqg-of-i.w=15
/// --set lqg-of-i.v=1` (starting from the `lqg-of` weights; `r` is on the lower end of its
/// search range).
pub const PARAMS_OUTPUT: &[ParamSpec] = &[
    ParamSpec::real("r", 0.01, Interval::POSITIVE, "control weight R (Q = I₃)")
        .tuned_log(0.01, 100.0),
    ParamSpec::real(
        "w",
        0.04808445082518487,
        Interval::POSITIVE,
        "process-noise intensity W (through B)",
    )
    .tuned_log(0.01, 1000.0),
    ParamSpec::real(
        "v",
        5.075850527467764,
        Interval::POSITIVE,
        "measurement-noise intensity V",
    )
    .tuned_log(0.001, 100.0),
    MASS_MODEL,
];

/// Table 1 row of `lqg-fsf-i`.
pub const PROPERTIES_FULL_STATE: Properties = Properties {
    name: "LQG Full State, integral",
    equations: "(4)-(6) + integral",
    kind: LawKind::new(Linearity::Lti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 3,
    mass_required: true,
    settling: SettlingBehaviour::Infinite,
    settling_time_choosable: None,
    umax_choosable: false,
};

/// Table 1 row of `lqg-of-i`.
pub const PROPERTIES_OUTPUT: Properties = Properties {
    name: "LQG Output Feedback, integral",
    equations: "(4), (5), (7) + integral",
    measurements: Measurements::Position,
    ..PROPERTIES_FULL_STATE
};

/// An LQG compensator with integral action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqgIntegral {
    /// `A − B K_x − L C`
    pub a_c: [[f64; 2]; 2],
    /// `−B k_z` (how the integral drives the estimate)
    pub b_z: [f64; 2],
    /// `L` (columns: position, velocity; zero velocity column for output feedback)
    pub l: [[f64; 2]; 2],
    /// `(k_z, k_x1, k_x2)`, `u = −k_z z − K_x x̂`
    pub k: [f64; 3],
    /// what `y` is
    pub sensing: Sensing,
}

impl LqgIntegral {
    /// The full-state design.
    pub fn full_state(p: &Params) -> Result<Self, ConfigError> {
        Self::design(p, Sensing::FullState)
    }

    /// The output-feedback design.
    pub fn output_feedback(p: &Params) -> Result<Self, ConfigError> {
        Self::design(p, Sensing::Position)
    }

    fn design(p: &Params, sensing: Sensing) -> Result<Self, ConfigError> {
        let m = p.get("m");
        let a_aug = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        let b_aug = DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0 / m]);
        let k = lqr_gain(
            &a_aug,
            &b_aug,
            &DMatrix::identity(3, 3),
            &DMatrix::from_element(1, 1, p.get("r")),
        )
        .map_err(|e| design_error(p, e))?;
        let filter = KalmanFilter::design(p, sensing)?;
        let k_x = DMatrix::from_row_slice(1, 2, &[k[(0, 1)], k[(0, 2)]]);
        let a_c = &filter.a - &filter.b * &k_x - &filter.l * &filter.c;
        let b = &filter.b;
        Ok(LqgIntegral {
            a_c: [[a_c[(0, 0)], a_c[(0, 1)]], [a_c[(1, 0)], a_c[(1, 1)]]],
            b_z: [-b[(0, 0)] * k[(0, 0)], -b[(1, 0)] * k[(0, 0)]],
            l: filter.gain,
            k: [k[(0, 0)], k[(0, 1)], k[(0, 2)]],
            sensing,
        })
    }
}

impl Controller for LqgIntegral {
    /// `(z, x̂1, x̂2)`: the integral of the position error and the filter's estimate.
    type State = [f64; 3];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    fn sensing(&self) -> Sensing {
        self.sensing
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, xc: &[f64; 3], y: &Measurement) -> (f64, [f64; 3]) {
        // A position-only design never multiplies in the (NaN) velocity.
        let velocity = match self.sensing {
            Sensing::Position => 0.0,
            Sensing::FullState | Sensing::Outputs(_) => y.q2(),
        };
        let (a, l, z) = (&self.a_c, &self.l, xc[0]);
        let dx = [
            a[0][0] * xc[1]
                + a[0][1] * xc[2]
                + self.b_z[0] * z
                + l[0][0] * y.q1()
                + l[0][1] * velocity,
            a[1][0] * xc[1]
                + a[1][1] * xc[2]
                + self.b_z[1] * z
                + l[1][0] * y.q1()
                + l[1][1] * velocity,
        ];
        let u = -(self.k[0] * z + self.k[1] * xc[1] + self.k[2] * xc[2]);
        (u, [y.q1(), dx[0], dx[1]])
    }

    fn is_quiescent(&self, xc: &[f64; 3], bound: f64) -> bool {
        super::all_within(xc, bound)
    }

    /// The integral's rate is the measured position, so the own matrix's eigenvalues are 0
    /// and those of the estimate's `A − B K_x − LC`; with the observer's poles, see
    /// [`observer_rate`](super::lqg::observer_rate).
    fn fastest_rate(&self) -> Option<f64> {
        super::lqg::observer_rate(&self.a_c, &self.l)
    }
}

#[cfg(test)]
mod tests {
    use super::LqgIntegral;
    use crate::control::ControllerId;
    use nalgebra::Matrix5;

    /// The unsaturated closed loop `(q1, q2, z, x̂1, x̂2)` is stable for both designs.
    #[test]
    fn the_augmented_designs_close_a_stable_loop() {
        for id in [
            ControllerId::LqgFullStateIntegral,
            ControllerId::LqgOutputIntegral,
        ] {
            let p = id.nominal_params();
            let c = match id {
                ControllerId::LqgFullStateIntegral => LqgIntegral::full_state(&p).unwrap(),
                _ => LqgIntegral::output_feedback(&p).unwrap(),
            };
            let mut m = Matrix5::zeros();
            m[(0, 1)] = 1.0;
            m[(1, 2)] = -c.k[0];
            m[(1, 3)] = -c.k[1];
            m[(1, 4)] = -c.k[2];
            m[(2, 0)] = 1.0;
            for i in 0..2 {
                m[(3 + i, 0)] = c.l[i][0];
                m[(3 + i, 1)] = c.l[i][1];
                m[(3 + i, 2)] = c.b_z[i];
                m[(3 + i, 3)] = c.a_c[i][0];
                m[(3 + i, 4)] = c.a_c[i][1];
            }
            let eig = m.complex_eigenvalues();
            assert!(eig.iter().all(|e| e.re < 0.0), "{id}: {eig:?}");
        }
    }
}
