//! Tests: `lqr` with road preview (`[preview]`): the sampled LQ preview design through the run
//! loop against its predicted stationary RMS values, no preview giving today's `lqr` bits, the
//! preview sensor's noise, the lanes, and the configuration's errors.

use susp::analysis::measured_rms;
use susp::analysis::preview::PreviewProblem;
use susp::analysis::{H2Problem, LqrWeights};
use susp::config;
use susp::control::ControllerKind;
use susp::metrics::Metrics;
use susp::road::RoadKind;
use susp::robust::draws;

use super::batching::lanes_give_the_scalar_bits;
use susp::scenario::run;
use susp::sim::Nothing;

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

fn lqr_metrics(text: &str, road: RoadKind) -> Metrics {
    let config = config::from_str(text).unwrap();
    let scenario = config.scenario(road, ControllerKind::Lqr).unwrap();
    let mut controller = config.controller(ControllerKind::Lqr, &config.gains);
    run(&scenario, &mut controller, &mut Nothing).unwrap()
}

/// Preview `lqr` on the ideal actuator is the sampled loop the preview analysis solves, so its
/// RMS values on the random road are the predicted stationary ones (white road velocity), within
/// the errors of a finite record and of the road's band. 400 s at dt = Ts = 1 ms, T = 0.2 s (200
/// preview samples). The preview makes the deflection depend on the road's slowest waves: on
/// the default band (0.011 to 2.83 cycles/m) it measures -12.6 % against the white-road
/// prediction, -1.4 % with the band opened down to 0.002 cycles/m; opened up to 10 cycles/m
/// too, the three outputs measure acceleration +1.1 %, tyre load -1.6 %, deflection -0.6 %
/// (tolerance 4 %, as the causal test's). Against causal lqr on the same road: 20 % less RMS
/// acceleration and 36 % less RMS tyre load.
#[test]
fn preview_lqr_on_the_ideal_actuator_measures_its_predicted_stationary_rms() {
    let base = "[actuator]\nkind = \"ideal\"\n[sim]\ndt = 1e-3\nts = 1e-3\nduration = 400\n\
                [road.random]\nn_min = 0.002\nn_max = 10\n";
    let text = format!("{base}[preview]\ntime_s = 0.2\n");
    let measured = measured_rms(&lqr_metrics(&text, RoadKind::Random));
    let config = config::from_str(&text).unwrap();
    let h2 = H2Problem::new(&config.vehicle, &config.random).unwrap();
    let predicted = PreviewProblem::new(&h2, 1e-3, 0.2)
        .unwrap()
        .design(&LqrWeights::default())
        .unwrap()
        .rms;
    eprintln!("measured {measured:?}\npredicted {predicted:?}");
    for (name, m, p) in [
        ("acc", measured.body_accel_m_s2, predicted.body_accel_m_s2),
        ("tyre", measured.tyre_load_ratio, predicted.tyre_load_ratio),
        ("defl", measured.deflection_m, predicted.deflection_m),
    ] {
        assert!(rel(m, p) < 0.04, "{name}: measured {m} vs predicted {p}");
    }
    let causal = measured_rms(&lqr_metrics(base, RoadKind::Random));
    assert!(measured.body_accel_m_s2 < 0.85 * causal.body_accel_m_s2);
    assert!(measured.tyre_load_ratio < 0.8 * causal.tyre_load_ratio);
}

#[test]
fn no_preview_is_todays_lqr_to_the_bit() {
    // time_s = 0, and a preview shorter than half a sample (0 samples), run today's law
    let bits = |m: &Metrics| m.values().map(|(_, v)| v.to_bits()).collect::<Vec<_>>();
    for road in [RoadKind::Bump, RoadKind::Random] {
        let today = bits(&lqr_metrics("[sim]\nduration = 1\n", road));
        for preview in ["time_s = 0", "time_s = 4e-5", "time_s = 0\nnoise_m = 0.003"] {
            let text = format!("[sim]\nduration = 1\n[preview]\n{preview}\n");
            assert_eq!(
                bits(&lqr_metrics(&text, road)),
                today,
                "{preview} on {road:?}"
            );
        }
        // and a preview changes the run
        let text = "[sim]\nduration = 1\n[preview]\ntime_s = 0.05\n";
        assert_ne!(bits(&lqr_metrics(text, road)), today);
    }
}

