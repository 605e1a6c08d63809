//! The car's lanes against the car's scalar run, bit for bit, on every instruction set this CPU
//! has (each one forced, as `SUSP_ISA` or `--lanes` would).

use super::*;
use crate::config::{self, Config};
use crate::model::car::CarModel;
use crate::road::RoadKind;
use crate::road::wheels::WheelTracks;
use crate::scenario::car::{CarPlant, CarState};
use crate::sim::Nothing;

/// The scalar run of `spec` on `tracks`: the scenario of `config` with the lane's car, driven
/// by the controller [`Config::car_controller`] builds for one run (the command's path).
fn scalar_run<const C: usize>(
    config: &Config,
    tracks: &WheelTracks<C>,
    timing: &Timing,
    limits: &Limits,
    spec: &CarLaneSpec<C>,
) -> Result<Metrics, Divergence>
where
    CarDynamics<f64, C>: CarPlant<C>,
    WheelTracks<C>: WheelRoad<[f64; C]>,
    [f64; C]: Default,
    Decentralized<f64, AnyController, C>: Controller<f64, CarState<C>, [f64; C], [f64; C]>,
{
    // the configuration of the lane's design (a lane without a valve limit: one without
    // `u_max`), which must then build the lane's designs
    let mut config = config.clone();
    config.u_max_v = spec.designs[0].u_max_v;
    let design = config.controller_design();
    for (c, d) in spec.designs.iter().enumerate() {
        assert_eq!(
            *d,
            corner_design(&design, &spec.car.corners[c]),
            "corner {c}"
        );
    }
    let mut scenario = config.car_scenario(RoadKind::Bump, tracks.clone(), spec.kind);
    scenario.car = spec.car.clone();
    scenario.timing = *timing;
    scenario.limits = *limits;
    scenario.u_max_v = spec.u_max_v;
    scenario.rattle_space_m = spec.rattle_space_m;
    let mut controller = config.car_controller(&scenario, spec.kind, &spec.gains);
    scenario.run(&mut controller, &mut Nothing)
}

/// Every number of an outcome, as its exact text (`{:?}` of an f64 is its shortest round trip,
/// so two values print alike exactly when their bits are equal, -0 included).
fn bits(outcome: &Result<Metrics, Divergence>) -> String {
    format!("{outcome:?}")
}

/// The instruction sets to test; says which this CPU lacks.
fn available_isas() -> Vec<Isa> {
    Isa::ALL
        .into_iter()
        .filter(|isa| {
            let ok = isa.is_available();
            if !ok {
                eprintln!("skipping {}: not available on this CPU", isa.name());
            }
            ok
        })
        .collect()
}

/// Runs `lanes` on every available instruction set and checks each lane against its scalar
/// run, bit for bit; returns the scalar outcomes.
fn assert_all_isas_match<const C: usize>(
    config: &Config,
    tracks: &WheelTracks<C>,
    timing: &Timing,
    limits: &Limits,
    lanes: &[CarLaneSpec<C>],
    what: &str,
) -> Vec<Result<Metrics, Divergence>>
where
    CarDynamics<f64, C>: CarPlant<C>,
    CarDynamics<V<2>, C>: Dynamics<V<2>, Input = [V<2>; C], Heights = [f64; C]>,
    CarDynamics<V<4>, C>: Dynamics<V<4>, Input = [V<4>; C], Heights = [f64; C]>,
    CarDynamics<V<8>, C>: Dynamics<V<8>, Input = [V<8>; C], Heights = [f64; C]>,
    WheelTracks<C>: WheelRoad<[f64; C]>,
    [f64; C]: Default,
    Decentralized<f64, AnyController, C>: Controller<f64, CarState<C>, [f64; C], [f64; C]>,
{
    let reference: Vec<_> = lanes
        .iter()
        .map(|s| scalar_run(config, tracks, timing, limits, s))
        .collect();
    let isas = available_isas();
    assert!(isas.len() > 1 || !cfg!(target_arch = "x86_64") || !Isa::Avx2.is_available());
    for isa in isas {
        let batch = run_car_batch_on(isa, tracks, timing, limits, lanes).expect("runs");
        assert_eq!(batch.len(), lanes.len());
        for (lane, (b, r)) in batch.iter().zip(&reference).enumerate() {
            assert_eq!(
                bits(b),
                bits(r),
                "{what}, {}, {}: lane {lane} differs from the scalar run",
                lanes[lane].kind,
                isa.name()
            );
        }
    }
    reference
}

