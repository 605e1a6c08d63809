//! Tests: the half and full car (`susp::model::car`) against results that do not use its code:
//! decoupled cases that must equal quarter cars, the natural frequencies of a hand-assembled
//! mass-stiffness model, a one-side bump's roll, and the rear wheels' delayed road.

use std::sync::Arc;

use nalgebra::{DMatrix, SymmetricEigen};
use susp::model::car::{Body, Car, CarDynamics};
use susp::model::{Actuation, Dynamics, QuarterCar, QuarterCarDynamics, Vehicle};
use susp::numeric::States;
use susp::road::wheels::WheelTracks;
use susp::road::{Bump, RandomRoad, RandomRoadParams, Road, RoadProfile};
use susp::sim::{Command, Controller, Limits, Observer, Sample, Timing, simulate_plant};

/// A controller that commands nothing (the passive car needs no command).
struct Zero;

impl<S, I: Default> Controller<f64, S, I, I> for Zero {
    fn update(&mut self, _x: &S) -> Command<I> {
        Command::default()
    }
    fn reset(&mut self) {}
}

/// Every step's state.
#[derive(Default)]
struct Record(Vec<Vec<f64>>);

impl<S: States<f64>, I, H> Observer<f64, S, I, H> for Record {
    fn observe(&mut self, s: &Sample<f64, S, I, H>) {
        self.0.push((0..S::LEN).map(|i| s.x[i]).collect());
    }
}

/// A road `delay_s` later.
struct Delayed(Arc<RoadProfile>, f64);

impl Road for Delayed {
    fn height(&self, t_s: f64) -> f64 {
        self.0.height(t_s - self.1)
    }
}

fn timing(duration_s: f64) -> Timing {
    Timing {
        dt_s: 1e-4,
        ts_s: 1e-4,
        duration_s,
    }
}

fn limits() -> Limits {
    Limits::for_force_limit(3464.7)
}

/// A front and a rear corner unlike each other and unlike the paper's, so a swapped index
/// shows.
fn axles() -> (Vehicle, Vehicle) {
    let front = Vehicle {
        unsprung_mass_kg: 45.0,
        spring_n_m: 21_000.0,
        tyre_n_m: 200_000.0,
        damping_n_s_m: 1400.0,
        ..Vehicle::default()
    };
    let rear = Vehicle {
        unsprung_mass_kg: 40.0,
        spring_n_m: 18_000.0,
        tyre_n_m: 180_000.0,
        damping_n_s_m: 1100.0,
        ..Vehicle::default()
    };
    (front, rear)
}

/// A body with a != b and Iyy = M a b (the decoupled case).
fn decoupled_body() -> Body {
    let (m, a, b) = (1300.0, 1.1, 1.6);
    Body {
        mass_kg: m,
        pitch_inertia_kg_m2: m * a * b,
        roll_inertia_kg_m2: 500.0,
        front_axle_m: a,
        rear_axle_m: b,
        track_m: 1.55,
        seat_ahead_m: 0.3,
        seat_left_m: 0.4,
    }
}

fn random_road() -> Arc<RoadProfile> {
    let params = RandomRoadParams {
        speed_m_s: 15.0,
        ..RandomRoadParams::default()
    };
    Arc::new(RoadProfile::Random(RandomRoad::new(&params, 4.0).unwrap()))
}

/// The run of a passive quarter car of `vehicle` on `road`: every step's state.
fn quarter(vehicle: Vehicle, road: &dyn Road, duration_s: f64) -> Vec<Vec<f64>> {
    let plant = QuarterCarDynamics::of(&QuarterCar::passive(vehicle), Default::default());
    let mut record = Record::default();
    simulate_plant(
        &plant,
        road,
        &mut Zero,
        &timing(duration_s),
        &limits(),
        &mut record,
    )
    .unwrap();
    record.0
}

/// The largest |a - b| over the runs' steps, against the largest |b| (relative error).
fn relative_gap(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let gap = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    gap / scale
}

#[test]
fn a_passive_half_car_with_iyy_m_a_b_is_two_quarter_cars() {
    let (front, rear) = axles();
    let body = decoupled_body();
    let car = Car::<2>::new(body, [front, rear], None);
    let (m_half, a, b) = (0.5 * body.mass_kg, body.front_axle_m, body.rear_axle_m);
    assert_eq!(car.corners[0].vehicle.sprung_mass_kg, m_half * b / (a + b));
    assert_eq!(car.corners[1].vehicle.sprung_mass_kg, m_half * a / (a + b));
    let road = random_road();
    let delay_s = (a + b) / 15.0;
    let tracks = WheelTracks::<2> {
        left: road.clone(),
        right: Arc::new(RoadProfile::Flat),
        delay_s,
    };
    let plant = CarDynamics::of(&car, Actuation::Passive);
    let mut record = Record::default();
    simulate_plant(
        &plant,
        &tracks,
        &mut Zero,
        &timing(4.0),
        &limits(),
        &mut record,
    )
    .unwrap();
    let f = quarter(car.corners[0].vehicle, &*road, 4.0);
    let r = quarter(car.corners[1].vehicle, &Delayed(road, delay_s), 4.0);
    // the body side of each corner and its wheel, against the quarter cars' xs and xu
    let corner = |c: usize, i: usize| -> Vec<f64> {
        record
            .0
            .iter()
            .map(|x| {
                let x: [f64; 12] = x.clone().try_into().unwrap();
                plant.corner_state(&x, c)[i]
            })
            .collect()
    };
    let column = |run: &[Vec<f64>], i: usize| -> Vec<f64> { run.iter().map(|x| x[i]).collect() };
    for (c, run) in [(0, &f), (1, &r)] {
        for (i, name) in [(0, "xs"), (1, "vs"), (2, "xu"), (3, "vu")] {
            let gap = relative_gap(&corner(c, i), &column(run, i));
            assert!(gap < 1e-9, "corner {c} `{name}`: relative gap {gap:e}");
        }
    }
    // and the rear's road matters: without the delay the rear corner differs
    let undelayed = quarter(car.corners[1].vehicle, &*random_road(), 4.0);
    assert!(relative_gap(&corner(1, 0), &column(&undelayed, 0)) > 1e-2);
}

