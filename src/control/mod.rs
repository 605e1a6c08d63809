//! Controllers (SPEC section 3). Every active controller is a cascade: an outer law turns the
//! measured state into a desired actuator force Fd, and an inner PID on the force error
//! `Fd - Fa` turns that into the servo-valve command u. The controller is digital: the
//! simulation calls [`Controller::update`] once per controller sample (every Ts) and holds its
//! output over the RK4 stages until the next sample (zero-order hold), so the result depends on
//! Ts and converges as dt shrinks at fixed Ts.

pub mod car_lqr;
pub mod decentralized;
pub mod force_loop;
pub mod fuzzy;
pub mod gains;
pub mod laws;
pub mod lqr;
pub mod preview;
pub mod semi_active;
pub mod signals;

use crate::model::{Actuator, FA, N_STATES, Vehicle};
use crate::numeric::Lane;

pub use force_loop::ForceLoopGains;
use force_loop::{Backstepping, Flow, ForceLoopDesign, ForceLoopKind};
pub use fuzzy::FuzzyEstimator;
pub use gains::Gains;
pub use laws::{DisplacementPid, Fstsmc, Smc, Stsmc};
pub use lqr::Lqr;
pub use preview::PreviewSettings;
pub use semi_active::{SemiActive, SemiActiveLaw};
pub use signals::Signals;

pub use crate::sim::{Command, Controller};

/// An outer law: desired actuator force from the state, with its own sampled integrators.
pub trait OuterLaw<L: Lane = f64> {
    /// Desired actuator force Fd [N]; integrators advance by Ts.
    fn desired_force_n(&mut self, x: &[L; N_STATES]) -> L;
    /// [`Self::desired_force_n`] with the road height `road_m` [m] under the tyre; a law that
    /// reads the tyre deflection `xu - xr` overrides it, the others ignore the road.
    #[inline(always)]
    fn desired_force_on_road_n(&mut self, x: &[L; N_STATES], road_m: L) -> L {
        let _ = road_m;
        self.desired_force_n(x)
    }
    /// dFd/dt [N/s] of the force just returned, from the law's own model at the measured state
    /// and road (called once per sample, after [`Self::desired_force_on_road_n`]), for the
    /// model-based force loops; `None` (the default) where the law has no model, and the loop
    /// differences Fd itself.
    #[inline(always)]
    fn desired_force_rate_n_s(&mut self, x: &[L; N_STATES], road_m: L) -> Option<L> {
        let _ = (x, road_m);
        None
    }
    /// See [`Controller::see_road`]: the road ahead, for a law with preview.
    #[inline(always)]
    fn see_road(&mut self, t_s: f64, road: &dyn Fn(f64) -> f64) {
        let _ = (t_s, road);
    }
    /// Integrators back to 0.
    fn reset(&mut self);
    /// Lane `lane`'s integrators back to 0 (see [`Controller::park_lane`]).
    fn park_lane(&mut self, lane: usize) {
        let _ = lane;
    }
    /// The inner signals the next call at `x` computes (lane 0), state unchanged; none by
    /// default.
    fn signals(&self, _x: &[L; N_STATES]) -> Signals {
        Signals::NONE
    }
}

/// The controller modes `susp` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ControllerKind {
    /// No actuator: spring and damper only.
    Passive,
    /// PID on body displacement gives Fd.
    Pid,
    /// First-order sliding mode.
    Smc,
    /// Super-twisting sliding mode, no fuzzy term.
    Stsmc,
    /// The paper's adaptive fuzzy super-twisting sliding mode controller.
    Fstsmc,
    /// Full-state LQR, the H2 optimum of the linear car (`Fd = -K z`).
    Lqr,
    /// Continuous skyhook on the semi-active damper ([`SemiActiveLaw::Skyhook`]).
    Skyhook,
    /// Two-state skyhook ([`SemiActiveLaw::SkyhookOnOff`]).
    SkyhookOnOff,
    /// Groundhook ([`SemiActiveLaw::Groundhook`]).
    Groundhook,
    /// Hybrid skyhook-groundhook ([`SemiActiveLaw::Hybrid`]).
    Hybrid,
    /// Acceleration-driven damper ([`SemiActiveLaw::Add`]).
    Add,
    /// Mixed skyhook-ADD ([`SemiActiveLaw::ShAdd`]).
    ShAdd,
    /// lqr clipped to the damper ([`SemiActiveLaw::ClippedLqr`]).
    ClippedLqr,
}

