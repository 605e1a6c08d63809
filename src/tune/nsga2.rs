//! NSGA-II: the elitist non-dominated sorting genetic algorithm, constrained, parallel and
//! bit-reproducible, at a budget of evaluations; one of the front optimizers of
//! [`super::front`].
//!
//! **Algorithm.** Deb, Pratap, Agarwal & Meyarivan (2002), "A fast and elitist multiobjective
//! genetic algorithm: NSGA-II", IEEE Trans. Evol. Comput. 6(2):182-197. A population `P` of
//! `N` points; each generation:
//!
//! - **Ranks and crowding** (their sections III-A and III-B): `P` is sorted into fronts
//!   `F_1, F_2, ...` by the fast non-dominated sort (`F_1` the points nobody dominates, `F_2`
//!   those dominated only by `F_1`, ...), and each point gets the crowding distance of its
//!   front: per objective, the front sorted by it, the two extremes infinite, every other
//!   point adding the gap between its two neighbours divided by the objective's range in the
//!   front.
//! - **Mating**: `N` parents by binary tournament with the crowded-comparison operator (their
//!   section III-C): of two points drawn uniformly (with replacement), the lower rank wins,
//!   then the larger crowding distance, then the first drawn. Consecutive parents pair up.
//! - **Variation**: each pair gives two children by simulated binary crossover (SBX; Deb &
//!   Agrawal 1995, "Simulated binary crossover for continuous search space", Complex Systems
//!   9:115-148) with probability [`Nsga2Settings::crossover_probability`], then each child is
//!   changed by polynomial mutation (Deb & Goyal 1996, "A combined genetic adaptive search
//!   (GeneAS) for engineering design", Computer Science and Informatics 26(4):30-45), each
//!   coordinate with probability [`Nsga2Settings::mutation_probability`]. Both are the bounded
//!   forms of Deb's reference implementation of NSGA-II (the C code of the Kanpur Genetic
//!   Algorithms Laboratory, revision 1.1), written out at [`sbx`] and [`polynomial_mutation`];
//!   pymoo's defaults are the same operators and parameters (`eta_c = 15`, `eta_m = 20` there;
//!   the paper's `eta_c = eta_m = 20` here).
//! - **Survival** (their section III-C, the main loop): the `N` parents and their children
//!   are sorted into fronts together, and the next population is filled front by front; the
//!   front that does not fit is cut by crowding distance (largest first).
//!
//! **Constraints** by the constrained domination of the paper's section VI (Deb's rules, as
//! [`MultiEvaluation::dominates`]): a feasible point dominates an infeasible one, of two
//! infeasible points the smaller violation dominates, two feasible points compare by Pareto
//! dominance. The sort and the tournament use it, so infeasible points rank behind every
//! feasible one with no penalty parameter.
//!
//! **Search space.** The box of [`Bounds`], as the ABC's: a log-scaled gain is searched in
//! log10 ([`super::space`]); SBX and the mutation are bounded by it, so every child lies in the
//! box.
//!
//! **Reproducibility**, as DE ([`super::de`]): each generation first draws all its random
//! numbers serially from one seeded [`SuspRng`] (per pair, in order: the two tournaments' four
//! indices, the crossover coin and, when it crosses, per coordinate the swap-or-not coin and,
//! for a crossed coordinate, the spread and the child-order coins; then each child's mutation:
//! per coordinate a coin and, when it mutates, one uniform), then evaluates the children in
//! parallel through [`evaluate_points`] (batches of the problem's lane width), then sorts and
//! selects serially, ties broken by index. No floating-point sum depends on the thread count or
//! the lane width, so a seed gives the same bits on any of them.
//!
//! **Budget.** The run ends after [`Nsga2Settings::evaluations`] evaluations: the initial
//! population costs `N`, each generation `N` more; the generation that reaches the budget
//! evaluates only its first children (all drawn as usual) and survival runs on those.
//!
//! **Result.** The front is the final population's first front restricted to feasible points,
//! without repeated objective vectors (the first kept), in population order, as the paper's
//! algorithm returns it; the history holds per generation its hypervolume with respect to
//! [`Nsga2Settings::reference`] ([`super::hypervolume`]).

