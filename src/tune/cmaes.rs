//! CMA-ES with restarts of growing population (IPOP): constrained, parallel and
//! bit-reproducible, at a budget of evaluations.
//!
//! **Algorithm.** The (mu/mu_w, lambda)-CMA-ES as in Hansen (2016), "The CMA Evolution Strategy:
//! A Tutorial", arXiv:1604.00772: the algorithm summary of its Appendix A and the default
//! parameters of its Table 1 (positive weights only), each equation written out below where it
//! is used; with the IPOP restarts of Auger & Hansen
//! (2005), "A Restart CMA Evolution Strategy With Increasing Population Size", IEEE CEC 2005,
//! pp. 1769-1776: each restart doubles `lambda`, starting from `4 + floor(3 ln n)`. A restart
//! happens when one of their stopping criteria holds (sec. 2 of the paper, and Hansen 2009,
//! "Benchmarking a BI-population CMA-ES on the BBOB-2009 function testbed"): TolFun (the best
//! values of the last `10 + ceil(30 n / lambda)` generations and the current ones within
//! 1e-12), TolX (every `sigma sqrt(C_jj)` and `sigma p_c,j` below 1e-12 sigma0), NoEffectAxis,
//! NoEffectCoord, ConditionCov (> 1e14), and a flat generation (the best and the
//! `ceil(0.1 + lambda / 4)`-th equal), or a step size or covariance that is no longer finite.
//!
//! **Search space.** The strategy runs on normalized coordinates `y` (0 at `lo`, 1 at `hi`; the
//! problem's coordinates, so a log-scaled gain is searched in log10 as by the ABC). The point
//! evaluated is `lo + (hi - lo) r(y)`, with `r` the periodic reflection into `[0, 1]`
//! (`r(y) = y` inside, mirrored at each bound), the genotype-phenotype view of pycma's
//! `BoundTransform` (without its quadratic smoothing near the bounds): the update uses the
//! unrepaired samples, so the distribution is not biased by the repair. Each restart draws its
//! mean uniformly in the box and starts at `sigma0 = 0.3` (of the box width) and `C = I`.
//!
//! **Constraints** by Deb's rules: the `lambda` offspring are ranked by
//! [`Evaluation::is_better_than`] (feasible by cost before infeasible by violation; ties keep
//! the sampling order), and CMA-ES uses only the ranks.
//!
//! **Reproducibility**, as the ABC's rules ([`super::abc`]): each generation draws its
//! `lambda x n` standard normals serially from one seeded [`SuspRng`] ([`rng::standard_normal`],
//! offspring by offspring), evaluates the offspring in parallel through [`evaluate_points`], and
//! updates serially; the eigen-decomposition of `C` is nalgebra's serial
//! `SymmetricEigen`. The bits do not depend on the thread count or the lane width.
//!
//! **Budget.** The run ends after [`CmaesSettings::evaluations`]: the generation that reaches
//! it evaluates only its first offspring and makes no update.

use std::sync::atomic::AtomicBool;

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::abc::{AbcResult, CycleRecord};
use super::de::population_record;
use super::driver::{Cycles, run_cycles};
use super::evaluation::Evaluation;
use super::problem::{Bounds, BoundsError, Problem, evaluate_points};
use crate::rng::{self, SuspRng};

/// Initial step size of every restart, as a fraction of the box width.
pub const SIGMA0: f64 = 0.3;

/// Settings of a CMA-ES run.
#[derive(Debug, Clone, PartialEq)]
pub struct CmaesSettings {
    /// Offspring of the first run, >= 2; `None`: Hansen's default `4 + floor(3 ln n)`. Each
    /// IPOP restart doubles it.
    pub population: Option<usize>,
    /// Evaluations of the run, >= 1.
    pub evaluations: usize,
    /// Seed of the random number generator (default 1).
    pub seed: u64,
}

impl Default for CmaesSettings {
    fn default() -> Self {
        Self {
            population: None,
            evaluations: 2050,
            seed: 1,
        }
    }
}

