//! A linear plant of one's own given by its transfer function `y/f = num(s)/den(s)`
//! (conventions §1.10): one input, one output, realised in controllable canonical form.

use super::linear::{LinearPlantMatrices, MAX_PLANT_STATES};
use crate::error::{ConfigError, PlantPart};
use crate::params::format_number;

fn refused(part: PlantPart, coefficients: &[f64], reason: String) -> ConfigError {
    let text: Vec<String> = coefficients.iter().map(|&v| format_number(v)).collect();
    ConfigError::Malformed {
        what: part.into(),
        text: format!("[{}]", text.join(", ")),
        reason,
    }
}

impl LinearPlantMatrices {
    /// The plant `y/f = num(s)/den(s)`, coefficients from the highest power of `s` down,
    /// strictly proper (`deg num < deg den`, `1 ≤ deg den ≤` [`MAX_PLANT_STATES`]), the
    /// leading coefficient of `den` non-zero, every coefficient finite, and `settle` its
    /// settled states as for [`LinearPlantMatrices::new`].
    ///
    /// The realisation is the controllable canonical form of the normalised function (both
    /// polynomials divided by `den`'s leading coefficient, so that
    /// `den = sⁿ + α₁ sⁿ⁻¹ + … + αₙ` and `num = β₁ sⁿ⁻¹ + … + βₙ`): the states are a signal
    /// `z` and its first `n − 1` derivatives, `x = (z, z', …, z⁽ⁿ⁻¹⁾)`, with
    /// `z⁽ⁿ⁾ = −αₙ z − … − α₁ z⁽ⁿ⁻¹⁾ + f`, and the output is `y = βₙ z + … + β₁ z⁽ⁿ⁻¹⁾`:
    ///
    /// ```text
    ///     A = [ 0    1    0   …   0  ]     B = [0]     C = [βₙ  βₙ₋₁  …  β₁]
    ///         [ 0    0    1   …   0  ]         [⋮]
    ///         [ ⋮                 ⋮  ]         [0]
    ///         [−αₙ  −αₙ₋₁    …  −α₁ ]         [1]
    /// ```
    ///
    /// so `1/s²` gives the double integrator's own matrices, its output the position.
    ///
    /// ```
    /// use naive_control::plant::LinearPlantMatrices;
    /// // the double integrator behind an actuator lag of pole −10: 10 / (s³ + 10 s²)
    /// let lagged = LinearPlantMatrices::from_transfer_function(&[10.0], &[1.0, 10.0, 0.0, 0.0], vec![])?;
    /// assert_eq!((lagged.order(), lagged.outputs()), (3, 1));
    /// let improper = LinearPlantMatrices::from_transfer_function(&[1.0, 0.0], &[1.0, 1.0], vec![]);
    /// assert!(improper.unwrap_err().to_string().contains("strictly proper"));
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn from_transfer_function(
        num: &[f64],
        den: &[f64],
        settle: Vec<usize>,
    ) -> Result<Self, ConfigError> {
        for (part, coefficients) in [(PlantPart::Numerator, num), (PlantPart::Denominator, den)] {
            if let Some(v) = coefficients.iter().find(|v| !v.is_finite()) {
                return Err(refused(
                    part,
                    coefficients,
                    format!("{} is not a finite number", format_number(*v)),
                ));
            }
        }
        let lead = match den.first() {
            Some(&lead) if lead != 0.0 => lead,
            Some(_) => {
                return Err(refused(
                    PlantPart::Denominator,
                    den,
                    "its leading coefficient (of the highest power of s) must be non-zero: \
                     write the polynomial without leading zeros"
                        .into(),
                ))
            }
            None => {
                return Err(refused(
                    PlantPart::Denominator,
                    den,
                    "it has no coefficients".into(),
                ))
            }
        };
        let n = den.len() - 1;
        if !(1..=MAX_PLANT_STATES).contains(&n) {
            return Err(refused(
                PlantPart::Denominator,
                den,
                format!("its degree {n} must be from 1 to {MAX_PLANT_STATES} (the plant's states)"),
            ));
        }
        // A numerator's leading zeros do not change the function, only how it is written.
        let Some(first) = num.iter().position(|&v| v != 0.0) else {
            return Err(refused(
                PlantPart::Numerator,
                num,
                "it must have a non-zero coefficient: a plant whose output never moves".into(),
            ));
        };
        let num = &num[first..];
        if num.len() > n {
            return Err(refused(
                PlantPart::Numerator,
                num,
                format!(
                    "the transfer function must be strictly proper: numerator degree {} is not \
                     below the denominator's {n}",
                    num.len() - 1
                ),
            ));
        }
        // alpha[k] multiplies s^(n-1-k) in the monic denominator; beta[k] likewise in the
        // numerator, padded with leading zeros to n coefficients.
        let alpha: Vec<f64> = den[1..].iter().map(|v| v / lead).collect();
        let mut beta = vec![0.0; n - num.len()];
        beta.extend(num.iter().map(|v| v / lead));
        let mut a = vec![vec![0.0; n]; n];
        for (i, row) in a.iter_mut().enumerate().take(n - 1) {
            row[i + 1] = 1.0;
        }
        for (j, entry) in a[n - 1].iter_mut().enumerate() {
            *entry = -alpha[n - 1 - j];
        }
        let b = (0..n)
            .map(|i| vec![if i + 1 == n { 1.0 } else { 0.0 }])
            .collect();
        let c = vec![(0..n).map(|j| beta[n - 1 - j]).collect()];
        LinearPlantMatrices::new(a, b, c, settle)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::StateVector;
    use crate::plant::{Plant, PlantSet, PlantVisitor};
    use nalgebra::{Complex, DMatrix, DVector};

    /// `A`, `B` and the first row of `C` of a built plant, read through its rates and
    /// outputs at the unit states.
    struct Parts(usize);

    impl PlantVisitor for Parts {
        type Output = (Vec<Vec<f64>>, Vec<f64>, Vec<f64>);
        fn visit<P: Plant + 'static>(self, plant: &P) -> Self::Output {
            let n = self.0;
            let unit = |j: usize| {
                let mut x = P::State::zero();
                x.as_mut_slice()[j] = 1.0;
                x
            };
            let columns: Vec<Vec<f64>> = (0..n)
                .map(|j| plant.derivative(&unit(j), 0.0).as_slice()[..n].to_vec())
                .collect();
            let a = (0..n)
                .map(|i| (0..n).map(|j| columns[j][i]).collect())
                .collect();
            let b = plant.derivative(&P::State::zero(), 1.0).as_slice()[..n].to_vec();
            let c = (0..n)
                .map(|j| plant.outputs(&unit(j)).as_slice()[0])
                .collect();
            (a, b, c)
        }
    }

