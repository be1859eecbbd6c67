//! A linear plant of one's own (`LinearPlant`) against references that do not come from the
//! engine: the matrix exponential of the unsaturated loop, and a plain RK4 written here from
//! the documented rules (the unit saturation, the settling circle's last inward crossing,
//! divergence beyond 1e6). The double integrator given as matrices is checked against the
//! built-in plant too, which is a consistency check of the two, not an independent one.

use naive_control::base::InitialPoint;
use naive_control::control::{Controller, ControllerId, Measurement, Pd};
use naive_control::engine::LawDefinition;
use naive_control::experiment::{circle, Condition, Runner, Study, StudyResult};
use naive_control::plant::{
    DoubleIntegrator, LinearPlant, LinearPlantMatrices, Perturbation, PlantSet,
};
use naive_control::sim::{Environment, Signal, SimConfig};

/// A plant's matrices, `b` as its column.
struct Matrices {
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
    c: Vec<Vec<f64>>,
    settle: Vec<usize>,
}

impl Matrices {
    fn plant(&self) -> LinearPlant {
        LinearPlantMatrices::new(
            self.a.clone(),
            self.b.iter().map(|&v| vec![v]).collect(),
            self.c.clone(),
            self.settle.clone(),
        )
        .unwrap()
        .build()
    }
}

/// The double integrator behind a first-order actuator lag of pole −10, position and velocity
/// measured and settled.
fn lagged() -> Matrices {
    Matrices {
        a: vec![
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
            vec![0.0, 0.0, -10.0],
        ],
        b: vec![0.0, 0.0, 10.0],
        c: vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]],
        settle: vec![0, 1],
    }
}

/// `q'' = q + f`: open-loop unstable, both states measured and settled.
fn unstable() -> Matrices {
    Matrices {
        a: vec![vec![0.0, 1.0], vec![1.0, 0.0]],
        b: vec![0.0, 1.0],
        c: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
        settle: vec![],
    }
}

/// `u = −(3 y1 + 2 y2)`: a PD law strong enough for the unstable plant.
#[derive(Debug, Clone)]
struct Pd32;

impl Controller for Pd32 {
    type State = [f64; 0];
    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        (-(3.0 * y.q1() + 2.0 * y.q2()), [])
    }
    fn is_odd(&self) -> bool {
        true
    }
}

fn config(dt: f64, horizon: f64) -> SimConfig {
    SimConfig {
        early_stop: false,
        ..SimConfig::new(dt, horizon).unwrap()
    }
}

fn run<I: Into<InitialPoint>>(
    plant: LinearPlant,
    law: Law,
    config: SimConfig,
    initial: Vec<I>,
) -> StudyResult {
    let controller = match law {
        Law::Pd => ControllerId::Pd
            .build_nominal_as::<Pd, LinearPlant>()
            .unwrap(),
        Law::Pd32 => LawDefinition::<LinearPlant>::fixed("pd-3-2", Pd32)
            .unwrap()
            .build_nominal()
            .unwrap(),
    };
    let study = Study {
        initial: initial.into_iter().map(Into::into).collect(),
        ..Study::nominal_on(plant, vec![controller], config)
    };
    Runner::new(&study).run()
}

#[derive(Clone, Copy)]
enum Law {
    /// the paper's PD, `k1 = 1`, `k2 = 1.25`
    Pd,
    Pd32,
}

impl Law {
    fn gains(self) -> (f64, f64) {
        match self {
            Law::Pd => (1.0, 1.25),
            Law::Pd32 => (3.0, 2.0),
        }
    }
}

/// What a run came to, as the reference computes it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ending {
    Settled(f64),
    NotSettled,
    Diverged(f64),
}

