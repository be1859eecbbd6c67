//! Benchmarks of the nominal study.
//!
//! - `nominal/<id>`: the nominal study (20 runs) of one controller with the `Runner`, with
//!   criterion's throughput in RK4 steps per second;
//! - `pd_full_horizon`: the PD study without early stop, serial (8 × 200 000 steps), against a
//!   plain hand-written RK4 loop for the same law on the same saturated plant (one run after
//!   the other), and against the same hand loop advancing four runs side by side (the
//!   library advances up to `experiment::LANES`);
//! - `per_step`: ns per RK4 step of the library for PD and the homogeneous law (serial, full
//!   horizon, every run simulated) against simple Rust loops and the hand-written C lane
//!   figures the engine is measured against (`C_LANES_NS_PER_STEP`);
//! - `all_thirteen`: the nominal study of all thirteen controllers (budget: 0.5 s wall on two
//!   cores).
//!
//! Besides criterion's report, each group prints (stderr) figures from its own timed passes:
//! ns per RK4 step and runs per second, the ratio of the library loop to the hand loop, and
//! the all-thirteen wall time against its budget. The studies' step counts include the runs
//! they mirror instead of simulating (`experiment::mirror`): per step simulated, the cost is
//! about twice the ns/step printed for `nominal/<id>` and `all_thirteen`.

mod common;

use common::best_of;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use naive_control::control::ControllerId;
use naive_control::experiment::{initial_conditions, Runner, Study};
use naive_control::sim::SimConfig;
use std::hint::black_box;
use std::time::Duration;

fn nominal_study(ids: &[ControllerId], config: SimConfig) -> Study {
    let controllers = ids
        .iter()
        .map(|id| id.build_nominal().expect("nominal tunings are valid"))
        .collect();
    Study::nominal(controllers, config)
}

/// RK4 steps taken by all runs of a study.
fn study_steps(study: &Study) -> u64 {
    Runner::new(study)
        .serial()
        .run()
        .controllers
        .iter()
        .flat_map(|c| &c.points)
        .flat_map(|p| &p.runs)
        .map(|r| r.steps)
        .sum()
}

fn per_controller(c: &mut Criterion) {
    let mut group = c.benchmark_group("nominal");
    for &id in ControllerId::table1() {
        let study = nominal_study(&[id], SimConfig::default());
        let steps = study_steps(&study);
        let runs = study.run_count() as f64;
        let wall = best_of(3, || Runner::new(&study).run()).as_secs_f64();
        eprintln!(
            "nominal/{:<16} {:>9} steps  {:>6.2} ns/step (wall, the runner on all cores)  \
             {:>8.0} runs/s",
            id.as_str(),
            steps,
            wall * 1e9 / steps as f64,
            runs / wall
        );
        group.throughput(Throughput::Elements(steps));
        group.bench_with_input(
            BenchmarkId::from_parameter(id.as_str()),
            &study,
            |b, study| b.iter(|| Runner::new(black_box(study)).run()),
        );
    }
    group.finish();
}

/// The law `u = law(q1, q2)` on the nominal saturated plant, hand-integrated with RK4: state
/// `[q1, q2, energy]`, no metrics, `L` initial conditions advanced side by side (`L = 1` is the
/// plain loop, one run after the other). Returns the final states, summed, so nothing is
/// optimised away.
fn hand_rk4<const L: usize>(
    initial: &[[f64; 2]],
    law: impl Fn(f64, f64) -> f64,
    dt: f64,
    steps: u64,
) -> [f64; 3] {
    let rhs = |x: [f64; 3]| -> [f64; 3] {
        let u = law(x[0], x[1]).clamp(-1.0, 1.0);
        [x[1], u, u * u]
    };
    let axpy = |x: [f64; 3], h: f64, k: [f64; 3]| -> [f64; 3] {
        [x[0] + h * k[0], x[1] + h * k[1], x[2] + h * k[2]]
    };
    let mut total = [0.0; 3];
    for chunk in initial.chunks(L) {
        let mut xs = [[0.0; 3]; L];
        for (x, &[q1, q2]) in xs.iter_mut().zip(chunk) {
            *x = [q1, q2, 0.0];
        }
        let lanes = chunk.len();
        for _ in 0..steps {
            for x in xs.iter_mut().take(lanes) {
                let a = rhs(*x);
                let b = rhs(axpy(*x, 0.5 * dt, a));
                let c = rhs(axpy(*x, 0.5 * dt, b));
                let d = rhs(axpy(*x, dt, c));
                for (i, xi) in x.iter_mut().enumerate() {
                    *xi += dt / 6.0 * (a[i] + 2.0 * (b[i] + c[i]) + d[i]);
                }
            }
        }
        for x in xs.iter().take(lanes) {
            for (t, xi) in total.iter_mut().zip(x) {
                *t += xi;
            }
        }
    }
    total
}

