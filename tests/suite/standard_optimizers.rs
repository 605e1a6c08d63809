//! Tests: differential evolution (jDE and DE/rand/1/bin) and IPOP-CMA-ES on published test
//! problems (10-D Sphere and Rosenbrock: evaluations to f < 1e-8; 10-D Rastrigin: IPOP's
//! success rate; CEC 2006 g06 and g08 with their constraints), against reference numbers whose
//! source is stated at each test; the budget; the same bits on 1 and 2 threads and any lane
//! width.

use std::sync::atomic::{AtomicBool, Ordering};

use super::optimizers::{G06, G06_OPTIMUM, g08, in_pool};
use susp::tune::abc::{AbcResult, AbcSettings, Neighbour};
use susp::tune::cmaes::{self, CmaesSettings};
use susp::tune::de::{self, DeSettings, DeStrategy};
use susp::tune::evaluation::Evaluation;
use susp::tune::optimizer::{self, Optimizer, SearchSettings};
use susp::tune::problem::{Bounds, Problem};

/// Sphere with its optimum moved off the centre of the box, `o_j = 1.5 - 0.3 j`.
fn sphere(x: &[f64]) -> f64 {
    x.iter()
        .enumerate()
        .map(|(j, v)| (v - (1.5 - 0.3 * j as f64)).powi(2))
        .sum()
}

/// Rosenbrock, optimum 0 at (1, ..., 1).
fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

/// Rastrigin, optimum 0 at the origin, about 10^n local minima in `[-5.12, 5.12]^n`.
fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (std::f64::consts::TAU * v).cos())
            .sum::<f64>()
}

/// A cost as a problem, evaluated in batches of `width` (the result must not depend on it).
struct Batched<F> {
    f: F,
    width: usize,
}
impl<F: Fn(&[f64]) -> Evaluation + Sync> Problem for Batched<F> {
    type Output = Evaluation;

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        (self.f)(x)
    }
    fn evaluate_batch(&self, points: &[f64], out: &mut [Evaluation]) {
        assert!(out.len() <= self.width);
        let dim = points.len() / out.len();
        for (x, e) in points.chunks_exact(dim).zip(out) {
            *e = (self.f)(x);
        }
    }
    fn batch_width(&self) -> usize {
        self.width
    }
}

#[derive(Clone, Copy)]
enum Method {
    Jde,
    RandOneBin,
    Cmaes,
}

/// A run of `method` on `problem` with `evaluations` at most and `seed`; it stops at the end of
/// the first generation whose best cost is below `target`.
fn run_to<P: Problem<Output = Evaluation>>(
    method: Method,
    problem: &P,
    bounds: &Bounds,
    evaluations: usize,
    population: Option<usize>,
    seed: u64,
    target: f64,
) -> AbcResult {
    let stop = AtomicBool::new(false);
    let mut on_cycle = |r: &susp::tune::abc::CycleRecord| {
        if r.best_violation == 0.0 && r.best_cost < target {
            stop.store(true, Ordering::Relaxed);
        }
    };
    let de = |strategy| DeSettings {
        population,
        evaluations,
        strategy,
        seed,
    };
    match method {
        Method::Jde => de::minimize(problem, bounds, &de(DeStrategy::Jde), &stop, &mut on_cycle),
        Method::RandOneBin => de::minimize(
            problem,
            bounds,
            &de(DeStrategy::RandOneBin { f: 0.5, cr: 0.9 }),
            &stop,
            &mut on_cycle,
        ),
        Method::Cmaes => {
            return cmaes::minimize(
                problem,
                bounds,
                &CmaesSettings {
                    population,
                    evaluations,
                    seed,
                },
                &stop,
                &mut on_cycle,
            )
            .unwrap();
        }
    }
    .unwrap()
}

/// Evaluations to f < 1e-8 of `seeds` runs (`None`: not reached within the budget), sorted.
fn evaluations_to_1e_8(
    method: Method,
    f: fn(&[f64]) -> f64,
    half_width: f64,
    budget: usize,
    population: Option<usize>,
    seeds: std::ops::Range<u64>,
) -> Vec<Option<usize>> {
    let bounds = Bounds::new(vec![-half_width; 10], vec![half_width; 10]).unwrap();
    let problem = Batched {
        f: |x: &[f64]| Evaluation::from_cost(f(x)),
        width: 1,
    };
    let mut out: Vec<Option<usize>> = seeds
        .map(|seed| {
            let r = run_to(method, &problem, &bounds, budget, population, seed, 1e-8);
            (r.best_cost < 1e-8).then(|| {
                r.history
                    .iter()
                    .find(|h| h.best_cost < 1e-8)
                    .unwrap()
                    .evaluations
            })
        })
        .collect();
    out.sort_by_key(|n| n.unwrap_or(usize::MAX));
    out
}