/// The run from `x0` by a plain RK4 of `x' = A x + b·sat₁(u)`, `u = −(k1 y1 + k2 y2)`,
/// `y = C x`, on the grid `t_n = n·dt` to the horizon: diverged when `|x| > 1e6`, settled at
/// the last inward crossing of `|x_settle| ≤ 0.01` (the norm interpolated linearly between
/// steps) if it is inside at the end and no later than 90 % of the horizon.
fn reference(m: &Matrices, law: Law, x0: &[f64], dt: f64, horizon: f64) -> Ending {
    let n = m.a.len();
    let (k1, k2) = law.gains();
    let rate = |x: &[f64]| -> Vec<f64> {
        let y: Vec<f64> =
            m.c.iter()
                .map(|row| row.iter().zip(x).map(|(c, x)| c * x).sum())
                .collect();
        let f = (-(k1 * y[0] + k2 * y[1])).clamp(-1.0, 1.0);
        (0..n)
            .map(|i| (0..n).map(|j| m.a[i][j] * x[j]).sum::<f64>() + m.b[i] * f)
            .collect()
    };
    let settle: Vec<usize> = if m.settle.is_empty() {
        (0..n).collect()
    } else {
        m.settle.clone()
    };
    let norm = |x: &[f64]| settle.iter().map(|&i| x[i] * x[i]).sum::<f64>().sqrt();
    let r = 0.01;
    let steps = (horizon / dt).round() as usize;
    let mut x = x0.to_vec();
    let mut entry = (norm(&x) <= r).then_some(0.0);
    for s in 0..steps {
        let t = s as f64 * dt;
        let shifted = |x: &[f64], k: &[f64], h: f64| -> Vec<f64> {
            x.iter().zip(k).map(|(x, k)| x + h * k).collect()
        };
        let k1v = rate(&x);
        let k2v = rate(&shifted(&x, &k1v, dt / 2.0));
        let k3v = rate(&shifted(&x, &k2v, dt / 2.0));
        let k4v = rate(&shifted(&x, &k3v, dt));
        let next: Vec<f64> = (0..n)
            .map(|i| x[i] + dt / 6.0 * (k1v[i] + 2.0 * (k2v[i] + k3v[i]) + k4v[i]))
            .collect();
        let t_next = (s + 1) as f64 * dt;
        if next.iter().map(|v| v * v).sum::<f64>().sqrt() > 1e6 {
            return Ending::Diverged(t_next);
        }
        let (r0, r1) = (norm(&x), norm(&next));
        if r1 <= r && r0 > r {
            entry = Some(t + (r0 - r) / (r0 - r1) * dt);
        } else if r1 > r {
            entry = None;
        }
        x = next;
    }
    match entry {
        Some(at) if at <= 0.9 * horizon => Ending::Settled(at),
        _ => Ending::NotSettled,
    }
}

/// The engine's endings of a one-controller, one-condition study, in the order of its
/// initial conditions.
fn endings(result: &StudyResult) -> Vec<Ending> {
    result.controllers[0].points[0]
        .runs
        .iter()
        .map(|run| match (run.ast, run.diverged_at) {
            (Some(at), _) => Ending::Settled(at),
            (None, Some(at)) => Ending::Diverged(at),
            (None, None) => Ending::NotSettled,
        })
        .collect()
}

/// The plant's whole initial states from the points `(q1, q2)`: the first two states, the
/// rest zero.
fn start(m: &Matrices, points: &[[f64; 2]]) -> Vec<Vec<f64>> {
    points
        .iter()
        .map(|point| {
            let mut x = vec![0.0; m.a.len()];
            x[..2].copy_from_slice(point);
            x
        })
        .collect()
}

/// The engine's runs from the whole initial states `initial` against the plain RK4's.
fn assert_matches_reference(m: &Matrices, law: Law, initial: Vec<Vec<f64>>, horizon: f64) {
    let dt = 0.01;
    let points: Vec<InitialPoint> = initial
        .iter()
        .map(|x| InitialPoint::new(x).unwrap())
        .collect();
    let result = run(m.plant(), law, config(dt, horizon), points);
    let mut kinds = [0; 3];
    for (point, engine) in initial.iter().zip(endings(&result)) {
        let expected = reference(m, law, point, dt, horizon);
        match (engine, expected) {
            (Ending::Settled(a), Ending::Settled(b)) => {
                assert!((a - b).abs() < 1e-9, "{point:?}: AST {a} against {b}");
                kinds[0] += 1;
            }
            (Ending::Diverged(a), Ending::Diverged(b)) => {
                assert!(
                    (a - b).abs() < 1e-9,
                    "{point:?}: diverged at {a} against {b}"
                );
                kinds[2] += 1;
            }
            (a, b) => {
                assert_eq!(a, b, "{point:?}");
                kinds[1] += 1;
            }
        }
    }
    assert!(kinds[0] > 0, "some runs settle: {kinds:?}");
}

