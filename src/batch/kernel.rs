//! The batched run loop, written once over a [`Lane`] type: each lane is one run of
//! [`crate::sim::simulate`] with a [`crate::sim::MetricsAccumulator`] and a
//! [`crate::tune::cost::CostTerms`] observing it, every floating-point operation in the same
//! order as there, so each lane gives the scalar run's bits. The line-by-line sources are named
//! at each piece; a change there must be mirrored here (the bit-identity tests catch a miss).

// Lane loops index several arrays by the same lane: plain index loops read best here.
#![allow(clippy::needless_range_loop)]

use super::{LaneSpec, RunOutput};
use crate::control::{ControllerKind, FuzzyEstimator, Lqr};
use crate::metrics::iso2631::WkFilter;
use crate::model::{FA, N_STATES, StateVar, VS, VU, XS, XU, XV};
use crate::numeric::tiny::{NEGLIGIBLE, flush_lanes};
use crate::numeric::{Lane, Mask};
use crate::road::Road;
use crate::sim::{Divergence, Limits, Metrics, Timing};

/// The plant structure of a batch (every lane's): what drives the body besides spring and
/// damper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Actuation {
    /// No actuator: [`crate::model::QuarterCar::passive`].
    Passive,
    /// The hydraulic actuator of [`crate::model::QuarterCar::derivative`].
    Hydraulic,
    /// The ideal force source of [`crate::model::IdealForceCar`]: `Fa = Fd` set at each
    /// sample and held (dFa/dt = 0), no spool.
    Ideal,
}

impl Actuation {
    /// Its name in [`super::BatchError::MixedPlants`].
    pub fn name(self) -> &'static str {
        match self {
            Actuation::Passive => "passive",
            Actuation::Hydraulic => "hydraulic",
            Actuation::Ideal => "ideal",
        }
    }
}

/// What every lane of a batch shares.
pub(super) struct Shared<'a, R: ?Sized> {
    pub road: &'a R,
    pub timing: &'a Timing,
    pub limits: &'a Limits,
    pub kind: ControllerKind,
    /// The plants' structure (the same for every lane of a batch).
    pub actuation: Actuation,
    pub filter: &'a WkFilter,
}

/// Per-lane plant constants, as [`crate::model::QuarterCar::derivative`] uses them.
struct Plant<L> {
    ms: L,
    mu: L,
    ks: L,
    kt: L,
    cs: L,
    psup: L,
    ap: L,
    /// `-sigma Ap Ap`, the product the scalar expression forms first (left to right).
    neg_sigma_ap2: L,
    beta: L,
    /// `gamma_s Ap`, likewise.
    gamma_ap: L,
    kc: L,
    tau: L,
}

impl<L: Lane> Plant<L> {
    fn new(specs: &[LaneSpec]) -> Self {
        let v = |f: fn(&LaneSpec) -> f64| L::from_fn(|i| f(&specs[i]));
        // a passive plant's actuator constants are never used; 1 keeps them harmless
        let a = |f: fn(&crate::model::Actuator) -> f64| {
            L::from_fn(|i| specs[i].plant.actuator.as_ref().map_or(1.0, f))
        };
        Self {
            ms: v(|s| s.plant.vehicle.sprung_mass_kg),
            mu: v(|s| s.plant.vehicle.unsprung_mass_kg),
            ks: v(|s| s.plant.vehicle.spring_n_m),
            kt: v(|s| s.plant.vehicle.tyre_n_m),
            cs: v(|s| s.plant.vehicle.damping_n_s_m),
            psup: a(|a| a.supply_pressure_pa),
            ap: a(|a| a.piston_area_m2),
            neg_sigma_ap2: a(|a| -a.sigma * a.piston_area_m2 * a.piston_area_m2),
            beta: a(|a| a.beta_1_s),
            gamma_ap: a(|a| a.gamma_s * a.piston_area_m2),
            kc: a(|a| a.valve_gain_m_v),
            tau: a(|a| a.valve_time_constant_s),
        }
    }

