//! The half car and the full car (`[vehicle] model = "half" | "full"`): a rigid body in heave,
//! pitch (and roll) on two (four) corners, each corner the quarter car's strut, wheel, tyre and
//! actuator of [`super::QuarterCarDynamics`] (the paper's eqs. (4)-(10) with the body side of
//! the strut moving with the body).
//!
//! Coordinates and signs (heave z up, small angles, linearized in them; e.g. Gillespie,
//! *Fundamentals of Vehicle Dynamics*, SAE 1992, ch. 5, and the 7-degree-of-freedom ride model
//! of the active suspension literature):
//!
//! - pitch theta is positive nose down, roll phi positive left side up;
//! - the body side of corner i moves `zs_i = z + lx_i theta + ly_i phi`, with the lever arms
//!   `lx = -a` at the front axle, `+b` at the rear (a, b the axles' distances from the centre of
//!   mass) and `ly = +t/2` on the left, `-t/2` on the right (t the track width); the half car
//!   has no roll (`ly = 0`, one side of the car);
//! - the strut of corner i pushes the body up with
//!   `F_i = -Ks_i (zs_i - xu_i) - c_i (vs_i - vu_i) + Fa_i`, and the wheel down with the same force;
//! - forces and moments sum at the centre of mass (virtual work of the `zs_i` above):
//!
//! ```text
//! M     z''     = sum_i F_i
//! Iyy   theta'' = sum_i lx_i F_i          = -a (F_fl + F_fr) + b (F_rl + F_rr)
//! Ixx   phi''   = sum_i ly_i F_i          = t/2 (F_fl - F_fr + F_rl - F_rr)
//! Mu_i  xu_i''  = -F_i - Kt_i (xu_i - xr_i)
//! ```
//!
//! with each corner's actuator states (Fa_i, xv_i) driven by its own input as in the quarter
//! car. Gravity is out of the equations: every state is measured from the static equilibrium.
//!
//! The half car is one side of the full car: body mass M/2 and pitch inertia Iyy/2 of the
//! `[vehicle.body]` values, so each of its corners carries the full car's corner load. Each
//! corner's static sprung mass, the share of the body its spring holds at rest
//! (`M b / (2 (a + b))` at a front corner of the full car, `M a / (2 (a + b))` at a rear one), is
//! its `Ms`: what its controller is designed with and its static wheel load.
//!
//! The state is the body's `[z, vz, theta, omega_theta, (phi, omega_phi)]` followed by each
//! corner's `[xu, vu, Fa, xv]`, corners in the order of [`CarModel::corner_names`].

use super::{
    Actuation, Actuator, Dynamics, FA, N_STATES, QuarterCar, QuarterCarDynamics, StateVar, Vehicle,
    XU, XV,
};
use crate::numeric::{Lane, States};

/// Which vehicle model a run uses (`[vehicle] model`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum CarModel {
    /// The paper's quarter car (default): one corner, no pitch or roll.
    #[default]
    Quarter,
    /// Heave and pitch on a front and a rear corner (4 degrees of freedom).
    Half,
    /// Heave, pitch and roll on four corners (7 degrees of freedom).
    Full,
}

impl CarModel {
    /// Every model, in the order of [`Self::NAMES`].
    pub const ALL: [CarModel; 3] = [CarModel::Quarter, CarModel::Half, CarModel::Full];
    /// The names `[vehicle] model` takes.
    pub const NAMES: [&'static str; 3] = ["quarter", "half", "full"];

    /// Its name in the configuration.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The model of a configuration name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Its corners' suffixes, in state order: `f`, `r` for the half car; `fl`, `fr`, `rl`,
    /// `rr` for the full car; none for the quarter car.
    pub fn corner_names(self) -> &'static [&'static str] {
        match self {
            CarModel::Quarter => &[],
            CarModel::Half => &HALF_CORNERS,
            CarModel::Full => &FULL_CORNERS,
        }
    }
}

impl std::fmt::Display for CarModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The half car's corners, front then rear.
pub const HALF_CORNERS: [&str; 2] = ["f", "r"];
/// The full car's corners: front left, front right, rear left, rear right.
pub const FULL_CORNERS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// Where a corner is: its axle and its side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CornerPlace {
    /// On the front axle (else the rear).
    pub front: bool,
    /// On the left side (else the right; the half car's corners are on the left track).
    pub left: bool,
}

