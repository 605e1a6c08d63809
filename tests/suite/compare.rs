//! Tests: `susp compare` and the robustness sweep (`susp::robust`).

use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;

use susp::config;
use susp::control::{ControllerKind, Gains};
use susp::io::report::compare::LIMIT_COLUMNS;
use susp::metrics::{self, METRICS, Metrics};
use susp::road::RoadKind;
use susp::robust::{Draw, RoadScenarios, draws, percentile, robustness, run_perturbed};

const ROADS: [&str; 3] = ["bump", "two-bumps", "random"];
const CONTROLLERS: [&str; 6] = ["passive", "pid", "smc", "stsmc", "fstsmc", "lqr"];

fn metric_keys() -> Vec<&'static str> {
    metrics::keys().collect()
}

fn susp() -> Command {
    Command::cargo_bin("susp").unwrap()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn compare_writes_every_road_and_controller_with_every_metric() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    susp()
        .args(["compare", "--duration", "0.6", "--threads", "2", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("## bump road"))
        .stdout(predicate::str::contains(
            "| metric | unit | passive | pid | smc | stsmc | fstsmc | lqr |",
        ));

    let csv = read(&out.join("compare.csv"));
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut expected = vec!["road", "controller"];
    expected.extend(metric_keys());
    expected.extend(LIMIT_COLUMNS);
    assert_eq!(header, expected);
    let n_metrics = METRICS.len();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), ROADS.len() * CONTROLLERS.len());
    for road in ROADS {
        for controller in CONTROLLERS {
            let row = rows
                .iter()
                .find(|r| r[0] == road && r[1] == controller)
                .unwrap_or_else(|| panic!("no row for {road} x {controller}"));
            assert_eq!(row.len(), header.len());
            // the H2 limit columns: filled on the random road only (0.6 s is far from
            // stationary, so only their presence is checked here)
            for cell in &row[2 + n_metrics..] {
                assert_eq!(
                    cell.is_empty(),
                    road != "random",
                    "{road}/{controller}: `{cell}`"
                );
            }
            for (cell, key) in row[2..2 + n_metrics].iter().zip(&header[2..]) {
                let v: f64 = cell
                    .parse()
                    .unwrap_or_else(|_| panic!("{road}/{controller}/{key} = `{cell}`"));
                assert!(v.is_finite() && v >= 0.0, "{road}/{controller}/{key} = {v}");
            }
        }
    }
    let md = read(&out.join("compare.md"));
    for road in ROADS {
        assert!(md.contains(&format!("## {road} road")), "{road} table");
        assert!(out.join(format!("compare-{road}.png")).is_file());
    }
    assert!(md.contains("## Legend") && md.contains("`vdv_m_s175` [m/s^1.75]"));
    assert!(md.contains("| distance_to_h2_limit | % |") && md.contains("H2 limit: distance"));
    assert!(out.join("compare-bars.png").is_file());
    assert!(
        !out.join("robust.csv").exists(),
        "no sweep without --uncertainty"
    );
}

#[test]
fn uncertainty_writes_robust_csv_and_json_has_every_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let assert = susp()
        .args([
            "compare",
            "--duration",
            "0.5",
            "--roads",
            "bump",
            "--controllers",
            "fstsmc,pid",
            "--uncertainty",
            "4",
            "--json",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let doc: serde_json::Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    assert_eq!(
        doc["controllers"],
        serde_json::json!(["passive", "fstsmc", "pid"])
    );
    assert_eq!(doc["runs"].as_array().unwrap().len(), 3);
    assert_eq!(doc["robustness"]["draws"], 4);
    assert_eq!(doc["robustness"]["results"].as_array().unwrap().len(), 3);

    let csv = read(&out.join("robust.csv"));
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..4],
        ["road", "controller", "runs", "finite_fraction"]
    );
    assert_eq!(header.len(), 4 + 3 * metric_keys().len());
    assert!(header.contains(&"crest_factor_p95"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3);
    for row in &rows {
        assert_eq!(row[0], "bump");
        assert_eq!(row[2], "4");
        assert_eq!(
            row[3], "1",
            "every run of a ±20% plant on a short bump stays finite"
        );
        for cell in &row[4..] {
            let v: f64 = cell.parse().unwrap();
            assert!(v.is_finite());
        }
    }
    assert!(read(&out.join("compare.md")).contains("## Robustness to plant uncertainty"));
}

