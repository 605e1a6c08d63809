//! Tests: the batched SIMD path is the default of `tune` and `compare --uncertainty`, and gives
//! the same bits as the scalar run loop (batching off) on every instruction set this CPU has,
//! on 1 and 2 threads.

use std::sync::atomic::AtomicBool;

use predicates::prelude::*;
use susp::batch::Isa;
use susp::config;
use susp::control::{ControllerKind, Gains};
use susp::metrics::Metrics;
use susp::road::RoadKind;
use susp::robust::{RoadScenarios, RunOptions, draws, robustness, run_perturbed};
use susp::tune::abc::{self, AbcResult};
use susp::tune::cost::SuspensionCost;
use susp::tune::evaluation::Evaluation;
use susp::tune::problem::{Bounds, Problem};

/// Every number of a tuning result as bits.
fn result_bits(r: &AbcResult) -> Vec<u64> {
    let mut bits: Vec<u64> = r.best_x.iter().map(|v| v.to_bits()).collect();
    bits.extend([r.best_cost.to_bits(), r.best_violation.to_bits()]);
    for h in &r.history {
        bits.extend([
            h.evaluations as u64,
            h.best_cost.to_bits(),
            h.mean_cost.to_bits(),
            h.feasible_fraction.to_bits(),
        ]);
    }
    bits.push(r.evaluations as u64);
    bits
}

fn eval_bits(e: &Evaluation) -> [u64; 2] {
    [e.cost.to_bits(), e.violation.to_bits()]
}

/// Checks `evaluate_batch` on every available instruction set against `evaluate` (the scalar
/// run loop) for `points`; returns the scalar evaluations.
fn batched_equals_scalar(cost: &SuspensionCost, points: &[Vec<f64>]) -> Vec<Evaluation> {
    let scalar: Vec<Evaluation> = points.iter().map(|x| cost.evaluate(x)).collect();
    let flat: Vec<f64> = points.concat();
    for isa in Isa::available() {
        let batched = cost.clone().with_isa(isa).unwrap();
        assert_eq!(batched.batch_width(), isa.width());
        let mut out = vec![Evaluation::feasible(-1.0); points.len()];
        batched.evaluate_batch(&flat, &mut out);
        for (n, (a, b)) in scalar.iter().zip(&out).enumerate() {
            assert_eq!(eval_bits(a), eval_bits(b), "point {n} on {}", isa.name());
        }
    }
    scalar
}

#[test]
fn the_batched_cost_of_every_candidate_is_the_scalar_cost() {
    // two roads (the terms are summed road by road), short runs
    let two_roads =
        config::from_str("[sim]\nduration = 0.4\n[tune]\nroads = [\"bump\", \"two-bumps\"]\n")
            .unwrap();
    // A box from 1/20 to 20x the paper's gains; 11 points: a last partial group on 4 and 8
    // lanes.
    let paper = Gains::paper().tuned_vector();
    let lo: Vec<f64> = paper.iter().map(|g| g / 20.0).collect();
    let hi: Vec<f64> = paper.iter().map(|g| g * 20.0).collect();
    let points = susp::testing::points_in_box(&lo, &hi, 11);
    let cost = two_roads.suspension_cost(&Gains::paper()).unwrap();
    let scalar = batched_equals_scalar(&cost, &points);
    assert!(scalar.iter().all(|e| e.cost.is_finite() && e.cost > 0.0));
    assert_ne!(scalar[0], scalar[1]);
    // A force bound below what the controller commands: every run diverges, +inf both ways.
    let tight = config::from_str("[sim]\nduration = 0.4\nmax_force_ratio = 1e-3\n").unwrap();
    let cost = tight.suspension_cost(&Gains::paper()).unwrap();
    let scalar = batched_equals_scalar(&cost, &points[..5]);
    assert!(scalar.iter().all(|e| *e == Evaluation::DIVERGED));
    // the ideal actuator runs in the lanes too, and is not the hydraulic one
    let ideal = config::from_str("[actuator]\nkind = \"ideal\"\n[sim]\nduration = 0.4\n").unwrap();
    let hydraulic = config::from_str("[sim]\nduration = 0.4\n").unwrap();
    let of = |c: &config::Config| c.suspension_cost(&Gains::paper()).unwrap();
    let scalar = batched_equals_scalar(&of(&ideal), &points[..5]);
    assert_ne!(scalar, batched_equals_scalar(&of(&hydraulic), &points[..5]));
}

