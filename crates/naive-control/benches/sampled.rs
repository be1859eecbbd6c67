//! Benchmarks of a sampled controller (conventions §3.11) against the same law run in
//! continuous time at the same step.
//!
//! - `sampled/<id>/continuous`: the nominal study of one law (no early stop, serial);
//! - `sampled/<id>/every_step`: the same study with the law sampled at every step (`Ts = dt`);
//! - `sampled/<id>/off_grid_late`: sampled at `Ts = 37·dt + dt/2` (every sample splits a step)
//!   with a computation delay of `dt/4` (every command's application splits another).
//!
//! Besides criterion's report, the group prints (stderr) the serial wall times, best of three,
//! and each sampled study's ratio to the continuous one against the budget of 1.2×. The
//! continuous study runs the ideal loop; a sampled one runs the loop with every condition
//! compiled in, and takes the samples' extra steps.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use naive_control::control::ControllerId;
use naive_control::experiment::{Condition, Runner, Study};
use naive_control::sim::{Environment, Sampling, SimConfig};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The budget on a sampled study's time against the continuous one's.
const BUDGET: f64 = 1.2;

/// The wall time of `f`, best of `passes` (after one untimed warm-up pass).
fn best_of<T>(passes: usize, mut f: impl FnMut() -> T) -> Duration {
    black_box(f());
    (0..passes)
        .map(|_| {
            let start = Instant::now();
            black_box(f());
            start.elapsed()
        })
        .min()
        .expect("at least one pass")
}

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
        let wall = |s: &Study| best_of(3, || Runner::new(s).serial().run()).as_secs_f64();
        let base = wall(&continuous);
        eprintln!(
            "sampled/{:<16} continuous {:.1} ms serial",
            id.as_str(),
            base * 1e3
        );
        group.throughput(Throughput::Elements(continuous.run_count() as u64));
        group.bench_function(format!("{}/continuous", id.as_str()), |b| {
            b.iter(|| Runner::new(black_box(&continuous)).serial().run())
        });
        for (name, sampling) in cases {
            let sampled = study(id, Some(sampling));
            let ratio = wall(&sampled) / base;
            eprintln!(
                "sampled/{:<16} {name:<14} ratio to continuous {ratio:.2} (budget {BUDGET}×: {})",
                id.as_str(),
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
