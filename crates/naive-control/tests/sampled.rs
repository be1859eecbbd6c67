//! The sampled controller (conventions §3.11) against closed forms: on the double integrator
//! a held command is a constant input, so between samples the plant moves exactly by its
//! matrix exponential, and the sampled loop is the discrete system `x_{k+1} = (Φ + Γ K) x_k`
//! (with the law's own states `xc_{k+1} = Φc xc_k + Γc y_k`) while the command stays below
//! the saturation.

use naive_control::base::Quantizer;
use naive_control::control::ControllerId;
use naive_control::experiment::{Condition, Runner};
use naive_control::sim::{Environment, Sampling, SimConfig, Trajectory, TrajectoryRecorder};
use nalgebra::{DMatrix, DVector};

fn sampled(sampling: Sampling) -> Condition {
    Condition {
        env: Environment {
            sampling: Some(sampling),
            ..Environment::NOMINAL
        },
        ..Condition::nominal()
    }
}

fn record(condition: &Condition, id: ControllerId, x0: [f64; 2], config: &SimConfig) -> Trajectory {
    let law = id.build_nominal().unwrap();
    let mut recorder = TrajectoryRecorder::new(1, 100_000);
    Runner::condition(condition, &law, config).record(x0, &mut recorder);
    recorder.finish()
}

/// The recorded plant state at `t` (an instant the integration landed on).
fn state_at(tr: &Trajectory, t: f64) -> [f64; 2] {
    let i =
        tr.t.iter()
            .position(|&s| (s - t).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no point at {t}"));
    tr.body[i]
}

/// `exp([A B; 0 0]·Ts)` split into `(Φ, Γ)`.
fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, ts: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut block = DMatrix::zeros(n + m, n + m);
    block.view_mut((0, 0), (n, n)).copy_from(&(a * ts));
    block.view_mut((0, n), (n, m)).copy_from(&(b * ts));
    let e = block.exp();
    (e.view((0, 0), (n, n)).into(), e.view((0, n), (n, m)).into())
}

fn double_integrator() -> (DMatrix<f64>, DMatrix<f64>) {
    (
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
    )
}

/// A sampled PD is `x_{k+1} = (Φ + Γ K) x_k` at every sample, for periods that are and are
/// not multiples of the step.
#[test]
fn a_sampled_pd_is_the_discrete_loop_at_every_sample() {
    let config = SimConfig::new(0.01, 20.0).unwrap();
    let (a, b) = double_integrator();
    let k = DMatrix::from_row_slice(1, 2, &[-1.0, -1.25]);
    for ts in [0.1, 0.037, 0.25] {
        let tr = record(
            &sampled(Sampling::every(ts)),
            ControllerId::Pd,
            [0.4, -0.2],
            &config,
        );
        let (phi, gamma) = zoh(&a, &b, ts);
        let step = &phi + &gamma * &k;
        let mut x = DVector::from_column_slice(&[0.4, -0.2]);
        let mut worst: f64 = 0.0;
        for sample in 0..(10.0 / ts) as usize {
            let got = state_at(&tr, sample as f64 * ts);
            worst = worst.max((got[0] - x[0]).abs()).max((got[1] - x[1]).abs());
            x = &step * x;
        }
        assert!(worst < 1e-9, "Ts = {ts}: {worst:e}");
    }
}

