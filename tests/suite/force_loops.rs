//! The force loops (`[force_loop] kind = "pid" | "flow" | "backstepping"`) under every outer
//! law: the lanes give the one-run bits, the model-based loops deliver the force LQR asks for,
//! a robustness sweep stays finite, adaptation stays in its projection, bad gains are refused.

use susp::batch::{Isa, LaneSpec, run_batch_on};
use susp::config::{self, Config};
use susp::control::force_loop::{Backstepping, ForceLoopDesign, ForceLoopKind};
use susp::control::{Cascade, Command, Controller, ControllerKind, ForceLoop, Lqr};
use susp::model::{FA, State};
use susp::road::RoadKind;
use susp::robust::{RoadScenarios, draws, robustness};
use susp::sim::{Observer, Sample};

/// The built-in configuration with `extra` TOML appended.
fn config_with(extra: &str) -> Config {
    config::from_str(extra).expect("a valid configuration")
}

fn loop_config(kind: ForceLoopKind, extra: &str) -> Config {
    config_with(&format!(
        "{extra}\n[force_loop]\nkind = \"{}\"\n",
        kind.name()
    ))
}

/// Fa/Fd least-squares gain and RMS(Fd - Fa)/RMS(Fd) of a run.
#[derive(Default)]
struct Tracking {
    fd_fa: f64,
    fd_fd: f64,
    err2: f64,
}

impl Observer for Tracking {
    fn observe(&mut self, s: &Sample) {
        let (fd, fa) = (s.command.desired_force_n, s.x[FA]);
        self.fd_fa += fd * fa;
        self.fd_fd += fd * fd;
        self.err2 += (fd - fa) * (fd - fa);
    }
}

impl Tracking {
    fn gain(&self) -> f64 {
        self.fd_fa / self.fd_fd
    }
    fn relative_error(&self) -> f64 {
        (self.err2 / self.fd_fd).sqrt()
    }
}