impl ControllerKind {
    /// The force-actuator modes and passive, in the order tables list them: what `compare`
    /// runs on the hydraulic and the ideal actuator.
    pub const ALL: [ControllerKind; 6] = [
        ControllerKind::Passive,
        ControllerKind::Pid,
        ControllerKind::Smc,
        ControllerKind::Stsmc,
        ControllerKind::Fstsmc,
        ControllerKind::Lqr,
    ];
    /// The semi-active damper's modes (`[actuator] kind = "semi-active"`), in table order.
    pub const SEMI_ACTIVE: [ControllerKind; 7] = [
        ControllerKind::Skyhook,
        ControllerKind::SkyhookOnOff,
        ControllerKind::Groundhook,
        ControllerKind::Hybrid,
        ControllerKind::Add,
        ControllerKind::ShAdd,
        ControllerKind::ClippedLqr,
    ];
    /// Every mode: [`Self::ALL`], then [`Self::SEMI_ACTIVE`].
    pub const EVERY: [ControllerKind; 13] = [
        ControllerKind::Passive,
        ControllerKind::Pid,
        ControllerKind::Smc,
        ControllerKind::Stsmc,
        ControllerKind::Fstsmc,
        ControllerKind::Lqr,
        ControllerKind::Skyhook,
        ControllerKind::SkyhookOnOff,
        ControllerKind::Groundhook,
        ControllerKind::Hybrid,
        ControllerKind::Add,
        ControllerKind::ShAdd,
        ControllerKind::ClippedLqr,
    ];
    /// Names as the command line and the config write them, in the order of [`Self::EVERY`].
    pub const NAMES: [&'static str; 13] = [
        "passive",
        "pid",
        "smc",
        "stsmc",
        "fstsmc",
        "lqr",
        "skyhook",
        "skyhook-on-off",
        "groundhook",
        "hybrid",
        "add",
        "sh-add",
        "clipped-lqr",
    ];

