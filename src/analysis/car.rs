//! The linear half and full car with an ideal force actuator at every corner, its centralized
//! LQR, its frequency response, and the half car's H2 limit with the wheelbase delay.
//!
//! # The model
//! The equations of [`crate::model::car`] with `Fa_i = u_i` (an ideal actuator per corner) are
//! linear: `dx/dt = A x + B u + E xr` with the state
//! `x = [z, vz, theta, omega_theta, (phi, omega_phi), xu_1, vu_1, ..., xu_C, vu_C]` (the car's
//! state without the actuators' `Fa, xv`), the corners' forces `u` and the road heights `xr`
//! under the wheels.
//!
//! A white road velocity makes absolute positions drift like a random walk, so the stationary
//! analyses use the state *relative to the road*: `x_rel = x - R xr`, with each wheel measured
//! from the road under it and the body from the plane through the road heights (for the half
//! car the line through its two road heights, exact; for the full car the least-squares plane
//! through four). When the road under the car is such a plane (always for the half car),
//! `A R + E = 0`: the car displaced with the road feels no force, and
//!
//! ```text
//! dx_rel/dt = A x_rel + B u - R w,   w = dxr/dt
//! ```
//!
//! the counterpart of the quarter car's [`super::linear`] (whose `z` is this with C = 1).
//!
//! # The LQR of the whole car
//! The cost is the stationary mean of
//!
//! ```text
//! J = a_seat^2 + (k_pitch theta'')^2 + (k_roll phi'')^2
//!     + rho_tyre sum_i tyre_i^2 + rho_defl sum_i defl_i^2 + rho_force sum_i (u_i / Ms_i)^2
//! ```
//!
//! `a_seat` the seat's vertical acceleration, `k_pitch = 0.40`, `k_roll = 0.63` m/rad the
//! factors of ISO 2631-1:1997 Table 1 that the seat's point vibration total value `a_v` uses
//! ([`crate::metrics::car`]; here without the frequency weightings), `tyre_i` the corner's
//! dynamic tyre load over its static wheel load and `defl_i` its suspension deflection (the
//! quarter car's [`super::lqr`] terms at every corner, with its weights). The accelerations are
//! outputs with feedthrough, so the CARE has the cross term of [`super::riccati`]. On the full
//! car the forces' warp pattern (`u_fl - u_fr - u_rl + u_rr`) moves no part of the body and the
//! accelerations alone do not weight it; `rho_force` (default [`FULL_CAR_RHO_FORCE`], 0 for the
//! half car) makes `R` positive definite. The gain does not depend on the road (certainty
//! equivalence, Anderson & Moore 1990 section 3.4): it is the regulator's of the car on a road at
//! rest, applied to `x_rel`.
//!
//! # The half car's H2 limit with the wheelbase delay
//! On one track at speed `v` the rear wheel's road velocity is the front's `tau = L / v` later.
//! The delay is the Pade approximant of [`super::pade`] (`n` states driven by the front road
//! velocity), so the half car on the road is a finite state-space system driven by one white
//! noise, and [`HalfCarH2`] gives its stationary RMS values (Lyapunov) for passive, for a gain on
//! the car's states (the centralized LQR, which ignores what the front wheel has seen) and for
//! the full-information optimum: the LQR of the car together with the delay's states. That
//! optimum is the least cost of any causal controller that knows the car's state (its tyre
//! deflections give the road under the front wheel, so it may remember the road the rear wheel
//! is about to meet): the half car's H2 limit, with the wheelbase preview in it. The least RMS
//! seat vibration under bounds on the corners' RMS tyre load and deflection follows by the
//! duality of [`super::limit`].

use super::AnalysisError;
use super::limit::{RmsBounds, StationaryRms, least_under_bounds_in, road_velocity_intensity_m2_s};
use super::lyapunov::solve_lyapunov;
use super::pade::PadeDelay;
use super::riccati::{Care, CareSolution};
use crate::metrics::car::{K_PITCH_M_RAD, K_ROLL_M_RAD};
use crate::model::Vehicle;
use crate::model::car::{Car, CornerPlace};
use crate::road::RandomRoadParams;
use nalgebra::{Complex, DMatrix, DVector};

/// `rho_force` of the full car's LQR by default: each corner's force weighted as an
/// acceleration of its static sprung mass, 1e-4 of the body's acceleration (enough to make the
/// warp pattern's weight positive; the gains move by under 0.1 % between 1e-4 and 1e-5, see the
/// tests).
pub const FULL_CAR_RHO_FORCE: f64 = 1e-4;

/// The linear car (module doc): `dx/dt = A x + B u + E xr` and its performance outputs, each a
/// row of the state plus a feedthrough of the forces.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearCar {
    /// Number of corners C (2 or 4).
    pub corners: usize,
    /// Body states (4 without roll, 6 with).
    pub body_states: usize,
    /// System matrix A (n x n).
    pub a: DMatrix<f64>,
    /// Force input B (n x C) [1/kg, 1/(kg m) entries].
    pub b_force: DMatrix<f64>,
    /// Road-height input E (n x C).
    pub e_road: DMatrix<f64>,
    /// The state that follows the road, R (n x C): `x_rel = x - R xr`.
    pub follow: DMatrix<f64>,
    /// Heave, pitch and roll accelerations (3 x n), and their feedthrough (3 x C).
    pub c_body_accel: DMatrix<f64>,
    /// See [`Self::c_body_accel`].
    pub d_body_accel: DMatrix<f64>,
    /// Seat acceleration (1 x n) and its feedthrough (1 x C).
    pub c_seat: DMatrix<f64>,
    /// See [`Self::c_seat`].
    pub d_seat: DMatrix<f64>,
    /// Each corner's dynamic tyre load ratio `Kt (xu - xr) / ((Ms + Mu) g)` of `x_rel` (C x n).
    pub c_tyre_ratio: DMatrix<f64>,
    /// Each corner's suspension deflection `zs - xu` (C x n).
    pub c_deflection: DMatrix<f64>,
    /// Each corner's static sprung mass Ms [kg].
    pub corner_mass_kg: Vec<f64>,
    /// Each corner's static wheel load `(Ms + Mu) g` [N].
    pub wheel_load_n: Vec<f64>,
}

