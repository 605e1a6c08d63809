//! The Artificial Bee Colony (ABC) minimizer: constrained, parallel and bit-reproducible.
//!
//! [`minimize`] and [`minimize_with`] (a choice of [`Neighbour`]) minimize a [`Problem`] whose
//! output is an [`Evaluation`] (one cost and a constraint violation) over [`Bounds`], with the
//! settings of [`AbcSettings`], and return an [`AbcResult`] with one [`CycleRecord`] per cycle.
//! The food sources and the three phases of a cycle are in `colony.rs`, the neighbour rule
//! (shared with [`super::moabc`]) in `neighbour.rs`.
//!
#![doc = include_str!("../../../docs/abc.md")]

use std::sync::atomic::AtomicBool;

use super::driver::{Cycles, run_cycles};
use super::evaluation::Evaluation;
use super::problem::{Bounds, BoundsError, Problem};
use crate::rng::{self, SuspRng};
use colony::Colony;

pub(crate) mod colony;
pub(crate) mod neighbour;
#[cfg(test)]
mod tests;

pub use neighbour::Neighbour;

/// Settings of an ABC run.
#[derive(Debug, Clone, PartialEq)]
pub struct AbcSettings {
    /// Number of bees, >= 4 (default 100). Half are employed bees, half onlookers; the number
    /// of food sources is `colony_size / 2` (rounded down), at least 2 so that every source has
    /// a partner.
    pub colony_size: usize,
    /// Number of cycles after the initial one, >= 1 (default 20).
    pub cycles: usize,
    /// Trials without improvement after which a source is abandoned (a scout flies when its
    /// counter *exceeds* the limit), any value >= 0; `None` (the default) means
    /// `food sources x dimension`.
    pub limit: Option<usize>,
    /// Seed of the random number generator (default 1); the same seed gives the same run on
    /// any number of threads.
    pub seed: u64,
}

impl Default for AbcSettings {
    fn default() -> Self {
        Self {
            colony_size: 100,
            cycles: 20,
            limit: None,
            seed: 1,
        }
    }
}

impl AbcSettings {
    /// Number of food sources, `colony_size / 2`.
    pub fn food_sources(&self) -> usize {
        self.colony_size / 2
    }

    /// Checks the ranges listed on the fields.
    pub fn validate(&self) -> Result<(), AbcError> {
        if self.colony_size < 4 {
            return Err(AbcError::ColonySize(self.colony_size));
        }
        if self.cycles == 0 {
            return Err(AbcError::Cycles(self.cycles));
        }
        Ok(())
    }
}

/// The state after one cycle, as kept in [`AbcResult::history`] and passed to the observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleRecord {
    /// Cycle number: 0 for the initial food sources, then 1..=cycles.
    pub cycle: usize,
    /// Evaluations since the start of the run (cumulative).
    pub evaluations: usize,
    /// Cost of the best point evaluated so far by Deb's rules (`+inf` while every point
    /// diverged; the cost of an infeasible point while `best_violation > 0`).
    pub best_cost: f64,
    /// Violation of that point: 0 once a feasible point was found.
    pub best_violation: f64,
    /// Mean cost of the feasible food sources; `+inf` if none is feasible.
    pub mean_cost: f64,
    /// Fraction of the food sources that are feasible, in `[0, 1]`.
    pub feasible_fraction: f64,
}

/// The outcome of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub struct AbcResult {
    /// The best point evaluated, by Deb's rules: the lowest-cost feasible point, or the
    /// least-violating one if none was feasible (meaningless if `best_violation` is `+inf`).
    pub best_x: Vec<f64>,
    /// Its cost; `+inf` if every evaluation diverged.
    pub best_cost: f64,
    /// Its violation: `0` if feasible, `> 0` if no feasible point was found (check
    /// [`AbcResult::is_feasible`]), `+inf` if every evaluation diverged.
    pub best_violation: f64,
    /// One record per cycle, from cycle 0; an interrupted cycle's record is partial.
    pub history: Vec<CycleRecord>,
    /// Total number of evaluations (equal to the last record's `evaluations`).
    pub evaluations: usize,
    /// Whether the run ended early because the stop flag was set.
    pub interrupted: bool,
}

impl AbcResult {
    /// Whether the best point satisfies every constraint (`best_violation == 0`).
    pub fn is_feasible(&self) -> bool {
        self.best_violation == 0.0
    }

    /// The best point's evaluation.
    pub fn best(&self) -> Evaluation {
        Evaluation {
            cost: self.best_cost,
            violation: self.best_violation,
        }
    }
}

