//! The initial conditions of the study (SPEC §1): 20 points on the circle of radius 5 in the
//! `(q1, q2)` plane at angles `18°·k`, `k = 0..19`; the first is `(5, 0)`.

/// Radius of the circle of initial conditions.
pub const INITIAL_RADIUS: f64 = 5.0;
/// Number of initial conditions.
pub const INITIAL_COUNT: usize = 20;

/// The 20 initial conditions `(q10, q20)`.
pub fn initial_conditions() -> [[f64; 2]; INITIAL_COUNT] {
    std::array::from_fn(|k| {
        let angle = (18.0 * k as f64).to_radians();
        [INITIAL_RADIUS * angle.cos(), INITIAL_RADIUS * angle.sin()]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twenty_points_on_the_circle_starting_at_5_0() {
        let ics = initial_conditions();
        assert_eq!(ics[0], [5.0, 0.0]);
        for ic in ics {
            assert!((ic[0].hypot(ic[1]) - 5.0).abs() < 1e-12);
        }
        assert!((ics[5][0]).abs() < 1e-12 && (ics[5][1] - 5.0).abs() < 1e-12);
    }
}