    /// The name used on the command line and in file names.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// Parses a name as [`Self::name`] gives it.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::EVERY.into_iter().find(|k| k.name() == name)
    }

    /// Whether the mode drives the actuator.
    pub fn is_active(self) -> bool {
        self != ControllerKind::Passive
    }

    /// The semi-active law of a semi-active mode, `None` for the others.
    pub fn semi_active_law(self) -> Option<SemiActiveLaw> {
        Some(match self {
            ControllerKind::Skyhook => SemiActiveLaw::Skyhook,
            ControllerKind::SkyhookOnOff => SemiActiveLaw::SkyhookOnOff,
            ControllerKind::Groundhook => SemiActiveLaw::Groundhook,
            ControllerKind::Hybrid => SemiActiveLaw::Hybrid,
            ControllerKind::Add => SemiActiveLaw::Add,
            ControllerKind::ShAdd => SemiActiveLaw::ShAdd,
            ControllerKind::ClippedLqr => SemiActiveLaw::ClippedLqr,
            _ => return None,
        })
    }

    /// Whether the mode sets the semi-active damper's coefficient (rather than a force).
    pub fn is_semi_active(self) -> bool {
        self.semi_active_law().is_some()
    }

    /// Whether the mode can drive an active plant with actuator `kind`: the semi-active modes
    /// the semi-active damper only, the force modes the hydraulic and the ideal actuator;
    /// passive any.
    pub fn runs_on(self, kind: crate::model::ActuatorKind) -> bool {
        use crate::model::ActuatorKind;
        !self.is_active() || self.is_semi_active() == (kind == ActuatorKind::SemiActive)
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The passive suspension's "controller": no force, no valve command.
#[derive(Debug, Clone, Copy, Default)]
pub struct Passive;

impl<L: Lane> Controller<L> for Passive {
    #[inline(always)]
    fn update(&mut self, _x: &[L; N_STATES]) -> Command<L> {
        Command::default()
    }
    fn reset(&mut self) {}
}

/// The inner loop: PID on the force error `e_F = Fd - Fa` gives the valve command, then the
/// command is clamped to +-u_max. The integral is updated before use and the derivative is a
/// backward difference over Ts, 0 at the first sample (SPEC section 3).
#[derive(Debug, Clone)]
pub struct ForcePid<L = f64> {
    /// Proportional gain [V/N].
    kp_v_n: L,
    /// Integral gain [V/(N s)].
    ki_v_n_s: L,
    /// Derivative gain [V s/N].
    kd_v_s_n: L,
    /// Valve command limit [V], +inf without one (clamping to +-inf changes nothing).
    u_limit_v: L,
    ts_s: L,
    integral_n_s: L,
    previous_error_n: L,
    first_sample: bool,
}

impl ForcePid<f64> {
    /// A force loop sampled every `ts_s` seconds; `u_max_v = None` switches the saturation
    /// off.
    pub fn new(kp: f64, ki: f64, kd: f64, u_max_v: Option<f64>, ts_s: f64) -> Self {
        Self::with_gains(kp, ki, kd, u_max_v.unwrap_or(f64::INFINITY), ts_s)
    }
}

impl<L: Lane> ForcePid<L> {
    /// The loop of gains `kp` [V/N], `ki` [V/(N s)], `kd` [V s/N] per lane, the valve limit
    /// `u_limit_v` [V] (+inf for none), sampled every `ts_s` seconds.
    pub fn with_gains(kp: L, ki: L, kd: L, u_limit_v: L, ts_s: f64) -> Self {
        Self {
            kp_v_n: kp,
            ki_v_n_s: ki,
            kd_v_s_n: kd,
            u_limit_v,
            ts_s: L::splat(ts_s),
            integral_n_s: L::splat(0.0),
            previous_error_n: L::splat(0.0),
            first_sample: true,
        }
    }

    /// Valve command [V] for a desired force and the measured force.
    #[inline(always)]
    pub fn valve_v(&mut self, desired_force_n: L, actual_force_n: L) -> L {
        let error_n = desired_force_n - actual_force_n;
        self.integral_n_s = self.integral_n_s + self.ts_s * error_n;
        let rate_n_s = if self.first_sample {
            L::splat(0.0)
        } else {
            (error_n - self.previous_error_n) / self.ts_s
        };
        self.first_sample = false;
        self.previous_error_n = error_n;
        let u =
            self.kp_v_n * error_n + self.ki_v_n_s * self.integral_n_s + self.kd_v_s_n * rate_n_s;
        u.clamp_sym(self.u_limit_v)
    }

    /// Integral and memory back to 0.
    pub fn reset(&mut self) {
        self.integral_n_s = L::splat(0.0);
        self.previous_error_n = L::splat(0.0);
        self.first_sample = true;
    }

    /// Lane `lane`'s integral and memory back to 0.
    pub fn park_lane(&mut self, lane: usize) {
        self.integral_n_s.set(lane, 0.0);
        self.previous_error_n.set(lane, 0.0);
    }

    /// This loop, just built with new gains, takes over the integral and the last force error
    /// of `old` (see [`AnyController::retuned`]).
    pub fn carry_memory(&mut self, old: &Self) {
        self.integral_n_s = old.integral_n_s;
        self.previous_error_n = old.previous_error_n;
        self.first_sample = old.first_sample;
    }
}

/// The inner loop of a cascade, which turns the desired force Fd into the valve command
/// (`[force_loop] kind`).
#[derive(Debug, Clone)]
pub enum ForceLoop<L = f64> {
    /// The paper's PID on the force error.
    Pid(ForcePid<L>),
    /// Flow compensation through the inverted orifice ([`force_loop::Flow`]).
    Flow(Flow<L>),
    /// Backstepping through the force and spool states ([`force_loop::Backstepping`]).
    Backstepping(Backstepping<L>),
}

impl<L: Lane> ForceLoop<L> {
    /// The loop of `designs[0].force_loop.kind` for every lane (one kind per batch), lane `i`
    /// with `gains[i]` (the PID's kp, ki, kd) and `designs[i]` (the model loops' gains, the
    /// nominal plant, the valve limit and Ts).
    pub fn for_lanes(gains: &[Gains], designs: &[ControllerDesign]) -> Self {
        let kind = designs[0].force_loop.kind;
        assert!(
            designs.iter().all(|d| d.force_loop.kind == kind),
            "one force loop per batch"
        );
        let ts_s = designs[0].ts_s;
        let model = |i: usize| {
            let d = &designs[i];
            ForceLoopDesign {
                gains: d.force_loop,
                actuator: d.nominal_actuator,
                vehicle: d.nominal_vehicle,
                u_max_v: d.u_max_v,
                ts_s: d.ts_s,
            }
        };
        match kind {
            ForceLoopKind::Pid => {
                let g = |f: fn(&Gains) -> f64| L::from_fn(|i| f(&gains[i]));
                let u_limit = L::from_fn(|i| designs[i].u_max_v.unwrap_or(f64::INFINITY));
                ForceLoop::Pid(ForcePid::with_gains(
                    g(|g| g.kp),
                    g(|g| g.ki),
                    g(|g| g.kd),
                    u_limit,
                    ts_s,
                ))
            }
            ForceLoopKind::Flow => ForceLoop::Flow(Flow::from_lanes(model)),
            ForceLoopKind::Backstepping => ForceLoop::Backstepping(Backstepping::from_lanes(model)),
        }
    }

    /// The valve command [V] for the desired force `desired_force_n` [N] at the measured state;
    /// `rate_n_s` is dFd/dt from the outer law's model where it has one (the PID ignores it,
    /// the model loops difference Fd without it).
    #[inline(always)]
    pub fn valve_v(&mut self, desired_force_n: L, rate_n_s: Option<L>, x: &[L; N_STATES]) -> L {
        match (self, rate_n_s) {
            (ForceLoop::Pid(pid), _) => pid.valve_v(desired_force_n, x[FA]),
            (ForceLoop::Flow(flow), Some(rate)) => flow.valve_v_with_rate(desired_force_n, rate, x),
            (ForceLoop::Flow(flow), None) => flow.valve_v(desired_force_n, x),
            (ForceLoop::Backstepping(b), Some(rate)) => {
                b.valve_v_with_rate(desired_force_n, rate, x)
            }
            (ForceLoop::Backstepping(b), None) => b.valve_v(desired_force_n, x),
        }
    }

    /// Memories and integrals back to their initial values.
    pub fn reset(&mut self) {
        match self {
            ForceLoop::Pid(pid) => pid.reset(),
            ForceLoop::Flow(flow) => flow.reset(),
            ForceLoop::Backstepping(b) => b.reset(),
        }
    }

    /// This loop, just built with new gains (the PID's of [`Gains`], the model loops' of the
    /// design), takes over the memory of `old` (see [`AnyController::retuned`]).
    pub fn carry_memory(&mut self, old: &Self) {
        match (self, old) {
            (ForceLoop::Pid(pid), ForceLoop::Pid(old)) => pid.carry_memory(old),
            (ForceLoop::Flow(flow), ForceLoop::Flow(old)) => flow.carry_memory(old),
            (ForceLoop::Backstepping(b), ForceLoop::Backstepping(old)) => b.carry_memory(old),
            // one design has one loop kind
            (this, old) => this.clone_from(old),
        }
    }

    /// Lane `lane`'s memories back to rest (see [`Controller::park_lane`]).
    pub fn park_lane(&mut self, lane: usize) {
        match self {
            ForceLoop::Pid(pid) => pid.park_lane(lane),
            ForceLoop::Flow(flow) => flow.reset_lane(lane),
            ForceLoop::Backstepping(b) => b.reset_lane(lane),
        }
    }
}

/// An outer law over the inner force loop.
#[derive(Debug, Clone)]
pub struct Cascade<O, L = f64> {
    /// The outer law giving Fd.
    pub outer: O,
    /// The inner force loop giving u.
    pub inner: ForceLoop<L>,
}

impl<L: Lane, O: OuterLaw<L>> Cascade<O, L> {
    /// The inner signals the next update at `x` computes (lane 0), without changing any state
    /// ([`signals::Recording`] reads them).
    pub fn signals(&self, x: &[L; N_STATES]) -> Signals {
        self.outer.signals(x)
    }
}

impl<L: Lane, O: OuterLaw<L>> Controller<L> for Cascade<O, L> {
    #[inline(always)]
    fn update(&mut self, x: &[L; N_STATES]) -> Command<L> {
        self.update_on_road(x, L::splat(0.0))
    }
    #[inline(always)]
    fn update_on_road(&mut self, x: &[L; N_STATES], road_m: L) -> Command<L> {
        let desired_force_n = self.outer.desired_force_on_road_n(x, road_m);
        let rate_n_s = self.outer.desired_force_rate_n_s(x, road_m);
        let valve_v = self.inner.valve_v(desired_force_n, rate_n_s, x);
        Command {
            desired_force_n,
            valve_v,
        }
    }
    #[inline(always)]
    fn see_road(&mut self, t_s: f64, road: &dyn Fn(f64) -> f64) {
        self.outer.see_road(t_s, road);
    }
    fn reset(&mut self) {
        self.outer.reset();
        self.inner.reset();
    }
    fn park_lane(&mut self, lane: usize) {
        self.outer.park_lane(lane);
        self.inner.park_lane(lane);
    }
}

/// Any of the modes, dispatched without a virtual call, for `L::WIDTH` runs (one mode, per
/// lane gains and designs).
#[derive(Debug, Clone)]
pub enum AnyController<L = f64> {
    /// See [`Passive`].
    Passive(Passive),
    /// See [`DisplacementPid`].
    Pid(Cascade<DisplacementPid<L>, L>),
    /// See [`Smc`].
    Smc(Cascade<Smc<L>, L>),
    /// See [`Stsmc`].
    Stsmc(Cascade<Stsmc<L>, L>),
    /// See [`Fstsmc`].
    Fstsmc(Cascade<Fstsmc<L>, L>),
    /// See [`Lqr`].
    Lqr(Cascade<Lqr<L>, L>),
    /// Every semi-active mode (see [`SemiActive`]).
    SemiActive(SemiActive<L>),
}

/// What a controller is designed with, apart from its gains: the model it assumes and the
/// device it runs on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerDesign {
    /// The nominal body mass Ms [kg] of Fd = Ms uc; it stays nominal when the plant's mass is
    /// perturbed, since the controller does not know the perturbation.
    pub sprung_mass_kg: f64,
    /// Valve command limit [V] of the force loop's clamp; `None` switches it off.
    pub u_max_v: Option<f64>,
    /// Sample period Ts [s]: the integrators and the derivative advance by it.
    pub ts_s: f64,
    /// The nominal vehicle the LQR gain is designed for (its sprung mass is `sprung_mass_kg`
    /// when the configuration builds the design); like the mass it stays nominal under a
    /// perturbed plant.
    pub nominal_vehicle: Vehicle,
    /// The nominal actuator the model-based force loops assume (nominal under a perturbed
    /// plant: they read only the measured states).
    pub nominal_actuator: Actuator,
    /// The force loop and the gains of the model-based ones.
    pub force_loop: ForceLoopGains,
    /// What the controller sees of the road ahead (`[preview]`; read by `lqr`).
    pub preview: PreviewSettings,
}

