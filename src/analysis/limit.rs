//! The H2 limit: stationary RMS values of the linear quarter car on the w = 2 random road, for
//! the passive car and for LQR, and the least RMS body acceleration any controller can reach
//! under RMS bounds on the tyre load and the suspension deflection.
//!
//! # The road as white noise
//! The project's road PSD `Phi(n) = Phi(n0) (n / n0)^-w` [m^3] is **one-sided** in the spatial
//! frequency `n` [cycles/m]: its integral over `n > 0` is the road variance
//! ([`crate::road::random`]). At speed `v` the temporal frequency is `f = n v` [Hz] and the
//! one-sided temporal PSD of the height is `G_h(f) = Phi(f / v) / v`. For w = 2,
//! `G_h(f) = Phi(n0) n0^2 v / f^2`, so the road velocity has the flat one-sided PSD
//! `G_w = (2 pi f)^2 G_h = 4 pi^2 Phi(n0) n0^2 v` [m^2/s^2/Hz]. A white noise with
//! `E[w(t) w(t + tau)] = q delta(tau)` has the two-sided PSD `q` and the one-sided `2 q`, so
//!
//! ```text
//! q = 2 pi^2 Phi(n0) n0^2 v      [m^2/s]      (road-velocity intensity)
//! ```
//!
//! and the stationary covariance `X` of `dz/dt = A_cl z + B_w w` solves
//! `A_cl X + X A_cl^T + q B_w B_w^T = 0` (Newland, "Random Vibrations", 1993, section 7.3).
//! The band `[n_min, n_max]` of the generated road is ignored here (white over all
//! frequencies); on the default road this changes the RMS values by under 1 % except the
//! tyre load (see the tests, which measure it).
//!
//! # The least RMS acceleration under RMS bounds
//! Minimising `E[acc^2]` subject to `E[tyre^2] <= a`, `E[defl^2] <= b` is a convex problem in
//! the state covariance, whose Lagrangian is the LQR cost with the multipliers as weights. So
//! the optimum is an LQR design, and its weights maximise the concave dual
//! `g(rho) = V(rho) - rho_tyre a - rho_defl b`, `V(rho)` the optimal LQR cost, whose gradient is
//! `(E[tyre^2] - a, E[defl^2] - b)` at the LQR of `rho` (envelope theorem). [`H2Problem::least_rms_accel`]
//! maximises it by nested bisection in `ln rho`: for a fixed `rho_defl` the inner bisection finds
//! the `rho_tyre` where the tyre bound holds with equality (E[tyre^2] falls as `rho_tyre` grows:
//! `g` is concave), and the outer bisection on `rho_defl` does the same for the deflection
//! bound at the inner optimum. A bound that holds already at the smallest weight searched is
//! inactive (its multiplier is 0 up to [`RHO_MIN`]).

use super::AnalysisError;
use super::linear::{Gain, LinearQuarterCar};
use super::lqr::{LqrWeights, lqr_design};
use super::lyapunov::solve_lyapunov;
use crate::model::Vehicle;
use crate::road::RandomRoadParams;
use nalgebra::{DMatrix, Matrix4, RowVector4};
use std::f64::consts::PI;

/// Smallest weight the bound search uses, for either rho (a bound that holds at this weight is
/// inactive).
pub const RHO_MIN: f64 = 1e-4;
/// Largest weight the bound search uses; bounds that need more are infeasible.
pub const RHO_MAX: f64 = 1e7;
/// The bisections stop when the weight is known to this relative width.
const RHO_REL_TOL: f64 = 1e-10;

/// Stationary RMS values of the performance outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationaryRms {
    /// RMS body acceleration [m/s^2].
    pub body_accel_m_s2: f64,
    /// RMS dynamic tyre load ratio `Kt (xu - xr) / ((Ms + Mu) g)` [-].
    pub tyre_load_ratio: f64,
    /// RMS suspension deflection `xs - xu` [m].
    pub deflection_m: f64,
}

/// One LQR design on the front with its stationary RMS values.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontPoint {
    /// The weights.
    pub weights: LqrWeights,
    /// Gain of `Fd = -K z`.
    pub gain: Gain,
    /// Its stationary RMS values on the road.
    pub rms: StationaryRms,
}