use std::sync::atomic::AtomicBool;

use super::driver::{Cycles, run_cycles};
use super::evaluation::MultiEvaluation;
use super::front::{ObjectivesError, check_objectives};
use super::hypervolume;
use super::moabc::{ArchivePoint, MoabcRecord, MoabcResult};
use super::problem::{Bounds, BoundsError, Problem, evaluate_points};
use crate::rng::{self, SuspRng};

/// Settings of an NSGA-II run.
#[derive(Debug, Clone, PartialEq)]
pub struct Nsga2Settings {
    /// Population size `N`, >= 4 (default [`Nsga2Settings::DEFAULT_POPULATION`]).
    pub population: usize,
    /// Budget of evaluations, >= the population (evaluated first).
    pub evaluations: usize,
    /// Probability that a pair of parents is crossed by SBX, in `[0, 1]` (default 0.9, the
    /// paper's).
    pub crossover_probability: f64,
    /// SBX distribution index `eta_c`, > 0 (default 20, the paper's): larger keeps children
    /// nearer their parents.
    pub crossover_eta: f64,
    /// Probability that a coordinate of a child mutates, in `[0, 1]`; `None` (default): `1 /
    /// n` for `n` coordinates, the paper's.
    pub mutation_probability: Option<f64>,
    /// Polynomial mutation's distribution index `eta_m`, > 0 (default 20, the paper's).
    pub mutation_eta: f64,
    /// Reference point of the hypervolume in the history, one finite value per objective.
    pub reference: Vec<f64>,
    /// Seed; the same seed gives the same run on any number of threads and lane width.
    pub seed: u64,
}

impl Nsga2Settings {
    /// The default population: 50, half of pymoo's 100. Measured on the bump front of
    /// docs/tuning.md at 1050 evaluations, hypervolume median (range) over seeds 1-5:
    /// population 100: 0.513 (0.500-0.533), 50: 0.539 (0.523-0.549), 30: 0.539
    /// (0.527-0.545); 50 gives twice the generations of 100 and keeps a larger front than 30.
    pub const DEFAULT_POPULATION: usize = 50;

    /// The paper's operators with [`Self::DEFAULT_POPULATION`], the given budget, reference
    /// point and seed 0.
    pub fn new(evaluations: usize, reference: Vec<f64>) -> Self {
        Self {
            population: Self::DEFAULT_POPULATION,
            evaluations,
            crossover_probability: 0.9,
            crossover_eta: 20.0,
            mutation_probability: None,
            mutation_eta: 20.0,
            reference,
            seed: 0,
        }
    }

    /// Checks the ranges listed on the fields against a problem of `objectives` objectives.
    pub fn validate(&self, objectives: usize) -> Result<(), Nsga2Error> {
        if self.population < 4 {
            return Err(Nsga2Error::Population(self.population));
        }
        if self.evaluations < self.population {
            return Err(Nsga2Error::Evaluations {
                evaluations: self.evaluations,
                population: self.population,
            });
        }
        let probability = |name, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(Nsga2Error::Probability { name, value: v })
            }
        };
        probability("crossover_probability", self.crossover_probability)?;
        if let Some(pm) = self.mutation_probability {
            probability("mutation_probability", pm)?;
        }
        for (name, value) in [
            ("crossover_eta", self.crossover_eta),
            ("mutation_eta", self.mutation_eta),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(Nsga2Error::Eta { name, value });
            }
        }
        check_objectives(objectives, &self.reference)?;
        Ok(())
    }
}

