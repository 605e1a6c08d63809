//! Runs per second per core of the batch against today's scalar loop, side by side: eight
//! closed-loop bump runs (fstsmc, 3 s, dt = Ts = 1e-4 s, metrics and cost terms, eight
//! different plants) through `simulate` one after the other, and through `run_batch_on` at
//! 1 lane (scalar), 4 lanes (AVX2) and 8 lanes (AVX-512), where the CPU has them.
//! Targets (issue 12): 8 lanes >= 4x and 4 lanes >= 2.5x the scalar loop's runs/s.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use susp::batch::{Isa, LaneSpec, run_batch_on};
use susp::control::{ControllerKind, Gains};
use susp::sim::simulate;
use susp::tune::cost::CostTerms;

const RUNS: usize = 8;

fn batch(c: &mut Criterion) {
    let config = susp::testing::paper_config();
    let kind = ControllerKind::Fstsmc;
    let scenario = susp::testing::bump_scenario(&config, kind);
    let (road, timing) = (&*scenario.road, scenario.timing);
    // eight plants with the body mass 250..320 kg, the Monte Carlo case
    let lanes: Vec<LaneSpec> = (0..RUNS)
        .map(|i| {
            let mut plant = config.plant(kind);
            plant.vehicle.sprung_mass_kg = 250.0 + 10.0 * i as f64;
            LaneSpec {
                plant,
                actuator_kind: config.actuator_kind,
                gains: Gains::paper(),
                design_sprung_mass_kg: config.vehicle.sprung_mass_kg,
                design_vehicle: config.vehicle,
                u_max_v: config.u_max_v,
                rattle_space_m: config.rattle_space_m,
            }
        })
        .collect();
    let mut group = c.benchmark_group("batch_bump_fstsmc");
    group.throughput(Throughput::Elements(RUNS as u64));
    group.bench_function("scalar_loop", |b| {
        b.iter(|| {
            for spec in &lanes {
                // the config's controller: the same nominal design as every lane
                let mut controller = config.controller(kind, &spec.gains);
                let lane = scenario.with_plant(spec.plant);
                let mut metrics = lane.metrics_accumulator();
                let mut terms = CostTerms::default();
                simulate(
                    black_box(&lane),
                    &mut controller,
                    &mut (&mut metrics, &mut terms),
                )
                .expect("settles");
                black_box((metrics.finish(), terms.means()));
            }
        })
    });
    for isa in [Isa::Scalar, Isa::Avx2, Isa::Avx512] {
        if !isa.is_available() {
            eprintln!("skipping {}: not available on this CPU", isa.name());
            continue;
        }
        let name = format!("lanes_{}_{}", isa.width(), isa.name());
        group.bench_function(name, |b| {
            b.iter(|| {
                run_batch_on(isa, road, &timing, &config.limits, kind, black_box(&lanes))
                    .expect("runs")
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(4));
    targets = batch
}
criterion_main!(benches);