#[test]
fn a_lagged_actuator_under_pd_matches_a_plain_rk4() {
    let m = lagged();
    assert_matches_reference(&m, Law::Pd, start(&m, &circle(5.0, 20)), 100.0);
}

#[test]
fn an_unstable_plant_settles_or_diverges_as_a_plain_rk4_says() {
    let m = unstable();
    let initial = circle(1.2, 16);
    assert_matches_reference(&m, Law::Pd32, start(&m, &initial), 40.0);
    // both endings occur: the saturated loop has a bounded region of attraction
    let result = run(m.plant(), Law::Pd32, config(0.01, 40.0), initial);
    let ends = endings(&result);
    assert!(
        ends.iter().any(|e| matches!(e, Ending::Diverged(_))),
        "{ends:?}"
    );
    assert!(
        ends.iter().any(|e| matches!(e, Ending::Settled(_))),
        "{ends:?}"
    );
}

/// `e^{M t}` by scaling and squaring of a Taylor series summed to machine precision.
fn expm(m: &[Vec<f64>], t: f64) -> Vec<Vec<f64>> {
    let n = m.len();
    let identity = |n: usize| -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect())
            .collect()
    };
    let product = |a: &[Vec<f64>], b: &[Vec<f64>]| -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| (0..n).map(|k| a[i][k] * b[k][j]).sum())
                    .collect()
            })
            .collect()
    };
    let squarings = 12;
    let h = t / f64::from(1 << squarings);
    let scaled: Vec<Vec<f64>> = m
        .iter()
        .map(|row| row.iter().map(|v| v * h).collect())
        .collect();
    let mut sum = identity(n);
    let mut term = identity(n);
    for k in 1..30 {
        term = product(&term, &scaled);
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v /= f64::from(k);
            }
        }
        for (s, t) in sum.iter_mut().zip(&term) {
            for (s, t) in s.iter_mut().zip(t) {
                *s += t;
            }
        }
    }
    for _ in 0..squarings {
        sum = product(&sum, &sum);
    }
    sum
}

/// The unsaturated loop `x' = (A − b K C) x` in closed form: its AST, the last time the
/// settled states' norm falls through 0.01 (found on a fine grid and by bisection), against
/// the engine's within RK4's and the crossing's interpolation error.
#[test]
fn an_unsaturated_loop_settles_when_the_matrix_exponential_says() {
    let m = lagged();
    let (k1, k2) = Law::Pd.gains();
    let n = m.a.len();
    let closed: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| m.a[i][j] - m.b[i] * (k1 * m.c[0][j] + k2 * m.c[1][j]))
                .collect()
        })
        .collect();
    // the actuator's state starts away from zero too: the whole point sets the state
    let x0 = [0.5, 0.0, -0.2];
    let state = |t: f64| -> Vec<f64> {
        let e = expm(&closed, t);
        (0..n)
            .map(|i| (0..n).map(|j| e[i][j] * x0[j]).sum())
            .collect()
    };
    let norm = |t: f64| {
        let x = state(t);
        x[0].hypot(x[1])
    };
    let horizon = 60.0;
    let grid = 0.001;
    let mut last_outside = 0.0;
    let mut t: f64 = 0.0;
    while t < horizon {
        let x = state(t);
        assert!(
            (k1 * x[0] + k2 * x[1]).abs() <= 1.0,
            "the loop stays unsaturated"
        );
        if norm(t) > 0.01 {
            last_outside = t;
        }
        t += grid;
    }
    let (mut lo, mut hi) = (last_outside, last_outside + grid);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if norm(mid) > 0.01 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let exact = 0.5 * (lo + hi);
    let result = run(
        m.plant(),
        Law::Pd,
        config(0.01, horizon),
        vec![InitialPoint::new(&x0).unwrap()],
    );
    let Ending::Settled(ast) = endings(&result)[0] else {
        panic!("the unsaturated loop settles");
    };
    assert!(
        (ast - exact).abs() < 1e-3,
        "AST {ast} against the closed form's {exact}"
    );
}

