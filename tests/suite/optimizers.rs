//! Tests: the generic optimizers on published problems: constrained ABC (Karaboga & Akay
//! 2011's g06 and g08, CEC 2006 definitions), log-scaled search spaces, and the MOABC on
//! ZDT1/ZDT2 (Zitzler, Deb & Thiele 2000) with exact hypervolumes.

use std::sync::atomic::AtomicBool;

use susp::tune::abc::{self, AbcResult, AbcSettings, Neighbour, minimize_with};
use susp::tune::evaluation::{Evaluation, MultiEvaluation, pareto_dominates};
use susp::tune::hypervolume::hypervolume;
use susp::tune::moabc::{self, MoabcResult, MoabcSettings};
use susp::tune::problem::{Bounds, Problem};
use susp::tune::space::{Mapped, Param, SearchSpace};

/// g06: min (x1 - 10)^3 + (x2 - 20)^3, g1 = 100 - (x1 - 5)^2 - (x2 - 5)^2 <= 0,
/// g2 = (x1 - 6)^2 + (x2 - 5)^2 - 82.81 <= 0, 13 <= x1 <= 100, 0 <= x2 <= 100;
/// optimum -6961.81388 at (14.095, 0.84296), in a thin crescent.
pub(crate) struct G06 {
    /// Lanes per batch, to check that batching changes nothing.
    pub(crate) width: usize,
}
pub(crate) const G06_OPTIMUM: f64 = -6961.81388;

impl Problem for G06 {
    type Output = Evaluation;

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let cost = (x[0] - 10.0).powi(3) + (x[1] - 20.0).powi(3);
        let g1 = 100.0 - (x[0] - 5.0).powi(2) - (x[1] - 5.0).powi(2);
        let g2 = (x[0] - 6.0).powi(2) + (x[1] - 5.0).powi(2) - 82.81;
        Evaluation {
            cost,
            violation: g1.max(0.0) + g2.max(0.0),
        }
    }
    fn evaluate_batch(&self, points: &[f64], out: &mut [Evaluation]) {
        assert!(out.len() <= self.width && points.len() == 2 * out.len());
        for (x, e) in points.chunks_exact(2).zip(out) {
            *e = self.evaluate(x);
        }
    }
    fn batch_width(&self) -> usize {
        self.width
    }
}

/// g08: min -sin^3(2 pi x1) sin(2 pi x2) / (x1^3 (x1 + x2)), g1 = x1^2 - x2 + 1 <= 0,
/// g2 = 1 - x1 + (x2 - 4)^2 <= 0, 0 <= x <= 10; optimum -0.095825 at (1.22797, 4.24537).
pub(crate) fn g08(x: &[f64]) -> Evaluation {
    use std::f64::consts::TAU;
    let cost = -((TAU * x[0]).sin().powi(3) * (TAU * x[1]).sin()) / (x[0].powi(3) * (x[0] + x[1]));
    let g1 = x[0] * x[0] - x[1] + 1.0;
    let g2 = 1.0 - x[0] + (x[1] - 4.0).powi(2);
    Evaluation {
        cost,
        violation: g1.max(0.0) + g2.max(0.0),
    }
}
struct G08;
impl Problem for G08 {
    type Output = Evaluation;

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        g08(x)
    }
}

fn run<P: Problem<Output = Evaluation>>(
    problem: &P,
    bounds: &Bounds,
    s: &AbcSettings,
    n: Neighbour,
) -> AbcResult {
    minimize_with(problem, bounds, s, n, &AtomicBool::new(false), &mut |_| {}).unwrap()
}

/// Karaboga & Akay's colony (40 bees) and modification rate (0.8); limit 200 (the default
/// FS x D = 40 abandons sources of the crescent too early: about -6935 on 240 000
/// evaluations); 2 500 cycles = 100 000 evaluations, under their 240 000.
fn g06_settings(seed: u64) -> AbcSettings {
    AbcSettings {
        colony_size: 40,
        cycles: 2_500,
        limit: Some(200),
        seed,
    }
}

#[test]
fn constrained_abc_reaches_the_g06_optimum() {
    let bounds = Bounds::new(vec![13.0, 0.0], vec![100.0, 100.0]).unwrap();
    for seed in 0..3 {
        let r = run(
            &G06 { width: 1 },
            &bounds,
            &g06_settings(seed),
            Neighbour::ModificationRate(0.8),
        );
        assert!(
            r.is_feasible(),
            "seed {seed}: violation {}",
            r.best_violation
        );
        // 1e-2 of 6961.8 is 1.4e-6 relative; seeds 0..6 land within 1e-3
        assert!(
            (r.best_cost - G06_OPTIMUM).abs() < 1e-2,
            "seed {seed}: {}",
            r.best_cost
        );
        assert_eq!(G06 { width: 1 }.evaluate(&r.best_x), r.best());
        assert!(r.history.last().unwrap().feasible_fraction > 0.5);
        assert_eq!(r.history[r.history.len() - 1].best_violation, 0.0);
    }
}