/// The PD law `u = −k1 q1 − k2 q2`, hand-integrated by [`hand_rk4`].
fn hand_rk4_pd<const L: usize>(
    initial: &[[f64; 2]],
    k1: f64,
    k2: f64,
    dt: f64,
    steps: u64,
) -> [f64; 3] {
    hand_rk4::<L>(initial, |q1, q2| -k1 * q1 - k2 * q2, dt, steps)
}

/// The homogeneous law (24) `u = −k1 sign(q1)|q1|^(α/(2−α)) − k2 sign(q2)|q2|^α`,
/// hand-integrated by [`hand_rk4`], with libm's `powf` (the simple way).
fn hand_rk4_homogeneous<const L: usize>(
    initial: &[[f64; 2]],
    gains: (f64, f64, f64),
    dt: f64,
    steps: u64,
) -> [f64; 3] {
    let (k1, k2, alpha) = gains;
    let position_exponent = alpha / (2.0 - alpha);
    let signed_power = |x: f64, p: f64| {
        if x == 0.0 {
            0.0
        } else {
            x.abs().powf(p).copysign(x)
        }
    };
    let law = |q1, q2| -k1 * signed_power(q1, position_exponent) - k2 * signed_power(q2, alpha);
    hand_rk4::<L>(initial, law, dt, steps)
}

/// Hand-written C (gcc -O3 -march=native) advancing the same 20 runs × 200 000 RK4 steps as
/// SIMD lanes, measured on this machine, one thread, in ns per step: PD, and homogeneous with
/// glibc's vector `pow`. The engine's target is at most 1.5 times these.
const C_LANES_NS_PER_STEP: [(&str, f64); 2] = [("pd", 3.4), ("homogeneous", 47.0)];

/// ns per RK4 step of the library (serial, full horizon, every run simulated) for PD and the
/// homogeneous law, against the simple Rust loops and the C lane figures.
fn per_step_against_c(c: &mut Criterion) {
    let config = SimConfig {
        early_stop: false,
        ..SimConfig::default()
    };
    // The first ten initial conditions hold no mirror pair (see `experiment::mirror`): one
    // full batch of `experiment::LANES`.
    const RUNS: usize = 10;
    let circle = initial_conditions().map(|p| p.first_two());
    let initial = &circle[..RUNS];
    let per_run = (config.horizon / config.dt).round() as u64;
    let mut group = c.benchmark_group("per_step");
    for (id, c_ns) in C_LANES_NS_PER_STEP {
        let id: ControllerId = id.parse().expect("a built-in id");
        let mut study = nominal_study(&[id], config);
        study.initial.truncate(RUNS);
        let steps = study_steps(&study);
        assert_eq!(steps, RUNS as u64 * per_run, "full-horizon runs");
        let params = id.nominal_params();
        let hand = |lanes_side_by_side: bool| {
            let dt = config.dt;
            match (id, lanes_side_by_side) {
                (ControllerId::Pd, false) => {
                    hand_rk4_pd::<1>(initial, params.get("k1"), params.get("k2"), dt, per_run)
                }
                (ControllerId::Pd, true) => {
                    hand_rk4_pd::<4>(initial, params.get("k1"), params.get("k2"), dt, per_run)
                }
                (_, side) => {
                    let gains = (params.get("k1"), params.get("k2"), params.get("alpha"));
                    if side {
                        hand_rk4_homogeneous::<4>(initial, gains, dt, per_run)
                    } else {
                        hand_rk4_homogeneous::<1>(initial, gains, dt, per_run)
                    }
                }
            }
        };
        let ns = |seconds: f64| seconds * 1e9 / steps as f64;
        let library = ns(best_of(3, || Runner::new(&study).serial().run()).as_secs_f64());
        let simple = ns(best_of(3, || hand(false)).as_secs_f64());
        let simple4 = ns(best_of(3, || hand(true)).as_secs_f64());
        eprintln!(
            "per_step/{:<12} library {library:6.2} ns/step; simple Rust loop {simple:6.2} \
             (library/simple {:.2}), 4 side by side {simple4:6.2} ({:.2}); C lanes {c_ns} \
             ns/step: library/C = {:.2} (target 1.5: {})",
            id.as_str(),
            library / simple,
            library / simple4,
            library / c_ns,
            if library <= 1.5 * c_ns {
                "met"
            } else {
                "not met"
            }
        );
        group.throughput(Throughput::Elements(steps));
        group.bench_function(BenchmarkId::new("library_serial", id.as_str()), |b| {
            b.iter(|| Runner::new(black_box(&study)).serial().run())
        });
    }
    group.finish();
}

