//! Multi-objective Artificial Bee Colony (MOABC): a bounded archive of non-dominated feasible
//! points, found with the ABC's employed, onlooker and scout bees.
//!
//! The scheme follows Akbari, Hedayatzadeh, Ziarati & Hassanizadeh (2012), "A multi-objective
//! artificial bee colony algorithm", Swarm and Evolutionary Computation 2, 39-52: food
//! sources searched by employed and onlooker bees with the ABC neighbour, an external archive
//! of the non-dominated solutions found, of bounded size, whose members guide the bees, and
//! scouts for abandoned sources. [`pareto`] searches a [`Problem`] whose output is a
//! [`MultiEvaluation`] (its objectives and a constraint violation). Per cycle:
//!
//! - **Employed phase**: each source `i` gives one neighbour `v_j = x_ij + phi (x_ij - a_j)`
//!   ([`Neighbour`]: one dimension, or each with the modification rate), clamped to the box,
//!   with a guide `a` chosen for diversity (below).
//! - **Onlooker phase**: each onlooker picks a source by binary tournament with NSGA-II's
//!   crowded comparison among the sources (Deb et al. 2002, section III-C: the lower
//!   constrained-domination rank, then the larger crowding distance, then the first drawn), so
//!   that onlookers favour good sources in sparse parts of the front, and searches it as an
//!   employed bee does.
//! - **Sources kept apart**: after each of the two phases, the sources and their neighbours
//!   are sorted together into fronts by constrained domination and the next sources are the
//!   first `food sources` of them, the front that does not fit cut by crowding distance
//!   (NSGA-II's survival, Deb et al. 2002). A point that dominates the others early cannot
//!   take every source: the sources stay spread over the fronts found.
//! - **Guides**: with probability [`ARCHIVE_GUIDE`], an archive member chosen by binary
//!   tournament on its crowding distance in the archive (the less crowded wins, the extremes
//!   first; the leader selection of Raquel & Naval 2005, "An effective use of crowding
//!   distance in multiobjective particle swarm optimization", GECCO, by tournament); otherwise
//!   (and when the archive is empty, or the member is the source itself, which would make no
//!   move) a uniform other source, as in the single-objective ABC.
//! - **Scout phase**: each source carries a counter of the phases it has survived unchanged;
//!   the source with the largest counter, if above `limit`, is replaced by a uniform random
//!   point, as in [`super::abc`].
//! - **Archive**: every feasible point evaluated is offered to the archive, serially in bee
//!   order: it enters unless a member dominates or equals it, and evicts the members it
//!   dominates. When the archive exceeds [`MoabcSettings::archive_size`], the member with the
//!   smallest crowding distance (Deb et al. 2002, NSGA-II; the extremes of each objective
//!   have infinite distance) is removed, one at a time, the first such member on a tie.
//!
//! **Constrained dominance** (Deb's rules, as in the single-objective ABC): a feasible point
//! dominates an infeasible one; of two infeasible points the lower violation dominates; two
//! feasible points compare by Pareto dominance (no worse in every objective, better in one).
//! Only feasible points enter the archive.
//!
//! # Differences from Akbari et al. (2012)
//!
//! - The archive is truncated by crowding distance, not by their adaptive grid.
//! - Guides are archive members picked by crowding tournament, or other sources; the
//!   onlookers pick sources by crowded tournament, not by their `dom(i) / FS` roulette; the
//!   sources survive by NSGA-II's rank and crowding rather than by greedy replacement. The
//!   first version of this module drew every guide uniformly from the archive, replaced a
//!   source greedily and picked onlookers by `dom(i)`: once one point dominated the rest,
//!   every bee was pulled towards it and the front collapsed to one point (issue 32).
//! - Constraints are handled by Deb's rules (the paper treats unconstrained problems).
//! - The onlooker phase is synchronous (see [`super::abc`]), so that the evaluations of a
//!   phase run in parallel; at most one scout flies per cycle.
//!
//! # Budget
//!
//! With [`MoabcSettings::evaluations`] the run ends after that many evaluations (the cycles
//! are not read): the phase that reaches it evaluates only its first bees (all drawn as
//! usual), as in [`super::abc`].
//!
//! # Determinism
//!
//! As in [`super::abc`]: all random numbers of a phase are drawn serially (per bee: for an
//! onlooker its tournament's two indices; the guide coin, the guide's draws, then the
//! neighbour's), the candidates are evaluated in parallel in chunks of
//! [`Problem::batch_width`], and the sources and the archive are updated serially in bee
//! order. The same seed gives the same bits on any number of threads and any lane width. The
//! `stop` flag and the observer work as in [`super::abc::minimize`].
//!
//! # History
//!
//! Each [`MoabcRecord`] holds the archive's hypervolume with respect to
//! [`MoabcSettings::reference`] (minimization; see [`super::hypervolume`]), the archive size
//! and the fraction of feasible food sources.

