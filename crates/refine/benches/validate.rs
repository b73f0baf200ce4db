//! The plan validator and the JSON export on the hand-made plan for
//! fixtures/single.ron (one robot, ~10 s, ~2400 instants checked).

#![allow(missing_docs, clippy::unwrap_used)] // bench harness

#[path = "../tests/hand_plans/mod.rs"]
mod hand_plans;

use criterion::{Criterion, criterion_group, criterion_main};
use std::time::Duration;

fn validator(c: &mut Criterion) {
    let s = hand_plans::single([0.0, 0.0]);
    let report = refine::validate::validate(&s.scenario, &s.plan);
    assert!(report.is_valid(), "{report}");
    println!(
        "single: makespan {:.2} s, {} instants checked",
        s.plan.makespan(),
        report.samples
    );
    let dir = std::env::temp_dir();
    let mut group = c.benchmark_group("validate");
    group
        .measurement_time(Duration::from_secs(4))
        .sample_size(20);
    group.bench_function("single", |b| {
        b.iter(|| refine::validate::validate(&s.scenario, &s.plan))
    });
    group.bench_function("export_json_single", |b| {
        b.iter(|| {
            refine::export::plan_json(
                &s.scenario,
                &s.plan,
                &dir,
                refine::export::JsonSamples::Dense,
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, validator);
criterion_main!(benches);
