//! The suspension as a design problem: objectives and constraints on the metrics of
//! [`crate::metrics::METRICS`], searched over log or linear gain scales, robust over Monte Carlo
//! plants, on one or more roads. [`DesignProblem`] is a [`Problem`] with one cost, and
//! [`DesignProblem::as_pareto`] the same problem with a vector of objectives (for a Pareto
//! front), both over the *search coordinates* of its [`SearchSpace`] (`log10` of a log-scaled
//! gain).
//!
//! # What one candidate costs
//! A candidate (a decision vector of [`super::decision`]: the FSTSMC's gains or the LQR's
//! weights, and the gains of the force loop it runs through; or a semi-active law's gains) runs once per road `r` and plant `d`: the nominal
//! plant (`d = 0`) and the `N` draws of [`crate::robust::draws`]`(seed, N, spread)`, the same
//! draws for every candidate of every cycle (common random numbers, so two candidates are
//! compared on the same plants). The controller keeps the nominal design (`Fd = Ms uc` with the
//! nominal Ms) as in `susp compare --uncertainty`. Per plant `d`:
//!
//! - **cost** `J_d = sum_r sum_k w_k m_k(r, d) / s_k(r)` over `[tune.objective]`, where
//!   `s_k(r)` is the nominal passive suspension's value of metric `k` on road `r`
//!   (`normalize = "passive"`, the default; 1 when that value is 0, e.g. a valve measure of the
//!   passive car, or with `normalize = "none"`). Without `[tune.objective]`, `J_d` is the paper's
//!   cost of [`super::cost`] (`[tune.weights]` on the squared-response terms, the same sum in
//!   the same order, so the paper's setting gives the same bits as [`super::cost::SuspensionCost`]);
//! - **objectives** (Pareto) `f_i,d = sum_r m_i(r, d) / s_i(r)`;
//! - **violation** `V_d = sum_r sum_c max(0, m_c(r, d) - b_c) / |b_c|` over `[tune.constraints]`
//!   (`m_c <= b_c` in the metric's unit; the divisor is 1 when `b_c = 0`, e.g.
//!   `tire_liftoff_fraction = 0`, whose metric is itself a fraction), so one unit of violation
//!   is "100 % over the bound".
//!
//! They are aggregated over the `1 + N` plants by [`Aggregate::Mean`] (sums in plant order,
//! divided by `1 + N`) or [`Aggregate::Worst`] (the maximum). Either way a candidate is feasible
//! only if every constraint holds on every road and plant (a mean of non-negative violations
//! is 0 only if each is). A run that diverges makes the candidate
//! [`Evaluation::DIVERGED`] (infinite cost and violation).
//!
//! # Lanes
//! With [`DesignProblem::with_lanes`], a batch of candidates runs as one [`batch::run_batch_on`]
//! per road, a lane per candidate and plant; each lane gives the bits of the scalar run
//! ([`crate::scenario::run`]), so results do not depend on the lanes or on the grouping.
//!
//! # A phase
//! The optimizers hand a whole phase to [`Problem::evaluate_phase`]: its runs (candidate, road,
//! plant) are cut into lane groups that the cores take from one queue, and, for the ABC, a
//! candidate whose lower bound after its shorter roads already loses to the source it
//! competes with runs no further (an exact early abandon: the same choices, trial counters,
//! best point and history; see `DesignProblem::phase`).

use super::cost::{CostSetupError, CostTerms, combine};
use super::decision::{Candidate, DecisionVector};
use super::evaluation::{Evaluation, MultiEvaluation};
use super::problem::Problem;
use super::settings::{Aggregate, Normalize, TuneSettings};
use super::space::{SearchSpace, SpaceError};
use crate::batch::{self, Isa, LaneSpec, RunOutput};
use crate::control::{AnyController, ControllerDesign, ControllerKind, Gains};
use crate::metrics::{MetricInfo, Metrics};
use crate::road::RoadKind;
use crate::robust::{self, Draw, RoadScenarios};
use crate::scenario::Scenario;
use crate::sim::Divergence;

use super::car::{CarCase, CornerGains};
use std::sync::Arc;

/// One road of the problem, with the nominal passive suspension's results on it.
#[derive(Debug, Clone)]
pub struct DesignRoad {
    /// The case.
    pub kind: RoadKind,
    /// Its scenarios (the road generated once); `None` on a half or full car, whose scenarios
    /// are the problem's [`CarCase`].
    pub scenarios: Option<RoadScenarios>,
    /// The nominal passive run's metrics (the normalization of the objectives).
    pub passive: Metrics,
    /// The nominal passive run's cost terms (the normalization of the paper's cost).
    pub passive_terms: [f64; 6],
}

/// What a set of gains does: every road and plant's run, and the aggregated scores.
#[derive(Debug, Clone)]
pub struct Assessment {
    /// `runs[r][d]`: road `r`, plant `d` (0 nominal, then the draws).
    pub runs: Vec<Vec<Result<Metrics, Divergence>>>,
    /// The aggregated cost (+inf if a run diverged).
    pub cost: f64,
    /// The aggregated Pareto objectives (empty without `[tune.pareto]`).
    pub objectives: Vec<f64>,
    /// The aggregated violation (0 feasible, +inf diverged).
    pub violation: f64,
}

impl Assessment {
    /// The evaluation the optimizer sees.
    pub fn evaluation(&self) -> Evaluation {
        Evaluation {
            cost: self.cost,
            violation: self.violation,
        }
        .sanitized()
    }