/// Halving the step changes every settled run's AST by less than conventions §1.8's
/// tolerance, and no run's outcome.
#[test]
fn the_asts_converge_in_the_step() {
    for (m, law, initial, horizon) in [
        (lagged(), Law::Pd, circle(5.0, 20), 100.0),
        (unstable(), Law::Pd32, circle(1.2, 16), 40.0),
    ] {
        let coarse = endings(&run(m.plant(), law, config(0.01, horizon), initial.clone()));
        let fine = endings(&run(m.plant(), law, config(0.005, horizon), initial));
        for (a, b) in coarse.iter().zip(&fine) {
            match (a, b) {
                (Ending::Settled(a), Ending::Settled(b)) => {
                    assert!((a - b).abs() < (0.005 * a).max(0.02), "{a} against {b}");
                }
                (Ending::Diverged(_), Ending::Diverged(_))
                | (Ending::NotSettled, Ending::NotSettled) => {}
                (a, b) => panic!("{a:?} at dt, {b:?} at dt/2"),
            }
        }
    }
}

/// The double integrator's matrices give the built-in plant's nominal PD study bit for bit,
/// at the nominal mass and under the mass test's change, over the whole horizon (a plant of
/// one's own is never stopped at rest, conventions §1.6); a consistency check of the two
/// plants, not an independent one.
#[test]
fn the_double_integrators_matrices_give_the_built_in_plants_study() {
    let matrices = Matrices {
        a: vec![vec![0.0, 1.0], vec![0.0, 0.0]],
        b: vec![0.0, 1.0],
        c: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
        settle: vec![],
    };
    let config = SimConfig {
        early_stop: false,
        ..SimConfig::default()
    };
    for mass in [1.0, 2.5] {
        let change = Perturbation::Mass(mass);
        let built_in = DoubleIntegrator::nominal().and_mass(mass).unwrap();
        let linear = PlantSet::perturbed(&matrices.plant(), &change)
            .unwrap()
            .unwrap();
        let pd = ControllerId::Pd
            .build_nominal_as::<Pd, DoubleIntegrator>()
            .unwrap();
        let expected = Runner::new(&Study::nominal_on(built_in, vec![pd], config)).run();
        let mut got = run(linear, Law::Pd, config, expected_initial());
        // a plant of one's own also lists each run's whole point, here the paper's (q1, q2)
        let point = &mut got.controllers[0].points[0];
        let initial: Vec<InitialPoint> = expected_initial().into_iter().map(Into::into).collect();
        assert_eq!(point.x0.take(), Some(initial));
        let json = |r: &StudyResult| serde_json::to_string(r).unwrap();
        assert_eq!(json(&got), json(&expected), "mass {mass}");
    }
}

fn expected_initial() -> Vec<[f64; 2]> {
    naive_control::experiment::initial_conditions()
        .map(|p| p.first_two())
        .to_vec()
}

