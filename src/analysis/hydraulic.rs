//! The H2 limit of the hydraulic plant: the quarter car with Alleyne & Hedrick's
//! electro-hydraulic actuator ([`crate::model`], eqs. (4)-(5); IEEE TCST 3(1), 1995) linearized
//! about its static equilibrium, with the valve command as its input and a third RMS bound on
//! that command. [`super::limit`] is the same question for an ideal force actuator.
//!
//! # The linear model
//! State `z = [xs - xu, vs, xu - xr, vu, Fa / F0, xv / X0]`: the four states of
//! [`super::linear`], then the force in units of [`FORCE_SCALE_N`] (1 kN) and the spool position
//! in units of [`SPOOL_SCALE_M`] (1 mm), which keep the entries of `A` within 1e-3..1e4 for the
//! Kronecker-form solves. Inputs: the road velocity `w` [m/s] and the valve command `u` [V].
//! The static equilibrium is `Fa = 0, xv = 0` (the spring carries the weight; the model's states
//! are deviations from it), where the orifice term of eq. (5),
//! `gamma_s Ap xv ssqrt(Psup - sgn(xv) Fa / Ap)`, has the derivative `gamma_s Ap sqrt(Psup)` in
//! `xv` and 0 in `Fa` (its `Fa` dependence is `-|xv| Fa / (2 Ap sqrt(Psup))`, of second order).
//! So
//!
//! ```text
//! dFa/dt = -sigma Ap^2 (vs - vu) - beta Fa + gamma_s Ap sqrt(Psup) xv      (5), linearized
//! dxv/dt = (-xv + Kc u) / tau                                                (4)
//! ```
//!
//! and `Fa` acts on the body (`+Fa / Ms`) and on the wheel (`-Fa / Mu`) as in eqs. (8), (10).
//! The closed valve is not the passive car: the oil column is a spring of `sigma Ap^2`
//! (5.1e6 N/m, 300 Ks) in series with the leak `beta`, so with `u = 0` the car stands on a nearly
//! rigid strut. The linearization holds while the load pressure `|Fa| / Ap` stays small against
//! `Psup`: at 1 kN it is 29 % of the default supply, which lowers the orifice gain by 16 %.
//!
//! # The limit under a valve bound
//! Minimising `E[acc^2]` subject to `E[tyre^2] <= a`, `E[defl^2] <= b` and `E[u^2] <= c` is, as
//! in [`super::limit`], a convex problem whose Lagrangian is the LQR cost
//! `acc^2 + rho_tyre tyre^2 + rho_defl defl^2 + rho_valve u^2`. The body acceleration has no
//! feedthrough from `u` (the force is a state now), so without the valve term `R = 0` and the
//! problem is singular: its infimum is the ideal actuator's limit (a loop of growing gain makes
//! `Fa` any force wanted), approached but never reached. With the valve bound the optimum is the
//! LQR design of `rho_valve > 0`, found by three nested one-dimensional searches in `ln rho`:
//! `rho_valve` outermost (the valve bound), then `rho_defl`, then `rho_tyre`, each for the weight
//! where its bound holds with equality (each RMS value falls as its weight grows: the dual is
//! concave). A bound that holds at the smallest weight searched is inactive. Each search finds
//! the root of `ln(RMS / bound)` by the Illinois variant of regula falsi (Dowell & Jarratt, BIT
//! 11, 1971), superlinear on these smooth monotone functions: about 10 designs per level, where
//! the bisection of [`super::limit`] would take about 40 per level, 64 000 per limit point.
//! The default valve bound is `u_max / 3`: a Gaussian command of that RMS stays within `+-u_max`
//! 99.7 % of the time.

use super::AnalysisError;
use super::limit::{RHO_MAX, RHO_MIN, RmsBounds, StationaryRms, road_velocity_intensity_m2_s};
use super::lyapunov::solve_lyapunov;
use super::riccati::{Care, CareSolution};
use crate::model::{Actuator, GRAVITY_M_S2, Vehicle};
use crate::road::RandomRoadParams;
use nalgebra::{DMatrix, RowVector6, SMatrix, Vector6};

