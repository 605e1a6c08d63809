//! Tests: `susp tune` as a design tool (issues 13 and 14): objectives and constraints on
//! metrics, log bounds, robust draws, lanes, the front, and the CLI's exit codes.

use std::sync::atomic::AtomicBool;

use assert_cmd::Command;
use susp::batch::Isa;
use susp::config;
use susp::control::{ControllerKind, Gains};
use susp::robust;
use susp::tune::abc::{self, AbcSettings, Neighbour};
use susp::tune::design::DesignProblem;
use susp::tune::evaluation::{Evaluation, MultiEvaluation, pareto_dominates};
use susp::tune::moabc::{self, MoabcSettings};
use susp::tune::problem::Problem;
use susp::tune::settings::Aggregate;
use susp::tune::space::Scale;

fn susp() -> Command {
    Command::cargo_bin("susp").expect("the susp binary is built for the tests")
}

/// A short robust design problem: 0.6 s of bump at 1 kHz, two draws, three constraints.
const SMALL: &str = r#"
[sim]
ts = 1e-3
duration = 0.6
[tune]
robust = { draws = 2, spread = 0.2, aggregate = "AGG" }
[tune.objective]
weighted_rms_accel_m_s2 = 1.0
rms_tire_load_ratio = 0.5
[tune.constraints]
peak_susp_defl_m = 0.08
tire_liftoff_fraction = 0.0
valve_saturation_fraction = 0.5
[tune.pareto]
objectives = ["weighted_rms_accel_m_s2", "rms_tire_load_ratio"]
[tune.bounds]
kp = { lo = 1e-5, hi = 1e-1, scale = "log" }
ki = { lo = 1e-5, hi = 10.0, scale = "log" }
kd = { lo = 1e-8, hi = 1e-3, scale = "log" }
"#;

fn small(aggregate: &str) -> config::Config {
    config::from_str(&SMALL.replace("AGG", aggregate)).unwrap()
}

/// Points of the search box, spread by a fixed low-discrepancy rule (no randomness needed).
fn points(problem: &DesignProblem, n: usize) -> Vec<f64> {
    let b = problem.space().bounds();
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..b.dimension() {
            let u = ((i + 1) as f64 * (0.618_033_988_75 + 0.1 * j as f64)).fract();
            out.push(b.lo[j] + u * (b.hi[j] - b.lo[j]));
        }
    }
    out
}

#[test]
fn the_paper_setting_gives_the_bits_of_the_paper_cost_and_the_same_search() {
    let config = config::from_str("[sim]\nduration = 0.8\n").unwrap();
    assert!(config.tune.design.is_paper());
    let cost = config.suspension_cost(&Gains::paper()).unwrap();
    for lanes in [None, Some(Isa::detect())] {
        let problem = config
            .design_problem(&Gains::paper())
            .unwrap()
            .with_lanes(lanes);
        let xs = points(&problem, 6);
        let mut batch = vec![Evaluation::DIVERGED; 6];
        Problem::evaluate_batch(&problem, &xs, &mut batch);
        for (x, e) in xs.chunks_exact(8).zip(&batch) {
            let reference =
                Evaluation::from_cost(cost.of_gains(&Gains::paper().with_tuned_vector(x)));
            assert_eq!(
                e.cost.to_bits(),
                reference.cost.to_bits(),
                "{lanes:?} at {x:?}"
            );
            assert_eq!(e.violation, reference.violation);
            assert_eq!(Problem::evaluate(&problem, x), reference);
        }
        // the same search, bit for bit, as minimizing the paper's cost itself
        let settings = AbcSettings {
            colony_size: 8,
            cycles: 2,
            limit: None,
            seed: 3,
        };
        let stop = AtomicBool::new(false);
        let a = abc::minimize(
            &cost,
            problem.space().bounds(),
            &settings,
            &stop,
            &mut |_| {},
        )
        .unwrap();
        let b = abc::minimize(
            &problem,
            problem.space().bounds(),
            &settings,
            &stop,
            &mut |_| {},
        )
        .unwrap();
        assert_eq!(a, b, "{lanes:?}");
    }
}

