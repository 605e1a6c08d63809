//! Tests: `susp tune` (and `--pareto`) and `compare --uncertainty` on the half and full car.
//! The exact checks: a car whose body decouples into quarter cars scores the quarter car's
//! objective plus its passive rear's; the tuned gains, written and read back, run in
//! `simulate` to the objective the tune reported; the sweep's cars at spread 0 are the plain
//! comparison's runs, bit for bit, on 1 and 2 threads.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use susp::config::{self, Config};
use susp::control::ControllerKind;
use susp::road::RoadKind;
use susp::tune::problem::Problem;

/// The paper's four quarter-car bodies as one (M = 4 x 290 kg, a = b, Iyy = M a b): every
/// corner carries the paper's Ms and the front and rear of a half car decouple.
const PAPER_BODY: &str = "[vehicle.body]\nm = 1160.0\na = 1.35\nb = 1.35\niyy = 2114.1\n";

/// A short half car on the bump (the rear's bump at 0.54 s), a small colony.
fn short_half_car(extra: &str) -> String {
    format!(
        "[vehicle]\nmodel = \"half\"\n[sim]\nduration = 1.2\n[tune]\ncolony = 8\ncycles = 4\n{extra}"
    )
}

fn susp_in(dir: &Path) -> assert_cmd::Command {
    let mut cmd = assert_cmd::Command::cargo_bin("susp").unwrap();
    cmd.current_dir(dir);
    cmd
}

/// Runs `susp args` in `dir`; its stdout (the JSON document with `--json`), or a panic with
/// its stderr.
fn run_ok(dir: &Path, args: &[&str]) -> String {
    let out = susp_in(dir).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "susp {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap()
}

#[test]
fn a_short_tune_of_the_half_car_beats_the_starting_gains_and_passive_on_its_objective() {
    let config = config::from_str(&short_half_car("")).unwrap();
    // no [tune.objective]: the car's default, the seat's a_v and the worst tyre load
    let keys: Vec<&str> = config
        .tune
        .design
        .objective
        .iter()
        .map(|(i, _)| i.key)
        .collect();
    assert_eq!(keys, ["rms_tire_load_ratio", "vibration_total_m_s2"]);
    let tuning = config.tuning(&config.gains, None).unwrap();
    let tuned = tuning.run(&AtomicBool::new(false), &mut |_| {}).unwrap();
    assert_eq!(tuned.search.history.len(), 5);
    // passive costs the sum of the weights, by the normalization
    assert_eq!(tuned.passive.cost, 2.0);
    assert!(
        tuned.tuned.cost < tuned.paper.cost && tuned.tuned.cost < tuned.passive.cost,
        "tuned {} paper {} passive {}",
        tuned.tuned.cost,
        tuned.paper.cost,
        tuned.passive.cost
    );
    assert_eq!(tuned.tuned.cost, tuned.search.best_cost);
    assert!(tuned.best_rear.is_none(), "shared gains");
    // the tuned metrics are those of the plain run of the car with those gains
    let tracks = config.wheel_tracks::<2>(RoadKind::Bump).unwrap();
    let scenario = config.car_scenario(RoadKind::Bump, tracks, ControllerKind::Fstsmc);
    let mut controller = config.car_controller(&scenario, ControllerKind::Fstsmc, &tuned.best);
    let direct = scenario
        .run(&mut controller, &mut susp::sim::Nothing)
        .unwrap();
    assert_eq!(direct, tuned.tuned_metrics);
    // and the objective is their sum over passive's
    let passive = tuned.passive_metrics.car.unwrap();
    let d = direct.car.unwrap();
    let cost = 0.0
        + direct.rms_tire_load_ratio / tuned.passive_metrics.rms_tire_load_ratio
        + d.vibration_total_m_s2 / passive.vibration_total_m_s2;
    assert_eq!(cost, tuned.tuned.cost);
    // the same bits on 1 and 2 threads
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| tuning.run(&AtomicBool::new(false), &mut |_| {}).unwrap())
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one.search.best_x, two.search.best_x);
    assert_eq!(one.search.best_x, tuned.search.best_x);
}