/// A config of `model` (its keys in `extra`).
fn car_config(model: CarModel, extra: &str) -> Config {
    // the lanes run the decentralized controllers: lqr per corner (the centralized lqr runs
    // one scalar run per cell, `Config::car_cells`)
    config::from_str(&format!(
        "[vehicle]\nmodel = \"{model}\"\n[controller]\nlqr = \"per-corner\"\n{extra}"
    ))
    .expect("a car config")
}

/// Lane `i`'s variation of `base`: another body (mass, inertias, the axles' split of one
/// wheelbase, the seat), other corners (spring, damper) and other gains.
fn varied<const C: usize>(config: &Config, base: &CarLaneSpec<C>, i: usize) -> CarLaneSpec<C> {
    let f = 1.0 + 0.07 * i as f64;
    let mut body = base.car.body;
    body.mass_kg *= f;
    body.pitch_inertia_kg_m2 *= 2.0 - f.min(1.9);
    body.roll_inertia_kg_m2 *= f;
    // the same wheelbase (the tracks' delay), split otherwise
    body.front_axle_m += 0.03 * i as f64;
    body.rear_axle_m -= 0.03 * i as f64;
    body.seat_left_m -= 0.05 * i as f64;
    let corners = std::array::from_fn(|c| {
        let mut v = base.car.corners[c].vehicle;
        v.spring_n_m *= 1.0 + 0.03 * (i + c) as f64;
        v.damping_n_s_m *= 1.0 - 0.02 * i as f64;
        v
    });
    let actuators = std::array::from_fn(|c| base.car.corners[c].actuator);
    let car = Car::with_actuators(body, corners, actuators);
    let mut gains = base.gains;
    gains.c *= f;
    gains.kp *= 2.0 - f.min(1.9);
    gains.body_kp *= f;
    gains.lqr_rho_tyre *= f;
    let design = config.controller_design();
    CarLaneSpec {
        designs: std::array::from_fn(|c| corner_design(&design, &car.corners[c])),
        car,
        gains,
        ..base.clone()
    }
}

fn nominal<const C: usize>(
    config: &Config,
    tracks: &WheelTracks<C>,
    kind: ControllerKind,
) -> CarLaneSpec<C>
where
    CarDynamics<f64, C>: CarPlant<C>,
    WheelTracks<C>: WheelRoad<[f64; C]>,
    [f64; C]: Default,
{
    let scenario = config.car_scenario(RoadKind::Bump, tracks.clone(), kind);
    CarLaneSpec::new(&scenario, kind, config.gains, &config.controller_design())
}

/// The half (C = 2) or full (C = 4) car: passive, fstsmc and lqr each in 11 lanes (a full
/// group and a padded remainder at widths 8 and 4) of different bodies, corners and gains,
/// and the active modes mixed in one group, on the bump and the random road.
fn every_lane_of<const C: usize>(model: CarModel, extra: &str)
where
    CarDynamics<f64, C>: CarPlant<C>,
    CarDynamics<V<2>, C>: Dynamics<V<2>, Input = [V<2>; C], Heights = [f64; C]>,
    CarDynamics<V<4>, C>: Dynamics<V<4>, Input = [V<4>; C], Heights = [f64; C]>,
    CarDynamics<V<8>, C>: Dynamics<V<8>, Input = [V<8>; C], Heights = [f64; C]>,
    WheelTracks<C>: WheelRoad<[f64; C]>,
    [f64; C]: Default,
    Decentralized<f64, AnyController, C>: Controller<f64, CarState<C>, [f64; C], [f64; C]>,
{
    let config = car_config(model, extra);
    for road in [RoadKind::Bump, RoadKind::Random] {
        let tracks = config.wheel_tracks::<C>(road).expect("tracks");
        // past the rear wheels' bump (0.555 s behind the front's) and the random road's fade-in
        let timing = Timing {
            duration_s: 1.0,
            ..config.timing_for(road)
        };
        for kind in [
            ControllerKind::Passive,
            ControllerKind::Fstsmc,
            ControllerKind::Lqr,
        ] {
            let base = nominal(&config, &tracks, kind);
            let lanes: Vec<_> = (0..11).map(|i| varied(&config, &base, i)).collect();
            let what = format!("{model} car, {road} road");
            let reference =
                assert_all_isas_match(&config, &tracks, &timing, &config.limits, &lanes, &what);
            assert!(
                reference.iter().all(Result::is_ok),
                "{what}, {kind} settles"
            );
            // the lanes are different runs
            let m = |i: usize| reference[i].as_ref().unwrap().car.unwrap();
            assert_ne!(m(0), m(10), "{what}, {kind}");
        }
        // the active modes interleaved in one group of lanes (what `compare` runs)
        let kinds = [
            ControllerKind::Fstsmc,
            ControllerKind::Lqr,
            ControllerKind::Pid,
            ControllerKind::Stsmc,
            ControllerKind::Smc,
        ];
        let lanes: Vec<_> = (0..7)
            .map(|i| varied(&config, &nominal(&config, &tracks, kinds[i % 5]), i))
            .collect();
        let what = format!("{model} car, {road} road, modes mixed");
        assert_all_isas_match(&config, &tracks, &timing, &config.limits, &lanes, &what);
    }
}

