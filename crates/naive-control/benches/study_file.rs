//! Benchmarks of study files:
//!
//! - reading: parsing and checking a file of 1 000 lines (60 controllers, most of them
//!   state-space laws of order 8 written one matrix row per line, a condition and a two-key
//!   sweep), against its budget of 10 ms; nothing is simulated;
//! - running: `studies/paper/mass.toml` read and run next to the same study built as `sweep
//!   mass` builds it (at dt = 0.01 s, so that a sample takes a fraction of a second): a study
//!   file runs as fast as the sweep, its reading included.

use criterion::{criterion_group, criterion_main, Criterion};
use naive_control::control::ControllerId;
use naive_control::experiment::suite::TestId;
use naive_control::experiment::Runner;
use naive_control::sim::SimConfig;
use naive_control::study_file::StudyFile;
use std::hint::black_box;
use std::time::Instant;

/// A study file of at least `lines` lines.
fn long_file(lines: usize) -> String {
    let mut text = String::from("[simulation]\ndt = 0.001\nhorizon = 100.0\n\n");
    text.push_str("[[controller]]\nid = \"pd\"\nset = { k1 = 1.0, k2 = 1.25 }\n\n");
    let mut law = 0;
    while text.lines().count() + 40 < lines && law < 58 {
        text.push_str(&format!(
            "# a stable filter bank, law {law}\n[[controller]]\nname = \"bank-{law}\"\nmeasure = \"full-state\"\n"
        ));
        text.push_str("[controller.state_space]\na = [\n");
        for i in 0..8 {
            let row: Vec<String> = (0..8)
                .map(|j| {
                    if i == j {
                        "-2.0".to_string()
                    } else {
                        "0.0".to_string()
                    }
                })
                .collect();
            text.push_str(&format!("  [{}],\n", row.join(", ")));
        }
        text.push_str("]\nb = [\n");
        for _ in 0..8 {
            text.push_str("  [0.0, 1.0],\n");
        }
        text.push_str(
            "]\nc = [[-0.1, -0.1, -0.1, -0.1, -0.1, -0.1, -0.1, -0.1]]\nd = [[-1.0, -1.25]]\n\n",
        );
        law += 1;
    }
    text.push_str("[condition]\ndelay = 0.05\nrate_limit = 10.0\n\n[sweep]\nmass = [0.5, 1.0, 2.0]\nbacklash = [0.01, 0.02]\n");
    while text.lines().count() < lines {
        text.push_str("# padding comment to reach the line count\n");
    }
    text
}

fn reading(c: &mut Criterion) {
    let text = long_file(1000);
    let lines = text.lines().count();
    let file = StudyFile::parse("bench.toml", &text, &[]).expect("the benchmark file is valid");
    assert_eq!(file.study.conditions.len(), 6);
    c.bench_function("study_file/parse_1000_lines", |b| {
        b.iter(|| StudyFile::parse("bench.toml", black_box(&text), &[]).unwrap())
    });
    let passes = 20;
    let start = Instant::now();
    for _ in 0..passes {
        black_box(StudyFile::parse("bench.toml", &text, &[]).unwrap());
    }
    let each = start.elapsed().as_secs_f64() / passes as f64;
    eprintln!(
        "study_file: {lines} lines, {} controllers: {:.2} ms per parse (budget 10 ms)",
        file.study.controllers.len(),
        each * 1e3
    );
}

const MASS_FILE: &str = include_str!("../../../studies/paper/mass.toml");

fn running(c: &mut Criterion) {
    let text = MASS_FILE.replace("dt = 0.001", "dt = 0.01");
    let config = SimConfig::new(0.01, 200.0).expect("valid settings");
    let controllers = ControllerId::suite()
        .iter()
        .map(|id| id.build_nominal().expect("the paper's tuning builds"))
        .collect();
    let sweep = TestId::Mass
        .study(controllers)
        .config(config)
        .build()
        .expect("the mass test builds");
    let file = StudyFile::parse("mass.toml", &text, &[]).expect("the mass file is valid");
    assert_eq!(file.study.run_count(), sweep.run_count());
    let mut group = c.benchmark_group("study_file/mass");
    group.sample_size(10);
    group.bench_function("run_file", |b| {
        b.iter(|| {
            let file = StudyFile::parse("mass.toml", black_box(&text), &[]).unwrap();
            Runner::new(&file.study).run()
        })
    });
    group.bench_function("sweep", |b| b.iter(|| Runner::new(black_box(&sweep)).run()));
    group.finish();
}

criterion_group!(benches, reading, running);
criterion_main!(benches);