#[test]
fn a_decoupled_half_car_with_a_passive_rear_tunes_as_the_quarter_car_plus_its_rear() {
    // Iyy = M a b with a = b: the front corner is the paper's quarter car under fstsmc and the
    // passive rear the passive quarter car a wheelbase later (tests/suite/car.rs), so the
    // car's objective of any gains is the quarter car's plus the rear's 1 (its passive ratio)
    let car = config::from_str(&format!(
        "[vehicle]\nmodel = \"half\"\n[vehicle.rear]\nactive = false\n{PAPER_BODY}[sim]\nduration = 1.2\n[tune.objective]\nrms_tire_load_ratio_f = 1.0\nrms_tire_load_ratio_r = 1.0\nrms_susp_defl_m_f = 0.5\n"
    ))
    .unwrap();
    let quarter = config::from_str(
        "[sim]\nduration = 1.2\n[tune.objective]\nrms_tire_load_ratio = 1.0\nrms_susp_defl_m = 0.5\n",
    )
    .unwrap();
    // a short tune of each: the same draws (same seed, box and dimension), the same choices,
    // so the same best gains, and every cycle's best cost the quarter car's plus 1
    let tune = |c: &Config| {
        let mut c = c.clone();
        c.tune.abc.colony_size = 8;
        c.tune.abc.cycles = 3;
        c.tuning(&c.gains, None)
            .unwrap()
            .run(&AtomicBool::new(false), &mut |_| {})
            .unwrap()
    };
    let (tc, tq) = (tune(&car), tune(&quarter));
    assert_eq!(tc.search.best_x, tq.search.best_x);
    assert_eq!(tc.search.history.len(), tq.search.history.len());
    for (hc, hq) in tc.search.history.iter().zip(&tq.search.history) {
        assert!(
            (hc.best_cost - (hq.best_cost + 1.0)).abs() <= 1e-9 * hc.best_cost,
            "cycle {}: car {} against quarter {} + 1",
            hc.cycle,
            hc.best_cost,
            hq.best_cost
        );
    }
    let car = car.design_problem(&car.gains).unwrap();
    let quarter = quarter.design_problem(&quarter.gains).unwrap();
    let (lo, hi) = (&quarter.space().bounds().lo, &quarter.space().bounds().hi);
    assert_eq!(car.space().bounds().lo, *lo);
    for t in [0.1, 0.35, 0.6, 0.9] {
        let y: Vec<f64> = lo.iter().zip(hi).map(|(l, h)| l + t * (h - l)).collect();
        let (c, q) = (car.evaluate(&y), quarter.evaluate(&y));
        assert!(
            (c.cost - (q.cost + 1.0)).abs() <= 1e-9 * c.cost,
            "t = {t}: car {} against quarter {} + 1",
            c.cost,
            q.cost
        );
    }
}

