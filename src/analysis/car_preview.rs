//! LQ preview control of the sampled half and full car: each rear wheel previews the road its
//! front wheel has just rolled over (the wheelbase `L` at speed `v` is a preview of
//! `tau = L / v`), and a camera may add the road ahead of the front wheels. The design
//! ([`car_preview_design`]) is the car's with one preview chain per wheel; the stationary RMS
//! values ([`HalfCarPreview`]) are the half car's (on the full car's two tracks the road's warp
//! drifts, [`super::car`]).
//!
//! # The sampled car
//! The linear car of [`super::car`] relative to the road, `dx_rel/dt = A x_rel + B u - R w`,
//! sampled at `Ts` with the forces held over each sample and each wheel's road velocity
//! constant over it (the road linear between samples):
//! `x[k+1] = Phi x[k] + Gu u[k] + Gf w_f[k] + Gr w_r[k]`, `[Phi Gu G] = [I 0 0] exp([[A, B,
//! -R], [0, 0, 0]] Ts)` (Van Loan 1978, IEEE TAC 23(3); as the quarter car's
//! [`super::preview`]). `w_f[k]`, `w_r[k]` are the front and rear wheels' mean road velocities
//! over `[k Ts, (k+1) Ts]`.
//!
//! # The controller
//! The cost per sample is the centralized LQR's ([`super::car`]: seat and pitch accelerations,
//! every corner's tyre load and deflection) with its `Q`, cross term `N` and `R` read at the
//! samples. With the front road velocities `w_f[k .. k+nf-1]` known (a camera, `nf Ts` ahead)
//! and the rear ones `w_r[k .. k+nr-1]` (`nr = floor(tau / Ts) + nf` when the rear takes the
//! front wheel's road, whose velocities over the next `floor(tau / Ts)` samples the front wheel
//! has measured), the optimal control is Tomizuka's preview law on two inputs:
//!
//! ```text
//! u[k] = -K x[k] - sum_{j<nf} Kf_j w_f[k+j] - sum_{j<nr} Kr_j w_r[k+j],
//! Kf_j = M^-1 Gu' (Ac')^j P Gf,   Kr_j = M^-1 Gu' (Ac')^j P Gr,
//! ```
//!
//! `P` the discrete Riccati solution of the car without preview, `M = R + Gu' P Gu`,
//! `K = M^-1 (Gu' P Phi + N')`, `Ac = Phi - Gu K`: the discrete LQ preview law of Tomizuka
//! (ASME J. Dyn. Sys. 98(3), 1976) and Hac (Vehicle System Dynamics 21(1), 1992, section 3)
//! for the quarter car ([`super::preview`]), here with one input per wheel and one preview
//! chain per input (this module's derivation, which the tests check against the augmented
//! Riccati equation: the known road is a disturbance the controller sees, whatever drives it,
//! and the gain of an augmented LQ problem does not depend on its noise input). The gain of
//! the car's states is the
//! one without preview (the Riccati equation does not see the road), and the road ahead enters
//! by the feedforward sums only. This is the structured solution of the augmented problem whose
//! state holds the chain of previewed road velocities; the tests solve that augmented Riccati
//! equation and find the same gains and cost.
//!
//! # The RMS values on the random road
//! On one track `w_r[k] = w_f[k - D]`, `D = floor(tau / Ts)`, and `w_f` is white with variance
//! `sigma^2 = q / Ts` ([`super::limit`]). The closed loop `x[k+1] = Ac x[k] + sum_m g_m
//! w_f[k+m]` is driven by a finite set of taps `m` (`-D` for the rear wheel's road, `0` for the
//! front's, and the feedforward sums), so `x[k] = sum_l h_l w_f[k+l]` with `h_l = g_{l+1} + Ac
//! h_{l+1}` inside the taps and `h_l = Ac^(m0-1-l) h_{m0-1}` before them (`m0` the first tap).
//! The stationary mean square of `y = c x + d u` is `sigma^2 (c~ X c~' + sum_l (c~ h_l - d
//! f_l)^2)`, `c~ = c - d K`, `f_l` the feedforward on `w_f[k+l]` and `X = Ac X Ac' + h h'`
//! (`h = h_{m0-1}`), the quarter car's sums ([`super::preview`]) over a window that reaches
//! back to the rear wheel's road. These are values at the samples; a run measures them over
//! every integration step.
//!
//! # How it relates to the continuous designs
//! Without preview (`nf = nr = 0`) this is the sampled counterpart of the centralized LQR of
//! [`super::car`]; with the rear's preview from the front it approaches, as `Ts -> 0`, the
//! full-information optimum [`super::car::HalfCarH2::optimum`], which knows the road between
//! the axles through the Pade states of the delay (tested).