impl CornerPlace {
    /// The places of the C corners of a car (C = 2: front, rear; C = 4: fl, fr, rl, rr).
    pub fn of<const C: usize>() -> [CornerPlace; C] {
        std::array::from_fn(|i| match C {
            2 => CornerPlace {
                front: i == 0,
                left: true,
            },
            _ => CornerPlace {
                front: i < 2,
                left: i % 2 == 0,
            },
        })
    }
}

/// The body of a half or full car and where its corners and the driver's seat are
/// (`[vehicle.body]`).
///
/// The defaults are the chassis of Project Chrono's sedan, a published template of
/// Chrono::Vehicle (`src/chrono_models/vehicle/sedan`: `Sedan_Chassis.cpp` gives the mass
/// 1250 kg, the inertias Ixx = 222.8 and Iyy = 944.1 kg m^2 and the driver at 0.5 m left of
/// the centre line, level with the centre of mass; `Sedan_Vehicle.cpp` puts the axles 1.388 m
/// ahead of and behind the chassis origin, over which the centre of mass sits;
/// `Sedan_DoubleWishbone.cpp` the spindles 0.7979 m either side, a track of 1.5958 m). Every
/// corner then carries M / 4 = 312.5 kg. Its dynamic index `Iyy / (M a b)` is 0.39, below the
/// 0.8-1.2 Gillespie (*Fundamentals of Vehicle Dynamics*, SAE 1992, ch. 5) gives as typical of
/// passenger cars: front and rear are coupled (the decoupled case `Iyy = M a b` is the tests').
/// The corners keep the paper's values ([`super::Vehicle`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Body (sprung) mass of the whole car M [kg], > 0 (default 1250).
    pub mass_kg: f64,
    /// Pitch inertia about the centre of mass Iyy [kg m^2], > 0 (default 944.1).
    pub pitch_inertia_kg_m2: f64,
    /// Roll inertia Ixx [kg m^2], > 0 (default 222.8).
    pub roll_inertia_kg_m2: f64,
    /// Distance of the front axle ahead of the centre of mass a [m], > 0 (default 1.388).
    pub front_axle_m: f64,
    /// Distance of the rear axle behind the centre of mass b [m], > 0 (default 1.388).
    pub rear_axle_m: f64,
    /// Track width t [m], > 0 (default 1.5958).
    pub track_m: f64,
    /// The driver's seat ahead of the centre of mass [m] (default 0).
    pub seat_ahead_m: f64,
    /// The driver's seat left of the centre line [m] (default 0.5).
    pub seat_left_m: f64,
}

impl Default for Body {
    fn default() -> Self {
        Self {
            mass_kg: 1250.0,
            pitch_inertia_kg_m2: 944.1,
            roll_inertia_kg_m2: 222.8,
            front_axle_m: 1.388,
            rear_axle_m: 1.388,
            track_m: 2.0 * 0.7979,
            seat_ahead_m: 0.0,
            seat_left_m: 0.5,
        }
    }
}

impl Body {
    /// Wheelbase a + b [m].
    pub fn wheelbase_m(&self) -> f64 {
        self.front_axle_m + self.rear_axle_m
    }

    /// The static sprung mass a corner's spring holds of the whole car's body [kg]:
    /// `M b / (2 (a + b))` at the front, `M a / (2 (a + b))` at the rear (the same for each
    /// corner of the half car, which has half the body on one corner per axle).
    pub fn corner_mass_kg(&self, front: bool) -> f64 {
        let lever = if front {
            self.rear_axle_m
        } else {
            self.front_axle_m
        };
        self.mass_kg * lever / (2.0 * self.wheelbase_m())
    }

    /// The lever arms `(lx, ly)` [m] of a corner: `zs = z + lx theta + ly phi` (module docs).
    /// The half car (`roll = false`) has `ly = 0`.
    pub fn levers_m(&self, place: CornerPlace, roll: bool) -> (f64, f64) {
        let lx = if place.front {
            -self.front_axle_m
        } else {
            self.rear_axle_m
        };
        let ly = match (roll, place.left) {
            (false, _) => 0.0,
            (true, true) => 0.5 * self.track_m,
            (true, false) => -0.5 * self.track_m,
        };
        (lx, ly)
    }