#[test]
fn tuning_gives_the_same_bits_with_batching_on_and_off_on_one_and_two_threads() {
    let config = config::from_str("[sim]\nduration = 0.5\n").unwrap();
    let cost = config.suspension_cost(&Gains::paper()).unwrap();
    let (lo, hi): (Vec<f64>, Vec<f64>) = config.tune.bounds.iter().copied().unzip();
    let bounds = Bounds::new(lo, hi).unwrap();
    let settings = abc::AbcSettings {
        colony_size: 14,
        cycles: 3,
        limit: Some(2),
        seed: 9,
    };
    let stop = AtomicBool::new(false);
    let tune = |isa: Isa, threads: usize| {
        let cost = cost.clone().with_isa(isa).unwrap();
        let result = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| abc::minimize(&cost, &bounds, &settings, &stop, &mut |_| {}))
            .unwrap();
        assert!(result.best_cost.is_finite());
        result_bits(&result)
    };
    let reference = tune(Isa::Scalar, 1);
    for isa in Isa::available() {
        for threads in [1, 2] {
            assert_eq!(
                tune(isa, threads),
                reference,
                "{} on {threads} threads",
                isa.name()
            );
        }
    }
}

fn metric_bits(m: &Option<Metrics>) -> Option<Vec<u64>> {
    m.map(|m| m.values().map(|(_, v)| v.to_bits()).collect())
}

#[test]
fn robustness_gives_the_same_bits_with_batching_on_and_off_on_one_and_two_threads() {
    for actuator in ["hydraulic", "ideal"] {
        robustness_gives_the_same_bits_on(actuator);
    }
}

/// Every controller, lqr included, on the hydraulic or the ideal actuator.
fn robustness_gives_the_same_bits_on(actuator: &str) {
    let config = config::from_str(&format!(
        "[actuator]\nkind = \"{actuator}\"\n[sim]\nduration = 0.5\n"
    ))
    .unwrap();
    let roads: Vec<RoadScenarios> = [RoadKind::Bump, RoadKind::Random]
        .into_iter()
        .map(|r| config.road_scenarios(r).unwrap())
        .collect();
    let controllers: Vec<(ControllerKind, Gains)> = ControllerKind::ALL
        .into_iter()
        .map(|k| (k, config.gains))
        .collect();
    // 11 draws: a last partial group on 4 and 8 lanes; a wide spread so plants differ a lot
    let d = draws(3, 11, 0.5).unwrap();
    let reference = lanes_give_the_scalar_bits(&config, &roads, &controllers, &d, actuator);
    // the scalar reference is the per-draw run, in road-major, draw order
    let fstsmc = ControllerKind::ALL
        .iter()
        .position(|&k| k == ControllerKind::Fstsmc)
        .unwrap();
    let direct = run_perturbed(
        &config.controller_design(),
        &roads[0].active,
        ControllerKind::Fstsmc,
        &config.gains,
        &d[10],
    )
    .ok();
    assert_eq!(reference[fstsmc].2[10], metric_bits(&direct));
    assert_ne!(reference[fstsmc].2[0], reference[fstsmc].2[1]);
    // the ideal actuator has no valve: in every lane its valve measures are 0, the hydraulic
    // one's valve is used by every active law
    let valve: Vec<usize> = direct
        .unwrap()
        .values()
        .enumerate()
        .filter(|(_, (m, _))| m.key.contains("valve"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(valve.len(), 3);
    for (_, kind, runs) in &reference {
        if !kind.is_active() {
            continue;
        }
        for run in runs.iter().flatten() {
            let used = valve.iter().any(|&i| run[i] != 0.0f64.to_bits());
            assert_eq!(used, actuator == "hydraulic", "{actuator} {kind:?}");
        }
    }
}

/// One cell of a sweep as bits: its road, controller and each draw's metrics (`None`: diverged).
pub(crate) type SweepBits = (RoadKind, ControllerKind, Vec<Option<Vec<u64>>>);

/// The robustness sweep of `controllers` on `roads` over the plants `draws`: on every
/// instruction set this CPU has and on 1 and 2 threads it gives the bits of the scalar run on
/// one thread, which it returns (per road and controller, the metrics' bits of each draw).
/// `what` names the case in a failure.
pub(crate) fn lanes_give_the_scalar_bits(
    config: &config::Config,
    roads: &[RoadScenarios],
    controllers: &[(ControllerKind, Gains)],
    draws: &[susp::robust::Draw],
    what: &str,
) -> Vec<SweepBits> {
    let on = |isa: Isa, threads: usize| {
        let cells = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let options = RunOptions {
                    isa,
                    ..Default::default()
                };
                robustness(
                    &config.controller_design(),
                    roads,
                    controllers,
                    draws,
                    &options,
                )
            })
            .expect("never stopped");
        assert_eq!(cells.len(), roads.len() * controllers.len());
        cells
            .iter()
            .map(|c| {
                assert_eq!(c.runs.len(), draws.len());
                (c.road, c.kind, c.runs.iter().map(metric_bits).collect())
            })
            .collect::<Vec<SweepBits>>()
    };
    let reference = on(Isa::Scalar, 1);
    for isa in Isa::available() {
        for threads in [1, 2] {
            assert!(
                on(isa, threads) == reference,
                "{what}: {} on {threads} threads",
                isa.name()
            );
        }
    }
    reference
}