/// Invalid NSGA-II settings; each message names the setting, its value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Nsga2Error {
    /// Population below 4.
    #[error("population = {0} is too small for NSGA-II: it must be >= 4")]
    Population(usize),
    /// Budget below the population.
    #[error(
        "evaluations = {evaluations} is too small for NSGA-II: it must be >= the population ({population}), evaluated first"
    )]
    Evaluations {
        /// The budget.
        evaluations: usize,
        /// The population.
        population: usize,
    },
    /// A probability outside `[0, 1]`.
    #[error("{name} = {value} must be in [0, 1]")]
    Probability {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A distribution index not finite and > 0.
    #[error("{name} = {value} must be a finite number > 0")]
    Eta {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// Objectives or a reference point no front optimizer can use.
    #[error("{0}")]
    Objectives(#[from] ObjectivesError),
    /// Unusable bounds.
    #[error("{0}")]
    Bounds(#[from] BoundsError),
}

/// Searches the Pareto front of `problem` over `bounds` with NSGA-II (module documentation).
/// `on_generation` receives each record when complete (generation 0: the initial population);
/// `stop` ends the run after the current generation's evaluations. Runs on the current rayon
/// pool.
pub fn pareto<P: Problem<Output = MultiEvaluation> + ?Sized>(
    problem: &P,
    bounds: &Bounds,
    settings: &Nsga2Settings,
    stop: &AtomicBool,
    on_generation: &mut dyn FnMut(&MoabcRecord),
) -> Result<MoabcResult, Nsga2Error> {
    settings.validate(problem.objective_count())?;
    bounds.validate()?;
    let dim = bounds.dimension();
    let n = settings.population;
    let mut rng = rng::seeded(settings.seed);
    let mut positions = Vec::with_capacity(n * dim);
    for _ in 0..n {
        bounds.push_uniform_point(&mut rng, &mut positions);
    }
    let evals = evaluate_points(problem, &positions, dim);
    let mut run = Nsga2Run {
        problem,
        bounds,
        settings,
        mutation_probability: settings.mutation_probability.unwrap_or(1.0 / dim as f64),
        rng,
        dim,
        positions: Vec::new(),
        evals: Vec::new(),
        rank: Vec::new(),
        crowding: Vec::new(),
        least: None,
        evaluations: 0,
    };
    run.note_all(&positions, &evals);
    run.positions = positions;
    run.evals = evals;
    run.rank_population();
    let history = run_cycles(&mut run, usize::MAX, stop, on_generation);
    let archive = run.front();
    let least_violating = if archive.is_empty() { run.least } else { None };
    Ok(MoabcResult {
        archive,
        least_violating,
        history: history.records,
        evaluations: run.evaluations,
        interrupted: history.interrupted,
    })
}

/// An NSGA-II run in progress: the population with its ranks and crowding distances.
struct Nsga2Run<'a, P: ?Sized> {
    problem: &'a P,
    bounds: &'a Bounds,
    settings: &'a Nsga2Settings,
    mutation_probability: f64,
    rng: SuspRng,
    dim: usize,
    positions: Vec<f64>,
    evals: Vec<MultiEvaluation>,
    /// Front index of each member (0: the first front).
    rank: Vec<usize>,
    /// Crowding distance of each member within its front.
    crowding: Vec<f64>,
    least: Option<(Vec<f64>, MultiEvaluation)>,
    evaluations: usize,
}

impl<P: Problem<Output = MultiEvaluation> + ?Sized> Cycles for Nsga2Run<'_, P> {
    type Record = MoabcRecord;

    /// One generation: mating, variation, evaluation, survival.
    const PHASES: usize = 1;

    fn run_phase(&mut self, _phase: usize) {
        self.generation();
    }

    fn record(&self, cycle: usize) -> MoabcRecord {
        let front = self.front();
        let objectives: Vec<&[f64]> = front.iter().map(|p| p.objectives.as_slice()).collect();
        let feasible = self.evals.iter().filter(|e| e.is_feasible()).count();
        MoabcRecord {
            cycle,
            evaluations: self.evaluations,
            archive_len: front.len(),
            // the reference was validated with the settings
            hypervolume: hypervolume::hypervolume(&objectives, &self.settings.reference)
                .unwrap_or(f64::NAN),
            feasible_fraction: feasible as f64 / self.evals.len() as f64,
        }
    }

    fn exhausted(&self) -> bool {
        self.evaluations >= self.settings.evaluations
    }
}

impl<P: Problem<Output = MultiEvaluation> + ?Sized> Nsga2Run<'_, P> {
    fn member(&self, i: usize) -> &[f64] {
        &self.positions[i * self.dim..(i + 1) * self.dim]
    }

    /// Counts evaluations and keeps the least-violating infeasible point (the first of equals).
    fn note_all(&mut self, points: &[f64], evals: &[MultiEvaluation]) {
        for (x, e) in points.chunks_exact(self.dim).zip(evals) {
            self.evaluations += 1;
            if !e.is_feasible()
                && self
                    .least
                    .as_ref()
                    .is_none_or(|(_, l)| e.violation < l.violation)
            {
                self.least = Some((x.to_vec(), e.clone()));
            }
        }
    }

    fn rank_population(&mut self) {
        let fronts = non_dominated_sort(&self.evals);
        self.rank = vec![0; self.evals.len()];
        self.crowding = vec![0.0; self.evals.len()];
        for (r, front) in fronts.iter().enumerate() {
            let d = front_crowding(&self.evals, front);
            for (&i, d) in front.iter().zip(d) {
                self.rank[i] = r;
                self.crowding[i] = d;
            }
        }
    }

    /// The binary tournament by the crowded-comparison operator: two uniform draws.
    fn tournament(&mut self) -> usize {
        let n = self.evals.len();
        let a = rng::index(&mut self.rng, n);
        let b = rng::index(&mut self.rng, n);
        let better = |x: usize, y: usize| {
            self.rank[x] < self.rank[y]
                || (self.rank[x] == self.rank[y] && self.crowding[x] > self.crowding[y])
        };
        if better(b, a) { b } else { a }
    }

    fn generation(&mut self) {
        let n = self.settings.population;
        let dim = self.dim;
        let mut children = Vec::with_capacity((n + 1) * dim);
        while children.len() < n * dim {
            let (a, b) = (self.tournament(), self.tournament());
            let start = children.len();
            children.extend_from_slice(self.member(a));
            children.extend_from_slice(self.member(b));
            let (c1, c2) = children[start..].split_at_mut(dim);
            if rng::unit(&mut self.rng) < self.settings.crossover_probability {
                sbx(
                    c1,
                    c2,
                    self.bounds,
                    self.settings.crossover_eta,
                    &mut self.rng,
                );
            }
            for c in [c1, c2] {
                polynomial_mutation(
                    c,
                    self.bounds,
                    self.mutation_probability,
                    self.settings.mutation_eta,
                    &mut self.rng,
                );
            }
        }
        children.truncate(n * dim);
        let affordable = n.min(self.settings.evaluations.saturating_sub(self.evaluations));
        children.truncate(affordable * dim);
        let evals = evaluate_points(self.problem, &children, dim);
        self.note_all(&children, &evals);

        // survival: parents then children, sorted together, filled front by front
        let mut pool_x = std::mem::take(&mut self.positions);
        pool_x.extend_from_slice(&children);
        let mut pool_e = std::mem::take(&mut self.evals);
        pool_e.extend(evals);
        // a point whose objectives repeat an earlier one's survives only if the others do not
        // fill the population
        let (unique, repeated): (Vec<usize>, Vec<usize>) = (0..pool_e.len()).partition(|&i| {
            !pool_e[..i]
                .iter()
                .any(|e| e.objectives == pool_e[i].objectives && e.violation == pool_e[i].violation)
        });
        let unique_e: Vec<MultiEvaluation> = unique.iter().map(|&i| pool_e[i].clone()).collect();
        let mut chosen = Vec::with_capacity(n);
        for front in non_dominated_sort(&unique_e) {
            let front: Vec<usize> = front.iter().map(|&k| unique[k]).collect();
            if chosen.len() + front.len() <= n {
                chosen.extend_from_slice(&front);
            } else {
                let d = front_crowding(&pool_e, &front);
                let mut order: Vec<usize> = (0..front.len()).collect();
                // largest distance first, the earlier member on a tie
                order.sort_by(|&a, &b| d[b].total_cmp(&d[a]).then(a.cmp(&b)));
                chosen.extend(order[..n - chosen.len()].iter().map(|&k| front[k]));
            }
            if chosen.len() == n {
                break;
            }
        }
        chosen.extend(repeated.iter().take(n - chosen.len()));
        self.positions = Vec::with_capacity(n * dim);
        for &i in &chosen {
            self.positions
                .extend_from_slice(&pool_x[i * dim..(i + 1) * dim]);
        }
        self.evals = chosen.iter().map(|&i| pool_e[i].clone()).collect();
        self.rank_population();
    }

    /// The feasible members of the first front, without repeated objective vectors.
    fn front(&self) -> Vec<ArchivePoint> {
        let mut out: Vec<ArchivePoint> = Vec::new();
        for (i, e) in self.evals.iter().enumerate() {
            if self.rank[i] == 0
                && e.is_feasible()
                && !out.iter().any(|p| p.objectives == e.objectives)
            {
                out.push(ArchivePoint {
                    x: self.member(i).to_vec(),
                    objectives: e.objectives.clone(),
                });
            }
        }
        out
    }
}