impl LinearCar {
    /// The linear model of `car` (its actuators ignored: every corner an ideal force).
    pub fn new<const C: usize>(car: &Car<C>) -> Self {
        let roll = C == 4;
        let nb = if roll { 6 } else { 4 };
        let n = nb + 2 * C;
        let (mass, pitch_inertia) = car.model_mass_inertia();
        let roll_inertia = car.body.roll_inertia_kg_m2;
        let places = CornerPlace::of::<C>();
        let (xu, vu) = (|c: usize| nb + 2 * c, |c: usize| nb + 2 * c + 1);
        // each strut's force on the body F_i = f_i x + u_i
        let struts: Vec<(DVector<f64>, (f64, f64), Vehicle)> = (0..C)
            .map(|c| {
                let v = car.corners[c].vehicle;
                let (lx, ly) = car.body.levers_m(places[c], roll);
                let (ks, cs) = (v.spring_n_m, v.damping_n_s_m);
                let mut f = DVector::zeros(n);
                f[0] = -ks;
                f[1] = -cs;
                f[2] = -ks * lx;
                f[3] = -cs * lx;
                if roll {
                    f[4] = -ks * ly;
                    f[5] = -cs * ly;
                }
                f[xu(c)] = ks;
                f[vu(c)] = cs;
                (f, (lx, ly), v)
            })
            .collect();
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, C);
        let mut e = DMatrix::zeros(n, C);
        // the body's acceleration rows: (row, 1 / mass or inertia, which lever arm)
        let mut body_rows = vec![(1, 1.0 / mass, 0), (3, 1.0 / pitch_inertia, 1)];
        if roll {
            body_rows.push((5, 1.0 / roll_inertia, 2));
        }
        for k in (0..nb).step_by(2) {
            a[(k, k + 1)] = 1.0;
        }
        for &(row, inv, lever) in &body_rows {
            for (c, (f, (lx, ly), _)) in struts.iter().enumerate() {
                let arm = [1.0, *lx, *ly][lever];
                for j in 0..n {
                    a[(row, j)] += inv * arm * f[j];
                }
                b[(row, c)] = inv * arm;
            }
        }
        for (c, (f, _, v)) in struts.iter().enumerate() {
            let inv = 1.0 / v.unsprung_mass_kg;
            a[(xu(c), vu(c))] = 1.0;
            for j in 0..n {
                a[(vu(c), j)] = -inv * f[j];
            }
            a[(vu(c), xu(c))] -= inv * v.tyre_n_m;
            b[(vu(c), c)] = -inv;
            e[(vu(c), c)] = inv * v.tyre_n_m;
        }
        // the body from the (least-squares) plane through the road heights
        let levers = DMatrix::from_fn(C, if roll { 3 } else { 2 }, |c, j| match j {
            0 => 1.0,
            1 => struts[c].1.0,
            _ => struts[c].1.1,
        });
        let fit = (levers.transpose() * &levers)
            .try_inverse()
            .expect("the axles are apart and the track is wide")
            * levers.transpose();
        let mut follow = DMatrix::zeros(n, C);
        for c in 0..C {
            follow[(0, c)] = fit[(0, c)];
            follow[(2, c)] = fit[(1, c)];
            if roll {
                follow[(4, c)] = fit[(2, c)];
            }
            follow[(xu(c), c)] = 1.0;
        }
        let accel_rows: Vec<usize> = if roll { vec![1, 3, 5] } else { vec![1, 3] };
        let mut c_body = DMatrix::zeros(3, n);
        let mut d_body = DMatrix::zeros(3, C);
        for (i, &row) in accel_rows.iter().enumerate() {
            c_body.set_row(i, &a.row(row));
            d_body.set_row(i, &b.row(row));
        }
        let (sx, sy) = car.body.seat_levers_m(roll);
        let seat = DMatrix::from_row_slice(1, 3, &[1.0, sx, sy]);
        let corner_mass_kg: Vec<f64> = (0..C)
            .map(|c| car.corners[c].vehicle.sprung_mass_kg)
            .collect();
        let wheel_load_n: Vec<f64> = (0..C)
            .map(|c| car.corners[c].vehicle.static_wheel_load_n())
            .collect();
        let mut c_tyre = DMatrix::zeros(C, n);
        let mut c_defl = DMatrix::zeros(C, n);
        for c in 0..C {
            c_tyre[(c, xu(c))] = struts[c].2.tyre_n_m / wheel_load_n[c];
            let (lx, ly) = struts[c].1;
            c_defl[(c, 0)] = 1.0;
            c_defl[(c, 2)] = lx;
            if roll {
                c_defl[(c, 4)] = ly;
            }
            c_defl[(c, xu(c))] = -1.0;
        }
        Self {
            corners: C,
            body_states: nb,
            c_seat: &seat * &c_body,
            d_seat: &seat * &d_body,
            a,
            b_force: b,
            e_road: e,
            follow,
            c_body_accel: c_body,
            d_body_accel: d_body,
            c_tyre_ratio: c_tyre,
            c_deflection: c_defl,
            corner_mass_kg,
            wheel_load_n,
        }
    }

    /// Number of states n.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    /// The performance outputs of the cost of `weights` (module doc) as `y = C x + D u`, each
    /// row scaled by the square root of its weight.
    pub(crate) fn weighted_outputs(&self, weights: &CarLqrWeights) -> (DMatrix<f64>, DMatrix<f64>) {
        let (n, c) = (self.states(), self.corners);
        let rows = 3 + 3 * c;
        let mut cy = DMatrix::zeros(rows, n);
        let mut dy = DMatrix::zeros(rows, c);
        cy.set_row(0, &self.c_seat.row(0));
        dy.set_row(0, &self.d_seat.row(0));
        for (i, k) in [(1, weights.k_pitch_m_rad), (2, weights.k_roll_m_rad)] {
            cy.set_row(i, &(self.c_body_accel.row(i) * k));
            dy.set_row(i, &(self.d_body_accel.row(i) * k));
        }
        let (st, sd, sf) = (
            weights.rho_tyre.sqrt(),
            weights.rho_defl.sqrt(),
            weights.rho_force.sqrt(),
        );
        for i in 0..c {
            cy.set_row(3 + i, &(self.c_tyre_ratio.row(i) * st));
            cy.set_row(3 + c + i, &(self.c_deflection.row(i) * sd));
            dy[(3 + 2 * c + i, i)] = sf / self.corner_mass_kg[i];
        }
        (cy, dy)
    }

    /// The CARE of the LQR of `weights` (module doc).
    pub fn care(&self, weights: &CarLqrWeights) -> Care {
        let (cy, dy) = self.weighted_outputs(weights);
        Care {
            a: self.a.clone(),
            b: self.b_force.clone(),
            q: cy.transpose() * &cy,
            r: dy.transpose() * &dy,
            n: cy.transpose() * &dy,
        }
    }

    /// Heave, pitch and roll accelerations, the seat's, and each corner's tyre load and
    /// deflection per unit road height at `f_hz` under the loop `u = -K x_rel` (`None`:
    /// passive), for the road heights `heights` at the wheels (phasors: 1 for a wheel on the
    /// sine, 0 for one on a flat road, `e^{-jw tau}` for a wheel `tau` behind).
    pub fn frequency_response(
        &self,
        gain: Option<&DMatrix<f64>>,
        f_hz: f64,
        heights: &[Complex<f64>],
    ) -> CarFrequencyResponse {
        let (n, c) = (self.states(), self.corners);
        assert_eq!(heights.len(), c);
        let zero = DMatrix::zeros(c, n);
        let k = gain.unwrap_or(&zero);
        let cx = |m: &DMatrix<f64>| m.map(Complex::from);
        let jw = Complex::new(0.0, std::f64::consts::TAU * f_hz);
        let xr = DMatrix::from_column_slice(c, 1, heights);
        // x = x_rel + R xr; u = -K x_rel; jw x = A x + B u + E xr
        // => (jw I - A + B K) x_rel = (A R + E - jw R) xr
        let a_cl = &self.a - &self.b_force * k;
        let lhs = DMatrix::<Complex<f64>>::identity(n, n) * jw - cx(&a_cl);
        let rhs = (cx(&(&self.a * &self.follow + &self.e_road)) - cx(&self.follow) * jw) * &xr;
        let x_rel = lhs
            .lu()
            .solve(&rhs)
            .expect("jw I - A_cl is regular: the loop has no pole on the imaginary axis");
        let u = -(cx(k) * &x_rel);
        let x = &x_rel + cx(&self.follow) * &xr;
        let accel = cx(&self.c_body_accel) * &x + cx(&self.d_body_accel) * &u;
        let seat = cx(&self.c_seat) * &x + cx(&self.d_seat) * &u;
        let tyre = cx(&self.c_tyre_ratio) * &x_rel;
        let defl = cx(&self.c_deflection) * &x;
        CarFrequencyResponse {
            f_hz,
            heave_per_m: accel[0],
            pitch_per_m: accel[1],
            roll_per_m: accel[2],
            seat_per_m: seat[0],
            tyre_load_n_per_m: (0..c).map(|i| tyre[i] * self.wheel_load_n[i]).collect(),
            deflection_per_m: (0..c).map(|i| defl[i]).collect(),
        }
    }
}

