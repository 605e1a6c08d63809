//! The front optimizers of `susp tune --pareto` (`[tune.pareto] optimizer`): the
//! multi-objective ABC ([`super::moabc`], the default) and NSGA-II ([`super::nsga2`]), on the
//! one trait [`FrontSearch`]: both search a [`Problem`] whose output is a [`MultiEvaluation`]
//! over the same box, at the same budget of evaluations (`[tune] evaluations`), and return the
//! same [`FrontResult`] (the front, one [`FrontRecord`] per cycle or generation), so that
//! `susp tune --pareto` writes the same pareto.csv, history.csv and figure whichever runs.

use std::sync::atomic::AtomicBool;

use super::evaluation::MultiEvaluation;
use super::hypervolume::{self, HypervolumeError};
use super::moabc::{self, MoabcError, MoabcRecord, MoabcResult, MoabcSettings};
use super::nsga2::{self, Nsga2Error, Nsga2Settings};
use super::problem::{Bounds, Problem};

/// What every front optimizer returns: the front (non-dominated feasible points), the
/// least-violating point when none is feasible, the history, the evaluations.
pub type FrontResult = MoabcResult;

/// One history record of a front optimizer: after an MOABC cycle or an NSGA-II generation.
pub type FrontRecord = MoabcRecord;

/// A front optimizer of `susp tune --pareto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrontOptimizer {
    /// The multi-objective Artificial Bee Colony (default).
    #[default]
    Moabc,
    /// NSGA-II (Deb et al. 2002).
    Nsga2,
}

impl FrontOptimizer {
    /// The names `[tune.pareto] optimizer` takes, in the order of the variants.
    pub const NAMES: [&'static str; 2] = ["moabc", "nsga2"];

    /// The configuration name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Moabc => "moabc",
            Self::Nsga2 => "nsga2",
        }
    }

    /// The optimizer of a configuration name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "moabc" => Some(Self::Moabc),
            "nsga2" => Some(Self::Nsga2),
            _ => None,
        }
    }
}

/// Objectives or a hypervolume reference point that no front optimizer can use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObjectivesError {
    /// Not 2 or 3 objectives.
    #[error("the problem has {0} objectives; 2 or 3 are supported")]
    Count(usize),
    /// Reference point of the wrong length.
    #[error("reference has {len} entries but the problem has {objectives} objectives")]
    Reference {
        /// Length given.
        len: usize,
        /// Objectives of the problem.
        objectives: usize,
    },
    /// A non-finite reference point.
    #[error("{0}")]
    Hypervolume(#[from] HypervolumeError),
}

/// Checks what every front optimizer needs: 2 or 3 objectives, and a reference point with one
/// finite entry per objective (its finiteness checked by the hypervolume itself).
pub fn check_objectives(objectives: usize, reference: &[f64]) -> Result<(), ObjectivesError> {
    if !(2..=3).contains(&objectives) {
        return Err(ObjectivesError::Count(objectives));
    }
    if reference.len() != objectives {
        return Err(ObjectivesError::Reference {
            len: reference.len(),
            objectives,
        });
    }
    hypervolume::hypervolume::<&[f64]>(&[], reference)?;
    Ok(())
}