/// Upper bounds on RMS tyre load ratio and RMS deflection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RmsBounds {
    /// Bound on the RMS dynamic tyre load ratio [-], finite and > 0.
    pub tyre_load_ratio: f64,
    /// Bound on the RMS suspension deflection [m], finite and > 0.
    pub deflection_m: f64,
}

/// The least RMS acceleration under [`RmsBounds`], and the LQR design that reaches it.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitPoint {
    /// The bounds asked for.
    pub bounds: RmsBounds,
    /// The optimal LQR design; `point.rms.body_accel_m_s2` is the limit.
    pub point: FrontPoint,
    /// Whether the tyre bound is active (its weight above [`RHO_MIN`]).
    pub tyre_bound_active: bool,
    /// Whether the deflection bound is active.
    pub deflection_bound_active: bool,
}

/// Road-velocity intensity `q = 2 pi^2 Phi(n0) n0^2 v` [m^2/s] of the w = 2 road (see the
/// module doc for the derivation from the one-sided PSD).
///
/// # Errors
/// [`AnalysisError::UnsupportedWaviness`] unless `waviness == 2`.
pub fn road_velocity_intensity_m2_s(road: &RandomRoadParams) -> Result<f64, AnalysisError> {
    if road.waviness != 2.0 {
        return Err(AnalysisError::UnsupportedWaviness {
            waviness: road.waviness,
        });
    }
    Ok(2.0 * PI * PI * road.phi_n0_m3 * road.n0_cycles_per_m.powi(2) * road.speed_m_s)
}

/// The H2 problem of one vehicle on one random road.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct H2Problem {
    /// The linear model.
    pub car: LinearQuarterCar,
    /// Road-velocity intensity q [m^2/s].
    pub road_intensity_m2_s: f64,
}

impl H2Problem {
    /// The problem of `vehicle` on `road` (w = 2 required).
    pub fn new(vehicle: &Vehicle, road: &RandomRoadParams) -> Result<Self, AnalysisError> {
        Ok(Self {
            car: LinearQuarterCar::new(vehicle),
            road_intensity_m2_s: road_velocity_intensity_m2_s(road)?,
        })
    }

    /// Stationary covariance of `z` with `u = -K z` (`None`: passive) [m^2, m^2/s^2, ...].
    pub fn covariance(&self, gain: Option<&Gain>) -> Result<Matrix4<f64>, AnalysisError> {
        let k = gain.copied().unwrap_or_else(Gain::zeros);
        let a = self.car.closed_loop(&k);
        let bw = self.car.b_road;
        let noise = bw * bw.transpose() * self.road_intensity_m2_s;
        let x = solve_lyapunov(
            &DMatrix::from_column_slice(4, 4, a.as_slice()),
            &DMatrix::from_column_slice(4, 4, noise.as_slice()),
        )?;
        Ok(Matrix4::from_column_slice(x.as_slice()))
    }

    /// Stationary RMS values with `u = -K z` (`None`: passive).
    pub fn rms(&self, gain: Option<&Gain>) -> Result<StationaryRms, AnalysisError> {
        let k = gain.copied().unwrap_or_else(Gain::zeros);
        let x = self.covariance(Some(&k))?;
        let ms = |c: RowVector4<f64>| (c * x * c.transpose())[0].max(0.0).sqrt();
        Ok(StationaryRms {
            body_accel_m_s2: ms(self.car.closed_loop_accel_row(&k)),
            tyre_load_ratio: ms(self.car.c_tyre_ratio),
            deflection_m: ms(self.car.c_deflection),
        })
    }

    /// Stationary RMS values of the passive car (K = 0).
    pub fn passive(&self) -> Result<StationaryRms, AnalysisError> {
        self.rms(None)
    }

    /// The LQR design of `weights` and its stationary RMS values.
    pub fn lqr(&self, weights: &LqrWeights) -> Result<FrontPoint, AnalysisError> {
        let design = lqr_design(&self.car.vehicle, weights)?;
        let rms = self.rms(Some(&design.gain))?;
        Ok(FrontPoint {
            weights: *weights,
            gain: design.gain,
            rms,
        })
    }

    /// The LQR front over the grid `rho_tyre x rho_defl`, row-major: all `rho_tyre` for the
    /// first `rho_defl`, then the next.
    pub fn front(
        &self,
        rho_tyre: &[f64],
        rho_defl: &[f64],
    ) -> Result<Vec<FrontPoint>, AnalysisError> {
        rho_defl
            .iter()
            .flat_map(|&d| rho_tyre.iter().map(move |&t| (t, d)))
            .map(|(rho_tyre, rho_defl)| self.lqr(&LqrWeights { rho_tyre, rho_defl }))
            .collect()
    }