#[test]
fn a_passive_full_car_on_one_road_keeps_phi_zero_and_is_four_quarter_cars() {
    let (front, rear) = axles();
    let body = decoupled_body();
    let car = Car::<4>::new(body, [front, front, rear, rear], None);
    let (m, a, b) = (body.mass_kg, body.front_axle_m, body.rear_axle_m);
    assert_eq!(
        car.corners[1].vehicle.sprung_mass_kg,
        m * b / (2.0 * (a + b))
    );
    assert_eq!(
        car.corners[3].vehicle.sprung_mass_kg,
        m * a / (2.0 * (a + b))
    );
    let road = random_road();
    let delay_s = (a + b) / 15.0;
    let tracks = WheelTracks::<4> {
        left: road.clone(),
        right: road.clone(),
        delay_s,
    };
    let plant = CarDynamics::of(&car, Actuation::Passive);
    let mut record = Record::default();
    simulate_plant(
        &plant,
        &tracks,
        &mut Zero,
        &timing(4.0),
        &limits(),
        &mut record,
    )
    .unwrap();
    assert!(
        record.0.iter().all(|x| x[4] == 0.0 && x[5] == 0.0),
        "phi and its rate stay exactly 0"
    );
    let f = quarter(car.corners[0].vehicle, &*road, 4.0);
    let r = quarter(car.corners[2].vehicle, &Delayed(road, delay_s), 4.0);
    for (c, run) in [(0, &f), (1, &f), (2, &r), (3, &r)] {
        let ours: Vec<f64> = record
            .0
            .iter()
            .map(|x| {
                let x: [f64; 22] = x.clone().try_into().unwrap();
                plant.corner_state(&x, c)[0]
            })
            .collect();
        let theirs: Vec<f64> = run.iter().map(|x| x[0]).collect();
        let gap = relative_gap(&ours, &theirs);
        assert!(gap < 1e-9, "corner {c}: relative gap {gap:e}");
    }
}

/// The passive full car's mass and stiffness matrices, assembled by hand from the geometry
/// (coordinates z, theta, phi, xu_fl, xu_fr, xu_rl, xu_rr; zs_i = z + lx_i theta + ly_i phi).
fn mass_stiffness(car: &Car<4>, damping: bool) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let b = car.body;
    let (a_m, b_m, h) = (b.front_axle_m, b.rear_axle_m, 0.5 * b.track_m);
    let levers = [(-a_m, h), (-a_m, -h), (b_m, h), (b_m, -h)];
    let mut m = DMatrix::zeros(7, 7);
    m[(0, 0)] = b.mass_kg;
    m[(1, 1)] = b.pitch_inertia_kg_m2;
    m[(2, 2)] = b.roll_inertia_kg_m2;
    let mut k = DMatrix::zeros(7, 7);
    let mut c = DMatrix::zeros(7, 7);
    for (i, (&(lx, ly), corner)) in levers.iter().zip(&car.corners).enumerate() {
        let v = corner.vehicle;
        m[(3 + i, 3 + i)] = v.unsprung_mass_kg;
        // the strut's extension zs_i - xu_i as a row over the coordinates
        let mut e = DMatrix::zeros(1, 7);
        e[(0, 0)] = 1.0;
        e[(0, 1)] = lx;
        e[(0, 2)] = ly;
        e[(0, 3 + i)] = -1.0;
        k += e.transpose() * &e * v.spring_n_m;
        if damping {
            c += e.transpose() * &e * v.damping_n_s_m;
        }
        k[(3 + i, 3 + i)] += v.tyre_n_m;
    }
    (m, k, c)
}

/// The state matrix of the car's own derivative (columns of A by unit states: the passive
/// car is linear, so they are exact), in the model's state order.
fn derivative_matrix(plant: &CarDynamics<f64, 4>) -> DMatrix<f64> {
    let mut a = DMatrix::zeros(22, 22);
    for j in 0..22 {
        let mut x = [0.0; 22];
        x[j] = 1.0;
        let dx = plant.derivative(&x, [0.0; 4], [0.0; 4]);
        for i in 0..22 {
            a[(i, j)] = dx[i];
        }
    }
    a
}

/// The 14 states of the passive car (z, vz, theta, omega, phi, omega, and xu, vu per corner).
const PASSIVE_STATES: [usize; 14] = [0, 1, 2, 3, 4, 5, 6, 7, 10, 11, 14, 15, 18, 19];

