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
//!
//! # Preview
//! With a [`CarPreviewSpec`] the law is the sampled preview LQR of
//! [`crate::analysis::car_preview`]: `K` of the car sampled at `Ts` and the feedforward
//! `-sum_w sum_j K_wj w_w[k+j]` of the road ahead of every wheel `w`, each wheel with a window
//! of its own. A front wheel's window is the camera's on its track (`[preview] time_s`, its
//! noise and spacing); a rear wheel's is its track `delay_s` later, `time_s + floor(delay_s /
//! Ts) Ts` long with `rear_from_front` (the road its front wheel has rolled over is known
//! exactly in this model: the points enter the window when the front wheel reaches them,
//! without a camera, or the camera's measurements, with their own draws of the error, when they
//! are ahead of it), else `time_s`. The feedforward's rate for the model force loops is the
//! difference of its last two samples, as the quarter car's.

use super::preview::{PreviewSettings, PreviewWindow};
use super::{ControllerDesign, ForceLoop, Gains};
use crate::analysis::car::{CarLqrWeights, LinearCar, car_lqr_design_on};
use crate::analysis::car_preview::{PreviewSteps, SampledCar, car_preview_design, wheelbase_steps};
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

/// What the half car's centralized LQR previews of the road (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarPreviewSpec {
    /// The camera (`[preview]`) and whether the rear takes the front wheel's road.
    pub settings: PreviewSettings,
    /// The rear wheels' delay behind the front ones on the run's road, wheelbase / speed [s].
    pub delay_s: f64,
}

impl CarPreviewSpec {
    /// Whether the law sees a sample of road ahead at `ts_s` (else it is the continuous design
    /// of the module doc, whose bits do not move: a preview shorter than half a sample is
    /// none, as on the quarter car).
    pub fn sees_ahead(&self, ts_s: f64) -> bool {
        let steps = self.steps(ts_s);
        steps.front + steps.rear > 0
    }

    /// The preview samples at `ts_s` of each axle.
    pub fn steps(&self, ts_s: f64) -> PreviewSteps {
        let front = self.settings.steps(ts_s);
        let wheelbase = if self.settings.rear_from_front {
            wheelbase_steps(self.delay_s, ts_s)
        } else {
            0
        };
        PreviewSteps {
            front,
            rear: front + wheelbase,
        }
    }
}

/// One window of the road ahead per wheel and their feedforward (module doc).
#[derive(Debug, Clone)]
struct WheelPreview<L, const C: usize> {
    /// Each wheel's window, in the car's corner order.
    windows: Vec<PreviewWindow>,
    /// Per corner (the force) and wheel (the road), the gains `K_j`, j = 0 .. n-1, per lane
    /// [N s/m].
    gains: Vec<Vec<Vec<L>>>,
    delay_s: f64,
    /// The feedforward of the last sample and the one before, for dFd/dt.
    force_n: [L; C],
    previous_force_n: [L; C],
    /// Samples seen since the start (the rate is 0 until two have).
    seen: usize,
}

impl<L: Lane, const C: usize> WheelPreview<L, C> {
    /// The track a wheel runs on (0 left, 1 right; the half car has one) and whether it is a
    /// rear wheel.
    fn place(wheel: usize) -> (usize, bool) {
        let track = if C == 4 { wheel % 2 } else { 0 };
        (track, wheel >= C / 2)
    }

    /// Reads the road ahead of every wheel at the sample at `t_s`; `road` gives the left and
    /// right tracks' heights by time at the front axle.
    fn see(&mut self, t_s: f64, road: &dyn Fn(f64) -> [f64; 2]) {
        let delay_s = self.delay_s;
        for (w, window) in self.windows.iter_mut().enumerate() {
            let (track, rear) = Self::place(w);
            let behind = if rear { delay_s } else { 0.0 };
            window.see(t_s, &|t| road(t - behind)[track]);
        }
        self.previous_force_n = self.force_n;
        self.force_n = std::array::from_fn(|c| {
            let mut sum = L::splat(0.0);
            for (window, gains) in self.windows.iter().zip(&self.gains[c]) {
                sum = sum + window.feedforward(gains);
            }
            sum
        });
        self.seen += 1;
    }

    /// d/dt of corner `c`'s feedforward [N/s] (0 until two samples have been seen).
    fn rate_n_s(&self, c: usize, inv_ts: L) -> L {
        if self.seen < 2 {
            return L::splat(0.0);
        }
        (self.force_n[c] - self.previous_force_n[c]) * inv_ts
    }

    fn reset(&mut self) {
        for w in &mut self.windows {
            w.reset();
        }
        self.force_n = [L::splat(0.0); C];
        self.previous_force_n = [L::splat(0.0); C];
        self.seen = 0;
    }