    /// Worst value of `metric` on road `r` over every plant (`None` if a run diverged).
    pub fn worst(&self, r: usize, metric: &MetricInfo) -> Option<f64> {
        let mut worst = f64::NEG_INFINITY;
        for run in &self.runs[r] {
            worst = worst.max((metric.get)(run.as_ref().ok()?));
        }
        Some(worst)
    }

    /// The nominal plant's metrics on road `r`.
    pub fn nominal(&self, r: usize) -> Option<&Metrics> {
        self.runs[r][0].as_ref().ok()
    }
}

/// The suspension design problem of a `[tune]` section; see the module documentation.
#[derive(Debug, Clone)]
pub struct DesignProblem {
    /// The mode whose gains are searched: fstsmc or lqr, or a semi-active law on the damper.
    controller: ControllerKind,
    controller_design: ControllerDesign,
    base: Candidate,
    decision: DecisionVector,
    roads: Vec<DesignRoad>,
    normalize: Normalize,
    weights: [f64; 6],
    objective: Vec<(&'static MetricInfo, f64)>,
    constraints: Vec<(&'static MetricInfo, f64)>,
    pareto: Vec<&'static MetricInfo>,
    plants: Vec<Draw>,
    aggregate: Aggregate,
    space: SearchSpace,
    lanes: Option<Isa>,
    abandon: bool,
    /// The half or full car the candidates run on (`None`: the quarter car of the roads'
    /// scenarios).
    car: Option<Arc<dyn CarCase>>,
    /// On a car: one set of gains for every corner, or one per axle (the vector then holds the
    /// front axle's entries, then the rear's).
    corners: CornerGains,
}

/// A problem that cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// A road or the passive reference failed.
    #[error("{0}")]
    Setup(#[from] CostSetupError),
    /// The bounds and scales are invalid.
    #[error("tune.bounds: {0}")]
    Space(#[from] SpaceError),
    /// The robust spread is invalid.
    #[error("tune.robust.spread: {0}")]
    Spread(#[from] robust::SpreadError),
    /// A road of a half or full car whose tracks cannot be built.
    #[error("{0}")]
    CarRoad(String),
    /// A half or full car's tune without an objective.
    #[error(
        "tune.objective: the paper's cost (tune.weights) is the quarter car's; with vehicle.model = \"{0}\" give [tune.objective] or [tune.pareto] on the car's metrics"
    )]
    NoCarObjective(crate::model::car::CarModel),
    /// Gains per axle through a model force loop, whose loop gains are not stored per axle.
    #[error(
        "tune.corners = \"axle\": through the `{0}` force loop the decision vector holds its loop gains, which a gains file keeps for every corner alike ([force_loop]); tune per axle through force_loop.kind = \"pid\", or share the gains (tune.corners = \"shared\")"
    )]
    AxleLoopGains(crate::control::force_loop::ForceLoopKind),
    /// The centralized LQR of a half or full car tuned per axle: it is one design on the whole
    /// car, with one pair of weights.
    #[error(
        "tune.corners = \"axle\" with `controller.kind` = \"lqr\" on the {0} car: its lqr is one centralized design on the whole car's state, with one pair of weights (lqr_rho_tyre, lqr_rho_defl); share them (tune.corners = \"shared\"), or tune one lqr per corner ([controller] lqr = \"per-corner\")"
    )]
    CarLqr(crate::model::car::CarModel),
    /// The mode has no gain to search (the two-state semi-active laws) or is not one `tune`
    /// searches.
    #[error(
        "`controller.kind` = \"{0}\": tune searches the gains of fstsmc or lqr on a force actuator, or on the semi-active damper those of skyhook, groundhook, hybrid, sh-add or clipped-lqr; {0} {reason}",
        reason = if .0.is_semi_active() { "switches between c_min and c_max and has no gain to tune" } else { "is not tuned" }
    )]
    NotTunable(ControllerKind),
}

impl DesignProblem {
    /// The problem of the tune `t` on `roads`, the scenarios of its roads, for controllers of
    /// `controller_design`, whose force loop decides the decision vector
    /// ([`DecisionVector::new`]); the gains it does not search come from `base_gains` and
    /// `controller_design.force_loop`. Runs the passive reference on every road (scalar).
    pub fn new(
        t: &TuneSettings,
        controller_design: ControllerDesign,
        scenario_roads: Vec<RoadScenarios>,
        base_gains: &Gains,
    ) -> Result<Self, DesignError> {
        Self::for_controller(
            t,
            ControllerKind::Fstsmc,
            controller_design,
            scenario_roads,
            base_gains,
        )
    }

