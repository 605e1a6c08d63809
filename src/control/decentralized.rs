//! Decentralized control of a half or full car: every corner runs its own quarter-car
//! controller (outer law and force loop) on that corner's own states, the body side of its strut
//! for `xs`, `vs` ([`crate::model::car::CarDynamics::corner_state`]), its own wheel, actuator
//! and road, designed with the corner's static sprung mass as its Ms.

use crate::control::{AnyController, ControllerDesign, ControllerKind, Gains};
use crate::model::QuarterCar;
use crate::model::car::CarDynamics;
use crate::numeric::{Lane, States};
use crate::sim::{Command, Controller};

/// C quarter-car controllers `K`, one per corner, over the car's geometry.
#[derive(Debug, Clone)]
pub struct Decentralized<L, K, const C: usize> {
    /// The car whose corner states the controllers read (only its lever arms are used).
    car: CarDynamics<L, C>,
    /// Each corner's controller, in the car's corner order.
    pub corners: [K; C],
}

impl<L: Lane, K, const C: usize> Decentralized<L, K, C> {
    /// Corner `c` of `car` runs `corners[c]`.
    pub fn new(car: CarDynamics<L, C>, corners: [K; C]) -> Self {
        Self { car, corners }
    }
}

impl<L: Lane, S: States<L>, K: Controller<L>, const C: usize> Controller<L, S, [L; C], [L; C]>
    for Decentralized<L, K, C>
{
    #[inline(always)]
    fn update(&mut self, x: &S) -> Command<[L; C]> {
        self.update_on_road(x, [L::splat(0.0); C])
    }

    #[inline(always)]
    fn update_on_road(&mut self, x: &S, road_m: [L; C]) -> Command<[L; C]> {
        let mut command = Command {
            desired_force_n: [L::splat(0.0); C],
            valve_v: [L::splat(0.0); C],
        };
        for (c, controller) in self.corners.iter_mut().enumerate() {
            let q = self.car.corner_state(x, c);
            let one = controller.update_on_road(&q, road_m[c]);
            command.desired_force_n[c] = one.desired_force_n;
            command.valve_v[c] = one.valve_v;
        }
        command
    }

    fn reset(&mut self) {
        for controller in &mut self.corners {
            controller.reset();
        }
    }

    fn park_lane(&mut self, lane: usize) {
        for controller in &mut self.corners {
            controller.park_lane(lane);
        }
    }
}

/// The controller of a half or full car: one quarter-car controller per corner, or the
/// centralized LQR of the whole car ([`super::car_lqr`]), dispatched without a virtual call.
#[derive(Debug, Clone)]
pub enum CarController<L, const C: usize> {
    /// Every corner its own controller.
    Decentralized(Decentralized<L, super::AnyController<L>, C>),
    /// `lqr`: one gain on the whole car's state.
    Lqr(super::car_lqr::CarLqr<L, C>),
}

impl<L: Lane, S: States<L>, const C: usize> Controller<L, S, [L; C], [L; C]>
    for CarController<L, C>
{
    #[inline(always)]
    fn update(&mut self, x: &S) -> Command<[L; C]> {
        match self {
            CarController::Decentralized(d) => d.update(x),
            CarController::Lqr(l) => l.update(x),
        }
    }

    #[inline(always)]
    fn update_on_road(&mut self, x: &S, road_m: [L; C]) -> Command<[L; C]> {
        match self {
            CarController::Decentralized(d) => d.update_on_road(x, road_m),
            CarController::Lqr(l) => l.update_on_road(x, road_m),
        }
    }

    #[inline(always)]
    fn see_road(&mut self, t_s: f64, road: &dyn Fn(f64) -> f64) {
        match self {
            CarController::Decentralized(d) => {
                Controller::<L, S, [L; C], [L; C]>::see_road(d, t_s, road)
            }
            CarController::Lqr(l) => Controller::<L, S, [L; C], [L; C]>::see_road(l, t_s, road),
        }
    }

    #[inline(always)]
    fn see_tracks(&mut self, t_s: f64, road: &dyn Fn(f64) -> [f64; 2]) {
        match self {
            CarController::Decentralized(d) => {
                Controller::<L, S, [L; C], [L; C]>::see_tracks(d, t_s, road)
            }
            CarController::Lqr(l) => Controller::<L, S, [L; C], [L; C]>::see_tracks(l, t_s, road),
        }
    }

    fn reset(&mut self) {
        match self {
            CarController::Decentralized(d) => Controller::<L, S, [L; C], [L; C]>::reset(d),
            CarController::Lqr(l) => Controller::<L, S, [L; C], [L; C]>::reset(l),
        }
    }

    fn park_lane(&mut self, lane: usize) {
        match self {
            CarController::Decentralized(d) => {
                Controller::<L, S, [L; C], [L; C]>::park_lane(d, lane)
            }
            CarController::Lqr(l) => Controller::<L, S, [L; C], [L; C]>::park_lane(l, lane),
        }
    }
}