impl CmaesSettings {
    /// The first run's `lambda` for dimension `n`.
    pub fn population_for(&self, n: usize) -> usize {
        self.population
            .unwrap_or(4 + (3.0 * (n as f64).ln()).floor() as usize)
    }
}

/// Invalid CMA-ES settings or bounds; each message names the parameter, its value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CmaesError {
    /// Fewer than 2 offspring.
    #[error("population = {0} is too small for CMA-ES: it must be >= 2 (mu = lambda / 2 parents)")]
    Population(usize),
    /// No evaluation.
    #[error("evaluations = 0 is invalid: it must be >= 1")]
    Evaluations,
    /// Invalid bounds.
    #[error("{0}")]
    Bounds(#[from] BoundsError),
}

/// Minimizes `problem` over `bounds` by IPOP-CMA-ES (see the module documentation). The result
/// has the ABC's form: one [`CycleRecord`] per generation over all restarts (0: the first one;
/// `mean_cost` and `feasible_fraction` over the generation's offspring). Runs on the rayon pool
/// it is called in; `stop` ends it after the current generation.
pub fn minimize<P: Problem<Output = Evaluation> + ?Sized>(
    problem: &P,
    bounds: &Bounds,
    settings: &CmaesSettings,
    stop: &AtomicBool,
    on_cycle: &mut dyn FnMut(&CycleRecord),
) -> Result<AbcResult, CmaesError> {
    bounds.validate()?;
    let n = bounds.dimension();
    let lambda = settings.population_for(n);
    if lambda < 2 {
        return Err(CmaesError::Population(lambda));
    }
    if settings.evaluations == 0 {
        return Err(CmaesError::Evaluations);
    }
    let mut rng = rng::seeded(settings.seed);
    let state = Strategy::new(n, lambda, &mut rng);
    let mut run = CmaesRun {
        problem,
        bounds,
        budget: settings.evaluations,
        rng,
        state,
        restarts: 0,
        best_x: bounds.lo.clone(),
        best: Evaluation::DIVERGED,
        evaluations: 0,
        last: Vec::new(),
    };
    // the first generation is the initial state (cycle 0), as the ABC's first food sources
    run.generation();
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

/// The periodic reflection of `y` into `[0, 1]`.
fn reflect(y: f64) -> f64 {
    let t = y.rem_euclid(2.0);
    if t > 1.0 { 2.0 - t } else { t }
}

/// One CMA-ES run (between restarts): its constants (Hansen 2016, Table 1) and its state.
struct Strategy {
    n: usize,
    lambda: usize,
    /// Recombination weights of the `mu` best, positive, summing to 1.
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    /// E||N(0, I)||.
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    c: DMatrix<f64>,
    /// Eigenvectors of `C` (columns) and the square roots of its eigenvalues.
    b: DMatrix<f64>,
    d: DVector<f64>,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    generation: usize,
    /// Best value of each generation (the feasible ones: cost; TolFun's history).
    best_values: Vec<f64>,
}

impl Strategy {
    /// A fresh run of `lambda` offspring around a mean drawn uniformly in the unit box.
    fn new(n: usize, lambda: usize, rng: &mut SuspRng) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        // Table 1: w'_i = ln((lambda + 1) / 2) - ln i, i = 1..mu, normalized
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        // Table 1's learning rates and damping
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let mean = DVector::from_iterator(n, (0..n).map(|_| rng::unit(rng)));
        Self {
            n,
            lambda,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            mean,
            sigma: SIGMA0,
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            generation: 0,
            best_values: Vec::new(),
        }
    }

    /// The `lambda` steps `y_k = B D z_k` (sampling), `z_k` standard normal, drawn serially.
    fn sample(&self, rng: &mut SuspRng) -> Vec<DVector<f64>> {
        (0..self.lambda)
            .map(|_| {
                let z =
                    DVector::from_iterator(self.n, (0..self.n).map(|_| rng::standard_normal(rng)));
                &self.b * self.d.component_mul(&z)
            })
            .collect()
    }

    /// The update (recombination, step-size control, covariance adaptation) from the steps ranked best first (`order`), then the
    /// eigen-decomposition; whether the run must restart (a stopping criterion).
    fn update(&mut self, steps: &[DVector<f64>], order: &[usize], evals: &[Evaluation]) -> bool {
        let n = self.n as f64;
        // recombination: <y>_w = sum w_i y_i:lambda; m += sigma <y>_w (c_m = 1)
        let mut y_w = DVector::zeros(self.n);
        for (w, &k) in self.weights.iter().zip(order) {
            y_w.axpy(*w, &steps[k], 1.0);
        }
        self.mean.axpy(self.sigma, &y_w, 1.0);
        // p_sigma = (1 - c_s) p_sigma + sqrt(c_s (2 - c_s) mu_eff) C^(-1/2) <y>_w, C^(-1/2) = B D^-1 B^T
        let c_inv_sqrt_y = &self.b * (self.b.transpose() * &y_w).component_div(&self.d);
        let cs = self.c_sigma;
        self.p_sigma =
            &self.p_sigma * (1.0 - cs) + c_inv_sqrt_y * (cs * (2.0 - cs) * self.mu_eff).sqrt();
        let g = (self.generation + 1) as f64;
        let ps_norm = self.p_sigma.norm();
        // h_sigma: ||p_sigma|| / sqrt(1 - (1 - c_s)^(2 (g + 1))) < (1.4 + 2 / (n + 1)) E||N(0, I)||
        let h_sigma = ps_norm / (1.0 - (1.0 - cs).powf(2.0 * g)).sqrt()
            < (1.4 + 2.0 / (n + 1.0)) * self.chi_n;
        let cc = self.c_c;
        // p_c = (1 - c_c) p_c + h_sigma sqrt(c_c (2 - c_c) mu_eff) <y>_w
        self.p_c *= 1.0 - cc;
        if h_sigma {
            self.p_c
                .axpy((cc * (2.0 - cc) * self.mu_eff).sqrt(), &y_w, 1.0);
        }
        // positive weights: C = (1 + c1 delta - c1 - cmu) C + c1 p_c p_c^T + cmu sum
        let delta = if h_sigma { 0.0 } else { cc * (2.0 - cc) };
        let mut c = &self.c * (1.0 + self.c_1 * delta - self.c_1 - self.c_mu);
        c.ger(self.c_1, &self.p_c, &self.p_c, 1.0);
        for (w, &k) in self.weights.iter().zip(order) {
            c.ger(self.c_mu * w, &steps[k], &steps[k], 1.0);
        }
        // symmetric by construction; average away the rounding
        self.c = (&c + c.transpose()) * 0.5;
        // sigma *= exp((c_s / d_s) (||p_sigma|| / E||N(0, I)|| - 1))
        self.sigma *= ((cs / self.d_sigma) * (ps_norm / self.chi_n - 1.0)).exp();
        self.generation += 1;

        let eig = SymmetricEigen::new(self.c.clone());
        let min = eig.eigenvalues.min();
        let max = eig.eigenvalues.max();
        if !(min > 0.0 && max.is_finite() && self.sigma.is_finite() && self.sigma > 0.0) {
            return true;
        }
        self.b = eig.eigenvectors;
        self.d = eig.eigenvalues.map(f64::sqrt);

        // stopping criteria (Auger & Hansen 2005, sec. 2)
        let best = evals[order[0]];
        if best.is_feasible() {
            self.best_values.push(best.cost);
        } else {
            self.best_values.clear();
        }
        let window = 10 + (30.0 * n / self.lambda as f64).ceil() as usize;
        if self.best_values.len() >= window {
            let recent = &self.best_values[self.best_values.len() - window..];
            let feasible = order.iter().map(|&k| evals[k]).filter(|e| e.is_feasible());
            let (lo, hi) = recent
                .iter()
                .copied()
                .chain(feasible.map(|e| e.cost))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            if hi - lo < 1e-12 {
                return true; // TolFun
            }
        }
        let tol_x = 1e-12 * SIGMA0;
        if (0..self.n).all(|j| {
            self.sigma * self.c[(j, j)].sqrt() < tol_x && self.sigma * self.p_c[j].abs() < tol_x
        }) {
            return true; // TolX
        }
        if max > 1e14 * min {
            return true; // ConditionCov
        }
        let axis = self.generation % self.n;
        let shift = self.b.column(axis) * (0.1 * self.sigma * self.d[axis]);
        if (0..self.n).all(|j| self.mean[j] + shift[j] == self.mean[j]) {
            return true; // NoEffectAxis
        }
        if (0..self.n)
            .any(|j| self.mean[j] + 0.2 * self.sigma * self.c[(j, j)].sqrt() == self.mean[j])
        {
            return true; // NoEffectCoord
        }
        let kth = ((0.1 + self.lambda as f64 / 4.0).ceil() as usize).min(self.lambda) - 1;
        if evals[order[0]] == evals[order[kth]] {
            return true; // flat: the best and the k-th equal
        }
        false
    }
}