impl AnyController<f64> {
    /// Builds a mode from its gains and its design.
    pub fn new(kind: ControllerKind, gains: &Gains, design: &ControllerDesign) -> Self {
        Self::for_lanes(
            kind,
            std::slice::from_ref(gains),
            std::slice::from_ref(design),
        )
    }
}

impl<L: Lane> AnyController<L> {
    /// A mode for `L::WIDTH` runs, lane `i` with `gains[i]` and `designs[i]` (one sample
    /// period for all: that of lane 0).
    pub fn for_lanes(kind: ControllerKind, gains: &[Gains], designs: &[ControllerDesign]) -> Self {
        assert!(gains.len() == L::WIDTH && designs.len() == L::WIDTH);
        let ts_s = designs[0].ts_s;
        debug_assert!(designs.iter().all(|d| d.ts_s == ts_s), "one sample period");
        if let Some(law) = kind.semi_active_law() {
            return AnyController::SemiActive(SemiActive::for_lanes(law, gains, designs));
        }
        let inner = ForceLoop::for_lanes(gains, designs);
        let ms = L::from_fn(|i| designs[i].sprung_mass_kg);
        match kind {
            ControllerKind::Passive => AnyController::Passive(Passive),
            ControllerKind::Pid => AnyController::Pid(Cascade {
                outer: DisplacementPid::for_lanes(gains, ts_s),
                inner,
            }),
            ControllerKind::Smc => AnyController::Smc(Cascade {
                outer: Smc::for_lanes(gains, ms),
                inner,
            }),
            ControllerKind::Stsmc => AnyController::Stsmc(Cascade {
                outer: Stsmc::for_lanes(gains, ms, ts_s),
                inner,
            }),
            ControllerKind::Fstsmc => AnyController::Fstsmc(Cascade {
                outer: Fstsmc::for_lanes(gains, ms, ts_s, FuzzyEstimator::paper()),
                inner,
            }),
            ControllerKind::Lqr => {
                AnyController::Lqr(Cascade {
                    outer: Lqr::for_lanes(gains, |i| designs[i].nominal_vehicle, ts_s)
                        .with_preview(&designs[0].preview, gains, |i| designs[i].nominal_vehicle),
                    inner,
                })
            }
            _ => unreachable!("{kind} is semi-active"),
        }
    }
}

