//! Benchmarks of a sampled controller (conventions §3.11) against the same law run in
//! continuous time at the same step.
//!
//! - `sampled/<id>/continuous`: the nominal study of one law (no early stop, serial);
//! - `sampled/<id>/every_step`: the same study with the law sampled at every step (`Ts = dt`);
//! - `sampled/<id>/off_grid_late`: sampled at `Ts = 37·dt + dt/2` (every sample splits a step)
//!   with a computation delay of `dt/4` (every command's application splits another).
//!
//! Besides criterion's report, the group prints (stderr) each sampled study's serial wall time
//! against the continuous one's, best of five passes taken in turn (so that the machine's load
//! weighs on both alike), as a ratio against the budget of 1.2×. Both studies run the ideal
//! loop (a sampled controller with an ideal sensor and actuator takes it too); the sampled one
//! evaluates the law once a sample rather than at every stage, and takes the samples' extra
//! steps.

mod common;

use common::best_of_pair;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use naive_control::control::ControllerId;
use naive_control::experiment::{Condition, Runner, Study};
use naive_control::sim::{Environment, Sampling, SimConfig};
use std::hint::black_box;
use std::time::Duration;

/// The budget on a sampled study's time against the continuous one's.
const BUDGET: f64 = 1.2;

/// The nominal study of `id` without early stops, under `sampling` if given.
fn study(id: ControllerId, sampling: Option<Sampling>) -> Study {
    let config = SimConfig {
        early_stop: false,
        ..SimConfig::default()
    };
    let law = id.build_nominal().expect("nominal tunings are valid");
    let mut study = Study::nominal(vec![law], config);
    study.conditions = vec![Condition {
        env: Environment {
            sampling,
            ..Environment::NOMINAL
        },
        ..Condition::nominal()
    }];
    study
}

fn sampled(c: &mut Criterion) {
    let dt = SimConfig::default().dt;
    let cases = [
        ("every_step", Sampling::every(dt)),
        (
            "off_grid_late",
            Sampling {
                computation_delay: 0.25 * dt,
                ..Sampling::every(37.5 * dt)
            },
        ),
    ];
    let mut group = c.benchmark_group("sampled");
    for id in [
        ControllerId::Pd,
        ControllerId::LqgOutput,
        ControllerId::Homogeneous,
        ControllerId::DirectAdaptive,
    ] {
        let continuous = study(id, None);
        group.throughput(Throughput::Elements(continuous.run_count() as u64));
        group.bench_function(format!("{}/continuous", id.as_str()), |b| {
            b.iter(|| Runner::new(black_box(&continuous)).serial().run())
        });
        for (name, sampling) in cases {
            let sampled = study(id, Some(sampling));
            let (base, wall) = best_of_pair(
                5,
                || Runner::new(&continuous).serial().run(),
                || Runner::new(&sampled).serial().run(),
            );
            let ratio = wall.as_secs_f64() / base.as_secs_f64();
            eprintln!(
                "sampled/{:<16} {name:<14} {:.1} ms against {:.1} ms continuous: ratio {ratio:.2} \
                 (budget {BUDGET}×: {})",
                id.as_str(),
                wall.as_secs_f64() * 1e3,
                base.as_secs_f64() * 1e3,
                if ratio <= BUDGET { "within" } else { "OVER" }
            );
            group.bench_function(format!("{}/{name}", id.as_str()), |b| {
                b.iter(|| Runner::new(black_box(&sampled)).serial().run())
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(5));
    targets = sampled
}
criterion_main!(benches);