/// The LQG output-feedback compensator's states take the exact hold: the joint discrete loop
/// of plant and compensator matches at every sample.
#[test]
fn a_sampled_compensator_takes_the_exact_hold() {
    let config = SimConfig::new(0.01, 20.0).unwrap();
    let ts = 0.05;
    let id = ControllerId::LqgOutput;
    let x0 = [0.05, 0.02];
    let tr = record(&sampled(Sampling::every(ts)), id, x0, &config);
    // the compensator's matrices as the law reports them through its states' rates
    let law = naive_control::control::Lqg::output_feedback(&id.nominal_params()).unwrap();
    let dynamics = naive_control::control::Controller::linear_dynamics(&law).unwrap();
    let (phi_c, gamma_c) = zoh(&dynamics.a, &dynamics.b, ts);
    let (a, b) = double_integrator();
    let (phi, gamma) = zoh(&a, &b, ts);
    let gain = DMatrix::from_row_slice(1, 2, &[-law.k[0], -law.k[1]]);
    let (mut x, mut xc) = (
        DVector::from_column_slice(&x0),
        DVector::from_column_slice(&[0.0, 0.0]),
    );
    let mut worst: f64 = 0.0;
    for sample in 0..200 {
        let got = state_at(&tr, sample as f64 * ts);
        worst = worst.max((got[0] - x[0]).abs()).max((got[1] - x[1]).abs());
        let u = (&gain * &xc)[0];
        assert!(u.abs() < 1.0, "the check needs the command unsaturated");
        let y = DVector::from_column_slice(&[x[0]]);
        xc = &phi_c * &xc + &gamma_c * y.rows(0, dynamics.b.ncols());
        x = &phi * x + &gamma * u;
    }
    assert!(worst < 1e-9, "{worst:e}");
}

/// The command computed from the sample at `t_k` applies from `t_k + δ`; before the first one
/// applies, and before the first sample (a phase), the plant gets no input.
#[test]
fn commands_apply_late_and_the_hold_starts_at_zero() {
    let config = SimConfig::new(0.01, 5.0).unwrap();
    let sampling = Sampling {
        phase: 0.02,
        computation_delay: 0.035,
        ..Sampling::every(0.1)
    };
    let tr = record(&sampled(sampling), ControllerId::Pd, [0.5, 0.0], &config);
    for (i, &t) in tr.t.iter().enumerate() {
        if t < 0.055 - 1e-12 {
            assert_eq!(tr.applied[i], 0.0, "at {t}");
        }
    }
    // every sample's command, computed from the state at the sample, applies δ later
    for k in 0..20 {
        let sample = 0.02 + k as f64 * 0.1;
        let q = state_at(&tr, sample);
        let expected = -(q[0] + 1.25 * q[1]);
        let applies =
            tr.t.iter()
                .position(|&s| (s - (sample + 0.035)).abs() < 1e-9)
                .unwrap();
        assert!((tr.applied[applies] - expected).abs() < 1e-15, "sample {k}");
        assert_eq!(
            tr.applied[applies - 1],
            tr.applied[applies.saturating_sub(2)]
        );
    }
}

/// The DAC quantises the command: every applied input is a level of the converter.
#[test]
fn the_dac_puts_out_its_levels() {
    let config = SimConfig::new(0.01, 10.0).unwrap();
    let dac = Quantizer::new(4, 1.0).unwrap();
    let condition = Condition {
        env: Environment {
            sampling: Some(Sampling::every(0.05)),
            dac: Some(dac),
            ..Environment::NOMINAL
        },
        ..Condition::nominal()
    };
    let tr = record(&condition, ControllerId::Pd, [2.0, 0.0], &config);
    for &u in &tr.applied {
        let level = u / dac.quantum();
        assert_eq!(level, level.round(), "{u}");
    }
    assert!(tr.applied.iter().any(|&u| u != 0.0 && u.abs() < 1.0));
}

/// As the period shrinks toward the step, the sampled run approaches the continuous one at
/// first order in `Ts`: halving the period about halves the difference in AST.
#[test]
fn sampled_runs_converge_to_the_continuous_one_at_first_order() {
    let config = SimConfig::new(0.001, 60.0).unwrap();
    let law = ControllerId::Pd.build_nominal().unwrap();
    let x0 = [3.0, -1.0];
    let continuous = Runner::condition(&Condition::nominal(), &law, &config)
        .run(x0)
        .ast()
        .unwrap();
    let differences: Vec<f64> = [0.064, 0.032, 0.016, 0.008]
        .iter()
        .map(|&ts| {
            let run = Runner::condition(&sampled(Sampling::every(ts)), &law, &config).run(x0);
            run.ast().unwrap() - continuous
        })
        .collect();
    for pair in differences.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((1.6..2.4).contains(&ratio), "{differences:?}");
    }
}