#[test]
fn a_tune_per_axle_writes_two_gain_sets_that_simulate_reads_back_to_the_tuned_objective() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("axle.toml"),
        short_half_car("corners = \"axle\"\n"),
    )
    .unwrap();
    let tune = json(&run_ok(
        dir.path(),
        &["tune", "--config", "axle.toml", "--out", "t", "--json"],
    ));
    let gains = tune["best_gains"].as_object().unwrap();
    let names: Vec<&str> = gains.keys().map(String::as_str).collect();
    for name in ["c_f", "kd_f", "c_r", "kd_r"] {
        assert!(names.contains(&name), "{names:?}");
    }
    assert_eq!(names.len(), 16);
    let file = config::load_gains_file(&dir.path().join("t/gains.toml")).unwrap();
    let rear = file.rear.expect("a [rear] table");
    assert_ne!(file.gains.tuned_vector(), rear.tuned_vector());
    assert_eq!(file.gains.c, gains["c_f"].as_f64().unwrap());
    assert_eq!(rear.c, gains["c_r"].as_f64().unwrap());
    // simulate runs the front corner with the file's gains and the rear with its [rear]: the
    // objective recomputed from its metrics is the cost the tune reported, to the bit
    let with_rear = json(&run_ok(
        dir.path(),
        &[
            "simulate",
            "--config",
            "axle.toml",
            "--gains",
            "t/gains.toml",
            "--out",
            "s",
            "--json",
        ],
    ));
    let m = |kind: &str, key: &str| with_rear["metrics"][kind][key].as_f64().unwrap();
    let cost = 0.0
        + m("fstsmc", "rms_tire_load_ratio") / m("passive", "rms_tire_load_ratio")
        + m("fstsmc", "vibration_total_m_s2") / m("passive", "vibration_total_m_s2");
    assert_eq!(cost, tune["best_cost"].as_f64().unwrap());
    // without its [rear] the file's front gains at both axles run another car
    let text = std::fs::read_to_string(dir.path().join("t/gains.toml")).unwrap();
    let front_only = text.split("\n[rear]").next().unwrap();
    std::fs::write(dir.path().join("front.toml"), front_only).unwrap();
    let sim = json(&run_ok(
        dir.path(),
        &[
            "simulate",
            "--config",
            "axle.toml",
            "--gains",
            "front.toml",
            "--out",
            "f",
            "--json",
        ],
    ));
    assert_ne!(
        sim["metrics"]["fstsmc"]["rms_tire_load_ratio_r"],
        with_rear["metrics"]["fstsmc"]["rms_tire_load_ratio_r"]
    );
    // a gains file with [rear] on the quarter car is refused, naming the table
    let out = susp_in(dir.path())
        .args(["simulate", "--gains", "t/gains.toml", "--out", "q"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("[rear]"));
}

