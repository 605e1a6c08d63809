//! Tests: the tuning cost and `susp tune` end to end.

use assert_cmd::Command;
use susp::config;
use susp::control::Gains;
use susp::tune::problem::Problem;

fn susp() -> Command {
    Command::cargo_bin("susp").expect("the susp binary is built for the tests")
}

#[test]
fn passive_costs_the_sum_of_the_weights_and_the_paper_gains_cost_less() {
    let config = config::from_str("").unwrap();
    let cost = config.suspension_cost(&Gains::paper()).unwrap();
    // Each normalized term is J/J = 1 exactly, so passive costs w1 + w2 + w3 = 3.
    assert_eq!(cost.passive(), 3.0);
    let paper = cost.evaluate(&Gains::paper().tuned_vector()).cost;
    assert!(paper.is_finite() && paper < 3.0, "paper gains cost {paper}");
    // The cost is a pure function of the gains: the same point gives the same bits.
    assert_eq!(
        paper.to_bits(),
        cost.evaluate(&Gains::paper().tuned_vector()).cost.to_bits()
    );
}

#[test]
fn raw_cost_is_the_plain_weighted_sum() {
    let normalized = config::from_str("").unwrap();
    let raw = config::from_str("[tune]\nnormalize = \"none\"\n").unwrap();
    let (n, r) = (
        normalized.suspension_cost(&Gains::paper()).unwrap(),
        raw.suspension_cost(&Gains::paper()).unwrap(),
    );
    let passive = &r.roads()[0].passive_terms;
    assert!((r.passive() - (passive[0] + passive[1] + passive[2])).abs() < 1e-15);
    // Under active control J3 (mostly the road itself) dominates J1 by orders of magnitude in
    // the raw sum, so the raw cost barely sees the body: the reason the default normalizes.
    let road = &r.roads()[0];
    let kind = susp::control::ControllerKind::Fstsmc;
    let active = susp::tune::cost::run_terms(
        road.scenarios.for_controller(kind),
        &raw.controller_design(),
        kind,
        &Gains::paper(),
    )
    .unwrap();
    assert!(
        active[2] > 100.0 * active[0],
        "J3 = {}, J1 = {}",
        active[2],
        active[0]
    );
    assert_ne!(n.passive(), r.passive());
}

#[test]
fn a_diverging_candidate_costs_infinity() {
    // A bound the active run must pass (the body moves ~1 mm) but passive stays under is not
    // possible with passive moving 6 cm; instead make the active run diverge with a force bound
    // below what the controller commands.
    let config = config::from_str("[sim]\nmax_force_ratio = 1e-3\n").unwrap();
    let cost = config.suspension_cost(&Gains::paper()).unwrap();
    assert_eq!(
        cost.evaluate(&Gains::paper().tuned_vector()).cost,
        f64::INFINITY
    );
}

#[test]
fn two_roads_sum_their_costs() {
    let one = config::from_str("[tune]\nroads = [\"bump\"]\n").unwrap();
    let two = config::from_str("[tune]\nroads = [\"bump\", \"two-bumps\"]\n").unwrap();
    let other = config::from_str("[tune]\nroads = [\"two-bumps\"]\n").unwrap();
    let x = Gains::paper().tuned_vector();
    let c = |cfg: &config::Config| {
        cfg.suspension_cost(&Gains::paper())
            .unwrap()
            .evaluate(&x)
            .cost
    };
    let (a, b, sum) = (c(&one), c(&other), c(&two));
    assert!((sum - (a + b)).abs() < 1e-12 * sum, "{sum} vs {a} + {b}");
    assert_eq!(two.suspension_cost(&Gains::paper()).unwrap().passive(), 6.0);
}

fn tune_in(dir: &std::path::Path, threads: &str) -> std::process::Output {
    susp()
        .args([
            "tune",
            "--cycles",
            "2",
            "--colony",
            "10",
            "--seed",
            "5",
            "--threads",
            threads,
        ])
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap()
}

#[test]
fn tune_gives_the_same_bits_on_one_and_two_threads_and_its_gains_round_trip() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (ra, rb) = (tune_in(a.path(), "1"), tune_in(b.path(), "2"));
    assert!(
        ra.status.success(),
        "{}",
        String::from_utf8_lossy(&ra.stderr)
    );
    assert!(
        rb.status.success(),
        "{}",
        String::from_utf8_lossy(&rb.stderr)
    );
    for name in ["gains.toml", "history.csv"] {
        let (x, y) = (
            std::fs::read(a.path().join(name)).unwrap(),
            std::fs::read(b.path().join(name)).unwrap(),
        );
        assert_eq!(x, y, "{name} differs between 1 and 2 threads");
    }
    let png = std::fs::read(a.path().join("convergence.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");

    // history: cycle 0 = the initial 5 sources, then 2 x 5 (+1 with a scout) per cycle
    let history = std::fs::read_to_string(a.path().join("history.csv")).unwrap();
    let mut lines = history.lines();
    assert_eq!(
        lines.next(),
        Some("cycle,evaluations,best_cost,mean_cost,feasible_fraction,best_violation")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[0][1], 5.0);
    for w in rows.windows(2) {
        let added = w[1][1] - w[0][1];
        assert!(
            added == 10.0 || added == 11.0,
            "{added} evaluations in a cycle"
        );
        assert!(w[1][2] <= w[0][2], "the best cost never rises");
    }

    // The gains file reads back to the same bits and `simulate --gains` takes it.
    let gains = config::load_gains(&a.path().join("gains.toml")).unwrap();
    let out = tempfile::tempdir().unwrap();
    let sim = susp()
        .args([
            "simulate",
            "--road",
            "bump",
            "--duration",
            "0.5",
            "--json",
            "--gains",
        ])
        .arg(a.path().join("gains.toml"))
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    let cfg = config::from_str("").unwrap();
    let cost = cfg.suspension_cost(&Gains::paper()).unwrap();
    let best: f64 = rows.last().unwrap()[2];
    assert_eq!(
        cost.evaluate(&gains.tuned_vector()).cost.to_bits(),
        best.to_bits(),
        "the file holds the best point"
    );
}