/// Why a front search could not start; the message names the setting, its value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrontError {
    /// The MOABC's settings.
    #[error(transparent)]
    Moabc(#[from] MoabcError),
    /// NSGA-II's settings.
    #[error(transparent)]
    Nsga2(#[from] Nsga2Error),
}

/// A front optimizer with its settings: searches the Pareto front of `problem` over `bounds`.
/// `on_record` sees every history record as it completes (record 0: the initial population);
/// `stop` ends the run after the current phase or generation (`interrupted`). Runs on the
/// current rayon pool; the same settings give the same bits on any number of threads and any
/// lane width ([`Problem::batch_width`]).
pub trait FrontSearch {
    /// Runs the search.
    fn search<P: Problem<Output = MultiEvaluation> + ?Sized>(
        &self,
        problem: &P,
        bounds: &Bounds,
        stop: &AtomicBool,
        on_record: &mut dyn FnMut(&FrontRecord),
    ) -> Result<FrontResult, FrontError>;

    /// Checks the settings against a problem of `objectives` objectives without running.
    fn check(&self, objectives: usize) -> Result<(), FrontError>;
}

impl FrontSearch for MoabcSettings {
    fn search<P: Problem<Output = MultiEvaluation> + ?Sized>(
        &self,
        problem: &P,
        bounds: &Bounds,
        stop: &AtomicBool,
        on_record: &mut dyn FnMut(&FrontRecord),
    ) -> Result<FrontResult, FrontError> {
        Ok(moabc::pareto(problem, bounds, self, stop, on_record)?)
    }

    fn check(&self, objectives: usize) -> Result<(), FrontError> {
        Ok(self.validate(objectives)?)
    }
}

impl FrontSearch for Nsga2Settings {
    fn search<P: Problem<Output = MultiEvaluation> + ?Sized>(
        &self,
        problem: &P,
        bounds: &Bounds,
        stop: &AtomicBool,
        on_record: &mut dyn FnMut(&FrontRecord),
    ) -> Result<FrontResult, FrontError> {
        Ok(nsga2::pareto(problem, bounds, self, stop, on_record)?)
    }

    fn check(&self, objectives: usize) -> Result<(), FrontError> {
        Ok(self.validate(objectives)?)
    }
}

/// The front optimizer of `[tune.pareto] optimizer` with the settings of each.
#[derive(Debug, Clone, PartialEq)]
pub enum FrontSettings {
    /// The MOABC.
    Moabc(MoabcSettings),
    /// NSGA-II.
    Nsga2(Nsga2Settings),
}

impl FrontSettings {
    /// Which optimizer.
    pub fn optimizer(&self) -> FrontOptimizer {
        match self {
            Self::Moabc(_) => FrontOptimizer::Moabc,
            Self::Nsga2(_) => FrontOptimizer::Nsga2,
        }
    }
}

impl FrontSearch for FrontSettings {
    fn search<P: Problem<Output = MultiEvaluation> + ?Sized>(
        &self,
        problem: &P,
        bounds: &Bounds,
        stop: &AtomicBool,
        on_record: &mut dyn FnMut(&FrontRecord),
    ) -> Result<FrontResult, FrontError> {
        match self {
            Self::Moabc(s) => s.search(problem, bounds, stop, on_record),
            Self::Nsga2(s) => s.search(problem, bounds, stop, on_record),
        }
    }

    fn check(&self, objectives: usize) -> Result<(), FrontError> {
        match self {
            Self::Moabc(s) => s.check(objectives),
            Self::Nsga2(s) => s.check(objectives),
        }
    }
}

/// The NSGA-II crowding distance of each point of a set of objective vectors (Deb et al.
/// 2002, section III-B): per objective, the points sorted by it (ties by index), the two
/// extremes infinite, every other point adding the gap between its two neighbours divided by
/// the objective's range; an objective without a finite, non-zero range adds nothing.
pub(crate) fn crowding_distances(points: &[&[f64]]) -> Vec<f64> {
    let n = points.len();
    let mut distance = vec![0.0; n];
    let Some(first) = points.first() else {
        return distance;
    };
    let mut order: Vec<usize> = (0..n).collect();
    // per objective (every point has as many as the first)
    for (k, _) in first.iter().enumerate() {
        let f = |i: usize| points[i][k];
        order.sort_by(|&a, &b| f(a).total_cmp(&f(b)).then(a.cmp(&b)));
        let (lo, hi) = (f(order[0]), f(order[n - 1]));
        distance[order[0]] = f64::INFINITY;
        distance[order[n - 1]] = f64::INFINITY;
        let range = hi - lo;
        if range > 0.0 && range.is_finite() {
            for w in order.windows(3) {
                distance[w[1]] += (f(w[2]) - f(w[0])) / range;
            }
        }
    }
    distance
}

impl FrontSettings {
    /// The front search of the `[tune]` settings, with the hypervolume `reference`:
    /// `[tune.pareto] optimizer`; the MOABC with the colony, cycles, limit, archive and
    /// neighbour of `[tune]`; NSGA-II with `tune.population` (default
    /// [`Nsga2Settings::DEFAULT_POPULATION`]); the MOABC's neighbour has the modification rate
    /// `tune.modification_rate`, default [`moabc::FRONT_MODIFICATION_RATE`] (not the single-
    /// objective ABC's one gain: measured too slow for a front); both at the budget `tune.evaluations`, whose
    /// default is the MOABC's cycles for the MOABC and, for NSGA-II, what the MOABC's
    /// employed and onlooker bees cost (`colony / 2 + cycles x colony`, as DE's default).
    /// The seed is `tune.seed`.
    pub fn of(settings: &super::TuneSettings, reference: Vec<f64>) -> Self {
        let abc = &settings.abc;
        let design = &settings.design;
        match design.pareto_optimizer {
            FrontOptimizer::Moabc => Self::Moabc(MoabcSettings {
                colony_size: abc.colony_size,
                cycles: abc.cycles,
                limit: abc.limit,
                archive_size: design.archive_size,
                neighbour: super::abc::Neighbour::ModificationRate(
                    design
                        .modification_rate
                        .unwrap_or(moabc::FRONT_MODIFICATION_RATE),
                ),
                evaluations: settings.evaluations,
                reference,
                seed: abc.seed,
            }),
            FrontOptimizer::Nsga2 => Self::Nsga2(Nsga2Settings {
                population: settings
                    .population
                    .unwrap_or(Nsga2Settings::DEFAULT_POPULATION),
                seed: abc.seed,
                ..Nsga2Settings::new(
                    settings
                        .evaluations
                        .unwrap_or(abc.food_sources() + abc.cycles * abc.colony_size),
                    reference,
                )
            }),
        }
    }

    /// One line for the user: the optimizer and the settings it runs with.
    pub fn describe(&self) -> String {
        match self {
            Self::Moabc(s) => format!(
                "MOABC: colony {}, {}, archive {}, seed {}",
                s.colony_size,
                s.evaluations.map_or(format!("{} cycles", s.cycles), |n| {
                    format!("{n} evaluations")
                }),
                s.archive_size,
                s.seed
            ),
            Self::Nsga2(s) => format!(
                "NSGA-II: population {}, {} evaluations, seed {}",
                s.population, s.evaluations, s.seed
            ),
        }
    }
}