    fn park_lane(&mut self, lane: usize) {
        for f in self.force_n.iter_mut().chain(&mut self.previous_force_n) {
            f.set(lane, 0.0);
        }
    }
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
    /// The road ahead of each axle, with a preview.
    preview: Option<Box<WheelPreview<L, C>>>,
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

/// The sampled preview LQR of `car` at `ts_s` for `gains`' weights with `steps` of each axle's
/// road ahead ([`crate::analysis::car_preview`]); only the corners with an actuator get a
/// force.
///
/// # Panics
/// As [`car_lqr_gain`].
pub fn car_preview_gain<const C: usize>(
    gains: &Gains,
    car: &Car<C>,
    ts_s: f64,
    steps: PreviewSteps,
) -> (LinearCar, crate::analysis::car_preview::CarPreviewDesign) {
    let lin = LinearCar::new(car);
    let weights = CarLqrWeights::new(gains.lqr_rho_tyre, gains.lqr_rho_defl, C);
    let active: Vec<bool> = car.corners.iter().map(|c| c.actuator.is_some()).collect();
    let design = SampledCar::new(&lin, ts_s)
        .and_then(|sampled| car_preview_design(&lin, &sampled, &weights, &active, steps))
        .unwrap_or_else(|e| panic!("the car's preview LQR design for {weights:?} failed: {e}"));
    (lin, design)
}

impl<L: Lane, const C: usize> CarLqr<L, C> {
    /// Lane `i` runs the LQR designed for `gains[i]` on the nominal car `nominal[i]`, over the
    /// plant `car` (its lever arms for the corners' states), each corner's force loop built
    /// from `corner_designs(c)` (one design per lane) with `gains`; with `preview` that sees
    /// ahead, the sampled preview LQR (module doc).
    pub fn for_lanes(
        car: CarDynamics<L, C>,
        gains: &[Gains],
        nominal: &[Car<C>],
        corner_designs: impl Fn(usize) -> Vec<ControllerDesign>,
        preview: Option<&CarPreviewSpec>,
    ) -> Self {
        assert!(gains.len() == L::WIDTH && nominal.len() == L::WIDTH);
        let ts_s = corner_designs(0)[0].ts_s;
        let preview = preview.filter(|p| p.sees_ahead(ts_s));
        let n = body_states(C) + 2 * C;
        let mut products: Vec<[Vec<f64>; 5]> = Vec::with_capacity(L::WIDTH);
        // per lane, wheel and corner: the preview gains over j
        let mut lane_preview: Vec<Vec<Vec<Vec<f64>>>> = Vec::with_capacity(L::WIDTH);
        for i in 0..L::WIDTH {
            let same = i > 0
                && gains[i].lqr_rho_tyre == gains[i - 1].lqr_rho_tyre
                && gains[i].lqr_rho_defl == gains[i - 1].lqr_rho_defl
                && nominal[i] == nominal[i - 1];
            if same {
                products.push(products[i - 1].clone());
                if preview.is_some() {
                    lane_preview.push(lane_preview[i - 1].clone());
                }
                continue;
            }
            let (lin, k) = match preview {
                None => car_lqr_gain(&gains[i], &nominal[i]),
                Some(spec) => {
                    let (lin, design) =
                        car_preview_gain(&gains[i], &nominal[i], ts_s, spec.steps(ts_s));
                    let per_corner = |g: &[nalgebra::DVector<f64>]| -> Vec<Vec<f64>> {
                        (0..C).map(|c| g.iter().map(|k| k[c]).collect()).collect()
                    };
                    lane_preview.push(design.wheel_gains.iter().map(|g| per_corner(g)).collect());
                    (lin, design.gain)
                }
            };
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
        let wheel_preview = preview.map(|spec| {
            let steps = spec.steps(ts_s);
            let camera = spec.settings;
            let windows = (0..C)
                .map(|w| {
                    let (_, rear) = WheelPreview::<L, C>::place(w);
                    // each window draws its own errors; a rear wheel without a camera reads
                    // the road its front wheel has rolled over, exact
                    let sensor = if rear && camera.time_s <= 0.0 {
                        PreviewSettings {
                            noise_m: 0.0,
                            spacing_m: None,
                            ..camera
                        }
                    } else {
                        PreviewSettings {
                            seed: camera.seed.wrapping_add(w as u64),
                            ..camera
                        }
                    };
                    PreviewWindow::new(&sensor, ts_s, if rear { steps.rear } else { steps.front })
                })
                .collect();
            let gains = (0..C)
                .map(|c| {
                    (0..C)
                        .map(|w| {
                            let len = lane_preview[0][w][c].len();
                            (0..len)
                                .map(|j| L::from_fn(|i| lane_preview[i][w][c][j]))
                                .collect()
                        })
                        .collect()
                })
                .collect();
            Box::new(WheelPreview {
                windows,
                gains,
                delay_s: spec.delay_s,
                force_n: [L::splat(0.0); C],
                previous_force_n: [L::splat(0.0); C],
                seen: 0,
            })
        });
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
            preview: wheel_preview,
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
            let (fd, rate) = match &self.preview {
                None => (-f, -df),
                Some(p) => (-(f + p.force_n[c]), -(df + p.rate_n_s(c, self.inv_ts))),
            };
            let q = self.car.corner_state(x, c);
            command.desired_force_n[c] = fd;
            command.valve_v[c] = self.loops[c].valve_v(fd, Some(rate), &q);
        }
        command
    }

    /// One track under both sides (see [`Self::see_tracks`]).
    #[inline(always)]
    fn see_road(&mut self, t_s: f64, road: &dyn Fn(f64) -> f64) {
        Controller::<L, S, [L; C], [L; C]>::see_tracks(self, t_s, &|t| [road(t); 2]);
    }

    #[inline(always)]
    fn see_tracks(&mut self, t_s: f64, road: &dyn Fn(f64) -> [f64; 2]) {
        if let Some(p) = &mut self.preview {
            p.see(t_s, road);
        }
    }

    fn reset(&mut self) {
        self.previous_road_m = [L::splat(0.0); C];
        self.primed = L::splat(0.0);
        if let Some(p) = &mut self.preview {
            p.reset();
        }
        for l in &mut self.loops {
            l.reset();
        }
    }

    fn park_lane(&mut self, lane: usize) {
        for r in &mut self.previous_road_m {
            r.set(lane, 0.0);
        }
        self.primed.set(lane, 0.0);
        if let Some(p) = &mut self.preview {
            p.park_lane(lane);
        }
        for l in &mut self.loops {
            l.park_lane(lane);
        }
    }
}
