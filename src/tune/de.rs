//! Differential evolution (DE): constrained, parallel and bit-reproducible, at a budget of
//! evaluations.
//!
//! **Algorithm.** Storn & Price (1997), "Differential Evolution - A Simple and Efficient
//! Heuristic for Global Optimization over Continuous Spaces", J. Global Optim. 11:341-359,
//! scheme DE/rand/1/bin. A population of `NP` points `x_i`; each generation, for every target
//! `i`:
//!
//! - mutation (their eq. 1): `v = x_r1 + F (x_r2 - x_r3)`, with `r1, r2, r3` distinct, `!= i`,
//!   uniform;
//! - binomial crossover (their eq. 2-3): `u_j = v_j` if `rand_j < CR` or `j = jrand` (one
//!   uniform dimension, so that `u != x_i`), else `x_ij`;
//! - selection: `u` replaces `x_i` if it is not worse.
//!
//! [`DeStrategy::Jde`] is the self-adaptive jDE of Brest, Greiner, Boskovic, Mernik & Zumer
//! (2006), "Self-Adapting Control Parameters in Differential Evolution", IEEE Trans. Evol.
//! Comput. 10(6):646-657, sec. III: each target carries its own `F_i` and `CR_i` (initially
//! 0.5 and 0.9); the trial is made with `F = F_l + rand * F_u` (`F_l = 0.1`, `F_u = 0.9`) with
//! probability `tau1 = 0.1`, else `F_i`, and `CR = rand` with probability `tau2 = 0.1`, else
//! `CR_i`; the new values survive with the trial.
//!
//! **Constraints** by Deb's rules ([`Evaluation::is_better_than`]; Deb 2000, "An efficient
//! constraint handling method for genetic algorithms", Comput. Methods Appl. Mech. Engrg.
//! 186:311-338): the trial replaces the target unless the target is better (a feasible point
//! beats an infeasible one, two feasible points compare costs, two infeasible ones their
//! violations). **Bounds**: a mutant coordinate outside `[lo_j, hi_j]` is set half way
//! between the target's coordinate and the bound it crossed (`(x_ij + lo_j) / 2`), a rule of
//! Price, Storn & Lampinen (2005), *Differential Evolution: A Practical Approach to Global
//! Optimization* (Springer), so every trial lies in the box with no extra draw.
//!
//! **Reproducibility**, as the ABC ([`super::abc`]): each generation first draws all its random
//! numbers serially from one seeded [`SuspRng`] (per target, in order: jDE's `F` and `CR`
//! draws, `r1`, `r2`, `r3` by rejection, `jrand`, one uniform per dimension), then evaluates
//! the `NP` trials in parallel through [`evaluate_points`] (batches of the problem's lane
//! width), then selects serially in target order. The generation is synchronous: every trial is
//! made from the population as it stood at the start of the generation. No floating-point sum
//! depends on the thread count or the lane width, so a seed gives the same bits on any of them.
//!
//! **Budget.** The run ends after [`DeSettings::evaluations`] evaluations: the generation that
//! reaches it evaluates only its first trials (all drawn as usual) and selects among those.

use std::sync::atomic::AtomicBool;

use super::abc::{AbcResult, CycleRecord};
use super::driver::{Cycles, run_cycles};
use super::evaluation::Evaluation;
use super::problem::{Bounds, BoundsError, Problem, evaluate_points};
use crate::rng::{self, SuspRng};

/// The DE scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DeStrategy {
    /// DE/rand/1/bin with fixed `F` in `(0, 2]` and `CR` in `[0, 1]` (Storn & Price 1997;
    /// `F = 0.5`, `CR = 0.9` are their usual first choice).
    RandOneBin {
        /// Differential weight.
        f: f64,
        /// Crossover probability.
        cr: f64,
    },
    /// jDE (Brest et al. 2006): DE/rand/1/bin with self-adapted `F_i`, `CR_i`.
    Jde,
}

/// jDE's constants (Brest et al. 2006, sec. III): `tau1`, `tau2`, `F_l`, `F_u`, and the initial
/// `F` and `CR`.
const JDE_TAU1: f64 = 0.1;
const JDE_TAU2: f64 = 0.1;
const JDE_F_L: f64 = 0.1;
const JDE_F_U: f64 = 0.9;
const JDE_F0: f64 = 0.5;
const JDE_CR0: f64 = 0.9;