/// Number of states of the linear hydraulic model.
pub const N_HYDRAULIC: usize = 6;
/// The unit of the force state, F0 [N].
pub const FORCE_SCALE_N: f64 = 1e3;
/// The unit of the spool state, X0 [m].
pub const SPOOL_SCALE_M: f64 = 1e-3;
/// Smallest valve weight searched [(m/s^2)^2 / V^2]: below it the RMS valve command exceeds
/// 20 V on the default car and road, far beyond any valve's stroke.
pub const RHO_VALVE_MIN: f64 = 1e-9;
/// Largest valve weight searched; a valve bound that needs more is infeasible.
pub const RHO_VALVE_MAX: f64 = 1e7;
/// A search stops when the weight is known to this relative width, or its RMS value is within
/// this relative distance below its bound.
const REL_TOL: f64 = 1e-10;
/// Designs per search before it falls back to halving the bracket (never reached in the tests).
const MAX_SECANT_STEPS: usize = 60;

type Matrix6 = SMatrix<f64, 6, 6>;

/// The quarter car with its hydraulic actuator linearized at the static equilibrium,
/// `dz/dt = A z + B_w w + B_u u` (module doc for the state and its units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearHydraulicCar {
    /// System matrix A.
    pub a: Matrix6,
    /// Road-velocity input column B_w (`[0, 0, -1, 0, 0, 0]`).
    pub b_road: Vector6<f64>,
    /// Valve input column B_u: `Kc / (tau X0)` on the spool state [1/(V s)].
    pub b_valve: Vector6<f64>,
    /// Body acceleration [m/s^2] as a row of the state (no feedthrough from u).
    pub c_accel: RowVector6<f64>,
    /// Dynamic tyre load ratio `Kt (xu - xr) / ((Ms + Mu) g)` [-] as a row of the state.
    pub c_tyre_ratio: RowVector6<f64>,
    /// Suspension deflection `xs - xu` [m] as a row of the state.
    pub c_deflection: RowVector6<f64>,
    /// The vehicle the matrices were built from.
    pub vehicle: Vehicle,
    /// The actuator they were built from.
    pub actuator: Actuator,
}

impl LinearHydraulicCar {
    /// The model of `vehicle` with `actuator` (module doc).
    pub fn new(vehicle: &Vehicle, actuator: &Actuator) -> Self {
        let (ms, mu) = (vehicle.sprung_mass_kg, vehicle.unsprung_mass_kg);
        let (ks, cs, kt) = (vehicle.spring_n_m, vehicle.damping_n_s_m, vehicle.tyre_n_m);
        let ap = actuator.piston_area_m2;
        let s2 = actuator.sigma * ap * ap;
        let orifice = actuator.gamma_s * ap * actuator.supply_pressure_pa.sqrt();
        let beta = actuator.beta_1_s;
        let tau = actuator.valve_time_constant_s;
        let (f0, x0) = (FORCE_SCALE_N, SPOOL_SCALE_M);
        #[rustfmt::skip]
        let a = Matrix6::from_row_slice(&[
            0.0,      1.0,       0.0,      -1.0,      0.0,      0.0,
            -ks / ms, -cs / ms,  0.0,      cs / ms,   f0 / ms,  0.0,
            0.0,      0.0,       0.0,      1.0,       0.0,      0.0,
            ks / mu,  cs / mu,   -kt / mu, -cs / mu,  -f0 / mu, 0.0,
            0.0,      -s2 / f0,  0.0,      s2 / f0,   -beta,    orifice * x0 / f0,
            0.0,      0.0,       0.0,      0.0,       0.0,      -1.0 / tau,
        ]);
        let static_load_n = (ms + mu) * GRAVITY_M_S2;
        let mut b_valve = Vector6::zeros();
        b_valve[5] = actuator.valve_gain_m_v / (tau * x0);
        Self {
            a,
            b_road: Vector6::new(0.0, 0.0, -1.0, 0.0, 0.0, 0.0),
            b_valve,
            c_accel: a.row(1).into_owned(),
            c_tyre_ratio: RowVector6::new(0.0, 0.0, kt / static_load_n, 0.0, 0.0, 0.0),
            c_deflection: RowVector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            vehicle: *vehicle,
            actuator: *actuator,
        }
    }