#[test]
fn constrained_abc_reaches_the_g08_optimum() {
    let bounds = Bounds::new(vec![0.0; 2], vec![10.0; 2]).unwrap();
    let s = AbcSettings {
        colony_size: 40,
        cycles: 1_000,
        limit: None,
        seed: 0,
    };
    for seed in 0..3 {
        let s = AbcSettings { seed, ..s.clone() };
        let r = run(&G08, &bounds, &s, Neighbour::ModificationRate(0.8));
        assert!(r.is_feasible());
        // published -0.095825 to 6 digits; the exact optimum is -0.0958250414
        assert!(
            (r.best_cost + 0.095825).abs() < 1e-6,
            "seed {seed}: {}",
            r.best_cost
        );
        assert!((r.best_x[0] - 1.22797).abs() < 1e-4 && (r.best_x[1] - 4.24537).abs() < 1e-4);
    }
}

#[test]
fn no_feasible_point_gives_the_least_violating_one_marked_infeasible() {
    // violation 1 + (x0 - 0.3)^2 > 0 everywhere; the cost prefers x0 = -4 but must not matter
    let p = |x: &[f64]| Evaluation {
        cost: x[0],
        violation: 1.0 + (x[0] - 0.3).powi(2),
    };
    struct P<F>(F);
    impl<F: Fn(&[f64]) -> Evaluation + Sync> Problem for P<F> {
        type Output = Evaluation;

        fn evaluate(&self, x: &[f64]) -> Evaluation {
            (self.0)(x)
        }
    }
    let bounds = Bounds::new(vec![-5.0; 2], vec![5.0; 2]).unwrap();
    let s = AbcSettings {
        colony_size: 20,
        cycles: 100,
        limit: None,
        seed: 1,
    };
    let r = run(&P(p), &bounds, &s, Neighbour::OneDimension);
    assert!(!r.is_feasible());
    assert!(
        r.best_violation >= 1.0 && r.best_violation < 1.0 + 1e-6,
        "{}",
        r.best_violation
    );
    assert!((r.best_x[0] - 0.3).abs() < 1e-3, "{:?}", r.best_x);
    assert_eq!(r.best(), p(&r.best_x));
    assert!(r.history.iter().all(|h| h.feasible_fraction == 0.0));
    assert!(r.history.iter().all(|h| h.mean_cost == f64::INFINITY));
    assert!(r.history.iter().all(|h| h.best_violation >= 1.0));
}

pub(crate) fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn constrained_abc_gives_the_same_bits_for_any_threads_and_batch_width() {
    let bounds = Bounds::new(vec![13.0, 0.0], vec![100.0, 100.0]).unwrap();
    let s = AbcSettings {
        cycles: 200,
        ..g06_settings(3)
    };
    let go = |threads, width| {
        in_pool(threads, || {
            run(
                &G06 { width },
                &bounds,
                &s,
                Neighbour::ModificationRate(0.8),
            )
        })
    };
    let reference = go(1, 1);
    for (threads, width) in [(2, 1), (1, 4), (2, 7)] {
        assert_eq!(
            go(threads, width),
            reference,
            "{threads} threads, width {width}"
        );
    }
    assert!(reference.history.iter().any(|h| h.feasible_fraction < 1.0));
}

#[test]
fn log_scale_finds_an_optimum_at_1e_3_that_the_linear_box_misses() {
    // the ratio error |ln(x / 1e-3)| of two gains: optimum 0 at (1e-3, 1e-3) in
    // [1e-5, 1e2]^2; 0.01 is 1% off, ln(100) = 4.6 the lower wall
    let cost = |x: &[f64]| x.iter().map(|v| (v / 1e-3).ln().abs()).sum::<f64>();
    let s = AbcSettings {
        colony_size: 20,
        cycles: 30, // 10 + 30 x 20 = 610 evaluations and the scouts
        limit: None,
        seed: 4,
    };
    let log = SearchSpace::new(vec![Param::log(1e-5, 1e2); 2]).unwrap();
    let linear = SearchSpace::new(vec![Param::linear(1e-5, 1e2); 2]).unwrap();
    let best = |space: &SearchSpace| {
        let mapped = Mapped {
            space,
            problem: &cost,
        };
        let r = run(&mapped, space.bounds(), &s, Neighbour::OneDimension);
        let x = space.to_physical(&r.best_x);
        assert_eq!(cost(&x).to_bits(), r.best_cost.to_bits());
        (x, r.best_cost)
    };
    let (x_log, f_log) = best(&log);
    let (x_lin, f_lin) = best(&linear);
    // log: both gains within 1% of 1e-3; linear: a uniform draw lands below 2e-3 with
    // probability 2e-5, so the best stays a factor of e or more away in some gain
    assert!(f_log < 0.01, "log: {x_log:?} cost {f_log}");
    assert!(f_lin > 1.0, "linear: {x_lin:?} cost {f_lin}");
}

