//! Robustness of the controllers to plant uncertainty (`susp compare --uncertainty N`, robust
//! tuning): Monte
//! Carlo draws of the uncertain plant parameters, runs of a perturbed plant under a controller
//! that keeps the nominal model, and the percentile statistics of the results.
//!
//! Reproducible under parallelism the way argmin's particle swarm is: every draw is generated
//! serially from one seeded generator before any run starts, then the runs are scored with
//! `par_iter().map(..).collect()`, which keeps their order. The result does not depend on the
//! number of threads, nor on the SIMD lanes the draws are grouped into ([`crate::batch`] gives
//! each lane the scalar run's bits).

use rayon::prelude::*;

use crate::batch::{Isa, LaneSpec, run_batch_on};
use crate::control::{AnyController, ControllerDesign, ControllerKind, Gains};
use crate::metrics::Metrics;
use crate::metrics::{METRICS, MetricInfo};
use crate::model::car::{Body, Car};
use crate::model::{Actuator, QuarterCar, Vehicle};
use crate::road::RoadKind;
use crate::scenario::Scenario;
use crate::sim::{Divergence, Nothing};

/// The uncertain plant parameters, in the order of [`Draw::factors`]: Ms, Ks, Cs, Kt and the
/// hydraulic sigma, beta, gamma_s (config key names).
pub const UNCERTAIN_NAMES: [&str; 7] = ["ms", "ks", "cs", "kt", "sigma", "beta", "gamma_s"];

/// The semi-active damper's uncertain parameters, in the order of [`Draw::damper`] (keys of
/// `[actuator.semi_active]`), drawn on the semi-active damper only ([`with_damper_draws`]).
pub const DAMPER_UNCERTAIN_NAMES: [&str; 3] = ["c_min", "c_max", "time_constant"];

/// Largest relative spread accepted: the parameters must stay positive.
pub const MAX_SPREAD: f64 = 0.9;

/// One Monte Carlo draw: a multiplier of each uncertain parameter's nominal value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Draw {
    /// Multipliers in the order of [`UNCERTAIN_NAMES`], each in `[1 - spread, 1 + spread)`.
    pub factors: [f64; 7],
    /// Multipliers of the semi-active damper's c_min, c_max and time constant, in the order
    /// of [`DAMPER_UNCERTAIN_NAMES`] (`None`: the damper stays nominal; see
    /// [`with_damper_draws`]).
    pub damper: Option<[f64; 3]>,
}

impl Draw {
    /// The nominal plant (every multiplier 1).
    pub fn nominal() -> Self {
        Self {
            factors: [1.0; 7],
            damper: None,
        }
    }

    /// The perturbed vehicle and actuator.
    pub fn apply(&self, vehicle: &Vehicle, actuator: &Actuator) -> (Vehicle, Actuator) {
        let f = &self.factors;
        let vehicle = Vehicle {
            sprung_mass_kg: vehicle.sprung_mass_kg * f[0],
            spring_n_m: vehicle.spring_n_m * f[1],
            damping_n_s_m: vehicle.damping_n_s_m * f[2],
            tyre_n_m: vehicle.tyre_n_m * f[3],
            ..*vehicle
        };
        let mut actuator = Actuator {
            sigma: actuator.sigma * f[4],
            beta_1_s: actuator.beta_1_s * f[5],
            gamma_s: actuator.gamma_s * f[6],
            ..*actuator
        };
        if let Some([c_min, c_max, tau]) = self.damper {
            let d = &mut actuator.semi_active;
            d.c_max_n_s_m *= c_max;
            // the range stays a range (c_min <= c_max) at any spread
            d.c_min_n_s_m = (d.c_min_n_s_m * c_min).min(d.c_max_n_s_m);
            d.time_constant_s *= tau;
        }
        (vehicle, actuator)
    }

    /// The plant perturbed by this draw (its actuator too, if it has one).
    pub fn apply_to(&self, plant: &QuarterCar) -> QuarterCar {
        let (vehicle, actuator) = self.apply(&plant.vehicle, &plant.actuator.unwrap_or_default());
        QuarterCar {
            vehicle,
            actuator: plant.actuator.map(|_| actuator),
        }
    }
}