#[test]
fn lanes_give_the_scalar_bits_for_objectives_constraints_and_draws() {
    let hydraulic = small("worst");
    let ideal = config::from_str(&format!(
        "[actuator]\nkind = \"ideal\"\n{}",
        SMALL.replace("AGG", "worst")
    ))
    .unwrap();
    for config in [hydraulic, ideal] {
        lanes_give_the_scalar_bits_on(&config);
    }
}

/// The lanes against the scalar runs on `config` (the hydraulic or the ideal actuator).
fn lanes_give_the_scalar_bits_on(config: &config::Config) {
    let scalar = config.design_problem(&Gains::paper()).unwrap();
    let lanes = scalar.clone().with_lanes(Some(Isa::detect()));
    assert_eq!(scalar.plants().len(), 3, "nominal + 2 draws");
    let xs = points(&scalar, 5);
    let mut a = vec![Evaluation::DIVERGED; 5];
    Problem::evaluate_batch(&lanes, &xs, &mut a);
    let mut m = vec![MultiEvaluation::diverged(2); 5];
    lanes.as_pareto().evaluate_batch(&xs, &mut m);
    for (i, x) in xs.chunks_exact(8).enumerate() {
        let s = Problem::evaluate(&scalar, x);
        assert_eq!(a[i].cost.to_bits(), s.cost.to_bits(), "point {i}");
        assert_eq!(a[i].violation.to_bits(), s.violation.to_bits(), "point {i}");
        let ms = scalar.as_pareto().evaluate(x);
        for (p, q) in m[i].objectives.iter().zip(&ms.objectives) {
            assert_eq!(p.to_bits(), q.to_bits(), "point {i}");
        }
    }
}

#[test]
fn the_robust_aggregate_is_the_mean_or_the_worst_of_independent_runs() {
    // Recompute the objective of the paper's gains from `robust::run_perturbed` (the Monte
    // Carlo path of `compare --uncertainty`), plant by plant.
    for (name, aggregate) in [("mean", Aggregate::Mean), ("worst", Aggregate::Worst)] {
        let config = small(name);
        assert_eq!(config.tune.design.robust.aggregate, aggregate);
        let problem = config.design_problem(&Gains::paper()).unwrap();
        let road = &problem.roads()[0];
        let mut plants = vec![robust::Draw::nominal()];
        plants.extend(robust::draws(1, 2, 0.2).unwrap());
        assert_eq!(
            problem.plants(),
            &plants[..],
            "the draws of compare --uncertainty, seed 1"
        );
        let per_plant: Vec<(f64, Vec<f64>)> = plants
            .iter()
            .map(|d| {
                let m = robust::run_perturbed(
                    &config.controller_design(),
                    &road.scenarios.as_ref().unwrap().active,
                    ControllerKind::Fstsmc,
                    &Gains::paper(),
                    d,
                )
                .unwrap();
                let a = m.weighted_rms_accel_m_s2 / road.passive.weighted_rms_accel_m_s2;
                let t = m.rms_tire_load_ratio / road.passive.rms_tire_load_ratio;
                (a + 0.5 * t, vec![a, t])
            })
            .collect();
        let expected = match aggregate {
            Aggregate::Mean => per_plant.iter().map(|p| p.0).sum::<f64>() / 3.0,
            Aggregate::Worst => per_plant.iter().map(|p| p.0).fold(f64::MIN, f64::max),
        };
        let got = problem.assess(ControllerKind::Fstsmc, &Gains::paper());
        assert!(
            (got.cost - expected).abs() <= 1e-14 * expected,
            "{name}: {} vs {expected}",
            got.cost
        );
        // passive is the normalization: its nominal objective is exactly 1 per objective
        let passive = problem.assess(ControllerKind::Passive, &Gains::paper());
        assert_eq!(passive.runs[0].len(), 3);
        assert!(passive.nominal(0).is_some());
    }
}