/// Settings of a DE run.
#[derive(Debug, Clone, PartialEq)]
pub struct DeSettings {
    /// Population size `NP`, >= 4 (three partners besides the target); `None`: `2 x
    /// dimension`, at least 10. Below Storn & Price's 5 to 10 times the dimension, which is
    /// for runs of many generations: at `susp tune`'s budgets of about 1000 evaluations, 2 x
    /// measured better than 3 x, 5 x and 10 x on this project's design problems
    /// (docs/tuning.md).
    pub population: Option<usize>,
    /// Evaluations of the run, >= the population (the initial one is evaluated first).
    pub evaluations: usize,
    /// The scheme (default [`DeStrategy::Jde`]).
    pub strategy: DeStrategy,
    /// Seed of the random number generator (default 1).
    pub seed: u64,
}

impl Default for DeSettings {
    fn default() -> Self {
        Self {
            population: None,
            evaluations: 2050,
            strategy: DeStrategy::Jde,
            seed: 1,
        }
    }
}

impl DeSettings {
    /// The population size for a problem of dimension `dim`.
    pub fn population_for(&self, dim: usize) -> usize {
        self.population.unwrap_or((2 * dim).max(10))
    }
}

/// Invalid DE settings or bounds; each message names the parameter, its value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DeError {
    /// Fewer than 4 points.
    #[error(
        "population = {0} is too small for differential evolution: it must be >= 4 (a target and three distinct partners)"
    )]
    Population(usize),
    /// A budget below the population.
    #[error(
        "evaluations = {evaluations} is too small for differential evolution: it must be >= the population ({population}), evaluated first"
    )]
    Evaluations {
        /// The budget.
        evaluations: usize,
        /// The population size.
        population: usize,
    },
    /// `F` outside `(0, 2]` or `CR` outside `[0, 1]`.
    #[error("F = {f}, CR = {cr} are invalid: F must be in (0, 2] and CR in [0, 1]")]
    Parameters {
        /// Differential weight.
        f: f64,
        /// Crossover probability.
        cr: f64,
    },
    /// Invalid bounds.
    #[error("{0}")]
    Bounds(#[from] BoundsError),
}

/// Minimizes `problem` over `bounds` by differential evolution (see the module documentation).
/// The result has the ABC's form: one [`CycleRecord`] per generation (0: the initial
/// population; `mean_cost` and `feasible_fraction` over the population). Runs on the rayon
/// pool it is called in; `stop` ends it after the current generation.
pub fn minimize<P: Problem<Output = Evaluation> + ?Sized>(
    problem: &P,
    bounds: &Bounds,
    settings: &DeSettings,
    stop: &AtomicBool,
    on_cycle: &mut dyn FnMut(&CycleRecord),
) -> Result<AbcResult, DeError> {
    bounds.validate()?;
    let dim = bounds.dimension();
    let np = settings.population_for(dim);
    if np < 4 {
        return Err(DeError::Population(np));
    }
    if settings.evaluations < np {
        return Err(DeError::Evaluations {
            evaluations: settings.evaluations,
            population: np,
        });
    }
    if let DeStrategy::RandOneBin { f, cr } = settings.strategy
        && !(f > 0.0 && f <= 2.0 && (0.0..=1.0).contains(&cr))
    {
        return Err(DeError::Parameters { f, cr });
    }
    let mut rng = rng::seeded(settings.seed);
    let mut positions = Vec::with_capacity(np * dim);
    for _ in 0..np {
        bounds.push_uniform_point(&mut rng, &mut positions);
    }
    let evals = evaluate_points(problem, &positions, dim);
    let (f0, cr0) = match settings.strategy {
        DeStrategy::RandOneBin { f, cr } => (f, cr),
        DeStrategy::Jde => (JDE_F0, JDE_CR0),
    };
    let mut run = DeRun {
        problem,
        bounds,
        strategy: settings.strategy,
        budget: settings.evaluations,
        rng,
        dim,
        best_x: positions[..dim].to_vec(),
        best: Evaluation::DIVERGED,
        evaluations: 0,
        positions,
        evals: vec![Evaluation::DIVERGED; np],
        f: vec![f0; np],
        cr: vec![cr0; np],
    };
    for (i, e) in evals.into_iter().enumerate() {
        run.evals[i] = e;
        let x = run.positions[i * dim..(i + 1) * dim].to_vec();
        run.note(&x, e);
    }
    let history = run_cycles(&mut run, usize::MAX, stop, on_cycle);
    Ok(AbcResult {
        best_x: run.best_x,
        best_cost: run.best.cost,
        best_violation: run.best.violation,
        history: history.records,
        evaluations: run.evaluations,
        interrupted: history.interrupted,
    })
}

/// A DE run in progress.
struct DeRun<'a, P: ?Sized> {
    problem: &'a P,
    bounds: &'a Bounds,
    strategy: DeStrategy,
    budget: usize,
    rng: SuspRng,
    dim: usize,
    /// Target `i` is `positions[i * dim..(i + 1) * dim]`.
    positions: Vec<f64>,
    evals: Vec<Evaluation>,
    /// Each target's `F` and `CR` (constant for DE/rand/1/bin).
    f: Vec<f64>,
    cr: Vec<f64>,
    best_x: Vec<f64>,
    best: Evaluation,
    evaluations: usize,
}

