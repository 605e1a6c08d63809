//! Eight closed-loop bump runs (fstsmc, 3 s, dt = Ts = 1e-4 s) through the scalar loop or the
//! batch on a chosen instruction set, once: the workload to count instructions per step of
//! with `valgrind --tool=callgrind target/release/examples/batch_runs [scalar-loop|ISA]`.

use susp::batch::{Isa, LaneSpec, run_batch_on};
use susp::control::{ControllerKind, Gains};
use susp::scenario::simulate;
use susp::tune::cost::CostTerms;

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "avx512".into());
    let config = susp::testing::paper_config();
    let kind = ControllerKind::Fstsmc;
    let scenario = susp::testing::bump_scenario(&config, kind);
    let (road, timing) = (&*scenario.road, scenario.timing);
    let lanes: Vec<LaneSpec> = (0..8)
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
    let mut check = 0.0;
    if which == "scalar-loop" {
        for spec in &lanes {
            let mut controller = config.controller(kind, &spec.gains);
            let lane = scenario.with_plant(spec.plant);
            let mut metrics = lane.metrics_accumulator();
            let mut terms = CostTerms::default();
            simulate(&lane, &mut controller, &mut (&mut metrics, &mut terms)).expect("settles");
            check += metrics.finish().rms_body_accel_m_s2;
        }
    } else {
        let isa = Isa::from_name(&which).expect("an instruction set name");
        for out in run_batch_on(isa, road, &timing, &config.limits, kind, &lanes).expect("runs") {
            check += out.expect("settles").metrics.rms_body_accel_m_s2;
        }
    }
    println!(
        "{which}: 8 runs of {} steps, sum of RMS body accel {check}",
        timing.steps()
    );
}