/// The benefit falls as the preview's height error grows. 0.2 s of preview, measured points
/// every 0.1 m at 20 m/s, on the ideal actuator on 10 s of the random road at the default
/// 0.1 ms: RMS acceleration 0.531 (exact), 0.557 (1 mm), 0.677 (3 mm), 1.39 (10 mm) m/s^2
/// against causal lqr's 0.701: at about 3.5 mm of noise the preview designed for an exact
/// road is no better than none.
#[test]
fn the_preview_is_worth_less_as_its_noise_grows() {
    let accel = |noise: &str| {
        let text = format!(
            "[actuator]\nkind = \"ideal\"\n[preview]\ntime_s = 0.2\nspacing_m = 0.1\nnoise_m = {noise}\n"
        );
        lqr_metrics(&text, RoadKind::Random).rms_body_accel_m_s2
    };
    let causal =
        lqr_metrics("[actuator]\nkind = \"ideal\"\n", RoadKind::Random).rms_body_accel_m_s2;
    let a: Vec<f64> = ["0", "0.001", "0.003", "0.01"]
        .iter()
        .map(|n| accel(n))
        .collect();
    eprintln!("{a:?} vs causal {causal}");
    for w in a.windows(2) {
        assert!(w[1] > w[0], "{a:?}");
    }
    assert!(
        a[0] < 0.8 * causal && a[2] < causal && a[3] > causal,
        "{a:?} vs {causal}"
    );
}

#[test]
fn the_lanes_give_the_scalar_bits_with_preview() {
    // preview lqr with a noisy, spaced sensor on both actuators, 11 Monte Carlo plants (a last
    // partial group on 4 and 8 lanes), every instruction set, 1 and 2 threads
    for actuator in ["hydraulic", "ideal"] {
        let config = config::from_str(&format!(
            "[actuator]\nkind = \"{actuator}\"\n[sim]\nduration = 0.5\n\
             [preview]\ntime_s = 0.05\nnoise_m = 0.002\nspacing_m = 0.1\n"
        ))
        .unwrap();
        let roads = vec![config.road_scenarios(RoadKind::Random).unwrap()];
        let controllers = vec![(ControllerKind::Lqr, config.gains)];
        let d = draws(3, 11, 0.5).unwrap();
        let bits = lanes_give_the_scalar_bits(&config, &roads, &controllers, &d, actuator);
        assert!(
            bits[0].2.iter().all(Option::is_some),
            "{actuator}: every draw ran"
        );
    }
}

#[test]
fn the_preview_settings_are_checked_naming_the_key() {
    for (text, key, what) in [
        ("[preview]\ntime_s = 3\n", "preview.time_s", "[0, 2]"),
        ("[preview]\ntime_s = -0.1\n", "preview.time_s", "[0, 2]"),
        (
            "[preview]\ntime_s = 0.1\ndistance_m = 2\n",
            "preview.distance_m",
            "not both",
        ),
        (
            "[preview]\ndistance_m = 100\n",
            "preview.distance_m",
            "at most 2 s",
        ),
        ("[preview]\nnoise_m = -1\n", "preview.noise_m", ">= 0"),
        ("[preview]\nspacing_m = 0\n", "preview.spacing_m", "> 0"),
        ("[preview]\ncamera = 1\n", "camera", ""),
    ] {
        let e = config::from_str(text).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(what), "{text}: {e}");
    }
    // distance_m is a time at road.random.v
    let c = config::from_str("[road.random]\nv = 25\n[preview]\ndistance_m = 5\n").unwrap();
    assert_eq!(c.preview.time_s, 0.2);
}