    /// [`crate::model::QuarterCar::derivative`] (and [`crate::model::IdealForceCar`]'s),
    /// operation for operation.
    #[inline(always)]
    fn derivative(
        &self,
        actuation: Actuation,
        x: &[L; N_STATES],
        valve_v: L,
        road_m: L,
    ) -> [L; N_STATES] {
        let (xs, vs, xu, vu) = (x[XS], x[VS], x[XU], x[VU]);
        let zero = L::splat(0.0);
        let (force_n, dfa, dxv) = match actuation {
            Actuation::Hydraulic => {
                let (fa, xv) = (x[FA], x[XV]);
                let drop_pa = self.psup - xv.sgn() * fa / self.ap;
                let ssqrt = drop_pa.sgn() * drop_pa.abs().sqrt();
                let dfa =
                    self.neg_sigma_ap2 * (vs - vu) - self.beta * fa + self.gamma_ap * xv * ssqrt;
                let dxv = (-xv + self.kc * valve_v) / self.tau;
                (fa, dfa, dxv)
            }
            // the held Fa; the valve command is ignored
            Actuation::Ideal => (x[FA], zero, zero),
            Actuation::Passive => (zero, zero, zero),
        };
        let suspension_n = self.ks * (xs - xu) + self.cs * (vs - vu);
        let tyre_n = self.kt * (xu - road_m);
        [
            vs,
            (-suspension_n + force_n) / self.ms,
            vu,
            (suspension_n - tyre_n - force_n) / self.mu,
            dfa,
            dxv,
        ]
    }

    /// [`crate::model::QuarterCar::body_accel_m_s2`] (the ideal car's is the same expression).
    #[inline(always)]
    fn body_accel_m_s2(&self, actuation: Actuation, x: &[L; N_STATES]) -> L {
        let force_n = if actuation == Actuation::Passive {
            L::splat(0.0)
        } else {
            x[FA]
        };
        (-self.ks * (x[XS] - x[XU]) - self.cs * (x[VS] - x[VU]) + force_n) / self.ms
    }
}

/// `x + k h` per state.
#[inline(always)]
fn axpy<L: Lane>(x: &[L; N_STATES], k: &[L; N_STATES], h: f64) -> [L; N_STATES] {
    // plain loops rather than `array::from_fn`, which LLVM leaves out of line (and then
    // compiled without the caller's vector features)
    let mut out = *x;
    for i in 0..N_STATES {
        out[i] = x[i] + k[i] * L::splat(h);
    }
    out
}

/// [`crate::sim::rk4::rk4_step`] on the lane state with the plant's derivative at the held
/// valve command and the road at the start, middle and end of the step:
/// `k1 + (k2 + k3) 2 + k4`, left to right. (A plain function, not a closure: a closure is
/// compiled without the caller's `#[target_feature]`s when LLVM does not inline it.)
#[inline(always)]
fn rk4_step<L: Lane>(
    plant: &Plant<L>,
    actuation: Actuation,
    x: &[L; N_STATES],
    dt_s: f64,
    valve_v: L,
    road_m: [L; 3],
) -> [L; N_STATES] {
    let k1 = plant.derivative(actuation, x, valve_v, road_m[0]);
    let k2 = plant.derivative(actuation, &axpy(x, &k1, 0.5 * dt_s), valve_v, road_m[1]);
    let k3 = plant.derivative(actuation, &axpy(x, &k2, 0.5 * dt_s), valve_v, road_m[1]);
    let k4 = plant.derivative(actuation, &axpy(x, &k3, dt_s), valve_v, road_m[2]);
    let sixth = L::splat(dt_s / 6.0);
    let two = L::splat(2.0);
    let mut out = *x;
    for i in 0..N_STATES {
        out[i] = x[i] + (k1[i] + (k2[i] + k3[i]) * two + k4[i]) * sixth;
    }
    out
}

/// The neighbours per side the paper's fuzzy sets need ([`FuzzyEstimator::side_terms`]; a
/// constant so the lanes' code has no branch on it, checked in [`Controller::new`]).
const PAPER_SIDE_TERMS: usize = 3;

/// The cascade of [`crate::control::AnyController`] per lane: outer law, then the force PID
/// ([`crate::control::ForcePid`]) and its clamp.
struct Controller<L> {
    kind: ControllerKind,
    estimator: FuzzyEstimator,
    ts: L,
    kp: L,
    ki: L,
    kd: L,
    /// `u_max` or +inf without a limit (clamping to +-inf changes nothing).
    u_limit: L,
    c: L,
    gamma: L,
    mu: L,
    k1: L,
    k2: L,
    smc_k: L,
    body_kp: L,
    body_ki: L,
    body_kd: L,
    /// The LQR gain on `[xs - xu, vs, xu - xr, vu]`, per lane (0 for the other modes).
    lqr: [L; 4],
    /// The controller's nominal body mass.
    ms: L,
    // internal state
    force_integral: L,
    previous_error: L,
    first_sample: bool,
    twist: L,
    phi_hat: L,
    body_integral: L,
}

