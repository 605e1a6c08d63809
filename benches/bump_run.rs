//! One closed-loop bump run (3 s, dt = Ts = 1e-4 s, 30 001 samples, fstsmc, paper gains):
//! through the tuning path (`run_terms`, the cost's observer), through `simulate` with no
//! observer, and through `run` (the metrics of `susp simulate`, comfort filter included).
//! The scenario (plant, road, timing) is built once, outside the timed loop.
//! Target: at most 5 ms on one thread.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use susp::control::{Controller, ControllerKind, Gains};
use susp::scenario::{run, simulate};
use susp::sim::Nothing;
use susp::testing::{bump_scenario, paper_config};
use susp::tune::cost::run_terms;

fn bump_run(c: &mut Criterion) {
    let config = paper_config();
    let kind = ControllerKind::Fstsmc;
    let scenario = bump_scenario(&config, kind);
    let design = config.controller_design();
    let gains = Gains::paper();
    let mut group = c.benchmark_group("bump_run_fstsmc");
    group.bench_function("run_terms", |b| {
        b.iter(|| {
            run_terms(black_box(&scenario), &design, kind, black_box(&gains))
                .expect("the paper's case settles")
        })
    });
    let mut controller = config.controller(kind, &gains);
    group.bench_function("simulate_no_observer", |b| {
        b.iter(|| {
            controller.reset();
            simulate(black_box(&scenario), &mut controller, &mut Nothing)
                .expect("the paper's case settles")
        })
    });
    group.bench_function("run_with_metrics", |b| {
        b.iter(|| {
            // a fresh controller per run, as `susp simulate` makes one
            let mut controller = config.controller(kind, black_box(&gains));
            run(black_box(&scenario), &mut controller, &mut Nothing)
                .expect("the paper's case settles")
        })
    });
    group.finish();
}

criterion_group!(benches, bump_run);
criterion_main!(benches);