#[test]
fn a_robust_search_gives_the_same_bits_on_one_and_two_threads() {
    let config = small("mean");
    let problem = config
        .design_problem(&Gains::paper())
        .unwrap()
        .with_lanes(Some(Isa::detect()));
    let settings = AbcSettings {
        colony_size: 8,
        cycles: 2,
        limit: None,
        seed: 11,
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            abc::minimize_with(
                &problem,
                problem.space().bounds(),
                &settings,
                Neighbour::ModificationRate(0.8),
                &AtomicBool::new(false),
                &mut |_| {},
            )
            .unwrap()
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one, two);
    assert!(
        one.history
            .iter()
            .all(|h| (0.0..=1.0).contains(&h.feasible_fraction))
    );
    let front = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut s = MoabcSettings::with_reference(vec![1.0, 1.0]);
        s.colony_size = 8;
        s.cycles = 2;
        s.seed = 4;
        pool.install(|| {
            moabc::pareto(
                &problem.as_pareto(),
                problem.space().bounds(),
                &s,
                &AtomicBool::new(false),
                &mut |_| {},
            )
            .unwrap()
        })
    };
    assert_eq!(front(1), front(2));
}

#[test]
fn a_constraint_no_point_meets_gives_the_least_violating_point_marked_infeasible() {
    // No suspension keeps the body within a nanometre over a 5 cm bump.
    let text = SMALL.replace("AGG", "mean").replace(
        "peak_susp_defl_m = 0.08",
        "peak_susp_defl_m = 0.08\npeak_body_disp_m = 1e-9",
    );
    // single-objective: without the [tune.pareto] table
    let text = text.replace(
        "[tune.pareto]\nobjectives = [\"weighted_rms_accel_m_s2\", \"rms_tire_load_ratio\"]\n",
        "",
    );
    assert!(!text.contains("pareto"));
    let config = config::from_str(&text).unwrap();
    let problem = config.design_problem(&Gains::paper()).unwrap();
    let settings = AbcSettings {
        colony_size: 6,
        cycles: 1,
        limit: None,
        seed: 2,
    };
    let r = abc::minimize(
        &problem,
        problem.space().bounds(),
        &settings,
        &AtomicBool::new(false),
        &mut |_| {},
    )
    .unwrap();
    assert!(!r.is_feasible());
    assert!(
        r.best_violation > 0.0 && r.best_violation.is_finite(),
        "{}",
        r.best_violation
    );
    // it is the least violation of every point evaluated: re-evaluate the best point
    assert_eq!(
        Problem::evaluate(&problem, &r.best_x).violation,
        r.best_violation
    );

    // the CLI writes the least-violating gains, marked, and exits 1 saying so
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("impossible.toml");
    std::fs::write(&file, &text).unwrap();
    let out = dir.path().join("out");
    let run = susp()
        .args([
            "tune",
            "--cycles",
            "1",
            "--colony",
            "6",
            "--threads",
            "1",
            "--config",
        ])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr),
    );
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("no candidate of"), "{stderr}");
    assert!(stdout.contains("INFEASIBLE"), "{stdout}");
    assert!(
        stdout.contains("peak_body_disp_m") && stdout.contains("FAILS"),
        "{stdout}"
    );
    let gains = std::fs::read_to_string(out.join("gains.toml")).unwrap();
    assert!(gains.contains("INFEASIBLE"), "{gains}");
    config::load_gains(&out.join("gains.toml")).expect("the gains file is whole");
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert!(
        history.starts_with(
            "cycle,evaluations,best_cost,mean_cost,feasible_fraction,best_violation\n"
        )
    );
    assert!(
        history.lines().skip(1).all(|l| l.contains(",0,")),
        "no feasible source: {history}"
    );
}