#[test]
fn the_passive_full_cars_natural_frequencies_are_the_eigenvalues_of_its_linear_model() {
    let (front, rear) = axles();
    let body = Body {
        pitch_inertia_kg_m2: 1900.0,
        ..decoupled_body()
    };
    let undamped = |v: Vehicle| Vehicle {
        damping_n_s_m: 0.0,
        ..v
    };
    let car = Car::<4>::new(
        body,
        [
            undamped(front),
            undamped(front),
            undamped(rear),
            undamped(rear),
        ],
        None,
    );
    // K phi = w^2 M phi, from the hand-assembled matrices (M diagonal: symmetric form)
    let (m, k, _) = mass_stiffness(&car, false);
    let m_half = m.map(|v| if v > 0.0 { 1.0 / v.sqrt() } else { 0.0 });
    let symmetric = &m_half * &k * &m_half;
    let mut expected: Vec<f64> = SymmetricEigen::new(symmetric)
        .eigenvalues
        .iter()
        .map(|w2| w2.sqrt() / std::f64::consts::TAU)
        .collect();
    expected.sort_by(f64::total_cmp);
    // the eigenvalues of the derivative's state matrix: +-i w without damping
    let a = derivative_matrix(&CarDynamics::of(&car, Actuation::Passive));
    let passive = a
        .select_rows(&PASSIVE_STATES)
        .select_columns(&PASSIVE_STATES);
    let mut found: Vec<f64> = passive
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| {
            assert!(l.re.abs() < 1e-9, "undamped: {l}");
            l.im / std::f64::consts::TAU
        })
        .collect();
    found.sort_by(f64::total_cmp);
    assert_eq!(found.len(), 7, "{found:?}");
    for (f, e) in found.iter().zip(&expected) {
        assert!((f - e).abs() < 1e-9 * e, "{f} Hz against {e} Hz");
    }
    // heave, pitch and roll near 1-1.5 Hz, the wheels' hop near 10-11 Hz
    assert!(expected[0] > 0.8 && expected[2] < 2.0, "{expected:?}");
    assert!(expected[3] > 9.0, "{expected:?}");

    // with dampers: the derivative's eigenvalues are those of [[0, I], [-M^-1 K, -M^-1 C]]
    let car = Car::<4>::new(body, [front, front, rear, rear], None);
    let (m, k, c) = mass_stiffness(&car, true);
    let m_inv = m.try_inverse().unwrap();
    let mut first_order = DMatrix::zeros(14, 14);
    for i in 0..7 {
        first_order[(i, 7 + i)] = 1.0;
    }
    first_order
        .view_mut((7, 0), (7, 7))
        .copy_from(&(-&m_inv * &k));
    first_order
        .view_mut((7, 7), (7, 7))
        .copy_from(&(-&m_inv * &c));
    let sort = |mut v: Vec<nalgebra::Complex<f64>>| {
        v.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
        v
    };
    let expected = sort(first_order.complex_eigenvalues().iter().copied().collect());
    let a = derivative_matrix(&CarDynamics::of(&car, Actuation::Passive));
    let passive = a
        .select_rows(&PASSIVE_STATES)
        .select_columns(&PASSIVE_STATES);
    let found = sort(passive.complex_eigenvalues().iter().copied().collect());
    for (f, e) in found.iter().zip(&expected) {
        assert!((f - e).norm() < 1e-8 * e.norm(), "{f} against {e}");
    }
}

#[test]
fn a_bump_under_the_left_wheels_rolls_the_body_left_up_and_one_under_both_does_not() {
    let car = Car::<4>::new(Body::default(), [Vehicle::default(); 4], None);
    let plant = CarDynamics::of(&car, Actuation::Passive);
    let bump = Arc::new(RoadProfile::Bump(Bump::default()));
    let run = |right: Arc<RoadProfile>| {
        let tracks = WheelTracks::<4> {
            left: bump.clone(),
            right,
            delay_s: 2.7 / 5.0,
        };
        let mut record = Record::default();
        simulate_plant(
            &plant,
            &tracks,
            &mut Zero,
            &timing(3.0),
            &limits(),
            &mut record,
        )
        .unwrap();
        record.0
    };
    let one_side = run(Arc::new(RoadProfile::Flat));
    let peak_phi = one_side.iter().map(|x| x[4]).fold(0.0f64, f64::max);
    // the left wheels rise 50 mm on a 1.5 m track: the body rolls left up by a few
    // hundredths of a radian at most
    assert!(
        peak_phi > 1e-3 && peak_phi < 0.05,
        "peak roll {peak_phi} rad"
    );
    let both = run(bump.clone());
    assert!(both.iter().all(|x| x[4] == 0.0));
    // with the bump under one side, heave is about half of both sides'
    let peak_z = |run: &[Vec<f64>]| run.iter().map(|x| x[0]).fold(0.0f64, f64::max);
    let ratio = peak_z(&one_side) / peak_z(&both);
    assert!((0.4..0.6).contains(&ratio), "heave ratio {ratio}");
}

// ---------------------------------------------------------------------------------------------
// The configured car through its controllers: decoupled cases against the quarter car's run

use susp::config;
use susp::control::ControllerKind;
use susp::road::RoadKind;

/// The metrics of the quarter car of `text`'s configuration on `road` with `kind`.
fn quarter_metrics(text: &str, road: RoadKind, kind: ControllerKind) -> susp::metrics::Metrics {
    let config = config::from_str(text).unwrap();
    let scenario = config.scenario(road, kind).unwrap();
    let mut controller = config.controller(kind, &config.gains);
    susp::scenario::run(&scenario, &mut controller, &mut susp::sim::Nothing).unwrap()
}

/// [`quarter_metrics`] on `road` delayed by `delay_s`.
fn quarter_metrics_delayed(
    text: &str,
    road: RoadKind,
    kind: ControllerKind,
    delay_s: f64,
) -> susp::metrics::Metrics {
    let config = config::from_str(text).unwrap();
    let scenario = config.scenario(road, kind).unwrap();
    let plant = susp::model::QuarterCarDynamics::of(&scenario.plant, scenario.actuator_kind);
    let mut controller = config.controller(kind, &config.gains);
    let mut metrics = scenario.metrics_accumulator();
    simulate_plant(
        &plant,
        &Delayed(scenario.road.clone(), delay_s),
        &mut controller,
        &scenario.timing,
        &scenario.limits,
        &mut metrics,
    )
    .unwrap();
    metrics.finish()
}

/// The metrics of the car of C corners of `text`'s configuration.
fn car_metrics<const C: usize>(
    text: &str,
    road: RoadKind,
    kind: ControllerKind,
) -> susp::metrics::Metrics
where
    CarDynamics<f64, C>: susp::scenario::car::CarPlant<C>,
    WheelTracks<C>: susp::road::WheelRoad<[f64; C]>,
    [f64; C]: Default,
{
    let config = config::from_str(text).unwrap();
    let tracks = config.wheel_tracks::<C>(road).unwrap();
    let scenario = config.car_scenario(road, tracks, kind);
    let mut controller = config.car_controller(&scenario, kind, &config.gains);
    scenario
        .run(&mut controller, &mut susp::sim::Nothing)
        .unwrap()
}

/// The paper's four quarter-car bodies as one (M = 4 x 290 kg) with a = b and Iyy = M a b:
/// every corner carries the paper's Ms and rides as its quarter car.
const PAPER_BODY: &str = "[vehicle.body]\nm = 1160.0\na = 1.35\nb = 1.35\niyy = 2114.1\n";