use super::AnalysisError;
use super::car::{CarLqrWeights, HALF_CAR_RHO_RANGE, HalfCarRms, LinearCar, active_columns};
use super::limit::{RmsBounds, least_under_bounds_in, road_velocity_intensity_m2_s};
use crate::model::car::Car;
use crate::road::RandomRoadParams;
use nalgebra::{DMatrix, DVector};

/// Doubling steps before giving up (quadratic convergence).
const MAX_DOUBLING_STEPS: usize = 100;
/// The doubling stops when the relative change of its iterate is below this.
const DOUBLING_TOL: f64 = 1e-14;

/// The car sampled at `Ts` with a zero-order hold on the forces and on the road velocities
/// (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct SampledCar {
    /// Sample period Ts [s].
    pub ts_s: f64,
    /// State transition `Phi = exp(A Ts)` (n x n).
    pub phi: DMatrix<f64>,
    /// Force input `Gu` (n x C) [per N].
    pub gamma_force: DMatrix<f64>,
    /// Road-velocity input of each wheel `G` (n x C) [s].
    pub gamma_road: DMatrix<f64>,
}

impl SampledCar {
    /// `car` sampled at `ts_s`.
    ///
    /// # Errors
    /// [`AnalysisError::InvalidParameter`] unless `ts_s` is finite and > 0.
    pub fn new(car: &LinearCar, ts_s: f64) -> Result<Self, AnalysisError> {
        if !(ts_s.is_finite() && ts_s > 0.0) {
            return Err(AnalysisError::InvalidParameter {
                name: "ts",
                value: ts_s,
                rule: "a finite sample period > 0 s",
            });
        }
        let (n, c) = (car.states(), car.corners);
        let mut m = DMatrix::zeros(n + 2 * c, n + 2 * c);
        m.view_mut((0, 0), (n, n)).copy_from(&car.a);
        m.view_mut((0, n), (n, c)).copy_from(&car.b_force);
        m.view_mut((0, n + c), (n, c)).copy_from(&(-&car.follow));
        let e = (m * ts_s).exp();
        Ok(Self {
            ts_s,
            phi: e.view((0, 0), (n, n)).into_owned(),
            gamma_force: e.view((0, n), (n, c)).into_owned(),
            gamma_road: e.view((0, n + c), (n, c)).into_owned(),
        })
    }
}

/// The samples of road velocity the controller knows ahead of each axle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PreviewSteps {
    /// Of the front wheel's road (a camera): `nf`.
    pub front: usize,
    /// Of the rear wheel's road: `nr`.
    pub rear: usize,
}

/// A preview LQR of the sampled half car (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct CarPreviewDesign {
    /// The weights designed for.
    pub weights: CarLqrWeights,
    /// The sample period [s].
    pub ts_s: f64,
    /// Feedback gain K (C x n) on `x_rel`; the rows of corners without an actuator are 0.
    pub gain: DMatrix<f64>,
    /// Per wheel (the car's corner order), the gains `K_j` (each C, one per corner's force) on
    /// that wheel's road velocity `j` samples ahead [N s/m]: `Kf_j` at a front wheel, `Kr_j` at
    /// a rear one.
    pub wheel_gains: Vec<Vec<DVector<f64>>>,
    /// The discrete Riccati solution P.
    pub p: DMatrix<f64>,
    /// Relative residual of the Riccati equation at P.
    pub residual_rel: f64,
}

