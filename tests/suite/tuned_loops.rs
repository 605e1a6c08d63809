//! The tuner through a model force loop: the decision vector carries the loop's gains (k_f for
//! `flow`; k_f, k_v, k_c for `backstepping`), their `[tune.bounds]` are checked against the
//! ranges of `[force_loop]`, the gains file and the Pareto point files carry a `[force_loop]`
//! table, and `simulate` and `compare --gains` run the file through the loop it was tuned
//! through (fstsmc alone with its loop gains in `compare`).

use std::path::{Path, PathBuf};

use susp::config;
use susp::control::ControllerKind;
use susp::control::force_loop::ForceLoopKind;
use susp::tune::decision::DecisionVector;

/// `susp ARGS --out DIR/NAME`, which must succeed; the output folder and stdout.
fn susp_ok(dir: &Path, name: &str, args: &[&str]) -> (PathBuf, String) {
    let out = dir.join(name);
    let output = assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .args(args)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    (out, String::from_utf8(output.stdout).unwrap())
}

/// `susp ARGS`, which must fail with exit code 2 (bad input); its stderr.
fn susp_bad_input(dir: &Path, args: &[&str]) -> String {
    let output = assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .args(args)
        .arg("--out")
        .arg(dir.join("refused"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2), "{args:?}");
    String::from_utf8(output.stderr).unwrap()
}

fn json(stdout: &str) -> serde_json::Value {
    serde_json::from_str(stdout).expect("one JSON document")
}

/// A short tune on the bump at Ts = 1 ms: 0.5 s runs, 6 bees, 2 cycles.
const SHORT: [&str; 11] = [
    "--road",
    "bump",
    "--duration",
    "0.5",
    "--ts",
    "1e-3",
    "--colony",
    "6",
    "--cycles",
    "2",
    "--json",
];

#[test]
fn the_decision_vector_through_each_loop_round_trips_through_the_search_space() {
    let mut config = susp::testing::paper_config();
    config.timing.duration_s = 0.3;
    config.duration_given = true;
    for kind in ForceLoopKind::ALL {
        config.force_loop.kind = kind;
        let problem = config.design_problem(&config.gains).unwrap();
        let d = problem.decision();
        assert_eq!(d, DecisionVector::new(kind));
        let space = problem.space();
        assert_eq!(space.params().len(), d.len(), "{kind}");
        // the middle of each box (log10 searched for the loop gains by default)
        let y: Vec<f64> = space
            .bounds()
            .lo
            .iter()
            .zip(&space.bounds().hi)
            .map(|(lo, hi)| 0.5 * (lo + hi))
            .collect();
        let candidate = problem.candidate_of(&y);
        let x = space.to_physical(&y);
        assert_eq!(d.of(&candidate), x, "{kind}: the vector is the candidate's");
        assert_eq!(candidate.force_loop.kind, kind);
        match kind {
            ForceLoopKind::Pid => assert_eq!(candidate.force_loop, config.force_loop),
            ForceLoopKind::Flow => {
                assert_eq!(d.names()[5..], ["k_f"]);
                // sqrt(10 * 2000): the middle of the log box
                assert!((candidate.force_loop.k_f - 20_000f64.sqrt()).abs() < 1e-9);
                assert_eq!(candidate.gains.kp, config.gains.kp, "kp is not searched");
            }
            ForceLoopKind::Backstepping => {
                assert_eq!(d.names()[5..], ["k_f", "k_v", "k_c"]);
                assert_eq!(
                    [
                        candidate.force_loop.k_f,
                        candidate.force_loop.k_v,
                        candidate.force_loop.k_c
                    ],
                    x[5..]
                );
            }
        }
        // the candidate scores as a plain run of its gains through its loop
        let assessed = problem.assess_point(&y);
        let mut through = config.clone();
        through.force_loop = candidate.force_loop;
        let scenario = through
            .scenario(config.road, ControllerKind::Fstsmc)
            .unwrap();
        let plain = susp::scenario::run(
            &scenario,
            &mut through.controller(ControllerKind::Fstsmc, &candidate.gains),
            &mut susp::sim::Nothing,
        );
        let bits =
            |m: &susp::metrics::Metrics| m.values().map(|(_, v)| v.to_bits()).collect::<Vec<_>>();
        match (&assessed.runs[0][0], plain) {
            (Ok(a), Ok(p)) => assert_eq!(bits(a), bits(&p), "{kind}"),
            (a, p) => assert_eq!(a.is_err(), p.is_err(), "{kind}"),
        }
    }
}

