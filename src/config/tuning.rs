//! The tuning problems of a configuration: its `[tune]` settings on the scenarios of its tuned
//! roads, for controllers designed for its nominal plant. The tuners themselves
//! ([`crate::tune`]) take those parts, not the configuration.

use std::sync::Arc;

use super::Config;
use crate::batch::Isa;
use crate::control::{ControllerKind, Gains};
use crate::model::car::{CarDynamics, CarModel};
use crate::road::RoadError;
use crate::road::WheelRoad;
use crate::road::wheels::WheelTracks;
use crate::robust::RoadScenarios;
use crate::scenario::car::CarPlant;
use crate::tune::car::{CarCase, CarRoadScenarios, CarRoads};
use crate::tune::cost::{CostSetupError, SuspensionCost};
use crate::tune::design::{DesignError, DesignProblem};
use crate::tune::run::{TuneError, Tuning};

impl Config {
    /// The scenarios of every road of `tune.roads`, in order.
    pub fn tune_roads(&self) -> Result<Vec<RoadScenarios>, RoadError> {
        self.tune
            .roads
            .iter()
            .map(|&road| self.road_scenarios(road))
            .collect()
    }

    /// The tuning cost of `[tune]` ([`SuspensionCost::new`]); the gains other than the eight
    /// tuned ones come from `base_gains`.
    pub fn suspension_cost(&self, base_gains: &Gains) -> Result<SuspensionCost, CostSetupError> {
        SuspensionCost::new(
            &self.tune,
            self.controller_design(),
            self.tune_roads()?,
            base_gains,
        )
    }

    /// The design problem of `[tune]` ([`DesignProblem::for_controller`] of
    /// [`Config::tuned_controller`]).
    pub fn design_problem(&self, base_gains: &Gains) -> Result<DesignProblem, DesignError> {
        if self.car.model != CarModel::Quarter {
            return DesignProblem::for_car(
                &self.tune,
                self.tuned_controller(),
                self.controller_design(),
                self.car_case()?,
                base_gains,
            );
        }
        let roads = self.tune_roads().map_err(CostSetupError::from)?;
        DesignProblem::for_controller(
            &self.tune,
            self.tuned_controller(),
            self.controller_design(),
            roads,
            base_gains,
        )
    }

    /// The mode `tune` searches the gains of: on a force actuator lqr when `controller.kind`
    /// is lqr (`--controller lqr`), fstsmc otherwise; the configured `controller.kind` on the
    /// semi-active damper (default skyhook).
    pub fn tuned_controller(&self) -> ControllerKind {
        if self.actuator_kind == crate::model::ActuatorKind::SemiActive
            || self.controller == ControllerKind::Lqr
        {
            self.controller
        } else {
            ControllerKind::Fstsmc
        }
    }

    /// The tune of `[tune]` ([`Tuning::for_controller`] of [`Config::tuned_controller`]), its
    /// candidates run on `lanes`.
    pub fn tuning(&self, base_gains: &Gains, lanes: Option<Isa>) -> Result<Tuning, TuneError> {
        Tuning::check(&self.tune)?;
        if self.car.model != CarModel::Quarter {
            let car = self.car_case()?;
            return Tuning::for_car(
                &self.tune,
                self.tuned_controller(),
                self.controller_design(),
                car,
                base_gains,
            );
        }
        let roads = self
            .tune_roads()
            .map_err(|e| DesignError::from(CostSetupError::from(e)))?;
        Tuning::for_controller(
            &self.tune,
            self.tuned_controller(),
            self.controller_design(),
            roads,
            base_gains,
            lanes,
        )
    }
}

impl Config {
    /// The half or full car's roads of `tune.roads` and its plants (the nominal car and the
    /// robust draws of `tune.robust`, [`crate::robust::car_draws`]), for
    /// [`DesignProblem::for_car`]; a road whose tracks cannot be built is
    /// [`DesignError::CarRoad`].
    pub fn car_case(&self) -> Result<Arc<dyn CarCase>, DesignError> {
        match self.car.model {
            CarModel::Half => Ok(Arc::new(self.car_roads::<2>()?)),
            _ => Ok(Arc::new(self.car_roads::<4>()?)),
        }
    }

    fn car_roads<const C: usize>(&self) -> Result<CarRoads<C>, DesignError>
    where
        CarDynamics<f64, C>: CarPlant<C>,
        WheelTracks<C>: WheelRoad<[f64; C]>,
        [f64; C]: Default,
    {
        let mut roads = Vec::new();
        for &road in &self.tune.roads {
            let tracks = self.wheel_tracks::<C>(road).map_err(DesignError::CarRoad)?;
            roads.push(CarRoadScenarios {
                road,
                active: self.car_scenario(road, tracks.clone(), self.tuned_controller()),
                passive: self.car_scenario(road, tracks, crate::control::ControllerKind::Passive),
            });
        }
        let r = &self.tune.design.robust;
        let damper = self.actuator_kind == crate::model::ActuatorKind::SemiActive;
        Ok(CarRoads::new(roads, r.seed, r.draws, r.spread, damper)?
            .with_lqr(self.car.lqr_centralized, self.preview))
    }
}
