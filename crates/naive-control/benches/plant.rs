//! Benchmarks of a plant of one's own against the paper's built-in plant.
//!
//! - `plant/builtin`: the PD law's nominal study on the built-in double integrator;
//! - `plant/order_2`: the same study on the double integrator given as matrices
//!   (`plant::LinearPlantMatrices`, run as `PlantModel::Linear`), as a study file's `[plant]`
//!   builds it;
//! - `plant/order_6`: the same law and initial conditions on a plant of order 6, the double
//!   integrator behind four first-order actuator lags of pole −50;
//! - `plant/by_name`: the built-in double integrator behind the pointer a plant registered by
//!   name runs through (`CodedPlant::of`), its methods called lane by lane.
//!
//! Every run goes the whole horizon (no early stop) and the mirror pairs are simulated once in
//! all four, so the four studies take the same RK4 steps and their times compare as ratios.
//! Besides criterion's report, the group prints (stderr) the serial wall time of each, best of
//! three, and the ratios against the built-in plant with their budgets: order 2 within 1.5×,
//! order 6 within 3×.

mod common;

use common::best_of;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use naive_control::base::InitialPoint;
use naive_control::control::ControllerId;
use naive_control::experiment::{Runner, Study};
use naive_control::plant::{CodedPlant, DoubleIntegrator, LinearPlantMatrices, PlantModel};
use naive_control::sim::SimConfig;
use std::hint::black_box;
use std::time::Duration;

/// The PD law's nominal study on `plant` without early stops, from the paper's 20 initial
/// conditions placed in the plane of the plant's first two states.
fn pd_study(plant: PlantModel, order: usize) -> Study {
    let config = SimConfig {
        early_stop: false,
        ..SimConfig::default()
    };
    let pd = ControllerId::Pd
        .build_nominal()
        .expect("the nominal PD is valid");
    let mut study = Study::nominal_on(plant, vec![pd], config);
    for point in &mut study.initial {
        let mut whole = vec![0.0; order];
        whole[..2].copy_from_slice(&point.as_slice()[..2]);
        *point = InitialPoint::new(&whole).expect("an initial point of the plant's order");
    }
    study
}

/// `x' = A x + B f`, `y = (q, q')`: the double integrator as matrices.
fn double_integrator() -> PlantModel {
    let matrices = LinearPlantMatrices::new(
        vec![vec![0.0, 1.0], vec![0.0, 0.0]],
        vec![vec![0.0], vec![1.0]],
        vec![vec![1.0, 0.0], vec![0.0, 1.0]],
        vec![],
    )
    .expect("the double integrator's matrices");
    PlantModel::Linear(matrices.build())
}

/// The double integrator behind four first-order lags of pole −50: states `q, q'` and the four
/// lags' outputs, the last of which is the body's acceleration; `y = (q, q')`, settled on them.
fn lagged_order_six() -> PlantModel {
    const POLE: f64 = 50.0;
    let mut a = vec![vec![0.0; 6]; 6];
    a[0][1] = 1.0;
    a[1][5] = 1.0;
    a[2][2] = -POLE;
    for lag in 3..6 {
        a[lag][lag - 1] = POLE;
        a[lag][lag] = -POLE;
    }
    let mut b = vec![vec![0.0]; 6];
    b[2][0] = POLE;
    let mut c = vec![vec![0.0; 6]; 2];
    c[0][0] = 1.0;
    c[1][1] = 1.0;
    let matrices =
        LinearPlantMatrices::new(a, b, c, vec![0, 1]).expect("the lagged plant's matrices");
    PlantModel::Linear(matrices.build())
}

/// The built-in double integrator behind the pointer of a plant known by name.
fn by_name() -> PlantModel {
    let plant = CodedPlant::of(DoubleIntegrator::nominal()).expect("the double integrator fits");
    PlantModel::Coded(plant)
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

fn own_plants(c: &mut Criterion) {
    let studies = [
        ("builtin", pd_study(PlantModel::default(), 2), None),
        ("order_2", pd_study(double_integrator(), 2), Some(1.5)),
        ("order_6", pd_study(lagged_order_six(), 6), Some(3.0)),
        ("by_name", pd_study(by_name(), 2), None),
    ];
    let steps = study_steps(&studies[0].1);
    for (name, study, _) in &studies[1..] {
        assert_eq!(
            study_steps(study),
            steps,
            "{name} takes the built-in study's steps"
        );
    }
    let walls: Vec<f64> = studies
        .iter()
        .map(|(_, study, _)| best_of(3, || Runner::new(study).serial().run()).as_secs_f64())
        .collect();
    for ((name, _, budget), wall) in studies.iter().zip(&walls) {
        let ratio = wall / walls[0];
        let verdict = match budget {
            Some(budget) if ratio <= *budget => format!(", budget {budget}×: within"),
            Some(budget) => format!(", budget {budget}×: OVER"),
            None => String::new(),
        };
        eprintln!(
            "plant/{name:<8} {:.1} ms serial ({:.2} ns/step), ratio to the built-in plant \
             {ratio:.2}{verdict}",
            wall * 1e3,
            wall * 1e9 / steps as f64,
        );
    }

    let mut group = c.benchmark_group("plant");
    group.throughput(Throughput::Elements(steps));
    for (name, study, _) in &studies {
        group.bench_function(*name, |b| {
            b.iter(|| Runner::new(black_box(study)).serial().run())
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = own_plants
}
criterion_main!(benches);