/// A relative spread that is not in `[0, MAX_SPREAD]`.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "the relative spread must be a finite number in [0, {MAX_SPREAD}] (parameters must stay positive), not {0}"
)]
pub struct SpreadError(pub f64);

/// `n` draws, each parameter uniform in `[1 - spread, 1 + spread)` times its nominal value,
/// generated serially from [`crate::rng::seeded`]`(seed)` (seven uniforms per draw, in the order
/// of [`UNCERTAIN_NAMES`]), so a seed names the same draws everywhere.
pub fn draws(seed: u64, n: usize, spread: f64) -> Result<Vec<Draw>, SpreadError> {
    if !(0.0..=MAX_SPREAD).contains(&spread) {
        return Err(SpreadError(spread));
    }
    let mut rng = crate::rng::seeded(seed);
    Ok((0..n)
        .map(|_| {
            let mut factors = [1.0; 7];
            for f in &mut factors {
                *f = crate::rng::uniform(&mut rng, 1.0 - spread, 1.0 + spread);
            }
            Draw {
                factors,
                damper: None,
            }
        })
        .collect())
}

/// `draws` with the semi-active damper's c_min, c_max and time constant drawn too, each
/// uniform in `[1 - spread, 1 + spread)` times its nominal value, from a stream of their own
/// (stream 1 of the ChaCha8 generator of `seed`, three uniforms per draw in the order of
/// [`DAMPER_UNCERTAIN_NAMES`]), so the seven factors of [`draws`] keep their bits. A drawn
/// c_min above the drawn c_max is taken as c_max (possible only for spreads above 9/11 with the
/// default ratio of 10).
///
/// The spread is the plant's: no stored source gives the scatter of a production damper's
/// range or valve time, so the damper is taken as uncertain as every other parameter. What
/// moves it in service is known qualitatively: temperature changes a damper's oil (and an MR
/// fluid's) viscosity and so its force at a given rate and command, and wear and production
/// scatter move the valve's characteristic.
pub fn with_damper_draws(mut draws: Vec<Draw>, seed: u64, spread: f64) -> Vec<Draw> {
    let mut rng = crate::rng::seeded(seed);
    rng.set_stream(1);
    for d in &mut draws {
        let mut f = [1.0; 3];
        for x in &mut f {
            *x = crate::rng::uniform(&mut rng, 1.0 - spread, 1.0 + spread);
        }
        d.damper = Some(f);
    }
    draws
}

/// The names of the parameters `draws` perturb: [`UNCERTAIN_NAMES`], then
/// [`DAMPER_UNCERTAIN_NAMES`] when the damper is drawn.
pub fn drawn_names(draws: &[Draw]) -> Vec<&'static str> {
    let mut names = UNCERTAIN_NAMES.to_vec();
    if draws.iter().any(|d| d.damper.is_some()) {
        names.extend(DAMPER_UNCERTAIN_NAMES);
    }
    names
}

/// Runs `kind` on the scenario's plant perturbed by `draw`. The controller keeps its `design`,
/// made for the NOMINAL plant (Fd = Ms uc with the Ms it was designed for): it does not know the
/// perturbation. The metrics use the perturbed plant (its static wheel load, its tyre stiffness).
pub fn run_perturbed(
    design: &ControllerDesign,
    scenario: &Scenario,
    kind: ControllerKind,
    gains: &Gains,
    draw: &Draw,
) -> Result<Metrics, Divergence> {
    let perturbed = scenario.with_plant(draw.apply_to(&scenario.plant));
    crate::scenario::run(
        &perturbed,
        &mut AnyController::new(kind, gains, design),
        &mut Nothing,
    )
}

/// One road's scenarios: with the actuator for the active controllers, without for passive
/// (the configuration makes them, [`crate::config::Config::road_scenarios`]).
#[derive(Debug, Clone)]
pub struct RoadScenarios {
    /// The case.
    pub road: RoadKind,
    /// The scenario with the hydraulic actuator.
    pub active: Scenario,
    /// The same road without the actuator.
    pub passive: Scenario,
}

