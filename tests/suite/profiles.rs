//! Measured road profiles against the rest of the crate: the bump written as a profile
//! reproduces the bump run, a random road written as one keeps its PSD, and the example file
//! of `configs/` is what its generator writes.

use std::path::Path;

use susp::config;
use susp::control::ControllerKind;
use susp::metrics::{Metrics, MetricsAccumulator};
use susp::road::fft::welch_psd;
use susp::road::profile::{
    EXAMPLE_ROWS, MAX_PROFILE_BYTES, ProfileRoad, example_profile_csv, write_profile_csv,
};
use susp::road::{RandomRoad, RandomRoadParams, Road, RoadKind};
use susp::sim::{Nothing, Timing, simulate_plant};

/// Runs `kind` on `road` for `duration_s` with the default configuration.
fn metrics_on<R: Road>(road: &R, kind: ControllerKind, duration_s: f64) -> Metrics {
    let config = config::from_str("").unwrap();
    let plant = config.plant(kind);
    let timing = Timing {
        duration_s,
        ..config.timing
    };
    let mut controller = config.controller(kind, &config.gains);
    let mut acc =
        MetricsAccumulator::new(&plant, timing.dt_s, config.rattle_space_m, config.u_max_v)
            .unwrap();
    simulate_plant(
        &plant,
        road,
        &mut controller,
        &timing,
        &config.limits,
        &mut acc,
    )
    .unwrap();
    acc.finish()
}

/// The bump written as a profile reproduces the passive bump run's metrics within the
/// interpolation error, and converges at its order.
///
/// Interpolation error of the road: `max|z''| dx^2 / 8` with `z'' = (h/2) (2 pi / L)^2` for
/// the cosine bump: at dx = 1 cm, 0.025 * 6.32 * 1e-4 / 8 = 2.0e-6 m, 4e-5 of the 5 cm bump
/// (the bump's ends, 1 m and 3.5 m, are samples, so its support is exact). The linear
/// passive plant maps that to metric errors of the same relative order: measured 4.5e-5 at
/// 1 cm (worst measure, the VDV), falling 4x per halving of dx. The test allows 1e-4 at
/// 1 cm and asks a ratio in [3, 5] from 1 cm to 5 mm.
///
/// The active loops are not held to this: their switching laws amplify a 2 um road change
/// into metric changes of 5-30 % (measured for pid, stsmc and fstsmc at dx from 1.25 mm to
/// 2 cm, not falling with dx), a sensitivity of the closed loop, not of the profile.
#[test]
fn bump_profile_reproduces_the_passive_bump_run() {
    let config = config::from_str("").unwrap();
    let bump = config.bump;
    let duration_s = config.timing_for(RoadKind::Bump).duration_s;
    let kind = ControllerKind::Passive;
    let reference = susp::scenario::run(
        &config.scenario(RoadKind::Bump, kind).unwrap(),
        &mut config.controller(kind, &config.gains),
        &mut Nothing,
    )
    .unwrap();
    let mut worst_errors = Vec::new();
    for dx in [0.01, 0.005] {
        let rows = (duration_s * bump.speed_m_s / dx).round() as usize + 1;
        let mut text = Vec::new();
        write_profile_csv(&mut text, &bump, bump.speed_m_s, dx, rows).unwrap();
        let loaded =
            ProfileRoad::from_csv_bytes("bump.csv", &text, Some(bump.speed_m_s), 0.0).unwrap();
        assert!(loaded.warnings.is_empty());
        let profile = loaded.road;
        assert!(
            (profile.duration_s() - duration_s).abs() < 1e-12,
            "the run length defaults to the profile"
        );
        // the interpolation error bound, checked on a fine grid (and nearly reached)
        let bound =
            0.5 * bump.height_m * (std::f64::consts::TAU / bump.length_m).powi(2) * dx * dx / 8.0;
        let worst_road = (0..30_000)
            .map(|i| i as f64 * 1e-4)
            .map(|t| (profile.height(t) - bump.height(t)).abs())
            .fold(0.0, f64::max);
        assert!(
            worst_road <= bound * (1.0 + 1e-6) && worst_road > 0.5 * bound,
            "{worst_road} vs {bound}"
        );
        let got = metrics_on(&profile, kind, profile.duration_s());
        let mut worst = 0.0f64;
        for ((info, want), (_, have)) in reference.values().zip(got.values()) {
            let (key, want) = (info.key, &want);
            // measures that are 0 in passive (actuator, valve) must stay 0
            if *want == 0.0 {
                assert_eq!(have, 0.0, "{key}");
                continue;
            }
            worst = worst.max((have - want).abs() / want.abs());
        }
        worst_errors.push(worst);
    }
    assert!(worst_errors[0] < 1e-4, "{worst_errors:?}");
    let ratio = worst_errors[0] / worst_errors[1];
    assert!((3.0..=5.0).contains(&ratio), "{worst_errors:?}");
}