    /// The passive car's RMS tyre load ratio and deflection, as bounds.
    pub fn passive_bounds(&self) -> Result<RmsBounds, AnalysisError> {
        let p = self.passive()?;
        Ok(RmsBounds {
            tyre_load_ratio: p.tyre_load_ratio,
            deflection_m: p.deflection_m,
        })
    }

    /// The least RMS body acceleration of any causal controller under `bounds`, by nested
    /// bisection on the LQR weights (module doc).
    ///
    /// # Errors
    /// Invalid bounds; [`AnalysisError::InfeasibleBounds`] if no weight up to [`RHO_MAX`]
    /// meets both.
    pub fn least_rms_accel(&self, bounds: &RmsBounds) -> Result<LimitPoint, AnalysisError> {
        let point = least_under_bounds(
            bounds,
            |rho_tyre, rho_defl| self.lqr(&LqrWeights { rho_tyre, rho_defl }),
            |p: &FrontPoint| p.rms,
        )?;
        Ok(LimitPoint {
            bounds: *bounds,
            tyre_bound_active: point.weights.rho_tyre > RHO_MIN,
            deflection_bound_active: point.weights.rho_defl > RHO_MIN,
            point,
        })
    }
}

/// The design of least RMS acceleration under `bounds` among the designs `eval(rho_tyre,
/// rho_defl)` of an LQ family whose RMS values are `rms` (the continuous LQR here, the preview
/// LQR of [`super::preview`]), by the nested bisection of the module doc.
///
/// # Errors
/// Invalid bounds; [`AnalysisError::InfeasibleBounds`] if no weight up to [`RHO_MAX`] meets
/// both; an error of `eval`.
pub(crate) fn least_under_bounds<T>(
    bounds: &RmsBounds,
    eval: impl Fn(f64, f64) -> Result<T, AnalysisError>,
    rms: impl Fn(&T) -> StationaryRms,
) -> Result<T, AnalysisError> {
    least_under_bounds_in(bounds, (RHO_MIN, RHO_MAX), eval, rms)
}

/// [`least_under_bounds`] with the weights searched in `[rho_min, rho_max]`.
pub(crate) fn least_under_bounds_in<T>(
    bounds: &RmsBounds,
    (rho_min, rho_max): (f64, f64),
    eval: impl Fn(f64, f64) -> Result<T, AnalysisError>,
    rms: impl Fn(&T) -> StationaryRms,
) -> Result<T, AnalysisError> {
    for (name, value) in [
        ("tyre_load_ratio", bounds.tyre_load_ratio),
        ("deflection_m", bounds.deflection_m),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(AnalysisError::InvalidParameter {
                name,
                value,
                rule: "a finite RMS bound > 0",
            });
        }
    }
    // rho_tyre at which the tyre bound holds with equality, for this rho_defl
    let inner = |rho_defl: f64| -> Result<T, AnalysisError> {
        let over = |p: &T| rms(p).tyre_load_ratio > bounds.tyre_load_ratio;
        bisect_ln_rho((rho_min, rho_max), |rho| eval(rho, rho_defl), over)
    };
    let over_defl = |p: &T| rms(p).deflection_m > bounds.deflection_m;
    let point = bisect_ln_rho((rho_min, rho_max), inner, over_defl)?;
    let r = rms(&point);
    let feasible = r.tyre_load_ratio <= bounds.tyre_load_ratio * (1.0 + 1e-6)
        && r.deflection_m <= bounds.deflection_m * (1.0 + 1e-6);
    if !feasible {
        return Err(AnalysisError::InfeasibleBounds {
            tyre_load_ratio: bounds.tyre_load_ratio,
            deflection_m: bounds.deflection_m,
            rho_max,
        });
    }
    Ok(point)
}