impl<L: Lane> Controller<L> {
    fn new(kind: ControllerKind, ts_s: f64, specs: &[LaneSpec]) -> Self {
        let g = |f: fn(&crate::control::Gains) -> f64| L::from_fn(|i| f(&specs[i].gains));
        let zero = L::splat(0.0);
        let estimator = FuzzyEstimator::paper();
        assert_eq!(estimator.side_terms(), PAPER_SIDE_TERMS);
        Self {
            kind,
            estimator,
            ts: L::splat(ts_s),
            kp: g(|g| g.kp),
            ki: g(|g| g.ki),
            kd: g(|g| g.kd),
            u_limit: L::from_fn(|i| specs[i].u_max_v.unwrap_or(f64::INFINITY)),
            c: g(|g| g.c),
            gamma: g(|g| g.gamma),
            mu: g(|g| g.mu),
            k1: g(|g| g.k1),
            k2: g(|g| g.k2),
            smc_k: g(|g| g.smc_k),
            body_kp: g(|g| g.body_kp),
            body_ki: g(|g| g.body_ki),
            body_kd: g(|g| g.body_kd),
            lqr: if kind == ControllerKind::Lqr {
                lqr_gains(specs)
            } else {
                [zero; 4]
            },
            ms: L::from_fn(|i| specs[i].design_sprung_mass_kg),
            force_integral: zero,
            previous_error: zero,
            first_sample: true,
            twist: zero,
            phi_hat: zero,
            body_integral: zero,
        }
    }

    /// Back to rest in lane `i` (after it diverged, so its garbage cannot grow).
    fn reset_lane(&mut self, i: usize) {
        for v in [
            &mut self.force_integral,
            &mut self.previous_error,
            &mut self.twist,
            &mut self.phi_hat,
            &mut self.body_integral,
        ] {
            v.set(i, 0.0);
        }
    }

    /// One sample on the road height `road_m` [m]: the desired force Fd [N] and the valve
    /// command [V], both held ([`crate::control::Controller::update_on_road`]).
    #[inline(always)]
    fn update(&mut self, x: &[L; N_STATES], road_m: L) -> (L, L) {
        let desired_force_n = match self.kind {
            ControllerKind::Passive => return (L::splat(0.0), L::splat(0.0)),
            ControllerKind::Pid => self.displacement_pid(x),
            ControllerKind::Smc => self.smc(x),
            ControllerKind::Stsmc => self.stsmc(x),
            ControllerKind::Fstsmc => self.fstsmc(x),
            ControllerKind::Lqr => self.lqr(x, road_m),
        };
        (desired_force_n, self.force_pid(desired_force_n, x[FA]))
    }

    /// [`crate::control::Lqr`]: `Fd = -K z`, `z = [xs - xu, vs, xu - xr, vu]`, summed left to
    /// right.
    #[inline(always)]
    fn lqr(&self, x: &[L; N_STATES], road_m: L) -> L {
        let k = &self.lqr;
        -(k[0] * (x[XS] - x[XU]) + k[1] * x[VS] + k[2] * (x[XU] - road_m) + k[3] * x[VU])
    }

    /// [`crate::control::ForcePid::valve_v`].
    #[inline(always)]
    fn force_pid(&mut self, desired_force_n: L, actual_force_n: L) -> L {
        let error_n = desired_force_n - actual_force_n;
        self.force_integral = self.force_integral + self.ts * error_n;
        let rate_n_s = if self.first_sample {
            L::splat(0.0)
        } else {
            (error_n - self.previous_error) / self.ts
        };
        self.first_sample = false;
        self.previous_error = error_n;
        let u = self.kp * error_n + self.ki * self.force_integral + self.kd * rate_n_s;
        u.clamp_sym(self.u_limit)
    }

