//! Issue 12's figures side by side in one run (`cargo bench --bench batch`):
//! 1. runs per second per core of the batch against the scalar loop: eight closed-loop bump
//!    runs (fstsmc, 3 s, dt = Ts = 1e-4 s, metrics and cost terms, eight different plants)
//!    through `simulate` one after the other, and through `run_batch_on` on every kernel this
//!    CPU has (1 lane, 4 AVX2 lanes, 8 AVX2 lanes in register pairs, 8 AVX-512 lanes), and the
//!    tuner's cost-terms-only path on the default kernel;
//! 2. a default `susp tune` (bump road, colony 100, 20 cycles, about 2 050 runs) on 1 and 2
//!    threads, on the default kernel;
//! 3. the sweep of `susp compare --uncertainty 1000` (1 000 plant draws x every default
//!    controller x the three built-in roads) on 2 threads, on the default kernel.
//!
//! 4. the design tune of `configs/design-1khz.toml` (issue 30: 1 220 candidates x 2 roads x 5
//!    plants, with the early abandon and the work queue of `DesignProblem`) on 2 threads, on
//!    the default kernel, as `susp tune --config configs/design-1khz.toml` runs it.
//!
//! 5. the full car of `configs/full-car.toml` (issue 26; bump under the left wheels, 3 s,
//!    dt = Ts = 1e-4 s, metrics): eight runs of fstsmc on eight body masses, and the five
//!    active modes of `compare` in one group, through the scalar run one after the other and
//!    through `run_car_batch_on` on every kernel this CPU has.
//!
//! Targets (issue 12): 8 lanes >= 4x and 4 lanes >= 2.5x the scalar loop's runs/s; the tune
//! <= 1.5 s and the sweep of 15 000 runs <= 10 s on 2 cores. Few samples for 2 and 3: one
//! iteration takes seconds.

mod common;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::Duration;
use susp::batch::{Isa, LaneSpec, run_batch_on, run_cost_terms_on};
use susp::control::{ControllerKind, Gains};
use susp::road::RoadKind;
use susp::robust::{self, RoadScenarios};
use susp::scenario::simulate;
use susp::tune::abc;
use susp::tune::cost::CostTerms;

const RUNS: usize = 8;

fn runs_per_core(c: &mut Criterion) {
    let config = susp::testing::paper_config();
    let kind = ControllerKind::Fstsmc;
    let scenario = susp::testing::bump_scenario(&config, kind);
    let (road, timing) = (&*scenario.road, scenario.timing);
    // eight plants with the body mass 250..320 kg, the Monte Carlo case
    let lanes: Vec<LaneSpec> = (0..RUNS)
        .map(|i| {
            let mut plant = config.plant(kind);
            plant.vehicle.sprung_mass_kg = 250.0 + 10.0 * i as f64;
            LaneSpec::new(
                &scenario,
                plant,
                Gains::paper(),
                &config.controller_design(),
            )
        })
        .collect();
    let mut group = c.benchmark_group("batch_bump_fstsmc");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(4));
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
    for isa in Isa::ALL {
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
    // the tuner's path: the cost terms alone, on the default kernel
    let isa = Isa::detect();
    group.bench_function(format!("cost_terms_{}_{}", isa.width(), isa.name()), |b| {
        b.iter(|| {
            run_cost_terms_on(isa, road, &timing, &config.limits, kind, black_box(&lanes))
                .expect("runs")
        })
    });
    group.finish();
}

fn default_tune(c: &mut Criterion) {
    let config = susp::testing::paper_config();
    let (cost, bounds, settings) = common::tuning(&config);
    let stop = AtomicBool::new(false);
    let mut group = c.benchmark_group("tune_default");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(30));
    for threads in [1, 2] {
        let pool = common::pool(threads);
        group.bench_function(BenchmarkId::new("threads", threads), |b| {
            b.iter(|| {
                let result = pool
                    .install(|| {
                        abc::minimize(black_box(&cost), &bounds, &settings, &stop, &mut |_| {})
                    })
                    .expect("default settings are valid");
                assert!(result.best_cost.is_finite());
                result.best_cost
            })
        });
    }
    group.finish();
}