#[test]
fn the_half_cars_lanes_give_each_cars_scalar_bits_on_every_isa() {
    every_lane_of::<2>(CarModel::Half, "");
}

#[test]
fn the_full_cars_lanes_give_each_cars_scalar_bits_on_every_isa() {
    every_lane_of::<4>(
        CarModel::Full,
        "[road]\nside = \"left\"\n[road.random]\ntracks = \"isotropic\"\n",
    );
}

#[test]
fn a_diverging_car_lane_is_reported_alone_and_leaves_the_others_alone() {
    let config = car_config(CarModel::Full, "[road]\nside = \"left\"\n");
    let tracks = config.wheel_tracks::<4>(RoadKind::Bump).expect("tracks");
    let timing = Timing {
        duration_s: 0.8,
        ..config.timing_for(RoadKind::Bump)
    };
    // positive force feedback without a valve limit runs away; a tight force bound catches it
    let limits = Limits {
        force_n: 3_000.0,
        ..config.limits
    };
    let base = nominal(&config, &tracks, ControllerKind::Fstsmc);
    let mut lanes: Vec<_> = (0..9).map(|i| varied(&config, &base, i)).collect();
    for (lane, kp) in [(2, -50.0), (5, -5.0)] {
        lanes[lane].gains.kp = kp;
        for d in &mut lanes[lane].designs {
            d.u_max_v = None;
        }
        lanes[lane].u_max_v = None;
    }
    let reference = assert_all_isas_match(&config, &tracks, &timing, &limits, &lanes, "divergence");
    let diverged: Vec<usize> = (0..lanes.len())
        .filter(|&i| reference[i].is_err())
        .collect();
    assert_eq!(
        diverged,
        [2, 5],
        "the test needs lanes 2 and 5 alone to diverge"
    );
    let (Err(a), Err(b)) = (&reference[2], &reference[5]) else {
        unreachable!()
    };
    // each is reported with its own run's state (both pass the bound as the bump starts)
    assert_ne!(a.value, b.value, "{a} / {b}");
}

#[test]
fn mixed_structures_empty_batches_and_missing_isas_are_refused_or_handled() {
    let config = car_config(CarModel::Half, "");
    let tracks = config.wheel_tracks::<2>(RoadKind::Bump).expect("tracks");
    let timing = Timing {
        duration_s: 0.01,
        ..config.timing_for(RoadKind::Bump)
    };
    let passive = nominal(&config, &tracks, ControllerKind::Passive);
    let active = nominal(&config, &tracks, ControllerKind::Fstsmc);
    let e = run_car_batch_on(
        Isa::Scalar,
        &tracks,
        &timing,
        &config.limits,
        &[passive.clone(), active.clone()],
    )
    .unwrap_err();
    assert!(matches!(e, BatchError::MixedPlants { lane: 1, .. }), "{e}");
    assert!(
        e.to_string().contains("passive") && e.to_string().contains("hydraulic"),
        "{e}"
    );
    // a passive rear axle is another structure than an active one
    let mut rear_passive = active.clone();
    rear_passive.car.corners[1].actuator = None;
    let e = run_car_batch_on(
        Isa::Scalar,
        &tracks,
        &timing,
        &config.limits,
        &[active.clone(), rear_passive],
    )
    .unwrap_err();
    assert!(e.to_string().contains("some corners"), "{e}");
    assert!(
        run_car_batch_on(Isa::Scalar, &tracks, &timing, &config.limits, &[])
            .unwrap()
            .is_empty()
    );
    for isa in Isa::ALL.into_iter().filter(|i| !i.is_available()) {
        assert_eq!(
            run_car_batch_on(
                isa,
                &tracks,
                &timing,
                &config.limits,
                std::slice::from_ref(&active)
            ),
            Err(BatchError::Unavailable(isa))
        );
    }
    // a coarse step is the comfort filter's error, as for one run
    let coarse = Timing {
        dt_s: 0.01,
        ts_s: 0.01,
        ..timing
    };
    assert!(matches!(
        run_car_batch_on(Isa::Scalar, &tracks, &coarse, &config.limits, &[active]),
        Err(BatchError::Comfort(_))
    ));
}