    /// [`DesignProblem::new`] for the mode `controller`: fstsmc (its vector through the
    /// design's force loop), lqr (its weights, then the same loop gains, none on the ideal
    /// actuator: [`DecisionVector::lqr`]; each candidate's LQR, and with `[preview]` its
    /// preview gains, designed afresh from its weights when its controller is built), or a semi-active law with gains to search (its vector of
    /// [`DecisionVector::semi_active`], the boxes from the design's nominal damper), run on the
    /// semi-active roads' scenarios. Any other mode is [`DesignError::NotTunable`].
    pub fn for_controller(
        t: &TuneSettings,
        controller: ControllerKind,
        controller_design: ControllerDesign,
        scenario_roads: Vec<RoadScenarios>,
        base_gains: &Gains,
    ) -> Result<Self, DesignError> {
        // no force loop runs on the ideal actuator (Fa = Fd): lqr's vector is its weights
        let through_loop = scenario_roads
            .first()
            .is_none_or(|r| r.active.actuator_kind != crate::model::ActuatorKind::Ideal);
        let decision = Self::decision_for(controller, &controller_design, through_loop)?;
        let mut roads = Vec::new();
        for scenarios in scenario_roads {
            let kind = scenarios.road;
            let out = scalar_run(
                &scenarios.passive,
                &controller_design,
                ControllerKind::Passive,
                base_gains,
            )
            .map_err(|divergence| CostSetupError::Passive {
                road: kind,
                divergence,
            })?;
            roads.push(DesignRoad {
                kind,
                scenarios: Some(scenarios),
                passive: out.metrics,
                passive_terms: out.cost_terms,
            });
        }
        let d = &t.design;
        let mut plants = vec![Draw::nominal()];
        let draws = robust::draws(d.robust.seed, d.robust.draws, d.robust.spread)?;
        // a semi-active law's damper is uncertain too, as in `compare --uncertainty`
        plants.extend(if controller.is_semi_active() {
            robust::with_damper_draws(draws, d.robust.seed, d.robust.spread)
        } else {
            draws
        });
        let space = SearchSpace::new(decision.params(t))?;
        Ok(Self {
            controller,
            controller_design,
            base: Candidate {
                gains: *base_gains,
                force_loop: controller_design.force_loop,
            },
            decision,
            roads,
            normalize: t.normalize,
            weights: t.weights.as_array(),
            objective: d.objective.clone(),
            constraints: d.constraints.clone(),
            pareto: d.pareto.clone(),
            plants,
            aggregate: d.robust.aggregate,
            space,
            lanes: None,
            abandon: true,
            car: None,
            corners: CornerGains::Shared,
        })
    }

    /// The problem of the tune `t` on a half or full car: mode `controller` (fstsmc, or a
    /// semi-active law) at every corner, its gains shared by the corners or one set per axle
    /// (`t.corners`), on `car`'s roads and plants (its robust draws are the car's, drawn when
    /// `car` was made). `t` must have an objective (`[tune.objective]`; the configuration
    /// gives a car a default one) or a front: the paper's cost is the quarter car's. Runs the
    /// passive reference on every road (the nominal car).
    pub fn for_car(
        t: &TuneSettings,
        controller: ControllerKind,
        controller_design: ControllerDesign,
        car: Arc<dyn CarCase>,
        base_gains: &Gains,
    ) -> Result<Self, DesignError> {
        // one design on the whole car: one pair of weights, whatever the axle
        if controller == ControllerKind::Lqr
            && car.lqr_centralized()
            && t.corners == CornerGains::Axle
        {
            return Err(DesignError::CarLqr(car.model()));
        }
        let decision =
            Self::decision_for(controller, &controller_design, car.through_force_loop())?;
        if t.design.objective.is_empty() && t.design.pareto.is_empty() {
            return Err(DesignError::NoCarObjective(car.model()));
        }
        // a semi-active law's vector holds its own gains only; fstsmc's, a model loop's too
        if t.corners == CornerGains::Axle
            && !decision.is_semi_active()
            && !decision.loop_gains().is_empty()
        {
            return Err(DesignError::AxleLoopGains(decision.force_loop));
        }
        let base = Candidate {
            gains: *base_gains,
            force_loop: controller_design.force_loop,
        };
        let mut roads = Vec::new();
        for (r, kind) in car.roads().into_iter().enumerate() {
            let metrics = car
                .run(
                    r,
                    0,
                    ControllerKind::Passive,
                    &[base, base],
                    &controller_design,
                )
                .map_err(|divergence| CostSetupError::Passive {
                    road: kind,
                    divergence,
                })?;
            roads.push(DesignRoad {
                kind,
                scenarios: None,
                passive: metrics,
                passive_terms: [0.0; 6],
            });
        }
        let mut params = decision.params(t);
        if t.corners == CornerGains::Axle {
            params.extend(decision.params(t));
        }
        let space = SearchSpace::new(params)?;
        let d = &t.design;
        Ok(Self {
            controller,
            controller_design,
            base,
            decision,
            roads,
            normalize: t.normalize,
            weights: t.weights.as_array(),
            objective: d.objective.clone(),
            constraints: d.constraints.clone(),
            pareto: d.pareto.clone(),
            plants: Vec::new(),
            aggregate: d.robust.aggregate,
            space,
            lanes: None,
            abandon: true,
            car: Some(car),
            corners: t.corners,
        })
    }

    /// The decision vector of mode `controller` (see [`DesignProblem::for_controller`]).
    /// `through_loop`: whether a force loop runs (not on the ideal actuator), read by lqr's.
    fn decision_for(
        controller: ControllerKind,
        controller_design: &ControllerDesign,
        through_loop: bool,
    ) -> Result<DecisionVector, DesignError> {
        let decision = match controller.semi_active_law() {
            _ if controller == ControllerKind::Fstsmc => {
                DecisionVector::new(controller_design.force_loop.kind)
            }
            _ if controller == ControllerKind::Lqr => {
                DecisionVector::lqr(controller_design.force_loop.kind, through_loop)
            }
            Some(law) => DecisionVector::semi_active(
                law,
                controller_design.nominal_actuator.semi_active,
                controller_design.force_loop.kind,
            ),
            None => return Err(DesignError::NotTunable(controller)),
        };
        if decision.is_empty() {
            return Err(DesignError::NotTunable(controller));
        }
        Ok(decision)
    }

    /// The vehicle model the candidates run on.
    pub fn model(&self) -> crate::model::car::CarModel {
        self.car
            .as_ref()
            .map_or(crate::model::car::CarModel::Quarter, |c| c.model())
    }