fn pd_full_horizon(c: &mut Criterion) {
    let config = SimConfig {
        early_stop: false,
        ..SimConfig::default()
    };
    // The first eight initial conditions hold no mirror pair (see `experiment::mirror`), so the
    // library simulates every run, as the hand loops do.
    const RUNS: usize = 8;
    let mut study = nominal_study(&[ControllerId::Pd], config);
    study.initial.truncate(RUNS);
    let steps = study_steps(&study);
    let per_run = (config.horizon / config.dt).round() as u64;
    assert_eq!(steps, RUNS as u64 * per_run, "full-horizon runs");
    let params = ControllerId::Pd.nominal_params();
    let (k1, k2) = (params.get("k1"), params.get("k2"));
    let circle = initial_conditions().map(|p| p.first_two());
    let initial = &circle[..RUNS];
    let dt = config.dt;

    let library = best_of(3, || Runner::new(&study).serial().run()).as_secs_f64();
    let hand = best_of(3, || hand_rk4_pd::<1>(initial, k1, k2, dt, per_run)).as_secs_f64();
    let hand4 = best_of(3, || hand_rk4_pd::<4>(initial, k1, k2, dt, per_run)).as_secs_f64();
    let ns = |seconds: f64| seconds * 1e9 / steps as f64;
    eprintln!(
        "pd_full_horizon: library serial {:.1} ms ({:.2} ns/step); plain hand RK4 loop \
         {:.1} ms ({:.2} ns/step), ratio library/hand = {:.2}; hand loop with 4 runs side by \
         side {:.1} ms ({:.2} ns/step), ratio library/hand-4 = {:.2}",
        library * 1e3,
        ns(library),
        hand * 1e3,
        ns(hand),
        library / hand,
        hand4 * 1e3,
        ns(hand4),
        library / hand4
    );

    let mut group = c.benchmark_group("pd_full_horizon");
    group.throughput(Throughput::Elements(steps));
    group.bench_function("library_serial", |b| {
        b.iter(|| Runner::new(black_box(&study)).serial().run())
    });
    group.bench_function("hand_rk4_loop", |b| {
        b.iter(|| hand_rk4_pd::<1>(black_box(initial), k1, k2, dt, per_run))
    });
    group.bench_function("hand_rk4_loop_4_side_by_side", |b| {
        b.iter(|| hand_rk4_pd::<4>(black_box(initial), k1, k2, dt, per_run))
    });
    group.finish();
}

fn all_thirteen(c: &mut Criterion) {
    let study = nominal_study(ControllerId::table1(), SimConfig::default());
    let steps = study_steps(&study);
    let wall = best_of(3, || Runner::new(&study).run()).as_secs_f64();
    let budget = 0.5;
    eprintln!(
        "all_thirteen: {} runs, {} steps, {:.3} s wall on {} threads (budget {budget} s: {})",
        study.run_count(),
        steps,
        wall,
        rayon::current_num_threads(),
        if wall <= budget { "within" } else { "OVER" }
    );
    let mut group = c.benchmark_group("all_thirteen");
    group.throughput(Throughput::Elements(steps));
    group.bench_function("runner", |b| {
        b.iter(|| Runner::new(black_box(&study)).run())
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = per_controller, pd_full_horizon, per_step_against_c, all_thirteen
}
criterion_main!(benches);
