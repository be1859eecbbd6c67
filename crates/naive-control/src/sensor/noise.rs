//! White Gaussian measurement noise (conventions §3.6, test `noise`), seeded per run.
//!
//! Each run draws from its own `ChaCha8` stream, seeded from the study's seed and the run's
//! index, so a run's noise does not depend on which thread ran it or in what order: the same
//! seed gives the same bits at any thread count. A sample is drawn at every integration point
//! and held over the step (all four RK4 stages see the same noise).

use crate::base::StateVector;
use crate::error::{ConfigError, Quantity};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// A seeded source of `N(0, σ²)` samples for the measured outputs.
#[derive(Debug, Clone)]
pub struct NoiseSource {
    rng: ChaCha8Rng,
    normal: Normal<f64>,
}

impl NoiseSource {
    /// Noise of standard deviation `sigma ≥ 0` for run `run_index` of a study seeded `seed`.
    pub fn new(sigma: f64, seed: u64, run_index: u64) -> Result<Self, ConfigError> {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Quantity::NoiseSigma.into(),
                value: sigma,
                allowed: "[0, inf)".into(),
            });
        }
        let normal = Normal::new(0.0, sigma).map_err(|_| ConfigError::OutOfRange {
            name: Quantity::NoiseSigma.into(),
            value: sigma,
            allowed: "[0, inf)".into(),
        })?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(run_index);
        Ok(NoiseSource { rng, normal })
    }

    /// The next samples, one for each of the first `outputs` components of `Y` (the plant's
    /// outputs), drawn in their order; the components beyond (a plant sized for more outputs
    /// than it has) are zero and draw nothing, so the stream depends only on the outputs.
    #[inline]
    pub fn sample<Y: StateVector>(&mut self, outputs: usize) -> Y {
        let mut y = Y::zero();
        for value in y.as_mut_slice().iter_mut().take(outputs) {
            *value = self.normal.sample(&mut self.rng);
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plant held in a larger size than its outputs draws only for its outputs: the stream
    /// of two outputs is the same whatever the size.
    #[test]
    fn only_the_plants_outputs_draw_samples() {
        let mut two = NoiseSource::new(0.5, 11, 2).unwrap();
        let mut sized = NoiseSource::new(0.5, 11, 2).unwrap();
        for _ in 0..50 {
            let a: [f64; 2] = two.sample(2);
            let b: [f64; 4] = sized.sample(2);
            assert_eq!([b[0], b[1]], a);
            assert_eq!([b[2], b[3]], [0.0, 0.0]);
        }
    }

    #[test]
    fn same_seed_and_index_same_stream_different_index_different_stream() {
        let mut a = NoiseSource::new(0.01, 7, 3).unwrap();
        let mut b = NoiseSource::new(0.01, 7, 3).unwrap();
        assert!(NoiseSource::new(-1.0, 7, 3).is_err());
        let mut c = NoiseSource::new(0.01, 7, 4).unwrap();
        let xa: Vec<[f64; 2]> = (0..100).map(|_| a.sample(2)).collect();
        let xb: Vec<[f64; 2]> = (0..100).map(|_| b.sample(2)).collect();
        let xc: Vec<[f64; 2]> = (0..100).map(|_| c.sample(2)).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
    }

    #[test]
    fn has_the_requested_standard_deviation() {
        let mut n = NoiseSource::new(0.003, 1, 0).unwrap();
        let samples: Vec<f64> = (0..20_000).flat_map(|_| n.sample::<[f64; 2]>(2)).collect();
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / samples.len() as f64;
        assert!(mean.abs() < 1e-4);
        assert!((var.sqrt() - 0.003).abs() < 1e-4);
    }
}