#[test]
fn every_outer_law_through_every_force_loop_gives_the_one_lane_bits() {
    for force_loop in ForceLoopKind::ALL {
        let config = loop_config(force_loop, "[sim]\nduration = 0.6\nts = 1e-3\n");
        let d = draws(4, 11, 0.2).unwrap();
        for road in [RoadKind::Bump, RoadKind::Random] {
            for kind in ControllerKind::ALL.into_iter().filter(|k| k.is_active()) {
                let scenario = config.scenario(road, kind).unwrap();
                let design = config.controller_design();
                let lanes: Vec<LaneSpec> = d
                    .iter()
                    .map(|draw| {
                        LaneSpec::new(
                            &scenario,
                            draw.apply_to(&scenario.plant),
                            config.gains,
                            &design,
                        )
                    })
                    .collect();
                let one_at_a_time: Vec<Vec<u64>> = lanes
                    .iter()
                    .map(|spec| {
                        let lane = scenario.with_plant(spec.plant);
                        let mut controller = config.controller(kind, &config.gains);
                        match susp::scenario::run(&lane, &mut controller, &mut susp::sim::Nothing) {
                            Ok(m) => m.values().map(|(_, v)| v.to_bits()).collect(),
                            Err(e) => vec![e.step as u64, e.value.to_bits()],
                        }
                    })
                    .collect();
                for isa in Isa::available() {
                    let runs = run_batch_on(
                        isa,
                        &*scenario.road,
                        &scenario.timing,
                        &scenario.limits,
                        kind,
                        &lanes,
                    )
                    .unwrap();
                    for (i, run) in runs.iter().enumerate() {
                        let bits: Vec<u64> = match run {
                            Ok(o) => o.metrics.values().map(|(_, v)| v.to_bits()).collect(),
                            Err(e) => vec![e.step as u64, e.value.to_bits()],
                        };
                        assert_eq!(
                            bits,
                            one_at_a_time[i],
                            "{kind} through {force_loop} on {road}, lane {i}, {}",
                            isa.name()
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn lqr_through_the_model_loops_delivers_the_force() {
    // issue 24's target: Fa/Fd gain >= 0.95, RMS(Fd - Fa)/RMS(Fd) <= 0.10, the valve at its
    // limit under 5 % of the time, at 10 kHz and at Ts = 1 ms; the paper's PID does not
    for ts in ["1e-4", "1e-3"] {
        for road in [RoadKind::Bump, RoadKind::TwoBumps] {
            for force_loop in [ForceLoopKind::Flow, ForceLoopKind::Backstepping] {
                let config = loop_config(force_loop, &format!("[sim]\nts = {ts}\n"));
                let scenario = config.scenario(road, ControllerKind::Lqr).unwrap();
                let mut controller = config.controller(ControllerKind::Lqr, &config.gains);
                let mut tracking = Tracking::default();
                let m = susp::scenario::run(&scenario, &mut controller, &mut tracking).unwrap();
                let what = format!("lqr through {force_loop} on {road} at Ts = {ts}");
                assert!(tracking.gain() >= 0.95, "{what}: gain {}", tracking.gain());
                assert!(
                    tracking.relative_error() <= 0.10,
                    "{what}: error {}",
                    tracking.relative_error()
                );
                assert!(
                    m.valve_saturation_fraction < 0.05,
                    "{what}: valve at its limit {}",
                    m.valve_saturation_fraction
                );
            }
            let pid = config_with(&format!("[sim]\nts = {ts}\n"));
            let scenario = pid.scenario(road, ControllerKind::Lqr).unwrap();
            let mut controller = pid.controller(ControllerKind::Lqr, &pid.gains);
            let mut tracking = Tracking::default();
            let _ = susp::scenario::run(&scenario, &mut controller, &mut tracking);
            assert!(
                tracking.relative_error() > 0.5,
                "the paper's PID is a relay: error {}",
                tracking.relative_error()
            );
        }
    }
}

#[test]
fn a_robustness_sweep_over_twenty_percent_plants_stays_finite() {
    for force_loop in [ForceLoopKind::Flow, ForceLoopKind::Backstepping] {
        let config = loop_config(force_loop, "[sim]\nduration = 2.0\n");
        let roads: Vec<RoadScenarios> = [RoadKind::Bump, RoadKind::Random]
            .into_iter()
            .map(|r| config.road_scenarios(r).unwrap())
            .collect();
        let controllers = [
            (ControllerKind::Lqr, config.gains),
            (ControllerKind::Pid, config.gains),
        ];
        // sigma, beta and gamma_s of the actuator (with Ms, Ks, Cs, Kt) within +-20 %
        let d = draws(7, 24, 0.2).unwrap();
        let cells = robustness(
            &config.controller_design(),
            &roads,
            &controllers,
            &d,
            &Default::default(),
        )
        .expect("never stopped");
        for cell in cells {
            assert!(
                cell.runs.iter().all(Option::is_some),
                "{} through {force_loop} on {}: a perturbed plant diverged",
                cell.kind,
                cell.road
            );
        }
    }
}

/// LQR through adaptive backstepping, checking the estimates against their box at every sample.
struct Watched {
    inner: Cascade<Lqr, f64>,
    samples: usize,
}

impl Controller for Watched {
    fn update(&mut self, x: &State) -> Command {
        self.update_on_road(x, 0.0)
    }
    fn update_on_road(&mut self, x: &State, road_m: f64) -> Command {
        let command = self.inner.update_on_road(x, road_m);
        let ForceLoop::Backstepping(b) = &self.inner.inner else {
            unreachable!("built with backstepping")
        };
        let (lo, hi) = b.bounds();
        for (k, e) in b.estimates().iter().enumerate() {
            assert!(
                (lo[k]..=hi[k]).contains(e),
                "estimate {k} = {e} left [{}, {}] at sample {}",
                lo[k],
                hi[k],
                self.samples
            );
        }
        self.samples += 1;
        command
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}

#[test]
fn adaptation_keeps_its_estimates_within_the_projection_on_a_600_s_random_road() {
    let config = config_with(
        "[sim]\nduration = 600.0\nts = 1e-3\n[force_loop]\nkind = \"backstepping\"\nadapt = true\n",
    );
    let design = config.controller_design();
    let loop_design = ForceLoopDesign {
        gains: design.force_loop,
        actuator: design.nominal_actuator,
        vehicle: design.nominal_vehicle,
        u_max_v: design.u_max_v,
        ts_s: design.ts_s,
    };
    let mut controller = Watched {
        inner: Cascade {
            outer: Lqr::new(&config.gains, &config.vehicle, config.timing.ts_s),
            inner: ForceLoop::Backstepping(Backstepping::new(&loop_design)),
        },
        samples: 0,
    };
    // a plant the controller does not know: the actuator 20 % off its nominal values
    let mut scenario = config
        .scenario(RoadKind::Random, ControllerKind::Lqr)
        .unwrap();
    let mut actuator = scenario.plant.actuator.unwrap();
    actuator.sigma *= 1.2;
    actuator.beta_1_s *= 0.8;
    actuator.gamma_s *= 0.8;
    scenario.plant.actuator = Some(actuator);
    let m = susp::scenario::run(&scenario, &mut controller, &mut susp::sim::Nothing).unwrap();
    assert_eq!(controller.samples, 600_001);
    assert!(m.rms_body_accel_m_s2.is_finite());
    // the estimates moved (adaptation is on) and stayed in the box (checked each sample)
    let ForceLoop::Backstepping(b) = &controller.inner.inner else {
        unreachable!()
    };
    let moved = b.estimates();
    let still = Backstepping::<f64>::new(&loop_design).estimates();
    assert!(moved.iter().zip(still).any(|(a, b)| *a != b), "{moved:?}");
}

#[test]
fn a_bad_force_loop_gain_is_refused_naming_its_key() {
    for (text, key) in [
        ("[force_loop]\nk_f = -1.0\n", "force_loop.k_f"),
        ("[force_loop]\nk_v = nan\n", "force_loop.k_v"),
        ("[force_loop]\nhorizon = 9.0\n", "force_loop.horizon"),
        ("[force_loop]\nkind = \"pd\"\n", "force_loop.kind"),
        ("[force_loop]\nkf = 1.0\n", "force_loop.kf"),
    ] {
        let err = config::from_str(text).unwrap_err().to_string();
        assert!(err.contains(key), "{text:?}: {err}");
    }
    assert_eq!(
        config_with("").force_loop.kind,
        ForceLoopKind::Pid,
        "the paper's loop by default"
    );
}

/// The rows of a CSV file, split on commas, header first.
fn csv_rows(path: &std::path::Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// `compare --force-loops pid,flow` runs every active law through both loops: one CSV row per
/// road, law and loop (a `force_loop` column, empty for passive), each with the bits of the
/// same law compared alone through that loop (`--force-loop`), in compare.csv and robust.csv;
/// one set of figures per loop.
#[test]
fn compare_force_loops_gives_one_row_per_law_and_loop_with_the_one_loop_bits() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        assert_cmd::Command::cargo_bin("susp")
            .unwrap()
            .args(["compare", "--roads", "bump", "--controllers", "lqr,smc"])
            .args(["--duration", "0.5", "--uncertainty", "3", "--out"])
            .arg(&out)
            .args(extra)
            .assert()
            .success();
        out
    };
    let both = run("both", &["--force-loops", "pid,flow"]);
    let alone = [
        ("pid", run("pid", &[])),
        ("flow", run("flow", &["--force-loop", "flow"])),
    ];
    for file in ["compare.csv", "robust.csv"] {
        let rows = csv_rows(&both.join(file));
        assert_eq!(rows[0][..3], ["road", "controller", "force_loop"], "{file}");
        let laws: Vec<(&str, &str)> = rows[1..]
            .iter()
            .map(|r| (r[1].as_str(), r[2].as_str()))
            .collect();
        assert_eq!(
            laws,
            [
                ("passive", ""),
                ("lqr", "pid"),
                ("lqr", "flow"),
                ("smc", "pid"),
                ("smc", "flow")
            ],
            "{file}: passive once, then each law through each loop"
        );
        for row in &rows[1..] {
            let loop_name = if row[2].is_empty() {
                "pid"
            } else {
                row[2].as_str()
            };
            let single = csv_rows(
                &alone
                    .iter()
                    .find(|(l, _)| *l == loop_name)
                    .unwrap()
                    .1
                    .join(file),
            );
            assert_eq!(single[0][..2], rows[0][..2]);
            assert_eq!(
                single[0][2..],
                rows[0][3..],
                "{file}: the same columns after force_loop"
            );
            let same = single
                .iter()
                .find(|r| r[0] == row[0] && r[1] == row[1])
                .unwrap_or_else(|| panic!("{file}: no {} row alone", row[1]));
            assert_eq!(
                same[2..],
                row[3..],
                "{file}: {} through {loop_name}",
                row[1]
            );
        }
    }
    // the flow loop changes the numbers (else the test above proves nothing)
    let compare = csv_rows(&both.join("compare.csv"));
    assert_ne!(
        compare[2][3..],
        compare[3][3..],
        "lqr through pid and through flow"
    );
    for name in ["compare-bump", "compare-bars", "compare-robust"] {
        for l in ["pid", "flow"] {
            assert!(
                both.join(format!("{name}-{l}.png")).is_file(),
                "{name}-{l}.png"
            );
        }
        assert!(!both.join(format!("{name}.png")).exists(), "{name}.png");
    }
}

/// `--force-loop` (one loop for every run) and `--force-loops` (several side by side) do not go
/// together: bad input, exit 2, nothing written.
#[test]
fn force_loop_with_force_loops_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .args([
            "compare",
            "--force-loop",
            "flow",
            "--force-loops",
            "pid,flow",
            "--out",
        ])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicates::str::contains("--force-loops"));
    assert!(!out.exists());
    assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .args(["compare", "--force-loops", "pid,valve", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicates::str::contains("valve"));
}

/// `--force-loop` reaches every subcommand that runs the hydraulic actuator: `tune` tunes
/// through it (and its gains file says so) and `limit` measures its `--controllers` through it.
#[test]
fn tune_and_limit_run_through_the_force_loop_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str], name: &str| {
        let out = dir.path().join(name);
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
    };
    let tune = [
        "tune",
        "--road",
        "bump",
        "--cycles",
        "1",
        "--colony",
        "4",
        "--duration",
        "0.5",
    ];
    let (pid, _) = run(&tune, "tune-pid");
    let (flow, _) = run(
        &[&tune[..], &["--force-loop", "flow"]].concat(),
        "tune-flow",
    );
    let gains = |dir: &std::path::Path| std::fs::read_to_string(dir.join("gains.toml")).unwrap();
    assert!(!gains(&pid).contains("force loop"), "{}", gains(&pid));
    assert!(
        gains(&flow).contains("tuned through the `flow` force loop"),
        "{}",
        gains(&flow)
    );
    let cost = |text: String| {
        text.lines()
            .find(|l| l.starts_with("# roads:"))
            .unwrap()
            .split("cost ")
            .nth(1)
            .unwrap()
            .to_string()
    };
    assert_ne!(
        cost(gains(&pid)),
        cost(gains(&flow)),
        "the search ran through another loop"
    );

    let limit = ["limit", "--controllers", "lqr", "--points", "3"];
    let (_, through_pid) = run(&limit, "limit-pid");
    let (_, through_flow) = run(
        &[&limit[..], &["--force-loop", "flow"]].concat(),
        "limit-flow",
    );
    let lqr_row = |text: &str| {
        text.lines()
            .find(|l| l.contains("lqr"))
            .unwrap()
            .to_string()
    };
    assert_ne!(lqr_row(&through_pid), lqr_row(&through_flow));
}
