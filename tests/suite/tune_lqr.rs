//! Tests: `susp tune --controller lqr` on the force actuators (its two weights and its force
//! loop's gains), causal and with road preview (`[preview]`: the preview LQR's weights), in the
//! lanes and scalar, and its gains file rerun by `susp simulate`.

use std::sync::atomic::AtomicBool;

use susp::batch::Isa;
use susp::config::{self, Config};
use susp::control::{ControllerKind, Gains};
use susp::metrics::Metrics;
use susp::road::RoadKind;

/// The lqr tune's design problem: weighted RMS acceleration on the random road with the RMS
/// dynamic tyre load at most 0.19 (passive's is 0.1889 on this record, the default weights'
/// 0.1877: lqr's default is the H2 front's point at passive's RMS tyre load), on the ideal
/// actuator at Ts = dt = 1 ms, 20 s, an ABC of colony 20 and 10 cycles (210 evaluations);
/// `extra` adds sections.
const IDEAL_LQR: &str = "[actuator]\nkind = \"ideal\"\n[controller]\nkind = \"lqr\"\n\
    [road]\nkind = \"random\"\n[sim]\ndt = 1e-3\nts = 1e-3\nduration = 20\n\
    [tune]\ncolony = 20\ncycles = 10\n[tune.objective]\nweighted_rms_accel_m_s2 = 1\n\
    [tune.constraints]\nrms_tire_load_ratio = 0.19\n";

fn lqr_config(extra: &str) -> Config {
    config::from_str(&format!("{IDEAL_LQR}{extra}")).unwrap()
}

fn bits(m: &Metrics) -> Vec<u64> {
    m.values().map(|(_, v)| v.to_bits()).collect()
}

fn run_tune(config: &Config, lanes: Option<Isa>) -> susp::tune::run::Tuned {
    config
        .tuning(&config.gains, lanes)
        .unwrap()
        .run(&AtomicBool::new(false), &mut |_| {})
        .unwrap()
}

#[test]
fn lqrs_vector_is_its_weights_then_the_loops_gains_as_fstsmcs() {
    for (extra, expected) in [
        ("", &["lqr_rho_tyre", "lqr_rho_defl"][..]),
        (
            "[actuator]\nkind = \"hydraulic\"\n",
            &["lqr_rho_tyre", "lqr_rho_defl", "kp", "ki", "kd"][..],
        ),
        (
            "[actuator]\nkind = \"hydraulic\"\n[force_loop]\nkind = \"flow\"\n",
            &["lqr_rho_tyre", "lqr_rho_defl", "k_f"][..],
        ),
        (
            "[actuator]\nkind = \"hydraulic\"\n[force_loop]\nkind = \"backstepping\"\n",
            &["lqr_rho_tyre", "lqr_rho_defl", "k_f", "k_v", "k_c"][..],
        ),
    ] {
        // the later [actuator] wins over the base's: rebuild the text without the base's
        let text = format!("{IDEAL_LQR}{extra}").replacen("[actuator]\nkind = \"ideal\"\n", "", 1);
        let text = if extra.is_empty() {
            format!("[actuator]\nkind = \"ideal\"\n{text}")
        } else {
            text
        };
        let config = config::from_str(&text).unwrap();
        let problem = config.design_problem(&config.gains).unwrap();
        assert_eq!(problem.controller(), ControllerKind::Lqr);
        assert_eq!(problem.names(), expected, "{extra}");
        // the default weights lie strictly inside their log10 boxes, [d / 100, 100 d]
        let b = problem.space().bounds();
        let d = Gains::paper();
        for (j, w) in [d.lqr_rho_tyre, d.lqr_rho_defl].into_iter().enumerate() {
            assert_eq!(b.lo[j], (w / 100.0).log10());
            assert_eq!(b.hi[j], (w * 100.0).log10());
        }
        // and fstsmc's loop part has the same boxes
        let fstsmc = config::from_str(&text.replace("kind = \"lqr\"", "kind = \"fstsmc\""))
            .unwrap()
            .design_problem(&config.gains)
            .unwrap();
        let f = fstsmc.space().bounds();
        let n = expected.len() - 2;
        assert_eq!(b.lo[2..], f.lo[f.lo.len() - n..], "{extra}");
        assert_eq!(b.hi[2..], f.hi[f.hi.len() - n..], "{extra}");
    }
    // [tune.bounds] moves the weights' boxes
    let config = lqr_config("[tune.bounds]\nlqr_rho_tyre = { lo = 1, hi = 10, scale = \"log\" }\n");
    let b = config
        .design_problem(&config.gains)
        .unwrap()
        .space()
        .bounds()
        .clone();
    assert_eq!((b.lo[0], b.hi[0]), (0.0, 1.0));
}