impl RoadScenarios {
    /// The scenario of a controller.
    pub fn for_controller(&self, kind: ControllerKind) -> &Scenario {
        if kind.is_active() {
            &self.active
        } else {
            &self.passive
        }
    }
}

/// Every draw of one controller on one road.
#[derive(Debug, Clone)]
pub struct RobustCell {
    /// The road.
    pub road: RoadKind,
    /// The controller.
    pub kind: ControllerKind,
    /// Per draw, in draw order: the metrics, or `None` when the run diverged.
    pub runs: Vec<Option<Metrics>>,
}

/// The 5th, 50th and 95th percentile of one metric over the finite runs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Quantiles {
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
}

/// The statistics of a [`RobustCell`].
#[derive(Debug, Clone, PartialEq)]
pub struct RobustSummary {
    /// Number of draws.
    pub runs: usize,
    /// Fraction of the draws whose run stayed finite and within the bounds [-].
    pub finite_fraction: f64,
    /// Per metric of [`crate::metrics::METRICS`], in table order: its row and its quantiles
    /// over the finite runs (NaN when no run stayed finite).
    pub metrics: Vec<(&'static MetricInfo, Quantiles)>,
}

impl RobustCell {
    /// Median, 5th and 95th percentile of every metric and the fraction of finite runs.
    pub fn summary(&self) -> RobustSummary {
        let finite: Vec<&Metrics> = self.runs.iter().flatten().collect();
        let metrics = METRICS
            .iter()
            .map(|info| {
                let values: Vec<f64> = finite.iter().map(|m| (info.get)(m)).collect();
                (info, quantiles(&values))
            })
            .collect();
        RobustSummary {
            runs: self.runs.len(),
            finite_fraction: if self.runs.is_empty() {
                f64::NAN
            } else {
                finite.len() as f64 / self.runs.len() as f64
            },
            metrics,
        }
    }
}

/// How a set of runs is carried out: the instruction set of the SIMD lanes, a flag that stops
/// it (Ctrl-C) and a callback after each run (progress). The default runs on the widest
/// instruction set of this CPU ([`Isa::detect`]), to the end, silently.
#[derive(Clone, Copy)]
pub struct RunOptions<'a> {
    /// The lanes' instruction set; [`Isa::Scalar`] runs one run at a time through the scalar
    /// run loop, and an instruction set this CPU lacks falls back to it.
    pub isa: Isa,
    /// Once set, no new group of runs is started.
    pub stop: Option<&'a std::sync::atomic::AtomicBool>,
    /// Called after each finished run.
    pub done: Option<&'a (dyn Fn() + Sync)>,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            isa: Isa::detect(),
            stop: None,
            done: None,
        }
    }
}

impl RunOptions<'_> {
    /// Whether the stop flag is set.
    pub fn stopped(&self) -> bool {
        self.stop
            .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
    }

    /// Reports one finished run.
    pub fn tick(&self) {
        if let Some(done) = self.done {
            done();
        }
    }
}