/// A CMA-ES run with its restarts.
struct CmaesRun<'a, P: ?Sized> {
    problem: &'a P,
    bounds: &'a Bounds,
    budget: usize,
    rng: SuspRng,
    state: Strategy,
    restarts: usize,
    best_x: Vec<f64>,
    best: Evaluation,
    evaluations: usize,
    /// The evaluations of the last generation's offspring (for its record).
    last: Vec<Evaluation>,
}

impl<P: Problem<Output = Evaluation> + ?Sized> CmaesRun<'_, P> {
    /// The point of the box evaluated for the normalized genotype `y`.
    fn phenotype(&self, y: &DVector<f64>, out: &mut Vec<f64>) {
        for (j, &v) in y.iter().enumerate() {
            let (lo, hi) = (self.bounds.lo[j], self.bounds.hi[j]);
            out.push((lo + (hi - lo) * reflect(v)).clamp(lo, hi));
        }
    }

    fn generation(&mut self) {
        let n = self.state.n;
        let steps = self.state.sample(&mut self.rng);
        let mut points = Vec::with_capacity(steps.len() * n);
        for y in &steps {
            let genotype = &self.state.mean + y * self.state.sigma;
            self.phenotype(&genotype, &mut points);
        }
        let affordable = steps
            .len()
            .min(self.budget.saturating_sub(self.evaluations));
        points.truncate(affordable * n);
        let evals = evaluate_points(self.problem, &points, n);
        for (x, &e) in points.chunks_exact(n).zip(&evals) {
            self.evaluations += 1;
            if e.is_better_than(&self.best) {
                self.best = e;
                self.best_x.copy_from_slice(x);
            }
        }
        let complete = evals.len() == steps.len();
        self.last = evals;
        if !complete {
            return; // the budget is spent: no update
        }
        // rank by Deb's rules; a stable sort keeps the sampling order among equals
        let mut order: Vec<usize> = (0..steps.len()).collect();
        order.sort_by(|&a, &b| {
            let (ea, eb) = (&self.last[a], &self.last[b]);
            if ea.is_better_than(eb) {
                std::cmp::Ordering::Less
            } else if eb.is_better_than(ea) {
                std::cmp::Ordering::Greater
            } else {
                std::cmp::Ordering::Equal
            }
        });
        if self.state.update(&steps, &order, &self.last) {
            // IPOP: double the population (Auger & Hansen 2005)
            self.restarts += 1;
            let lambda = 2 * self.state.lambda;
            self.state = Strategy::new(n, lambda, &mut self.rng);
        }
    }
}

impl<P: Problem<Output = Evaluation> + ?Sized> Cycles for CmaesRun<'_, P> {
    type Record = CycleRecord;

    /// One generation (and, if it ends a run, the restart).
    const PHASES: usize = 1;

    fn run_phase(&mut self, _phase: usize) {
        self.generation();
    }

    fn record(&self, cycle: usize) -> CycleRecord {
        population_record(cycle, self.evaluations, self.best, &self.last)
    }

    fn exhausted(&self) -> bool {
        self.evaluations >= self.budget
    }
}