    /// A gain of the scaled state as one of the physical state `[xs - xu, vs, xu - xr, vu, Fa,
    /// xv]` [V/m, V s/m, V/m, V s/m, V/N, V/m].
    pub fn physical_gain(gain: &RowVector6<f64>) -> RowVector6<f64> {
        let mut k = *gain;
        k[4] /= FORCE_SCALE_N;
        k[5] /= SPOOL_SCALE_M;
        k
    }
}

/// The three weights of the hydraulic LQR cost, relative to body acceleration squared.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydraulicWeights {
    /// Weight of the squared dynamic tyre load ratio [(m/s^2)^2].
    pub rho_tyre: f64,
    /// Weight of the squared suspension deflection [1/s^4].
    pub rho_defl: f64,
    /// Weight of the squared valve command [(m/s^2)^2 / V^2], > 0.
    pub rho_valve: f64,
}

/// Upper bounds on the RMS tyre load ratio, the RMS deflection and the RMS valve command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydraulicBounds {
    /// The bounds of the ideal actuator's problem.
    pub rms: RmsBounds,
    /// Bound on the RMS valve command [V], finite and > 0.
    pub valve_v: f64,
}

/// One LQR design of the hydraulic plant with its stationary RMS values.
#[derive(Debug, Clone, PartialEq)]
pub struct HydraulicPoint {
    /// The weights.
    pub weights: HydraulicWeights,
    /// Gain of `u = -K z` on the physical state ([`LinearHydraulicCar::physical_gain`]).
    pub gain: RowVector6<f64>,
    /// Stationary RMS body acceleration, tyre load ratio and deflection.
    pub rms: StationaryRms,
    /// Stationary RMS valve command [V].
    pub rms_valve_v: f64,
}

/// The least RMS acceleration of the hydraulic plant under [`HydraulicBounds`].
#[derive(Debug, Clone, PartialEq)]
pub struct HydraulicLimitPoint {
    /// The bounds asked for.
    pub bounds: HydraulicBounds,
    /// The optimal design; `point.rms.body_accel_m_s2` is the limit.
    pub point: HydraulicPoint,
    /// Whether the valve bound is active (its weight above [`RHO_VALVE_MIN`]).
    pub valve_bound_active: bool,
}

/// The H2 problem of the hydraulic plant on one random road.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydraulicH2Problem {
    /// The linear model.
    pub car: LinearHydraulicCar,
    /// Road-velocity intensity q [m^2/s] ([`road_velocity_intensity_m2_s`]).
    pub road_intensity_m2_s: f64,
}

impl HydraulicH2Problem {
    /// The problem of `vehicle` with `actuator` on `road` (w = 2 required).
    pub fn new(
        vehicle: &Vehicle,
        actuator: &Actuator,
        road: &RandomRoadParams,
    ) -> Result<Self, AnalysisError> {
        Ok(Self {
            car: LinearHydraulicCar::new(vehicle, actuator),
            road_intensity_m2_s: road_velocity_intensity_m2_s(road)?,
        })
    }