/// ZDT1 (`concave = false`: f2 = g (1 - sqrt(f1 / g))) and ZDT2 (f2 = g (1 - (f1 / g)^2)),
/// 30 variables in [0, 1], g = 1 + 9 mean(x2..x30); fronts at g = 1. An optional constraint
/// `x1 >= min_x1` exercises the infeasible path.
pub(crate) struct Zdt {
    pub(crate) zdt2: bool,
    pub(crate) min_x1: f64,
}
impl Problem for Zdt {
    type Output = MultiEvaluation;

    fn objective_count(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64]) -> MultiEvaluation {
        let f1 = x[0];
        let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
        let h = if self.zdt2 {
            1.0 - (f1 / g).powi(2)
        } else {
            1.0 - (f1 / g).sqrt()
        };
        MultiEvaluation {
            objectives: vec![f1, g * h],
            violation: (self.min_x1 - x[0]).max(0.0),
        }
    }
}

/// Exact hypervolumes of the true fronts w.r.t. (1.1, 1.1): 1.21 - integral of f2 over [0, 1].
pub(crate) const ZDT1_HV: f64 = 1.21 - 1.0 / 3.0;
pub(crate) const ZDT2_HV: f64 = 1.21 - 2.0 / 3.0;

fn zdt_settings(seed: u64) -> MoabcSettings {
    MoabcSettings {
        colony_size: 100,
        cycles: 249, // 50 + 249 x 100 = 24 950 evaluations and the scouts (<= 25 000 checked)
        neighbour: Neighbour::ModificationRate(0.3),
        seed,
        ..MoabcSettings::with_reference(vec![1.1, 1.1])
    }
}

pub(crate) fn zdt_bounds() -> Bounds {
    Bounds::new(vec![0.0; 30], vec![1.0; 30]).unwrap()
}

fn pareto(p: &Zdt, s: &MoabcSettings) -> MoabcResult {
    moabc::pareto(p, &zdt_bounds(), s, &AtomicBool::new(false), &mut |_| {}).unwrap()
}

/// The hypervolume of the non-dominated points among `n` uniform random points.
fn random_search_hypervolume(p: &Zdt, n: usize) -> f64 {
    let mut rng = susp::rng::seeded(99);
    let front: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            let x: Vec<f64> = (0..30).map(|_| susp::rng::unit(&mut rng)).collect();
            p.evaluate(&x).objectives
        })
        .collect();
    hypervolume(&front, &[1.1, 1.1]).unwrap()
}

fn check_archive(p: &Zdt, r: &MoabcResult, s: &MoabcSettings) {
    assert!(!r.archive.is_empty() && r.archive.len() <= s.archive_size);
    assert!(r.least_violating.is_none());
    for (i, a) in r.archive.iter().enumerate() {
        let e = p.evaluate(&a.x);
        assert!(e.is_feasible(), "archive point {i} infeasible");
        assert_eq!(
            e.objectives, a.objectives,
            "archive point {i} is its evaluation"
        );
        assert!(zdt_bounds().contains(&a.x));
        for (k, b) in r.archive.iter().enumerate() {
            assert!(
                !pareto_dominates(&b.objectives, &a.objectives),
                "point {k} dominates point {i}"
            );
        }
    }
}