/// A law reading more outputs than the plant has, and a reference on a plant whose first
/// output is not the position its settled states start with, are refused before anything
/// runs, each with its reason.
#[test]
fn what_a_plant_cannot_take_is_refused_before_any_run() {
    let position_only = Matrices {
        c: vec![vec![1.0, 0.0, 0.0]],
        ..lagged()
    };
    let pd = ControllerId::Pd
        .build_nominal_as::<Pd, LinearPlant>()
        .unwrap();
    let study = Study::nominal_on(position_only.plant(), vec![pd.clone()], config(0.01, 60.0));
    let refused = study.work().unwrap_err().to_string();
    assert!(
        refused.contains("pd") && refused.contains("2 outputs") && refused.contains("1 output"),
        "{refused}"
    );
    assert!(
        Study::nominal_on(lagged().plant(), vec![pd.clone()], config(0.01, 60.0))
            .work()
            .is_ok()
    );

    let velocity_first = Matrices {
        c: vec![vec![0.0, 1.0, 0.0], vec![1.0, 0.0, 0.0]],
        ..lagged()
    };
    let driven = |plant: LinearPlant| Study {
        conditions: vec![Condition {
            env: Environment {
                reference: Signal::Step { amplitude: 1.0 },
                ..Environment::NOMINAL
            },
            ..Condition::on(plant.clone())
        }],
        ..Study::nominal_on(plant, vec![pd.clone()], config(0.01, 60.0))
    };
    let refused = driven(velocity_first.plant())
        .work()
        .unwrap_err()
        .to_string();
    assert!(refused.contains("a reference needs"), "{refused}");
    assert!(driven(lagged().plant()).work().is_ok());
}