#[test]
fn gains_per_axle_in_the_configuration_run_the_rear_corners_and_are_written_back() {
    let text = format!(
        "[vehicle]\nmodel = \"half\"\n{PAPER_BODY}[sim]\nduration = 1.2\n[gains.rear]\nc = 3.0\nkp = 200.0\n"
    );
    let config = config::from_str(&text).unwrap();
    let rear = config.car.rear_gains.unwrap();
    assert_eq!((rear.c, rear.kp, rear.mu), (3.0, 200.0, config.gains.mu));
    let again = config::from_str(&config.to_toml()).unwrap();
    assert_eq!(again.car.rear_gains, config.car.rear_gains);
    // the decoupled car's rear corner with the rear's gains is the quarter car with them, a
    // wheelbase later: its front is untouched
    let shared =
        config::from_str(&text.replace("[gains.rear]\nc = 3.0\nkp = 200.0\n", "")).unwrap();
    let run = |c: &Config, gains: susp::config::car::AxleGains| {
        let tracks = c.wheel_tracks::<2>(RoadKind::Bump).unwrap();
        let scenario = c.car_scenario(RoadKind::Bump, tracks, ControllerKind::Fstsmc);
        let mut k = c.car_controller_axles(&scenario, ControllerKind::Fstsmc, &gains);
        scenario
            .run(&mut k, &mut susp::sim::Nothing)
            .unwrap()
            .car
            .unwrap()
    };
    let per_axle = run(
        &config,
        susp::config::car::AxleGains {
            front: config.gains,
            rear,
        },
    );
    let same = run(&shared, susp::config::car::AxleGains::shared(shared.gains));
    assert!(
        (per_axle.rms_tire_load_ratio[0] - same.rms_tire_load_ratio[0]).abs()
            < 1e-9 * same.rms_tire_load_ratio[0]
    );
    assert_ne!(per_axle.rms_tire_load_ratio[1], same.rms_tire_load_ratio[1]);
    // [gains.rear] on the quarter car is refused naming it
    let e = config::from_str("[gains.rear]\nc = 3.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("gains.rear"), "{e}");
}

#[test]
fn the_cars_keys_and_corners_are_checked_against_the_model() {
    let err = |text: &str| config::from_str(text).unwrap_err().to_string();
    let e = err("[tune]\ncorners = \"axle\"\n");
    assert!(
        e.contains("tune.corners") && e.contains("\"axle\"") && e.contains("\"shared\""),
        "{e}"
    );
    let e = err("[tune.objective]\nvibration_total_m_s2 = 1.0\n");
    assert!(
        e.contains("tune.objective.vibration_total_m_s2") && e.contains("\"half\" and \"full\""),
        "{e}"
    );
    let e = err("[vehicle]\nmodel = \"half\"\n[tune.constraints]\nrms_tire_load_ratio_fl = 0.1\n");
    assert!(
        e.contains("tune.constraints.rms_tire_load_ratio_fl") && e.contains("\"full\""),
        "{e}"
    );
    let e = err("[vehicle]\nmodel = \"full\"\n[tune.weights]\nbody_disp = 1.0\n");
    assert!(
        e.contains("tune.weights") && e.contains("[tune.objective]"),
        "{e}"
    );
    // the car's rows are objectives, constraints and front axes on the car
    let c = config::from_str(
        "[vehicle]\nmodel = \"full\"\n[tune.objective]\nvibration_total_m_s2 = 1.0\n[tune.constraints]\nrms_tire_load_ratio_rr = 0.2\n",
    )
    .unwrap();
    assert_eq!(c.tune.design.objective[0].0.key, "vibration_total_m_s2");
    assert_eq!(c.tune.design.constraints[0].0.key, "rms_tire_load_ratio_rr");
    let again = config::from_str(&c.to_toml()).unwrap();
    assert_eq!(again.tune, c.tune);
    // robust draws on a car are the car's: the nominal car and the drawn ones
    let nominal = config::from_str(&short_half_car("")).unwrap();
    let robust = config::from_str(&short_half_car(
        "robust = { draws = 2, spread = 0.2, seed = 3 }
",
    ))
    .unwrap();
    let (nominal, robust) = (
        nominal.design_problem(&nominal.gains).unwrap(),
        robust.design_problem(&robust.gains).unwrap(),
    );
    assert_eq!((nominal.plant_count(), robust.plant_count()), (1, 3));
    let y: Vec<f64> = nominal
        .space()
        .bounds()
        .lo
        .iter()
        .zip(&nominal.space().bounds().hi)
        .map(|(l, h)| 0.5 * (l + h))
        .collect();
    let (n, r) = (nominal.assess_point(&y), robust.assess_point(&y));
    assert_eq!(
        n.runs[0][0].as_ref().unwrap(),
        r.runs[0][0].as_ref().unwrap(),
        "plant 0 is nominal"
    );
    assert_ne!(
        r.runs[0][1].as_ref().unwrap(),
        r.runs[0][2].as_ref().unwrap()
    );
    assert_ne!(n.cost, r.cost);
    // through a model force loop the loop gains would be shared: per axle is refused
    let c = config::from_str(&short_half_car(
        "corners = \"axle\"\n[force_loop]\nkind = \"flow\"\n",
    ))
    .unwrap();
    let e = c.tuning(&c.gains, None).unwrap_err();
    assert!(
        e.is_input() && e.to_string().contains("tune.corners"),
        "{e}"
    );
}

#[test]
fn a_front_of_the_half_car_holds_several_non_dominated_points() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("front.toml"), short_half_car("")).unwrap();
    run_ok(
        dir.path(),
        &[
            "tune",
            "--config",
            "front.toml",
            "--pareto",
            "vibration_total_m_s2,rms_tire_load_ratio_r",
            "--out",
            "p",
        ],
    );
    let csv = std::fs::read_to_string(dir.path().join("p/pareto.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (a, b) = (
        col("vibration_total_m_s2_normalized"),
        col("rms_tire_load_ratio_r_normalized"),
    );
    let points: Vec<(f64, f64)> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[a].parse().unwrap(), f[b].parse().unwrap())
        })
        .collect();
    assert!(points.len() > 1, "{csv}");
    for (i, p) in points.iter().enumerate() {
        for (j, q) in points.iter().enumerate() {
            let dominates = q.0 <= p.0 && q.1 <= p.1 && (q.0 < p.0 || q.1 < p.1);
            assert!(
                !(i != j && dominates),
                "point {} dominates {}",
                j + 1,
                i + 1
            );
        }
    }
    // each point reads back through simulate on the car
    run_ok(
        dir.path(),
        &[
            "simulate",
            "--config",
            "front.toml",
            "--gains",
            "p/pareto/point-1.toml",
            "--out",
            "s",
        ],
    );
}

