//! RK4 steps per second: the run loop over the bump (3 s, dt = 1e-4 s, 30 000 steps) with no
//! observer, passive (four states, no controller) and fstsmc (six states, the controller every
//! Ts = dt); and one bare RK4 step of the plant's derivative (passive, and active with the
//! valve command held).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use susp::control::{Controller, ControllerKind, Gains};
use susp::model::State;
use susp::scenario::simulate;
use susp::sim::{Nothing, rk4::rk4_step};
use susp::testing::{bump_scenario, paper_config};

fn steps_per_second(c: &mut Criterion) {
    let config = paper_config();
    let mut group = c.benchmark_group("rk4_run_loop");
    for kind in [ControllerKind::Passive, ControllerKind::Fstsmc] {
        let scenario = bump_scenario(&config, kind);
        let mut controller = config.controller(kind, &Gains::paper());
        group.throughput(Throughput::Elements(scenario.timing.steps() as u64));
        group.bench_function(BenchmarkId::from_parameter(kind), |b| {
            b.iter(|| {
                controller.reset();
                simulate(black_box(&scenario), &mut controller, &mut Nothing)
                    .expect("the paper's case settles")
            })
        });
    }
    group.finish();
}

fn one_step(c: &mut Criterion) {
    let config = paper_config();
    let dt = config.timing.dt_s;
    let mut group = c.benchmark_group("rk4_step");
    group.throughput(Throughput::Elements(1));
    for (name, kind) in [
        ("passive", ControllerKind::Passive),
        ("active", ControllerKind::Fstsmc),
    ] {
        let plant = config.plant(kind).dynamics();
        // a state in the middle of the bump response, actuator working
        let x = State::from([0.01, 0.1, 0.02, -0.3, 500.0, 1e-4]);
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                rk4_step(
                    &plant,
                    black_box(&x),
                    dt,
                    black_box(2.0),
                    [black_box(0.01); 3],
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, steps_per_second, one_step);
criterion_main!(benches);