/// Complex gains of the car from road height at one frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct CarFrequencyResponse {
    /// Frequency [Hz].
    pub f_hz: f64,
    /// Heave acceleration at the centre of mass per road height [(m/s^2)/m].
    pub heave_per_m: Complex<f64>,
    /// Pitch acceleration per road height [(rad/s^2)/m].
    pub pitch_per_m: Complex<f64>,
    /// Roll acceleration per road height [(rad/s^2)/m] (0 for the half car).
    pub roll_per_m: Complex<f64>,
    /// The seat's vertical acceleration per road height [(m/s^2)/m].
    pub seat_per_m: Complex<f64>,
    /// Each corner's dynamic tyre load per road height [N/m].
    pub tyre_load_n_per_m: Vec<Complex<f64>>,
    /// Each corner's suspension deflection per road height [m/m].
    pub deflection_per_m: Vec<Complex<f64>>,
}

/// The weights of the car's LQR cost (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarLqrWeights {
    /// Weight of every corner's squared tyre load ratio (the quarter car's `rho_tyre`).
    pub rho_tyre: f64,
    /// Weight of every corner's squared deflection [1/s^4] (the quarter car's `rho_defl`).
    pub rho_defl: f64,
    /// Factor of the pitch acceleration [m/rad] (ISO 2631-1 Table 1: 0.40).
    pub k_pitch_m_rad: f64,
    /// Factor of the roll acceleration [m/rad] (ISO 2631-1 Table 1: 0.63).
    pub k_roll_m_rad: f64,
    /// Weight of each force as an acceleration of its corner's static sprung mass.
    pub rho_force: f64,
}