    /// [`crate::control::Fstsmc`], eq. (36) with (34).
    #[inline(always)]
    fn fstsmc(&mut self, x: &[L; N_STATES]) -> L {
        let s = x[VS] + self.c * x[XS];
        let xi_xi = self
            .estimator
            .xi_dot_xi_lanes::<L, PAPER_SIDE_TERMS>([x[XS], x[VS], x[XU], x[VU]]);
        let sgn_s = s.sgn();
        let uc = L::splat(-0.5) * s * self.phi_hat * xi_xi
            - self.c * x[VS]
            - self.k1 * s.abs().sqrt() * sgn_s
            - self.twist
            - self.mu * s;
        self.twist = self.twist + self.ts * self.k2 * sgn_s;
        self.phi_hat = self.phi_hat
            + self.ts
                * (L::splat(0.5) * self.gamma * s * s * xi_xi
                    - L::splat(2.0) * self.mu * self.phi_hat);
        self.ms * uc
    }

    /// [`crate::control::Stsmc`].
    #[inline(always)]
    fn stsmc(&mut self, x: &[L; N_STATES]) -> L {
        let s = x[VS] + self.c * x[XS];
        let sgn_s = s.sgn();
        let uc = -self.c * x[VS] - self.k1 * s.abs().sqrt() * sgn_s - self.twist;
        self.twist = self.twist + self.ts * self.k2 * sgn_s;
        self.ms * uc
    }

    /// [`crate::control::Smc`].
    #[inline(always)]
    fn smc(&mut self, x: &[L; N_STATES]) -> L {
        let s = x[VS] + self.c * x[XS];
        self.ms * (-self.c * x[VS] - self.smc_k * s.sgn() - self.mu * s)
    }

    /// [`crate::control::DisplacementPid`].
    #[inline(always)]
    fn displacement_pid(&mut self, x: &[L; N_STATES]) -> L {
        let error_m = -x[XS];
        self.body_integral = self.body_integral + self.ts * error_m;
        self.body_kp * error_m + self.body_ki * self.body_integral - self.body_kd * x[VS]
    }
}

/// Per lane, the gain [`Lqr::new`] designs for its gains' weights on its design vehicle, as
/// [`crate::control::AnyController::new`] does for one run. Neighbouring lanes usually share
/// the design (the Monte Carlo draws, the padding), which is then solved once.
fn lqr_gains<L: Lane>(specs: &[LaneSpec]) -> [L; 4] {
    let design = |s: &LaneSpec| (s.gains.lqr_rho_tyre, s.gains.lqr_rho_defl, s.design_vehicle);
    let mut gains: Vec<[f64; 4]> = Vec::with_capacity(specs.len());
    for (i, spec) in specs.iter().enumerate() {
        let gain = match i.checked_sub(1) {
            Some(j) if design(&specs[j]) == design(spec) => gains[j],
            _ => {
                let k = *Lqr::new(&spec.gains, &spec.design_vehicle).gain();
                [k[0], k[1], k[2], k[3]]
            }
        };
        gains.push(gain);
    }
    std::array::from_fn(|j| L::from_fn(|i| gains[i][j]))
}

/// [`crate::sim::MetricsAccumulator`] (with its [`crate::metrics::iso2631::ComfortAccumulator`])
/// and [`crate::tune::cost::CostTerms`] per lane. Counts of steps are shared (every live lane
/// sees the same steps); per-lane counts are whole numbers in f64, exact below 2^53.
struct Accumulators<L: Lane> {
    tyre_n_m: L,
    static_load_n: L,
    /// Valve limit for the saturation count, and whether the lane has one.
    u_limit: L,
    has_limit: L::Mask,
    count: usize,
    peak_xs: L,
    sum_xs2: L,
    sum_vs2: L,
    sum_defl2: L,
    sum_acc2: L,
    peak_acc: L,
    peak_defl: L,
    sum_tyre2: L,
    peak_load: L,
    sum_load2: L,
    liftoff: L,
    peak_fa: L,
    sum_power: L,
    sum_u2: L,
    sum_du: L,
    previous_u: L,
    saturated: L,
    /// Wk filter: shared coefficients `[b0, b1, b2, a1, a2]` per section, per-lane states.
    wk: [[L; 5]; 4],
    wk_s1: [L; 4],
    wk_s2: [L; 4],
    sum_aw2: L,
    sum_aw4: L,
    peak_aw: L,
}