#[test]
fn a_tune_of_lqr_beats_its_default_weights_and_reruns_to_the_bit_in_every_lane_width() {
    let config = lqr_config("");
    let tuned = run_tune(&config, None);
    eprintln!(
        "tuned rho_tyre {} rho_defl {}: cost {} (violation {}) against the default weights' {} (violation {})",
        tuned.best.lqr_rho_tyre,
        tuned.best.lqr_rho_defl,
        tuned.tuned.cost,
        tuned.tuned.violation,
        tuned.paper.cost,
        tuned.paper.violation
    );
    // the default weights meet the bound, so the tuned ones do and cost no more
    assert_eq!(tuned.paper.violation, 0.0);
    assert!(tuned.is_feasible());
    assert!(
        tuned.tuned.cost <= tuned.paper.cost,
        "tuned {} against the default weights' {}",
        tuned.tuned.cost,
        tuned.paper.cost
    );
    assert_eq!(tuned.search.best_cost, tuned.tuned.cost);
    // only the two weights moved
    let expected = Gains {
        lqr_rho_tyre: tuned.best.lqr_rho_tyre,
        lqr_rho_defl: tuned.best.lqr_rho_defl,
        ..config.gains
    };
    assert_eq!(tuned.best, expected);
    assert_ne!(
        (tuned.best.lqr_rho_tyre, tuned.best.lqr_rho_defl),
        (Gains::paper().lqr_rho_tyre, Gains::paper().lqr_rho_defl)
    );
    // the tuned weights' plain run is the tune's nominal run, to the bit
    let scenario = config
        .scenario(RoadKind::Random, ControllerKind::Lqr)
        .unwrap();
    let direct = susp::scenario::run(
        &scenario,
        &mut config.controller(ControllerKind::Lqr, &tuned.best),
        &mut susp::sim::Nothing,
    )
    .unwrap();
    assert_eq!(bits(&direct), bits(&tuned.tuned_metrics));
    // every instruction set on 1 and 2 threads gives the scalar tune's bits
    for isa in Isa::available() {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let again = pool.install(|| run_tune(&config, Some(isa)));
            assert_eq!(
                again.search.best_cost.to_bits(),
                tuned.search.best_cost.to_bits(),
                "{isa:?} on {threads}"
            );
            assert_eq!(again.best, tuned.best, "{isa:?} on {threads}");
            assert_eq!(
                again.search.history.len(),
                tuned.search.history.len(),
                "{isa:?}"
            );
            for (a, b) in again.search.history.iter().zip(&tuned.search.history) {
                assert_eq!(a.best_cost.to_bits(), b.best_cost.to_bits(), "{isa:?}");
                assert_eq!(a.mean_cost.to_bits(), b.mean_cost.to_bits(), "{isa:?}");
            }
        }
    }
}