impl CarLqrWeights {
    /// The quarter car's two weights on a car of `corners` corners, with the ISO factors and
    /// the model's default `rho_force`.
    pub fn new(rho_tyre: f64, rho_defl: f64, corners: usize) -> Self {
        Self {
            rho_tyre,
            rho_defl,
            k_pitch_m_rad: K_PITCH_M_RAD,
            k_roll_m_rad: K_ROLL_M_RAD,
            rho_force: if corners == 4 {
                FULL_CAR_RHO_FORCE
            } else {
                0.0
            },
        }
    }

    pub(crate) fn validate(&self) -> Result<(), AnalysisError> {
        for (name, value) in [("rho_tyre", self.rho_tyre), ("rho_defl", self.rho_defl)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(AnalysisError::InvalidParameter {
                    name,
                    value,
                    rule: "finite and > 0",
                });
            }
        }
        for (name, value) in [
            ("k_pitch_m_rad", self.k_pitch_m_rad),
            ("k_roll_m_rad", self.k_roll_m_rad),
            ("rho_force", self.rho_force),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(AnalysisError::InvalidParameter {
                    name,
                    value,
                    rule: "finite and >= 0",
                });
            }
        }
        Ok(())
    }
}

/// The centralized LQR of a car: `u = -K x_rel` and the Riccati solution behind it.
#[derive(Debug, Clone, PartialEq)]
pub struct CarLqrDesign {
    /// The gain K (C x n) on `x_rel` (module doc).
    pub gain: DMatrix<f64>,
    /// The Riccati solution.
    pub riccati: CareSolution,
}

/// The centralized LQR of `car` for `weights`, by Newton-Kleinman from the passive car.
///
/// # Errors
/// Invalid weights, or a Riccati failure (not expected for valid weights and a car with
/// positive parameters).
pub fn car_lqr_design(
    car: &LinearCar,
    weights: &CarLqrWeights,
) -> Result<CarLqrDesign, AnalysisError> {
    car_lqr_design_on(car, weights, &vec![true; car.corners])
}

/// [`car_lqr_design`] with forces at the corners where `active` is true only (an axle without
/// actuators has none): the LQR of those inputs, the other corners' rows of the gain 0.
///
/// # Errors
/// As [`car_lqr_design`]; no active corner is an invalid parameter.
pub fn car_lqr_design_on(
    car: &LinearCar,
    weights: &CarLqrWeights,
    active: &[bool],
) -> Result<CarLqrDesign, AnalysisError> {
    weights.validate()?;
    let columns = active_columns(active)?;
    let full = car.care(weights);
    let care = Care {
        b: full.b.select_columns(&columns),
        r: full.r.select_rows(&columns).select_columns(&columns),
        n: full.n.select_columns(&columns),
        ..full
    };
    let riccati = care.solve_from(&DMatrix::zeros(columns.len(), car.states()))?;
    let mut gain = DMatrix::zeros(car.corners, car.states());
    for (i, &c) in columns.iter().enumerate() {
        gain.set_row(c, &riccati.k.row(i));
    }
    Ok(CarLqrDesign { gain, riccati })
}

/// The indices of the corners with an actuator, the force inputs a design keeps.
///
/// # Errors
/// No active corner is an invalid parameter.
pub(crate) fn active_columns(active: &[bool]) -> Result<Vec<usize>, AnalysisError> {
    let columns: Vec<usize> = (0..active.len()).filter(|&c| active[c]).collect();
    if columns.is_empty() {
        return Err(AnalysisError::InvalidParameter {
            name: "active corners",
            value: 0.0,
            rule: "at least one corner with an actuator",
        });
    }
    Ok(columns)
}

/// The Pade order of the wheelbase delay by default: the limit of the default half car moves
/// by 2e-7 of its value from order 10 to 16 (4e-5 from 8; tested).
pub const DEFAULT_PADE_ORDER: usize = 10;

/// The weights the half car's limit searches (the quarter car's [`super::limit::RHO_MIN`] ..
/// [`super::limit::RHO_MAX`] narrowed): at the quarter car's extremes the optimum's slowest
/// pole, the body floating on a cheap deflection, comes within 1e-3 1/s of the imaginary axis
/// (-4.3e-3 1/s at rho_tyre = 1e7, rho_defl = 1e-4 without the delay), where the Lyapunov
/// solves of the augmented system lose it. The passive bounds' weights lie well inside.
pub const HALF_CAR_RHO_RANGE: (f64, f64) = (1e-2, 1e6);

/// Stationary RMS values of the half car on the random road.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfCarRms {
    /// The seat's RMS vertical acceleration [m/s^2].
    pub seat_accel_m_s2: f64,
    /// RMS pitch acceleration [rad/s^2].
    pub pitch_accel_rad_s2: f64,
    /// The seat's unweighted vibration total `sqrt(E[a_seat^2] + k_pitch^2 E[theta''^2])`
    /// [m/s^2] (the a_v of ISO 2631-1 without its frequency weightings).
    pub vibration_total_m_s2: f64,
    /// Each corner's RMS tyre load ratio (front, rear).
    pub tyre_load_ratio: [f64; 2],
    /// Each corner's RMS deflection [m].
    pub deflection_m: [f64; 2],
}