impl<L: Lane> Accumulators<L> {
    fn new(specs: &[LaneSpec], actuation: Actuation, filter: &WkFilter) -> Self {
        let zero = L::splat(0.0);
        // as MetricsAccumulator::new: no saturation count without an actuator (the ideal
        // car's scenario plant has one, so its valve command is counted as the hydraulic's)
        let active = actuation != Actuation::Passive;
        let limit = |i: usize| specs[i].u_max_v.filter(|_| active);
        Self {
            tyre_n_m: L::from_fn(|i| specs[i].plant.vehicle.tyre_n_m),
            static_load_n: L::from_fn(|i| specs[i].plant.vehicle.static_wheel_load_n()),
            u_limit: L::from_fn(|i| limit(i).unwrap_or(0.0)),
            has_limit: L::from_fn(|i| if limit(i).is_some() { 1.0 } else { 0.0 }).gt(L::splat(0.5)),
            count: 0,
            peak_xs: zero,
            sum_xs2: zero,
            sum_vs2: zero,
            sum_defl2: zero,
            sum_acc2: zero,
            peak_acc: zero,
            peak_defl: zero,
            sum_tyre2: zero,
            peak_load: zero,
            sum_load2: zero,
            liftoff: zero,
            peak_fa: zero,
            sum_power: zero,
            sum_u2: zero,
            sum_du: zero,
            previous_u: zero,
            saturated: zero,
            wk: filter.coefficients().map(|s| s.map(L::splat)),
            wk_s1: [zero; 4],
            wk_s2: [zero; 4],
            sum_aw2: zero,
            sum_aw4: zero,
            peak_aw: zero,
        }
    }

    /// `CostTerms::observe` for one step: the six sums of the tuning cost (which
    /// `MetricsAccumulator::observe` shares).
    #[inline(always)]
    fn observe_cost_terms(&mut self, x: &[L; N_STATES], road_m: L, valve_v: L, acc: L) {
        self.sum_xs2 = self.sum_xs2 + x[XS] * x[XS];
        self.sum_vs2 = self.sum_vs2 + x[VS] * x[VS];
        self.sum_acc2 = self.sum_acc2 + acc * acc;
        let defl = x[XS] - x[XU];
        self.sum_defl2 = self.sum_defl2 + defl * defl;
        let tyre_defl_m = x[XU] - road_m;
        self.sum_tyre2 = self.sum_tyre2 + tyre_defl_m * tyre_defl_m;
        self.sum_u2 = self.sum_u2 + valve_v * valve_v;
        self.count += 1;
    }

    /// The rest of `MetricsAccumulator::observe` for the step [`Self::observe_cost_terms`]
    /// has just counted (`self.count` includes it).
    #[inline(always)]
    fn observe_metrics(&mut self, x: &[L; N_STATES], road_m: L, valve_v: L, acc: L) {
        let (one, zero) = (L::splat(1.0), L::splat(0.0));
        self.peak_xs = self.peak_xs.max_peak(x[XS].abs());
        self.peak_acc = self.peak_acc.max_peak(acc.abs());
        let defl = x[XS] - x[XU];
        self.peak_defl = self.peak_defl.max_peak(defl.abs());
        let tyre_defl_m = x[XU] - road_m;
        let tyre_extension_n = self.tyre_n_m * tyre_defl_m;
        let load_ratio = tyre_extension_n.abs() / self.static_load_n;
        self.peak_load = self.peak_load.max_peak(load_ratio);
        self.sum_load2 = self.sum_load2 + load_ratio * load_ratio;
        self.liftoff = self.liftoff + L::select(tyre_extension_n.gt(self.static_load_n), one, zero);
        self.peak_fa = self.peak_fa.max_peak(x[FA].abs());
        self.sum_power = self.sum_power + (x[FA] * (x[VS] - x[VU])).abs();
        let u = valve_v;
        if self.count > 1 {
            self.sum_du = self.sum_du + (u - self.previous_u).abs();
        }
        self.previous_u = u;
        let saturated = self.has_limit & u.abs().ge(self.u_limit);
        self.saturated = self.saturated + L::select(saturated, one, zero);
        // WkFilter::process: transposed direct form II biquads in cascade
        let mut a_w = acc;
        for (k, [b0, b1, b2, a1, a2]) in self.wk.into_iter().enumerate() {
            let y = b0 * a_w + self.wk_s1[k];
            let s1 = b1 * a_w - a1 * y + self.wk_s2[k];
            let s2 = b2 * a_w - a2 * y;
            // as `Biquad::process`: a decayed section is put at rest, both states at once
            let tiny = L::splat(NEGLIGIBLE);
            let rest = s1.abs().lt(tiny) & s2.abs().lt(tiny);
            self.wk_s1[k] = L::select(rest, L::splat(0.0), s1);
            self.wk_s2[k] = L::select(rest, L::splat(0.0), s2);
            a_w = y;
        }
        let sq = a_w * a_w;
        self.sum_aw2 = self.sum_aw2 + sq;
        self.sum_aw4 = self.sum_aw4 + sq * sq;
        self.peak_aw = self.peak_aw.max_peak(a_w.abs());
    }