/// The decentralized controller of mode `kind` for `car` (its nominal model, which every
/// corner's controller is designed for) running on `dynamics` (the car the run integrates,
/// whose lever arms give the corners' states): corner `c` designed with its own static sprung
/// mass and corner vehicle, the rest of `design` shared, with `gains[c]` and the force loop
/// `force_loops[c]`; a corner without an actuator is passive under every mode.
pub fn for_car<const C: usize>(
    car: &crate::model::car::Car<C>,
    dynamics: CarDynamics<f64, C>,
    kind: super::ControllerKind,
    gains: [&super::Gains; C],
    force_loops: [&super::ForceLoopGains; C],
    design: &super::ControllerDesign,
) -> Decentralized<f64, super::AnyController, C> {
    let corners = std::array::from_fn(|c| {
        let vehicle = car.corners[c].vehicle;
        let corner = super::ControllerDesign {
            sprung_mass_kg: vehicle.sprung_mass_kg,
            nominal_vehicle: vehicle,
            force_loop: *force_loops[c],
            ..*design
        };
        // a passive axle's corners command nothing
        let kind = if car.corners[c].actuator.is_some() {
            kind
        } else {
            super::ControllerKind::Passive
        };
        super::AnyController::new(kind, gains[c], &corner)
    });
    Decentralized::new(dynamics, corners)
}

/// The controller of mode `kind` for `car` (its nominal model) running on `dynamics`: `lqr`
/// with `centralized` the whole car's LQR ([`super::car_lqr::CarLqr`], with the weights of
/// `gains[0]`, previewing the road as `preview` says), every other mode (and lqr per corner)
/// [`for_car`]'s decentralized one.
#[allow(clippy::too_many_arguments)]
pub fn car_controller<const C: usize>(
    car: &crate::model::car::Car<C>,
    dynamics: CarDynamics<f64, C>,
    kind: super::ControllerKind,
    gains: [&super::Gains; C],
    force_loops: [&super::ForceLoopGains; C],
    design: &super::ControllerDesign,
    centralized: bool,
    preview: Option<&super::car_lqr::CarPreviewSpec>,
) -> CarController<f64, C> {
    let any_active = car.corners.iter().any(|c| c.actuator.is_some());
    if kind == super::ControllerKind::Lqr && centralized && any_active {
        return CarController::Lqr(super::car_lqr::CarLqr::for_lanes(
            dynamics,
            std::slice::from_ref(gains[0]),
            std::slice::from_ref(car),
            |c| {
                let vehicle = car.corners[c].vehicle;
                vec![super::ControllerDesign {
                    sprung_mass_kg: vehicle.sprung_mass_kg,
                    nominal_vehicle: vehicle,
                    force_loop: *force_loops[c],
                    ..*design
                }]
            },
            preview,
        ));
    }
    CarController::Decentralized(for_car(car, dynamics, kind, gains, force_loops, design))
}

/// What corner `corner`'s controller is designed with: `design` with the corner's static
/// sprung mass as its Ms and the corner's vehicle as the nominal one (as for one run of the
/// car, [`crate::config::Config::car_controller`]).
pub fn corner_design(design: &ControllerDesign, corner: &QuarterCar) -> ControllerDesign {
    ControllerDesign {
        sprung_mass_kg: corner.vehicle.sprung_mass_kg,
        nominal_vehicle: corner.vehicle,
        ..*design
    }
}

/// The mode a corner runs: `kind`, or passive on a corner without an actuator (a passive
/// axle commands nothing).
pub fn corner_kind(kind: ControllerKind, corner: &QuarterCar) -> ControllerKind {
    if corner.actuator.is_some() {
        kind
    } else {
        ControllerKind::Passive
    }
}

impl<L: Lane, const C: usize> Decentralized<L, AnyController<L>, C> {
    /// Every corner's controller of mode `kind` for `L::WIDTH` runs of the car `car`: lane `i`
    /// with `gains[i]` and corner `c` designed with `designs[i][c]`; a corner without an
    /// actuator in lane 0's car (the same in every lane of a batch) is passive.
    pub fn for_lanes(
        car: CarDynamics<L, C>,
        corners: &[QuarterCar; C],
        kind: ControllerKind,
        gains: &[Gains],
        designs: &[[ControllerDesign; C]],
    ) -> Self {
        let controllers = std::array::from_fn(|c| {
            let designs: Vec<ControllerDesign> = designs.iter().map(|d| d[c]).collect();
            AnyController::for_lanes(corner_kind(kind, &corners[c]), gains, &designs)
        });
        Self::new(car, controllers)
    }
}