    /// The seat's lever arms `(lx, ly)` [m]: its vertical motion is `z + lx theta + ly phi`.
    pub fn seat_levers_m(&self, roll: bool) -> (f64, f64) {
        (
            -self.seat_ahead_m,
            if roll { self.seat_left_m } else { 0.0 },
        )
    }
}

/// A half car (C = 2) or a full car (C = 4): its body and each corner's quarter car, whose
/// `vehicle.sprung_mass_kg` is the corner's static share of the body ([`Body::corner_mass_kg`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Car<const C: usize> {
    /// The body.
    pub body: Body,
    /// Each corner's strut, wheel, tyre and actuator (`None` actuator: passive).
    pub corners: [QuarterCar; C],
}

impl<const C: usize> Car<C> {
    /// The car of `body` whose corners are `corners` (masses, springs, dampers, tyres, by
    /// corner) with `actuator` (`None`: passive); each corner's Ms is set to its static share.
    pub fn new(body: Body, corners: [Vehicle; C], actuator: Option<Actuator>) -> Self {
        let places = CornerPlace::of::<C>();
        Self {
            body,
            corners: std::array::from_fn(|i| {
                let vehicle = Vehicle {
                    sprung_mass_kg: body.corner_mass_kg(places[i].front),
                    ..corners[i]
                };
                QuarterCar { vehicle, actuator }
            }),
        }
    }

    /// [`Self::new`] with each corner's own actuator (`None`: that corner is passive).
    pub fn with_actuators(
        body: Body,
        corners: [Vehicle; C],
        actuators: [Option<Actuator>; C],
    ) -> Self {
        let mut car = Self::new(body, corners, None);
        for (corner, actuator) in car.corners.iter_mut().zip(actuators) {
            corner.actuator = actuator;
        }
        car
    }

    /// The same car without actuators (the passive suspension).
    pub fn passive(&self) -> Self {
        Self {
            body: self.body,
            corners: self.corners.map(|c| QuarterCar::passive(c.vehicle)),
        }
    }

    /// Whether the car has roll (the full car).
    pub const ROLL: bool = C == 4;

    /// The body's mass and pitch inertia as this model uses them: the whole car's for the full
    /// car, half of each for the half car (one side).
    pub fn model_mass_inertia(&self) -> (f64, f64) {
        if Self::ROLL {
            (self.body.mass_kg, self.body.pitch_inertia_kg_m2)
        } else {
            (0.5 * self.body.mass_kg, 0.5 * self.body.pitch_inertia_kg_m2)
        }
    }
}

/// Number of body states: heave and pitch with their rates, and roll for the full car.
pub const fn body_states(corners: usize) -> usize {
    if corners == 4 { 6 } else { 4 }
}

/// States per corner: `xu, vu, Fa, xv`.
pub const CORNER_STATES: usize = 4;

/// Number of states of a car of C corners.
pub const fn car_states(corners: usize) -> usize {
    body_states(corners) + CORNER_STATES * corners
}

/// State names of the half car, as the CSV writes them.
pub const HALF_STATE_NAMES: [&str; car_states(2)] = [
    "z",
    "vz",
    "theta",
    "omega_theta",
    "xu_f",
    "vu_f",
    "fa_f",
    "xv_f",
    "xu_r",
    "vu_r",
    "fa_r",
    "xv_r",
];
/// State names of the full car.
pub const FULL_STATE_NAMES: [&str; car_states(4)] = [
    "z",
    "vz",
    "theta",
    "omega_theta",
    "phi",
    "omega_phi",
    "xu_fl",
    "vu_fl",
    "fa_fl",
    "xv_fl",
    "xu_fr",
    "vu_fr",
    "fa_fr",
    "xv_fr",
    "xu_rl",
    "vu_rl",
    "fa_rl",
    "xv_rl",
    "xu_rr",
    "vu_rr",
    "fa_rr",
    "xv_rr",
];

const CORNER_VARS: [StateVar; CORNER_STATES] =
    [StateVar::Xu, StateVar::Vu, StateVar::Fa, StateVar::Xv];

const fn car_vars<const N: usize>(corners: usize) -> [StateVar; N] {
    let mut vars = [StateVar::Xv; N];
    vars[0] = StateVar::Heave;
    vars[1] = StateVar::HeaveRate;
    let mut i = 2;
    while i < body_states(corners) {
        vars[i] = StateVar::Angle;
        vars[i + 1] = StateVar::AngleRate;
        i += 2;
    }
    let mut c = 0;
    while c < corners {
        let mut k = 0;
        while k < CORNER_STATES {
            vars[body_states(corners) + CORNER_STATES * c + k] = CORNER_VARS[k];
            k += 1;
        }
        c += 1;
    }
    vars
}