/// lqr as the quarter car's at every corner (the decoupling tests' lqr; the car's own is the
/// centralized LQR of the whole car).
const PER_CORNER_LQR: &str = "[controller]\nlqr = \"per-corner\"\n";

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * b.abs().max(1e-12),
        "{what}: {a:e} against {b:e}"
    );
}

#[test]
fn the_default_half_car_is_two_of_the_papers_quarter_cars_under_every_controller() {
    // the paper's body, a = b and Iyy = M a b: each corner carries the paper's Ms = 290 kg and
    // rides as its
    // quarter car, under its own controller and force loop; the front corner on the road, the
    // rear on the same road a wheelbase later (all of the bump is inside the run)
    for kind in [
        ControllerKind::Passive,
        ControllerKind::Fstsmc,
        ControllerKind::Lqr,
        ControllerKind::Pid,
    ] {
        let car = car_metrics::<2>(
            &format!("[vehicle]\nmodel = \"half\"\n{PAPER_BODY}{PER_CORNER_LQR}"),
            RoadKind::Bump,
            kind,
        );
        let quarter = quarter_metrics("", RoadKind::Bump, kind);
        let c = car.car.unwrap();
        let name = kind.name();
        close(c.rms_tire_load_ratio[0], quarter.rms_tire_load_ratio, name);
        close(c.rms_susp_defl_m[0], quarter.rms_susp_defl_m, name);
        close(c.peak_susp_defl_m[0], quarter.peak_susp_defl_m, name);
        // the rear corner is the quarter car on the bump a wheelbase later, for the passive
        // car (and lqr on the ideal actuator, below). Before its bump the quarter car rests
        // exactly at 0, where the hydraulic loop stays still (sgn(0) = 0 in the orifice law
        // and the sliding modes), while the car's rear corner, at rest in exact arithmetic,
        // carries the rounding of the front's motion (~1e-19 m), which the relay-like force
        // loop turns into full-size switching: fstsmc's rear tyre load then differs by 3 %,
        // lqr's by 4 %
        if kind == ControllerKind::Passive {
            let later = quarter_metrics_delayed("", RoadKind::Bump, kind, 2.7 / 5.0);
            close(c.rms_tire_load_ratio[1], later.rms_tire_load_ratio, name);
            close(c.rms_susp_defl_m[1], later.rms_susp_defl_m, name);
        }
        assert!(c.rms_pitch_accel_rad_s2 > 0.0);
    }
}

#[test]
fn on_the_ideal_actuator_the_half_cars_rear_corner_is_the_quarter_car_a_wheelbase_later() {
    let ideal = "[actuator]\nkind = \"ideal\"\n";
    let car = car_metrics::<2>(
        &format!("[vehicle]\nmodel = \"half\"\n{PAPER_BODY}{ideal}{PER_CORNER_LQR}"),
        RoadKind::Bump,
        ControllerKind::Lqr,
    );
    let c = car.car.unwrap();
    let front = quarter_metrics(ideal, RoadKind::Bump, ControllerKind::Lqr);
    let rear = quarter_metrics_delayed(ideal, RoadKind::Bump, ControllerKind::Lqr, 2.7 / 5.0);
    close(c.rms_tire_load_ratio[0], front.rms_tire_load_ratio, "front");
    close(c.rms_tire_load_ratio[1], rear.rms_tire_load_ratio, "rear");
    close(c.peak_susp_defl_m[1], rear.peak_susp_defl_m, "rear");
}

#[test]
fn the_default_full_car_on_one_road_is_four_quarter_cars_and_has_no_roll() {
    for (road, kind) in [
        (RoadKind::Bump, ControllerKind::Fstsmc),
        (RoadKind::Random, ControllerKind::Lqr),
    ] {
        let text = format!(
            "[vehicle]\nmodel = \"full\"\n{PAPER_BODY}{PER_CORNER_LQR}[sim]\nduration = 2.0\n"
        );
        let car = car_metrics::<4>(&text, road, kind);
        let quarter = quarter_metrics("[sim]\nduration = 2.0\n", road, kind);
        let c = car.car.unwrap();
        let name = format!("{} on {road}", kind.name());
        for corner in [0, 1] {
            close(
                c.rms_tire_load_ratio[corner],
                quarter.rms_tire_load_ratio,
                &name,
            );
            close(c.rms_susp_defl_m[corner], quarter.rms_susp_defl_m, &name);
        }
        assert_eq!(c.rms_roll_accel_rad_s2, 0.0, "{name}");
        assert_eq!(c.weighted_roll_rad_s2, 0.0, "{name}");
    }
}

#[test]
fn a_one_side_bump_and_isotropic_tracks_roll_the_full_car() {
    let base = "[vehicle]\nmodel = \"full\"\n";
    let left = car_metrics::<4>(
        &format!("{base}[road]\nside = \"left\"\n"),
        RoadKind::Bump,
        ControllerKind::Passive,
    )
    .car
    .unwrap();
    assert!(left.rms_roll_accel_rad_s2 > 0.1, "{left:?}");
    // every corner moves: the body's roll passes the bump to the right side (with the sedan's
    // small roll inertia the right struts travel as far as the left ones)
    assert!(left.peak_susp_defl_m.iter().all(|&d| d > 0.01), "{left:?}");
    let right = car_metrics::<4>(
        &format!("{base}[road]\nside = \"right\"\n"),
        RoadKind::Bump,
        ControllerKind::Passive,
    )
    .car
    .unwrap();
    // mirror images: the same roll, the corners swapped (the seat is off the centre line, so
    // only the corners and the rotations are compared)
    close(
        right.rms_roll_accel_rad_s2,
        left.rms_roll_accel_rad_s2,
        "roll",
    );
    close(right.peak_susp_defl_m[1], left.peak_susp_defl_m[0], "fl/fr");
    close(right.peak_susp_defl_m[3], left.peak_susp_defl_m[2], "rl/rr");
    // random road: the same track on both sides has no roll; isotropic tracks have less roll
    // than independent ones (the long waves lift both sides together)
    let random = |tracks: &str| {
        car_metrics::<4>(
            &format!("{base}[road.random]\ntracks = \"{tracks}\"\n[sim]\nduration = 4.0\n"),
            RoadKind::Random,
            ControllerKind::Passive,
        )
        .car
        .unwrap()
        .rms_roll_accel_rad_s2
    };
    let (same, isotropic, independent) =
        (random("same"), random("isotropic"), random("independent"));
    assert_eq!(same, 0.0);
    assert!(
        isotropic > 0.0 && isotropic < independent,
        "{isotropic} {independent}"
    );
}