#[test]
fn loop_gain_bounds_outside_the_force_loop_ranges_are_refused_naming_the_key() {
    for (text, key, value) in [
        (
            "k_f = { lo = 1.0, hi = 2e5, scale = \"log\" }",
            "tune.bounds.k_f",
            "[1, 200000]",
        ),
        ("k_v = [-5.0, 100.0]", "tune.bounds.k_v", "[-5, 100]"),
        (
            "k_c = { lo = 0.5, hi = 2e4 }",
            "tune.bounds.k_c",
            "[0.5, 20000]",
        ),
    ] {
        let err = config::from_str(&format!("[tune.bounds]\n{text}\n"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(key) && err.contains(value) && err.contains("the range of `force_loop."),
            "{text}: {err}"
        );
    }
    // a log box needs lo > 0, as for the controller gains
    let err = config::from_str("[tune.bounds]\nk_f = { lo = 0.0, hi = 10.0, scale = \"log\" }\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("tune.bounds.k_f.lo"), "{err}");
    // a good box is read with its scale
    let c = config::from_str("[tune.bounds]\nk_f = { lo = 20.0, hi = 900.0, scale = \"log\" }\n")
        .unwrap();
    let b = c.tune.loop_bound("k_f");
    assert_eq!(
        (b.lo, b.hi, b.scale),
        (20.0, 900.0, susp::tune::space::Scale::Log)
    );
    // on the command line: exit 2, the key named
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, "[tune.bounds]\nk_f = [5.0, 1e6]\n").unwrap();
    let stderr = susp_bad_input(
        dir.path(),
        &[
            "tune",
            "--force-loop",
            "flow",
            "--config",
            path.to_str().unwrap(),
        ],
    );
    assert!(stderr.contains("tune.bounds.k_f"), "{stderr}");
}

/// A tune through flow searches k_f (its gains file and JSON carry it, kp is not searched),
/// `simulate --gains` runs the file through flow with that k_f and gives the tune's metrics of
/// the tuned gains, bit for bit, and the same tune on one scalar lane and one thread writes the
/// same file. Another loop asked for beside the file is bad input naming both.
#[test]
fn a_tune_through_flow_tunes_k_f_and_simulate_reads_it_back() {
    let dir = tempfile::tempdir().unwrap();
    let tune: Vec<&str> = [&["tune", "--force-loop", "flow"], &SHORT[..]].concat();
    let (out, stdout) = susp_ok(dir.path(), "tune", &tune);
    let doc = json(&stdout);
    assert_eq!(doc["force_loop"], "flow");
    let best = doc["best_gains"].as_object().unwrap();
    let keys: Vec<&str> = best.keys().map(String::as_str).collect();
    let mut expected = vec!["c", "gamma", "mu", "k1", "k2", "k_f"];
    expected.sort_unstable();
    let mut sorted = keys.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, expected);
    let k_f = best["k_f"].as_f64().unwrap();
    assert!(
        k_f != 500.0 && (10.0..=2000.0).contains(&k_f),
        "the search moved k_f from the configured 500 within its box: {k_f}"
    );
    let text = std::fs::read_to_string(out.join("gains.toml")).unwrap();
    assert!(
        text.contains("\n[force_loop]\nkind = \"flow\"\nk_f = "),
        "{text}"
    );
    let file = config::load_gains_file(&out.join("gains.toml")).unwrap();
    let tuned = file.force_loop.expect("a [force_loop] table");
    assert_eq!(
        (tuned.kind, tuned.values.clone()),
        (ForceLoopKind::Flow, vec![("k_f", k_f)])
    );
    assert_eq!(file.gains.kp, susp::control::Gains::paper().kp);

    let gains = out.join("gains.toml");
    let simulate = [
        "simulate",
        "--road",
        "bump",
        "--duration",
        "0.5",
        "--ts",
        "1e-3",
        "--json",
        "--gains",
        gains.to_str().unwrap(),
    ];
    let (_, stdout) = susp_ok(dir.path(), "simulate", &simulate);
    let sim = json(&stdout);
    assert_eq!(sim["settings"]["force_loop"], "flow", "the file's loop");
    assert_eq!(
        sim["metrics"]["fstsmc"], doc["metrics"]["tuned"],
        "simulate --gains gives the tune's metrics of the tuned gains"
    );
    // the same loop named again is fine, another one is refused naming both
    let (_, again) = susp_ok(
        dir.path(),
        "simulate-flow",
        &[&simulate[..], &["--force-loop", "flow"]].concat(),
    );
    assert_eq!(json(&again)["metrics"], sim["metrics"]);
    let stderr = susp_bad_input(
        dir.path(),
        &[&simulate[..], &["--force-loop", "pid"]].concat(),
    );
    assert!(
        stderr.contains("force_loop.kind")
            && stderr.contains("\"pid\"")
            && stderr.contains("`flow` force loop")
            && stderr.contains("gains.toml"),
        "{stderr}"
    );

    // the loop gains ride in the lanes: one scalar lane on one thread, and every lane width this
    // CPU has, give the same files
    let mut widths: Vec<usize> = susp::batch::Isa::available()
        .iter()
        .map(|isa| isa.width())
        .collect();
    widths.sort_unstable();
    widths.dedup();
    for width in widths {
        let lanes = width.to_string();
        let threads = if width == 1 { "1" } else { "2" };
        let (other, _) = susp_ok(
            dir.path(),
            &format!("tune-{width}"),
            &[&tune[..], &["--lanes", &lanes, "--threads", threads]].concat(),
        );
        for file in ["gains.toml", "history.csv"] {
            assert_eq!(
                std::fs::read(other.join(file)).unwrap(),
                std::fs::read(out.join(file)).unwrap(),
                "{file} on {width} lanes"
            );
        }
    }
}

