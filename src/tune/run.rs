//! The single-objective tune of `susp tune` as one library call, so that the command line and
//! the Python package run the same flow on the same [`DesignProblem`] (the paper's cost, or
//! `[tune.objective]`, `[tune.constraints]`, log-scaled bounds and robust draws): check the ABC
//! settings, set the problem up (its passive references), assess passive and the paper's gains,
//! search with the optimizer of `tune.optimizer` ([`SearchSettings::minimizer`]: the ABC with the
//! neighbour of `tune.modification_rate`, DE or CMA-ES, at the budget of `tune.evaluations`),
//! assess the tuned gains and [`summary::summarize`] the three.
//!
//! [`Tuning::check`] and [`Tuning::new`] do the checks and the set-up, [`Tuning::run`] the
//! work, so a caller can report bad input before it starts (the CLI checks its output folder
//! between them). A Pareto front (`[tune.pareto]`) is not run here: see `susp tune --pareto`.

use std::sync::atomic::AtomicBool;

use super::abc::{AbcResult, AbcSettings, CycleRecord};
use super::cost::CostSetupError;
use super::design::{Assessment, DesignError, DesignProblem};
use super::optimizer::{Minimizer, SearchError, SearchSettings};
use super::settings::TuneSettings;
use super::summary::{self, Summary};
use crate::batch::Isa;
use crate::control::{ControllerDesign, ControllerKind, ForceLoopGains, Gains};
use crate::metrics::Metrics;
use crate::road::RoadKind;
use crate::robust::RoadScenarios;
use crate::sim::Divergence;

/// Why a tune could not start or gave no gains.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// The colony, cycles or limit of `tune` (or the modification rate, the budget or the
    /// population) are not usable.
    #[error("tune: {0}")]
    Settings(SearchError),
    /// The problem could not be set up (a road, the passive reference, the bounds, the spread).
    #[error(transparent)]
    Design(#[from] DesignError),
    /// `[tune.pareto]` asks for a front, which this single-objective flow does not run.
    #[error(
        "tune.pareto: a Pareto front is tuned by `susp tune --pareto` on the command line, not by this single-objective tune (remove [tune.pareto])"
    )]
    Pareto,
    /// Every candidate diverged: there are no gains to report.
    #[error(
        "every one of the {evaluations} candidate gain sets diverged (check the bounds and the plant parameters)"
    )]
    AllDiverged {
        /// Evaluations made.
        evaluations: usize,
    },
    /// A nominal run of the final assessment diverged (passive or the tuned gains; the search
    /// ran both, so this means the assessment and the search disagree).
    #[error("{kind}: {divergence}")]
    Diverged {
        /// The controller.
        kind: ControllerKind,
        /// Where it diverged.
        divergence: Divergence,
    },
}

impl TuneError {
    /// Whether the input was at fault (the CLI's exit code 2), rather than a run.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Self::Settings(_)
                | Self::Pareto
                | Self::Design(DesignError::NotTunable(_))
                | Self::Design(DesignError::NoCarObjective(_))
                | Self::Design(DesignError::CarLqr(_))
                | Self::Design(DesignError::CarRoad(_))
                | Self::Design(DesignError::AxleLoopGains(_))
                | Self::Design(DesignError::Setup(CostSetupError::Road(_)))
        )
    }
}

/// A checked tune of `config.tune`, its problem set up, ready to run.
#[derive(Debug, Clone)]
pub struct Tuning {
    problem: DesignProblem,
    search: SearchSettings,
    base_gains: Gains,
}