    /// The rows of the metrics tables of the problem's runs ([`crate::metrics::car::rows`]).
    pub fn metric_rows(&self) -> Vec<&'static MetricInfo> {
        crate::metrics::car::rows(self.model())
    }

    /// Whether the gains are shared by every corner or one set per axle.
    pub fn corners(&self) -> CornerGains {
        self.corners
    }

    /// The number of plants every candidate runs on per road: the nominal one and the draws.
    pub fn plant_count(&self) -> usize {
        match &self.car {
            Some(car) => car.plants(),
            None => self.plants.len(),
        }
    }

    /// The names of the decision vector's entries: [`DecisionVector::names`], or per axle
    /// the front's with `_f` and the rear's with `_r`.
    pub fn names(&self) -> Vec<String> {
        let names = self.decision.names();
        match self.corners {
            CornerGains::Shared => names.iter().map(|n| n.to_string()).collect(),
            CornerGains::Axle => ["_f", "_r"]
                .iter()
                .flat_map(|suffix| names.iter().map(move |n| format!("{n}{suffix}")))
                .collect(),
        }
    }

    /// The decision vector (physical values, in [`DesignProblem::names`] order) of the
    /// candidates of the front and the rear axle.
    pub fn vector_of(&self, axles: &[Candidate; 2]) -> Vec<f64> {
        let mut v = self.decision.of(&axles[0]);
        if self.corners == CornerGains::Axle {
            v.extend(self.decision.of(&axles[1]));
        }
        v
    }

    /// The candidates of the front and the rear axle at search coordinates `y` (the same
    /// twice when the gains are shared, and on the quarter car).
    pub fn axles_of(&self, y: &[f64]) -> [Candidate; 2] {
        let x = self.space.to_physical(y);
        match self.corners {
            CornerGains::Shared => {
                let c = self.decision.apply(&self.base, &x);
                [c, c]
            }
            CornerGains::Axle => {
                let n = self.decision.len();
                [
                    self.decision.apply(&self.base, &x[..n]),
                    self.decision.apply(&self.base, &x[n..]),
                ]
            }
        }
    }

    /// The same problem evaluating batches of candidates in SIMD lanes on `isa` (`None`: one
    /// scalar run at a time). The results are the same bits either way.
    pub fn with_lanes(mut self, isa: Option<Isa>) -> Self {
        self.lanes = isa;
        self
    }

    /// The same problem with the exact early abandon of [`Problem::evaluate_phase`] on
    /// (`true`, the default) or off: the ABC's choices, trial counters, best point and history
    /// are the same bits either way (tested); off runs every candidate in full.
    pub fn with_abandon(mut self, abandon: bool) -> Self {
        self.abandon = abandon;
        self
    }

    /// The roads and their passive references.
    pub fn roads(&self) -> &[DesignRoad] {
        &self.roads
    }

    /// The plants every candidate runs on: the nominal one first, then the draws (the quarter
    /// car's; empty on a half or full car, whose draws are its [`CarCase`]'s: see
    /// [`DesignProblem::plant_count`]).
    pub fn plants(&self) -> &[Draw] {
        &self.plants
    }

    /// The search space (hand its `bounds()` to the optimizer).
    pub fn space(&self) -> &SearchSpace {
        &self.space
    }

    /// The metric objective and its weights (empty: the paper's cost).
    pub fn objective(&self) -> &[(&'static MetricInfo, f64)] {
        &self.objective
    }

    /// The constraints and their bounds.
    pub fn constraints(&self) -> &[(&'static MetricInfo, f64)] {
        &self.constraints
    }

    /// The Pareto objectives.
    pub fn pareto_objectives(&self) -> &[&'static MetricInfo] {
        &self.pareto
    }

    /// Adds road `r`'s terms of one plant's cost to `cost`, in the order the score sums them:
    /// the paper's cost (`[tune.weights]`) or each `[tune.objective]` term over passive's.
    /// The full score and the early abandon's lower bound both sum through here, so they are
    /// the same sums, term for term.
    fn add_cost(&self, r: usize, road: &DesignRoad, out: &RunOutput, cost: &mut f64) {
        if self.objective.is_empty() {
            *cost += combine(
                &out.cost_terms,
                &road.passive_terms,
                &self.weights,
                self.normalize,
            );
        } else {
            for &(info, w) in &self.objective {
                *cost += w * (info.get)(&out.metrics) / self.scale(r, info);
            }
        }
    }

    /// Adds one run's constraint violations to `violation` (each excess over `|bound|`, or 1
    /// when the bound is 0; a NaN metric makes it infinite).
    fn add_violation(&self, out: &RunOutput, violation: &mut f64) {
        for &(info, bound) in &self.constraints {
            let excess = (info.get)(&out.metrics) - bound;
            if excess > 0.0 {
                *violation += excess / if bound != 0.0 { bound.abs() } else { 1.0 };
            } else if excess.is_nan() {
                *violation = f64::INFINITY;
            }
        }
    }

    /// The normalization of metric `info` on road `r`: the nominal passive value when
    /// normalizing and it is > 0, else 1.
    pub fn scale(&self, r: usize, info: &MetricInfo) -> f64 {
        let passive = (info.get)(&self.roads[r].passive);
        match self.normalize {
            Normalize::Passive if passive > 0.0 => passive,
            _ => 1.0,
        }
    }

    /// The mode whose gains are searched (fstsmc or lqr, or a semi-active law).
    pub fn controller(&self) -> ControllerKind {
        self.controller
    }

    /// The layout of the decision vector (the loop the candidates run through).
    pub fn decision(&self) -> DecisionVector {
        self.decision
    }

    /// The full candidate (controller and force-loop gains) of search coordinates `y`.
    /// With gains per axle, the front axle's ([`DesignProblem::axles_of`] gives both).
    pub fn candidate_of(&self, y: &[f64]) -> Candidate {
        self.axles_of(y)[0]
    }

    /// The controller design a candidate runs with: the problem's, with the candidate's loop.
    fn design_of(&self, c: &Candidate) -> ControllerDesign {
        ControllerDesign {
            force_loop: c.force_loop,
            ..self.controller_design
        }
    }

    /// Whether scoring a candidate reads its metrics (an objective, a constraint or a front);
    /// without, the paper's cost reads only the cost terms.
    fn needs_metrics(&self) -> bool {
        !(self.objective.is_empty() && self.constraints.is_empty() && self.pareto.is_empty())
    }

    /// Every run of `kind` with each of `candidates` (scalar or in lanes): `out[c][r][d]`.
    /// Without `metrics`, lanes sum only the cost terms (an eighth less work a step) and the
    /// outcomes' metrics are zeros, for a caller that reads the cost alone.
    fn run_all(
        &self,
        kind: ControllerKind,
        candidates: &[[Candidate; 2]],
        metrics: bool,
    ) -> Vec<Vec<Vec<Outcome>>> {
        if let Some(car) = &self.car {
            return self.car_runs(car.as_ref(), kind, candidates);
        }
        let candidates: Vec<Candidate> = candidates.iter().map(|c| c[0]).collect();
        let candidates = &candidates[..];
        let mut out: Vec<Vec<Vec<Outcome>>> =
            vec![Vec::with_capacity(self.roads.len()); candidates.len()];
        for r in 0..self.roads.len() {
            let scenario = self.quarter_scenario(r, kind);
            let per_road: Vec<Outcome> = match self.lanes {
                Some(isa) => {
                    let specs: Vec<LaneSpec> = candidates
                        .iter()
                        .flat_map(|c| {
                            let design = self.design_of(c);
                            self.plants.iter().map(move |draw| {
                                LaneSpec::new(
                                    scenario,
                                    draw.apply_to(&scenario.plant),
                                    c.gains,
                                    &design,
                                )
                            })
                        })
                        .collect();
                    let (road, timing, limits) =
                        (&*scenario.road, &scenario.timing, &scenario.limits);
                    let runs = if metrics {
                        batch::run_batch_on(isa, road, timing, limits, kind, &specs)
                    } else {
                        batch::run_cost_terms_on(isa, road, timing, limits, kind, &specs).map(
                            |runs| {
                                let with_terms = |cost_terms| RunOutput {
                                    metrics: Metrics::default(),
                                    cost_terms,
                                };
                                runs.into_iter().map(|r| r.map(with_terms)).collect()
                            },
                        )
                    };
                    match runs {
                        Ok(v) => v,
                        // the instruction set was checked when it was chosen and the
                        // structure is one per call: fall back to the scalar runs
                        Err(_) => self.scalar_runs(scenario, kind, candidates),
                    }
                }
                None => self.scalar_runs(scenario, kind, candidates),
            };
            for (c, chunk) in per_road.chunks_exact(self.plants.len()).enumerate() {
                out[c].push(chunk.to_vec());
            }
        }
        out
    }

    /// Every run of `kind` on the car with each of `candidates` (front and rear axle), in
    /// parallel on the current rayon pool (scalar runs, collected in order): `out[c][r][d]`.
    fn car_runs(
        &self,
        car: &dyn CarCase,
        kind: ControllerKind,
        candidates: &[[Candidate; 2]],
    ) -> Vec<Vec<Vec<Outcome>>> {
        use rayon::prelude::*;
        let (roads, plants) = (self.roads.len(), car.plants());
        let runs: Vec<(usize, usize, usize)> = (0..candidates.len())
            .flat_map(|c| (0..roads).flat_map(move |r| (0..plants).map(move |d| (c, r, d))))
            .collect();
        let outcomes: Vec<Outcome> = runs
            .par_iter()
            .map(|&(c, r, d)| self.car_run(car, r, d, kind, &candidates[c]))
            .collect();
        let mut it = outcomes.into_iter();
        (0..candidates.len())
            .map(|_| {
                (0..roads)
                    .map(|_| it.by_ref().take(plants).collect())
                    .collect()
            })
            .collect()
    }

    /// One run of the car: road `r`, plant `d`, the axles' candidates.
    fn car_run(
        &self,
        car: &dyn CarCase,
        r: usize,
        d: usize,
        kind: ControllerKind,
        axles: &[Candidate; 2],
    ) -> Outcome {
        car.run(r, d, kind, axles, &self.controller_design)
            .map(|metrics| RunOutput {
                metrics,
                cost_terms: [0.0; 6],
            })
    }

    /// The quarter car's scenario of mode `kind` on road `r`.
    fn quarter_scenario(&self, r: usize, kind: ControllerKind) -> &Scenario {
        self.roads[r]
            .scenarios
            .as_ref()
            .expect("a quarter car's road has its scenarios")
            .for_controller(kind)
    }

    /// The length of road `r`'s run of mode `kind` [s].
    fn duration_s(&self, r: usize, kind: ControllerKind) -> f64 {
        match &self.car {
            Some(car) => car.duration_s(r),
            None => self.quarter_scenario(r, kind).timing.duration_s,
        }
    }

    fn scalar_runs(
        &self,
        scenario: &Scenario,
        kind: ControllerKind,
        candidates: &[Candidate],
    ) -> Vec<Outcome> {
        candidates
            .iter()
            .flat_map(|c| {
                let design = self.design_of(c);
                self.plants.iter().map(move |draw| {
                    let perturbed = scenario.with_plant(draw.apply_to(&scenario.plant));
                    scalar_run(&perturbed, &design, kind, &c.gains)
                })
            })
            .collect()
    }

    /// The aggregated scores of one candidate's runs `runs[r][d]`.
    fn score(&self, runs: Vec<Vec<Outcome>>) -> Assessment {
        let n = self.plant_count();
        let m = self.pareto.len();
        let mut costs = Vec::with_capacity(n);
        let mut objectives = vec![Vec::with_capacity(n); m];
        let mut violations = Vec::with_capacity(n);
        let diverged = runs.iter().flatten().any(Result::is_err);
        if !diverged {
            for d in 0..n {
                let mut cost = 0.0;
                let mut f = vec![0.0; m];
                let mut violation = 0.0;
                for (r, (road, road_runs)) in self.roads.iter().zip(&runs).enumerate() {
                    let Ok(out) = &road_runs[d] else {
                        unreachable!("no run diverged")
                    };
                    self.add_cost(r, road, out, &mut cost);
                    for (fi, info) in f.iter_mut().zip(&self.pareto) {
                        *fi += (info.get)(&out.metrics) / self.scale(r, info);
                    }
                    self.add_violation(out, &mut violation);
                }
                costs.push(cost);
                for (o, fi) in objectives.iter_mut().zip(f) {
                    o.push(fi);
                }
                violations.push(violation);
            }
        }
        let agg = |v: &[f64]| -> f64 {
            if diverged {
                return f64::INFINITY;
            }
            match self.aggregate {
                Aggregate::Mean => v.iter().sum::<f64>() / v.len() as f64,
                Aggregate::Worst => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            }
        };
        Assessment {
            cost: agg(&costs),
            objectives: objectives.iter().map(|o| agg(o)).collect(),
            violation: agg(&violations),
            runs: runs
                .into_iter()
                .map(|road| road.into_iter().map(|o| o.map(|out| out.metrics)).collect())
                .collect(),
        }
    }

    /// Runs and scores `kind` with `gains` (the full gains, e.g. the paper's or passive's)
    /// through the problem's own force loop and its configured gains.
    pub fn assess(&self, kind: ControllerKind, gains: &Gains) -> Assessment {
        self.assess_candidate(
            kind,
            &Candidate {
                gains: *gains,
                force_loop: self.base.force_loop,
            },
        )
    }

    /// Runs and scores `kind` with a candidate's gains and force loop (at every corner of a
    /// car).
    pub fn assess_candidate(&self, kind: ControllerKind, candidate: &Candidate) -> Assessment {
        self.assess_axles(kind, &[*candidate, *candidate])
    }

    /// Runs and scores `kind` with the front axle's candidate and the rear's (on the quarter
    /// car the front's alone).
    pub fn assess_axles(&self, kind: ControllerKind, axles: &[Candidate; 2]) -> Assessment {
        let runs = self
            .run_all(kind, std::slice::from_ref(axles), true)
            .pop()
            .unwrap_or_default();
        self.score(runs)
    }

    /// Runs and scores the tuned mode ([`DesignProblem::controller`]) at search coordinates `y`.
    pub fn assess_point(&self, y: &[f64]) -> Assessment {
        self.assess_axles(self.controller, &self.axles_of(y))
    }

    fn assess_batch(&self, points: &[f64], count: usize) -> Vec<Assessment> {
        if count == 0 {
            return Vec::new();
        }
        let dim = points.len() / count;
        let candidates: Vec<[Candidate; 2]> =
            points.chunks_exact(dim).map(|y| self.axles_of(y)).collect();
        // the optimizer reads the cost, objectives and violation only
        self.run_all(self.controller, &candidates, self.needs_metrics())
            .into_iter()
            .map(|runs| self.score(runs))
            .collect()
    }
}

type Outcome = Result<RunOutput, Divergence>;

/// A candidate of a phase: assessed in full, or abandoned with a lower bound of its
/// evaluation that already loses to its rival.
enum Phased {
    Done(Assessment),
    Abandoned(Evaluation),
}

/// Runs of one road that run together: `(candidate, plant)` pairs, at most a lane group.
struct Job {
    road: usize,
    runs: Vec<(usize, usize)>,
}

impl DesignProblem {
    /// Every candidate of one optimizer phase (`count` points of search coordinates in
    /// `points`), its runs scheduled together.
    ///
    /// # Work queue
    /// The runs of every candidate, road and plant are cut into lane groups of one road (a
    /// group of [`Isa::width`] runs, one scalar run without lanes), the longest road's first,
    /// and the rayon pool's threads each take the next group until none is left: the cores
    /// share a phase's work, not a fixed share of its candidates.
    ///
    /// # Exact early abandon
    /// With `rivals` (the ABC's, see [`Problem::evaluate_phase`]) the roads run in stages,
    /// the shortest first. After each stage a candidate whose lower bound
    /// ([`DesignProblem::lower_bound`]) already loses to its rival by Deb's rules
    /// ([`Evaluation::bound_loses_to`]) runs no more: its result is that bound, which the ABC treats as the full
    /// evaluation (it does not beat the source either). The bound is exact in floating point:
    /// the runs not made add terms `>= 0` to the same sums in the same order, and rounding is
    /// monotone. Only when every term is `>= 0`: objective metrics marked
    /// [`MetricInfo::monotone`] (so never negative) with weights `>= 0`, or the paper's cost
    /// with weights `>= 0`; a constraint's term `max(0, m - b) / |b|` always is.
    fn phase(&self, points: &[f64], count: usize, rivals: Option<&[Evaluation]>) -> Vec<Phased> {
        if count == 0 {
            return Vec::new();
        }
        let dim = points.len() / count;
        let candidates: Vec<[Candidate; 2]> =
            points.chunks_exact(dim).map(|y| self.axles_of(y)).collect();
        let kind = self.controller;
        let duration = |r: usize| self.duration_s(r, kind);
        let mut order: Vec<usize> = (0..self.roads.len()).collect();
        let stages: Vec<Vec<usize>> = match rivals {
            Some(_) if self.abandon && self.roads.len() > 1 && self.abandon_is_exact() => {
                // shortest first, ties in road order
                order.sort_by(|&a, &b| duration(a).total_cmp(&duration(b)));
                order.into_iter().map(|r| vec![r]).collect()
            }
            _ => vec![order],
        };
        let plants = self.plant_count();
        let mut runs: Vec<Vec<Vec<Option<Outcome>>>> =
            vec![vec![vec![None; plants]; self.roads.len()]; count];
        let mut abandoned: Vec<Option<Evaluation>> = vec![None; count];
        let width = self.batch_width();
        let metrics = self.needs_metrics();
        for (s, stage) in stages.iter().enumerate() {
            let mut stage_roads = stage.clone();
            // the longest road's groups first: the cores end on the short ones
            stage_roads.sort_by(|&a, &b| duration(b).total_cmp(&duration(a)));
            let mut jobs = Vec::new();
            for &r in &stage_roads {
                let pairs: Vec<(usize, usize)> = (0..count)
                    .filter(|&c| abandoned[c].is_none())
                    .flat_map(|c| (0..plants).map(move |d| (c, d)))
                    .collect();
                for group in pairs.chunks(width) {
                    jobs.push(Job {
                        road: r,
                        runs: group.to_vec(),
                    });
                }
            }
            for (job, outcomes) in jobs
                .iter()
                .zip(self.run_jobs(kind, &candidates, &jobs, metrics))
            {
                for (&(c, d), o) in job.runs.iter().zip(outcomes) {
                    runs[c][job.road][d] = Some(o);
                }
            }
            if s + 1 == stages.len() {
                break;
            }
            let Some(rivals) = rivals else { break };
            for c in 0..count {
                if abandoned[c].is_some() {
                    continue;
                }
                if let Some(bound) = self.lower_bound(&runs[c])
                    && bound.bound_loses_to(&rivals[c])
                {
                    abandoned[c] = Some(bound);
                }
            }
        }
        runs.into_iter()
            .zip(abandoned)
            .map(|(candidate_runs, abandoned)| match abandoned {
                Some(bound) => Phased::Abandoned(bound),
                None => Phased::Done(
                    self.score(
                        candidate_runs
                            .into_iter()
                            .map(|road| {
                                road.into_iter()
                                    .map(|o| o.expect("every run of a kept candidate is made"))
                                    .collect()
                            })
                            .collect(),
                    ),
                ),
            })
            .collect()
    }

    /// Whether a candidate's runs not yet made can only add terms `>= 0` to its cost (see
    /// [`DesignProblem::phase`]).
    fn abandon_is_exact(&self) -> bool {
        if self.objective.is_empty() {
            self.weights.iter().all(|&w| w >= 0.0)
        } else {
            self.objective
                .iter()
                .all(|&(info, w)| info.monotone && w >= 0.0)
        }
    }

    /// Runs `jobs` on the current rayon pool, each thread taking the next job until none is
    /// left; the outcomes of each job's runs, in job order.
    fn run_jobs(
        &self,
        kind: ControllerKind,
        candidates: &[[Candidate; 2]],
        jobs: &[Job],
        metrics: bool,
    ) -> Vec<Vec<Outcome>> {
        use rayon::prelude::*;
        use std::sync::atomic::{AtomicUsize, Ordering};
        let next = AtomicUsize::new(0);
        let threads = rayon::current_num_threads().min(jobs.len()).max(1);
        let done: Vec<Vec<(usize, Vec<Outcome>)>> = (0..threads)
            .into_par_iter()
            .map(|_| {
                let mut done = Vec::new();
                loop {
                    let j = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(j) else { break };
                    done.push((j, self.run_job(kind, candidates, job, metrics)));
                }
                done
            })
            .collect();
        let mut out: Vec<Vec<Outcome>> = vec![Vec::new(); jobs.len()];
        for (j, outcomes) in done.into_iter().flatten() {
            out[j] = outcomes;
        }
        out
    }

    /// One job's runs (in lanes, or one scalar run at a time).
    fn run_job(
        &self,
        kind: ControllerKind,
        candidates: &[[Candidate; 2]],
        job: &Job,
        metrics: bool,
    ) -> Vec<Outcome> {
        if let Some(car) = &self.car {
            return job
                .runs
                .iter()
                .map(|&(c, d)| self.car_run(car.as_ref(), job.road, d, kind, &candidates[c]))
                .collect();
        }
        let scenario = self.quarter_scenario(job.road, kind);
        let scalar = || {
            job.runs
                .iter()
                .map(|&(c, d)| {
                    let candidate = &candidates[c][0];
                    let perturbed = scenario.with_plant(self.plants[d].apply_to(&scenario.plant));
                    scalar_run(
                        &perturbed,
                        &self.design_of(candidate),
                        kind,
                        &candidate.gains,
                    )
                })
                .collect()
        };
        let Some(isa) = self.lanes else {
            return scalar();
        };
        let specs: Vec<LaneSpec> = job
            .runs
            .iter()
            .map(|&(c, d)| {
                let candidate = &candidates[c][0];
                LaneSpec::new(
                    scenario,
                    self.plants[d].apply_to(&scenario.plant),
                    candidate.gains,
                    &self.design_of(candidate),
                )
            })
            .collect();
        let (road, timing, limits) = (&*scenario.road, &scenario.timing, &scenario.limits);
        let runs = if metrics {
            batch::run_batch_on(isa, road, timing, limits, kind, &specs)
        } else {
            batch::run_cost_terms_on(isa, road, timing, limits, kind, &specs).map(|runs| {
                let with_terms = |cost_terms| RunOutput {
                    metrics: Metrics::default(),
                    cost_terms,
                };
                runs.into_iter().map(|r| r.map(with_terms)).collect()
            })
        };
        // the instruction set was checked when it was chosen and the structure is one per
        // call: fall back to the scalar runs
        runs.unwrap_or_else(|_| scalar())
    }

    /// A lower bound of the evaluation [`DesignProblem::score`] gives a candidate, from the
    /// runs made so far (`runs[r][d]`, `None` for a run not made): the same sums in the same
    /// order without the terms of the runs not made, which are `>= 0` when
    /// [`DesignProblem::abandon_is_exact`]. [`Evaluation::DIVERGED`] if a run made diverged
    /// (what the full evaluation is then); `None` when a sum is NaN (no bound).
    fn lower_bound(&self, runs: &[Vec<Option<Outcome>>]) -> Option<Evaluation> {
        if runs.iter().flatten().any(|o| matches!(o, Some(Err(_)))) {
            return Some(Evaluation::DIVERGED);
        }
        let n = self.plant_count();
        let mut costs = Vec::with_capacity(n);
        let mut violations = Vec::with_capacity(n);
        for d in 0..n {
            let mut cost = 0.0;
            let mut violation = 0.0;
            for (r, (road, road_runs)) in self.roads.iter().zip(runs).enumerate() {
                let Some(Ok(out)) = &road_runs[d] else {
                    continue;
                };
                self.add_cost(r, road, out, &mut cost);
                self.add_violation(out, &mut violation);
            }
            costs.push(cost);
            violations.push(violation);
        }
        let agg = |v: &[f64]| -> f64 {
            match self.aggregate {
                Aggregate::Mean => v.iter().sum::<f64>() / v.len() as f64,
                Aggregate::Worst => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            }
        };
        let (cost, violation) = (agg(&costs), agg(&violations));
        (!cost.is_nan() && !violation.is_nan()).then_some(Evaluation { cost, violation })
    }
}

/// One scalar run with its metrics and the paper's cost terms.
fn scalar_run(
    scenario: &Scenario,
    design: &ControllerDesign,
    kind: ControllerKind,
    gains: &Gains,
) -> Outcome {
    let mut controller = AnyController::new(kind, gains, design);
    let mut terms = CostTerms::default();
    let metrics = crate::scenario::run(scenario, &mut controller, &mut terms)?;
    Ok(RunOutput {
        metrics,
        cost_terms: terms.means(),
    })
}

impl Problem for DesignProblem {
    type Output = Evaluation;

    fn evaluate(&self, y: &[f64]) -> Evaluation {
        self.assess_point(y).evaluation()
    }

    fn evaluate_batch(&self, points: &[f64], out: &mut [Evaluation]) {
        let assessed = self.assess_batch(points, out.len());
        for (e, a) in out.iter_mut().zip(assessed) {
            *e = a.evaluation();
        }
    }

    fn batch_width(&self) -> usize {
        // a car runs scalar: the lanes run the quarter car
        match self.car {
            Some(_) => 1,
            None => self.lanes.map_or(1, Isa::width),
        }
    }

    fn evaluate_phase(
        &self,
        points: &[f64],
        rivals: Option<&[Evaluation]>,
        out: &mut [Evaluation],
    ) {
        let phased = self.phase(points, out.len(), rivals);
        for (e, p) in out.iter_mut().zip(phased) {
            *e = match p {
                Phased::Done(a) => a.evaluation(),
                Phased::Abandoned(lower_bound) => lower_bound,
            };
        }
    }
}

impl DesignProblem {
    /// The problem as a Pareto problem: the same runs, read as the objectives of
    /// [`DesignProblem::pareto_objectives`] and the violation (for [`super::moabc::pareto`]).
    pub fn as_pareto(&self) -> ParetoProblem<'_> {
        ParetoProblem { problem: self }
    }
}