#[test]
fn a_divergence_is_marked_and_fails_at_the_end() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("tight.toml");
    // The bump is 5 cm high: a 1 mm bound on the displacements stops every run.
    std::fs::write(&cfg, "[sim]\nmax_displacement = 0.001\n").unwrap();
    let out = dir.path().join("out");
    susp()
        .args([
            "compare",
            "--duration",
            "0.6",
            "--roads",
            "bump",
            "--controllers",
            "smc",
            "--config",
        ])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "smc on the bump road: the run diverged",
        ))
        .stderr(predicate::str::contains("at t = "))
        .stdout(predicate::str::contains("diverged at t = "));
    let csv = read(&out.join("compare.csv"));
    assert!(csv.lines().any(|l| l
        == format!(
            "bump,smc{}",
            ",".repeat(METRICS.len() + LIMIT_COLUMNS.len())
        )));
    assert!(
        out.join("compare-bump.png").is_file(),
        "figures still written"
    );
}

#[test]
fn bad_output_folder_and_bad_spread_exit_2_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    susp()
        .args(["compare", "--out"])
        .arg(file.join("sub"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot be created or written"));
    susp()
        .args(["compare", "--uncertainty", "3", "--spread", "1.5", "--out"])
        .arg(dir.path().join("o"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--spread"));
    assert!(!dir.path().join("o").exists());
}

#[test]
fn draws_follow_the_seed_and_stay_within_the_spread() {
    let a = draws(42, 200, 0.2).unwrap();
    let b = draws(42, 200, 0.2).unwrap();
    let bits =
        |d: &[Draw]| -> Vec<u64> { d.iter().flat_map(|x| x.factors.map(f64::to_bits)).collect() };
    assert_eq!(bits(&a), bits(&b), "same seed, same draws");
    assert_ne!(
        bits(&a),
        bits(&draws(43, 200, 0.2).unwrap()),
        "other seed, other draws"
    );
    // a longer sweep starts with the same plants
    assert_eq!(bits(&a[..50]), bits(&draws(42, 50, 0.2).unwrap()));
    let nominal = config::from_str("").unwrap();
    for spread in [0.05, 0.2, 0.5] {
        for d in draws(7, 300, spread).unwrap() {
            let (v, act) = d.apply(&nominal.vehicle, &nominal.actuator);
            let pairs = [
                (v.sprung_mass_kg, nominal.vehicle.sprung_mass_kg),
                (v.spring_n_m, nominal.vehicle.spring_n_m),
                (v.damping_n_s_m, nominal.vehicle.damping_n_s_m),
                (v.tyre_n_m, nominal.vehicle.tyre_n_m),
                (act.sigma, nominal.actuator.sigma),
                (act.beta_1_s, nominal.actuator.beta_1_s),
                (act.gamma_s, nominal.actuator.gamma_s),
            ];
            for (x, x0) in pairs {
                let rel = x / x0 - 1.0;
                assert!(rel.abs() <= spread * (1.0 + 1e-12), "{x} vs {x0}: {rel}");
            }
            // the parameters not drawn stay nominal
            assert_eq!(v.unsprung_mass_kg, nominal.vehicle.unsprung_mass_kg);
            assert_eq!(act.supply_pressure_pa, nominal.actuator.supply_pressure_pa);
        }
    }
}

fn metric_bits(m: &Option<Metrics>) -> Option<Vec<u64>> {
    m.map(|m| m.values().map(|(_, v)| v.to_bits()).collect())
}

#[test]
fn robustness_is_identical_on_one_and_two_threads() {
    let config = config::from_str("[sim]\nduration = 0.6\n").unwrap();
    let roads: Vec<RoadScenarios> = [RoadKind::Bump, RoadKind::Random]
        .into_iter()
        .map(|r| config.road_scenarios(r).unwrap())
        .collect();
    let controllers: Vec<(ControllerKind, Gains)> = [
        ControllerKind::Passive,
        ControllerKind::Smc,
        ControllerKind::Fstsmc,
    ]
    .into_iter()
    .map(|k| (k, config.gains))
    .collect();
    let d = draws(5, 4, 0.2).unwrap();
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                robustness(
                    &config.controller_design(),
                    &roads,
                    &controllers,
                    &d,
                    &Default::default(),
                )
            })
            .expect("never stopped")
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one.len(), roads.len() * controllers.len());
    for (a, b) in one.iter().zip(&two) {
        assert_eq!((a.road, a.kind), (b.road, b.kind));
        assert_eq!(a.runs.len(), d.len());
        let a_bits: Vec<_> = a.runs.iter().map(metric_bits).collect();
        let b_bits: Vec<_> = b.runs.iter().map(metric_bits).collect();
        assert_eq!(a_bits, b_bits, "{} on {}", a.kind, a.road);
        // different plants give different results
        assert_ne!(a_bits[0], a_bits[1]);
    }
    assert_eq!(one[0].road, RoadKind::Bump);
    assert_eq!(one[0].kind, ControllerKind::Passive);
}