impl AnyController<f64> {
    /// The mode `kind` built afresh from `gains` and `design` (an LQR is designed again for
    /// new weights), carrying on from this controller's memory: the integrals, m, phi_hat,
    /// the force loop's memory and the road seen so far stay, the gains are the new ones from
    /// the next sample on. A tool that changes a gain during a run (the FMUs' tunable
    /// parameters, `crate::fmi`) gets the run of a controller whose gain is the new one from
    /// that sample on; with the same gains the run is unchanged to the bit.
    ///
    /// # Panics
    /// If `kind` is not the mode of this controller.
    pub fn retuned(&self, kind: ControllerKind, gains: &Gains, design: &ControllerDesign) -> Self {
        let mut fresh = Self::new(kind, gains, design);
        match (&mut fresh, self) {
            (AnyController::Passive(_), AnyController::Passive(_)) => {}
            (AnyController::Pid(c), AnyController::Pid(old)) => {
                c.outer.carry_memory(&old.outer);
                c.inner.carry_memory(&old.inner);
            }
            // first-order sliding mode has no memory of its own
            (AnyController::Smc(c), AnyController::Smc(old)) => c.inner.carry_memory(&old.inner),
            (AnyController::Stsmc(c), AnyController::Stsmc(old)) => {
                c.outer.carry_memory(&old.outer);
                c.inner.carry_memory(&old.inner);
            }
            (AnyController::Fstsmc(c), AnyController::Fstsmc(old)) => {
                c.outer.carry_memory(&old.outer);
                c.inner.carry_memory(&old.inner);
            }
            (AnyController::Lqr(c), AnyController::Lqr(old)) => {
                c.outer.carry_memory(&old.outer);
                c.inner.carry_memory(&old.inner);
            }
            (AnyController::SemiActive(c), AnyController::SemiActive(old))
                if c.law() == old.law() =>
            {
                c.carry_memory(old)
            }
            _ => panic!("retuned as {kind}, another mode than the controller's"),
        }
        fresh
    }
}