/// The robust.csv and compare.csv of `compare --uncertainty N` on the short full car.
fn full_car_sweep(dir: &Path, threads: &str, spread: &str, out: &str) -> (String, String) {
    let out_dir = dir.join(out);
    let o = susp_in(dir)
        .env("RAYON_NUM_THREADS", threads)
        .args([
            "compare",
            "--config",
            "full.toml",
            "--controllers",
            "fstsmc,lqr",
            "--roads",
            "bump",
            "--uncertainty",
            "3",
            "--spread",
            spread,
            "--out",
            out,
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (
        std::fs::read_to_string(out_dir.join("robust.csv")).unwrap(),
        std::fs::read_to_string(out_dir.join("compare.csv")).unwrap(),
    )
}

/// The rows of a CSV by its first two fields (road, controller), each a map of column to text.
fn by_cell(csv: &str) -> BTreeMap<(String, String), BTreeMap<String, String>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                (f[0].to_string(), f[1].to_string()),
                header
                    .iter()
                    .zip(&f)
                    .map(|(h, v)| (h.to_string(), v.to_string()))
                    .collect(),
            )
        })
        .collect()
}

#[test]
fn the_full_cars_sweep_is_the_same_on_1_and_2_threads_and_at_spread_0_the_plain_runs() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("full.toml"),
        "[vehicle]\nmodel = \"full\"\n[road]\nside = \"left\"\n[sim]\nduration = 1.0\n",
    )
    .unwrap();
    let (one, _) = full_car_sweep(dir.path(), "1", "0.2", "one");
    let (two, _) = full_car_sweep(dir.path(), "2", "0.2", "two");
    assert_eq!(one, two, "1 and 2 threads");
    let cells = by_cell(&one);
    assert_eq!(cells.len(), 3, "passive, fstsmc, lqr on the bump");
    let fstsmc = &cells[&("bump".to_string(), "fstsmc".to_string())];
    assert_eq!(fstsmc["runs"], "3");
    // the drawn cars are other cars: their spread is not 0
    assert_ne!(
        fstsmc["vibration_total_m_s2_p5"],
        fstsmc["vibration_total_m_s2_p95"]
    );
    // at spread 0 every drawn car is the nominal one: every quantile is the plain run's value
    let (robust, compare) = full_car_sweep(dir.path(), "2", "0", "zero");
    let (robust, compare) = (by_cell(&robust), by_cell(&compare));
    for (cell, plain) in &compare {
        let r = &robust[cell];
        for (key, value) in plain
            .iter()
            .filter(|(k, _)| *k != "road" && *k != "controller")
        {
            for q in ["p5", "median", "p95"] {
                let drawn: f64 = r[&format!("{key}_{q}")].parse().unwrap();
                assert_eq!(drawn, value.parse::<f64>().unwrap(), "{cell:?} {key}_{q}");
            }
        }
    }
}

/// A tune of the half car's centralized lqr (`controller.kind = "lqr"`, the default `[controller]
/// lqr = "centralized"`), with `extra` in the configuration: the tuned cost, the base weights'
/// cost, and the tuned metrics against the plain run of the car's centralized lqr with the
/// tuned weights (the design of the whole car, with the configuration's `[preview]`).
fn tune_half_car_lqr(extra: &str) -> (susp::tune::run::Tuned, Config) {
    let config = config::from_str(&short_half_car(&format!(
        "[controller]\nkind = \"lqr\"\n{extra}"
    )))
    .unwrap();
    let tuning = config.tuning(&config.gains, None).unwrap();
    let names = tuning.problem().names();
    let tuned = tuning.run(&AtomicBool::new(false), &mut |_| {}).unwrap();
    // the plain run with the tuned weights is the tune's, to the bit
    let tracks = config.wheel_tracks::<2>(RoadKind::Bump).unwrap();
    let scenario = config.car_scenario(RoadKind::Bump, tracks, ControllerKind::Lqr);
    let mut controller = config.car_controller(&scenario, ControllerKind::Lqr, &tuned.best);
    let direct = scenario
        .run(&mut controller, &mut susp::sim::Nothing)
        .unwrap();
    assert_eq!(direct, tuned.tuned_metrics, "{extra}");
    assert!(
        names.len() >= 2 && names[..2] == ["lqr_rho_tyre", "lqr_rho_defl"],
        "{names:?}"
    );
    (tuned, config)
}