use std::sync::atomic::AtomicBool;

use super::abc::colony::scout_source;
use super::abc::neighbour::partner;
use super::abc::{self, AbcError, Neighbour};
use super::driver::{Cycles, run_cycles};
use super::evaluation::{MultiEvaluation, pareto_dominates};
use super::front::{ObjectivesError, check_objectives, crowding_distances};
use super::hypervolume;
use super::nsga2::non_dominated_sort;
use super::problem::{Bounds, Problem, evaluate_points};
use crate::rng::{self, SuspRng};

/// The probability that a bee's guide is an archive member rather than another source (module
/// documentation). 1/2: the archive pulls the sources towards the front found, the other
/// sources keep the steps as large as the spread of the colony.
pub const ARCHIVE_GUIDE: f64 = 0.5;

/// The MOABC's default modification rate (Karaboga & Akay 2011's MR; each coordinate of a
/// neighbour changes with this probability), also `susp tune --pareto`'s without
/// `tune.modification_rate`. Measured (tests/suite/fronts.rs, docs/tuning.md): with one
/// coordinate per neighbour, or MR = 0.3, the colony converged too slowly at about 1000
/// evaluations and could still end with a front of one point on the bump; with 0.8 it did
/// not, on ZDT1/ZDT2, the valley problem of the tests and the bump.
pub const FRONT_MODIFICATION_RATE: f64 = 0.8;

/// Settings of a MOABC run.
#[derive(Debug, Clone, PartialEq)]
pub struct MoabcSettings {
    /// Number of bees, >= 4 (default 100); `colony_size / 2` food sources.
    pub colony_size: usize,
    /// Number of cycles after the initial one, >= 1 (default 100); not read with a budget.
    pub cycles: usize,
    /// Phases a source may survive unchanged before it is abandoned; `None` (default) means
    /// `food sources x dimension`.
    pub limit: Option<usize>,
    /// Largest archive size, >= 2 (default 100).
    pub archive_size: usize,
    /// Neighbour rule (default the modification rate [`FRONT_MODIFICATION_RATE`]).
    pub neighbour: Neighbour,
    /// Budget of evaluations, >= the food sources (evaluated first); `None` (default): the run
    /// ends after [`MoabcSettings::cycles`].
    pub evaluations: Option<usize>,
    /// Reference point of the hypervolume in the history, one finite value per objective
    /// (the objectives' units), e.g. `[1.1, 1.1]` for ZDT problems. No default: it depends on
    /// the problem.
    pub reference: Vec<f64>,
    /// Seed (default 0); the same seed gives the same run on any number of threads.
    pub seed: u64,
}

impl MoabcSettings {
    /// The defaults above with the given hypervolume reference point.
    pub fn with_reference(reference: Vec<f64>) -> Self {
        Self {
            colony_size: 100,
            cycles: 100,
            limit: None,
            archive_size: 100,
            neighbour: Neighbour::ModificationRate(FRONT_MODIFICATION_RATE),
            evaluations: None,
            reference,
            seed: 0,
        }
    }

    /// Checks the ranges listed on the fields against a problem of `objectives` objectives.
    pub fn validate(&self, objectives: usize) -> Result<(), MoabcError> {
        let abc = abc::AbcSettings {
            colony_size: self.colony_size,
            cycles: self.cycles,
            limit: self.limit,
            seed: self.seed,
        };
        abc.validate()?;
        self.neighbour.validate()?;
        if let Some(n) = self.evaluations
            && n < abc.food_sources()
        {
            return Err(AbcError::Evaluations {
                evaluations: n,
                sources: abc.food_sources(),
            }
            .into());
        }
        if self.archive_size < 2 {
            return Err(MoabcError::ArchiveSize(self.archive_size));
        }
        check_objectives(objectives, &self.reference)?;
        Ok(())
    }
}