const HALF_VARS: [StateVar; car_states(2)] = car_vars(2);
const FULL_VARS: [StateVar; car_states(4)] = car_vars(4);

/// The body's accelerations: heave z'' [m/s^2], pitch theta'' and roll phi'' [rad/s^2].
#[derive(Debug, Clone, Copy)]
pub struct BodyAccel<L> {
    /// Heave acceleration at the centre of mass z'' [m/s^2].
    pub heave_m_s2: L,
    /// Pitch acceleration theta'' [rad/s^2] (positive nose down).
    pub pitch_rad_s2: L,
    /// Roll acceleration phi'' [rad/s^2] (positive left up; 0 for the half car).
    pub roll_rad_s2: L,
}

/// A car of C corners for `L::WIDTH` runs, one car per lane, as the run loop integrates it.
#[derive(Debug, Clone, Copy)]
pub struct CarDynamics<L, const C: usize> {
    corners: [QuarterCarDynamics<L>; C],
    /// Lever arms (lx, ly) of each corner [m], per lane.
    levers_m: [(L, L); C],
    /// The seat's lever arms [m], per lane.
    seat_levers_m: (L, L),
    inv_mass: L,
    inv_pitch_inertia: L,
    inv_roll_inertia: L,
}

impl<L: Lane, const C: usize> CarDynamics<L, C> {
    /// Lane `i` runs `cars[i]` (`L::WIDTH` of them: body, geometry and corners per lane) with
    /// the structure `actuation`.
    pub fn new(actuation: Actuation, cars: &[Car<C>]) -> Self {
        debug_assert_eq!(cars.len(), L::WIDTH);
        let roll = C == 4;
        let places = CornerPlace::of::<C>();
        let lanes = |f: &dyn Fn(&Body) -> (f64, f64)| -> (L, L) {
            (
                L::from_fn(|i| f(&cars[i].body).0),
                L::from_fn(|i| f(&cars[i].body).1),
            )
        };
        Self {
            // a corner without an actuator (a passive axle) is passive whatever the others are
            corners: std::array::from_fn(|c| {
                let plants: Vec<QuarterCar> = cars.iter().map(|car| car.corners[c]).collect();
                let corner = match plants[0].actuator {
                    Some(_) => actuation,
                    None => Actuation::Passive,
                };
                QuarterCarDynamics::new(corner, &plants)
            }),
            levers_m: std::array::from_fn(|c| lanes(&|b| b.levers_m(places[c], roll))),
            seat_levers_m: lanes(&|b| b.seat_levers_m(roll)),
            inv_mass: L::from_fn(|i| 1.0 / cars[i].model_mass_inertia().0),
            inv_pitch_inertia: L::from_fn(|i| 1.0 / cars[i].model_mass_inertia().1),
            inv_roll_inertia: L::from_fn(|i| 1.0 / cars[i].body.roll_inertia_kg_m2),
        }
    }

    /// The body state's length.
    const BODY: usize = body_states(C);

    /// Corner `c`'s view of the state, the quarter car's `[xs, vs, xu, vu, Fa, xv]` with the
    /// body side of its strut for `xs`, `vs` (what its controller reads).
    #[inline(always)]
    pub fn corner_state<S: States<L>>(&self, x: &S, c: usize) -> [L; N_STATES] {
        let (lx, ly) = self.levers_m[c];
        let (mut zs, mut vs) = (x[0] + x[2] * lx, x[1] + x[3] * lx);
        if C == 4 {
            zs = zs + x[4] * ly;
            vs = vs + x[5] * ly;
        }
        let k = Self::BODY + CORNER_STATES * c;
        [zs, vs, x[k], x[k + 1], x[k + 2], x[k + 3]]
    }

    /// The vertical displacement and velocity of the seat [m, m/s].
    #[inline(always)]
    pub fn seat<S: States<L>>(&self, x: &S) -> (L, L) {
        let (lx, ly) = self.seat_levers_m;
        let (mut z, mut v) = (x[0] + x[2] * lx, x[1] + x[3] * lx);
        if C == 4 {
            z = z + x[4] * ly;
            v = v + x[5] * ly;
        }
        (z, v)
    }