/// The half car's metrics of `kind` on `road` under `text`.
fn half_car_metrics(text: &str, road: RoadKind, kind: ControllerKind) -> Metrics {
    let config = config::from_str(text).unwrap();
    let tracks = config.wheel_tracks::<2>(road).unwrap();
    let scenario = config.car_scenario(road, tracks, kind);
    let mut controller = config.car_controller(&scenario, kind, &config.gains);
    scenario.run(&mut controller, &mut Nothing).unwrap()
}

/// The half car's centralized lqr with the rear wheel's preview from the front
/// (`[preview] rear_from_front`) on the ideal actuators is the sampled loop of
/// `analysis::car_preview`: 400 s of the random road (band opened as above) at dt = Ts = 1 ms,
/// the wheelbase 2.776 m at 20 m/s a preview of 138 samples, against the predicted stationary
/// RMS values. Against the causal centralized lqr at the same weights the rear's preview lowers
/// the seat's vibration total and the pitch.
#[test]
fn the_half_cars_rear_preview_from_the_front_measures_its_predicted_stationary_rms() {
    use susp::analysis::car::CarLqrWeights;
    use susp::analysis::car_preview::HalfCarPreview;
    let base = "[vehicle]\nmodel = \"half\"\n[actuator]\nkind = \"ideal\"\n[controller]\nkind = \"lqr\"\n\
                [sim]\ndt = 1e-3\nts = 1e-3\nduration = 400\n[road.random]\nn_min = 0.002\nn_max = 10\n";
    let text = format!("{base}[preview]\nrear_from_front = true\n");
    let m = half_car_metrics(&text, RoadKind::Random, ControllerKind::Lqr);
    let c = m.car.unwrap();
    let config = config::from_str(&text).unwrap();
    let h =
        HalfCarPreview::new(&config.car::<2>(ControllerKind::Lqr), &config.random, 1e-3).unwrap();
    assert_eq!(h.delay_steps, 138);
    let g = &config.gains;
    let w = CarLqrWeights::new(g.lqr_rho_tyre, g.lqr_rho_defl, 2);
    let predicted = h.rms(&h.design(&w, h.steps(0, true)).unwrap()).unwrap();
    let causal_predicted = h.rms(&h.design(&w, h.steps(0, false)).unwrap()).unwrap();
    eprintln!(
        "measured seat {} pitch {} tyres {:?} defl {:?}\npredicted {predicted:?}\ncausal {causal_predicted:?}",
        m.rms_body_accel_m_s2, c.rms_pitch_accel_rad_s2, c.rms_tire_load_ratio, c.rms_susp_defl_m
    );
    let near = |got: f64, want: f64, what: &str| {
        assert!(
            rel(got, want) < 0.04,
            "{what}: measured {got} predicted {want}"
        );
    };
    near(m.rms_body_accel_m_s2, predicted.seat_accel_m_s2, "seat");
    near(
        c.rms_pitch_accel_rad_s2,
        predicted.pitch_accel_rad_s2,
        "pitch",
    );
    for i in 0..2 {
        near(
            c.rms_tire_load_ratio[i],
            predicted.tyre_load_ratio[i],
            "tyre",
        );
        near(
            c.rms_susp_defl_m[i],
            predicted.deflection_m[i],
            "deflection",
        );
    }
    let causal = half_car_metrics(base, RoadKind::Random, ControllerKind::Lqr);
    let cc = causal.car.unwrap();
    eprintln!(
        "causal: seat {} pitch {} a_v {} tyres {:?}; preview a_v {}",
        causal.rms_body_accel_m_s2,
        cc.rms_pitch_accel_rad_s2,
        cc.vibration_total_m_s2,
        cc.rms_tire_load_ratio,
        c.vibration_total_m_s2
    );
    assert!(c.rms_pitch_accel_rad_s2 < 0.9 * cc.rms_pitch_accel_rad_s2);
    assert!(c.vibration_total_m_s2 < cc.vibration_total_m_s2);
}