#[test]
fn bad_design_keys_exit_2_naming_key_value_and_rule() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    for (text, args, words) in [
        (
            "[tune.objective]\nfoo = 1.0\n",
            vec![],
            vec!["tune.objective.foo", "weighted_rms_accel_m_s2"],
        ),
        (
            "[tune.objective]\nrms_valve_v = 1.0\n[tune.weights]\nbody_disp = 1.0\n",
            vec![],
            vec!["tune.objective", "tune.weights", "both"],
        ),
        (
            "[tune.constraints]\npeak_susp_defl_m = \"8 cm\"\n",
            vec![],
            vec!["tune.constraints.peak_susp_defl_m", "number"],
        ),
        (
            "[tune.bounds]\nkp = { lo = 0.0, hi = 1.0, scale = \"log\" }\n",
            vec![],
            vec!["tune.bounds.kp.lo", "> 0"],
        ),
        (
            "[tune.bounds]\nkp = { lo = 1.0, hi = 2.0, scale = \"ln\" }\n",
            vec![],
            vec!["tune.bounds.kp.scale", "\"log\""],
        ),
        (
            "[tune.bounds]\nkp = { lo = 1.0 }\n",
            vec![],
            vec!["tune.bounds.kp.hi", "missing"],
        ),
        (
            "[tune]\nrobust = { draws = 3, aggregate = \"median\" }\n",
            vec![],
            vec!["tune.robust.aggregate", "\"worst\""],
        ),
        (
            "[tune]\nrobust = { spread = 2.0 }\n",
            vec![],
            vec!["tune.robust.spread", "2"],
        ),
        (
            "[tune]\nmodification_rate = 0\n",
            vec![],
            vec!["tune.modification_rate", "(0, 1]"],
        ),
        (
            "[tune.objective]\ncrest_factor = 1.0\n",
            vec![],
            vec!["tune.objective.crest_factor", "direction"],
        ),
        (
            "",
            vec!["--robust", "-1"],
            vec!["tune.robust.draws", "--robust"],
        ),
        (
            "",
            vec!["--pareto", "weighted_rms_accel_m_s2"],
            vec!["tune.pareto.objectives", "2 or 3"],
        ),
        (
            "",
            vec!["--pareto", "weighted_rms_accel_m_s2,nope"],
            vec!["tune.pareto.objectives", "rms_tire_load_ratio"],
        ),
    ] {
        std::fs::write(&file, text).unwrap();
        let out = dir.path().join("out");
        let r = susp()
            .arg("tune")
            .args(&args)
            .arg("--config")
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{text} {args:?}: {stderr}");
        for w in &words {
            assert!(stderr.contains(w), "{text} {args:?}: `{w}` not in {stderr}");
        }
        assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none());
    }
}

#[test]
fn the_design_case_file_reads_as_the_tuning_page_describes_it() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/design-1khz.toml");
    let c = config::load(Some(&path), &[]).unwrap();
    assert_eq!(c.timing.ts_s, 1e-3);
    let d = &c.tune.design;
    let keys = |v: &[(&susp::metrics::MetricInfo, f64)]| -> Vec<&str> {
        v.iter().map(|(i, _)| i.key).collect()
    };
    assert_eq!(
        keys(&d.objective),
        ["rms_tire_load_ratio", "weighted_rms_accel_m_s2"]
    );
    assert_eq!(
        keys(&d.constraints),
        [
            "peak_susp_defl_m",
            "tire_liftoff_fraction",
            "valve_saturation_fraction"
        ]
    );
    assert_eq!(d.robust.spread, 0.2);
    assert!(d.robust.draws > 0);
    // the force loop (kp, ki, kd) is searched in log10
    assert_eq!(&d.scales[5..], &[Scale::Log; 3]);
    assert!(c.tune.bounds[5].0 <= 1e-4 && c.tune.bounds[5].1 >= 1e-2);
}