    /// Stationary RMS values with `u = -K z` on the scaled state.
    fn rms_scaled(&self, k: &RowVector6<f64>) -> Result<(StationaryRms, f64), AnalysisError> {
        let car = &self.car;
        let a_cl = car.a - car.b_valve * k;
        let noise = car.b_road * car.b_road.transpose() * self.road_intensity_m2_s;
        let x = solve_lyapunov(&dyn6(a_cl.as_slice(), 6), &dyn6(noise.as_slice(), 6))?;
        let x = Matrix6::from_column_slice(x.as_slice());
        let ms = |c: &RowVector6<f64>| (c * x * c.transpose())[0].max(0.0).sqrt();
        Ok((
            StationaryRms {
                body_accel_m_s2: ms(&car.c_accel),
                tyre_load_ratio: ms(&car.c_tyre_ratio),
                deflection_m: ms(&car.c_deflection),
            },
            ms(k),
        ))
    }

    /// The LQR design of `weights` and its stationary RMS values.
    ///
    /// The Riccati equation is solved from the matrix sign function
    /// ([`Care::solve_by_sign_function`]) with a continuation in the valve weight where that
    /// fails: Newton-Kleinman from the closed valve loses every digit here (module doc of
    /// [`super::riccati`]).
    ///
    /// # Errors
    /// An invalid weight; a Riccati failure.
    pub fn lqr(&self, weights: &HydraulicWeights) -> Result<HydraulicPoint, AnalysisError> {
        for (name, value) in [
            ("rho_tyre", weights.rho_tyre),
            ("rho_defl", weights.rho_defl),
            ("rho_valve", weights.rho_valve),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(AnalysisError::InvalidParameter {
                    name,
                    value,
                    rule: "finite and > 0",
                });
            }
        }
        let car = &self.car;
        let (ca, ct, cd) = (
            car.c_accel.transpose(),
            car.c_tyre_ratio.transpose(),
            car.c_deflection.transpose(),
        );
        let q = ca * ca.transpose()
            + ct * ct.transpose() * weights.rho_tyre
            + cd * cd.transpose() * weights.rho_defl;
        let care = Care {
            a: dyn6(car.a.as_slice(), 6),
            b: dyn6(car.b_valve.as_slice(), 1),
            q: dyn6(q.as_slice(), 6),
            r: DMatrix::from_element(1, 1, weights.rho_valve),
            n: DMatrix::zeros(6, 1),
        };
        let riccati = solve_care(&care)?;
        let k = RowVector6::from_iterator(riccati.k.iter().copied());
        let (rms, rms_valve_v) = self.rms_scaled(&k)?;
        Ok(HydraulicPoint {
            weights: *weights,
            gain: LinearHydraulicCar::physical_gain(&k),
            rms,
            rms_valve_v,
        })
    }

    /// The least RMS body acceleration of any causal controller of the linearized hydraulic
    /// plant under `bounds`, by the nested searches of the module doc.
    ///
    /// # Errors
    /// Invalid bounds; [`AnalysisError::InfeasibleValveBound`] when no weights in the searched
    /// ranges meet the three bounds (e.g. a valve bound too small to pass the flow that the
    /// deflection bound needs); Riccati failures as in [`Self::lqr`].
    pub fn least_rms_accel(
        &self,
        bounds: &HydraulicBounds,
    ) -> Result<HydraulicLimitPoint, AnalysisError> {
        for (name, value) in [
            ("tyre_load_ratio", bounds.rms.tyre_load_ratio),
            ("deflection_m", bounds.rms.deflection_m),
            ("valve_v", bounds.valve_v),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(AnalysisError::InvalidParameter {
                    name,
                    value,
                    rule: "a finite RMS bound > 0",
                });
            }
        }
        let b = bounds.rms;
        let design = |rho_tyre, rho_defl, rho_valve| {
            self.lqr(&HydraulicWeights {
                rho_tyre,
                rho_defl,
                rho_valve,
            })
        };
        let tyre = |rho_defl: f64, rho_valve: f64| {
            find_weight(
                (RHO_MIN, RHO_MAX),
                |rho| design(rho, rho_defl, rho_valve),
                |p| p.rms.tyre_load_ratio / b.tyre_load_ratio,
            )
        };
        let defl = |rho_valve: f64| {
            find_weight(
                (RHO_MIN, RHO_MAX),
                |rho| tyre(rho, rho_valve),
                |p| p.rms.deflection_m / b.deflection_m,
            )
        };
        let point = find_weight((RHO_VALVE_MIN, RHO_VALVE_MAX), defl, |p| {
            p.rms_valve_v / bounds.valve_v
        })?;
        let within = |value: f64, bound: f64| value <= bound * (1.0 + 1e-6);
        let feasible = within(point.rms.tyre_load_ratio, b.tyre_load_ratio)
            && within(point.rms.deflection_m, b.deflection_m)
            && within(point.rms_valve_v, bounds.valve_v);
        if !feasible {
            return Err(AnalysisError::InfeasibleValveBound {
                tyre_load_ratio: b.tyre_load_ratio,
                deflection_m: b.deflection_m,
                valve_v: bounds.valve_v,
            });
        }
        Ok(HydraulicLimitPoint {
            bounds: *bounds,
            valve_bound_active: point.weights.rho_valve > RHO_VALVE_MIN,
            point,
        })
    }
}