/// Runs every controller on every road for every draw, in parallel on the current rayon pool:
/// the draws of one road and controller `options.isa.width()` at a time in the lanes of
/// [`crate::batch::run_batch_on`], the groups in parallel (rayon keeps their order). Every
/// instruction set gives the same bits, on any number of threads. `scenarios` holds, per road,
/// its active and its passive scenario ([`crate::config::Config::road_scenarios`]). Returns one cell
/// per road and controller, road-major (`roads[0]` with every controller first), each with its
/// runs in draw order; `None` when `options.stop` stopped it (its statistics would be those of
/// an arbitrary subset of the draws, so none are given). Each draw is the same plant for every
/// controller and road (common random numbers), so the controllers are compared on the same
/// plants. A diverging run is recorded as `None`, not an error.
pub fn robustness(
    design: &ControllerDesign,
    scenarios: &[RoadScenarios],
    controllers: &[(ControllerKind, Gains)],
    draws: &[Draw],
    options: &RunOptions<'_>,
) -> Option<Vec<RobustCell>> {
    let isa = options.isa;
    let roads = scenarios;
    let width = if isa.is_available() { isa.width() } else { 1 };
    // (road, controller, first draw, end of the group), road-major, in draw order
    let groups: Vec<(usize, usize, usize, usize)> = (0..roads.len())
        .flat_map(|r| {
            (0..controllers.len()).flat_map(move |c| {
                (0..draws.len())
                    .step_by(width)
                    .map(move |d| (r, c, d, (d + width).min(draws.len())))
            })
        })
        .collect();
    let results: Vec<Vec<Option<Metrics>>> = groups
        .par_iter()
        .map(|&(r, c, start, end)| {
            if options.stopped() {
                return None;
            }
            let (kind, gains) = &controllers[c];
            let scenario = roads[r].for_controller(*kind);
            let group = &draws[start..end];
            if width > 1
                && let Some(runs) = run_lanes(isa, design, scenario, *kind, gains, group)
            {
                group.iter().for_each(|_| options.tick());
                return Some(runs);
            }
            Some(
                group
                    .iter()
                    .map(|draw| {
                        let run = run_perturbed(design, scenario, *kind, gains, draw).ok();
                        options.tick();
                        run
                    })
                    .collect(),
            )
        })
        .collect::<Option<_>>()?;
    let mut runs = results.into_iter().flatten();
    let mut cells = Vec::with_capacity(roads.len() * controllers.len());
    for road in roads {
        for (kind, _) in controllers {
            cells.push(RobustCell {
                road: road.road,
                kind: *kind,
                runs: runs.by_ref().take(draws.len()).collect(),
            });
        }
    }
    Some(cells)
}

/// [`run_perturbed`] of every draw in `group`, as lanes of one batch on `isa`; `None` when the
/// batch cannot run it (an instruction set this CPU lacks).
fn run_lanes(
    isa: Isa,
    design: &ControllerDesign,
    scenario: &Scenario,
    kind: ControllerKind,
    gains: &Gains,
    group: &[Draw],
) -> Option<Vec<Option<Metrics>>> {
    // the controller keeps the nominal design, as in `run_perturbed`
    let lanes: Vec<LaneSpec> = group
        .iter()
        .map(|draw| LaneSpec::new(scenario, draw.apply_to(&scenario.plant), *gains, design))
        .collect();
    let runs = run_batch_on(
        isa,
        &*scenario.road,
        &scenario.timing,
        &scenario.limits,
        kind,
        &lanes,
    )
    .ok()?;
    Some(
        runs.into_iter()
            .map(|run| run.ok().map(|o| o.metrics))
            .collect(),
    )
}

/// The `p`-quantile (`p` in [0, 1]) of `values` by linear interpolation between order
/// statistics: with the values sorted ascending as x_0..x_{n-1}, h = (n - 1) p and
/// Q = x_floor(h) + (h - floor(h)) (x_floor(h)+1 - x_floor(h)) (Hyndman and Fan's type 7, the
/// default of numpy and R). NaN for an empty slice. NaN values must be filtered out first.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    percentile_sorted(&sorted, p)
}

/// [`percentile`] of values already sorted ascending.
pub fn percentile_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 0 || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let frac = h - lo as f64;
    if frac == 0.0 {
        sorted[lo]
    } else {
        sorted[lo] + frac * (sorted[hi] - sorted[lo])
    }
}

/// 5th, 50th and 95th percentile of the finite entries of `values` ([`percentile`]).
pub fn quantiles(values: &[f64]) -> Quantiles {
    let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    Quantiles {
        p5: percentile_sorted(&sorted, 0.05),
        median: percentile_sorted(&sorted, 0.5),
        p95: percentile_sorted(&sorted, 0.95),
    }
}

/// The body's uncertain parameters of a half or full car, in the order of
/// [`CarDraw::body`]: its mass M, pitch inertia Iyy, roll inertia Ixx and the centre of mass's
/// place along the wheelbase (`com`, see [`CarDraw::apply_to_car`]).
pub const BODY_UNCERTAIN_NAMES: [&str; 4] = ["m", "iyy", "ixx", "com"];