/// A design problem's ABC defaults (`DESIGN_ABC`) fill only the keys the file leaves out, and
/// the paper's cost and a front keep the paper's ABC settings.
#[test]
fn a_design_problem_starts_from_the_measured_abc_settings() {
    use susp::tune::optimizer::SearchSettings;
    use susp::tune::settings::DESIGN_ABC;
    let read = |text: &str| {
        let c = config::from_str(text).unwrap();
        let search = SearchSettings::of(&c.tune);
        (c.tune.abc.colony_size, c.tune.abc.cycles, search.neighbour)
    };
    let paper = (100, 20, Neighbour::OneDimension);
    let design = (
        DESIGN_ABC.colony_size,
        DESIGN_ABC.cycles,
        Neighbour::ModificationRate(DESIGN_ABC.modification_rate),
    );
    assert_eq!(design, (40, 50, Neighbour::ModificationRate(0.8)));
    assert_eq!(read(""), paper);
    assert_eq!(read("[tune.weights]\nvalve = 1.0\n"), paper);
    assert_eq!(
        read("[tune.objective]\nweighted_rms_accel_m_s2 = 1.0\n"),
        design
    );
    assert_eq!(
        read("[tune.constraints]\npeak_susp_defl_m = 0.08\n"),
        design
    );
    // each key the file gives is kept
    assert_eq!(
        read(
            "[tune]\ncolony = 60\nmodification_rate = 0.5\n[tune.objective]\nrms_tire_load_ratio = 1.0\n"
        ),
        (60, 50, Neighbour::ModificationRate(0.5))
    );
    assert_eq!(
        read("[tune]\ncycles = 7\n[tune.objective]\nrms_tire_load_ratio = 1.0\n"),
        (40, 7, Neighbour::ModificationRate(0.8))
    );
    // the front's multi-objective ABC keeps the paper's
    assert_eq!(
        read(
            "[tune.pareto]\nobjectives = [\"weighted_rms_accel_m_s2\", \"rms_tire_load_ratio\"]\n"
        ),
        paper
    );
    // DE and CMA-ES without a budget get what the design ABC's bees cost
    let c = config::from_str(
        "[tune]\noptimizer = \"de\"\n[tune.objective]\nrms_tire_load_ratio = 1.0\n",
    )
    .unwrap();
    assert_eq!(SearchSettings::of(&c.tune).budget(), Some(20 + 50 * 40));
}

fn pareto_in(dir: &std::path::Path, threads: &str) -> std::process::Output {
    let file = dir.join("small.toml");
    std::fs::write(&file, SMALL.replace("AGG", "mean")).unwrap();
    susp()
        .args([
            "tune",
            "--cycles",
            "2",
            "--colony",
            "8",
            "--seed",
            "3",
            "--threads",
            threads,
        ])
        .args([
            "--pareto",
            "weighted_rms_accel_m_s2,rms_tire_load_ratio",
            "--config",
        ])
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap()
}