/// The preview LQR of `car` sampled as `sampled`, for `weights`, with forces at the `active`
/// corners only, knowing `steps` of each wheel's road ahead (module doc).
///
/// # Errors
/// Invalid weights, no active corner, or a Riccati equation that does not settle.
pub fn car_preview_design(
    car: &LinearCar,
    sampled: &SampledCar,
    weights: &CarLqrWeights,
    active: &[bool],
    steps: PreviewSteps,
) -> Result<CarPreviewDesign, AnalysisError> {
    weights.validate()?;
    let columns = active_columns(active)?;
    let care = car.care(weights);
    let gu = sampled.gamma_force.select_columns(&columns);
    let r = care.r.select_rows(&columns).select_columns(&columns);
    let nn = care.n.select_columns(&columns);
    let phi = &sampled.phi;
    let p = solve_dare(phi, &gu, &care.q, &nn, &r)?;
    let residual_rel = dare_residual(phi, &gu, &care.q, &nn, &r, &p);
    let m_inv = (&r + gu.transpose() * &p * &gu)
        .try_inverse()
        .ok_or(AnalysisError::SingularInputWeight)?;
    let k_active = &m_inv * (gu.transpose() * &p * phi + nn.transpose());
    let ac = phi - &gu * &k_active;
    let spread = |active_rows: &DMatrix<f64>| {
        let mut full = DMatrix::zeros(car.corners, active_rows.ncols());
        for (i, &c) in columns.iter().enumerate() {
            full.set_row(c, &active_rows.row(i));
        }
        full
    };
    let preview = |wheel: usize, n: usize| -> Vec<DVector<f64>> {
        let mut s = &p * sampled.gamma_road.column(wheel);
        (0..n)
            .map(|_| {
                let k_active = &m_inv * gu.transpose() * &s;
                s = ac.transpose() * &s;
                let mut k = DVector::zeros(car.corners);
                for (i, &c) in columns.iter().enumerate() {
                    k[c] = k_active[i];
                }
                k
            })
            .collect()
    };
    // the front wheels are the first half of the corners (front, rear; fl, fr, rl, rr)
    let wheel_gains = (0..car.corners)
        .map(|w| {
            let n = if w < car.corners / 2 {
                steps.front
            } else {
                steps.rear
            };
            preview(w, n)
        })
        .collect();
    Ok(CarPreviewDesign {
        weights: *weights,
        ts_s: sampled.ts_s,
        gain: spread(&k_active),
        wheel_gains,
        p,
        residual_rel,
    })
}

/// The half car on the random road (w = 2), sampled, the rear wheel on the front's track
/// `D = floor(tau / Ts)` samples later: the stationary RMS values of a preview design.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfCarPreview {
    /// The linear half car.
    pub car: LinearCar,
    /// The car sampled.
    pub sampled: SampledCar,
    /// The wheelbase delay in whole samples, D.
    pub delay_steps: usize,
    /// The road velocity's intensity q [m^2/s].
    pub road_intensity_m2_s: f64,
    /// The ISO factor of the pitch acceleration in the vibration total [m/rad].
    pub k_pitch_m_rad: f64,
}

impl HalfCarPreview {
    /// The half car `car` on `road` at its speed, sampled at `ts_s`.
    ///
    /// # Errors
    /// A road the limit does not cover (w != 2), a bad sample period.
    pub fn new(car: &Car<2>, road: &RandomRoadParams, ts_s: f64) -> Result<Self, AnalysisError> {
        let q = road_velocity_intensity_m2_s(road)?;
        let lin = LinearCar::new(car);
        let sampled = SampledCar::new(&lin, ts_s)?;
        Ok(Self {
            delay_steps: wheelbase_steps(car.body.wheelbase_m() / road.speed_m_s, ts_s),
            car: lin,
            sampled,
            road_intensity_m2_s: q,
            k_pitch_m_rad: crate::metrics::car::K_PITCH_M_RAD,
        })
    }