/// One Monte Carlo draw of a half or full car: the body's multipliers and one quarter-car
/// [`Draw`] per corner, drawn independently.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarDraw<const C: usize> {
    /// Multipliers of M, Iyy, Ixx and of the centre-of-mass shift, in the order of
    /// [`BODY_UNCERTAIN_NAMES`], each in `[1 - spread, 1 + spread)`.
    pub body: [f64; 4],
    /// Each corner's draw, in the car's corner order. Its Ms factor is not read: a corner's
    /// sprung mass is its static share of the (drawn) body.
    pub corners: [Draw; C],
}

impl<const C: usize> CarDraw<C> {
    /// The nominal car (every multiplier 1).
    pub fn nominal() -> Self {
        Self {
            body: [1.0; 4],
            corners: [Draw::nominal(); C],
        }
    }

    /// The car perturbed by this draw: M, Iyy and Ixx times their factors; the centre of mass
    /// moved along the wheelbase by `(f_com - 1) min(a, b)` towards the rear (a grows, b
    /// shrinks by as much, a + b kept), so that both stay above `(1 - spread) min(a, b) > 0`;
    /// every corner's spring, damper, tyre and actuator by its own draw ([`Draw::apply`]),
    /// its sprung mass the static share of the perturbed body ([`Car::new`]). The seat keeps
    /// its place relative to the centre of mass.
    pub fn apply_to_car(&self, car: &Car<C>) -> Car<C> {
        let [m, iyy, ixx, com] = self.body;
        let b = car.body;
        let shift_m = (com - 1.0) * b.front_axle_m.min(b.rear_axle_m);
        let body = Body {
            mass_kg: b.mass_kg * m,
            pitch_inertia_kg_m2: b.pitch_inertia_kg_m2 * iyy,
            roll_inertia_kg_m2: b.roll_inertia_kg_m2 * ixx,
            front_axle_m: b.front_axle_m + shift_m,
            rear_axle_m: b.rear_axle_m - shift_m,
            ..b
        };
        let mut vehicles = [Vehicle::default(); C];
        let mut actuators = [None; C];
        for (c, corner) in car.corners.iter().enumerate() {
            let (vehicle, actuator) =
                self.corners[c].apply(&corner.vehicle, &corner.actuator.unwrap_or_default());
            vehicles[c] = vehicle;
            actuators[c] = corner.actuator.map(|_| actuator);
        }
        Car::with_actuators(body, vehicles, actuators)
    }
}