/// Invalid MOABC settings; each message names the setting, its value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MoabcError {
    /// A rule shared with the single-objective ABC (colony, cycles, bounds, modification rate,
    /// budget).
    #[error("{0}")]
    Abc(#[from] AbcError),
    /// Archive too small.
    #[error("archive_size = {0} is too small: it must be >= 2")]
    ArchiveSize(usize),
    /// Objectives or a reference point no front optimizer can use.
    #[error("{0}")]
    Objectives(#[from] ObjectivesError),
}

/// One archive member.
#[derive(Debug, Clone, PartialEq)]
pub struct ArchivePoint {
    /// The point (search coordinates).
    pub x: Vec<f64>,
    /// Its objectives (feasible: violation 0).
    pub objectives: Vec<f64>,
}

/// The state after one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoabcRecord {
    /// Cycle number: 0 for the initial sources, then 1..=cycles.
    pub cycle: usize,
    /// Evaluations since the start (cumulative).
    pub evaluations: usize,
    /// Number of archive members.
    pub archive_len: usize,
    /// Hypervolume of the archive w.r.t. [`MoabcSettings::reference`] (0 while empty).
    pub hypervolume: f64,
    /// Fraction of the food sources that are feasible, in `[0, 1]`.
    pub feasible_fraction: f64,
}

/// The outcome of [`pareto`].
#[derive(Debug, Clone, PartialEq)]
pub struct MoabcResult {
    /// The archive: non-dominated feasible points, at most `archive_size`, in insertion order
    /// (empty if no feasible point was found).
    pub archive: Vec<ArchivePoint>,
    /// The least-violating point evaluated and its evaluation, when no point was feasible
    /// (`None` when the archive is not empty).
    pub least_violating: Option<(Vec<f64>, MultiEvaluation)>,
    /// One record per cycle from cycle 0.
    pub history: Vec<MoabcRecord>,
    /// Total evaluations.
    pub evaluations: usize,
    /// Whether the stop flag ended the run early.
    pub interrupted: bool,
}

/// Searches the Pareto front of `problem` over `bounds` with the MOABC of the module
/// documentation. `on_cycle` receives each record when complete; runs on the current rayon
/// pool.
pub fn pareto<P: Problem<Output = MultiEvaluation> + ?Sized>(
    problem: &P,
    bounds: &Bounds,
    settings: &MoabcSettings,
    stop: &AtomicBool,
    on_cycle: &mut dyn FnMut(&MoabcRecord),
) -> Result<MoabcResult, MoabcError> {
    let m = problem.objective_count();
    settings.validate(m)?;
    bounds.validate().map_err(AbcError::from)?;
    let dim = bounds.dimension();
    let sources = settings.colony_size / 2;
    let limit = settings.limit.unwrap_or(sources * dim);
    let mut rng = rng::seeded(settings.seed);

    let mut positions = Vec::with_capacity(sources * dim);
    for _ in 0..sources {
        bounds.push_uniform_point(&mut rng, &mut positions);
    }
    let evals = evaluate_points(problem, &positions, dim);
    let mut hive = Hive {
        dim,
        positions: Vec::new(),
        evals: Vec::new(),
        trials: vec![0; sources],
        archive: Archive::new(settings.archive_size),
        least: None,
        evaluations: 0,
        budget: settings.evaluations.unwrap_or(usize::MAX),
        neighbour: settings.neighbour,
    };
    for (x, e) in positions.chunks_exact(dim).zip(&evals) {
        hive.note(x, e);
    }
    hive.positions = positions;
    hive.evals = evals;

    let mut run = MoabcRun {
        problem,
        bounds,
        limit,
        reference: &settings.reference,
        rng,
        hive,
    };
    let cycles = if settings.evaluations.is_some() {
        usize::MAX
    } else {
        settings.cycles
    };
    let history = run_cycles(&mut run, cycles, stop, on_cycle);
    let hive = run.hive;
    let least_violating = if hive.archive.points.is_empty() {
        hive.least
    } else {
        None
    };
    Ok(MoabcResult {
        archive: hive.archive.points,
        least_violating,
        history: history.records,
        evaluations: hive.evaluations,
        interrupted: history.interrupted,
    })
}

/// A MOABC run in progress: the hive, and what its phases need.
struct MoabcRun<'a, P: ?Sized> {
    problem: &'a P,
    bounds: &'a Bounds,
    limit: usize,
    reference: &'a [f64],
    rng: SuspRng,
    hive: Hive,
}