fn median(runs: &[Option<usize>]) -> usize {
    runs[runs.len() / 2].expect("the median run reached the target")
}

/// IPOP-CMA-ES on 10-D Sphere (`[-5, 5]^10`, optimum off centre): evaluations to f < 1e-8.
/// Reference: Hansen's own implementation, pycma 4.6.0 (`cma.fmin`, x0 uniform in the box,
/// sigma0 = 0.3 of the width, `CMA_active=False` as our update has positive weights only),
/// seeds 0..11: median 1551, range 1491-1881 (measured for this test, script in
/// docs/tuning.md). Ours, seeds 0..11: median 1530, range 1450-1930. Tolerance: our median
/// within 20 % of pycma's, every run below 1.5 x its median.
#[test]
fn cmaes_solves_10d_sphere_as_fast_as_pycma() {
    let runs = evaluations_to_1e_8(Method::Cmaes, sphere, 5.0, 20_000, None, 0..11);
    let reference = 1551.0;
    let m = median(&runs) as f64;
    assert!((m - reference).abs() < 0.2 * reference, "{runs:?}");
    assert!(
        runs.iter()
            .all(|n| n.is_some_and(|n| (n as f64) < 1.5 * reference)),
        "{runs:?}"
    );
}

/// IPOP-CMA-ES on 10-D Rosenbrock (`[-5, 5]^10`): evaluations to f < 1e-8. Reference: pycma
/// 4.6.0 as above, seeds 0..11: median 6091, range 5381-6901, no restart needed. Ours, seeds
/// 0..11: median 7230; 8 runs 6060-7950 and 3 that
/// first end in Rosenbrock's local minimum near (-1, 1, ..., 1) and restart (17170-30550).
/// Tolerance: our median within 30 % of pycma's; every run within the budget (60 000).
#[test]
fn cmaes_solves_10d_rosenbrock_about_as_fast_as_pycma() {
    let runs = evaluations_to_1e_8(Method::Cmaes, rosenbrock, 5.0, 60_000, None, 0..11);
    let reference = 6091.0;
    let m = median(&runs) as f64;
    assert!(m < 1.3 * reference && m > 0.7 * reference, "{runs:?}");
    assert!(runs.iter().all(Option::is_some), "{runs:?}");
}

/// IPOP-CMA-ES on 10-D Rastrigin (`[-5.12, 5.12]^10`) at the CEC 2005 budget of 10^4 n =
/// 100 000 evaluations: success = f < 1e-8. Reference: pycma 4.6.0 with IPOP
/// (`restarts=9, incpopsize=2`, active CMA as by default; the IPOP scheme of Auger & Hansen
/// 2005), 20 seeds: 14 successes (0.70). Ours, seeds 0..20: 10 successes (0.50).
/// Tolerance: at least 8 of 20 (the binomial standard deviation at 0.5 is 2.2 runs).
#[test]
fn ipop_cmaes_solves_10d_rastrigin_in_half_the_runs() {
    let runs = evaluations_to_1e_8(Method::Cmaes, rastrigin, 5.12, 100_000, None, 0..20);
    let successes = runs.iter().filter(|n| n.is_some()).count();
    assert!(successes >= 8, "{successes} of 20: {runs:?}");
}

/// DE on 10-D Sphere: evaluations to f < 1e-8 with NP = 100 (10 x dimension), DE/rand/1/bin at
/// F = 0.5, CR = 0.9 (Storn & Price 1997) and jDE (Brest et al. 2006). Reference: SciPy 1.17.1's
/// `differential_evolution(strategy="rand1bin", popsize=10, mutation=0.5, recombination=0.9,
/// updating="deferred", init="random", polish=False)`, the same synchronous DE/rand/1/bin,
/// seeds 0..11: median 23 200 (22 500-23 800). Ours, seeds 0..11: rand/1/bin median 23 000
/// (21 700-24 100), jDE median 19 600 (18 700-20 300). Tolerance: rand/1/bin's median within
/// 15 % of SciPy's; jDE no slower than rand/1/bin.
#[test]
fn de_solves_10d_sphere_as_scipy_does() {
    let r1b = evaluations_to_1e_8(Method::RandOneBin, sphere, 5.0, 40_000, Some(100), 0..11);
    let jde = evaluations_to_1e_8(Method::Jde, sphere, 5.0, 40_000, Some(100), 0..11);
    let reference = 23_200.0;
    let m = median(&r1b) as f64;
    assert!((m - reference).abs() < 0.15 * reference, "{r1b:?}");
    assert!(median(&jde) <= median(&r1b), "{jde:?} vs {r1b:?}");
}