fn susp() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("susp").expect("the susp binary is built for the tests")
}

/// Runs `susp` with `args` into a fresh folder; returns the folder after checking success.
fn run_ok(args: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let out = susp()
        .args(args)
        .arg("--out")
        .arg(dir.path())
        .env_remove("SUSP_ISA")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir
}

/// `--lanes` for every width this CPU has.
fn lane_counts() -> Vec<String> {
    let mut widths: Vec<String> = Isa::available()
        .into_iter()
        .map(|isa| isa.width().to_string())
        .collect();
    widths.dedup();
    widths
}

#[test]
fn tune_and_compare_give_the_same_files_with_any_lanes_and_threads() {
    let tune = ["tune", "--cycles", "2", "--colony", "10", "--seed", "4"];
    let compare = [
        "compare",
        "--roads",
        "bump",
        "--controllers",
        "passive,fstsmc,lqr",
        "--uncertainty",
        "9",
        "--duration",
        "0.5",
    ];
    for (args, files) in [
        (&tune[..], &["gains.toml", "history.csv"][..]),
        (&compare[..], &["robust.csv", "compare.csv"][..]),
    ] {
        let reference = run_ok(&[args, &["--lanes", "1", "--threads", "1"]].concat());
        for lanes in lane_counts() {
            for threads in ["1", "2"] {
                let dir = run_ok(&[args, &["--lanes", &lanes, "--threads", threads]].concat());
                for file in files {
                    assert_eq!(
                        std::fs::read(reference.path().join(file)).unwrap(),
                        std::fs::read(dir.path().join(file)).unwrap(),
                        "{} {file} with --lanes {lanes} on {threads} threads",
                        args[0]
                    );
                }
            }
        }
    }
}

#[test]
fn an_unavailable_lane_count_or_isa_is_exit_2_naming_it_and_what_the_cpu_offers() {
    for sub in ["tune", "compare"] {
        let dir = tempfile::tempdir().unwrap();
        susp()
            .args([sub, "--lanes", "3", "--out"])
            .arg(dir.path())
            .assert()
            .code(2)
            .stderr(
                predicates::str::contains("--lanes 3").and(predicates::str::contains("1 (scalar)")),
            );
        susp()
            .args([sub, "--out"])
            .arg(dir.path())
            .env("SUSP_ISA", "sse9")
            .assert()
            .code(2)
            .stderr(predicates::str::contains("SUSP_ISA").and(predicates::str::contains("sse9")));
        // nothing was run, nothing written
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