    /// Back to rest in lane `i` (its filter states; its sums are discarded anyway).
    fn reset_lane(&mut self, i: usize) {
        for k in 0..4 {
            self.wk_s1[k].set(i, 0.0);
            self.wk_s2[k].set(i, 0.0);
        }
    }

    /// `MetricsAccumulator::finish` (with `ComfortAccumulator::finish`) and
    /// `CostTerms::means` of lane `i`.
    fn finish(&self, i: usize, dt_s: f64, rattle_space_m: f64) -> RunOutput {
        let n = self.count.max(1) as f64;
        let duration_s = (self.count.saturating_sub(1)).max(1) as f64 * dt_s;
        let a_w = if self.count > 0 {
            (self.sum_aw2.get(i) / self.count as f64).sqrt()
        } else {
            0.0
        };
        let vdv = (self.sum_aw4.get(i) * dt_s).powf(0.25);
        let crest_factor = if a_w > 0.0 {
            self.peak_aw.get(i) / a_w
        } else {
            0.0
        };
        let peak_defl = self.peak_defl.get(i);
        let metrics = Metrics {
            peak_body_disp_m: self.peak_xs.get(i),
            rms_body_disp_m: (self.sum_xs2.get(i) / n).sqrt(),
            rms_body_accel_m_s2: (self.sum_acc2.get(i) / n).sqrt(),
            peak_body_accel_m_s2: self.peak_acc.get(i),
            peak_susp_defl_m: peak_defl,
            rms_susp_defl_m: (self.sum_defl2.get(i) / n).sqrt(),
            rms_tire_defl_m: (self.sum_tyre2.get(i) / n).sqrt(),
            peak_tire_load_ratio: self.peak_load.get(i),
            rms_tire_load_ratio: (self.sum_load2.get(i) / n).sqrt(),
            tire_liftoff_fraction: self.liftoff.get(i) / n,
            working_space_used: peak_defl / rattle_space_m,
            peak_actuator_force_n: self.peak_fa.get(i),
            mean_actuator_power_w: self.sum_power.get(i) / n,
            rms_valve_v: (self.sum_u2.get(i) / n).sqrt(),
            valve_chatter_v_s: self.sum_du.get(i) / duration_s,
            valve_saturation_fraction: self.saturated.get(i) / n,
            weighted_rms_accel_m_s2: a_w,
            vdv_m_s175: vdv,
            crest_factor,
        };
        let cost_terms = [
            self.sum_xs2,
            self.sum_vs2,
            self.sum_defl2,
            self.sum_acc2,
            self.sum_tyre2,
            self.sum_u2,
        ]
        .map(|s| s.get(i) / n);
        RunOutput {
            metrics,
            cost_terms,
        }
    }
}

/// The bound of state `index` (`Limits::bound` of `crate::sim`).
fn bound(limits: &Limits, index: usize) -> f64 {
    match index {
        XS | XU => limits.displacement_m,
        VS | VU => limits.velocity_m_s,
        FA => limits.force_n,
        _ => f64::MAX,
    }
}

/// The cheap test of `crate::sim::check` per lane: every state within its bound (false with
/// NaN), displacements measured from the road.
#[inline(always)]
fn within_bounds<L: Lane>(x: &[L; N_STATES], road_m: L, limits: &[L; N_STATES]) -> L::Mask {
    let measured = |i: usize| match i {
        XS | XU => x[i] - road_m,
        _ => x[i],
    };
    let mut ok = measured(0).abs().le(limits[0]);
    for i in 1..N_STATES {
        ok = ok & measured(i).abs().le(limits[i]);
    }
    ok
}

/// The culprit loop of `crate::sim::check` for one lane's state.
fn culprit(
    x: &[f64; N_STATES],
    road_m: f64,
    limits: &Limits,
    step: usize,
    t_s: f64,
) -> Option<Divergence> {
    for i in 0..N_STATES {
        let value = x[i];
        let measured = match i {
            XS | XU => value - road_m,
            _ => value,
        };
        let bound = if !value.is_finite() {
            None
        } else if measured.abs() > bound(limits, i) {
            Some(bound(limits, i))
        } else {
            continue;
        };
        return Some(Divergence {
            step,
            t_s,
            state: StateVar::ALL[i],
            value,
            road_m,
            bound,
        });
    }
    None
}