/// Invalid settings or bounds; each message names the parameter, its value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AbcError {
    /// Fewer than 4 bees.
    #[error(
        "colony_size = {0} is too small: it must be >= 4 (colony_size / 2 food sources, at least 2 so that each has a partner)"
    )]
    ColonySize(usize),
    /// No cycle.
    #[error("cycles = {0} is invalid: it must be >= 1")]
    Cycles(usize),
    /// A modification rate outside `(0, 1]`.
    #[error(
        "modification_rate = {0} is invalid: it must be in (0, 1] (a probability per dimension)"
    )]
    ModificationRate(f64),
    /// A budget smaller than the initial food sources.
    #[error(
        "evaluations = {evaluations} is too small for the ABC: it must be >= the {sources} food sources (colony_size / 2) evaluated first"
    )]
    Evaluations {
        /// The budget.
        evaluations: usize,
        /// The food sources.
        sources: usize,
    },
    /// Invalid bounds.
    #[error("{0}")]
    Bounds(#[from] BoundsError),
}

/// Minimizes `problem` over `bounds` with the Artificial Bee Colony; see the module
/// documentation for the algorithm, the constraint rules, the reproducibility rules and the
/// meaning of `stop`.
///
/// `on_cycle` is called with every history record (cycle 0 included) as soon as it is
/// complete. Runs on the rayon pool it is called in.
pub fn minimize<P: Problem<Output = Evaluation> + ?Sized>(
    problem: &P,
    bounds: &Bounds,
    settings: &AbcSettings,
    stop: &AtomicBool,
    on_cycle: &mut dyn FnMut(&CycleRecord),
) -> Result<AbcResult, AbcError> {
    minimize_with(
        problem,
        bounds,
        settings,
        Neighbour::OneDimension,
        stop,
        on_cycle,
    )
}

/// [`minimize`] with a choice of [`Neighbour`] (Karaboga & Akay's modification rate for
/// constrained problems whose feasible region is thin, such as g06).
pub fn minimize_with<P: Problem<Output = Evaluation> + ?Sized>(
    problem: &P,
    bounds: &Bounds,
    settings: &AbcSettings,
    neighbour: Neighbour,
    stop: &AtomicBool,
    on_cycle: &mut dyn FnMut(&CycleRecord),
) -> Result<AbcResult, AbcError> {
    minimize_within(problem, bounds, settings, neighbour, None, stop, on_cycle)
}

/// [`minimize_with`] at a budget: with `evaluations = Some(n)` the run ends after `n`
/// evaluations instead of after `settings.cycles` cycles (the phase that reaches `n` evaluates
/// only its first candidates, all its random numbers drawn as without a budget), so that the
/// ABC is compared with [`super::de`] and [`super::cmaes`] at equal cost. `n` must be at least
/// the number of food sources (the initial ones). `None` is [`minimize_with`].
pub fn minimize_within<P: Problem<Output = Evaluation> + ?Sized>(
    problem: &P,
    bounds: &Bounds,
    settings: &AbcSettings,
    neighbour: Neighbour,
    evaluations: Option<usize>,
    stop: &AtomicBool,
    on_cycle: &mut dyn FnMut(&CycleRecord),
) -> Result<AbcResult, AbcError> {
    settings.validate()?;
    bounds.validate()?;
    neighbour.validate()?;
    let dim = bounds.dimension();
    let sources = settings.food_sources();
    if let Some(n) = evaluations
        && n < sources
    {
        return Err(AbcError::Evaluations {
            evaluations: n,
            sources,
        });
    }
    let limit = settings.limit.unwrap_or(sources * dim);
    let mut rng = rng::seeded(settings.seed);

    let mut colony = Colony::initial(problem, bounds, sources, neighbour, &mut rng);
    colony.budget = evaluations.unwrap_or(usize::MAX);
    let mut run = AbcRun {
        problem,
        bounds,
        limit,
        rng,
        colony,
    };
    let cycles = if evaluations.is_some() {
        usize::MAX
    } else {
        settings.cycles
    };
    let history = run_cycles(&mut run, cycles, stop, on_cycle);
    let colony = run.colony;
    Ok(AbcResult {
        best_x: colony.best_x,
        best_cost: colony.best.cost,
        best_violation: colony.best.violation,
        history: history.records,
        evaluations: colony.evaluations,
        interrupted: history.interrupted,
    })
}

/// An ABC run in progress: the colony, and what its phases need.
struct AbcRun<'a, P: ?Sized> {
    problem: &'a P,
    bounds: &'a Bounds,
    limit: usize,
    rng: SuspRng,
    colony: Colony,
}

impl<P: Problem<Output = Evaluation> + ?Sized> Cycles for AbcRun<'_, P> {
    type Record = CycleRecord;

    /// Employed, onlooker, scout.
    const PHASES: usize = 3;

    fn run_phase(&mut self, phase: usize) {
        let (problem, bounds, rng) = (self.problem, self.bounds, &mut self.rng);
        match phase {
            0 => self.colony.employed_phase(problem, bounds, rng),
            1 => self.colony.onlooker_phase(problem, bounds, rng),
            _ => self.colony.scout_phase(problem, bounds, self.limit, rng),
        }
    }

    fn record(&self, cycle: usize) -> CycleRecord {
        self.colony.record(cycle)
    }

    fn exhausted(&self) -> bool {
        self.colony.evaluations >= self.colony.budget
    }
}