impl HalfCarRms {
    /// The quadratic mean over the corners of the tyre load ratio and the deflection, and the
    /// vibration total as the "acceleration": what the bounds of the limit bound.
    pub fn as_stationary(&self) -> StationaryRms {
        let qm = |v: [f64; 2]| ((v[0] * v[0] + v[1] * v[1]) / 2.0).sqrt();
        StationaryRms {
            body_accel_m_s2: self.vibration_total_m_s2,
            tyre_load_ratio: qm(self.tyre_load_ratio),
            deflection_m: qm(self.deflection_m),
        }
    }
}

/// A design of the half car on the delayed road: its gain on the augmented state and its
/// stationary RMS values.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfCarPoint {
    /// The weights designed for.
    pub weights: CarLqrWeights,
    /// The gain (2 x (8 + n)) on `[x_rel, delay states]`.
    pub gain: DMatrix<f64>,
    /// The stationary RMS values.
    pub rms: HalfCarRms,
}

/// The half car on the random road with the wheelbase delay as a Pade approximant (module
/// doc).
#[derive(Debug, Clone, PartialEq)]
pub struct HalfCarH2 {
    /// The linear half car.
    pub car: LinearCar,
    /// The delay's approximant.
    pub delay: PadeDelay,
    /// The road velocity's intensity q [m^2/s] ([`super::limit`]).
    pub road_intensity_m2_s: f64,
    /// The ISO factor of the pitch acceleration in the vibration total [m/rad].
    pub k_pitch_m_rad: f64,
}

impl HalfCarH2 {
    /// The half car `car` on `road` (w = 2) at its speed, the rear wheel `wheelbase / speed`
    /// behind, the delay as the `[pade_order/pade_order]` approximant.
    ///
    /// # Errors
    /// A road the limit does not cover ([`road_velocity_intensity_m2_s`]); a bad order.
    pub fn new(
        car: &Car<2>,
        road: &RandomRoadParams,
        pade_order: usize,
    ) -> Result<Self, AnalysisError> {
        let q = road_velocity_intensity_m2_s(road)?;
        let delay_s = car.body.wheelbase_m() / road.speed_m_s;
        Ok(Self {
            car: LinearCar::new(car),
            delay: PadeDelay::new(pade_order, delay_s)?,
            road_intensity_m2_s: q,
            k_pitch_m_rad: K_PITCH_M_RAD,
        })
    }

    /// States of the augmented system.
    fn states(&self) -> usize {
        self.car.states() + self.delay.order
    }

    /// `d[x_rel; xp]/dt = A [x_rel; xp] + B u + G w_front` (module doc).
    fn augmented(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let (n, np) = (self.car.states(), self.delay.order);
        let na = n + np;
        let r = &self.car.follow;
        let (rf, rr) = (r.column(0), r.column(1));
        let mut a = DMatrix::zeros(na, na);
        a.view_mut((0, 0), (n, n)).copy_from(&self.car.a);
        // the rear road velocity w_r = Cp xp + Dp w_f enters as -R_r w_r
        a.view_mut((0, n), (n, np))
            .copy_from(&(-(rr * &self.delay.c)));
        a.view_mut((n, n), (np, np)).copy_from(&self.delay.a);
        let mut b = DMatrix::zeros(na, 2);
        b.view_mut((0, 0), (n, 2)).copy_from(&self.car.b_force);
        let mut g = DMatrix::zeros(na, 1);
        g.view_mut((0, 0), (n, 1))
            .copy_from(&(-(rf + rr * self.delay.d)));
        g.view_mut((n, 0), (np, 1)).copy_from(&self.delay.b);
        (a, b, g)
    }

    /// The LQR CARE of the augmented system (the outputs read the car's states only).
    fn care(&self, weights: &CarLqrWeights) -> Care {
        let (a, b, _) = self.augmented();
        let base = self.car.care(weights);
        let (n, na) = (self.car.states(), self.states());
        let mut q = DMatrix::zeros(na, na);
        q.view_mut((0, 0), (n, n)).copy_from(&base.q);
        let mut nn = DMatrix::zeros(na, 2);
        nn.view_mut((0, 0), (n, 2)).copy_from(&base.n);
        Care {
            a,
            b,
            q,
            r: base.r,
            n: nn,
        }
    }

