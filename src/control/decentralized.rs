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
