//! The tuning cost (SPEC section 6): weighted means of squared responses, accumulated during
//! the run (no trace is kept), by default each divided by the same term of the passive run.

use super::{CostWeights, Normalize, TuneSettings};
use crate::batch::Isa;
use crate::control::{ControllerDesign, ControllerKind, Gains};
use crate::road::RoadKind;
use crate::robust::RoadScenarios;
use crate::scenario::{Scenario, simulate};
use crate::sim::Divergence;

/// Names of the cost terms, in the order of [`CostTerms::means`] and the config's weights.
pub const TERM_NAMES: [&str; 6] = [
    "body_disp",
    "body_vel",
    "susp_defl",
    "body_accel",
    "tire_defl",
    "valve",
];

/// Running sums of the squared responses the cost is made of, in [`TERM_NAMES`] order (one
/// run, or `L::WIDTH` runs in lanes): the metrics' [`crate::metrics::SquareSums`], which the
/// RMS metrics are read from too.
pub type CostTerms<L = f64> = crate::metrics::SquareSums<L>;

/// The cost terms of one run of `kind` with `gains` on a scenario.
pub fn run_terms(
    scenario: &Scenario,
    design: &ControllerDesign,
    kind: ControllerKind,
    gains: &Gains,
) -> Result<[f64; 6], Divergence> {
    let mut controller = crate::control::AnyController::new(kind, gains, design);
    let mut terms = CostTerms::default();
    simulate(scenario, &mut controller, &mut terms)?;
    Ok(terms.means())
}

/// One road of the cost, with its passive reference.
#[derive(Debug, Clone)]
pub struct CostRoad {
    /// The case.
    pub kind: RoadKind,
    /// Its scenarios (the road generated once, shared by every evaluation).
    pub scenarios: RoadScenarios,
    /// The passive run's terms on it.
    pub passive_terms: [f64; 6],
}

/// The FSTSMC tuning cost over one or more roads: sum over roads of
/// `sum_k w_k J_k / J_k(passive)` (or the raw `sum_k w_k J_k` with `normalize = "none"`).
/// A run that diverges costs +inf.
#[derive(Debug, Clone)]
pub struct SuspensionCost {
    design: ControllerDesign,
    weights: CostWeights,
    normalize: Normalize,
    base_gains: Gains,
    roads: Vec<CostRoad>,
    /// How candidates are run (see [`SuspensionCost::with_isa`]).
    isa: Isa,
}

// The `tune::problem::Problem` impl: candidates evaluated in SIMD lanes.
mod lanes;

/// A cost that cannot be set up (the passive reference diverged, or a road could not be made).
#[derive(Debug, thiserror::Error)]
pub enum CostSetupError {
    /// The random road's parameters are invalid.
    #[error("{0}")]
    Road(#[from] crate::road::RoadError),
    /// The passive reference run diverged.
    #[error("the passive reference on the {road} road: {divergence}")]
    Passive {
        /// The road.
        road: RoadKind,
        /// Where it diverged.
        divergence: Divergence,
    },
}

impl SuspensionCost {
    /// The cost of `settings` (its weights and normalization) on `roads`, the scenarios of its
    /// roads, for controllers of `design`; the gains other than the eight tuned ones come from
    /// `base_gains`. Runs the passive reference on every road.
    pub fn new(
        settings: &TuneSettings,
        design: ControllerDesign,
        roads: Vec<RoadScenarios>,
        base_gains: &Gains,
    ) -> Result<Self, CostSetupError> {
        let roads = roads
            .into_iter()
            .map(|scenarios| {
                let kind = scenarios.road;
                let passive_terms = run_terms(
                    &scenarios.passive,
                    &design,
                    ControllerKind::Passive,
                    base_gains,
                )
                .map_err(|divergence| CostSetupError::Passive {
                    road: kind,
                    divergence,
                })?;
                Ok(CostRoad {
                    kind,
                    scenarios,
                    passive_terms,
                })
            })
            .collect::<Result<_, CostSetupError>>()?;
        Ok(Self {
            design,
            weights: settings.weights,
            normalize: settings.normalize,
            base_gains: *base_gains,
            roads,
            isa: Isa::detect(),
        })
    }

    /// The same cost run on `isa`: [`Isa::Scalar`] evaluates one candidate at a time through
    /// the scalar run loop ([`run_terms`]), a wider one [`Isa::width`] candidates at a time in
    /// the lanes of [`crate::batch::run_batch_on`]. The costs are the same bits either way.
    /// Default: [`Isa::detect`], the fastest this CPU has. An error if the CPU lacks `isa`.
    pub fn with_isa(self, isa: Isa) -> Result<Self, crate::batch::BatchError> {
        if !isa.is_available() {
            return Err(crate::batch::BatchError::Unavailable(isa));
        }
        Ok(Self { isa, ..self })
    }

    /// The instruction set the candidates run on.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// The roads and their passive references.
    pub fn roads(&self) -> &[CostRoad] {
        &self.roads
    }

    /// The cost of a set of gains (+inf if a run diverges).
    pub fn of_gains(&self, gains: &Gains) -> f64 {
        let weights = self.weights.as_array();
        let mut total = 0.0;
        for road in &self.roads {
            let Ok(terms) = run_terms(
                &road.scenarios.active,
                &self.design,
                ControllerKind::Fstsmc,
                gains,
            ) else {
                return f64::INFINITY;
            };
            total += combine(&terms, &road.passive_terms, &weights, self.normalize);
        }
        if total.is_finite() {
            total
        } else {
            f64::INFINITY
        }
    }

    /// The cost of the passive suspension under the same cost (the sum of the weights per road
    /// when normalized).
    pub fn passive(&self) -> f64 {
        let weights = self.weights.as_array();
        self.roads
            .iter()
            .map(|r| combine(&r.passive_terms, &r.passive_terms, &weights, self.normalize))
            .sum()
    }
}

/// Weighted sum of the terms; normalized terms divide by the passive term (a passive term of 0,
/// such as the valve command, is left unnormalized so its weight still means something).
pub fn combine(
    terms: &[f64; 6],
    passive: &[f64; 6],
    weights: &[f64; 6],
    normalize: Normalize,
) -> f64 {
    let mut total = 0.0;
    for k in 0..6 {
        if weights[k] == 0.0 {
            continue;
        }
        let scale = match normalize {
            Normalize::Passive if passive[k] > 0.0 => passive[k],
            _ => 1.0,
        };
        total += weights[k] * terms[k] / scale;
    }
    total
}
