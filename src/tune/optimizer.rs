//! The choice of single-objective optimizer (`[tune] optimizer`): the ABC ([`super::abc`], the
//! paper's and the default), differential evolution ([`super::de`]) or IPOP-CMA-ES
//! ([`super::cmaes`]), all on the same [`Problem`] with Deb's rules for constraints, all at one
//! budget of evaluations when one is given (`[tune] evaluations`), all returning the same
//! [`SearchResult`] (one [`CycleRecord`] per cycle or generation), so that `susp tune` writes the
//! same history, summary and files whichever runs.

use std::sync::atomic::AtomicBool;

use super::abc::{self, AbcError, AbcSettings, CycleRecord, Neighbour};
use super::cmaes::{self, CmaesError, CmaesSettings};
use super::de::{self, DeError, DeSettings, DeStrategy};
use super::evaluation::Evaluation;
use super::problem::{Bounds, Problem};

/// The result of every single-objective optimizer: the ABC's [`abc::AbcResult`] (named after
/// the first of them), its history one record per ABC cycle, DE generation or CMA-ES generation.
pub type SearchResult = abc::AbcResult;

/// A single-objective optimizer of `susp tune`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Optimizer {
    /// The Artificial Bee Colony (default: the paper's).
    #[default]
    Abc,
    /// Differential evolution, jDE (self-adaptive DE/rand/1/bin).
    De,
    /// CMA-ES with IPOP restarts.
    Cmaes,
}

impl Optimizer {
    /// The names `[tune] optimizer` takes, in the order of the variants.
    pub const NAMES: [&'static str; 3] = ["abc", "de", "cmaes"];

    /// The configuration name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Abc => "abc",
            Self::De => "de",
            Self::Cmaes => "cmaes",
        }
    }

    /// The optimizer of a configuration name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "abc" => Some(Self::Abc),
            "de" => Some(Self::De),
            "cmaes" => Some(Self::Cmaes),
            _ => None,
        }
    }
}

/// What a search needs besides the problem: the optimizer, the ABC's settings (its seed is every
/// optimizer's seed), the ABC's neighbour rule, the budget and the population of DE / CMA-ES.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSettings {
    /// The optimizer (default the ABC).
    pub optimizer: Optimizer,
    /// Colony, cycles, limit and seed of the ABC; the seed is also DE's and CMA-ES's.
    pub abc: AbcSettings,
    /// The ABC's neighbour rule.
    pub neighbour: Neighbour,
    /// Budget of evaluations, >= 1; `None`: the ABC runs its cycles, DE and CMA-ES
    /// [`SearchSettings::default_evaluations`].
    pub evaluations: Option<usize>,
    /// DE's population `NP` or CMA-ES's first `lambda`; `None`: each one's default.
    pub population: Option<usize>,
}

impl SearchSettings {
    /// DE's and CMA-ES's budget without `evaluations`: what the ABC's employed and onlooker
    /// bees cost with the same colony and cycles, `colony / 2 + cycles x colony` (2050 by
    /// default), so that the three cost about the same.
    pub fn default_evaluations(&self) -> usize {
        self.abc.food_sources() + self.abc.cycles * self.abc.colony_size
    }

    /// The budget the search runs with (the ABC's without `evaluations`: `None`, its cycles).
    pub fn budget(&self) -> Option<usize> {
        match self.optimizer {
            Optimizer::Abc => self.evaluations,
            _ => Some(self.evaluations.unwrap_or(self.default_evaluations())),
        }
    }
}

impl SearchSettings {
    /// The search of the `[tune]` settings: their optimizer, ABC settings and neighbour
    /// (`tune.modification_rate`), budget and population.
    pub fn of(settings: &super::TuneSettings) -> Self {
        Self {
            optimizer: settings.optimizer,
            abc: settings.abc.clone(),
            neighbour: settings
                .design
                .modification_rate
                .map_or(Neighbour::OneDimension, Neighbour::ModificationRate),
            evaluations: settings.evaluations,
            population: settings.population,
        }
    }

    /// Checks the settings for a problem of dimension `dim` without running anything: the
    /// ABC's (always), and the budget against the population it must first evaluate.
    pub fn validate(&self, dim: usize) -> Result<(), SearchError> {
        self.abc.validate()?;
        self.neighbour.validate()?;
        let budget = self.budget();
        match self.optimizer {
            Optimizer::Abc => {
                let sources = self.abc.food_sources();
                if let Some(n) = budget
                    && n < sources
                {
                    return Err(AbcError::Evaluations {
                        evaluations: n,
                        sources,
                    }
                    .into());
                }
            }
            Optimizer::De => {
                let s = DeSettings {
                    population: self.population,
                    ..DeSettings::default()
                };
                let np = s.population_for(dim);
                if np < 4 {
                    return Err(DeError::Population(np).into());
                }
                let n = budget.unwrap_or(0);
                if n < np {
                    return Err(DeError::Evaluations {
                        evaluations: n,
                        population: np,
                    }
                    .into());
                }
            }
            Optimizer::Cmaes => {
                let s = CmaesSettings {
                    population: self.population,
                    ..CmaesSettings::default()
                };
                if s.population_for(dim) < 2 {
                    return Err(CmaesError::Population(s.population_for(dim)).into());
                }
                if budget == Some(0) {
                    return Err(CmaesError::Evaluations.into());
                }
            }
        }
        Ok(())
    }
}