#[test]
fn the_half_cars_centralized_lqr_tunes_its_two_weights_with_and_without_rear_preview() {
    // on the ideal actuator the vector is the two weights; through the PID loop its gains too
    let (ideal, _) = tune_half_car_lqr("[actuator]\nkind = \"ideal\"\n");
    let (hydraulic, config) = tune_half_car_lqr("");
    assert!(
        config
            .tuning(&config.gains, None)
            .unwrap()
            .problem()
            .names()
            .len()
            == 5
    );
    for tuned in [&ideal, &hydraulic] {
        assert!(
            tuned.tuned.cost < tuned.paper.cost && tuned.tuned.cost < tuned.passive.cost,
            "tuned {} default {} passive {}",
            tuned.tuned.cost,
            tuned.paper.cost,
            tuned.passive.cost
        );
        assert_eq!(tuned.tuned.cost, tuned.search.best_cost);
    }
    assert_ne!(ideal.best.lqr_rho_tyre, config.gains.lqr_rho_tyre);
    // the rear wheels previewing the front's road: every candidate's preview gains follow its
    // weights (the plain run with the tuned weights and [preview] is the tune's), and the
    // default weights with preview cost less than without on the bump the rear meets later
    let (preview, _) =
        tune_half_car_lqr("[actuator]\nkind = \"ideal\"\n[preview]\nrear_from_front = true\n");
    assert!(preview.tuned.cost < preview.paper.cost);
    assert!(
        preview.paper.cost < ideal.paper.cost,
        "default weights with rear preview {} without {}",
        preview.paper.cost,
        ideal.paper.cost
    );
    // one design on the whole car has one pair of weights: per axle is refused, naming the key
    let axle = config::from_str(&short_half_car(
        "corners = \"axle\"\n[controller]\nkind = \"lqr\"\n",
    ))
    .unwrap();
    let err = axle.tuning(&axle.gains, None).unwrap_err().to_string();
    assert!(
        err.contains("tune.corners") && err.contains("per-corner"),
        "{err}"
    );
    // one lqr per corner is tuned per axle
    let per_corner = config::from_str(&short_half_car(
        "corners = \"axle\"\n[controller]\nkind = \"lqr\"\nlqr = \"per-corner\"\n[actuator]\nkind = \"ideal\"\n",
    ))
    .unwrap();
    let tuning = per_corner.tuning(&per_corner.gains, None).unwrap();
    assert_eq!(tuning.problem().names().len(), 4);
}

#[test]
fn a_tuned_centralized_lqr_of_the_half_car_reruns_through_simulate_to_the_tuned_cost() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("lqr.toml"),
        short_half_car("[actuator]\nkind = \"ideal\"\n[preview]\nrear_from_front = true\n"),
    )
    .unwrap();
    let tune = json(&run_ok(
        dir.path(),
        &[
            "tune",
            "--config",
            "lqr.toml",
            "--controller",
            "lqr",
            "--out",
            "t",
            "--json",
        ],
    ));
    let sim = json(&run_ok(
        dir.path(),
        &[
            "simulate",
            "--config",
            "lqr.toml",
            "--controller",
            "lqr",
            "--gains",
            "t/gains.toml",
            "--out",
            "s",
            "--json",
        ],
    ));
    let m = |kind: &str, key: &str| sim["metrics"][kind][key].as_f64().unwrap();
    let cost = 0.0
        + m("lqr", "rms_tire_load_ratio") / m("passive", "rms_tire_load_ratio")
        + m("lqr", "vibration_total_m_s2") / m("passive", "vibration_total_m_s2");
    assert_eq!(cost, tune["best_cost"].as_f64().unwrap());
}