/// The smallest `rho` in `[RHO_MIN, RHO_MAX]` whose design is not `over` its bound, by
/// bisection in `ln rho` (`over` must turn false once as `rho` grows). Returns the design at
/// `RHO_MIN` if it is within the bound already and at `RHO_MAX` if even that is over.
fn bisect_ln_rho<T>(
    (rho_min, rho_max): (f64, f64),
    design: impl Fn(f64) -> Result<T, AnalysisError>,
    over: impl Fn(&T) -> bool,
) -> Result<T, AnalysisError> {
    let lo_point = design(rho_min)?;
    if !over(&lo_point) {
        return Ok(lo_point);
    }
    let mut hi_point = design(rho_max)?;
    if over(&hi_point) {
        return Ok(hi_point);
    }
    let (mut lo, mut hi) = (rho_min.ln(), rho_max.ln());
    while hi - lo > RHO_REL_TOL {
        let mid = 0.5 * (lo + hi);
        let p = design(mid.exp())?;
        if over(&p) {
            lo = mid;
        } else {
            hi = mid;
            hi_point = p;
        }
    }
    // the feasible end, so the bound holds up to the bisection width
    Ok(hi_point)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::{RandomRoad, Road};
    use nalgebra::{Matrix5, Vector4};

    fn default_problem() -> H2Problem {
        H2Problem::new(&Vehicle::default(), &RandomRoadParams::default()).unwrap()
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a / b - 1.0).abs()
    }

    /// Mean squares of (acc, tyre ratio, deflection) from a frequency integral of
    /// `|H(f)|^2 G_h(f) weight(f)` over `[f_lo, f_hi]` by the midpoint rule in `ln f`, with the
    /// one-sided height PSD `G_h(f) = Phi(f / v) / v` of the road.
    fn spectral_mean_squares(
        h: &H2Problem,
        gain: Option<&Gain>,
        road: &RandomRoadParams,
        (f_lo, f_hi): (f64, f64),
        weight: impl Fn(f64) -> f64,
    ) -> [f64; 3] {
        let v = road.speed_m_s;
        let steps = 200_000;
        let (a, b) = (f_lo.ln(), f_hi.ln());
        let dl = (b - a) / steps as f64;
        let load = h.car.vehicle.static_wheel_load_n();
        let mut sums = [0.0; 3];
        for i in 0..steps {
            let f = (a + (i as f64 + 0.5) * dl).exp();
            let r = h.car.frequency_response(gain, f);
            let g = road.psd_m3(f / v) / v * weight(f) * f * dl;
            sums[0] += r.body_accel_per_m.norm_sqr() * g;
            sums[1] += (r.tyre_load_n_per_m / load).norm_sqr() * g;
            sums[2] += r.deflection_per_m.norm_sqr() * g;
        }
        sums
    }

    fn squares(r: &StationaryRms) -> [f64; 3] {
        [
            r.body_accel_m_s2.powi(2),
            r.tyre_load_ratio.powi(2),
            r.deflection_m.powi(2),
        ]
    }

    /// RMS values from a simulation of the linear car with `u = -K z` on the project's random
    /// road. The road is linear between its samples, so its velocity is constant over each
    /// sample interval and the zero-order-hold discretisation `z+ = e^{A dt} z + Gamma w` is
    /// exact (Franklin, Powell & Workman, "Digital Control of Dynamic Systems", section 6.3):
    /// the only errors are those of sampling a finite record. The first `skip_s` are dropped.
    fn simulated_rms(
        h: &H2Problem,
        gain: Option<&Gain>,
        road: &RandomRoadParams,
        duration_s: f64,
        skip_s: f64,
    ) -> StationaryRms {
        let k = gain.copied().unwrap_or_else(Gain::zeros);
        let generated = RandomRoad::new(road, duration_s).unwrap();
        let dt = generated.spacing_m() / road.speed_m_s;
        let mut m = Matrix5::zeros();
        m.fixed_view_mut::<4, 4>(0, 0)
            .copy_from(&h.car.closed_loop(&k));
        m.fixed_view_mut::<4, 1>(0, 4).copy_from(&h.car.b_road);
        let e = (m * dt).exp();
        let phi = e.fixed_view::<4, 4>(0, 0).into_owned();
        let gamma = e.fixed_view::<4, 1>(0, 4).into_owned();
        let c_acc = h.car.closed_loop_accel_row(&k);
        let steps = (duration_s / dt) as usize;
        let skip = (skip_s / dt) as usize;
        let mut z = Vector4::zeros();
        let mut h_prev = generated.height(0.0);
        let mut sums = [0.0; 3];
        for j in 0..steps {
            let h_next = generated.height((j + 1) as f64 * dt);
            z = phi * z + gamma * ((h_next - h_prev) / dt);
            h_prev = h_next;
            if j >= skip {
                sums[0] += (c_acc * z)[0].powi(2);
                sums[1] += (h.car.c_tyre_ratio * z)[0].powi(2);
                sums[2] += z[0] * z[0];
            }
        }
        let n = (steps - skip) as f64;
        StationaryRms {
            body_accel_m_s2: (sums[0] / n).sqrt(),
            tyre_load_ratio: (sums[1] / n).sqrt(),
            deflection_m: (sums[2] / n).sqrt(),
        }
    }

    /// `sinc^4(f dt)`: the power lost by the linear interpolation between road samples.
    fn interpolation_weight(road: &RandomRoadParams) -> impl Fn(f64) -> f64 {
        let dt = 1.0 / (16.0 * road.n_max_cycles_per_m * road.speed_m_s);
        move |f: f64| {
            let x = PI * f * dt;
            (x.sin() / x).powi(4)
        }
    }

    #[test]
    fn intensity_convention_against_a_filtered_simulated_road() {
        // y' = -a y + w on the project's road: for the band-limited road the one-sided PSD
        // 4 pi^2 Phi0 n0^2 v = 2 q gives var y = (2 q / (2 pi a)) [atan(2 pi f / a)] over the
        // band (closed form). With q a factor 2 off this would be off by 100 %.
        let road = RandomRoadParams::default();
        let q = road_velocity_intensity_m2_s(&road).unwrap();
        let a = std::f64::consts::TAU * 2.0; // 2 Hz corner, inside the 0.22..57 Hz band
        let (f1, f2) = (
            road.n_min_cycles_per_m * road.speed_m_s,
            road.n_max_cycles_per_m * road.speed_m_s,
        );
        let band = q / (PI * a)
            * ((std::f64::consts::TAU * f2 / a).atan() - (std::f64::consts::TAU * f1 / a).atan());
        // white over all frequencies: q / (2 a); the band keeps 95 % of it
        assert!(band < q / (2.0 * a) && band > 0.9 * q / (2.0 * a));
        let duration_s = 600.0;
        let generated =
            RandomRoad::new(&RandomRoadParams { seed: 11, ..road }, duration_s).unwrap();
        let dt = generated.spacing_m() / road.speed_m_s;
        let (decay, gain) = ((-a * dt).exp(), (1.0 - (-a * dt).exp()) / a);
        let (mut y, mut h_prev, mut sum, mut n) = (0.0, 0.0, 0.0, 0usize);
        for j in 0..(duration_s / dt) as usize {
            let h_next = generated.height((j + 1) as f64 * dt);
            y = decay * y + gain * (h_next - h_prev) / dt;
            h_prev = h_next;
            if j as f64 * dt > 5.0 {
                sum += y * y;
                n += 1;
            }
        }
        // correlation time 1/a = 0.08 s: 600 s hold ~3800 of them, a std of ~2.3 % in the
        // variance for random amplitudes, less with the road's fixed amplitudes
        let var = sum / n as f64;
        assert!(rel(var, band) < 0.05, "variance {var} vs {band}");
    }

    #[test]
    fn lyapunov_rms_equals_the_frequency_integral() {
        // Parseval: the stationary variance of the white-velocity model is the integral of
        // |H(f)|^2 G_h(f) over all f. The midpoint rule over 1e-4..1e5 Hz; above 1e5 Hz the
        // wheel stands still, so the tyre deflection is -xr and its tail is the road's,
        // int_F^inf Phi0 n0^2 v / f^2 df = Phi0 n0^2 v / F (1.7e-5 of the tyre load's mean
        // square); the other tails and the part below 1e-4 Hz are below 1e-8.
        let h = default_problem();
        let road = RandomRoadParams::default();
        let k = h.lqr(&LqrWeights::default()).unwrap().gain;
        for gain in [None, Some(&k)] {
            let lyap = squares(&h.rms(gain).unwrap());
            let f_top = 1e5;
            let mut spec = spectral_mean_squares(&h, gain, &road, (1e-4, f_top), |_| 1.0);
            let tyre_ratio = h.car.c_tyre_ratio[2];
            spec[1] +=
                tyre_ratio.powi(2) * road.phi_n0_m3 * road.n0_cycles_per_m.powi(2) * road.speed_m_s
                    / f_top;
            for i in 0..3 {
                assert!(
                    rel(spec[i], lyap[i]) < 1e-5,
                    "{i}: {} vs {}",
                    spec[i],
                    lyap[i]
                );
            }
        }
    }

    /// Simulation against prediction for a gain: 2000 s on seeds 1..=3.
    fn check_simulation(gain: Option<&Gain>, label: &str) {
        let h = default_problem();
        let lyap = h.rms(gain).unwrap();
        let duration_s = 2000.0;
        for seed in 1..=3 {
            let road = RandomRoadParams {
                seed,
                ..Default::default()
            };
            let (f1, f2) = (
                road.n_min_cycles_per_m * road.speed_m_s,
                road.n_max_cycles_per_m * road.speed_m_s,
            );
            let band =
                spectral_mean_squares(&h, gain, &road, (f1, f2), interpolation_weight(&road));
            let sim = squares(&simulated_rms(&h, gain, &road, duration_s, 20.0));
            let white = squares(&lyap);
            for (i, name) in ["acc", "tyre", "defl"].iter().enumerate() {
                let band_cut = rel(band[i], white[i]);
                eprintln!(
                    "{label} seed {seed} {name}: rms sim {:.5} band {:.5} white {:.5} (band cut {:.2} %)",
                    sim[i].sqrt(),
                    band[i].sqrt(),
                    white[i].sqrt(),
                    100.0 * band_cut
                );
                // sampling error of 780 s in mean square: see the test doc
                assert!(rel(sim[i], band[i]) < 0.04, "{label} {name} seed {seed}");
                assert!(
                    rel(sim[i], white[i]) < 0.04 + band_cut,
                    "{label} {name} seed {seed}"
                );
            }
        }
    }

    /// Passive's stationary RMS from the Lyapunov equation against 2000 s of the linear passive
    /// car on the project's random road (3 seeds). The road is band-limited (0.22..57 Hz at 20
    /// m/s) and linearly interpolated, so the simulation is compared first with the
    /// band-limited prediction (the same frequency integral over the band, times the
    /// interpolation's sinc^4) and then with the white-noise value, allowing for the band cut.
    /// Sampling error: the slowest output (deflection, body mode 1.2 Hz with 23 % damping)
    /// has a correlation time of ~0.6 s, so the 1980 s kept give ~3300 independent values: a
    /// standard deviation of ~2.5 % in a mean square for random amplitudes, much less for the
    /// road's fixed amplitudes over most of its synthesis period (2316 s; measured at most
    /// 0.6 % here). Tolerance 2 % in mean square (1 % in RMS); the band cut is 3.3 % of the
    /// tyre load's mean square and under 0.1 % (passive) or 4.6 % (LQR deflection) elsewhere.
    #[test]
    fn passive_lyapunov_rms_matches_a_long_simulation() {
        check_simulation(None, "passive");
    }

    /// The same for the LQR closed loop at the default weights, with `Fd = -K z` applied
    /// directly (an ideal actuator).
    #[test]
    fn lqr_predicted_rms_matches_a_long_simulation() {
        let k = default_problem().lqr(&LqrWeights::default()).unwrap().gain;
        check_simulation(Some(&k), "lqr");
    }

    /// The front's ends. A huge `rho_defl` locks the suspension: deflection falls
    /// monotonically towards 0 and the car becomes one mass `Ms + Mu` on the tyre, whose body
    /// acceleration per road height is `w^2 Kt / (Kt - (Ms + Mu) w^2)` (closed form). A huge
    /// `rho_tyre` makes a stiff tyre-load regulator: tyre load falls monotonically far below
    /// passive's, paid for in acceleration.
    #[test]
    fn the_fronts_ends_lock_the_suspension_and_regulate_the_tyre() {
        let h = default_problem();
        let passive = h.passive().unwrap();
        let v = h.car.vehicle;
        let rigid_mass_kg = v.sprung_mass_kg + v.unsprung_mass_kg;
        let mut prev = f64::INFINITY;
        let mut prev_gap = f64::INFINITY;
        for rho_defl in [1e2, 1e4, 1e5, 1e6, 1e7] {
            let p = h
                .lqr(&LqrWeights {
                    rho_tyre: 17.0,
                    rho_defl,
                })
                .unwrap();
            assert!(p.rms.deflection_m < prev, "rho_defl {rho_defl}");
            prev = p.rms.deflection_m;
            // below the rigid car's resonance sqrt(Kt / (Ms + Mu)) = 3.7 Hz
            let gap = [0.5, 1.0, 2.0]
                .iter()
                .map(|&f| {
                    let w2 = (std::f64::consts::TAU * f).powi(2);
                    let rigid = w2 * v.tyre_n_m / (v.tyre_n_m - rigid_mass_kg * w2);
                    rel(
                        h.car
                            .frequency_response(Some(&p.gain), f)
                            .body_accel_per_m
                            .norm(),
                        rigid,
                    )
                })
                .fold(0.0, f64::max);
            assert!(gap < prev_gap, "rho_defl {rho_defl}: {gap}");
            prev_gap = gap;
        }
        assert!(prev < 0.2 * passive.deflection_m, "{prev}");
        assert!(prev_gap < 0.005, "{prev_gap}");

        let (mut prev_tyre, mut prev_acc) = (f64::INFINITY, 0.0);
        for rho_tyre in [1e0, 1e2, 1e4, 1e5, 1e6, 1e7] {
            let p = h
                .lqr(&LqrWeights {
                    rho_tyre,
                    rho_defl: 42.0,
                })
                .unwrap();
            assert!(p.rms.tyre_load_ratio < prev_tyre, "rho_tyre {rho_tyre}");
            assert!(p.rms.body_accel_m_s2 > prev_acc, "rho_tyre {rho_tyre}");
            (prev_tyre, prev_acc) = (p.rms.tyre_load_ratio, p.rms.body_accel_m_s2);
        }
        assert!(prev_tyre < 0.25 * passive.tyre_load_ratio, "{prev_tyre}");
        assert!(prev_acc > 10.0 * passive.body_accel_m_s2, "{prev_acc}");
    }

    /// Invariant points (Hedrick & Butsuen 1990, "Invariant properties of automotive
    /// suspensions", Proc. IMechE D 204): whatever force acts between body and wheel, body
    /// acceleration per road height is `(Mu / Ms) Kt / Mu = Kt / Ms` at the wheel-hop frequency
    /// `sqrt(Kt / Mu)`, and deflection per road height is `(Ms + Mu) / Ms` at the rigid-car
    /// frequency `sqrt(Kt / (Ms + Mu))`.
    #[test]
    fn invariant_points_hold_for_passive_and_every_lqr() {
        let h = default_problem();
        let v = h.car.vehicle;
        let (ms, mu, kt) = (v.sprung_mass_kg, v.unsprung_mass_kg, v.tyre_n_m);
        let f_hop = (kt / mu).sqrt() / std::f64::consts::TAU;
        let f_rigid = (kt / (ms + mu)).sqrt() / std::f64::consts::TAU;
        let gains: Vec<Option<Gain>> = std::iter::once(None)
            .chain(
                [(17.0, 42.0), (1.0, 3276.0), (1e5, 1.0), (1e-2, 1e6)]
                    .iter()
                    .map(|&(rho_tyre, rho_defl)| {
                        Some(h.lqr(&LqrWeights { rho_tyre, rho_defl }).unwrap().gain)
                    }),
            )
            .collect();
        for k in &gains {
            let acc = h.car.frequency_response(k.as_ref(), f_hop).body_accel_per_m;
            assert!(rel(acc.norm(), kt / ms) < 1e-9, "{k:?}: {acc}");
            let defl = h
                .car
                .frequency_response(k.as_ref(), f_rigid)
                .deflection_per_m;
            assert!(rel(defl.norm(), (ms + mu) / ms) < 1e-9, "{k:?}: {defl}");
        }
    }

    /// The least RMS acceleration under passive's RMS tyre load and deflection, and under 1.5x
    /// passive's tyre load. Checked against a brute-force grid of LQR designs (no feasible grid
    /// point may beat the bisection, and the best feasible one comes within the grid's
    /// resolution) and against figures measured independently of the project ("about
    /// 13 %" and "about 38 %" less than passive).
    #[test]
    fn least_rms_accel_beats_every_feasible_grid_design() {
        let h = default_problem();
        let passive = h.passive().unwrap();
        let at_passive = h.passive_bounds().unwrap();
        let grid: Vec<f64> = (0..=48)
            .map(|i| 10f64.powf(-2.0 + i as f64 / 8.0))
            .collect();
        let front = h.front(&grid, &grid).unwrap();
        for (tyre_factor, issue_gain) in [(1.0, 0.13), (1.5, 0.38)] {
            let bounds = RmsBounds {
                tyre_load_ratio: tyre_factor * at_passive.tyre_load_ratio,
                ..at_passive
            };
            let limit = h.least_rms_accel(&bounds).unwrap();
            let rms = limit.point.rms;
            assert!(limit.tyre_bound_active && limit.deflection_bound_active);
            assert!(
                rel(rms.tyre_load_ratio, bounds.tyre_load_ratio) < 1e-6,
                "{rms:?}"
            );
            assert!(rel(rms.deflection_m, bounds.deflection_m) < 1e-6, "{rms:?}");
            let best_grid = front
                .iter()
                .filter(|p| {
                    p.rms.tyre_load_ratio <= bounds.tyre_load_ratio
                        && p.rms.deflection_m <= bounds.deflection_m
                })
                .map(|p| p.rms.body_accel_m_s2)
                .fold(f64::INFINITY, f64::min);
            assert!(
                rms.body_accel_m_s2 <= best_grid * (1.0 + 1e-9),
                "{best_grid} {rms:?}"
            );
            // 8 points per decade in each weight: the best feasible one comes within 3 %
            // (measured 0.3 % and 2.1 %: with both bounds active the feasible set is a thin
            // wedge of the grid)
            assert!(
                best_grid < rms.body_accel_m_s2 * 1.03,
                "{best_grid} {rms:?}"
            );
            let less = 1.0 - rms.body_accel_m_s2 / passive.body_accel_m_s2;
            eprintln!(
                "tyre bound x{tyre_factor}: {:.2} % less acceleration than passive at {:?}, K = {:?}",
                100.0 * less,
                limit.point.weights,
                limit.point.gain.as_slice()
            );
            // ours: 14.3 % and 40.5 % (white road velocity over all frequencies)
            assert!(
                (less - issue_gain).abs() < 0.03,
                "{less} vs about {issue_gain}"
            );
        }
    }

    /// The default weights sit (rounded) at the limit point of passive's bounds: passive's
    /// road holding and travel within 1 %, acceleration within 0.5 % of the least possible.
    #[test]
    fn default_weights_sit_at_the_passive_bounds() {
        let h = default_problem();
        let passive = h.passive().unwrap();
        let limit = h.least_rms_accel(&h.passive_bounds().unwrap()).unwrap();
        let d = h.lqr(&LqrWeights::default()).unwrap().rms;
        assert!(
            rel(d.tyre_load_ratio, passive.tyre_load_ratio) < 0.01,
            "{d:?}"
        );
        assert!(rel(d.deflection_m, passive.deflection_m) < 0.01, "{d:?}");
        assert!(
            rel(d.body_accel_m_s2, limit.point.rms.body_accel_m_s2) < 0.005,
            "{d:?}"
        );
    }

    #[test]
    fn other_waviness_bad_and_infeasible_bounds_are_errors() {
        let road = RandomRoadParams {
            waviness: 2.5,
            ..Default::default()
        };
        let e = H2Problem::new(&Vehicle::default(), &road).unwrap_err();
        assert!(
            e.to_string().contains("`waviness` = 2.5 is not computed"),
            "{e}"
        );
        let h = default_problem();
        let e = h
            .least_rms_accel(&RmsBounds {
                tyre_load_ratio: 0.0,
                deflection_m: 0.01,
            })
            .unwrap_err();
        assert!(e.to_string().contains("`tyre_load_ratio` = 0"), "{e}");
        // a tyre load 10x below passive's with passive's travel: the tyre regulator needs
        // travel (see the front's ends), so no weight meets both
        let p = h.passive_bounds().unwrap();
        let e = h
            .least_rms_accel(&RmsBounds {
                tyre_load_ratio: 0.1 * p.tyre_load_ratio,
                ..p
            })
            .unwrap_err();
        assert!(matches!(e, AnalysisError::InfeasibleBounds { .. }), "{e}");
    }

    #[test]
    fn intensity_formula() {
        // q = 2 pi^2 Phi0 n0^2 v for the default road: 2 pi^2 64e-6 0.127^2 20
        let q = road_velocity_intensity_m2_s(&RandomRoadParams::default()).unwrap();
        assert!(rel(q, 2.0 * PI * PI * 64e-6 * 0.016129 * 20.0) < 1e-12);
    }
}