#[test]
fn the_preview_lqrs_tune_costs_less_than_the_causal_tune_and_runs_in_the_lanes() {
    let causal = run_tune(&lqr_config(""), Some(Isa::detect()));
    let config = lqr_config("[preview]\ntime_s = 0.1\n");
    let preview = run_tune(&config, Some(Isa::detect()));
    eprintln!(
        "causal: rho_tyre {} rho_defl {} cost {}; preview 0.1 s: rho_tyre {} rho_defl {} cost {} (default weights {})",
        causal.best.lqr_rho_tyre,
        causal.best.lqr_rho_defl,
        causal.tuned.cost,
        preview.best.lqr_rho_tyre,
        preview.best.lqr_rho_defl,
        preview.tuned.cost,
        preview.paper.cost
    );
    assert!(causal.is_feasible() && preview.is_feasible());
    // the same objective, normalized by the same passive runs
    assert_eq!(
        bits(&causal.passive_metrics),
        bits(&preview.passive_metrics)
    );
    assert!(
        preview.tuned.cost < causal.tuned.cost,
        "preview {} against causal {}",
        preview.tuned.cost,
        causal.tuned.cost
    );
    assert!(preview.tuned.cost <= preview.paper.cost);
    // each candidate's preview gains follow its weights: the tuned weights' plain run (the
    // preview LQR designed afresh from them) is the tune's nominal run, to the bit
    let scenario = config
        .scenario(RoadKind::Random, ControllerKind::Lqr)
        .unwrap();
    let direct = susp::scenario::run(
        &scenario,
        &mut config.controller(ControllerKind::Lqr, &preview.best),
        &mut susp::sim::Nothing,
    )
    .unwrap();
    assert_eq!(bits(&direct), bits(&preview.tuned_metrics));
    // and the scalar tune is the lanes' to the bit
    let scalar = run_tune(&config, None);
    assert_eq!(
        scalar.search.best_cost.to_bits(),
        preview.search.best_cost.to_bits()
    );
    assert_eq!(scalar.best, preview.best);
}

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("susp-suite-tune-lqr-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `susp ARGS` in `dir`: (exit code, stdout, stderr).
fn susp(dir: &std::path::Path, args: &[&str]) -> (i32, String, String) {
    let out = assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn tune_writes_lqr_gains_that_simulate_reruns_to_the_bit_with_and_without_preview() {
    // the hydraulic actuator through the flow loop at the default steps, 0.5 s of the bump
    let hydraulic = "[controller]\nkind = \"lqr\"\n[force_loop]\nkind = \"flow\"\n\
        [sim]\nduration = 0.5\n[tune]\ncolony = 6\ncycles = 1\n[tune.objective]\n\
        weighted_rms_accel_m_s2 = 1\n";
    for (name, text) in [
        ("ideal", IDEAL_LQR.to_string()),
        ("preview", format!("{IDEAL_LQR}[preview]\ntime_s = 0.1\n")),
        ("hydraulic", hydraulic.to_string()),
    ] {
        let d = dir(name);
        std::fs::write(d.join("lqr.toml"), &text).unwrap();
        let (code, stdout, stderr) = susp(
            &d,
            &[
                "tune",
                "--config",
                "lqr.toml",
                "--controller",
                "lqr",
                "--json",
                "--out",
                "out",
            ],
        );
        assert_eq!(code, 0, "{name}: {stdout}\n{stderr}");
        let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let names: Vec<&String> = doc["best_gains"].as_object().unwrap().keys().collect();
        let mut expected = vec!["lqr_rho_defl", "lqr_rho_tyre"];
        if name == "hydraulic" {
            expected.push("k_f");
        }
        let mut names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        names.sort();
        expected.sort();
        assert_eq!(names, expected, "{name}");
        assert_eq!(doc["feasible"], true, "{name}");
        if name != "hydraulic" {
            // the default weights meet the bound: the tuned ones cost no more
            assert!(
                doc["best_cost"].as_f64().unwrap() <= doc["paper_cost"].as_f64().unwrap(),
                "{name}: {stdout}"
            );
        }
        let gains = std::fs::read_to_string(d.join("out/gains.toml")).unwrap();
        assert!(gains.contains("lqr_rho_tyre = "), "{gains}");
        // simulate with the file and the same config gives the tune's metrics
        let (code, sim, stderr) = susp(
            &d,
            &[
                "simulate",
                "--config",
                "lqr.toml",
                "--controller",
                "lqr",
                "--gains",
                "out/gains.toml",
                "--json",
                "--out",
                "sim",
            ],
        );
        assert_eq!(code, 0, "{name}: {sim}\n{stderr}");
        let sim: serde_json::Value = serde_json::from_str(&sim).unwrap();
        assert_eq!(sim["metrics"]["lqr"], doc["metrics"]["tuned"], "{name}");
        // the file says it is lqr's: compare --gains runs lqr with its gains and loop gains
        // (the tune's metrics), fstsmc with the config's (as without the file)
        assert!(gains.contains("controller = \"lqr\""), "{gains}");
        // on the road the tune ran (random on the ideal actuator's config, the bump otherwise)
        let road = if name == "hydraulic" {
            "bump"
        } else {
            "random"
        };
        let compare = |args: &[&str], out: &str| {
            let mut all = vec!["compare", "--config", "lqr.toml", "--roads", road];
            all.extend_from_slice(args);
            all.extend_from_slice(&["--controllers", "fstsmc,lqr", "--json", "--out", out]);
            let (code, stdout, stderr) = susp(&d, &all);
            assert_eq!(code, 0, "{name}: {stderr}");
            let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
            let of = |kind: &str| {
                doc["runs"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|r| r["controller"] == kind)
                    .unwrap()["metrics"]
                    .clone()
            };
            (of("lqr"), of("fstsmc"))
        };
        let (lqr, fstsmc) = compare(&["--gains", "out/gains.toml"], "cmp");
        let (plain_lqr, plain_fstsmc) = compare(&[], "plain");
        assert_eq!(lqr, doc["metrics"]["tuned"], "{name}");
        assert_ne!(lqr, plain_lqr, "{name}");
        assert_eq!(fstsmc, plain_fstsmc, "{name}");
        // the table prints lqr's tuned weights against their defaults
        let (code, table, stderr) = susp(
            &d,
            &[
                "tune",
                "--config",
                "lqr.toml",
                "--controller",
                "lqr",
                "--out",
                "text",
            ],
        );
        assert_eq!(code, 0, "{name}: {stderr}");
        let row = table
            .lines()
            .find(|l| l.starts_with("lqr_rho_tyre"))
            .unwrap_or_else(|| panic!("{table}"));
        assert!(row.contains("17.000000"), "{row}");
        assert!(table.contains("default"), "{table}");
    }
    // a mode tune does not search on a force actuator is refused naming the choices
    let d = dir("refused");
    let (code, _, stderr) = susp(&d, &["tune", "--controller", "pid", "--out", "y"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("fstsmc or lqr"), "{stderr}");
}