/// `n` draws of a car of C corners, generated serially from [`crate::rng::seeded`]`(seed)`:
/// per draw the body's four uniforms (in the order of [`BODY_UNCERTAIN_NAMES`]), then each
/// corner's seven (in the order of [`UNCERTAIN_NAMES`]), every one in `[1 - spread, 1 +
/// spread)`. With `damper` (the semi-active damper) each corner's c_min, c_max and time
/// constant are drawn too, from stream 1 of the same seed, three per corner and draw, so the
/// other factors keep their bits.
pub fn car_draws<const C: usize>(
    seed: u64,
    n: usize,
    spread: f64,
    damper: bool,
) -> Result<Vec<CarDraw<C>>, SpreadError> {
    if !(0.0..=MAX_SPREAD).contains(&spread) {
        return Err(SpreadError(spread));
    }
    let mut rng = crate::rng::seeded(seed);
    let uniform =
        |rng: &mut crate::rng::SuspRng| crate::rng::uniform(rng, 1.0 - spread, 1.0 + spread);
    let mut out: Vec<CarDraw<C>> = (0..n)
        .map(|_| {
            let mut d = CarDraw::nominal();
            for f in &mut d.body {
                *f = uniform(&mut rng);
            }
            for corner in &mut d.corners {
                for f in &mut corner.factors {
                    *f = uniform(&mut rng);
                }
            }
            d
        })
        .collect();
    if damper {
        let mut rng = crate::rng::seeded(seed);
        rng.set_stream(1);
        for d in &mut out {
            for corner in &mut d.corners {
                let mut f = [1.0; 3];
                for x in &mut f {
                    *x = uniform(&mut rng);
                }
                corner.damper = Some(f);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_match_hand_computation() {
        // sorted: 1 2 3 4 10; h = 4 p
        let v = [4.0, 1.0, 10.0, 3.0, 2.0];
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 1.0), 10.0);
        assert_eq!(percentile(&v, 0.5), 3.0); // h = 2
        assert!((percentile(&v, 0.05) - 1.2).abs() < 1e-12); // h = 0.2: 1 + 0.2 (2 - 1)
        assert!((percentile(&v, 0.95) - 8.8).abs() < 1e-12); // h = 3.8: 4 + 0.8 (10 - 4)
        assert!((percentile(&v, 0.25) - 2.0).abs() < 1e-12); // h = 1
        // even count: median halfway between the middle two
        assert!((percentile(&[1.0, 2.0, 3.0, 4.0], 0.5) - 2.5).abs() < 1e-12);
        assert_eq!(percentile(&[7.0], 0.95), 7.0);
        assert!(percentile(&[], 0.5).is_nan());
        let q = quantiles(&[f64::NAN, 4.0, 1.0, f64::INFINITY, 10.0, 3.0, 2.0]);
        assert_eq!(q.median, 3.0);
        assert!((q.p5 - 1.2).abs() < 1e-12 && (q.p95 - 8.8).abs() < 1e-12);
    }

    #[test]
    fn draws_stay_within_the_spread_and_follow_the_seed() {
        let a = draws(3, 500, 0.2).unwrap();
        assert_eq!(a.len(), 500);
        for d in &a {
            for f in d.factors {
                assert!((0.8..1.2).contains(&f), "factor {f}");
            }
        }
        assert_eq!(a, draws(3, 500, 0.2).unwrap());
        assert_ne!(a, draws(4, 500, 0.2).unwrap());
        assert_eq!(draws(3, 10, 0.0).unwrap()[9], Draw::nominal());
        assert!(draws(1, 1, 0.95).is_err() && draws(1, 1, -0.1).is_err());
        assert!(draws(1, 1, f64::NAN).is_err());
    }

    #[test]
    fn car_draws_perturb_the_body_and_each_corner_within_the_spread_keeping_the_wheelbase() {
        let body = Body {
            front_axle_m: 1.1,
            rear_axle_m: 1.6,
            ..Body::default()
        };
        let car: Car<4> = Car::new(body, [Vehicle::default(); 4], Some(Actuator::default()));
        let draws = car_draws::<4>(7, 300, 0.2, false).unwrap();
        assert_eq!(draws, car_draws::<4>(7, 300, 0.2, false).unwrap());
        assert_ne!(draws, car_draws::<4>(8, 300, 0.2, false).unwrap());
        for d in &draws {
            for f in d
                .body
                .iter()
                .chain(d.corners.iter().flat_map(|c| c.factors.iter()))
            {
                assert!((0.8..1.2).contains(f), "factor {f}");
            }
            // the corners are drawn independently
            assert_ne!(d.corners[0].factors, d.corners[1].factors);
            assert!(d.corners.iter().all(|c| c.damper.is_none()));
            let drawn = d.apply_to_car(&car);
            let b = &drawn.body;
            assert_eq!(b.mass_kg, body.mass_kg * d.body[0]);
            assert_eq!(b.pitch_inertia_kg_m2, body.pitch_inertia_kg_m2 * d.body[1]);
            assert_eq!(b.roll_inertia_kg_m2, body.roll_inertia_kg_m2 * d.body[2]);
            // the centre of mass moves by (f - 1) min(a, b), the wheelbase kept
            let shift = b.front_axle_m - body.front_axle_m;
            assert!((shift - (d.body[3] - 1.0) * 1.1).abs() < 1e-15, "{shift}");
            assert!((b.wheelbase_m() - body.wheelbase_m()).abs() < 1e-15);
            for (c, corner) in drawn.corners.iter().enumerate() {
                let f = d.corners[c].factors;
                let nominal = car.corners[c];
                assert_eq!(corner.vehicle.spring_n_m, nominal.vehicle.spring_n_m * f[1]);
                assert_eq!(
                    corner.vehicle.damping_n_s_m,
                    nominal.vehicle.damping_n_s_m * f[2]
                );
                assert_eq!(corner.vehicle.tyre_n_m, nominal.vehicle.tyre_n_m * f[3]);
                let a = corner.actuator.unwrap();
                assert_eq!(a.sigma, nominal.actuator.unwrap().sigma * f[4]);
                // the sprung mass is the drawn body's static share, not the corner's Ms factor
                assert_eq!(corner.vehicle.sprung_mass_kg, b.corner_mass_kg(c < 2));
            }
        }
        // at spread 0 every drawn car is the nominal one, bit for bit
        for d in car_draws::<4>(7, 5, 0.0, true).unwrap() {
            assert_eq!(d.apply_to_car(&car), car);
        }
        // at the largest spread both axles stay ahead of and behind the centre of mass
        for d in car_draws::<2>(3, 500, MAX_SPREAD, false).unwrap() {
            let b = d
                .apply_to_car(&Car::new(body, [Vehicle::default(); 2], None))
                .body;
            assert!(b.front_axle_m > 0.1 * 1.1 - 1e-12 && b.rear_axle_m > 0.1 * 1.1 - 1e-12);
        }
        // the semi-active damper's draws come from their own stream: the rest keep their bits
        let with = car_draws::<4>(7, 300, 0.2, true).unwrap();
        for (p, w) in draws.iter().zip(&with) {
            assert_eq!(p.body, w.body);
            for (a, b) in p.corners.iter().zip(&w.corners) {
                assert_eq!(a.factors, b.factors);
                assert!(b.damper.unwrap().iter().all(|x| (0.8..1.2).contains(x)));
            }
        }
        assert!(car_draws::<4>(1, 1, 0.95, false).is_err());
    }

    #[test]
    fn damper_draws_keep_the_plant_draws_and_perturb_the_semi_active_damper() {
        let plain = draws(3, 200, 0.2).unwrap();
        let with = with_damper_draws(plain.clone(), 3, 0.2);
        let nominal = crate::model::SemiActiveDamper::default();
        let mut seen = [f64::INFINITY, f64::NEG_INFINITY];
        for (p, w) in plain.iter().zip(&with) {
            // the seven plant factors keep their bits
            assert_eq!(p.factors, w.factors);
            let f = w.damper.unwrap();
            for x in f {
                assert!((0.8..1.2).contains(&x), "factor {x}");
                seen = [seen[0].min(x), seen[1].max(x)];
            }
            // the damper's three factors are not a copy of the plant's
            assert_ne!(f, [p.factors[0], p.factors[1], p.factors[2]]);
            let actuator = crate::model::Actuator::default();
            let (_, a) = w.apply(&crate::model::Vehicle::default(), &actuator);
            let d = a.semi_active;
            assert_eq!(d.c_min_n_s_m, nominal.c_min_n_s_m * f[0]);
            assert_eq!(d.c_max_n_s_m, nominal.c_max_n_s_m * f[1]);
            assert_eq!(d.time_constant_s, nominal.time_constant_s * f[2]);
            // without damper draws the damper stays nominal
            let plain_actuator = p.apply(&crate::model::Vehicle::default(), &actuator).1;
            assert_eq!(plain_actuator.semi_active, nominal);
        }
        assert!(seen[0] < 0.81 && seen[1] > 1.19, "{seen:?}");
        assert_eq!(with, with_damper_draws(plain, 3, 0.2));
        assert_eq!(drawn_names(&with).len(), 10);
        assert_eq!(drawn_names(&draws(3, 2, 0.2).unwrap()), UNCERTAIN_NAMES);
        // at the largest spread the range stays ordered
        for d in with_damper_draws(draws(5, 500, MAX_SPREAD).unwrap(), 5, MAX_SPREAD) {
            let (_, a) = d.apply(
                &crate::model::Vehicle::default(),
                &crate::model::Actuator::default(),
            );
            assert!(a.semi_active.c_min_n_s_m <= a.semi_active.c_max_n_s_m);
        }
    }
}