    /// The preview steps of a camera `front` samples ahead, the rear taking the front wheel's
    /// road (`rear_from_front`) or only the camera's.
    pub fn steps(&self, front: usize, rear_from_front: bool) -> PreviewSteps {
        PreviewSteps {
            front,
            rear: front + if rear_from_front { self.delay_steps } else { 0 },
        }
    }

    /// The design of `weights` with both corners active.
    ///
    /// # Errors
    /// As [`car_preview_design`].
    pub fn design(
        &self,
        weights: &CarLqrWeights,
        steps: PreviewSteps,
    ) -> Result<CarPreviewDesign, AnalysisError> {
        car_preview_design(&self.car, &self.sampled, weights, &[true, true], steps)
    }

    /// The sampled road velocity's variance `sigma^2 = q / Ts` [m^2/s^2].
    pub fn road_variance_m2_s2(&self) -> f64 {
        self.road_intensity_m2_s / self.sampled.ts_s
    }

    /// The stationary RMS values of `design` at the samples (module doc).
    ///
    /// # Errors
    /// An unstable loop.
    pub fn rms(&self, design: &CarPreviewDesign) -> Result<HalfCarRms, AnalysisError> {
        let w = self.weights_of(design)?;
        let sigma2 = self.road_variance_m2_s2();
        let car = &self.car;
        let ms = |c: &DMatrix<f64>, d: Option<&DMatrix<f64>>, row: usize| {
            let zero = DMatrix::zeros(1, car.corners);
            let d = d.map_or(zero, |d| d.rows(row, 1).into_owned());
            sigma2 * w.mean_square(&c.rows(row, 1).into_owned(), &d)
        };
        let seat = ms(&car.c_seat, Some(&car.d_seat), 0);
        let pitch = ms(&car.c_body_accel, Some(&car.d_body_accel), 1);
        let tyre = |i| ms(&car.c_tyre_ratio, None, i).max(0.0).sqrt();
        let defl = |i| ms(&car.c_deflection, None, i).max(0.0).sqrt();
        Ok(HalfCarRms {
            seat_accel_m_s2: seat.max(0.0).sqrt(),
            pitch_accel_rad_s2: pitch.max(0.0).sqrt(),
            vibration_total_m_s2: (seat + self.k_pitch_m_rad.powi(2) * pitch).max(0.0).sqrt(),
            tyre_load_ratio: [tyre(0), tyre(1)],
            deflection_m: [defl(0), defl(1)],
        })
    }

    /// The least RMS seat vibration total of any controller sampled at `Ts` that knows the
    /// car's state, the road between the axles and a camera's `front` samples ahead, with the
    /// corners' quadratic-mean RMS tyre load and deflection within `bounds`: the preview LQR at
    /// the weights of the duality of [`super::limit`] (searched in [`HALF_CAR_RHO_RANGE`]), and
    /// its RMS values. `front = 0` is the sampled counterpart of
    /// [`super::car::HalfCarH2::least_vibration`].
    ///
    /// # Errors
    /// Invalid or infeasible bounds; a Riccati failure.
    pub fn least_vibration(
        &self,
        bounds: &RmsBounds,
        front: usize,
    ) -> Result<(CarPreviewDesign, HalfCarRms), AnalysisError> {
        least_under_bounds_in(
            bounds,
            HALF_CAR_RHO_RANGE,
            |rho_tyre, rho_defl| {
                let d = self.design(
                    &CarLqrWeights::new(rho_tyre, rho_defl, 2),
                    self.steps(front, true),
                )?;
                let rms = self.rms(&d)?;
                Ok((d, rms))
            },
            |(_, rms): &(CarPreviewDesign, HalfCarRms)| rms.as_stationary(),
        )
    }