#[test]
fn the_nominal_draw_is_the_nominal_run_and_the_controller_keeps_the_nominal_mass() {
    let config = config::from_str("[sim]\nduration = 0.8\n").unwrap();
    let road = config.road_scenarios(RoadKind::Bump).unwrap();
    let gains = config.gains;
    for kind in [ControllerKind::Passive, ControllerKind::Fstsmc] {
        let scenario = road.for_controller(kind);
        let nominal = susp::scenario::run(
            scenario,
            &mut config.controller(kind, &gains),
            &mut susp::sim::Nothing,
        )
        .unwrap();
        let drawn = run_perturbed(
            &config.controller_design(),
            scenario,
            kind,
            &gains,
            &Draw::nominal(),
        )
        .unwrap();
        assert_eq!(metric_bits(&Some(nominal)), metric_bits(&Some(drawn)));
    }
    // A heavier body: the perturbed run keeps Fd = Ms_nominal uc, while a config with the heavier
    // Ms gives its controller the heavier mass too; the plants are the same, so only the active
    // controller can tell them apart.
    let mut heavier = Draw::nominal();
    heavier.factors[0] = 1.15;
    let heavy_config = config::from_str(&format!(
        "[sim]\nduration = 0.8\n[vehicle]\nms = {}\n",
        290.0 * 1.15
    ))
    .unwrap();
    for (kind, same) in [
        (ControllerKind::Passive, true),
        (ControllerKind::Fstsmc, false),
    ] {
        let unaware = run_perturbed(
            &config.controller_design(),
            road.for_controller(kind),
            kind,
            &gains,
            &heavier,
        )
        .unwrap();
        // the heavy config's own scenario (its plant has the heavier body) on the same road
        let aware = susp::scenario::run(
            &heavy_config.scenario_on(RoadKind::Bump, road.active.road.clone(), kind),
            &mut heavy_config.controller(kind, &gains),
            &mut susp::sim::Nothing,
        )
        .unwrap();
        assert_eq!(
            metric_bits(&Some(unaware)) == metric_bits(&Some(aware)),
            same,
            "{kind}"
        );
    }
}

#[test]
fn percentiles_interpolate_between_order_statistics() {
    // Sorted 2, 3, 5, 7, 11, 13 (n = 6): h = 5 p.
    let v = [13.0, 2.0, 7.0, 3.0, 11.0, 5.0];
    assert_eq!(percentile(&v, 0.5), 6.0); // h = 2.5: 5 + 0.5 (7 - 5)
    assert!((percentile(&v, 0.05) - 2.25).abs() < 1e-12); // h = 0.25: 2 + 0.25 (3 - 2)
    assert!((percentile(&v, 0.95) - 12.5).abs() < 1e-12); // h = 4.75: 11 + 0.75 (13 - 11)
    assert_eq!(percentile(&v, 0.0), 2.0);
    assert_eq!(percentile(&v, 1.0), 13.0);
}
