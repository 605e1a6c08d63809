//! The half and full car as a design problem ([`super::design::DesignProblem::for_car`]): every
//! candidate runs on the car's own scenarios, every corner through its own controller and force
//! loop ([`crate::control::decentralized::for_car`]), with one set of gains shared by every
//! corner or one per axle ([`CornerGains`]); lqr is the whole car's centralized design
//! ([`crate::control::car_lqr::CarLqr`], with its `[preview]`) unless `[controller] lqr =
//! "per-corner"` ([`crate::control::decentralized::car_controller`]), on the nominal car and the robust draws of
//! [`crate::robust::car_draws`] (the body's mass, inertias and centre of mass, and each corner's
//! parameters, drawn independently per corner; the same draws for every candidate).
//!
//! The runs are scalar: the SIMD lanes run the quarter car only.

use crate::control::car_lqr::CarPreviewSpec;
use crate::control::preview::PreviewSettings;
use crate::control::{ControllerDesign, ControllerKind, decentralized};
use crate::metrics::Metrics;
use crate::model::car::{CarDynamics, CarModel, CornerPlace};
use crate::road::RoadKind;
use crate::road::WheelRoad;
use crate::road::wheels::WheelTracks;
use crate::robust::{self, CarDraw, SpreadError};
use crate::scenario::car::{CarPlant, CarScenario};
use crate::sim::{Divergence, Nothing};

use super::decision::Candidate;

/// Whose gains a car's corners run with (`[tune] corners`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CornerGains {
    /// One set for every corner (default).
    #[default]
    Shared,
    /// One set per axle: the decision vector is the front axle's gains, then the rear's.
    Axle,
}

impl CornerGains {
    /// The values of `[tune] corners`.
    pub const NAMES: [&'static str; 2] = ["shared", "axle"];

    /// Its name in the configuration.
    pub fn name(self) -> &'static str {
        match self {
            Self::Shared => "shared",
            Self::Axle => "axle",
        }
    }

    /// The setting of `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "shared" => Some(Self::Shared),
            "axle" => Some(Self::Axle),
            _ => None,
        }
    }
}

/// One road of a car's problem: its scenarios with and without the actuators.
#[derive(Debug, Clone)]
pub struct CarRoadScenarios<const C: usize> {
    /// The case.
    pub road: RoadKind,
    /// The car with its actuators (the active controllers').
    pub active: CarScenario<C>,
    /// The passive car on the same tracks.
    pub passive: CarScenario<C>,
}

/// The roads of a car's problem and the plants every candidate runs on.
#[derive(Debug, Clone)]
pub struct CarRoads<const C: usize> {
    /// The roads, in `tune.roads` order.
    pub roads: Vec<CarRoadScenarios<C>>,
    /// The nominal car's draw first, then the robust draws.
    pub plants: Vec<CarDraw<C>>,
    /// Whether lqr is the whole car's centralized design (`[controller] lqr`, default true)
    /// or one per corner.
    pub lqr_centralized: bool,
    /// What the centralized lqr previews of the road (`[preview]`; none by default).
    pub preview: PreviewSettings,
}

impl<const C: usize> CarRoads<C> {
    /// The roads with the nominal car and `draws` cars drawn by
    /// [`robust::car_draws`]`(seed, draws, spread, damper)`.
    pub fn new(
        roads: Vec<CarRoadScenarios<C>>,
        seed: u64,
        draws: usize,
        spread: f64,
        damper: bool,
    ) -> Result<Self, SpreadError> {
        let mut plants = vec![CarDraw::nominal()];
        plants.extend(robust::car_draws::<C>(seed, draws, spread, damper)?);
        Ok(Self {
            roads,
            plants,
            lqr_centralized: true,
            preview: PreviewSettings::default(),
        })
    }

    /// The same roads with lqr centralized or per corner, previewing as `preview` says (the
    /// centralized design alone reads it).
    pub fn with_lqr(self, centralized: bool, preview: PreviewSettings) -> Self {
        Self {
            lqr_centralized: centralized,
            preview,
            ..self
        }
    }
}

/// What the design problem asks of a car's roads, whatever its number of corners.
pub trait CarCase: Send + Sync + std::fmt::Debug {
    /// The model (half or full).
    fn model(&self) -> CarModel;
    /// The roads, in order.
    fn roads(&self) -> Vec<RoadKind>;
    /// The length of road `r`'s run [s].
    fn duration_s(&self, r: usize) -> f64;
    /// The plants per road (the nominal one and the draws).
    fn plants(&self) -> usize;
    /// Whether lqr is one centralized design on the whole car (then one pair of weights).
    fn lqr_centralized(&self) -> bool;
    /// Whether a force loop runs between the controllers and the actuators (not on the
    /// ideal actuator).
    fn through_force_loop(&self) -> bool;
    /// Runs mode `kind` on road `r` and plant `d`, the front corners with `axles[0]`, the rear
    /// ones with `axles[1]` (their gains and force loops), the rest of `design` shared.
    fn run(
        &self,
        r: usize,
        d: usize,
        kind: ControllerKind,
        axles: &[Candidate; 2],
        design: &ControllerDesign,
    ) -> Result<Metrics, Divergence>;
}

impl<const C: usize> CarCase for CarRoads<C>
where
    CarDynamics<f64, C>: CarPlant<C>,
    WheelTracks<C>: WheelRoad<[f64; C]>,
    [f64; C]: Default,
{
    fn model(&self) -> CarModel {
        if C == 4 {
            CarModel::Full
        } else {
            CarModel::Half
        }
    }

    fn roads(&self) -> Vec<RoadKind> {
        self.roads.iter().map(|r| r.road).collect()
    }

    fn duration_s(&self, r: usize) -> f64 {
        self.roads[r].active.timing.duration_s
    }

    fn plants(&self) -> usize {
        self.plants.len()
    }

    fn lqr_centralized(&self) -> bool {
        self.lqr_centralized
    }

    fn through_force_loop(&self) -> bool {
        self.roads
            .first()
            .is_none_or(|r| r.active.actuation != crate::model::Actuation::Ideal)
    }

    fn run(
        &self,
        r: usize,
        d: usize,
        kind: ControllerKind,
        axles: &[Candidate; 2],
        design: &ControllerDesign,
    ) -> Result<Metrics, Divergence> {
        let road = &self.roads[r];
        let nominal = if kind.is_active() {
            &road.active
        } else {
            &road.passive
        };
        let perturbed = CarScenario {
            car: self.plants[d].apply_to_car(&nominal.car),
            ..nominal.clone()
        };
        let places = CornerPlace::of::<C>();
        let axle = |c: usize| &axles[usize::from(!places[c].front)];
        // the controllers are designed for the nominal car and read the corners of the car
        // that runs (its lever arms: a corner's sensors measure its own strut); the
        // centralized lqr takes the front axle's weights (the only ones it is tuned with)
        let mut controller = decentralized::car_controller(
            &nominal.car,
            perturbed.dynamics(),
            kind,
            std::array::from_fn(|c| &axle(c).gains),
            std::array::from_fn(|c| &axle(c).force_loop),
            design,
            self.lqr_centralized,
            Some(&CarPreviewSpec {
                settings: self.preview,
                delay_s: nominal.road.delay_s,
            }),
        );
        perturbed.run(&mut controller, &mut Nothing)
    }
}
