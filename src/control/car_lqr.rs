//! The centralized LQR of a half or full car: `Fd = -K x_rel`, one desired force per corner
//! from the whole car's state ([`crate::analysis::car`]), each through its corner's own force
//! loop.
//!
//! `x_rel` is the car's state without the actuators' (`[z, vz, theta, omega_theta, (phi,
//! omega_phi), xu_i, vu_i]`) measured from the road: each wheel from the road height under it,
//! the body from the plane through the road heights (`x_rel = x - R xr`, the module doc of
//! [`crate::analysis::car`]). `K` is designed once for the NOMINAL car, for the weights
//! `lqr_rho_tyre`, `lqr_rho_defl` of [`Gains`] on every corner and the ISO 2631 factors of pitch
//! and roll.
//!
//! For the model-based force loops the law also gives `dFd/dt = -K dx_rel/dt`, with
//! `dx/dt = A x + B Fa + E xr` of the nominal linear car at the measured state and forces, and
//! `dxr/dt` the difference of the last two road samples at each wheel (0 at the first), as the
//! quarter car's [`super::lqr`].

use super::{ControllerDesign, ForceLoop, Gains};
use crate::analysis::car::{CarLqrWeights, LinearCar, car_lqr_design_on};
use crate::model::car::{CORNER_STATES, Car, CarDynamics, body_states};
use crate::numeric::{Lane, States};
use crate::sim::{Command, Controller};
use nalgebra::DMatrix;

/// The linear state's length of the full car, the largest.
const MAX_LINEAR: usize = 14;

/// The products of the gain with the linear car's matrices, per lane, row-major by corner.
#[derive(Debug, Clone)]
struct Law<L> {
    /// K (C x n).
    k: Vec<L>,
    /// K A (C x n).
    ka: Vec<L>,
    /// K B (C x C).
    kb: Vec<L>,
    /// K E (C x C).
    ke: Vec<L>,
    /// K R (C x C).
    kr: Vec<L>,
}

/// The centralized LQR of a car of C corners over its corners' force loops (module doc).
#[derive(Debug, Clone)]
pub struct CarLqr<L, const C: usize> {
    /// The car whose corner states the force loops read.
    car: CarDynamics<L, C>,
    law: Law<L>,
    /// Each corner's force loop.
    loops: Vec<ForceLoop<L>>,
    inv_ts: L,
    /// The road heights at the last sample [m].
    previous_road_m: [L; C],
    /// 1 once a sample has been seen, else 0.
    primed: L,
}

/// The gain of the centralized LQR of `car` for `gains`' weights (C x n on `x_rel`).
///
/// # Panics
/// If the Riccati equation has no solution: not for the weights the configuration accepts and
/// a car with positive parameters (the analysis's tests solve them).
/// Only the corners with an actuator get a force (an axle without one has none).
pub fn car_lqr_gain<const C: usize>(gains: &Gains, car: &Car<C>) -> (LinearCar, DMatrix<f64>) {
    let lin = LinearCar::new(car);
    let weights = CarLqrWeights::new(gains.lqr_rho_tyre, gains.lqr_rho_defl, C);
    let active: Vec<bool> = car.corners.iter().map(|c| c.actuator.is_some()).collect();
    let design = car_lqr_design_on(&lin, &weights, &active)
        .unwrap_or_else(|e| panic!("the car's LQR design for {weights:?} failed: {e}"));
    (lin, design.gain)
}