impl<P: Problem<Output = MultiEvaluation> + ?Sized> Cycles for MoabcRun<'_, P> {
    type Record = MoabcRecord;

    /// Employed, onlooker, scout.
    const PHASES: usize = 3;

    fn run_phase(&mut self, phase: usize) {
        let (problem, bounds, rng) = (self.problem, self.bounds, &mut self.rng);
        let sources = self.hive.evals.len();
        match phase {
            0 => {
                let employed: Vec<usize> = (0..sources).collect();
                self.hive.search(problem, bounds, &employed, rng);
            }
            1 => {
                let onlookers = self.hive.onlooker_targets(rng);
                self.hive.search(problem, bounds, &onlookers, rng);
            }
            _ => self.hive.scout(problem, bounds, self.limit, rng),
        }
    }

    fn record(&self, cycle: usize) -> MoabcRecord {
        self.hive.record(cycle, self.reference)
    }

    fn exhausted(&self) -> bool {
        self.hive.evaluations >= self.hive.budget
    }
}

/// Food sources, their counters, the archive and the least-violating point.
struct Hive {
    dim: usize,
    positions: Vec<f64>,
    evals: Vec<MultiEvaluation>,
    /// Phases each source has survived unchanged (reset when a scout replaces it).
    trials: Vec<usize>,
    archive: Archive,
    least: Option<(Vec<f64>, MultiEvaluation)>,
    evaluations: usize,
    budget: usize,
    neighbour: Neighbour,
}

/// Rank and crowding distance of each point of `evals` (NSGA-II's, by constrained domination).
fn rank_and_crowding(evals: &[MultiEvaluation]) -> (Vec<usize>, Vec<f64>) {
    let mut rank = vec![0; evals.len()];
    let mut crowding = vec![0.0; evals.len()];
    for (r, front) in non_dominated_sort(evals).iter().enumerate() {
        let objectives: Vec<&[f64]> = front.iter().map(|&i| &evals[i].objectives[..]).collect();
        for (&i, d) in front.iter().zip(crowding_distances(&objectives)) {
            rank[i] = r;
            crowding[i] = d;
        }
    }
    (rank, crowding)
}

impl Hive {
    fn position(&self, i: usize) -> &[f64] {
        &self.positions[i * self.dim..(i + 1) * self.dim]
    }

    /// Counts an evaluation, offers a feasible point to the archive, keeps the least violating.
    fn note(&mut self, x: &[f64], e: &MultiEvaluation) {
        self.evaluations += 1;
        if e.is_feasible() {
            self.archive.offer(x, &e.objectives);
        } else if self
            .least
            .as_ref()
            .is_none_or(|(_, l)| e.violation < l.violation)
        {
            // strict: the first of equal violations is kept (the first point if all diverge)
            self.least = Some((x.to_vec(), e.clone()));
        }
    }

    /// The sources of the onlookers: per onlooker, a binary tournament by the crowded
    /// comparison (two uniform draws; the lower rank, then the larger crowding, then the first).
    fn onlooker_targets(&self, rng: &mut SuspRng) -> Vec<usize> {
        let n = self.evals.len();
        let (rank, crowding) = rank_and_crowding(&self.evals);
        (0..n)
            .map(|_| {
                let a = rng::index(rng, n);
                let b = rng::index(rng, n);
                let better = rank[b] < rank[a] || (rank[b] == rank[a] && crowding[b] > crowding[a]);
                if better { b } else { a }
            })
            .collect()
    }