/// The stabilizing solution of the CARE of a valve weight: from the matrix sign function
/// ([`Care::solve_by_sign_function`]), or where that start is not stabilizing (the Hamiltonian's
/// eigenvalues near 0 from the slow leak mode are then below its resolution) by Newton-Kleinman
/// from the solution of a ten times costlier valve, found the same way: any stabilizing gain
/// starts Newton-Kleinman, and one of a nearby weight keeps its iterates well conditioned.
fn solve_care(care: &Care) -> Result<CareSolution, AnalysisError> {
    match care.solve_by_sign_function() {
        Ok(solution) => Ok(solution),
        Err(_) if care.r[(0, 0)] < RHO_VALVE_MAX => {
            let costlier = Care {
                r: &care.r * 10.0,
                ..care.clone()
            };
            care.solve_from(&solve_care(&costlier)?.k)
        }
        Err(e) => Err(e),
    }
}

fn dyn6(m: &[f64], cols: usize) -> DMatrix<f64> {
    DMatrix::from_column_slice(N_HYDRAULIC, cols, m)
}

/// The smallest weight in `range` whose design has `ratio <= 1` (its RMS value over its bound;
/// `ratio` must fall as the weight grows), by the Illinois method on `ln ratio` in `ln rho`.
/// Returns the design at the low end if it is within its bound already and at the high end if
/// even that is over; otherwise the feasible end of the final bracket.
fn find_weight<P>(
    (lo, hi): (f64, f64),
    design: impl Fn(f64) -> Result<P, AnalysisError>,
    ratio: impl Fn(&P) -> f64,
) -> Result<P, AnalysisError> {
    let excess = |p: &P| ratio(p).ln();
    let lo_point = design(lo)?;
    let mut f_a = excess(&lo_point);
    if f_a <= 0.0 {
        return Ok(lo_point);
    }
    let mut best = design(hi)?;
    let mut h_best = excess(&best);
    if h_best > 0.0 {
        return Ok(best);
    }
    // f_a, f_b: the ends' values as the secant sees them (Illinois halves the one that stays)
    let mut f_b = h_best;
    let (mut a, mut b) = (lo.ln(), hi.ln());
    // which end moved last: -1 the infeasible end a, +1 the feasible end b
    let mut side = 0;
    for step in 0.. {
        if b - a <= REL_TOL || h_best > -REL_TOL {
            break;
        }
        let secant = b - f_b * (b - a) / (f_b - f_a);
        let inside = secant > a && secant < b && step < MAX_SECANT_STEPS;
        let x = if inside { secant } else { 0.5 * (a + b) };
        let p = design(x.exp())?;
        let h = excess(&p);
        if h > 0.0 {
            a = x;
            f_a = h;
            if side == -1 {
                f_b *= 0.5;
            }
            side = -1;
        } else {
            b = x;
            f_b = h;
            h_best = h;
            best = p;
            if side == 1 {
                f_a *= 0.5;
            }
            side = 1;
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests;