impl<L: Lane, const C: usize> CarLqr<L, C> {
    /// Lane `i` runs the LQR designed for `gains[i]` on the nominal car `nominal[i]`, over the
    /// plant `car` (its lever arms for the corners' states), each corner's force loop built
    /// from `corner_designs(c)` (one design per lane) with `gains`.
    pub fn for_lanes(
        car: CarDynamics<L, C>,
        gains: &[Gains],
        nominal: &[Car<C>],
        corner_designs: impl Fn(usize) -> Vec<ControllerDesign>,
    ) -> Self {
        assert!(gains.len() == L::WIDTH && nominal.len() == L::WIDTH);
        let n = body_states(C) + 2 * C;
        let mut products: Vec<[Vec<f64>; 5]> = Vec::with_capacity(L::WIDTH);
        for i in 0..L::WIDTH {
            let same = i > 0
                && gains[i].lqr_rho_tyre == gains[i - 1].lqr_rho_tyre
                && gains[i].lqr_rho_defl == gains[i - 1].lqr_rho_defl
                && nominal[i] == nominal[i - 1];
            if same {
                products.push(products[i - 1].clone());
                continue;
            }
            let (lin, k) = car_lqr_gain(&gains[i], &nominal[i]);
            let row_major = |m: DMatrix<f64>| m.transpose().as_slice().to_vec();
            products.push([
                row_major(k.clone()),
                row_major(&k * &lin.a),
                row_major(&k * &lin.b_force),
                row_major(&k * &lin.e_road),
                row_major(&k * &lin.follow),
            ]);
        }
        let lanes = |m: usize, len: usize| -> Vec<L> {
            (0..len)
                .map(|j| L::from_fn(|i| products[i][m][j]))
                .collect()
        };
        let ts_s = corner_designs(0)[0].ts_s;
        Self {
            car,
            law: Law {
                k: lanes(0, C * n),
                ka: lanes(1, C * n),
                kb: lanes(2, C * C),
                ke: lanes(3, C * C),
                kr: lanes(4, C * C),
            },
            loops: (0..C)
                .map(|c| ForceLoop::for_lanes(gains, &corner_designs(c)))
                .collect(),
            inv_ts: L::splat(1.0 / ts_s),
            previous_road_m: [L::splat(0.0); C],
            primed: L::splat(0.0),
        }
    }

    /// The car's state without the actuators', `[body, xu_1, vu_1, ...]` (its first
    /// `body_states(C) + 2 C` entries), and the forces.
    #[inline(always)]
    fn linear_state<S: States<L>>(x: &S) -> ([L; MAX_LINEAR], [L; C]) {
        let nb = body_states(C);
        let mut v = [L::splat(0.0); MAX_LINEAR];
        for (j, vj) in v.iter_mut().enumerate().take(nb) {
            *vj = x[j];
        }
        let mut fa = [L::splat(0.0); C];
        for (c, f) in fa.iter_mut().enumerate() {
            let k = nb + CORNER_STATES * c;
            v[nb + 2 * c] = x[k];
            v[nb + 2 * c + 1] = x[k + 1];
            *f = x[k + 2];
        }
        (v, fa)
    }
}

impl<L: Lane, S: States<L>, const C: usize> Controller<L, S, [L; C], [L; C]> for CarLqr<L, C> {
    #[inline(always)]
    fn update(&mut self, x: &S) -> Command<[L; C]> {
        self.update_on_road(x, [L::splat(0.0); C])
    }

    /// `Fd = -(K x - K R xr)`, `dFd/dt = -(K A x + K B Fa + K E xr - K R w)`, each sum left to
    /// right; every corner's loop turns its Fd into its valve command.
    #[inline(always)]
    fn update_on_road(&mut self, x: &S, road_m: [L; C]) -> Command<[L; C]> {
        let (v, fa) = Self::linear_state(x);
        let n = body_states(C) + 2 * C;
        let primed = self.primed.gt(L::splat(0.5));
        let road_rate: [L; C] = std::array::from_fn(|j| {
            L::select(
                primed,
                (road_m[j] - self.previous_road_m[j]) * self.inv_ts,
                L::splat(0.0),
            )
        });
        self.previous_road_m = road_m;
        self.primed = L::splat(1.0);
        let law = &self.law;
        let mut command = Command {
            desired_force_n: [L::splat(0.0); C],
            valve_v: [L::splat(0.0); C],
        };
        for c in 0..C {
            let (mut f, mut df) = (L::splat(0.0), L::splat(0.0));
            for (j, &vj) in v.iter().enumerate().take(n) {
                f = f + law.k[c * n + j] * vj;
                df = df + law.ka[c * n + j] * vj;
            }
            for j in 0..C {
                f = f - law.kr[c * C + j] * road_m[j];
                df = df + law.kb[c * C + j] * fa[j] + law.ke[c * C + j] * road_m[j]
                    - law.kr[c * C + j] * road_rate[j];
            }
            let (fd, rate) = (-f, -df);
            let q = self.car.corner_state(x, c);
            command.desired_force_n[c] = fd;
            command.valve_v[c] = self.loops[c].valve_v(fd, Some(rate), &q);
        }
        command
    }

    fn reset(&mut self) {
        self.previous_road_m = [L::splat(0.0); C];
        self.primed = L::splat(0.0);
        for l in &mut self.loops {
            l.reset();
        }
    }

    fn park_lane(&mut self, lane: usize) {
        for r in &mut self.previous_road_m {
            r.set(lane, 0.0);
        }
        self.primed.set(lane, 0.0);
        for l in &mut self.loops {
            l.park_lane(lane);
        }
    }
}