/// A flexible two-mass plant behind a second-order actuator lag, order 6: states
/// `(q1, v1, q2, v2, z1, z2)`, the force `z2` on mass 1, a spring of stiffness 4 and damping
/// 0.4 to mass 2, the lag `z1' = 20 (f − z1)`, `z2' = 20 (z1 − z2)`; the first mass's position
/// and velocity measured, every state settled.
fn two_mass_lagged() -> Matrices {
    let (k, c, lag) = (4.0, 0.4, 20.0);
    Matrices {
        a: vec![
            vec![0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            vec![-k, -c, k, c, 0.0, 1.0],
            vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            vec![k, c, -k, -c, 0.0, 0.0],
            vec![0.0, 0.0, 0.0, 0.0, -lag, 0.0],
            vec![0.0, 0.0, 0.0, 0.0, lag, -lag],
        ],
        b: vec![0.0, 0.0, 0.0, 0.0, lag, 0.0],
        c: vec![
            vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        ],
        settle: vec![],
    }
}

/// Points of `n` components spread over every state (none the negation of another).
fn spread_points(n: usize, count: usize, scale: f64) -> Vec<Vec<f64>> {
    (0..count)
        .map(|k| {
            (0..n)
                .map(|i| scale * (0.7 * (k * n + i) as f64 + 0.3 * i as f64).sin())
                .collect()
        })
        .collect()
}

fn points(whole: &[Vec<f64>]) -> Vec<InitialPoint> {
    whole
        .iter()
        .map(|x| InitialPoint::new(x).unwrap())
        .collect()
}

#[test]
fn an_order_6_plant_from_whole_initial_states_matches_a_plain_rk4() {
    let m = two_mass_lagged();
    assert_matches_reference(&m, Law::Pd, spread_points(6, 12, 2.0), 100.0);
}

#[test]
fn an_order_3_plant_from_whole_initial_states_matches_a_plain_rk4() {
    let m = lagged();
    assert_matches_reference(&m, Law::Pd, spread_points(3, 12, 3.0), 100.0);
}

/// From points of the plant's whole state and their negations, the mirrored runs of an odd
/// loop are the simulated ones bit for bit, and the point's result names each run's whole point.
#[test]
fn mirror_pairs_from_whole_initial_states_are_the_simulated_runs() {
    for m in [lagged(), two_mass_lagged()] {
        let n = m.a.len();
        let mut initial = points(&spread_points(n, 5, 1.5));
        let negated: Vec<InitialPoint> = initial.iter().map(InitialPoint::negated).collect();
        initial.extend(negated);
        let pd = ControllerId::Pd
            .build_nominal_as::<Pd, LinearPlant>()
            .unwrap();
        let study = |mirror_pairs| Study {
            initial: initial.clone(),
            mirror_pairs,
            ..Study::nominal_on(
                m.plant(),
                vec![pd.clone()],
                SimConfig::new(0.01, 60.0).unwrap(),
            )
        };
        let mirrored = Runner::new(&study(true)).run();
        let simulated = Runner::new(&study(false)).run();
        let json = |r: &StudyResult| serde_json::to_string(r).unwrap();
        assert_eq!(json(&mirrored), json(&simulated), "order {n}");
        let point = &mirrored.controllers[0].points[0];
        assert_eq!(point.x0.as_deref(), Some(&initial[..]));
        for (run, x0) in point.runs.iter().zip(&initial) {
            assert_eq!([run.q10, run.q20], x0.first_two());
        }
    }
}

/// The early stops end a run on a linear plant only where its outcome, AST and energy are
/// those of the whole horizon, and never at rest (conventions §1.6): a law's quiescence speaks
/// of the double integrator, and a loop at rest near the origin may leave it, whether the
/// plant grows without input or the loop it closes is unstable.
#[test]
fn early_stops_on_a_linear_plant_change_no_outcome() {
    for m in [lagged(), two_mass_lagged()] {
        let initial = points(&spread_points(m.a.len(), 8, 2.0));
        let pd = ControllerId::Pd
            .build_nominal_as::<Pd, LinearPlant>()
            .unwrap();
        let study = |early_stop| Study {
            initial: initial.clone(),
            ..Study::nominal_on(
                m.plant(),
                vec![pd.clone()],
                SimConfig {
                    early_stop,
                    ..SimConfig::new(0.01, 100.0).unwrap()
                },
            )
        };
        let early = Runner::new(&study(true)).run();
        let full = Runner::new(&study(false)).run();
        let (early, full) = (
            &early.controllers[0].points[0].runs,
            &full.controllers[0].points[0].runs,
        );
        for (e, f) in early.iter().zip(full) {
            assert_eq!((e.outcome, e.ast, e.energy), (f.outcome, f.ast, f.energy));
            if e.ast.is_some() {
                assert_eq!(e.steps, f.steps, "a settled run stopped at rest: {e:?}");
            }
        }
    }

    // No force at all: from a point deep inside the circle, `q'' = q` leaves it.
    #[derive(Debug, Clone)]
    struct Off;
    impl Controller for Off {
        type State = [f64; 0];
        fn evaluate(&self, _tau: f64, _xc: &[f64; 0], _y: &Measurement) -> (f64, [f64; 0]) {
            (0.0, [])
        }
    }
    let off = LawDefinition::<LinearPlant>::fixed("off", Off)
        .unwrap()
        .build_nominal()
        .unwrap();
    let study = Study {
        initial: vec![[1e-6, 0.0].into()],
        ..Study::nominal_on(
            unstable().plant(),
            vec![off],
            SimConfig::new(0.01, 60.0).unwrap(),
        )
    };
    let run = &Runner::new(&study).run().controllers[0].points[0].runs[0];
    assert!(run.ast.is_none(), "{run:?}");
    assert!(run.end_time > 10.0, "{run:?}");

    // A stable slow lag, `a[2][2] = −0.5`, under `u = −(3 y1 + 2 y2)`: the closed loop's
    // characteristic polynomial `s³ + 0.5 s² + 20 s + 30` fails Routh's test (0.5 · 20 < 30),
    // so a start within the at-rest bound grows out of the circle.
    let mut slow_lag = lagged();
    slow_lag.a[2][2] = -0.5;
    let pd32 = LawDefinition::<LinearPlant>::fixed("pd-3-2", Pd32)
        .unwrap()
        .build_nominal()
        .unwrap();
    let study = Study {
        initial: points(&[vec![5e-5, 0.0, 0.0]]),
        ..Study::nominal_on(
            slow_lag.plant(),
            vec![pd32],
            SimConfig::new(0.01, 40.0).unwrap(),
        )
    };
    let run = &Runner::new(&study).run().controllers[0].points[0].runs[0];
    assert!(run.ast.is_none(), "{run:?}");
}

/// An initial point of another length than the plant's order, a law reading more outputs
/// than the plant has and a plant mode the step does not resolve are refused, as typed
/// errors naming what is wrong, by the study and by every search before it runs.
#[test]
fn whole_state_refusals_are_typed_and_come_before_any_run() {
    use naive_control::error::ConfigError;
    use naive_control::experiment::suite::TestId;
    use naive_control::robustness::montecarlo::{MonteCarlo, MonteCarloSettings};
    use naive_control::robustness::{
        margins_work, sides_of, UncertainStudy, WorstCaseSearch, WorstCaseSettings,
    };
    use naive_control::scenario::{ConditionSpec, Uncertainty};

    let plant = two_mass_lagged().plant();
    let pd = || {
        vec![ControllerId::Pd
            .build_nominal_as::<Pd, LinearPlant>()
            .unwrap()]
    };
    let cfg = SimConfig::new(0.01, 40.0).unwrap();
    let six = points(&spread_points(6, 2, 1.0));
    let three = points(&spread_points(3, 1, 1.0));
    let uncertain = || {
        vec![Uncertainty::from_item(
            naive_control::error::Setting::Uncertain.into(),
            "mass=uniform:0.8:1.2",
        )
        .unwrap()]
    };
    let uncertain_study = |initial: Vec<InitialPoint>, controllers| UncertainStudy {
        plant: plant.clone(),
        base: ConditionSpec::default(),
        uncertain: uncertain(),
        controllers,
        config: cfg,
        initial,
    };
    let sides = sides_of(&[TestId::Mass], &TestId::DEFAULT_APPENDAGE_MASSES, &cfg).unwrap();
    let refusals = |initial: Vec<InitialPoint>, controllers: Vec<_>| -> Vec<ConfigError> {
        vec![
            Study {
                initial: initial.clone(),
                ..Study::nominal_on(plant.clone(), controllers.clone(), cfg)
            }
            .work()
            .unwrap_err(),
            margins_work(&controllers, &sides, &plant, &cfg, &initial).unwrap_err(),
            MonteCarlo::new(MonteCarloSettings {
                study: uncertain_study(initial.clone(), controllers.clone()),
                samples: 4,
                seed: 1,
            })
            .err()
            .expect("the Monte Carlo is refused"),
            WorstCaseSearch::new(WorstCaseSettings {
                study: uncertain_study(initial, controllers),
                budget: 4,
                seed: 1,
            })
            .expect_err("the worst case is refused"),
        ]
    };
    let mut mixed = six.clone();
    mixed.extend(&three);
    for error in refusals(mixed, pd()) {
        let ConfigError::Malformed { text, reason, .. } = &error else {
            panic!("{error}");
        };
        assert!(
            text.starts_with('(') && text.matches(',').count() == 2,
            "{error}"
        );
        assert!(
            reason.starts_with("point 3 of 3: it has 3 components")
                && reason.contains("has 6 (one per state)"),
            "{error}"
        );
    }
    let three_outputs = LawDefinition::<LinearPlant>::fixed("three", ReadsThree)
        .unwrap()
        .build_nominal()
        .unwrap();
    for error in refusals(six.clone(), vec![three_outputs]) {
        let ConfigError::Malformed { text, reason, .. } = &error else {
            panic!("{error}");
        };
        assert_eq!(text, "three", "{error}");
        assert!(
            reason.contains("3 outputs") && reason.contains("2 outputs"),
            "{error}"
        );
    }
    let fast = Matrices {
        a: vec![vec![0.0, 1.0], vec![0.0, -400.0]],
        b: vec![0.0, 1.0],
        c: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
        settle: vec![],
    };
    let study = Study::nominal_on(fast.plant(), pd(), cfg);
    let error = study.work().unwrap_err();
    let ConfigError::OutOfRange { value, .. } = &error else {
        panic!("{error}");
    };
    assert_eq!(*value, 400.0);
    assert!(error.to_string().contains("try dt ≤ 0.00125 s"), "{error}");
    assert!(margins_work(&pd(), &sides, &fast.plant(), &cfg, &study.initial).is_err());
    assert!(margins_work(&pd(), &sides, &plant, &cfg, &six).is_ok());
}

/// A law of one's own reading the first three outputs.
#[derive(Debug, Clone)]
struct ReadsThree;

impl Controller for ReadsThree {
    type State = [f64; 0];
    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        (-(y.output(0) + y.output(1) + y.output(2)), [])
    }
    fn sensing(&self) -> naive_control::base::Sensing {
        naive_control::base::Sensing::Outputs(3)
    }
}

