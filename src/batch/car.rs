//! The half and full car in SIMD lanes: many runs of a car of C corners on one pair of tracks
//! and one timing stepped together, one car per lane, each lane with the bits of that car's
//! scalar run ([`crate::scenario::car::CarScenario::run`]).
//!
//! A lane is a [`CarLaneSpec`]: its car (body, geometry and corners), its controller mode and
//! gains, and what each corner's controller is designed with. The lanes of one batch share the
//! tracks (so the rear wheels' delay: cars of another wheelbase belong on tracks of their own)
//! and one plant structure (every lane passive, or every lane with the same actuator on the
//! same corners), but not the controller mode: a group of lanes of several modes runs each
//! mode on every lane and keeps, per lane, the command of that lane's own mode (a select per
//! corner; each lane's arithmetic is its own, so the others' modes change none of its bits).
//! That is what lets `susp compare` put a road's active controllers in one group.
//!
//! The step is the one of [`crate::sim::run_lanes`] over [`CarDynamics`], the controllers
//! those of [`Decentralized::for_lanes`], the measures those of [`CarMetricsAccumulator`]:
//! the code of one run, at the lane type.

use super::{BatchError, Isa};
use crate::control::decentralized::{Decentralized, corner_design};
use crate::control::{AnyController, ControllerDesign, ControllerKind, Gains};
use crate::metrics::Metrics;
use crate::metrics::car::CarMetricsAccumulator;
use crate::metrics::iso2631::ComfortAccumulator;
use crate::model::car::{Car, CarDynamics};
use crate::model::{Actuation, Dynamics};
use crate::numeric::{Lane, V};
use crate::road::WheelRoad;
use crate::scenario::car::CarScenario;
use crate::sim::{Command, Controller, Divergence, Limits, Timing, run_lanes};

/// One run of a car batch.
#[derive(Debug, Clone, PartialEq)]
pub struct CarLaneSpec<const C: usize> {
    /// The car (possibly with perturbed body or corners), with its actuators for an active
    /// mode and without for passive, as [`CarScenario::car`].
    pub car: Car<C>,
    /// The structure of its active corners, as [`CarScenario::actuation`].
    pub actuation: Actuation,
    /// The controller mode of every corner with an actuator (the others are passive).
    pub kind: ControllerKind,
    /// The controller's gains, the same at every corner.
    pub gains: Gains,
    /// What each corner's controller is designed with (its nominal Ms and vehicle, the valve
    /// limit, Ts, the force loop), in corner order.
    pub designs: [ControllerDesign; C],
    /// Valve command limit [V] of the saturation measure, as [`CarScenario::u_max_v`].
    pub u_max_v: Option<f64>,
    /// Rattle-space limit [m] of every corner's working-space measure.
    pub rattle_space_m: f64,
}

impl<const C: usize> CarLaneSpec<C> {
    /// The run of `scenario` under mode `kind` with `gains`, each corner designed with
    /// `design` at its own static sprung mass and vehicle: what
    /// [`crate::config::Config::car_controller`] builds for one run.
    pub fn new(
        scenario: &CarScenario<C>,
        kind: ControllerKind,
        gains: Gains,
        design: &ControllerDesign,
    ) -> Self {
        Self {
            car: scenario.car.clone(),
            actuation: scenario.actuation,
            kind,
            gains,
            designs: std::array::from_fn(|c| corner_design(design, &scenario.car.corners[c])),
            u_max_v: scenario.u_max_v,
            rattle_space_m: scenario.rattle_space_m,
        }
    }

    /// The plant structure: the active corners' actuation and which corners have one.
    fn structure(&self) -> (Actuation, [bool; C]) {
        let active = std::array::from_fn(|c| self.car.corners[c].actuator.is_some());
        let actuation = if active.contains(&true) {
            self.actuation
        } else {
            Actuation::Passive
        };
        (actuation, active)
    }
}

/// The name of a plant structure for [`BatchError::MixedPlants`].
fn structure_name<const C: usize>((actuation, active): (Actuation, [bool; C])) -> &'static str {
    match (actuation, active.iter().all(|&a| a)) {
        (Actuation::Passive, _) => "passive",
        (a, true) => a.name(),
        (Actuation::Hydraulic, false) => "hydraulic on some corners",
        (Actuation::Ideal, false) => "ideal on some corners",
        (Actuation::SemiActive, false) => "semi-active on some corners",
    }
}