/// DE on 10-D Rosenbrock, as above. Reference: SciPy as above, seeds 0..11: median 82 600
/// (73 400-99 800). Ours: rand/1/bin median 81 100 (71 700-91 900), jDE median 115 500
/// (112 400-131 000). Tolerance: rand/1/bin's median within 20 % of SciPy's; jDE reaches 1e-8 in
/// every run within 150 000.
#[test]
fn de_solves_10d_rosenbrock_as_scipy_does() {
    let r1b = evaluations_to_1e_8(
        Method::RandOneBin,
        rosenbrock,
        5.0,
        150_000,
        Some(100),
        0..11,
    );
    let jde = evaluations_to_1e_8(Method::Jde, rosenbrock, 5.0, 150_000, Some(100), 0..11);
    let reference = 82_600.0;
    let m = median(&r1b) as f64;
    assert!((m - reference).abs() < 0.2 * reference, "{r1b:?}");
    assert!(jde.iter().all(Option::is_some), "{jde:?}");
}

fn g06_bounds() -> Bounds {
    Bounds::new(vec![13.0, 0.0], vec![100.0, 100.0]).unwrap()
}

fn g08_problem() -> Batched<fn(&[f64]) -> Evaluation> {
    Batched { f: g08, width: 1 }
}

/// g06 (CEC 2006, Liang et al. 2006; optimum -6961.81388 at (14.095, 0.84296), both constraints
/// active, a thin crescent) and g08 (optimum -0.095825 at (1.22797, 4.24537)), constraints by
/// Deb's rules, DE's population 20, CMA-ES's default, 100 000 evaluations at most (CEC 2006 allows 500 000); each
/// run stops at the first generation within the tolerance of the ABC's tests (1e-2 on g06, 1e-6
/// on g08). jDE and CMA-ES reach both; DE/rand/1/bin at F = 0.5, CR = 0.9 reaches g08 but not
/// g06 (measured: -5652, -6529, -6547 for seeds 0..3 with NP = 40 at 100 000 evaluations), one
/// reason jDE is `optimizer = "de"`.
#[test]
fn jde_and_cmaes_reach_the_g06_and_g08_optima() {
    let g06 = G06 { width: 1 };
    let g08_bounds = Bounds::new(vec![0.0; 2], vec![10.0; 2]).unwrap();
    for method in [Method::Jde, Method::Cmaes, Method::RandOneBin] {
        // NP = 20 (10 x dimension; the default 10 is too few for g06's crescent: -6947.9 for seed 0)
        let population = (!matches!(method, Method::Cmaes)).then_some(20);
        for seed in 0..3 {
            if !matches!(method, Method::RandOneBin) {
                let r = run_to(
                    method,
                    &g06,
                    &g06_bounds(),
                    100_000,
                    population,
                    seed,
                    G06_OPTIMUM + 1e-2,
                );
                assert!(
                    r.is_feasible() && (r.best_cost - G06_OPTIMUM).abs() < 1e-2,
                    "seed {seed}: {}",
                    r.best_cost
                );
                assert_eq!(g06.evaluate(&r.best_x), r.best());
            }
            let r = run_to(
                method,
                &g08_problem(),
                &g08_bounds,
                20_000,
                population,
                seed,
                f64::NEG_INFINITY,
            );
            assert!(
                r.is_feasible() && (r.best_cost + 0.095825).abs() < 1e-6,
                "seed {seed}: {}",
                r.best_cost
            );
            assert!((r.best_x[0] - 1.22797).abs() < 1e-4 && (r.best_x[1] - 4.24537).abs() < 1e-4);
        }
    }
}

/// Every optimizer through [`optimizer::minimize`], on g06 at a budget of `evaluations`, its
/// points evaluated in batches of `width` on `threads` threads.
fn search(
    optimizer: Optimizer,
    evaluations: Option<usize>,
    threads: usize,
    width: usize,
) -> AbcResult {
    let settings = SearchSettings {
        optimizer,
        abc: AbcSettings {
            colony_size: 20,
            cycles: 30,
            limit: Some(10),
            seed: 11,
        },
        neighbour: Neighbour::ModificationRate(0.8),
        evaluations,
        population: None,
    };
    in_pool(threads, || {
        optimizer::minimize(
            &G06 { width },
            &g06_bounds(),
            &settings,
            &AtomicBool::new(false),
            &mut |_| {},
        )
        .unwrap()
    })
}