#[test]
fn the_rear_wheels_road_is_the_fronts_a_wheelbase_later_at_the_roads_speed() {
    let config =
        config::from_str("[vehicle]\nmodel = \"full\"\n[vehicle.body]\na = 1.2\nb = 1.5\n")
            .unwrap();
    for road in [RoadKind::Bump, RoadKind::Random] {
        let tracks = config.wheel_tracks::<4>(road).unwrap();
        let speed = match road {
            RoadKind::Bump => config.bump.speed_m_s,
            _ => config.random.speed_m_s,
        };
        assert!((tracks.delay_s - 2.7 / speed).abs() < 1e-15);
        for i in 0..400 {
            let t = 0.01 * i as f64;
            let h: [f64; 4] = susp::road::WheelRoad::heights(&tracks, t);
            let front = |t: f64| susp::road::WheelRoad::<[f64; 4]>::heights(&tracks, t)[0];
            // the rear left at t is the front left at t - delay (held before the start)
            assert_eq!(h[2], front(t - tracks.delay_s), "{road} at {t}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The commands on the shipped car configurations

fn susp_in(dir: &std::path::Path) -> assert_cmd::Command {
    let mut cmd = assert_cmd::Command::cargo_bin("susp").unwrap();
    cmd.current_dir(dir);
    cmd
}

fn config_path(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("configs")
        .join(name)
}

#[test]
fn simulate_writes_the_full_cars_columns_metrics_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = susp_in(dir.path())
        .args(["simulate", "--road", "bump", "--every", "10", "--config"])
        .arg(config_path("full-car.toml"))
        .args(["--out", "out"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("full car, bump road (side left"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(dir.path().join("out/bump-fstsmc.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(
        header,
        susp::io::csv_out::car_columns(susp::model::car::CarModel::Full)
    );
    for column in [
        "xr_fl",
        "z",
        "theta",
        "phi",
        "xu_fl",
        "xu_rr",
        "susp_defl_rl",
        "fd_fr",
    ] {
        assert!(header.contains(&column), "{column}");
    }
    // 3 s at every 10th of 1e-4 s steps, t = 0 included
    assert_eq!(csv.lines().count(), 1 + 3001);
    let metrics = std::fs::read_to_string(dir.path().join("out/bump-metrics.csv")).unwrap();
    for key in [
        "vibration_total_m_s2",
        "rms_roll_accel_rad_s2",
        "rms_tire_load_ratio_rr",
    ] {
        assert!(metrics.contains(key), "{key}");
    }
    let png = std::fs::read(dir.path().join("out/bump.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
}

#[test]
fn compare_runs_every_controller_on_every_road_of_the_half_car() {
    let dir = tempfile::tempdir().unwrap();
    let out = susp_in(dir.path())
        .args(["compare", "--config"])
        .arg(config_path("half-car.toml"))
        .args(["--out", "out", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["model"], "half");
    let cells = doc["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 3 * 6, "three roads, six controllers");
    for cell in cells {
        let m = &cell["metrics"];
        assert!(m["vibration_total_m_s2"].as_f64().unwrap() > 0.0, "{cell}");
        assert!(m["rms_tire_load_ratio_r"].as_f64().unwrap() > 0.0, "{cell}");
        assert!(
            m.get("rms_roll_accel_rad_s2").is_none(),
            "the half car has no roll"
        );
    }
    let csv = std::fs::read_to_string(dir.path().join("out/compare.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 18);
}

#[test]
fn what_the_car_does_not_have_yet_is_refused_with_the_key() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("ms.toml"),
        "[vehicle]\nmodel = \"full\"\nms = 300.0\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("side.toml"),
        "[vehicle]\nmodel = \"half\"\n[road]\nside = \"left\"\n",
    )
    .unwrap();
    let run = |args: &[&str]| {
        let out = susp_in(dir.path())
            .args(args)
            .args(["--out", "out"])
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        )
    };
    let (code, err) = run(&["simulate", "--config", "ms.toml"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("vehicle.ms") && err.contains("static share"),
        "{err}"
    );
    let (code, err) = run(&["simulate", "--config", "side.toml"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("road.side") && err.contains("\"full\""),
        "{err}"
    );
    std::fs::write(
        dir.path().join("full.toml"),
        "[vehicle]\nmodel = \"full\"\n",
    )
    .unwrap();
    let (code, err) = run(&[
        "compare",
        "--config",
        "full.toml",
        "--force-loops",
        "pid,flow",
    ]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--force-loops"), "{err}");
}

#[test]
fn a_recorded_full_car_run_reruns_to_the_same_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = susp_in(dir.path())
        .args(["simulate", "--road", "bump", "--every", "50", "--config"])
        .arg(config_path("full-car.toml"))
        .args(["--out", "first"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let manifest = std::fs::read_to_string(dir.path().join("first/manifest.toml")).unwrap();
    assert!(manifest.contains("model = \"full\"") && manifest.contains("side = \"left\""));
    let out = susp_in(dir.path())
        .args(["rerun", "first", "--out", "again"])
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("identical  bump-fstsmc.csv"), "{text}");
}

#[test]
fn a_passive_axle_has_no_actuator_under_any_controller() {
    // the default half car with a passive rear: the front corner is the quarter car under
    // fstsmc, the rear the passive quarter car a wheelbase later
    let text = format!("[vehicle]\nmodel = \"half\"\n[vehicle.rear]\nactive = false\n{PAPER_BODY}");
    let c = car_metrics::<2>(&text, RoadKind::Bump, ControllerKind::Fstsmc)
        .car
        .unwrap();
    let front = quarter_metrics("", RoadKind::Bump, ControllerKind::Fstsmc);
    let rear = quarter_metrics_delayed("", RoadKind::Bump, ControllerKind::Passive, 2.7 / 5.0);
    close(c.rms_tire_load_ratio[0], front.rms_tire_load_ratio, "front");
    close(c.rms_susp_defl_m[0], front.rms_susp_defl_m, "front");
    close(c.rms_tire_load_ratio[1], rear.rms_tire_load_ratio, "rear");
    close(c.peak_susp_defl_m[1], rear.peak_susp_defl_m, "rear");
    // both axles passive: every controller is the passive car, to the bit
    let both = "[vehicle]\nmodel = \"full\"\n[vehicle.front]\nactive = false\n[vehicle.rear]\nactive = false\n";
    let passive = car_metrics::<4>(both, RoadKind::Bump, ControllerKind::Passive);
    for kind in [ControllerKind::Fstsmc, ControllerKind::Lqr] {
        let m = car_metrics::<4>(both, RoadKind::Bump, kind);
        assert_eq!(m, passive, "{}", kind.name());
    }
    let config = config::from_str(both).unwrap();
    let again = config::from_str(&config.to_toml()).unwrap();
    assert_eq!(again.car.active, [false, false], "written and read back");
}

#[test]
fn on_an_opencrg_road_each_side_runs_on_the_long_section_at_its_own_lateral_position() {
    // three long sections at v = -0.75, 0 and 0.75 m, every 0.01 m over 2 m: the left one a
    // 10 mm sine, the centre flat, the right one a 20 mm sine of another wavelength
    let left = |u: f64| 0.01 * (std::f64::consts::TAU * u / 0.5).sin();
    let right = |u: f64| 0.02 * (std::f64::consts::TAU * u / 0.8).sin();
    let mut crg = String::from(
        "$ROAD_CRG\nREFERENCE_LINE_INCREMENT = 0.01\n$\n$KD_DEFINITION\n#:LDFI\nD:long section at v = -0.750,m\nD:long section at v =  0.000,m\nD:long section at v =  0.750,m\n$\n$$$$\n",
    );
    for k in 0..=200 {
        let u = k as f64 * 0.01;
        for v in [right(u), 0.0, left(u)] {
            crg.push_str(&format!("{v:20.13E}"));
        }
        crg.push('\n');
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("road.crg"), crg).unwrap();
    let text = format!(
        "[vehicle]\nmodel = \"full\"\n[vehicle.body]\ntrack = 1.5\n[road]\nkind = \"profile\"\n[road.profile]\nfile = {:?}\nspeed = 1.0\nv = 0.0\n",
        dir.path().join("road.crg").display().to_string()
    );
    let config = config::from_str(&text).unwrap();
    let tracks = config.wheel_tracks::<4>(RoadKind::Profile).unwrap();
    assert_eq!(tracks.delay_s, 2.776);
    for k in 0..=150 {
        let t = k as f64 * 0.01;
        let h: [f64; 4] = susp::road::WheelRoad::heights(&tracks, t);
        assert!(
            (h[0] - left(t)).abs() < 1e-12,
            "fl at {t}: {} against {}",
            h[0],
            left(t)
        );
        assert!(
            (h[1] - right(t)).abs() < 1e-12,
            "fr at {t}: {} against {}",
            h[1],
            right(t)
        );
    }
    // and the track must meet the grid's sections
    let text = text.replace("track = 1.5", "track = 1.4");
    let config = config::from_str(&text).unwrap();
    let e = config.wheel_tracks::<4>(RoadKind::Profile).unwrap_err();
    assert!(e.contains("v = 0.7") && e.contains("track"), "{e}");
}

#[test]
fn four_full_cars_in_simd_lanes_give_each_lanes_scalar_bits() {
    use susp::control::decentralized::Decentralized;
    use susp::control::{AnyController, ControllerDesign};
    use susp::numeric::{Lane, V};
    // four cars of different bodies (mass, axle positions, inertia), each corner through its
    // own fstsmc and force loop on the hydraulic actuator, on a bump under the left wheels
    let configs: Vec<config::Config> = (0..4)
        .map(|i| {
            let text = format!(
                "[vehicle]\nmodel = \"full\"\n[vehicle.body]\nm = {}\na = {}\niyy = {}\n[road]\nside = \"left\"\n",
                1250.0 + 60.0 * i as f64,
                1.388 - 0.05 * i as f64,
                944.1 + 100.0 * i as f64,
            );
            config::from_str(&text).unwrap()
        })
        .collect();
    let kind = ControllerKind::Fstsmc;
    let scenarios: Vec<_> = configs
        .iter()
        .map(|c| {
            c.car_scenario(
                RoadKind::Bump,
                c.wheel_tracks::<4>(RoadKind::Bump).unwrap(),
                kind,
            )
        })
        .collect();
    // the four in the lanes of one run, on one road: the first car's tracks (their wheelbase
    // delay) for every lane, against each car's scalar run on those tracks
    let cars: Vec<_> = scenarios.iter().map(|s| s.car.clone()).collect();
    let plant = CarDynamics::<V<4>, 4>::new(scenarios[0].actuation, &cars);
    let corners = std::array::from_fn(|c| {
        let designs: Vec<ControllerDesign> = cars
            .iter()
            .map(|car| {
                let v = car.corners[c].vehicle;
                ControllerDesign {
                    sprung_mass_kg: v.sprung_mass_kg,
                    nominal_vehicle: v,
                    ..configs[0].controller_design()
                }
            })
            .collect();
        AnyController::<V<4>>::for_lanes(kind, &[configs[0].gains; 4], &designs)
    });
    let mut controller = Decentralized::new(plant, corners);
    let s0 = &scenarios[0];
    let (x, diverged) = susp::sim::run_lanes(
        &plant,
        &s0.road,
        &mut controller,
        &s0.timing,
        &s0.limits,
        &mut susp::sim::Nothing,
        4,
    );
    assert!(diverged.iter().all(Option::is_none));
    // the scalar runs of the lanes' own cars on the first car's tracks
    for (i, car) in cars.iter().enumerate() {
        let scenario = susp::scenario::car::CarScenario {
            car: car.clone(),
            ..s0.clone()
        };
        let mut one = configs[i].car_controller(&scenario, kind, &configs[i].gains);
        let own = simulate_plant(
            &scenario.dynamics(),
            &scenario.road,
            &mut one,
            &scenario.timing,
            &scenario.limits,
            &mut susp::sim::Nothing,
        )
        .unwrap();
        for j in 0..22 {
            assert_eq!(
                x[j].get(i).to_bits(),
                own[j].to_bits(),
                "lane {i}, state {j}"
            );
        }
        // and each lane runs its own car
        if i > 0 {
            assert_ne!(x[0].get(i), x[0].get(0));
        }
    }
}

#[test]
fn the_centralized_lqr_on_ideal_actuators_gives_the_linear_models_stationary_rms() {
    // the half car under the centralized lqr on the ideal actuators, 200 s of the random road
    // (w = 2, 20 m/s), against the stationary RMS values the linear model predicts for that
    // gain with the wheelbase delay as its order-10 Pade approximant (which ignores the
    // road's band, under 1 % on these values but 3 % on the tyre load: analysis::limit).
    // Measured: seat 0.5409 against 0.5476 predicted, pitch 1.156 against 1.180, tyres 0.1470
    // and 0.1465 against 0.1522 and 0.1517, deflections within 2.5 %
    use susp::analysis::car::{CarLqrWeights, HalfCarH2};
    let text = "[vehicle]\nmodel = \"half\"\n[actuator]\nkind = \"ideal\"\n[controller]\nkind = \"lqr\"\n[sim]\nduration = 200.0\n";
    let config = config::from_str(text).unwrap();
    let m = car_metrics::<2>(text, RoadKind::Random, ControllerKind::Lqr);
    let c = m.car.unwrap();
    let car = config.car::<2>(ControllerKind::Lqr);
    let h = HalfCarH2::new(&car, &config.random, 10).unwrap();
    let g = &config.gains;
    let lqr = h
        .lqr(&CarLqrWeights::new(g.lqr_rho_tyre, g.lqr_rho_defl, 2))
        .unwrap()
        .rms;
    let passive = h.passive().unwrap();
    eprintln!(
        "measured seat {} pitch {} tyres {:?} defl {:?}",
        m.rms_body_accel_m_s2, c.rms_pitch_accel_rad_s2, c.rms_tire_load_ratio, c.rms_susp_defl_m
    );
    eprintln!("predicted {lqr:?}\npassive {passive:?}");
    let near = |got: f64, want: f64, tol: f64, what: &str| {
        assert!(
            (got / want - 1.0).abs() < tol,
            "{what}: measured {got} predicted {want}"
        );
    };
    near(m.rms_body_accel_m_s2, lqr.seat_accel_m_s2, 0.05, "seat");
    near(
        c.rms_pitch_accel_rad_s2,
        lqr.pitch_accel_rad_s2,
        0.05,
        "pitch",
    );
    for i in 0..2 {
        near(
            c.rms_tire_load_ratio[i],
            lqr.tyre_load_ratio[i],
            0.06,
            "tyre",
        );
        near(
            c.rms_susp_defl_m[i],
            lqr.deflection_m[i],
            0.05,
            "deflection",
        );
    }
    // at the quarter car's weights (17, 42) the whole car's LQR buys road holding: both tyres'
    // loads 15 % below passive's, the seat 6 % lower, the pitch 25 % higher
    for i in 0..2 {
        assert!(c.rms_tire_load_ratio[i] < 0.9 * passive.tyre_load_ratio[i]);
    }
    assert!(m.rms_body_accel_m_s2 < passive.seat_accel_m_s2);
}

#[test]
fn the_centralized_lqr_is_one_gain_on_the_whole_car_and_per_corner_is_the_quarter_cars() {
    // on the decoupled paper body the per-corner lqr is the quarter car at the front (above);
    // the centralized one differs from it (its cost weighs the seat, pitch and roll), runs
    // every corner, and a passive rear axle gets no force
    let base = format!("[vehicle]\nmodel = \"half\"\n{PAPER_BODY}");
    let central = car_metrics::<2>(&base, RoadKind::Bump, ControllerKind::Lqr);
    let corners = car_metrics::<2>(
        &format!("{base}{PER_CORNER_LQR}"),
        RoadKind::Bump,
        ControllerKind::Lqr,
    );
    assert_ne!(central, corners);
    let rear_passive = format!("{base}[vehicle.rear]\nactive = false\n");
    let m = car_metrics::<2>(&rear_passive, RoadKind::Bump, ControllerKind::Lqr);
    assert_ne!(m, central);
    assert!(m.car.unwrap().vibration_total_m_s2.is_finite());
    // (through the paper's relay-like PID force loop lqr is worse than passive here, as on
    // the quarter car: its vibration total is 0.76 against passive's 0.38)
    // the key is written back and read again
    let config = config::from_str(&format!("{base}{PER_CORNER_LQR}")).unwrap();
    assert!(!config.car.lqr_centralized);
    let again = config::from_str(&config.to_toml()).unwrap();
    assert!(!again.car.lqr_centralized);
    let bad = config::from_str(&format!("{base}[controller]\nlqr = \"both\"\n")).unwrap_err();
    let text = bad.to_string();
    assert!(
        text.contains("controller.lqr") && text.contains("per-corner"),
        "{text}"
    );
}

#[test]
fn limit_on_the_half_car_gives_the_limit_with_its_pade_error_and_refuses_the_full_car() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("half.toml");
    std::fs::write(&config, "[vehicle]\nmodel = \"half\"\n").unwrap();
    let out = dir.path().join("limit");
    let assert = assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .args(["limit", "--json", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let doc: serde_json::Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    // order 10 against 16: 2e-7 (analysis::car's test); the limit 35 % below passive
    assert_eq!(doc["pade_order"], 10);
    assert!(
        doc["pade_error_rel"].as_f64().unwrap().abs() < 1e-6,
        "{doc}"
    );
    let rows = doc["rows"].as_array().unwrap();
    let value = |i: usize| rows[i]["vibration_total_m_s2"].as_f64().unwrap();
    assert_eq!(rows[0]["design"], "passive");
    assert_eq!(rows[2]["design"], "limit");
    assert!((value(2) - 0.45123).abs() < 1e-4, "{}", value(2));
    assert!((value(0) - 0.69282).abs() < 1e-4, "{}", value(0));
    let csv = std::fs::read_to_string(out.join("limit-car.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    // a coarse order shows its error
    let assert = assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .args(["limit", "--json", "--pade-order", "4", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(dir.path().join("coarse"))
        .assert()
        .success();
    let doc: serde_json::Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    assert!(
        doc["pade_error_rel"].as_f64().unwrap().abs() > 1e-2,
        "{doc}"
    );
    // with --preview T the sampled limit with a camera T ahead as well (at 1 ms here): at
    // T = 0 it is the causal limit's sampled counterpart (within the first-order sampling
    // error, analysis::car_preview), and a camera lowers it
    let sampled = dir.path().join("half-1khz.toml");
    std::fs::write(&sampled, "[vehicle]\nmodel = \"half\"\n[sim]\nts = 1e-3\n").unwrap();
    let limit_with = |t: &str| {
        let assert = assert_cmd::Command::cargo_bin("susp")
            .unwrap()
            .args(["limit", "--json", "--preview", t, "--config"])
            .arg(&sampled)
            .arg("--out")
            .arg(dir.path().join(format!("preview-{t}")))
            .assert()
            .success();
        let doc: serde_json::Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
        let rows = doc["rows"].as_array().unwrap().clone();
        assert_eq!(rows.len(), 5);
        assert_eq!(rows[4]["design"], "limit_preview");
        assert!(rows[4]["pade_order"].is_null());
        (
            rows[2]["vibration_total_m_s2"].as_f64().unwrap(),
            rows[4]["vibration_total_m_s2"].as_f64().unwrap(),
        )
    };
    let (causal, sampled_causal) = limit_with("0");
    assert!(
        sampled_causal > causal && sampled_causal < 1.02 * causal,
        "{sampled_causal} {causal}"
    );
    let (_, camera) = limit_with("0.1");
    assert!(camera < 0.9 * sampled_causal, "{camera} {sampled_causal}");
    let csv =
        std::fs::read_to_string(dir.path().join("preview-0.1").join("limit-car.csv")).unwrap();
    assert!(
        csv.lines().nth(5).unwrap().starts_with("limit_preview,,"),
        "{csv}"
    );
    // the full car is refused, naming the key
    let full = dir.path().join("full.toml");
    std::fs::write(&full, "[vehicle]\nmodel = \"full\"\n").unwrap();
    assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .args(["limit", "--config"])
        .arg(&full)
        .arg("--out")
        .arg(dir.path().join("full"))
        .assert()
        .code(2)
        .stderr(predicates::prelude::PredicateBooleanExt::and(
            predicates::str::contains("vehicle.model"),
            predicates::str::contains("warp"),
        ));
}

#[test]
fn response_on_the_car_gives_heave_pitch_and_roll_under_each_input() {
    use predicates::prelude::*;
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("full.toml");
    std::fs::write(&config, "[vehicle]\nmodel = \"full\"\n").unwrap();
    let out = dir.path().join("response");
    let assert = assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .args(["response", "--json", "--points", "60", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let doc: serde_json::Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    let peak = |input: &str, controller: &str, what: &str| {
        doc["peaks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["input"] == input && p["controller"] == controller)
            .unwrap()[what]["gain"]
            .as_f64()
            .unwrap()
    };
    // both sides in phase roll nothing; one side rolls; the front only pitches more than
    // both sides at the body's resonance is not assured, but it pitches
    assert!(peak("both-sides", "passive", "roll") < 1e-9);
    assert!(peak("one-side", "passive", "roll") > 1.0);
    assert!(peak("front-only", "passive", "pitch") > 0.1);
    assert!(peak("both-sides", "passive", "heave") > peak("one-side", "passive", "heave"));
    let csv = std::fs::read_to_string(out.join("response-car.csv")).unwrap();
    // 3 inputs x 2 controllers x 60 frequencies and the header
    assert_eq!(csv.lines().count(), 3 * 2 * 60 + 1);
    // the other controllers are refused on the car
    assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .args(["response", "--controllers", "fstsmc", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(dir.path().join("refused"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("fstsmc"));
}

#[test]
fn compare_on_the_half_car_gives_each_runs_distance_to_the_limit() {
    // on the ideal actuators the centralized lqr is an LQR design of the linear car that does
    // not read the road between the axles: above the limit, but closer than passive
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("half.toml");
    std::fs::write(
        &config,
        "[vehicle]\nmodel = \"half\"\n[actuator]\nkind = \"ideal\"\n[sim]\nduration = 60.0\n",
    )
    .unwrap();
    let out = dir.path().join("compare");
    assert_cmd::Command::cargo_bin("susp")
        .unwrap()
        .args([
            "compare",
            "--roads",
            "random",
            "--controllers",
            "lqr",
            "--config",
        ])
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    let section = md
        .split("## Distance to the half car's H2 limit (random road)")
        .nth(1)
        .unwrap_or_else(|| panic!("no distance section in\n{md}"));
    let distance = |kind: &str| -> f64 {
        let row = section
            .lines()
            .find(|l| l.starts_with(&format!("| {kind} |")))
            .unwrap();
        let cell = row.split('|').nth(6).unwrap().trim();
        cell.trim_end_matches(" %").parse().unwrap()
    };
    let (passive, lqr) = (distance("passive"), distance("lqr"));
    assert!(passive > 0.0 && lqr > 0.0, "{section}");
    assert!(lqr < passive, "{section}");
}