impl<P: Problem<Output = Evaluation> + ?Sized> DeRun<'_, P> {
    fn np(&self) -> usize {
        self.evals.len()
    }

    /// Counts one evaluation and keeps the point if it is the best so far (strict: the first of
    /// equals is kept, a diverged point never becomes the best).
    fn note(&mut self, x: &[f64], e: Evaluation) {
        self.evaluations += 1;
        if e.is_better_than(&self.best) {
            self.best = e;
            self.best_x.copy_from_slice(x);
        }
    }

    /// One generation: every trial drawn serially, evaluated in parallel, selected serially.
    fn generation(&mut self) {
        let (np, dim) = (self.np(), self.dim);
        let rng = &mut self.rng;
        let mut trials = Vec::with_capacity(np * dim);
        let mut params = Vec::with_capacity(np);
        for i in 0..np {
            let (f, cr) = match self.strategy {
                DeStrategy::RandOneBin { f, cr } => (f, cr),
                // Brest et al. (2006): F and CR self-adapted
                DeStrategy::Jde => {
                    let f = if rng::unit(rng) < JDE_TAU1 {
                        JDE_F_L + rng::unit(rng) * JDE_F_U
                    } else {
                        self.f[i]
                    };
                    let cr = if rng::unit(rng) < JDE_TAU2 {
                        rng::unit(rng)
                    } else {
                        self.cr[i]
                    };
                    (f, cr)
                }
            };
            params.push((f, cr));
            let r = distinct_partners(i, np, rng);
            let jrand = rng::index(rng, dim);
            let x = |k: usize, j: usize| self.positions[k * dim + j];
            for j in 0..dim {
                let take = rng::unit(rng) < cr || j == jrand;
                let u = if take {
                    let v = x(r[0], j) + f * (x(r[1], j) - x(r[2], j));
                    let (lo, hi) = (self.bounds.lo[j], self.bounds.hi[j]);
                    // Price, Storn & Lampinen (2005): half way back to the target
                    if v < lo {
                        0.5 * (x(i, j) + lo)
                    } else if v > hi {
                        0.5 * (x(i, j) + hi)
                    } else {
                        v
                    }
                } else {
                    x(i, j)
                };
                trials.push(u);
            }
        }
        let affordable = np.min(self.budget.saturating_sub(self.evaluations));
        trials.truncate(affordable * dim);
        let evals = evaluate_points(self.problem, &trials, dim);
        for (i, (u, &e)) in trials.chunks_exact(dim).zip(&evals).enumerate() {
            self.note(u, e);
            // Storn & Price's selection, by Deb's rules: the trial wins unless it is worse
            if !self.evals[i].is_better_than(&e) {
                self.positions[i * dim..(i + 1) * dim].copy_from_slice(u);
                self.evals[i] = e;
                (self.f[i], self.cr[i]) = params[i];
            }
        }
    }
}

/// Three distinct indices of `0..np`, all `!= i` (`np >= 4`), drawn uniformly by rejection.
fn distinct_partners(i: usize, np: usize, rng: &mut SuspRng) -> [usize; 3] {
    let mut r = [i; 3];
    for n in 0..3 {
        loop {
            let k = rng::index(rng, np);
            if k != i && !r[..n].contains(&k) {
                r[n] = k;
                break;
            }
        }
    }
    r
}

impl<P: Problem<Output = Evaluation> + ?Sized> Cycles for DeRun<'_, P> {
    type Record = CycleRecord;

    /// One generation.
    const PHASES: usize = 1;

    fn run_phase(&mut self, _phase: usize) {
        self.generation();
    }

    fn record(&self, cycle: usize) -> CycleRecord {
        population_record(cycle, self.evaluations, self.best, &self.evals)
    }

    fn exhausted(&self) -> bool {
        self.evaluations >= self.budget
    }
}

/// The record of a population: the best so far, the mean cost of its feasible points (serial,
/// in order) and its feasible fraction.
pub(crate) fn population_record(
    cycle: usize,
    evaluations: usize,
    best: Evaluation,
    evals: &[Evaluation],
) -> CycleRecord {
    let (sum, count) = evals
        .iter()
        .filter(|e| e.is_feasible())
        .fold((0.0, 0usize), |(s, n), e| (s + e.cost, n + 1));
    CycleRecord {
        cycle,
        evaluations,
        best_cost: best.cost,
        best_violation: best.violation,
        mean_cost: if count == 0 {
            f64::INFINITY
        } else {
            sum / count as f64
        },
        feasible_fraction: count as f64 / evals.len().max(1) as f64,
    }
}