/// The same bits on 1 and 2 threads and any lane width, for every optimizer; the CMA-ES run is
/// long enough to restart (IPOP) and every run sees infeasible points.
#[test]
fn every_optimizer_gives_the_same_bits_on_any_threads_and_lane_width() {
    for optimizer in [Optimizer::Abc, Optimizer::De, Optimizer::Cmaes] {
        let reference = search(optimizer, Some(3_000), 1, 1);
        for (threads, width) in [(2, 1), (1, 4), (2, 7), (2, 16)] {
            assert_eq!(
                search(optimizer, Some(3_000), threads, width),
                reference,
                "{optimizer:?}: {threads} threads, width {width}"
            );
        }
        assert!(reference.history.iter().any(|h| h.feasible_fraction < 1.0));
        assert!(reference.is_feasible());
    }
    // IPOP restarted: a generation of more than the first 6 offspring
    let r = search(Optimizer::Cmaes, Some(3_000), 2, 3);
    let largest = r
        .history
        .windows(2)
        .map(|w| w[1].evaluations - w[0].evaluations)
        .max();
    assert!(largest.unwrap() > 6, "{largest:?}");
}

/// `evaluations = N` ends every optimizer after exactly N evaluations, the last generation or
/// phase cut short; without it the ABC runs its cycles as before, DE and CMA-ES the ABC's
/// `colony / 2 + cycles x colony`.
#[test]
fn the_budget_ends_every_optimizer_after_exactly_n_evaluations() {
    for optimizer in [Optimizer::Abc, Optimizer::De, Optimizer::Cmaes] {
        for n in [25, 333, 1_001] {
            let r = search(optimizer, Some(n), 1, 1);
            assert_eq!(r.evaluations, n, "{optimizer:?}");
            assert_eq!(r.history.last().unwrap().evaluations, n, "{optimizer:?}");
            assert!(!r.interrupted);
            assert!(
                r.history
                    .windows(2)
                    .all(|w| w[1].best_cost <= w[0].best_cost || w[0].best_violation > 0.0)
            );
        }
    }
    // the ABC without a budget: 30 cycles of 20 bees after 10 sources, plus its scouts
    let r = search(Optimizer::Abc, None, 1, 1);
    assert_eq!(r.history.len(), 31);
    assert!(
        r.evaluations >= 610 && r.evaluations <= 640,
        "{}",
        r.evaluations
    );
    for optimizer in [Optimizer::De, Optimizer::Cmaes] {
        assert_eq!(search(optimizer, None, 1, 1).evaluations, 10 + 30 * 20);
    }
    // a budget below the first population is refused, naming both
    let e = optimizer::minimize(
        &G06 { width: 1 },
        &g06_bounds(),
        &SearchSettings {
            optimizer: Optimizer::De,
            abc: AbcSettings::default(),
            neighbour: Neighbour::OneDimension,
            evaluations: Some(5),
            population: None,
        },
        &AtomicBool::new(false),
        &mut |_| {},
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("evaluations = 5") && e.to_string().contains("population (10)"),
        "{e}"
    );
}

/// The stop flag ends DE and CMA-ES after the current generation, the best so far kept.
#[test]
fn the_stop_flag_ends_de_and_cmaes_after_the_generation() {
    for optimizer in [Optimizer::De, Optimizer::Cmaes] {
        let stop = AtomicBool::new(false);
        let mut seen = 0;
        let settings = SearchSettings {
            optimizer,
            abc: AbcSettings::default(),
            neighbour: Neighbour::OneDimension,
            evaluations: Some(10_000),
            population: None,
        };
        let r = optimizer::minimize(
            &G06 { width: 1 },
            &g06_bounds(),
            &settings,
            &stop,
            &mut |_| {
                seen += 1;
                if seen == 3 {
                    stop.store(true, Ordering::Relaxed);
                }
            },
        )
        .unwrap();
        assert!(r.interrupted && r.history.len() == 3, "{optimizer:?}");
        assert!(r.evaluations < 10_000);
        assert_eq!(G06 { width: 1 }.evaluate(&r.best_x), r.best());
    }
}