/// `$body` with `$c` bound to the mode's controller, for every mode.
macro_rules! each_mode {
    ($self:expr, $c:ident => $body:expr) => {
        match $self {
            AnyController::Passive($c) => $body,
            AnyController::Pid($c) => $body,
            AnyController::Smc($c) => $body,
            AnyController::Stsmc($c) => $body,
            AnyController::Fstsmc($c) => $body,
            AnyController::Lqr($c) => $body,
            AnyController::SemiActive($c) => $body,
        }
    };
}

impl<L: Lane> AnyController<L> {
    /// The inner signals the next update at `x` computes (lane 0), without changing any state
    /// ([`signals::Recording`] reads them); none for passive.
    pub fn signals(&self, x: &[L; N_STATES]) -> Signals {
        match self {
            AnyController::Passive(_) | AnyController::SemiActive(_) => Signals::NONE,
            AnyController::Pid(c) => c.signals(x),
            AnyController::Smc(c) => c.signals(x),
            AnyController::Stsmc(c) => c.signals(x),
            AnyController::Fstsmc(c) => c.signals(x),
            AnyController::Lqr(c) => c.signals(x),
        }
    }
}

impl<L: Lane> Controller<L> for AnyController<L> {
    #[inline(always)]
    fn update(&mut self, x: &[L; N_STATES]) -> Command<L> {
        each_mode!(self, c => c.update(x))
    }
    #[inline(always)]
    fn update_on_road(&mut self, x: &[L; N_STATES], road_m: L) -> Command<L> {
        each_mode!(self, c => c.update_on_road(x, road_m))
    }
    #[inline(always)]
    fn see_road(&mut self, t_s: f64, road: &dyn Fn(f64) -> f64) {
        each_mode!(self, c => Controller::<L>::see_road(c, t_s, road))
    }
    fn reset(&mut self) {
        each_mode!(self, c => Controller::<L>::reset(c))
    }
    fn park_lane(&mut self, lane: usize) {
        each_mode!(self, c => Controller::<L>::park_lane(c, lane))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_pid_matches_hand_computation_and_clamps() {
        let ts = 1e-4;
        let mut pid = ForcePid::new(2.0, 10.0, 0.5, None, ts);
        // first sample: e = 3, I = 3e-4, derivative 0
        let u1 = pid.valve_v(5.0, 2.0);
        assert!((u1 - (2.0 * 3.0 + 10.0 * 3e-4)).abs() < 1e-12);
        // second: e = 1, I = 4e-4, de/dt = (1 - 3)/1e-4 = -2e4
        let u2 = pid.valve_v(5.0, 4.0);
        assert!((u2 - (2.0 * 1.0 + 10.0 * 4e-4 + 0.5 * -2e4)).abs() < 1e-9);
        let mut clamped = ForcePid::new(2.0, 10.0, 0.5, Some(10.0), ts);
        assert_eq!(clamped.valve_v(1e6, 0.0), 10.0);
        assert_eq!(clamped.valve_v(-1e6, 0.0), -10.0);
        clamped.reset();
        assert!(
            (clamped.valve_v(5.0, 2.0) - u1).abs() < 1e-12,
            "reset forgets the past"
        );
    }

    #[test]
    fn kinds_round_trip_their_names() {
        for k in ControllerKind::EVERY {
            assert_eq!(ControllerKind::from_name(k.name()), Some(k));
        }
        assert_eq!(ControllerKind::from_name("lqr"), Some(ControllerKind::Lqr));
        assert_eq!(ControllerKind::from_name("hinf"), None);
    }
}