#[test]
fn the_rear_preview_is_the_cars_and_runs_through_its_centralized_lqr() {
    let e = config::from_str("[preview]\nrear_from_front = true\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("preview.rear_from_front") && e.contains("vehicle.model = \"half\""),
        "{e}"
    );
    let full = config::from_str("[vehicle]\nmodel = \"full\"\n[preview]\nrear_from_front = true\n")
        .unwrap();
    assert!(full.car_support_problem("simulate").is_none());
    let per_corner = config::from_str(
        "[vehicle]\nmodel = \"half\"\n[controller]\nlqr = \"per-corner\"\n[preview]\nrear_from_front = true\n",
    )
    .unwrap();
    let why = per_corner.car_support_problem("simulate").unwrap();
    assert!(why.contains("centralized"), "{why}");
    // written back only when set, and read again
    let config =
        config::from_str("[vehicle]\nmodel = \"half\"\n[preview]\nrear_from_front = true\n")
            .unwrap();
    assert!(config.to_toml().contains("rear_from_front = true"));
    assert!(
        config::from_str(&config.to_toml())
            .unwrap()
            .preview
            .rear_from_front
    );
    assert!(
        !config::from_str("")
            .unwrap()
            .to_toml()
            .contains("rear_from_front")
    );
    assert!(config.car_support_problem("simulate").is_none());
}

#[test]
fn the_half_cars_lqr_without_a_sample_of_preview_keeps_its_bits() {
    // a camera shorter than half a sample, and no preview at all, run the continuous
    // centralized lqr; the rear's preview from the front changes the run
    let bits = |m: &Metrics| m.values().map(|(_, v)| v.to_bits()).collect::<Vec<_>>();
    let base = "[vehicle]\nmodel = \"half\"\n[sim]\nduration = 1\n";
    for road in [RoadKind::Bump, RoadKind::Random] {
        let today = bits(&half_car_metrics(base, road, ControllerKind::Lqr));
        let short = format!("{base}[preview]\ntime_s = 4e-5\nnoise_m = 0.003\n");
        assert_eq!(
            bits(&half_car_metrics(&short, road, ControllerKind::Lqr)),
            today
        );
        let wheelbase = format!("{base}[preview]\nrear_from_front = true\n");
        assert_ne!(
            bits(&half_car_metrics(&wheelbase, road, ControllerKind::Lqr)),
            today
        );
        // the other laws ignore it
        let fstsmc = bits(&half_car_metrics(base, road, ControllerKind::Fstsmc));
        assert_eq!(
            bits(&half_car_metrics(&wheelbase, road, ControllerKind::Fstsmc)),
            fstsmc
        );
    }
}

/// The full car's rear wheels preview their own track's road from their front wheels (the left
/// and right tracks of the default random road): 20 s on ideal actuators at 1 ms, against the
/// causal centralized lqr at the same weights, both rear tyres' RMS loads fall (on the half car
/// by 41 %, docs/preview.md) and the run changes; the front wheels' windows are empty without
/// a camera.
#[test]
fn the_full_cars_rear_wheels_preview_their_tracks_from_the_front() {
    let full_car_metrics = |text: &str| -> Metrics {
        let config = config::from_str(text).unwrap();
        let tracks = config.wheel_tracks::<4>(RoadKind::Random).unwrap();
        let scenario = config.car_scenario(RoadKind::Random, tracks, ControllerKind::Lqr);
        let mut controller = config.car_controller(&scenario, ControllerKind::Lqr, &config.gains);
        scenario.run(&mut controller, &mut Nothing).unwrap()
    };
    let base = "[vehicle]\nmodel = \"full\"\n[actuator]\nkind = \"ideal\"\n[controller]\nkind = \"lqr\"\n\
                [sim]\ndt = 1e-3\nts = 1e-3\nduration = 20\n";
    let causal = full_car_metrics(base).car.unwrap();
    let preview = full_car_metrics(&format!("{base}[preview]\nrear_from_front = true\n"))
        .car
        .unwrap();
    eprintln!("causal {causal:?}\npreview {preview:?}");
    for rear in [2, 3] {
        assert!(
            preview.rms_tire_load_ratio[rear] < 0.9 * causal.rms_tire_load_ratio[rear],
            "corner {rear}: {} against {}",
            preview.rms_tire_load_ratio[rear],
            causal.rms_tire_load_ratio[rear]
        );
    }
    assert_ne!(preview, causal);
}