/// The outcome of [`Tuning::run`]: everything `susp tune` writes and prints.
#[derive(Debug, Clone)]
pub struct Tuned {
    /// The tuned gains: those of the decision vector from the search, the others the base
    /// gains'.
    pub best: Gains,
    /// The force loop the tuned gains run through, with the loop gains of the decision vector
    /// from the search (a model loop's `k_f`, ...) and the configured others.
    pub best_force_loop: ForceLoopGains,
    /// On a car tuned per axle (`tune.corners = "axle"`), the rear axle's tuned gains
    /// ([`Self::best`] is then the front's); `None` when the corners share [`Self::best`].
    pub best_rear: Option<Gains>,
    /// The search (best cost and violation, history, evaluations, whether interrupted).
    pub search: AbcResult,
    /// Passive with the base gains, assessed on every road and plant.
    pub passive: Assessment,
    /// The tuned mode with the paper's gains (its cost `+inf` if they diverge); for a
    /// semi-active law or lqr, with the defaults of its gains and weights ([`Gains::paper`]
    /// holds them all; lqr's loop gains are the paper's kp, ki, kd, or the configured loop's).
    pub paper: Assessment,
    /// The tuned mode with the tuned gains.
    pub tuned: Assessment,
    /// The summary of passive, paper and tuned.
    pub summary: Summary,
    /// Wall time of the search alone, seconds.
    pub search_seconds: f64,
    /// The road the metrics below are measured on: the first tuned road.
    pub road: RoadKind,
    /// Passive's nominal metrics on [`Self::road`].
    pub passive_metrics: Metrics,
    /// The paper's gains' nominal metrics on [`Self::road`] (`None`: diverged).
    pub paper_metrics: Option<Metrics>,
    /// The tuned gains' nominal metrics on [`Self::road`].
    pub tuned_metrics: Metrics,
}

impl Tuned {
    /// Whether the tuned gains meet every constraint (always, without constraints).
    pub fn is_feasible(&self) -> bool {
        self.search.is_feasible()
    }
}

impl Tuning {
    /// The cheap checks of the tune `settings` (colony, cycles, limit), before any run.
    pub fn check(settings: &TuneSettings) -> Result<(), TuneError> {
        settings
            .abc
            .validate()
            .map_err(|e| TuneError::Settings(e.into()))
    }

    /// Checks `settings` and sets its problem up on `roads`, the scenarios of its roads, for
    /// controllers of `design` (runs the passive references); the gains not tuned come from
    /// `base_gains`. `lanes`: the instruction set the candidates run on (`None` one scalar run
    /// at a time; the same bits either way). [`crate::config::Config::tuning`] calls it with the
    /// configured ones.
    pub fn new(
        settings: &TuneSettings,
        design: ControllerDesign,
        roads: Vec<RoadScenarios>,
        base_gains: &Gains,
        lanes: Option<Isa>,
    ) -> Result<Self, TuneError> {
        Self::for_controller(
            settings,
            ControllerKind::Fstsmc,
            design,
            roads,
            base_gains,
            lanes,
        )
    }

    /// [`Tuning::new`] for the mode `controller`: fstsmc, or a semi-active law with gains to
    /// search ([`DesignProblem::for_controller`]); `roads` are then the semi-active damper's.
    pub fn for_controller(
        settings: &TuneSettings,
        controller: ControllerKind,
        design: ControllerDesign,
        roads: Vec<RoadScenarios>,
        base_gains: &Gains,
        lanes: Option<Isa>,
    ) -> Result<Self, TuneError> {
        Self::check(settings)?;
        let problem =
            DesignProblem::for_controller(settings, controller, design, roads, base_gains)?
                .with_lanes(lanes);
        let search = SearchSettings::of(settings);
        search
            .validate(problem.space().bounds().dimension())
            .map_err(TuneError::Settings)?;
        Ok(Self {
            problem,
            search,
            base_gains: *base_gains,
        })
    }

    /// [`Tuning::for_controller`] on a half or full car ([`DesignProblem::for_car`]): its
    /// candidates run scalar, in parallel.
    pub fn for_car(
        settings: &TuneSettings,
        controller: ControllerKind,
        design: ControllerDesign,
        car: std::sync::Arc<dyn super::car::CarCase>,
        base_gains: &Gains,
    ) -> Result<Self, TuneError> {
        Self::check(settings)?;
        let problem = DesignProblem::for_car(settings, controller, design, car, base_gains)?;
        let search = SearchSettings::of(settings);
        search
            .validate(problem.space().bounds().dimension())
            .map_err(TuneError::Settings)?;
        Ok(Self {
            problem,
            search,
            base_gains: *base_gains,
        })
    }

    /// The problem (a Pareto caller runs its own search on it).
    pub fn problem(&self) -> &DesignProblem {
        &self.problem
    }