/// Worst relative error of the octave means of `psd / target` over [lo, hi].
fn worst_octave(psd: &[(f64, f64)], target: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let mut worst = 0.0f64;
    let mut a = lo;
    while 2.0 * a <= hi * (1.0 + 1e-12) {
        let r: Vec<f64> = psd
            .iter()
            .filter(|(n, _)| *n >= a && *n < 2.0 * a)
            .map(|(n, s)| s / target(*n))
            .collect();
        assert!(r.len() >= 4);
        worst = worst.max((r.iter().sum::<f64>() / r.len() as f64 - 1.0).abs());
        a *= 2.0;
    }
    worst
}

/// 20 km of the default random road written as a profile every 12.5 cm (160 001 rows,
/// 4.6 MB, under the cap) and read back has the target PSD in octave bins over
/// [2 n_min, n_max / 2] within 12 %: 156 half-overlapping 256 m segments, so the lowest
/// octave (6 bins) scatters by about 1/sqrt(4 * 80) = 6 % for a Gaussian road, less with
/// the road's fixed amplitudes; a doubled target (100 % off) fails it.
#[test]
fn random_road_profile_reproduces_its_psd() {
    let p = RandomRoadParams {
        seed: 2024,
        ..Default::default()
    };
    let length_m = 20_000.0;
    let road = RandomRoad::new(&p, length_m / p.speed_m_s).unwrap();
    let dx = 0.125;
    let rows = (length_m / dx) as usize + 1;
    let mut text = Vec::new();
    write_profile_csv(&mut text, &road, p.speed_m_s, dx, rows).unwrap();
    assert!((text.len() as u64) < MAX_PROFILE_BYTES);
    let profile = ProfileRoad::from_csv_bytes("random.csv", &text, Some(p.speed_m_s), 0.0)
        .unwrap()
        .road;
    let x: Vec<f64> = (0..rows - 1)
        .map(|i| profile.height(i as f64 * dx / p.speed_m_s))
        .collect();
    // the road's fade-in makes z0 = 0, so the samples are the road's own
    for (i, h) in x.iter().enumerate().step_by(997) {
        assert_eq!(*h, road.height(i as f64 * dx / p.speed_m_s), "row {i}");
    }
    let psd = welch_psd(&x, dx, 2048);
    let target = |n: f64| p.phi_n0_m3 * (n / p.n0_cycles_per_m).powf(-p.waviness);
    let (lo, hi) = (2.0 * p.n_min_cycles_per_m, p.n_max_cycles_per_m / 2.0);
    let err = worst_octave(&psd, target, lo, hi);
    assert!(err < 0.12, "worst octave {err}");
    assert!(worst_octave(&psd, |n| 2.0 * target(n), lo, hi) > 0.12);
}

/// `configs/road-profile-example.csv` is what [`example_profile_csv`] writes. To
/// regenerate it after a deliberate change: `SUSP_WRITE_EXAMPLE=1 cargo test
/// --test suite example_profile`.
#[test]
fn example_profile_file_matches_its_generator() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/configs/road-profile-example.csv"
    );
    let want = example_profile_csv();
    if std::env::var_os("SUSP_WRITE_EXAMPLE").is_some() {
        std::fs::write(path, &want).unwrap();
    }
    let have = std::fs::read_to_string(path).unwrap();
    assert!(
        have == want,
        "{path} differs from example_profile_csv(); see this test's doc"
    );
    let loaded = ProfileRoad::from_csv_file(Path::new(path), Some(20.0), 0.0).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    assert_eq!(loaded.road.len(), EXAMPLE_ROWS);
    assert!((loaded.road.duration_s() - 3.0).abs() < 1e-12);
}