/// A [`DesignProblem`] whose output is its `[tune.pareto]` objectives and the violation
/// ([`DesignProblem::as_pareto`]).
#[derive(Debug, Clone, Copy)]
pub struct ParetoProblem<'a> {
    problem: &'a DesignProblem,
}

impl Problem for ParetoProblem<'_> {
    type Output = MultiEvaluation;

    fn evaluate(&self, y: &[f64]) -> MultiEvaluation {
        let a = self.problem.assess_point(y);
        MultiEvaluation {
            objectives: a.objectives,
            violation: a.violation,
        }
    }

    fn evaluate_batch(&self, points: &[f64], out: &mut [MultiEvaluation]) {
        let assessed = self.problem.assess_batch(points, out.len());
        for (e, a) in out.iter_mut().zip(assessed) {
            *e = MultiEvaluation {
                objectives: a.objectives,
                violation: a.violation,
            };
        }
    }

    fn batch_width(&self) -> usize {
        self.problem.batch_width()
    }

    fn evaluate_phase(
        &self,
        points: &[f64],
        _rivals: Option<&[MultiEvaluation]>,
        out: &mut [MultiEvaluation],
    ) {
        // no rival: every point is offered to the front's archive, so each runs in full
        let phased = self.problem.phase(points, out.len(), None);
        for (e, p) in out.iter_mut().zip(phased) {
            let Phased::Done(a) = p else {
                unreachable!("no rival, no abandon")
            };
            *e = MultiEvaluation {
                objectives: a.objectives,
                violation: a.violation,
            };
        }
    }

    fn objective_count(&self) -> usize {
        self.problem.pareto.len()
    }
}