/// A hand-written gains file's `[force_loop]` applies its kind and the keys it gives on top of
/// the configuration's: simulate with it is simulate with the same `[force_loop]` configured.
/// In `compare`, fstsmc (the mode a gains file is for) gets the file's loop gains and the other
/// modes the configuration's, through the file's loop.
#[test]
fn a_gains_file_with_a_force_loop_runs_through_it() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let paper: String = susp::control::gains::TUNED_NAMES
        .iter()
        .zip(susp::control::Gains::paper().tuned_vector())
        .map(|(k, v)| format!("{k} = {v:?}\n"))
        .collect();
    let with_loop = p.join("with-loop.toml");
    std::fs::write(
        &with_loop,
        format!("{paper}\n[force_loop]\nkind = \"flow\"\nk_f = 150.0\n"),
    )
    .unwrap();
    let without = p.join("without.toml");
    std::fs::write(&without, &paper).unwrap();
    let configured = p.join("configured.toml");
    std::fs::write(&configured, "[force_loop]\nkind = \"flow\"\nk_f = 150.0\n").unwrap();
    let common = ["--road", "bump", "--duration", "0.5", "--json"];
    let metrics = |name: &str, extra: &[&str]| {
        let (_, stdout) = susp_ok(p, name, &[&["simulate"], &common[..], extra].concat());
        json(&stdout)["metrics"]["fstsmc"].clone()
    };
    let file = metrics("file", &["--gains", with_loop.to_str().unwrap()]);
    let config = metrics(
        "config",
        &[
            "--gains",
            without.to_str().unwrap(),
            "--config",
            configured.to_str().unwrap(),
        ],
    );
    assert_eq!(
        file, config,
        "the file's [force_loop] is the configured one"
    );
    let default_k_f = metrics(
        "default-k-f",
        &["--gains", without.to_str().unwrap(), "--force-loop", "flow"],
    );
    assert_ne!(file, default_k_f, "k_f = 150 was applied");
    // a kind given in the configuration counts as asked for
    let pid = p.join("pid.toml");
    std::fs::write(&pid, "[force_loop]\nkind = \"pid\"\n").unwrap();
    let stderr = susp_bad_input(
        p,
        &[
            &["simulate"],
            &common[..],
            &[
                "--gains",
                with_loop.to_str().unwrap(),
                "--config",
                pid.to_str().unwrap(),
            ],
        ]
        .concat(),
    );
    assert!(stderr.contains("force_loop.kind"), "{stderr}");

    // compare: fstsmc through flow with the file's k_f, lqr through flow with the configured
    let compare = |name: &str, extra: &[&str]| {
        let (out, _) = susp_ok(
            p,
            name,
            &[
                &["compare", "--roads", "bump", "--duration", "0.5"][..],
                &["--controllers", "fstsmc,lqr"],
                extra,
            ]
            .concat(),
        );
        let text = std::fs::read_to_string(out.join("compare.csv")).unwrap();
        text.lines()
            .skip(1)
            .map(|l| {
                let (controller, rest) = l.split_once(',').unwrap().1.split_once(',').unwrap();
                (controller.to_string(), rest.to_string())
            })
            .collect::<std::collections::BTreeMap<_, _>>()
    };
    let with_file = compare("compare-file", &["--gains", with_loop.to_str().unwrap()]);
    let configured_loop = compare(
        "compare-config",
        &[
            "--gains",
            without.to_str().unwrap(),
            "--config",
            configured.to_str().unwrap(),
        ],
    );
    let default_loop = compare(
        "compare-flow",
        &["--gains", without.to_str().unwrap(), "--force-loop", "flow"],
    );
    assert_eq!(with_file["fstsmc"], configured_loop["fstsmc"]);
    assert_eq!(with_file["lqr"], default_loop["lqr"], "lqr keeps k_f = 500");
    assert_ne!(with_file["lqr"], configured_loop["lqr"]);
    // --force-loops without the file's loop leaves fstsmc without it: refused
    let stderr = susp_bad_input(
        p,
        &[
            "compare",
            "--roads",
            "bump",
            "--force-loops",
            "pid,backstepping",
            "--gains",
            with_loop.to_str().unwrap(),
        ],
    );
    assert!(
        stderr.contains("--force-loops pid,backstepping") && stderr.contains("`flow`"),
        "{stderr}"
    );
}