    /// The stationary mean cost per sample of `design` on the road, `E[J]` (module doc).
    ///
    /// # Errors
    /// An unstable loop.
    pub fn cost(&self, design: &CarPreviewDesign) -> Result<f64, AnalysisError> {
        let w = self.weights_of(design)?;
        let (cy, dy) = self.car.weighted_outputs(&design.weights);
        let sum: f64 = (0..cy.nrows())
            .map(|i| w.mean_square(&cy.rows(i, 1).into_owned(), &dy.rows(i, 1).into_owned()))
            .sum();
        Ok(self.road_variance_m2_s2() * sum)
    }

    /// The state's weights on the white front road velocity under `design`.
    fn weights_of(&self, design: &CarPreviewDesign) -> Result<Responses, AnalysisError> {
        let s = &self.sampled;
        let d = self.delay_steps as isize;
        let (front_gains, rear_gains) = (&design.wheel_gains[0], &design.wheel_gains[1]);
        let (nf, nr) = (front_gains.len(), rear_gains.len());
        let c = self.car.corners;
        // the taps m of w_f[k+m]: the rear wheel's road at -D, the front's at 0, the sums'
        let first = -d;
        let last = 0.max(nf as isize - 1).max(nr as isize - 1 - d);
        let taps = (last - first + 1) as usize;
        let mut f = vec![DVector::zeros(c); taps];
        for (j, k) in front_gains.iter().enumerate() {
            f[(j as isize - first) as usize] += k;
        }
        for (j, k) in rear_gains.iter().enumerate() {
            f[(j as isize - d - first) as usize] += k;
        }
        let ac = &s.phi - &s.gamma_force * &design.gain;
        let g = |m: isize| -> DVector<f64> {
            let i = (m - first) as usize;
            let mut v = -(&s.gamma_force * &f[i]);
            if m == 0 {
                v += s.gamma_road.column(0);
            }
            if m == -d {
                v += s.gamma_road.column(1);
            }
            v
        };
        // h_l for l = last down to first - 1 (h_last = 0)
        let n = self.car.states();
        let mut h = vec![DVector::zeros(n); taps + 1];
        // index of l in h: l - first + 1
        for l in (first - 1..last).rev() {
            let i = (l - first + 1) as usize;
            h[i] = g(l + 1) + &ac * &h[i + 1];
        }
        let before = h[0].clone();
        let x = solve_discrete_lyapunov(&ac, &(&before * before.transpose()), s.ts_s)?;
        Ok(Responses {
            x,
            inside: h[1..].to_vec(),
            feedforward: f,
            gain: design.gain.clone(),
        })
    }
}

/// Whole samples of the wheelbase delay `tau`: the rear wheel's road velocities the front
/// wheel has measured, `floor(tau / Ts)` (a tolerance of 1e-9 samples for a `tau` that is a
/// multiple of `Ts` in decimal).
pub fn wheelbase_steps(tau_s: f64, ts_s: f64) -> usize {
    (tau_s / ts_s + 1e-9).floor().max(0.0) as usize
}

/// The state's moving-average weights on the white sequence: the covariance `X` of the part
/// before the taps, and `h_l`, `f_l` inside them (module doc).
struct Responses {
    x: DMatrix<f64>,
    inside: Vec<DVector<f64>>,
    feedforward: Vec<DVector<f64>>,
    gain: DMatrix<f64>,
}

impl Responses {
    /// `E[y^2] / sigma^2` of `y = c x + d u` (`c` 1 x n, `d` 1 x C).
    fn mean_square(&self, c: &DMatrix<f64>, d: &DMatrix<f64>) -> f64 {
        let ct = c - d * &self.gain;
        let before = (&ct * &self.x * ct.transpose())[(0, 0)];
        let inside: f64 = self
            .inside
            .iter()
            .zip(&self.feedforward)
            .map(|(h, f)| {
                let y = (&ct * h)[(0, 0)] - (d * f)[(0, 0)];
                y * y
            })
            .sum();
        before + inside
    }
}