/// Margins, a Monte Carlo and a worst case run on plants of order 3 and 6 from points of
/// their whole state, through the plant set of the paper's plants too, and their failures
/// name whole points.
#[test]
fn every_search_runs_on_plants_of_order_3_and_6_from_whole_states() {
    use naive_control::experiment::suite::TestId;
    use naive_control::plant::PlantModel;
    use naive_control::robustness::margins::{find_margins, MarginSetting, Tolerance};
    use naive_control::robustness::montecarlo::{MonteCarlo, MonteCarloSettings};
    use naive_control::robustness::{
        margins_work, sides_of, UncertainStudy, WorstCaseSearch, WorstCaseSettings,
    };
    use naive_control::scenario::{ConditionSpec, Uncertainty};

    for m in [lagged(), two_mass_lagged()] {
        let n = m.a.len();
        let plant = PlantModel::Linear(m.plant());
        let initial = points(&spread_points(n, 4, 1.0));
        let cfg = SimConfig::new(0.01, 60.0).unwrap();
        let pd = vec![ControllerId::Pd.build_nominal().unwrap()];

        let nominal = Runner::new(&Study {
            initial: initial.clone(),
            ..Study::nominal_on(plant.clone(), pd.clone(), cfg)
        })
        .run();
        assert_eq!(nominal.controllers[0].points[0].settled, 4, "order {n}");

        let sides = sides_of(&[TestId::Mass], &TestId::DEFAULT_APPENDAGE_MASSES, &cfg).unwrap();
        let setting = MarginSetting {
            base: &plant,
            config: &cfg,
            initial: &initial,
            seed: 0,
            tolerance: Tolerance::relative(0.05).unwrap(),
        };
        let margins = find_margins(&pd, &sides, &setting, &|| {});
        for margin in &margins[0] {
            assert!(margin.margin.is_some(), "order {n}: {margin:?}");
            if let Some(witness) = margin.witness {
                assert_eq!(witness.len(), n);
            }
        }
        // the pole tests change the paper's plant: refused on a linear one before any run
        let poles = sides_of(&[TestId::PoleReal], &TestId::DEFAULT_APPENDAGE_MASSES, &cfg).unwrap();
        let refused = margins_work(&pd, &poles, &plant, &cfg, &initial)
            .unwrap_err()
            .to_string();
        assert!(
            refused.contains("the plant cannot take a double real pole"),
            "{refused}"
        );
        assert!(margins_work(&pd, &sides, &plant, &cfg, &initial).is_ok());

        let study = UncertainStudy {
            plant: plant.clone(),
            base: ConditionSpec::default(),
            uncertain: vec![Uncertainty::from_item(
                naive_control::error::Setting::Uncertain.into(),
                "mass=uniform:0.5:40",
            )
            .unwrap()],
            controllers: pd.clone(),
            config: cfg,
            initial: initial.clone(),
        };
        let mc = MonteCarlo::new(MonteCarloSettings {
            study: study.clone(),
            samples: 6,
            seed: 2,
        })
        .unwrap();
        let mut seen = 0;
        mc.run_range(0..6, &mut |record| {
            if let Some(failure) = record.controllers[0].failure {
                assert_eq!(failure.len(), n);
                assert!(initial.contains(&failure));
            }
            seen += 1;
        });
        assert_eq!(seen, 6);

        let worst = WorstCaseSearch::new(WorstCaseSettings {
            study,
            budget: 12,
            seed: 1,
        })
        .unwrap()
        .search(0, &|| {});
        let (_, mass) = worst.point.0[0];
        assert!((0.5..=40.0).contains(&mass), "{mass}");
    }
}