/// Runs every lane of `lanes` on `road` over `timing`, stopping a lane at `limits`, on the
/// instruction set `isa` (an error if the CPU lacks it). Lanes are taken `isa.width()` at a
/// time, in order; a last partial group runs on [`Isa::for_remainder`]'s kernel with copies in
/// its spare lanes that are dropped. Returns one result per lane, in order, each bit for bit
/// that lane's scalar run on `road`.
pub fn run_car_batch_on<R, const C: usize>(
    isa: Isa,
    road: &R,
    timing: &Timing,
    limits: &Limits,
    lanes: &[CarLaneSpec<C>],
) -> Result<Vec<Result<Metrics, Divergence>>, BatchError>
where
    R: WheelRoad<[f64; C]> + ?Sized,
    [f64; C]: Default,
    CarDynamics<f64, C>: Dynamics<f64, Input = [f64; C], Heights = [f64; C]>,
    CarDynamics<V<2>, C>: Dynamics<V<2>, Input = [V<2>; C], Heights = [f64; C]>,
    CarDynamics<V<4>, C>: Dynamics<V<4>, Input = [V<4>; C], Heights = [f64; C]>,
    CarDynamics<V<8>, C>: Dynamics<V<8>, Input = [V<8>; C], Heights = [f64; C]>,
{
    if !isa.is_available() {
        return Err(BatchError::Unavailable(isa));
    }
    let Some(first) = lanes.first() else {
        return Ok(Vec::new());
    };
    if let Some(lane) = lanes
        .iter()
        .position(|s| s.structure() != first.structure())
    {
        return Err(BatchError::MixedPlants {
            lane,
            expected: structure_name(first.structure()),
            found: structure_name(lanes[lane].structure()),
        });
    }
    ComfortAccumulator::new(timing.dt_s)?;
    let shared = Shared {
        road,
        timing,
        limits,
    };
    let mut out = Vec::with_capacity(lanes.len());
    for group in lanes.chunks(isa.width()) {
        let isa = isa.for_remainder(group.len());
        out.extend(match isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: checked above that the CPU has AVX-512F (`for_remainder` only narrows
            // to an available kernel)
            Isa::Avx512 => unsafe { x86::avx512(&shared, group) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above, AVX2
            Isa::Avx2 => unsafe { x86::avx2(&shared, group) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above, AVX2
            Isa::Avx2x8 => unsafe { x86::avx2x8(&shared, group) },
            #[cfg(target_arch = "aarch64")]
            Isa::Neon => run_group::<V<2>, R, C>(&shared, group),
            _ => run_group::<f64, R, C>(&shared, group),
        });
    }
    Ok(out)
}

/// [`run_car_batch_on`] on the instruction set of [`Isa::from_env`].
pub fn run_car_batch<R, const C: usize>(
    road: &R,
    timing: &Timing,
    limits: &Limits,
    lanes: &[CarLaneSpec<C>],
) -> Result<Vec<Result<Metrics, Divergence>>, BatchError>
where
    R: WheelRoad<[f64; C]> + ?Sized,
    [f64; C]: Default,
    CarDynamics<f64, C>: Dynamics<f64, Input = [f64; C], Heights = [f64; C]>,
    CarDynamics<V<2>, C>: Dynamics<V<2>, Input = [V<2>; C], Heights = [f64; C]>,
    CarDynamics<V<4>, C>: Dynamics<V<4>, Input = [V<4>; C], Heights = [f64; C]>,
    CarDynamics<V<8>, C>: Dynamics<V<8>, Input = [V<8>; C], Heights = [f64; C]>,
{
    run_car_batch_on(Isa::from_env()?, road, timing, limits, lanes)
}

/// What every lane of a car batch shares.
struct Shared<'a, R: ?Sized> {
    road: &'a R,
    timing: &'a Timing,
    limits: &'a Limits,
}

/// The controllers of a group: one [`Decentralized`] per mode present, each with the lanes of
/// its mode in its mask (the other lanes hold copies of its first lane's gains and designs, and
/// their commands are dropped).
struct ModeLanes<L: Lane, const C: usize> {
    modes: Vec<(CornerControllers<L, C>, L::Mask)>,
}

/// Every corner's controller of one mode, for the lanes of a group.
type CornerControllers<L, const C: usize> = Decentralized<L, AnyController<L>, C>;

impl<L: Lane, S: crate::numeric::States<L>, const C: usize> Controller<L, S, [L; C], [L; C]>
    for ModeLanes<L, C>
{
    #[inline(always)]
    fn update(&mut self, x: &S) -> Command<[L; C]> {
        self.update_on_road(x, [L::splat(0.0); C])
    }

    #[inline(always)]
    fn update_on_road(&mut self, x: &S, road_m: [L; C]) -> Command<[L; C]> {
        let (first, rest) = self
            .modes
            .split_first_mut()
            .expect("a group has at least one mode");
        let mut command = first.0.update_on_road(x, road_m);
        for (controller, mask) in rest {
            let one = controller.update_on_road(x, road_m);
            for c in 0..C {
                command.desired_force_n[c] =
                    L::select(*mask, one.desired_force_n[c], command.desired_force_n[c]);
                command.valve_v[c] = L::select(*mask, one.valve_v[c], command.valve_v[c]);
            }
        }
        command
    }

    fn see_road(&mut self, t_s: f64, road: &dyn Fn(f64) -> f64) {
        for (controller, _) in &mut self.modes {
            <Decentralized<L, AnyController<L>, C> as Controller<L, S, [L; C], [L; C]>>::see_road(
                controller, t_s, road,
            );
        }
    }

    fn reset(&mut self) {
        for (controller, _) in &mut self.modes {
            <Decentralized<L, AnyController<L>, C> as Controller<L, S, [L; C], [L; C]>>::reset(
                controller,
            );
        }
    }

    fn park_lane(&mut self, lane: usize) {
        for (controller, _) in &mut self.modes {
            <Decentralized<L, AnyController<L>, C> as Controller<L, S, [L; C], [L; C]>>::park_lane(
                controller, lane,
            );
        }
    }
}

/// One group of at most `L::WIDTH` lanes (missing lanes repeat the last spec and are dropped).
#[inline(always)]
fn run_group<L: Lane, R, const C: usize>(
    shared: &Shared<'_, R>,
    specs: &[CarLaneSpec<C>],
) -> Vec<Result<Metrics, Divergence>>
where
    R: WheelRoad<[f64; C]> + ?Sized,
    [f64; C]: Default,
    CarDynamics<L, C>: Dynamics<L, Input = [L; C], Heights = [f64; C]>,
{
    let live = specs.len();
    debug_assert!((1..=L::WIDTH).contains(&live));
    let lane = |i: usize| &specs[i.min(live - 1)];
    let cars: Vec<Car<C>> = (0..L::WIDTH).map(|i| lane(i).car.clone()).collect();
    let actuation = specs[0].structure().0;
    let plant = CarDynamics::<L, C>::new(actuation, &cars);
    // the modes in order of their first lane
    let mut kinds: Vec<ControllerKind> = Vec::new();
    for spec in specs {
        if !kinds.contains(&spec.kind) {
            kinds.push(spec.kind);
        }
    }
    let modes = kinds
        .iter()
        .map(|&kind| {
            let own = specs.iter().position(|s| s.kind == kind).unwrap_or(0);
            let of = |i: usize| {
                let s = lane(i);
                if s.kind == kind { s } else { &specs[own] }
            };
            let gains: Vec<Gains> = (0..L::WIDTH).map(|i| of(i).gains).collect();
            let designs: Vec<[ControllerDesign; C]> =
                (0..L::WIDTH).map(|i| of(i).designs).collect();
            let mask =
                L::from_fn(|i| if lane(i).kind == kind { 1.0 } else { 0.0 }).gt(L::splat(0.5));
            let controller =
                Decentralized::for_lanes(plant, &specs[own].car.corners, kind, &gains, &designs);
            (controller, mask)
        })
        .collect();
    let mut controller = ModeLanes::<L, C> { modes };
    let rattle: Vec<f64> = (0..L::WIDTH).map(|i| lane(i).rattle_space_m).collect();
    let u_max: Vec<Option<f64>> = (0..L::WIDTH).map(|i| lane(i).u_max_v).collect();
    let mut metrics = CarMetricsAccumulator::<C, L>::for_lanes(
        &cars,
        actuation,
        shared.timing.dt_s,
        &rattle,
        &u_max,
    )
    .expect("the batch checked the step against the comfort filter");
    let (_, diverged) = run_lanes(
        &plant,
        shared.road,
        &mut controller,
        shared.timing,
        shared.limits,
        &mut metrics,
        live,
    );
    (0..live)
        .map(|i| match &diverged[i] {
            Some(divergence) => Err(divergence.clone()),
            None => Ok(metrics.finish_lane(i)),
        })
        .collect()
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! The car's group instantiated with the vector features on.
    use super::{CarLaneSpec, Divergence, Metrics, Shared, V, run_group};
    use crate::model::Dynamics;
    use crate::model::car::CarDynamics;
    use crate::road::WheelRoad;

    /// 8 lanes in zmm registers.
    ///
    /// # Safety
    /// The CPU must have AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn avx512<R, const C: usize>(
        shared: &Shared<'_, R>,
        group: &[CarLaneSpec<C>],
    ) -> Vec<Result<Metrics, Divergence>>
    where
        R: WheelRoad<[f64; C]> + ?Sized,
        [f64; C]: Default,
        CarDynamics<V<8>, C>: Dynamics<V<8>, Input = [V<8>; C], Heights = [f64; C]>,
    {
        run_group::<V<8>, R, C>(shared, group)
    }

    /// 4 lanes in ymm registers.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn avx2<R, const C: usize>(
        shared: &Shared<'_, R>,
        group: &[CarLaneSpec<C>],
    ) -> Vec<Result<Metrics, Divergence>>
    where
        R: WheelRoad<[f64; C]> + ?Sized,
        [f64; C]: Default,
        CarDynamics<V<4>, C>: Dynamics<V<4>, Input = [V<4>; C], Heights = [f64; C]>,
    {
        run_group::<V<4>, R, C>(shared, group)
    }

    /// 8 lanes in pairs of ymm registers.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn avx2x8<R, const C: usize>(
        shared: &Shared<'_, R>,
        group: &[CarLaneSpec<C>],
    ) -> Vec<Result<Metrics, Divergence>>
    where
        R: WheelRoad<[f64; C]> + ?Sized,
        [f64; C]: Default,
        CarDynamics<V<8>, C>: Dynamics<V<8>, Input = [V<8>; C], Heights = [f64; C]>,
    {
        run_group::<V<8>, R, C>(shared, group)
    }
}

#[cfg(test)]
mod tests;