/// The fast non-dominated sort of Deb et al. (2002, section III-A) by constrained domination:
/// the fronts, each a list of indices in increasing order, the first front first.
pub(crate) fn non_dominated_sort(evals: &[MultiEvaluation]) -> Vec<Vec<usize>> {
    let n = evals.len();
    // dominated[p]: the points p dominates; count[q]: how many points dominate q
    let mut dominated: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut count = vec![0usize; n];
    for p in 0..n {
        for q in p + 1..n {
            if evals[p].dominates(&evals[q]) {
                dominated[p].push(q);
                count[q] += 1;
            } else if evals[q].dominates(&evals[p]) {
                dominated[q].push(p);
                count[p] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&p| count[p] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &p in &current {
            for &q in &dominated[p] {
                count[q] -= 1;
                if count[q] == 0 {
                    next.push(q);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// The crowding distances of the members `front` of `evals` (in the order of `front`).
fn front_crowding(evals: &[MultiEvaluation], front: &[usize]) -> Vec<f64> {
    let objectives: Vec<&[f64]> = front
        .iter()
        .map(|&i| evals[i].objectives.as_slice())
        .collect();
    super::front::crowding_distances(&objectives)
}

/// Simulated binary crossover of `c1` and `c2` (copies of the parents on entry, the children
/// on return), bounded, as in Deb's NSGA-II C code (`realcross`): each coordinate, with
/// probability 1/2 and when the parents differ by more than 1e-14, with `y1 < y2` the parents'
/// values, `u` uniform and for each side `beta = 1 + 2 (y1 - lo) / (y2 - y1)` (resp.
/// `1 + 2 (hi - y2) / (y2 - y1)`), `alpha = 2 - beta^-(eta + 1)`,
/// `beta_q = (u alpha)^(1 / (eta + 1))` if `u <= 1 / alpha` else
/// `(1 / (2 - u alpha))^(1 / (eta + 1))`, gives `0.5 (y1 + y2 -+ beta_q (y2 - y1))`, clamped
/// to the box; a final coin swaps the two children's values.
pub(crate) fn sbx(c1: &mut [f64], c2: &mut [f64], bounds: &Bounds, eta: f64, rng: &mut SuspRng) {
    let exponent = 1.0 / (eta + 1.0);
    let spread = |beta: f64, u: f64| {
        let alpha = 2.0 - beta.powf(-(eta + 1.0));
        if u <= 1.0 / alpha {
            (u * alpha).powf(exponent)
        } else {
            (1.0 / (2.0 - u * alpha)).powf(exponent)
        }
    };
    for j in 0..c1.len() {
        if rng::unit(rng) > 0.5 {
            continue;
        }
        let (a, b) = (c1[j], c2[j]);
        if (a - b).abs() <= 1e-14 {
            continue;
        }
        let (lo, hi) = (bounds.lo[j], bounds.hi[j]);
        let (y1, y2) = if a < b { (a, b) } else { (b, a) };
        let u = rng::unit(rng);
        let low = 0.5 * (y1 + y2 - spread(1.0 + 2.0 * (y1 - lo) / (y2 - y1), u) * (y2 - y1));
        let high = 0.5 * (y1 + y2 + spread(1.0 + 2.0 * (hi - y2) / (y2 - y1), u) * (y2 - y1));
        let (low, high) = (low.clamp(lo, hi), high.clamp(lo, hi));
        if rng::unit(rng) <= 0.5 {
            c1[j] = high;
            c2[j] = low;
        } else {
            c1[j] = low;
            c2[j] = high;
        }
    }
}

/// Polynomial mutation of `x`, bounded, as in Deb's NSGA-II C code (`real_mutate_ind`): each
/// coordinate with probability `pm`, with `d1 = (x - lo) / (hi - lo)`,
/// `d2 = (hi - x) / (hi - lo)`, `u` uniform and `e = 1 / (eta + 1)`:
/// `delta = (2u + (1 - 2u) (1 - d1)^(eta + 1))^e - 1` if `u <= 1/2`, else
/// `1 - (2 (1 - u) + 2 (u - 1/2) (1 - d2)^(eta + 1))^e`; `x += delta (hi - lo)`, clamped.
pub(crate) fn polynomial_mutation(
    x: &mut [f64],
    bounds: &Bounds,
    pm: f64,
    eta: f64,
    rng: &mut SuspRng,
) {
    let exponent = 1.0 / (eta + 1.0);
    for (j, v) in x.iter_mut().enumerate() {
        if rng::unit(rng) >= pm {
            continue;
        }
        let (lo, hi) = (bounds.lo[j], bounds.hi[j]);
        let width = hi - lo;
        let u = rng::unit(rng);
        let delta = if u <= 0.5 {
            let d1 = (*v - lo) / width;
            (2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0)).powf(exponent) - 1.0
        } else {
            let d2 = (hi - *v) / width;
            1.0 - (2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0)).powf(exponent)
        };
        *v = (*v + delta * width).clamp(lo, hi);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feasible(objectives: &[f64]) -> MultiEvaluation {
        MultiEvaluation {
            objectives: objectives.to_vec(),
            violation: 0.0,
        }
    }

    #[test]
    fn the_sort_puts_feasible_fronts_before_infeasible_points_by_violation() {
        let evals = vec![
            feasible(&[2.0, 2.0]), // 0: dominated by 1
            feasible(&[1.0, 1.0]), // 1: first front
            MultiEvaluation {
                objectives: vec![0.0, 0.0],
                violation: 0.5,
            }, // 2: infeasible, behind every feasible point
            feasible(&[0.5, 3.0]), // 3: first front
            MultiEvaluation {
                objectives: vec![0.0, 0.0],
                violation: 0.1,
            }, // 4: less violation than 2
        ];
        assert_eq!(
            non_dominated_sort(&evals),
            vec![vec![1, 3], vec![0], vec![4], vec![2]]
        );
    }

    #[test]
    fn sbx_and_mutation_keep_children_in_the_box_and_leave_equal_parents_alone() {
        let bounds = Bounds::new(vec![0.0, -1.0, 5.0], vec![1.0, 1.0, 6.0]).unwrap();
        let mut rng = rng::seeded(3);
        let mut moved = 0;
        for _ in 0..200 {
            let mut a = vec![0.1, -0.9, 5.99];
            let mut b = vec![0.9, 0.9, 5.01];
            sbx(&mut a, &mut b, &bounds, 20.0, &mut rng);
            polynomial_mutation(&mut a, &bounds, 1.0, 20.0, &mut rng);
            assert!(bounds.contains(&a) && bounds.contains(&b), "{a:?} {b:?}");
            moved += usize::from(a != vec![0.1, -0.9, 5.99]);
        }
        assert!(moved > 150, "{moved}");
        // the crossover needs parents that differ
        let (mut a, mut b) = (vec![0.5; 3], vec![0.5; 3]);
        a[2] = 5.5;
        b[2] = 5.5;
        let before = (a.clone(), b.clone());
        sbx(&mut a, &mut b, &bounds, 20.0, &mut rng);
        assert_eq!((a, b), before);
    }
}