    /// The ABC settings the search runs with (their seed is every optimizer's).
    pub fn settings(&self) -> &AbcSettings {
        &self.search.abc
    }

    /// The optimizer, its budget and settings.
    pub fn search(&self) -> &SearchSettings {
        &self.search
    }

    /// Runs the tune on the current rayon pool (the same bits on any number of threads) with
    /// the optimizer of `tune.optimizer`. `stop` ends the search after the current phase with
    /// the best so far (`search.interrupted`); `on_cycle` sees every history record as it
    /// completes.
    pub fn run(
        &self,
        stop: &AtomicBool,
        on_cycle: &mut dyn FnMut(&CycleRecord),
    ) -> Result<Tuned, TuneError> {
        self.run_with(self.search.minimizer().as_ref(), stop, on_cycle)
    }

    /// [`Tuning::run`] with a given optimizer (a caller's own [`Minimizer`], or one of the
    /// built-in ones with other settings than the configuration's): the same assessment of
    /// passive, the paper's and the tuned gains, the same summary.
    pub fn run_with(
        &self,
        minimizer: &dyn Minimizer,
        stop: &AtomicBool,
        on_cycle: &mut dyn FnMut(&CycleRecord),
    ) -> Result<Tuned, TuneError> {
        let problem = &self.problem;
        if !problem.pareto_objectives().is_empty() {
            return Err(TuneError::Pareto);
        }
        let paper_gains = Gains::paper();
        let kind = problem.controller();
        let (passive, paper) = rayon::join(
            || problem.assess(ControllerKind::Passive, &self.base_gains),
            || problem.assess(kind, &paper_gains),
        );
        let started = std::time::Instant::now();
        let search = minimizer
            .minimize(problem, problem.space().bounds(), stop, on_cycle)
            .map_err(TuneError::Settings)?;
        let search_seconds = started.elapsed().as_secs_f64();
        if search.best_violation == f64::INFINITY {
            return Err(TuneError::AllDiverged {
                evaluations: search.evaluations,
            });
        }
        let axles = problem.axles_of(&search.best_x);
        let best = axles[0];
        let tuned = problem.assess_axles(kind, &axles);
        let summary = summary::summarize(
            problem,
            &[
                ("passive", &passive),
                // a semi-active law's gains and lqr's weights start from their defaults, not
                // from a paper
                (
                    if kind.is_semi_active() || kind == ControllerKind::Lqr {
                        "default"
                    } else {
                        "paper"
                    },
                    &paper,
                ),
                ("tuned", &tuned),
            ],
        );
        let nominal = |a: &Assessment, kind| match &a.runs[0][0] {
            Ok(m) => Ok(*m),
            Err(divergence) => Err(TuneError::Diverged {
                kind,
                divergence: divergence.clone(),
            }),
        };
        Ok(Tuned {
            road: problem.roads()[0].kind,
            passive_metrics: nominal(&passive, ControllerKind::Passive)?,
            paper_metrics: paper.nominal(0).copied(),
            tuned_metrics: nominal(&tuned, kind)?,
            best: best.gains,
            best_force_loop: best.force_loop,
            best_rear: (problem.corners() == super::car::CornerGains::Axle)
                .then_some(axles[1].gains),
            search,
            passive,
            paper,
            tuned,
            summary,
            search_seconds,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tune::evaluation::Evaluation;

    fn short_tune() -> crate::config::Config {
        let mut config = crate::testing::paper_config();
        config.timing.duration_s = 0.4;
        config.duration_given = true;
        config.tune.abc.colony_size = 6;
        config.tune.abc.cycles = 2;
        config
    }

    #[test]
    fn the_tuned_gains_cost_what_the_search_found_and_score_as_plain_runs() {
        let config = short_tune();
        let tuning = config.tuning(&config.gains, None).unwrap();
        let tuned = tuning.run(&AtomicBool::new(false), &mut |_| {}).unwrap();
        // The reported best is the cost of the gains handed back, recomputed independently.
        let cost = config.suspension_cost(&config.gains).unwrap();
        assert_eq!(tuned.search.best_cost, cost.of_gains(&tuned.best));
        assert_eq!(tuned.paper.cost, cost.of_gains(&Gains::paper()));
        assert_eq!(tuned.search.history.len(), 3);
        assert_eq!(tuned.road, config.tune.roads[0]);
        // The nominal metrics are the plain runs of those gains on that road.
        let scenario = config.scenario(tuned.road, ControllerKind::Fstsmc).unwrap();
        let direct = crate::scenario::run(
            &scenario,
            &mut config.controller(ControllerKind::Fstsmc, &tuned.best),
            &mut crate::sim::Nothing,
        )
        .unwrap();
        let bits = |m: &Metrics| m.values().map(|(_, v)| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&direct), bits(&tuned.tuned_metrics));
    }

    /// A caller's own optimizer: `n` points on the box's diagonal, `lo + (k + 1) / (n + 1) (hi -
    /// lo)`, evaluated in one batch, the best by Deb's rules.
    struct Diagonal {
        n: usize,
    }

    impl Minimizer for Diagonal {
        fn name(&self) -> &str {
            "diagonal"
        }

        fn minimize(
            &self,
            problem: &dyn crate::tune::problem::Problem<Output = Evaluation>,
            bounds: &crate::tune::problem::Bounds,
            _stop: &AtomicBool,
            on_cycle: &mut dyn FnMut(&CycleRecord),
        ) -> Result<AbcResult, SearchError> {
            let dim = bounds.dimension();
            let points: Vec<f64> = (0..self.n)
                .flat_map(|k| {
                    let t = (k + 1) as f64 / (self.n + 1) as f64;
                    (0..dim).map(move |j| bounds.lo[j] + t * (bounds.hi[j] - bounds.lo[j]))
                })
                .collect();
            let mut out = vec![Evaluation::DIVERGED; self.n];
            problem.evaluate_batch(&points, &mut out);
            let k = (1..self.n).fold(0, |b, k| if out[k].is_better_than(&out[b]) { k } else { b });
            let record = CycleRecord {
                cycle: 0,
                evaluations: self.n,
                best_cost: out[k].cost,
                best_violation: out[k].violation,
                mean_cost: f64::INFINITY,
                feasible_fraction: 0.0,
            };
            on_cycle(&record);
            Ok(AbcResult {
                best_x: points[k * dim..(k + 1) * dim].to_vec(),
                best_cost: out[k].cost,
                best_violation: out[k].violation,
                history: vec![record],
                evaluations: self.n,
                interrupted: false,
            })
        }
    }

    #[test]
    fn a_callers_own_optimizer_runs_through_the_same_tune() {
        let config = short_tune();
        let tuning = config.tuning(&config.gains, None).unwrap();
        let mut records = 0;
        let tuned = tuning
            .run_with(&Diagonal { n: 5 }, &AtomicBool::new(false), &mut |_| {
                records += 1
            })
            .unwrap();
        assert_eq!((records, tuned.search.evaluations), (1, 5));
        // Its best is the best of its five points, each scored by the tune's own cost.
        let cost = config.suspension_cost(&config.gains).unwrap();
        let bounds = tuning.problem().space().bounds().clone();
        let best_of_five = (1..=5)
            .map(|k| {
                let x: Vec<f64> = (0..bounds.dimension())
                    .map(|j| bounds.lo[j] + k as f64 / 6.0 * (bounds.hi[j] - bounds.lo[j]))
                    .collect();
                cost.of_gains(&tuning.problem().candidate_of(&x).gains)
            })
            .fold(f64::INFINITY, f64::min);
        assert_eq!(tuned.search.best_cost, best_of_five);
        assert_eq!(tuned.search.best_cost, cost.of_gains(&tuned.best));
        // The summary holds passive, the paper's and the tuned gains, as with the ABC.
        assert_eq!(tuned.tuned.cost, tuned.search.best_cost);
        assert_eq!(tuned.paper.cost, cost.of_gains(&Gains::paper()));
    }

    #[test]
    fn a_colony_too_small_is_input_named_by_its_section() {
        let mut config = short_tune();
        config.tune.abc.colony_size = 2;
        let e = config.tuning(&config.gains, None).unwrap_err();
        assert!(e.is_input(), "{e}");
        assert!(e.to_string().starts_with("tune: "), "{e}");
    }
}