    /// The body's accelerations at state `x` under the inputs' forces (the actuator forces are
    /// states; the inputs only drive their derivatives).
    #[inline(always)]
    pub fn body_accel<S: States<L>>(&self, x: &S) -> BodyAccel<L> {
        let zero = L::splat(0.0);
        let (mut f, mut m_pitch, mut m_roll) = (zero, zero, zero);
        for c in 0..C {
            let q = self.corner_state(x, c);
            let strut = self.corners[c].strut(&q, zero);
            let f_c = -strut.suspension_n + strut.force_n;
            let (lx, ly) = self.levers_m[c];
            f = f + f_c;
            m_pitch = m_pitch + f_c * lx;
            m_roll = m_roll + f_c * ly;
        }
        BodyAccel {
            heave_m_s2: f * self.inv_mass,
            pitch_rad_s2: m_pitch * self.inv_pitch_inertia,
            roll_rad_s2: if C == 4 {
                m_roll * self.inv_roll_inertia
            } else {
                zero
            },
        }
    }

    /// The seat's vertical acceleration [m/s^2] from the body's.
    #[inline(always)]
    pub fn seat_accel_m_s2(&self, a: &BodyAccel<L>) -> L {
        let (lx, ly) = self.seat_levers_m;
        let mut acc = a.heave_m_s2 + a.pitch_rad_s2 * lx;
        if C == 4 {
            acc = acc + a.roll_rad_s2 * ly;
        }
        acc
    }

    /// Corner `c`'s lever arms `(lx, ly)` [m] (module docs).
    pub fn levers_m(&self, c: usize) -> (L, L) {
        self.levers_m[c]
    }

    /// The corner dynamics (its strut, wheel and actuator).
    pub fn corner(&self, c: usize) -> &QuarterCarDynamics<L> {
        &self.corners[c]
    }

    /// The structure of the active corners (passive when every corner is).
    pub fn actuation(&self) -> Actuation {
        self.corners
            .iter()
            .map(|c| c.actuation())
            .find(|&a| a != Actuation::Passive)
            .unwrap_or(Actuation::Passive)
    }

    #[inline(always)]
    fn derivative_of<S: States<L>>(&self, x: &S, input: [L; C], road: [f64; C]) -> S {
        let zero = L::splat(0.0);
        let mut dx = S::splat(0.0);
        let (mut f, mut m_pitch, mut m_roll) = (zero, zero, zero);
        for c in 0..C {
            let q = self.corner_state(x, c);
            let strut = self.corners[c].strut(&q, input[c]);
            let corner = &self.corners[c];
            let f_c = -strut.suspension_n + strut.force_n;
            let (lx, ly) = self.levers_m[c];
            f = f + f_c;
            m_pitch = m_pitch + f_c * lx;
            m_roll = m_roll + f_c * ly;
            let tyre_n = corner.tyre_n_m() * (q[XU] - L::splat(road[c]));
            let k = Self::BODY + CORNER_STATES * c;
            dx[k] = q[3];
            dx[k + 1] = (strut.suspension_n - tyre_n - strut.force_n) / corner.unsprung_mass_kg();
            dx[k + 2] = strut.dfa;
            dx[k + 3] = strut.dxv;
        }
        dx[0] = x[1];
        dx[1] = f * self.inv_mass;
        dx[2] = x[3];
        dx[3] = m_pitch * self.inv_pitch_inertia;
        if C == 4 {
            dx[4] = x[5];
            dx[5] = m_roll * self.inv_roll_inertia;
        }
        dx
    }

    #[inline(always)]
    fn hold_of<S: States<L>>(&self, x: &mut S, desired_force_n: [L; C]) {
        for (c, force) in desired_force_n.into_iter().enumerate() {
            if self.corners[c].actuation() == Actuation::Ideal {
                x[Self::BODY + CORNER_STATES * c + 2] = force;
            }
        }
    }

    #[inline(always)]
    fn valve_taken_of(&self, valve_v: [L; C]) -> [L; C] {
        std::array::from_fn(|c| {
            if self.corners[c].actuation() == Actuation::Ideal {
                L::splat(0.0)
            } else {
                valve_v[c]
            }
        })
    }