#[test]
fn the_front_is_written_the_same_on_one_and_two_threads_and_its_points_run() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (ra, rb) = (pareto_in(a.path(), "1"), pareto_in(b.path(), "2"));
    for r in [&ra, &rb] {
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    for name in ["pareto.csv", "history.csv", "pareto/point-1.toml"] {
        let (x, y) = (
            std::fs::read(a.path().join("out").join(name)).unwrap(),
            std::fs::read(b.path().join("out").join(name)).unwrap(),
        );
        assert_eq!(x, y, "{name} differs between 1 and 2 threads");
    }
    let out = a.path().join("out");
    let png = std::fs::read(out.join("pareto.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let csv = std::fs::read_to_string(out.join("pareto.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("point,c,gamma,mu,k1,k2,kp,ki,kd,weighted_rms_accel_m_s2_normalized,weighted_rms_accel_m_s2@bump,"), "{header}");
    assert!(
        header.ends_with("valve_saturation_fraction@bump_worst,feasible"),
        "{header}"
    );
    // every row is feasible and no row dominates another
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            assert!(l.ends_with(",true"), "{l}");
            let f: Vec<&str> = l.split(',').collect();
            vec![f[9].parse().unwrap(), f[11].parse().unwrap()]
        })
        .collect();
    assert!(!rows.is_empty());
    for p in &rows {
        for q in &rows {
            assert!(!pareto_dominates(p, q), "{p:?} dominates {q:?}");
        }
    }
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert!(history.starts_with("cycle,evaluations,front_points,hypervolume,feasible_fraction\n"));
    // a point's gains file runs, and its normalized objective is what the problem gives
    let point = out.join("pareto/point-1.toml");
    let gains = config::load_gains(&point).unwrap();
    let config = small("mean");
    let problem = config.design_problem(&Gains::paper()).unwrap();
    let a1 = problem.assess(ControllerKind::Fstsmc, &gains);
    assert_eq!(a1.objectives[0], rows[0][0]);
    let sim = susp()
        .args([
            "simulate",
            "--road",
            "bump",
            "--duration",
            "0.3",
            "--ts",
            "1e-3",
            "--json",
            "--gains",
        ])
        .arg(&point)
        .arg("--out")
        .arg(a.path().join("sim"))
        .output()
        .unwrap();
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    let stdout = String::from_utf8_lossy(&ra.stdout);
    assert!(
        stdout.contains("front points") && stdout.contains("knee: point"),
        "{stdout}"
    );
}