/// Runs `specs` (at most `L::WIDTH`; missing lanes repeat the last spec and are dropped) as
/// `crate::sim::simulate` runs one, and returns each lane's outcome. Without `METRICS` only
/// the cost terms are summed (what the tuner's paper cost needs; the Wk filter and the other
/// metrics are about an eighth of the step) and the outcome's `metrics` mean nothing: the
/// caller drops them.
#[inline(always)]
pub(super) fn run<L: Lane, R: Road + ?Sized, const METRICS: bool>(
    shared: &Shared<'_, R>,
    specs: &[LaneSpec],
) -> Vec<Result<RunOutput, Divergence>> {
    let live = specs.len();
    debug_assert!((1..=L::WIDTH).contains(&live));
    let padded: Vec<LaneSpec> = (0..L::WIDTH).map(|i| specs[i.min(live - 1)]).collect();
    let specs = &padded[..];
    let Shared {
        road,
        timing,
        limits,
        kind,
        actuation,
        filter,
    } = *shared;
    let plant = Plant::<L>::new(specs);
    let mut controller = Controller::<L>::new(kind, timing.ts_s, specs);
    let mut acc = Accumulators::<L>::new(specs, actuation, filter);
    let bounds: [L; N_STATES] = std::array::from_fn(|i| L::splat(bound(limits, i)));
    let mut diverged: Vec<Option<Divergence>> = vec![None; L::WIDTH];
    let mut remaining = live;

    let steps = timing.steps();
    let per_sample = timing.steps_per_sample();
    let dt = timing.dt_s;
    let mut x = [L::splat(0.0); N_STATES];
    let mut valve_v = L::splat(0.0);
    let mut road_m = road.height(0.0);
    let mut until_sample = 0;
    for step in 0..=steps {
        let t_s = step as f64 * dt;
        if !within_bounds(&x, L::splat(road_m), &bounds).all() {
            for lane in 0..L::WIDTH {
                let state: [f64; N_STATES] = std::array::from_fn(|i| x[i].get(lane));
                let Some(divergence) = culprit(&state, road_m, limits, step, t_s) else {
                    continue;
                };
                if lane < live && diverged[lane].is_none() {
                    diverged[lane] = Some(divergence);
                    remaining -= 1;
                }
                // the lane is done: park it at rest so its values stay finite
                for v in &mut x {
                    v.set(lane, 0.0);
                }
                controller.reset_lane(lane);
                acc.reset_lane(lane);
            }
            if remaining == 0 {
                break;
            }
        }
        // `step % per_sample == 0` without an integer division each step
        if until_sample == 0 {
            let desired_force_n;
            (desired_force_n, valve_v) = controller.update(&x, L::splat(road_m));
            // `IdealForceCar::hold`: Fa = Fd from this sample on
            if actuation == Actuation::Ideal {
                x[FA] = desired_force_n;
            }
            until_sample = per_sample;
        }
        until_sample -= 1;
        let body_accel = plant.body_accel_m_s2(actuation, &x);
        acc.observe_cost_terms(&x, L::splat(road_m), valve_v, body_accel);
        if METRICS {
            acc.observe_metrics(&x, L::splat(road_m), valve_v, body_accel);
        }
        if step == steps {
            break;
        }
        let road_mid_m = L::splat(road.height(t_s + 0.5 * dt));
        let road_end = road.height((step + 1) as f64 * dt);
        let road_at = [L::splat(road_m), road_mid_m, L::splat(road_end)];
        x = rk4_step(&plant, actuation, &x, dt, valve_v, road_at);
        // as `crate::sim::simulate_plant`: decayed states flushed to zero (in place: `map`
        // would copy the state through memcpy every step)
        for v in &mut x {
            *v = flush_lanes(*v);
        }
        road_m = road_end;
    }
    diverged
        .into_iter()
        .take(live)
        .enumerate()
        .map(|(lane, d)| match d {
            Some(divergence) => Err(divergence),
            None => Ok(acc.finish(lane, dt, specs[lane].rattle_space_m)),
        })
        .collect()
}