#[test]
fn tune_rejects_bad_settings_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    for (args, config, words) in [
        (vec!["--cycles", "0"], None, "tune.cycles"),
        (vec!["--colony", "1"], None, "tune.colony"),
        (
            vec![],
            Some("[tune.bounds]\nc = [5.0, 1.0]\n"),
            "tune.bounds.c",
        ),
        (vec![], Some("[vehicle]\nms = nan\n"), "vehicle.ms"),
        (vec!["--evaluations", "0"], None, "--evaluations"),
        (
            vec!["--optimizer", "de", "--evaluations", "10"],
            None,
            "evaluations = 10 is too small for differential evolution: it must be >= the population (16)",
        ),
    ] {
        let out = dir.path().join("out");
        let mut cmd = susp();
        cmd.arg("tune").args(&args).arg("--out").arg(&out);
        if let Some(text) = config {
            std::fs::write(&bad, text).unwrap();
            cmd.arg("--config").arg(&bad);
        }
        let r = cmd.output().unwrap();
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?} {config:?}: {stderr}");
        assert!(stderr.contains(words), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(
            !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
            "nothing written"
        );
    }
}

#[test]
fn ctrl_c_ends_after_the_phase_and_keeps_the_best_so_far() {
    let dir = tempfile::tempdir().unwrap();
    let bin = assert_cmd::cargo::cargo_bin("susp");
    let mut child = std::process::Command::new(bin)
        .args([
            "tune",
            "--cycles",
            "1000",
            "--colony",
            "10",
            "--threads",
            "1",
            "--out",
        ])
        .arg(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the search is under way (history lines appear on stderr), then interrupt.
    let stderr = child.stderr.take().unwrap();
    let mut lines = std::io::BufRead::lines(std::io::BufReader::new(stderr));
    let started = lines
        .by_ref()
        .map_while(Result::ok)
        .any(|l| l.starts_with("cycle   1:"));
    assert!(started, "tune printed its cycles");
    let pid = child.id().to_string();
    let killed = std::process::Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap();
    assert!(killed.success());
    let rest: Vec<String> = lines.map_while(Result::ok).collect();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{rest:?}");
    let gains = std::fs::read_to_string(dir.path().join("gains.toml")).unwrap();
    assert!(gains.contains("INTERRUPTED"), "{gains}");
    config::load_gains(&dir.path().join("gains.toml"))
        .expect("the interrupted gains file is whole");
    let history = std::fs::read_to_string(dir.path().join("history.csv")).unwrap();
    assert!(history.lines().count() < 1002, "it stopped early");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .filter(|e| e.file_name() != susp::files::lock::LOCK_FILE)
        .collect();
    assert!(
        leftovers.is_empty(),
        "no temporary files remain: {leftovers:?}"
    );
}

/// `susp tune --optimizer de|cmaes --evaluations N`: the same files on 1 and 2 threads and 1 or
/// 4 lanes, exactly N evaluations, and the written gains cost what the history says.
#[test]
fn de_and_cmaes_tunes_give_the_same_bits_on_any_threads_and_lanes() {
    for optimizer in ["de", "cmaes"] {
        let run = |threads: &str, lanes: &str| {
            let dir = tempfile::tempdir().unwrap();
            let r = susp()
                .args([
                    "tune",
                    "--optimizer",
                    optimizer,
                    "--evaluations",
                    "45",
                    "--seed",
                    "5",
                    "--duration",
                    "0.5",
                    "--threads",
                    threads,
                    "--lanes",
                    lanes,
                ])
                .env_remove("SUSP_ISA")
                .arg("--out")
                .arg(dir.path())
                .output()
                .unwrap();
            assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
            let files: Vec<Vec<u8>> = ["gains.toml", "history.csv"]
                .iter()
                .map(|f| std::fs::read(dir.path().join(f)).unwrap())
                .collect();
            files
        };
        let reference = run("1", "1");
        let history = String::from_utf8(reference[1].clone()).unwrap();
        let last = history.lines().last().unwrap();
        assert_eq!(last.split(',').nth(1), Some("45"), "{history}");
        assert!(String::from_utf8_lossy(&reference[0]).contains("; 45 evaluations;"));
        let mut widths: Vec<String> = susp::batch::Isa::available()
            .into_iter()
            .map(|isa| isa.width().to_string())
            .collect();
        widths.dedup();
        for lanes in &widths {
            for threads in ["1", "2"] {
                if (threads, lanes.as_str()) != ("1", "1") {
                    assert_eq!(
                        run(threads, lanes),
                        reference,
                        "{optimizer}: {threads} threads, {lanes} lanes"
                    );
                }
            }
        }
    }
}