    /// One employed or onlooker phase: bee `n` searches source `targets[n]`; then the sources
    /// and the neighbours survive together by rank and crowding.
    fn search<P: Problem<Output = MultiEvaluation> + ?Sized>(
        &mut self,
        problem: &P,
        bounds: &Bounds,
        targets: &[usize],
        rng: &mut SuspRng,
    ) {
        let sources = self.evals.len();
        let dim = self.dim;
        let archive_crowding = {
            let objectives: Vec<&[f64]> = self.archive.objectives();
            crowding_distances(&objectives)
        };
        let mut candidates = Vec::with_capacity(targets.len() * dim);
        for &i in targets {
            let members = self.archive.points.len();
            let mut guide = None;
            if members > 0 && rng::unit(rng) < ARCHIVE_GUIDE {
                let a = rng::index(rng, members);
                let b = rng::index(rng, members);
                let k = if archive_crowding[b] > archive_crowding[a] {
                    b
                } else {
                    a
                };
                let member = &self.archive.points[k].x;
                // the source itself as its guide would make no move
                if member.as_slice() != self.position(i) {
                    guide = Some(member.as_slice());
                }
            }
            let guide = guide.unwrap_or_else(|| self.position(partner(i, sources, rng)));
            let start = candidates.len();
            candidates.extend_from_slice(self.position(i));
            self.neighbour
                .apply(&mut candidates[start..], guide, bounds, rng);
        }
        // the phase that reaches the budget evaluates its first bees only
        let affordable = targets
            .len()
            .min(self.budget.saturating_sub(self.evaluations));
        candidates.truncate(affordable * dim);
        let evals = evaluate_points(problem, &candidates, dim);
        for (x, e) in candidates.chunks_exact(dim).zip(&evals) {
            self.note(x, e);
        }

        // survival: the sources then the neighbours, sorted together, filled front by front
        let mut pool_e = std::mem::take(&mut self.evals);
        pool_e.extend(evals);
        let mut chosen = Vec::with_capacity(sources);
        for front in non_dominated_sort(&pool_e) {
            if chosen.len() + front.len() <= sources {
                chosen.extend_from_slice(&front);
            } else {
                let objectives: Vec<&[f64]> =
                    front.iter().map(|&i| &pool_e[i].objectives[..]).collect();
                let d = crowding_distances(&objectives);
                let mut order: Vec<usize> = (0..front.len()).collect();
                // largest distance first, the earlier member on a tie
                order.sort_by(|&a, &b| d[b].total_cmp(&d[a]).then(a.cmp(&b)));
                chosen.extend(order[..sources - chosen.len()].iter().map(|&k| front[k]));
            }
            if chosen.len() == sources {
                break;
            }
        }
        chosen.sort_unstable();
        let mut positions = Vec::with_capacity(sources * dim);
        let mut trials = Vec::with_capacity(sources);
        for &k in &chosen {
            if k < sources {
                positions.extend_from_slice(self.position(k));
                trials.push(self.trials[k] + 1);
            } else {
                positions
                    .extend_from_slice(&candidates[(k - sources) * dim..(k - sources + 1) * dim]);
                trials.push(0);
            }
        }
        self.evals = chosen.iter().map(|&k| pool_e[k].clone()).collect();
        self.positions = positions;
        self.trials = trials;
    }

    fn scout<P: Problem<Output = MultiEvaluation> + ?Sized>(
        &mut self,
        problem: &P,
        bounds: &Bounds,
        limit: usize,
        rng: &mut SuspRng,
    ) {
        let Some(i) = scout_source(&self.trials, limit) else {
            return;
        };
        let mut x = Vec::with_capacity(self.dim);
        bounds.push_uniform_point(rng, &mut x);
        let e = evaluate_points(problem, &x, self.dim).remove(0);
        self.note(&x, &e);
        self.positions[i * self.dim..(i + 1) * self.dim].copy_from_slice(&x);
        self.evals[i] = e;
        self.trials[i] = 0;
    }

    fn record(&self, cycle: usize, reference: &[f64]) -> MoabcRecord {
        let objectives: Vec<&[f64]> = self.archive.objectives();
        let feasible = self.evals.iter().filter(|e| e.is_feasible()).count();
        MoabcRecord {
            cycle,
            evaluations: self.evaluations,
            archive_len: objectives.len(),
            // the reference was validated with the settings
            hypervolume: hypervolume::hypervolume(&objectives, reference).unwrap_or(f64::NAN),
            feasible_fraction: feasible as f64 / self.evals.len() as f64,
        }
    }
}

/// The bounded archive of non-dominated feasible points.
struct Archive {
    capacity: usize,
    points: Vec<ArchivePoint>,
}

impl Archive {
    fn new(capacity: usize) -> Self {
        Self {
            capacity,
            points: Vec::with_capacity(capacity + 1),
        }
    }

    /// The members' objective vectors, in archive order.
    fn objectives(&self) -> Vec<&[f64]> {
        self.points
            .iter()
            .map(|p| p.objectives.as_slice())
            .collect()
    }

    /// Inserts a feasible point unless a member dominates or equals it; drops the members it
    /// dominates; truncates by crowding distance.
    fn offer(&mut self, x: &[f64], objectives: &[f64]) {
        if self
            .points
            .iter()
            .any(|p| p.objectives == objectives || pareto_dominates(&p.objectives, objectives))
        {
            return;
        }
        self.points
            .retain(|p| !pareto_dominates(objectives, &p.objectives));
        self.points.push(ArchivePoint {
            x: x.to_vec(),
            objectives: objectives.to_vec(),
        });
        while self.points.len() > self.capacity {
            let objectives: Vec<&[f64]> = self.objectives();
            let distance = crowding_distances(&objectives);
            // the first member with the smallest distance (serial, deterministic)
            let worst = distance
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |(bi, bd), (i, &d)| {
                        if d < bd { (i, d) } else { (bi, bd) }
                    },
                )
                .0;
            self.points.remove(worst);
        }
    }
}