/// A discrete-time law runs its own difference equation at its own period under the nominal
/// condition: the loop is `x_{k+1} = Φ x_k + Γ u_k`, `xc_{k+1} = A xc_k + B y_k`,
/// `u_k = C xc_k + D y_k` at every sample.
#[test]
fn a_discrete_time_law_is_its_difference_equation_at_every_sample() {
    use naive_control::control::{Sensing, StateSpaceMatrices};
    use naive_control::engine::LawDefinition;
    let ts = 0.05;
    let matrices = StateSpaceMatrices::new(
        Sensing::FullState,
        vec![vec![0.6]],
        vec![vec![0.0, 0.4]],
        vec![vec![-1.1]],
        vec![vec![-1.0, -0.2]],
    )
    .unwrap()
    .discrete(ts)
    .unwrap();
    let law = LawDefinition::state_space("lead-z", &matrices, &|_| None)
        .unwrap()
        .build_nominal()
        .unwrap();
    let config = SimConfig::new(0.01, 20.0).unwrap();
    let mut recorder = TrajectoryRecorder::new(1, 100_000);
    let x0 = [0.3, -0.1];
    Runner::condition(&Condition::nominal(), &law, &config).record(x0, &mut recorder);
    let tr = recorder.finish();
    let (a, b) = double_integrator();
    let (phi, gamma) = zoh(&a, &b, ts);
    let (mut x, mut xc) = (DVector::from_column_slice(&x0), 0.0);
    let mut worst: f64 = 0.0;
    for sample in 0..200 {
        let got = state_at(&tr, sample as f64 * ts);
        worst = worst.max((got[0] - x[0]).abs()).max((got[1] - x[1]).abs());
        let u = -1.1 * xc - x[0] - 0.2 * x[1];
        assert!(u.abs() < 1.0, "the check needs the command unsaturated");
        xc = 0.6 * xc + 0.4 * x[1];
        x = &phi * x + &gamma * u;
    }
    assert!(worst < 1e-9, "{worst:e}");
}

/// A sampled controller with an ideal sensor and actuator takes the ideal loop in a study's
/// batches, and a recorded run the general one: the two give the same bits, for laws without
/// states, with linear states and with nonlinear ones, on and off the grid, late, jittered and
/// driven.
#[test]
fn batched_sampled_runs_are_the_recorded_runs_bit_for_bit() {
    use naive_control::sim::{Jitter, Signal};
    let config = SimConfig::new(1e-3, 30.0).unwrap();
    let late = Sampling {
        computation_delay: 0.004,
        jitter: Some(Jitter {
            sigma: 0.002,
            seed: 3,
        }),
        ..Sampling::every(0.0375)
    };
    let mut driven = sampled(Sampling::every(0.01));
    driven.env.disturbance = Signal::step(0.3).unwrap();
    let conditions = [sampled(Sampling::every(1e-3)), sampled(late), driven];
    let points: Vec<_> = [[5.0, 0.0], [0.0, 3.0], [-2.0, 1.0]]
        .map(naive_control::base::InitialPoint::from)
        .to_vec();
    for condition in &conditions {
        for id in [
            ControllerId::Pd,
            ControllerId::LqgOutput,
            ControllerId::DirectAdaptive,
        ] {
            let law = id.build_nominal().unwrap();
            let runner = Runner::condition(condition, &law, &config);
            let batched = runner.batch(&points);
            for (point, run) in points.iter().zip(&batched) {
                let mut recorder = TrajectoryRecorder::new(1, 100_000);
                let recorded = runner.record(*point, &mut recorder);
                assert_eq!(&recorded, run, "{id:?} from {point:?}");
            }
        }
    }
}