fn compare_uncertainty(c: &mut Criterion) {
    let config = susp::testing::paper_config();
    let scenarios: Vec<RoadScenarios> = RoadKind::ALL
        .iter()
        .map(|&r| config.road_scenarios(r).expect("the built-in roads"))
        .collect();
    let controllers: Vec<(ControllerKind, Gains)> = ControllerKind::ALL
        .iter()
        .map(|&k| (k, config.gains))
        .collect();
    let draws = robust::draws(1, 1000, 0.2).expect("a valid spread");
    let pool = common::pool(2);
    let mut group = c.benchmark_group("compare_uncertainty_1000");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(60));
    let runs = draws.len() * controllers.len() * scenarios.len();
    group.throughput(Throughput::Elements(runs as u64));
    group.bench_function(BenchmarkId::new("threads", 2), |b| {
        b.iter(|| {
            pool.install(|| {
                robust::robustness(
                    &config.controller_design(),
                    &scenarios,
                    &controllers,
                    &draws,
                    &Default::default(),
                )
            })
        })
    });
    group.finish();
}

fn full_car(c: &mut Criterion) {
    use susp::batch::car::{CarLaneSpec, run_car_batch_on};
    use susp::sim::Nothing;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/full-car.toml");
    let config = susp::config::load(Some(&path), &[]).expect("the full car loads");
    let road = RoadKind::Bump;
    let tracks = config.wheel_tracks::<4>(road).expect("the bump's tracks");
    let design = config.controller_design();
    let fstsmc: Vec<CarLaneSpec<4>> = (0..RUNS)
        .map(|i| {
            let mut scenario = config.car_scenario(road, tracks.clone(), ControllerKind::Fstsmc);
            scenario.car.body.mass_kg = 1150.0 + 30.0 * i as f64;
            CarLaneSpec::new(&scenario, ControllerKind::Fstsmc, config.gains, &design)
        })
        .collect();
    let modes: Vec<CarLaneSpec<4>> = ControllerKind::ALL
        .into_iter()
        .filter(|k| k.is_active())
        .map(|kind| {
            let scenario = config.car_scenario(road, tracks.clone(), kind);
            CarLaneSpec::new(&scenario, kind, config.gains, &design)
        })
        .collect();
    let timing = config.timing_for(road);
    for (name, lanes) in [("fstsmc_8_bodies", &fstsmc), ("compare_modes", &modes)] {
        let mut group = c.benchmark_group(format!("batch_full_car_{name}"));
        group
            .sample_size(10)
            .measurement_time(Duration::from_secs(8));
        group.throughput(Throughput::Elements(lanes.len() as u64));
        group.bench_function("scalar_loop", |b| {
            b.iter(|| {
                for spec in lanes.iter() {
                    let mut scenario = config.car_scenario(road, tracks.clone(), spec.kind);
                    scenario.car = spec.car.clone();
                    let mut controller = config.car_controller(&scenario, spec.kind, &spec.gains);
                    black_box(
                        scenario
                            .run(&mut controller, &mut Nothing)
                            .expect("settles"),
                    );
                }
            })
        });
        for isa in Isa::ALL {
            if !isa.is_available() {
                continue;
            }
            group.bench_function(format!("lanes_{}_{}", isa.width(), isa.name()), |b| {
                b.iter(|| {
                    run_car_batch_on(isa, &tracks, &timing, &config.limits, black_box(lanes))
                        .expect("runs")
                })
            });
        }
        group.finish();
    }
}

fn design_tune(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/design-1khz.toml");
    let config = susp::config::load(Some(&path), &[]).expect("the design case loads");
    let tuning = config
        .tuning(&config.gains, Some(Isa::detect()))
        .expect("the design case is valid");
    let stop = AtomicBool::new(false);
    let pool = common::pool(2);
    let mut group = c.benchmark_group("tune_design_1khz");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(60));
    group.bench_function(BenchmarkId::new("threads", 2), |b| {
        b.iter(|| {
            pool.install(|| tuning.run(&stop, &mut |_| {}))
                .expect("the design case tunes")
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    runs_per_core,
    default_tune,
    compare_uncertainty,
    design_tune,
    full_car
);
criterion_main!(benches);