/// `tune --pareto` through backstepping: pareto.csv has the loop's three gains as columns and
/// each point file a `[force_loop]` that `simulate` reads.
#[test]
fn pareto_points_through_a_model_loop_carry_its_gains() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = susp_ok(
        dir.path(),
        "front",
        &[
            "tune",
            "--force-loop",
            "backstepping",
            "--pareto",
            "weighted_rms_accel_m_s2,rms_tire_load_ratio",
            "--road",
            "bump",
            "--duration",
            "0.3",
            "--colony",
            "4",
            "--cycles",
            "1",
        ],
    );
    let csv = std::fs::read_to_string(out.join("pareto.csv")).unwrap();
    assert!(
        csv.starts_with("point,c,gamma,mu,k1,k2,k_f,k_v,k_c,"),
        "{}",
        csv.lines().next().unwrap()
    );
    let point = out.join("pareto").join("point-1.toml");
    let file = config::load_gains_file(&point).unwrap();
    let tuned = file.force_loop.expect("a [force_loop] table");
    assert_eq!(tuned.kind, ForceLoopKind::Backstepping);
    let keys: Vec<&str> = tuned.values.iter().map(|(k, _)| *k).collect();
    assert_eq!(keys, ["k_f", "k_v", "k_c"]);
    let row: Vec<f64> = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .skip(6)
        .take(3)
        .map(|v| v.parse().unwrap())
        .collect();
    let values: Vec<f64> = tuned.values.iter().map(|(_, v)| *v).collect();
    assert_eq!(row, values, "the file holds the csv's point");
}