    /// Stationary RMS values under `u = -K [x_rel; xp]` (`K` 2 x (8 + n)).
    ///
    /// # Errors
    /// An unstable loop ([`AnalysisError::SingularLyapunov`] or a non-finite covariance).
    pub fn rms(&self, gain: &DMatrix<f64>) -> Result<HalfCarRms, AnalysisError> {
        let (a, b, g) = self.augmented();
        let a_cl = &a - &b * gain;
        let x = solve_lyapunov(&a_cl, &(&g * g.transpose() * self.road_intensity_m2_s))?;
        let (n, na) = (self.car.states(), self.states());
        let pad = |m: &DMatrix<f64>| {
            let mut p = DMatrix::zeros(m.nrows(), na);
            p.view_mut((0, 0), (m.nrows(), n)).copy_from(m);
            p
        };
        // an output C x + D u = (C - D K) x_aug
        let var = |c: &DMatrix<f64>, d: Option<&DMatrix<f64>>| -> DVector<f64> {
            let row = match d {
                Some(d) => pad(c) - d * gain,
                None => pad(c),
            };
            (&row * &x * row.transpose()).diagonal()
        };
        let seat = var(&self.car.c_seat, Some(&self.car.d_seat))[0];
        let body = var(&self.car.c_body_accel, Some(&self.car.d_body_accel));
        let tyre = var(&self.car.c_tyre_ratio, None);
        let defl = var(&self.car.c_deflection, None);
        let pitch = body[1];
        let rms = HalfCarRms {
            seat_accel_m_s2: seat.sqrt(),
            pitch_accel_rad_s2: pitch.sqrt(),
            vibration_total_m_s2: (seat + self.k_pitch_m_rad.powi(2) * pitch).sqrt(),
            tyre_load_ratio: [tyre[0].sqrt(), tyre[1].sqrt()],
            deflection_m: [defl[0].sqrt(), defl[1].sqrt()],
        };
        let all = [
            rms.vibration_total_m_s2,
            rms.tyre_load_ratio[0],
            rms.deflection_m[1],
        ];
        if all.iter().all(|v| v.is_finite()) {
            Ok(rms)
        } else {
            Err(AnalysisError::SingularLyapunov {
                spectral_abscissa: super::lyapunov::spectral_abscissa(&a_cl),
            })
        }
    }

    /// The gain on the augmented state of a gain on the car's states only (the delay's states
    /// unread).
    pub fn car_only(&self, gain: &DMatrix<f64>) -> DMatrix<f64> {
        let mut k = DMatrix::zeros(2, self.states());
        k.view_mut((0, 0), (2, self.car.states())).copy_from(gain);
        k
    }

    /// The passive half car.
    pub fn passive(&self) -> Result<HalfCarRms, AnalysisError> {
        self.rms(&DMatrix::zeros(2, self.states()))
    }

    /// The centralized LQR of the car's states (which ignores the road between the axles).
    pub fn lqr(&self, weights: &CarLqrWeights) -> Result<HalfCarPoint, AnalysisError> {
        let design = car_lqr_design(&self.car, weights)?;
        let gain = self.car_only(&design.gain);
        Ok(HalfCarPoint {
            weights: *weights,
            rms: self.rms(&gain)?,
            gain,
        })
    }

    /// The full-information optimum of `weights`: the LQR of the car and the delay's states.
    pub fn optimum(&self, weights: &CarLqrWeights) -> Result<HalfCarPoint, AnalysisError> {
        weights.validate()?;
        let riccati = self
            .care(weights)
            .solve_from(&DMatrix::zeros(2, self.states()))?;
        let gain = riccati.k;
        Ok(HalfCarPoint {
            weights: *weights,
            rms: self.rms(&gain)?,
            gain,
        })
    }

    /// The passive car's corner-mean RMS tyre load and deflection, as bounds.
    pub fn passive_bounds(&self) -> Result<RmsBounds, AnalysisError> {
        let p = self.passive()?.as_stationary();
        Ok(RmsBounds {
            tyre_load_ratio: p.tyre_load_ratio,
            deflection_m: p.deflection_m,
        })
    }