/// Why a search could not start; the message names the setting, its value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SearchError {
    /// The ABC's settings.
    #[error(transparent)]
    Abc(#[from] AbcError),
    /// DE's settings.
    #[error(transparent)]
    De(#[from] DeError),
    /// CMA-ES's settings.
    #[error(transparent)]
    Cmaes(#[from] CmaesError),
    /// A caller's own [`Minimizer`] could not run: its name and why.
    #[error("tune: the optimizer {optimizer} could not run: {reason}")]
    Other {
        /// [`Minimizer::name`].
        optimizer: String,
        /// Why, in words.
        reason: String,
    },
}

/// A single-objective optimizer: what `susp tune` searches with. The ABC
/// ([`AbcSearch`]), jDE ([`DeSettings`]) and IPOP-CMA-ES ([`CmaesSettings`]) implement it, and
/// so can a caller's own: [`super::run::Tuning::run_with`] runs any `Minimizer` on the tune's problem
/// and writes the same summary.
///
/// The contract the built-in three keep, which an implementation should keep too:
/// - constraints by Deb's rules ([`Evaluation::is_better_than`]): the best point is the
///   lowest-cost feasible one, or the least-violating one while none is feasible;
/// - at most the budget it was given, counted in [`SearchResult::evaluations`] (each record's
///   `evaluations` cumulative, the last equal to the total);
/// - its points handed to [`Problem::evaluate_batch`] in chunks of [`Problem::batch_width`]
///   (they may run in parallel), with every random number drawn serially in between, so that
///   the same seed gives the same bits on any thread count and lane width;
/// - `stop` ends it after the current phase or generation, with `interrupted` set, and
///   `on_cycle` sees every history record as it completes.
pub trait Minimizer {
    /// Its name in `[tune] optimizer` (or the caller's own for its optimizer).
    fn name(&self) -> &str;

    /// Minimizes `problem` over `bounds`.
    fn minimize(
        &self,
        problem: &dyn Problem<Output = Evaluation>,
        bounds: &Bounds,
        stop: &AtomicBool,
        on_cycle: &mut dyn FnMut(&CycleRecord),
    ) -> Result<SearchResult, SearchError>;
}

/// The ABC as a [`Minimizer`]: its settings, neighbour rule and optional budget (`None`: it
/// runs `abc.cycles`).
#[derive(Debug, Clone, PartialEq)]
pub struct AbcSearch {
    /// Colony, cycles, limit and seed.
    pub abc: AbcSettings,
    /// The neighbour rule (`tune.modification_rate`).
    pub neighbour: Neighbour,
    /// Budget of evaluations; `None`: `abc.cycles` cycles.
    pub evaluations: Option<usize>,
}

impl Minimizer for AbcSearch {
    fn name(&self) -> &str {
        Optimizer::Abc.name()
    }

    fn minimize(
        &self,
        problem: &dyn Problem<Output = Evaluation>,
        bounds: &Bounds,
        stop: &AtomicBool,
        on_cycle: &mut dyn FnMut(&CycleRecord),
    ) -> Result<SearchResult, SearchError> {
        Ok(abc::minimize_within(
            problem,
            bounds,
            &self.abc,
            self.neighbour,
            self.evaluations,
            stop,
            on_cycle,
        )?)
    }
}

impl Minimizer for DeSettings {
    fn name(&self) -> &str {
        Optimizer::De.name()
    }

    fn minimize(
        &self,
        problem: &dyn Problem<Output = Evaluation>,
        bounds: &Bounds,
        stop: &AtomicBool,
        on_cycle: &mut dyn FnMut(&CycleRecord),
    ) -> Result<SearchResult, SearchError> {
        Ok(de::minimize(problem, bounds, self, stop, on_cycle)?)
    }
}

impl Minimizer for CmaesSettings {
    fn name(&self) -> &str {
        Optimizer::Cmaes.name()
    }

    fn minimize(
        &self,
        problem: &dyn Problem<Output = Evaluation>,
        bounds: &Bounds,
        stop: &AtomicBool,
        on_cycle: &mut dyn FnMut(&CycleRecord),
    ) -> Result<SearchResult, SearchError> {
        Ok(cmaes::minimize(problem, bounds, self, stop, on_cycle)?)
    }
}

impl SearchSettings {
    /// The [`Minimizer`] these settings choose, with its budget and seed.
    pub fn minimizer(&self) -> Box<dyn Minimizer> {
        let seed = self.abc.seed;
        let budget = self.budget();
        match self.optimizer {
            Optimizer::Abc => Box::new(AbcSearch {
                abc: self.abc.clone(),
                neighbour: self.neighbour,
                evaluations: budget,
            }),
            Optimizer::De => Box::new(DeSettings {
                population: self.population,
                evaluations: budget.unwrap_or(0),
                strategy: DeStrategy::Jde,
                seed,
            }),
            Optimizer::Cmaes => Box::new(CmaesSettings {
                population: self.population,
                evaluations: budget.unwrap_or(0),
                seed,
            }),
        }
    }
}

/// Minimizes `problem` over `bounds` with the optimizer of `settings` ([`SearchSettings::minimizer`]);
/// `on_cycle` sees every history record as it completes, `stop` ends the run after the current
/// phase or generation.
pub fn minimize(
    problem: &dyn Problem<Output = Evaluation>,
    bounds: &Bounds,
    settings: &SearchSettings,
    stop: &AtomicBool,
    on_cycle: &mut dyn FnMut(&CycleRecord),
) -> Result<SearchResult, SearchError> {
    settings
        .minimizer()
        .minimize(problem, bounds, stop, on_cycle)
}