/// The JSON `h2_limit` of a tiny `susp tune --pareto OBJECTIVES --road ROAD` run (4 s road).
fn pareto_limit(objectives: &str, road: &str) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let out = susp()
        .args(["tune", "--cycles", "1", "--colony", "4", "--seed", "1"])
        .args(["--road", road, "--duration", "4", "--json"])
        .args(["--pareto", objectives, "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    doc["h2_limit"].clone()
}

#[test]
fn the_pareto_figure_draws_the_h2_limit_only_for_acceleration_against_tyre_load_on_the_random_road()
{
    // tyre load on x, acceleration on y, both over the simulated passive's
    let limit = pareto_limit("rms_tire_load_ratio,rms_body_accel_m_s2", "random");
    let points: Vec<(f64, f64)> = limit
        .as_array()
        .expect("a limit curve")
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    assert!(points.len() >= 2, "{points:?}");
    for &(tyre, accel) in &points {
        // at passive's tyre load and travel or more, the limit is well below passive's
        // acceleration (about 13 % below at passive's tyre load; the band cut is a few %)
        assert!(tyre > 0.9 && accel < 0.9, "({tyre}, {accel})");
    }
    for w in points.windows(2) {
        assert!(w[1].0 >= w[0].0 && w[1].1 <= w[0].1 * (1.0 + 1e-9), "{w:?}");
    }
    // another objective, or another road: nothing drawn
    assert!(pareto_limit("weighted_rms_accel_m_s2,rms_tire_load_ratio", "random").is_null());
    assert!(pareto_limit("rms_body_accel_m_s2,rms_tire_load_ratio", "bump").is_null());
}

/// The design problem of [`SMALL`] without its front: one objective, robust, constrained.
fn small_single() -> String {
    SMALL.replace("AGG", "worst").replace(
        "[tune.pareto]\nobjectives = [\"weighted_rms_accel_m_s2\", \"rms_tire_load_ratio\"]\n",
        "",
    )
}

/// The number after `"key": ` at the start of a line indented by `indent` in `text`, parsed
/// exactly (serde_json's default parser may be an ulp off).
fn json_number(text: &str, indent: usize, key: &str) -> f64 {
    let needle = format!("\n{}\"{key}\": ", " ".repeat(indent));
    let start = text
        .find(&needle)
        .unwrap_or_else(|| panic!("{key} in {text}"))
        + needle.len();
    let end = start + text[start..].find([',', '\n']).unwrap();
    text[start..end].parse().unwrap()
}

#[test]
fn the_library_tune_writes_what_the_cli_writes() {
    use susp::io::report::metrics_table;
    use susp::io::report::tune::{gains_toml, history_csv};
    let text = small_single();
    let dir = tempfile::tempdir().unwrap();
    let cfg_path = dir.path().join("design.toml");
    std::fs::write(&cfg_path, &text).unwrap();
    let cli = |out: &str, json: bool| {
        let mut cmd = susp();
        cmd.args(["tune", "--cycles", "2", "--colony", "10", "--config"])
            .arg(&cfg_path)
            .arg("--out")
            .arg(dir.path().join(out));
        if json {
            cmd.arg("--json");
        }
        let run = cmd.output().unwrap();
        // feasible or not (exit 0 or 1), the files are written
        assert!(
            matches!(run.status.code(), Some(0 | 1)),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        String::from_utf8(run.stdout).unwrap()
    };
    let (plain, json) = (cli("text", false), cli("json", true));

    let mut config = config::from_str(&text).unwrap();
    config.tune.abc.cycles = 2;
    config.tune.abc.colony_size = 10;
    // scalar here, lanes in the CLI: the same bits
    let tuning = config.tuning(&config.gains, None).unwrap();
    let tuned = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| tuning.run(&AtomicBool::new(false), &mut |_| {}))
        .unwrap();
    let seed = config.tune.abc.seed;
    let out = dir.path().join("text");
    assert_eq!(
        std::fs::read_to_string(out.join("gains.toml")).unwrap(),
        gains_toml(
            &tuned.best,
            &tuned.best_force_loop,
            &tuned.search,
            &config.tune.roads,
            seed,
        )
    );
    assert_eq!(
        std::fs::read_to_string(out.join("history.csv")).unwrap(),
        history_csv(&tuned.search.history)
    );
    assert!(
        plain.contains(&susp::io::report::tune::summary_text(&tuned.summary)),
        "{plain}"
    );
    let mut table = vec![("passive", &tuned.passive_metrics)];
    if let Some(m) = &tuned.paper_metrics {
        table.push(("paper", m));
    }
    table.push(("tuned", &tuned.tuned_metrics));
    assert!(plain.contains(&metrics_table(&table)), "{plain}");

    let bits = |v: f64| v.to_bits();
    for (key, want) in [
        ("best_cost", tuned.search.best_cost),
        ("best_violation", tuned.search.best_violation),
        ("passive_cost", tuned.passive.cost),
        ("paper_cost", tuned.paper.cost),
    ] {
        assert_eq!(bits(json_number(&json, 2, key)), bits(want), "{key}");
    }
    let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(doc["feasible"], serde_json::json!(tuned.is_feasible()));
    assert_eq!(doc["plants"], serde_json::json!(3));
    let tuned_block = &json[json.find("\n    \"tuned\": {").unwrap()..];
    for (info, v) in tuned.tuned_metrics.values() {
        assert_eq!(
            bits(json_number(tuned_block, 6, info.key)),
            bits(v),
            "{}",
            info.key
        );
    }
    // The design keys were used: not the paper's cost of the same gains.
    let paper_cost = config
        .suspension_cost(&config.gains)
        .unwrap()
        .of_gains(&tuned.best);
    assert_ne!(paper_cost, tuned.search.best_cost);
}

#[test]
fn the_library_tune_refuses_a_front() {
    let config = small("mean");
    let tuning = config.tuning(&config.gains, None).unwrap();
    let e = tuning
        .run(&AtomicBool::new(false), &mut |_| {})
        .unwrap_err();
    assert!(e.is_input(), "{e}");
    assert!(e.to_string().contains("susp tune --pareto"), "{e}");
}

/// [`SMALL`] on two roads (so the early abandon has a road to skip), with `extra` appended.
fn two_roads(extra: &str) -> config::Config {
    let text = SMALL
        .replace("AGG", "mean")
        .replace("[tune]\n", "[tune]\nroads = [\"bump\", \"random\"]\n");
    config::from_str(&format!("{text}{extra}")).unwrap()
}

#[test]
fn an_abandoned_design_candidate_is_one_that_loses_to_its_rival() {
    // Problem::evaluate_phase's contract: with rivals, a result that differs from the full
    // evaluation belongs to a point whose full evaluation does not beat its rival, and does
    // not beat it either
    let problem = two_roads("")
        .design_problem(&Gains::paper())
        .unwrap()
        .with_lanes(Some(Isa::detect()));
    let n = 16;
    let xs = points(&problem, n);
    let mut full = vec![Evaluation::DIVERGED; n];
    problem.evaluate_phase(&xs, None, &mut full);
    // every point against the best of them (by Deb's rules), and against its neighbour
    let best = *full
        .iter()
        .reduce(|a, b| if b.is_better_than(a) { b } else { a })
        .unwrap();
    let neighbours: Vec<Evaluation> = (0..n).map(|k| full[(k + 1) % n]).collect();
    let mut abandoned = 0;
    for rivals in [vec![best; n], neighbours] {
        let mut out = vec![Evaluation::feasible(-1.0); n];
        problem.evaluate_phase(&xs, Some(&rivals), &mut out);
        let mut off = vec![Evaluation::feasible(-1.0); n];
        let full_problem = problem.clone().with_abandon(false);
        full_problem.evaluate_phase(&xs, Some(&rivals), &mut off);
        assert_eq!(off, full, "with_abandon(false) evaluates in full");
        for k in 0..n {
            if out[k] != full[k] {
                abandoned += 1;
                assert!(!full[k].is_better_than(&rivals[k]), "point {k}");
                assert!(!out[k].is_better_than(&rivals[k]), "point {k}");
                assert!(
                    out[k].violation <= full[k].violation,
                    "point {k}: a lower bound"
                );
            }
        }
    }
    assert!(
        abandoned > 0,
        "no point was abandoned: the test proves nothing"
    );
}

#[test]
fn the_design_search_chooses_the_same_with_and_without_the_early_abandon() {
    // the ABC's best, history and evaluations (scouts fly at limit 2, so the trial counters
    // count too), abandoned and in full, scalar and on every lane width, on 1 and 2 threads:
    // a design problem (objectives, constraints, draws) and the paper's cost on two roads
    let design = two_roads("");
    let paper = config::from_str(
        "[sim]\nduration = 0.4\n[tune]\nroads = [\"bump\", \"two-bumps\"]\nrobust = { draws = 1, spread = 0.2 }\n",
    )
    .unwrap();
    let settings = AbcSettings {
        colony_size: 10,
        cycles: 3,
        limit: Some(2),
        seed: 5,
    };
    for (name, config) in [("design", design), ("paper", paper)] {
        let base = config.design_problem(&Gains::paper()).unwrap();
        let run = |lanes: Option<Isa>, abandon: bool, threads: usize| {
            let problem = base.clone().with_lanes(lanes).with_abandon(abandon);
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let result = pool.install(|| {
                abc::minimize_with(
                    &problem,
                    problem.space().bounds(),
                    &settings,
                    Neighbour::ModificationRate(0.8),
                    &AtomicBool::new(false),
                    &mut |_| {},
                )
                .unwrap()
            });
            format!("{result:?}")
        };
        let reference = run(None, false, 1);
        let lanes = std::iter::once(None).chain(Isa::available().into_iter().map(Some));
        for isa in lanes {
            for threads in [1, 2] {
                assert_eq!(
                    run(isa, true, threads),
                    reference,
                    "{name}: {isa:?} on {threads} threads"
                );
            }
        }
    }
}