    #[inline(always)]
    fn start_of<S: States<L>>(&self, x: &mut S, c_cmd_n_s_m: [L; C]) {
        if self.actuation() == Actuation::SemiActive {
            for (c, cmd) in c_cmd_n_s_m.into_iter().enumerate() {
                if self.corners[c].actuation() != Actuation::SemiActive {
                    continue;
                }
                let mut q = self.corner_state(x, c);
                self.corners[c].start(&mut q, cmd);
                x[Self::BODY + CORNER_STATES * c + 3] = q[XV];
            }
            self.settle_of(x);
        }
    }

    #[inline(always)]
    fn settle_of<S: States<L>>(&self, x: &mut S) {
        if self.actuation() == Actuation::SemiActive {
            for c in 0..C {
                if self.corners[c].actuation() != Actuation::SemiActive {
                    continue;
                }
                let mut q = self.corner_state(x, c);
                self.corners[c].settle(&mut q);
                x[Self::BODY + CORNER_STATES * c + 2] = q[FA];
            }
        }
    }
}

macro_rules! car_dynamics {
    ($corners:literal, $vars:ident, $names:ident) => {
        impl<L: Lane> Dynamics<L> for CarDynamics<L, $corners> {
            type State = [L; car_states($corners)];
            type Input = [L; $corners];
            type Heights = [f64; $corners];
            const STATE_VARS: &'static [StateVar] = &$vars;
            const STATE_NAMES: &'static [&'static str] = &$names;

            /// The module's equations: each corner's strut (eqs. (4)-(10) of the quarter car
            /// at the body side of the corner), the body's heave, pitch (and roll) from the
            /// struts' forces.
            #[inline(always)]
            fn derivative(
                &self,
                x: &Self::State,
                input: [L; $corners],
                road: [f64; $corners],
            ) -> Self::State {
                self.derivative_of(x, input, road)
            }

            /// The seat's vertical acceleration [m/s^2].
            #[inline(always)]
            fn body_accel_m_s2(&self, x: &Self::State) -> L {
                self.seat_accel_m_s2(&self.body_accel(x))
            }

            #[inline(always)]
            fn hold(&self, x: &mut Self::State, desired_force_n: [L; $corners]) {
                self.hold_of(x, desired_force_n)
            }

            #[inline(always)]
            fn valve_taken(&self, valve_v: [L; $corners]) -> [L; $corners] {
                self.valve_taken_of(valve_v)
            }

            #[inline(always)]
            fn start(&self, x: &mut Self::State, input: [L; $corners]) {
                self.start_of(x, input)
            }

            #[inline(always)]
            fn settle(&self, x: &mut Self::State) {
                self.settle_of(x)
            }
        }
    };
}

car_dynamics!(2, HALF_VARS, HALF_STATE_NAMES);
car_dynamics!(4, FULL_VARS, FULL_STATE_NAMES);

impl<const C: usize> CarDynamics<f64, C> {
    /// One run of `car` with the active plant's actuator structure `actuation`.
    pub fn of(car: &Car<C>, actuation: Actuation) -> Self {
        Self::new(actuation, std::slice::from_ref(car))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_body_is_chronos_sedan_with_a_quarter_of_it_on_every_corner() {
        let body = Body::default();
        assert_eq!(body.corner_mass_kg(true), 312.5);
        assert_eq!(body.corner_mass_kg(false), 312.5);
        assert_eq!(body.wheelbase_m(), 2.776);
        let index = body.pitch_inertia_kg_m2 / (body.mass_kg * 1.388 * 1.388);
        assert!((index - 0.392).abs() < 1e-3, "dynamic index {index}");
    }

    #[test]
    fn names_and_vars_follow_the_layout() {
        assert_eq!(FULL_VARS[0], StateVar::Heave);
        assert_eq!(FULL_VARS[4], StateVar::Angle);
        assert_eq!(FULL_VARS[6], StateVar::Xu);
        assert_eq!(FULL_STATE_NAMES[6 + 4 * 3], "xu_rr");
        assert_eq!(HALF_VARS[4 + 4 + 3], StateVar::Xv);
        assert_eq!(HALF_STATE_NAMES[4 + 4], "xu_r");
        for (c, name) in FULL_CORNERS.iter().enumerate() {
            assert_eq!(FULL_STATE_NAMES[6 + 4 * c], format!("xu_{name}"));
        }
    }
}