    /// The least RMS seat vibration total of any causal controller whose corners' quadratic-
    /// mean RMS tyre load and deflection stay within `bounds` (the duality of
    /// [`super::limit`], the weights shared by the corners, searched in
    /// [`HALF_CAR_RHO_RANGE`]).
    ///
    /// # Errors
    /// Invalid or infeasible bounds; a Riccati failure.
    pub fn least_vibration(&self, bounds: &RmsBounds) -> Result<HalfCarPoint, AnalysisError> {
        least_under_bounds_in(
            bounds,
            HALF_CAR_RHO_RANGE,
            |rho_tyre, rho_defl| self.optimum(&CarLqrWeights::new(rho_tyre, rho_defl, 2)),
            |p: &HalfCarPoint| p.rms.as_stationary(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::lqr::{LqrWeights, lqr_design};
    use crate::model::car::{Body, CarDynamics};
    use crate::model::{Actuation, Actuator, Dynamics};

    fn half(body: Body) -> Car<2> {
        Car::new(body, [Vehicle::default(); 2], Some(Actuator::default()))
    }

    fn full() -> Car<4> {
        let mut corners = [Vehicle::default(); 4];
        corners[2].spring_n_m *= 1.3;
        corners[3].spring_n_m *= 1.3;
        let body = Body {
            front_axle_m: 1.2,
            rear_axle_m: 1.5,
            seat_ahead_m: 0.3,
            ..Body::default()
        };
        Car::new(body, corners, Some(Actuator::default()))
    }

    /// The derivative of [`CarDynamics`] with ideal actuators at a state, as the linear
    /// model's state and the forces.
    fn check_against_dynamics<const C: usize>(car: &Car<C>)
    where
        CarDynamics<f64, C>: Dynamics<f64, Input = [f64; C], Heights = [f64; C]>,
    {
        let lin = LinearCar::new(car);
        let dynamics = CarDynamics::of(car, Actuation::Ideal);
        let nb = lin.body_states;
        let full_n = nb + 4 * C;
        let mut x = <<CarDynamics<f64, C> as Dynamics<f64>>::State as crate::numeric::States<
            f64,
        >>::splat(0.0);
        let mut xl = DVector::zeros(lin.states());
        let mut u = [0.0; C];
        let mut road = [0.0; C];
        for i in 0..full_n {
            let v = 0.01 * ((i * 7 + 3) % 11) as f64 - 0.05;
            if i < nb {
                x[i] = v;
                xl[i] = v;
            } else {
                let (c, k) = ((i - nb) / 4, (i - nb) % 4);
                match k {
                    0 | 1 => {
                        x[i] = v;
                        xl[nb + 2 * c + k] = v;
                    }
                    2 => {
                        u[c] = 300.0 * (c as f64 + 1.0) - 500.0;
                        x[i] = u[c];
                    }
                    _ => {}
                }
            }
        }
        for (c, r) in road.iter_mut().enumerate() {
            *r = 0.003 * c as f64 - 0.002;
        }
        let dx = dynamics.derivative(&x, [0.0; C], road);
        let dl = &lin.a * &xl
            + &lin.b_force * DVector::from_row_slice(&u)
            + &lin.e_road * DVector::from_row_slice(&road);
        for i in 0..nb {
            assert!(
                (dx[i] - dl[i]).abs() <= 1e-12 * (1.0 + dx[i].abs()),
                "body {i}"
            );
        }
        for c in 0..C {
            for k in 0..2 {
                let (a, b) = (dx[nb + 4 * c + k], dl[nb + 2 * c + k]);
                assert!(
                    (a - b).abs() <= 1e-12 * (1.0 + a.abs()),
                    "corner {c} state {k}"
                );
            }
        }
        // the seat row is the dynamics' seat acceleration
        let seat = dynamics.body_accel_m_s2(&x);
        let ls = (&lin.c_seat * &xl + &lin.d_seat * DVector::from_row_slice(&u))[0];
        assert!((seat - ls).abs() <= 1e-12 * (1.0 + seat.abs()));
    }

    #[test]
    fn the_linear_car_is_the_simulated_car_with_ideal_actuators() {
        check_against_dynamics(&half(Body::default()));
        check_against_dynamics(&full());
    }

    #[test]
    fn a_car_moved_with_a_plane_road_feels_no_force() {
        let h = LinearCar::new(&half(Body::default()));
        assert!((&h.a * &h.follow + &h.e_road).norm() < 1e-9);
        // the full car: a plane road (heave, pitch, roll of the road) is followed exactly;
        // a warped one is not
        let f = LinearCar::new(&full());
        let body = full().body;
        let plane = |z: f64, th: f64, ph: f64| {
            DVector::from_iterator(
                4,
                CornerPlace::of::<4>().iter().map(|&p| {
                    let (lx, ly) = body.levers_m(p, true);
                    z + lx * th + ly * ph
                }),
            )
        };
        let m = &f.a * &f.follow + &f.e_road;
        assert!((&m * plane(0.01, 0.002, -0.003)).norm() < 1e-9);
        assert!((&m * DVector::from_row_slice(&[1.0, -1.0, -1.0, 1.0])).norm() > 1.0);
    }

    #[test]
    fn a_decoupled_half_car_has_the_quarter_cars_lqr_at_each_corner() {
        // Iyy = M a b: each corner's force moves only its own corner, Ms = M/2 there. With the
        // seat at the centre of mass, k_pitch = a = b and the corner weights halved, the cost
        // is half the sum of the two quarter cars' costs, so the gain is theirs, corner by
        // corner (in the car's coordinates: xs = z + lx theta at the corner).
        let a = 1.388;
        let body = Body {
            pitch_inertia_kg_m2: 1250.0 * a * a,
            seat_left_m: 0.0,
            ..Body::default()
        };
        let car = half(body);
        let lin = LinearCar::new(&car);
        let q = LqrWeights::default();
        let weights = CarLqrWeights {
            rho_tyre: q.rho_tyre / 2.0,
            rho_defl: q.rho_defl / 2.0,
            k_pitch_m_rad: a,
            k_roll_m_rad: 0.0,
            rho_force: 0.0,
        };
        let k = car_lqr_design(&lin, &weights).unwrap().gain;
        for (c, lx) in [(0usize, -a), (1, a)] {
            let quarter = lqr_design(&car.corners[c].vehicle, &q).unwrap().gain;
            // k1 (zs - xu) + k2 vs + k3 xu + k4 vu, zs = z + lx theta
            let nb = 4;
            let mut want = DVector::zeros(8);
            want[0] = quarter[0];
            want[2] = quarter[0] * lx;
            want[1] = quarter[1];
            want[3] = quarter[1] * lx;
            want[nb + 2 * c] = quarter[2] - quarter[0];
            want[nb + 2 * c + 1] = quarter[3];
            for j in 0..8 {
                let (got, w) = (k[(c, j)], want[j]);
                assert!(
                    (got - w).abs() <= 1e-7 * quarter.norm(),
                    "corner {c} state {j}: {got} vs {w}"
                );
            }
        }
    }

    #[test]
    fn a_car_with_one_active_axle_is_designed_with_its_forces_only() {
        let lin = LinearCar::new(&half(Body::default()));
        let w = CarLqrWeights::new(17.0, 42.0, 2);
        let front = car_lqr_design_on(&lin, &w, &[true, false]).unwrap();
        assert!(front.gain.row(1).iter().all(|&k| k == 0.0));
        assert!(front.riccati.residual_rel < 1e-10);
        // one force does less than two: the cost of the same road is higher
        let both = car_lqr_design(&lin, &w).unwrap();
        assert!(front.riccati.p.trace() > both.riccati.p.trace());
        assert!(car_lqr_design_on(&lin, &w, &[false, false]).is_err());
    }

    #[test]
    fn the_full_cars_force_weight_moves_only_the_warp_of_its_gain() {
        // the forces' heave, pitch and roll patterns (what moves the body) barely move with
        // rho_force; the warp pattern, which only the tyres feel, is what it sets
        let car = full();
        let lin = LinearCar::new(&car);
        let w = CarLqrWeights::new(17.0, 42.0, 4);
        let k1 = car_lqr_design(&lin, &w).unwrap().gain;
        let k2 = car_lqr_design(
            &lin,
            &CarLqrWeights {
                rho_force: 1e-5,
                ..w
            },
        )
        .unwrap()
        .gain;
        let patterns = DMatrix::from_fn(4, 3, |c, j| {
            let (lx, ly) = car.body.levers_m(CornerPlace::of::<4>()[c], true);
            [1.0, lx, ly][j]
        });
        let body = &patterns
            * (patterns.transpose() * &patterns).try_inverse().unwrap()
            * patterns.transpose();
        let change = (&body * (&k1 - &k2)).norm() / (&body * &k1).norm();
        eprintln!(
            "body part {change:e}, all {:e}",
            (&k1 - &k2).norm() / k1.norm()
        );
        assert!(change < 1e-2, "{change}");
        let r = car_lqr_design(&lin, &w).unwrap().riccati;
        assert!(r.residual_rel < 1e-10 && r.closed_loop_abscissa < 0.0);
    }

    #[test]
    fn the_frequency_response_is_the_quarter_cars_on_a_decoupled_car() {
        // a decoupled half car on one wheel's road: that corner's body side moves as the
        // quarter car's body, the other corner not at all (passive)
        let a = 1.388;
        let car = half(Body {
            pitch_inertia_kg_m2: 1250.0 * a * a,
            ..Body::default()
        });
        let lin = LinearCar::new(&car);
        for f in [0.5, 1.3, 9.0, 20.0] {
            let r =
                lin.frequency_response(None, f, &[Complex::new(1.0, 0.0), Complex::new(0.0, 0.0)]);
            let q = crate::analysis::passive_frequency_response(&car.corners[0].vehicle, f);
            // front corner acceleration = heave - a pitch
            let front = r.heave_per_m - r.pitch_per_m * a;
            let rear = r.heave_per_m + r.pitch_per_m * a;
            assert!((front - q.body_accel_per_m).norm() < 1e-9 * q.body_accel_per_m.norm());
            assert!(rear.norm() < 1e-9 * q.body_accel_per_m.norm());
            assert!((r.deflection_per_m[0] - q.deflection_per_m).norm() < 1e-9);
            assert!((r.tyre_load_n_per_m[0] - q.tyre_load_n_per_m).norm() < 1e-6);
        }
    }

    #[test]
    fn the_half_cars_h2_values_match_the_quarter_cars_when_decoupled_and_unlagged() {
        // A decoupled half car on one track: each corner is a quarter car with the road's
        // intensity, the rear one delayed (which does not change a stationary RMS), so passive
        // gives each corner the quarter car's RMS tyre load and deflection
        let a = 1.388;
        let car = half(Body {
            pitch_inertia_kg_m2: 1250.0 * a * a,
            seat_left_m: 0.0,
            ..Body::default()
        });
        let road = RandomRoadParams::default();
        let quarter = crate::analysis::H2Problem::new(&car.corners[0].vehicle, &road)
            .unwrap()
            .passive()
            .unwrap();
        for order in [2, 8] {
            let h = HalfCarH2::new(&car, &road, order).unwrap();
            let p = h.passive().unwrap();
            for c in 0..2 {
                assert!((p.tyre_load_ratio[c] / quarter.tyre_load_ratio - 1.0).abs() < 1e-8);
                assert!((p.deflection_m[c] / quarter.deflection_m - 1.0).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn the_limit_is_below_the_centralized_lqr_and_passive_and_converges_in_the_order() {
        // measured: the limit (seat vibration total at passive's corner-mean tyre load and
        // deflection) is 0.5070 m/s^2 at order 4, 0.451249 at 8, 0.4512323 at 10 and
        // 0.4512322 at 16; passive 0.69282
        let car = half(Body::default());
        let road = RandomRoadParams::default();
        let mut limits = Vec::new();
        for order in [4, 8, 10, 16] {
            let h = HalfCarH2::new(&car, &road, order).unwrap();
            let bounds = h.passive_bounds().unwrap();
            let limit = h.least_vibration(&bounds).unwrap();
            let passive = h.passive().unwrap();
            let w = limit.weights;
            let lqr = h.lqr(&w).unwrap();
            // at the same weights, knowing the road between the axles costs less
            let cost = |r: &HalfCarRms| {
                let s = r.as_stationary();
                s.body_accel_m_s2.powi(2)
                    + 2.0 * w.rho_tyre * s.tyre_load_ratio.powi(2)
                    + 2.0 * w.rho_defl * s.deflection_m.powi(2)
            };
            assert!(cost(&limit.rms) < cost(&lqr.rms), "order {order}");
            assert!(limit.rms.vibration_total_m_s2 < 0.75 * passive.vibration_total_m_s2);
            let s = limit.rms.as_stationary();
            assert!(s.tyre_load_ratio <= bounds.tyre_load_ratio * (1.0 + 1e-6));
            assert!(s.deflection_m <= bounds.deflection_m * (1.0 + 1e-6));
            limits.push(limit.rms.vibration_total_m_s2);
        }
        let rel = |i: usize| (limits[i] / limits[3] - 1.0).abs();
        assert!(rel(0) > 1e-2, "order 4 is visibly off: {}", rel(0));
        assert!(rel(1) < 1e-4, "order 8: {}", rel(1));
        assert!(rel(2) < 1e-6, "order 10: {}", rel(2));
    }
}