    /// `C (sI − A)⁻¹ B` at the complex frequency `s`.
    fn realised(m: &LinearPlantMatrices, s: Complex<f64>) -> Complex<f64> {
        let n = m.order();
        let (a, b, c) = m.build().visit(Parts(n));
        let shifted = DMatrix::from_fn(n, n, |i, j| {
            let identity = if i == j { s } else { Complex::new(0.0, 0.0) };
            identity - Complex::new(a[i][j], 0.0)
        });
        let input = DVector::from_fn(n, |i, _| Complex::new(b[i], 0.0));
        let x = shifted.lu().solve(&input).expect("s is not a pole");
        (0..n).map(|j| Complex::new(c[j], 0.0) * x[j]).sum()
    }

    /// `p(s)`, coefficients from the highest power down.
    fn polynomial(p: &[f64], s: Complex<f64>) -> Complex<f64> {
        p.iter().fold(Complex::new(0.0, 0.0), |sum, &v| {
            sum * s + Complex::new(v, 0.0)
        })
    }

    #[test]
    fn the_realisation_has_the_transfer_function_given() {
        let cases: [(&[f64], &[f64]); 5] = [
            (&[1.0], &[1.0, 0.0, 0.0]),
            (&[10.0], &[1.0, 10.0, 0.0, 0.0]),
            (&[2.0, -3.0], &[4.0, 1.0, -4.0]),
            (&[0.0, 0.0, 1.5, 0.25, -2.0], &[-2.0, 0.5, 3.0, 1.0, 7.0]),
            (
                &[1.0, 0.0, 3.0, 0.0, 0.0, 1.0],
                &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0],
            ),
        ];
        for (num, den) in cases {
            let m = LinearPlantMatrices::from_transfer_function(num, den, vec![]).unwrap();
            assert_eq!(m.order(), den.len() - 1);
            assert_eq!(m.outputs(), 1);
            for s in [
                Complex::new(0.3, 1.7),
                Complex::new(-2.5, 0.4),
                Complex::new(5.0, -3.0),
            ] {
                let expected = polynomial(num, s) / polynomial(den, s);
                let got = realised(&m, s);
                assert!(
                    (got - expected).norm() <= 1e-12 * (1.0 + expected.norm()),
                    "{num:?}/{den:?} at {s}: {got} against {expected}"
                );
            }
        }
    }

    #[test]
    fn one_over_s_squared_is_the_double_integrators_own_matrices() {
        let m =
            LinearPlantMatrices::from_transfer_function(&[1.0], &[1.0, 0.0, 0.0], vec![]).unwrap();
        let own = LinearPlantMatrices::new(
            vec![vec![0.0, 1.0], vec![0.0, 0.0]],
            vec![vec![0.0], vec![1.0]],
            vec![vec![1.0, 0.0]],
            vec![],
        )
        .unwrap();
        assert_eq!(m, own);
    }

    #[test]
    fn improper_degenerate_and_non_finite_functions_are_refused_with_the_part() {
        let refused = |num: &[f64], den: &[f64]| {
            LinearPlantMatrices::from_transfer_function(num, den, vec![]).unwrap_err()
        };
        let part = |e: &ConfigError| match e {
            ConfigError::Malformed {
                what: crate::error::Field::PlantPart(part),
                ..
            } => *part,
            other => panic!("{other}"),
        };
        let proper = refused(&[1.0, 2.0], &[1.0, 3.0]);
        assert_eq!(part(&proper), PlantPart::Numerator);
        assert!(proper.to_string().contains("strictly proper"), "{proper}");
        let leading = refused(&[1.0], &[0.0, 1.0, 2.0]);
        assert_eq!(part(&leading), PlantPart::Denominator);
        assert!(
            leading.to_string().contains("leading coefficient"),
            "{leading}"
        );
        assert!(refused(&[1.0], &[2.0]).to_string().contains("degree 0"));
        assert!(refused(&[1.0], &[]).to_string().contains("no coefficients"));
        let zero = refused(&[0.0, 0.0], &[1.0, 1.0]);
        assert_eq!(part(&zero), PlantPart::Numerator);
        let nan = refused(&[f64::NAN], &[1.0, 1.0]);
        assert!(nan.to_string().contains("not a finite"), "{nan}");
        assert_eq!(
            part(&refused(&[1.0], &[1.0, f64::INFINITY])),
            PlantPart::Denominator
        );
        let seventeen = vec![1.0; 18];
        assert!(refused(&[1.0], &seventeen)
            .to_string()
            .contains("degree 17"));
        // the settled states are checked as for matrices
        assert!(LinearPlantMatrices::from_transfer_function(&[1.0], &[1.0, 0.0], vec![1]).is_err());
    }
}