/// The stabilizing solution of the DARE with a cross term,
/// `P = Phi' P Phi - (Phi' P Gu + N) (R + Gu' P Gu)^-1 (Gu' P Phi + N') + Q`, by the doubling
/// algorithm on the problem with the cross term removed (the quarter car's
/// [`super::preview`], for any number of inputs).
pub(crate) fn solve_dare(
    phi: &DMatrix<f64>,
    gu: &DMatrix<f64>,
    q: &DMatrix<f64>,
    n: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, AnalysisError> {
    let r_inv = r
        .clone()
        .try_inverse()
        .ok_or(AnalysisError::SingularInputWeight)?;
    let mut a = phi - gu * &r_inv * n.transpose();
    let mut g = gu * &r_inv * gu.transpose();
    let mut h = q - n * &r_inv * n.transpose();
    h = (&h + h.transpose()) * 0.5;
    let eye = DMatrix::<f64>::identity(phi.nrows(), phi.nrows());
    for step in 0..MAX_DOUBLING_STEPS {
        let w = (&eye + &g * &h)
            .try_inverse()
            .ok_or(AnalysisError::RiccatiNoConvergence {
                iterations: step,
                residual_rel: f64::INFINITY,
            })?;
        let wa = &w * &a;
        let h_next = &h + a.transpose() * &h * &wa;
        let g_next = &g + &a * &w * &g * a.transpose();
        a = &a * &wa;
        let change = (&h_next - &h).norm() / h_next.norm().max(f64::MIN_POSITIVE);
        h = (&h_next + h_next.transpose()) * 0.5;
        g = (&g_next + g_next.transpose()) * 0.5;
        if change < DOUBLING_TOL {
            return Ok(h);
        }
    }
    let residual_rel = dare_residual(phi, gu, q, n, r, &h);
    if residual_rel < 1e-9 {
        return Ok(h);
    }
    Err(AnalysisError::RiccatiNoConvergence {
        iterations: MAX_DOUBLING_STEPS,
        residual_rel,
    })
}

/// `|DARE(P)| / |P|` in the Frobenius norm.
pub(crate) fn dare_residual(
    phi: &DMatrix<f64>,
    gu: &DMatrix<f64>,
    q: &DMatrix<f64>,
    n: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
    let m = r + gu.transpose() * p * gu;
    let cross = phi.transpose() * p * gu + n;
    let Some(m_inv) = m.try_inverse() else {
        return f64::INFINITY;
    };
    let res = phi.transpose() * p * phi - &cross * m_inv * cross.transpose() + q - p;
    res.norm() / p.norm().max(f64::MIN_POSITIVE)
}

/// `X = A X A' + W` for a Schur-stable `A`, by the squared Smith iteration
/// `X <- X + A^(2^i) X A^(2^i)'` (Smith 1968, SIAM J. Appl. Math. 16(1); Penzl 1999), which
/// converges in about `log2(1 / (1 - rho(A)))` steps.
///
/// # Errors
/// [`AnalysisError::SingularLyapunov`] unless every eigenvalue of `A` is inside the unit
/// circle; its abscissa is the continuous equivalent `max ln|lambda| / Ts` [1/s].
fn solve_discrete_lyapunov(
    a: &DMatrix<f64>,
    w: &DMatrix<f64>,
    ts_s: f64,
) -> Result<DMatrix<f64>, AnalysisError> {
    let radius = a
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max);
    let unstable = || AnalysisError::SingularLyapunov {
        spectral_abscissa: radius.ln() / ts_s,
    };
    if radius.is_nan() || radius >= 1.0 {
        return Err(unstable());
    }
    let mut x = w.clone();
    let mut ak = a.clone();
    for _ in 0..MAX_DOUBLING_STEPS {
        let add = &ak * &x * ak.transpose();
        let done = add.norm() <= 1e-16 * x.norm();
        x += add;
        if done {
            return Ok((&x + x.transpose()) * 0.5);
        }
        ak = &ak * &ak;
    }
    Err(unstable())
}

#[cfg(test)]
mod tests;