fn zdt_case(zdt2: bool, truth: f64) {
    let p = Zdt { zdt2, min_x1: 0.0 };
    let s = zdt_settings(0);
    let r = pareto(&p, &s);
    assert!(r.evaluations <= 25_000, "{}", r.evaluations);
    check_archive(&p, &r, &s);
    let last = r.history.last().unwrap();
    let objectives: Vec<&[f64]> = r.archive.iter().map(|a| a.objectives.as_slice()).collect();
    assert_eq!(
        last.hypervolume,
        hypervolume(&objectives, &[1.1, 1.1]).unwrap()
    );
    // measured: 0.991 (ZDT1) and 0.985 (ZDT2) on seeds 0..3
    assert!(
        last.hypervolume >= 0.95 * truth,
        "{} of {truth}",
        last.hypervolume
    );
    // random search with as many evaluations stays far from the front (g about 5): an
    // archive that lost its points or kept dominated ones would not make the 0.95
    let random = random_search_hypervolume(&p, r.evaluations);
    assert!(random < 0.5 * truth, "random search {random}");
    assert!(
        r.history
            .windows(2)
            .all(|w| w[1].evaluations > w[0].evaluations)
    );
}

#[test]
fn moabc_covers_the_zdt1_front() {
    zdt_case(false, ZDT1_HV);
}

#[test]
fn moabc_covers_the_zdt2_front() {
    zdt_case(true, ZDT2_HV);
}

#[test]
fn moabc_gives_the_same_bits_on_one_and_two_threads() {
    // constrained (x1 >= 0.2), short run, small archive: truncation, infeasible sources and
    // scouts all take part
    let p = Zdt {
        zdt2: false,
        min_x1: 0.2,
    };
    let s = MoabcSettings {
        colony_size: 20,
        cycles: 60,
        limit: Some(5),
        archive_size: 8,
        ..zdt_settings(7)
    };
    let one = in_pool(1, || pareto(&p, &s));
    let two = in_pool(2, || pareto(&p, &s));
    assert_eq!(one, two);
    assert_eq!(one.archive.len(), 8);
    check_archive(&p, &one, &s);
    assert!(one.archive.iter().all(|a| a.x[0] >= 0.2));
    assert!(one.history[0].feasible_fraction < 1.0);
    let other = in_pool(2, || {
        pareto(
            &p,
            &MoabcSettings {
                seed: 8,
                ..s.clone()
            },
        )
    });
    assert_ne!(one, other);
}

#[test]
fn moabc_without_a_feasible_point_returns_the_least_violating_one() {
    let p = Zdt {
        zdt2: false,
        min_x1: 2.0, // x1 <= 1: never feasible; least violation 1 at x1 = 1
    };
    let s = MoabcSettings {
        colony_size: 20,
        cycles: 40,
        ..zdt_settings(0)
    };
    let r = pareto(&p, &s);
    assert!(r.archive.is_empty());
    let (x, e) = r.least_violating.expect("the least-violating point");
    assert!(
        !e.is_feasible() && e.violation < 1.0 + 1e-3,
        "{}",
        e.violation
    );
    assert_eq!(p.evaluate(&x), e);
    assert!(
        r.history
            .iter()
            .all(|h| h.hypervolume == 0.0 && h.archive_len == 0)
    );
}

#[test]
fn moabc_stops_on_the_flag_and_rejects_bad_settings() {
    let p = Zdt {
        zdt2: false,
        min_x1: 0.0,
    };
    let s = zdt_settings(0);
    let mut seen = 0;
    let r = moabc::pareto(&p, &zdt_bounds(), &s, &AtomicBool::new(true), &mut |_| {
        seen += 1
    })
    .unwrap();
    assert!(r.interrupted && r.history.len() == 1 && seen == 1 && r.evaluations == 50);
    for (bad, want) in [
        (
            MoabcSettings {
                reference: vec![1.1],
                ..s.clone()
            },
            "reference has 1 entries but the problem has 2",
        ),
        (
            MoabcSettings {
                archive_size: 1,
                ..s.clone()
            },
            "archive_size = 1",
        ),
        (
            MoabcSettings {
                neighbour: Neighbour::ModificationRate(1.5),
                ..s.clone()
            },
            "modification_rate = 1.5",
        ),
        (
            MoabcSettings {
                reference: vec![1.1, f64::NAN],
                ..s.clone()
            },
            "reference[1] = NaN",
        ),
    ] {
        let e = moabc::pareto(
            &p,
            &zdt_bounds(),
            &bad,
            &AtomicBool::new(false),
            &mut |_| {},
        )
        .unwrap_err();
        assert!(e.to_string().contains(want), "{e}");
    }
    // the same neighbour rule is checked by the single-objective ABC
    let e = abc::minimize_with(
        &G08,
        &Bounds::new(vec![0.0; 2], vec![10.0; 2]).unwrap(),
        &AbcSettings::default(),
        Neighbour::ModificationRate(0.0),
        &AtomicBool::new(false),
        &mut |_| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("modification_rate = 0"), "{e}");
}
