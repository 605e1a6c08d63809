//! The decision vector `susp tune` searches, which depends on the force loop the FSTSMC runs
//! through (`[force_loop] kind`): the five sliding-mode gains `[c, gamma, mu, k1, k2]`, then the
//! gains of that loop.
//!
//! | loop | vector | loop gains |
//! |---|---|---|
//! | `pid` | `[c, gamma, mu, k1, k2, kp, ki, kd]` | the paper's eight ([`TUNED_NAMES`]) |
//! | `flow` | `[c, gamma, mu, k1, k2, k_f]` | `k_f`, the only gain of the flow law that is a rate |
//! | `backstepping` | `[c, gamma, mu, k1, k2, k_f, k_v, k_c]` | the three rates of its Lyapunov design |
//!
//! A model loop reads neither kp, ki nor kd, so they are not searched through it; flow reads
//! neither k_v nor k_c ([`crate::control::force_loop::Flow`]). The other keys of `[force_loop]`
//! (horizon, rate_ff, rate_filter_s, adaptation) stay as configured.
//!
//! On the semi-active damper (`[actuator] kind = "semi-active"`) the tune searches the gains of
//! the configured semi-active law instead ([`DecisionVector::semi_active`],
//! [`SEMI_ACTIVE_GAINS`]): no force loop runs there.
//!
//! | mode | vector |
//! |---|---|
//! | `skyhook` | `[sky_c]` |
//! | `groundhook` | `[gnd_c]` |
//! | `hybrid` | `[sky_c, gnd_c, hybrid_alpha]` |
//! | `sh-add` | `[sh_add_alpha]` |
//! | `clipped-lqr` | `[lqr_rho_tyre, lqr_rho_defl]` |
//!
//! `skyhook-on-off` and `add` switch between c_min and c_max and have no gain to search.
//!
//! The LQR on a force actuator (`--controller lqr`, [`DecisionVector::lqr`]) searches its two
//! weights, then the gains of its force loop exactly as fstsmc's vector holds them (the same
//! code, [`DecisionVector::loop_names`]); on the ideal actuator no force loop runs (`Fa = Fd`)
//! and the vector is the weights alone. With `[preview] time_s > 0` the weights give both the
//! feedback and the preview gains ([`crate::control::Lqr::with_preview`]), so the same vector
//! tunes the preview law.
//!
//! | loop | vector |
//! |---|---|
//! | `pid` | `[lqr_rho_tyre, lqr_rho_defl, kp, ki, kd]` |
//! | `flow` | `[lqr_rho_tyre, lqr_rho_defl, k_f]` |
//! | `backstepping` | `[lqr_rho_tyre, lqr_rho_defl, k_f, k_v, k_c]` |
//! | ideal actuator | `[lqr_rho_tyre, lqr_rho_defl]` |

use super::settings::TuneSettings;
use super::space::Param;
use crate::control::force_loop::{ForceLoopGains, ForceLoopKind};
use crate::control::gains::TUNED_NAMES;
use crate::control::{Gains, SemiActiveLaw};
use crate::model::SemiActiveDamper;

/// The sliding-mode gains every fstsmc vector starts with (the pid loop's kp, ki, kd follow
/// them in [`TUNED_NAMES`]).
const SLIDING: usize = 5;

/// The keys of lqr's weights, the head of its vector (their boxes are those of
/// [`SEMI_ACTIVE_GAINS`], shared with clipped-lqr).
const LQR_WEIGHTS: [&str; 2] = ["lqr_rho_tyre", "lqr_rho_defl"];

/// One force-loop gain the tuner can search: its key (in `[force_loop]`, `[tune.bounds]` and
/// gains files), unit, default search box and how to read and write it.
#[derive(Debug, Clone, Copy)]
pub struct LoopGain {
    /// The key.
    pub key: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// The default search box (log10 searched).
    pub bounds: Param,
    /// Reads it.
    pub get: fn(&ForceLoopGains) -> f64,
    /// Writes it.
    pub set: fn(&mut ForceLoopGains, f64),
}

/// The model loops' tunable gains and their default boxes, all searched in log10 (each matters
/// over decades). At Ts = 1 ms, the sample period of the design case
/// (`configs/design-1khz.toml`):
///
/// - `k_f` in [10, 2000] 1/s. The one-sample spool command makes the force rate ramp from one
///   sample's target to the next, so the force error of a held Fd follows
///   `e[n+2] - e[n+1] = -(k_f Ts / 2) (e[n+1] + e[n])`, whose roots are inside the unit circle
///   (Jury's test) iff `0 < k_f Ts < 2`: 2000 1/s is that bound at 1 ms. 10 1/s is about the
///   body's natural frequency `sqrt(Ks/Ms)` = 7.6 rad/s; a slower loop does not deliver the
///   force at the body mode.
/// - `k_v` in [10, 2000] 1/s. Step 2 of backstepping moves the spool by `Ts` times the wanted
///   rate each sample, so the spool error follows `e2[n+1] = (1 - k_v Ts) e2[n]`, stable iff
///   `0 < k_v Ts < 2` (the default 1000 is the one-sample spool).
/// - `k_c` in [1, 2000] 1/s. The errors of backstepping obey `s^2 + (k_f + k_v) s + k_f k_v +
///   k_c^2 = 0` (the cross term of step 2 at `psi = psi0`): `k_c` acts as a frequency beside
///   `sqrt(k_f k_v)`, inert at 1 1/s (`k_c^2` against `k_f k_v >= 100` in the box) and bounded
///   as the other rates at `2 / Ts`.
pub const LOOP_GAINS: [LoopGain; 3] = [
    LoopGain {
        key: "k_f",
        unit: "1/s",
        bounds: Param::log(10.0, 2000.0),
        get: |g| g.k_f,
        set: |g, v| g.k_f = v,
    },
    LoopGain {
        key: "k_v",
        unit: "1/s",
        bounds: Param::log(10.0, 2000.0),
        get: |g| g.k_v,
        set: |g, v| g.k_v = v,
    },
    LoopGain {
        key: "k_c",
        unit: "1/s",
        bounds: Param::log(1.0, 2000.0),
        get: |g| g.k_c,
        set: |g, v| g.k_c = v,
    },
];

/// One gain of a semi-active law the tuner searches: its key (in `[gains]` and gains files),
/// unit, search box (from the damper's range where the gain is a damping coefficient) and how
/// to read and write it.
#[derive(Debug, Clone, Copy)]
pub struct SemiActiveGain {
    /// The key.
    pub key: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// The search box for the damper of `[actuator.semi_active]`.
    pub bounds: fn(&SemiActiveDamper) -> Param,
    /// Reads it.
    pub get: fn(&Gains) -> f64,
    /// Writes it.
    pub set: fn(&mut Gains, f64),
}

/// The semi-active laws' tunable gains and their boxes ([`SemiActiveLaw`] has each law):
///
/// - `sky_c` and `gnd_c` in [c_min, 10 c_max], log10 searched (a span of 100 with the default
///   damper, [300, 30 000] N s/m). Skyhook asks `c = c_sky vs / dv` (groundhook `-c_gnd vu /
///   dv`), clipped to [c_min, c_max]. At c_sky = c_min the law asks more than c_min only where
///   `|vs| > |dv|`, below the body resonance, and is the soft damper elsewhere; lower, it is
///   the soft damper nearly everywhere. At 10 c_max it asks c_max wherever `vs / dv > 0.1`,
///   nearly the on-off law (`skyhook-on-off`, a mode of its own); higher adds nothing.
/// - `hybrid_alpha` in [0, 1], linear: its whole range, groundhook (0) to skyhook (1)
///   (Goncalves & Ahmadian 2003).
/// - `sh_add_alpha` in [1, 1000] rad/s, log10: the switch frequency of Savaresi & Spelta 2007
///   (skyhook below, ADD above). The default car's body mode is 7.6 rad/s and its wheel hop
///   59 rad/s; at 1 rad/s the law is ADD over the whole band a road excites, at 1000 rad/s
///   skyhook over it, so the box holds both pure laws and every switch between.
/// - `lqr_rho_tyre` in [0.17, 1700] (m/s^2)^2 and `lqr_rho_defl` in [0.42, 4200] 1/s^4, log10:
///   two decades either side of lqr's defaults (17 and 42, the H2 front's point at passive's
///   RMS tyre load and deflection, [`crate::analysis::lqr::DEFAULT_RHO_TYRE`]), which spans the
///   front from comfort first to road holding first; within the weights' range [1e-4, 1e7].
pub const SEMI_ACTIVE_GAINS: [SemiActiveGain; 6] = [
    SemiActiveGain {
        key: "sky_c",
        unit: "N s/m",
        bounds: |d| Param::log(d.c_min_n_s_m, 10.0 * d.c_max_n_s_m),
        get: |g| g.sky_c,
        set: |g, v| g.sky_c = v,
    },
    SemiActiveGain {
        key: "gnd_c",
        unit: "N s/m",
        bounds: |d| Param::log(d.c_min_n_s_m, 10.0 * d.c_max_n_s_m),
        get: |g| g.gnd_c,
        set: |g, v| g.gnd_c = v,
    },
    SemiActiveGain {
        key: "hybrid_alpha",
        unit: "-",
        bounds: |_| Param::linear(0.0, 1.0),
        get: |g| g.hybrid_alpha,
        set: |g, v| g.hybrid_alpha = v,
    },
    SemiActiveGain {
        key: "sh_add_alpha",
        unit: "rad/s",
        bounds: |_| Param::log(1.0, 1000.0),
        get: |g| g.sh_add_alpha,
        set: |g, v| g.sh_add_alpha = v,
    },
    SemiActiveGain {
        key: "lqr_rho_tyre",
        unit: "(m/s^2)^2",
        bounds: |_| {
            let d = crate::analysis::lqr::DEFAULT_RHO_TYRE;
            Param::log(d / 100.0, d * 100.0)
        },
        get: |g| g.lqr_rho_tyre,
        set: |g, v| g.lqr_rho_tyre = v,
    },
    SemiActiveGain {
        key: "lqr_rho_defl",
        unit: "1/s^4",
        bounds: |_| {
            let d = crate::analysis::lqr::DEFAULT_RHO_DEFL;
            Param::log(d / 100.0, d * 100.0)
        },
        get: |g| g.lqr_rho_defl,
        set: |g, v| g.lqr_rho_defl = v,
    },
];

/// The gains `tune` searches for the semi-active law `law` (see [`SEMI_ACTIVE_GAINS`]; none
/// for the two-state laws).
pub fn semi_active_gains(law: SemiActiveLaw) -> Vec<&'static SemiActiveGain> {
    let keys: &[&str] = match law {
        SemiActiveLaw::Skyhook => &["sky_c"],
        SemiActiveLaw::Groundhook => &["gnd_c"],
        SemiActiveLaw::Hybrid => &["sky_c", "gnd_c", "hybrid_alpha"],
        SemiActiveLaw::ShAdd => &["sh_add_alpha"],
        SemiActiveLaw::ClippedLqr => &["lqr_rho_tyre", "lqr_rho_defl"],
        SemiActiveLaw::SkyhookOnOff | SemiActiveLaw::Add => &[],
    };
    keys.iter().map(|k| law_gain(k)).collect()
}

/// The entry `key` of [`SEMI_ACTIVE_GAINS`].
///
/// # Panics
/// If `key` is not in the table.
pub fn law_gain(key: &str) -> &'static SemiActiveGain {
    SEMI_ACTIVE_GAINS
        .iter()
        .find(|g| g.key == key)
        .unwrap_or_else(|| panic!("`{key}` is not a semi-active law's gain"))
}

/// A candidate of the tune: the controller gains and the force loop's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Every controller gain (the tuned ones and the others).
    pub gains: Gains,
    /// The force loop and its gains (the tuned ones and the others).
    pub force_loop: ForceLoopGains,
}

/// What a decision vector searches: its head (fstsmc's sliding-mode gains, lqr's weights, or
/// a semi-active law's gains alone) and whether the force loop's gains follow it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Searched {
    /// fstsmc: `[c, gamma, mu, k1, k2]`, then the loop's gains.
    Fstsmc,
    /// lqr on a force actuator: `[lqr_rho_tyre, lqr_rho_defl]`, then the loop's gains when
    /// `through_loop` (`false` on the ideal actuator, which runs no force loop).
    Lqr {
        /// Whether a force loop runs (a hydraulic actuator).
        through_loop: bool,
    },
    /// The semi-active law and the damper its boxes come from: its gains alone, no loop runs.
    SemiActive(SemiActiveLaw, SemiActiveDamper),
}

/// The layout of the decision vector for one force loop, or of one semi-active law; see the
/// module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecisionVector {
    /// The loop the candidates run through (not read for a semi-active law).
    pub force_loop: ForceLoopKind,
    /// What it searches.
    pub searched: Searched,
}

impl DecisionVector {
    /// The vector of fstsmc's candidates run through `force_loop`.
    pub fn new(force_loop: ForceLoopKind) -> Self {
        Self {
            force_loop,
            searched: Searched::Fstsmc,
        }
    }

    /// The vector of lqr's candidates: its weights, then the gains of `force_loop` as in
    /// fstsmc's vector when `through_loop` (a hydraulic actuator), none on the ideal actuator.
    pub fn lqr(force_loop: ForceLoopKind, through_loop: bool) -> Self {
        Self {
            force_loop,
            searched: Searched::Lqr { through_loop },
        }
    }

    /// The vector of the semi-active law `law` on `damper` (its gains of
    /// [`semi_active_gains`]; empty for the two-state laws, which a caller refuses to tune).
    pub fn semi_active(
        law: SemiActiveLaw,
        damper: SemiActiveDamper,
        force_loop: ForceLoopKind,
    ) -> Self {
        Self {
            force_loop,
            searched: Searched::SemiActive(law, damper),
        }
    }

    /// Whether it searches a semi-active law's gains.
    pub fn is_semi_active(&self) -> bool {
        matches!(self.searched, Searched::SemiActive(..))
    }

    /// The gains at its head that are boxed by [`SEMI_ACTIVE_GAINS`]: a semi-active law's, or
    /// lqr's weights (empty for fstsmc's vector).
    pub fn law_gains(&self) -> Vec<&'static SemiActiveGain> {
        match self.searched {
            Searched::Fstsmc => Vec::new(),
            Searched::Lqr { .. } => LQR_WEIGHTS.iter().map(|k| law_gain(k)).collect(),
            Searched::SemiActive(law, _) => semi_active_gains(law),
        }
    }

    /// Whether the force loop's gains follow the head.
    fn through_loop(&self) -> bool {
        match self.searched {
            Searched::Fstsmc => true,
            Searched::Lqr { through_loop } => through_loop,
            Searched::SemiActive(..) => false,
        }
    }

    /// The force-loop gains of `[force_loop]` it searches (none for `pid`, whose kp, ki, kd
    /// are controller gains, and none where no loop runs).
    pub fn loop_gains(&self) -> &'static [LoopGain] {
        if !self.through_loop() {
            return &[];
        }
        match self.force_loop {
            ForceLoopKind::Pid => &[],
            ForceLoopKind::Flow => &LOOP_GAINS[..1],
            ForceLoopKind::Backstepping => &LOOP_GAINS,
        }
    }

    /// The keys of the loop's part of the vector, fstsmc's and lqr's alike: `kp, ki, kd` for
    /// `pid`, the model loop's [`Self::loop_gains`] otherwise (none where no loop runs).
    pub fn loop_names(&self) -> Vec<&'static str> {
        if !self.through_loop() {
            return Vec::new();
        }
        match self.force_loop {
            ForceLoopKind::Pid => TUNED_NAMES[SLIDING..].to_vec(),
            _ => self.loop_gains().iter().map(|g| g.key).collect(),
        }
    }

    /// The keys of its head (before the loop's part).
    fn head_names(&self) -> Vec<&'static str> {
        match self.searched {
            Searched::Fstsmc => TUNED_NAMES[..SLIDING].to_vec(),
            _ => self.law_gains().iter().map(|g| g.key).collect(),
        }
    }

    /// The keys of its entries, in order.
    pub fn names(&self) -> Vec<&'static str> {
        let mut names = self.head_names();
        names.extend(self.loop_names());
        names
    }

    /// Its length: 8 for fstsmc through `pid` and `backstepping`, 6 through `flow`; lqr's two
    /// weights and the same loop gains; a semi-active law's gains.
    pub fn len(&self) -> usize {
        self.head_names().len() + self.loop_names().len()
    }

    /// Whether it has no entry (fstsmc's and lqr's vectors always have a head; the two-state
    /// semi-active laws have none).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The search box of each entry from the tune's settings: `t.bounds` and the scales of
    /// `t.design` for the controller gains (the sliding-mode gains and the pid loop's kp, ki,
    /// kd), `t.loop_bounds` for a model loop's; the boxes of [`SEMI_ACTIVE_GAINS`] (or their
    /// `[tune.bounds]` overrides, [`TuneSettings::law_bound`]) for a semi-active law's gains
    /// and lqr's weights.
    pub fn params(&self, t: &TuneSettings) -> Vec<Param> {
        let damper = match self.searched {
            Searched::SemiActive(_, damper) => damper,
            _ => SemiActiveDamper::default(),
        };
        let controller = |i: usize| {
            let (lo, hi) = t.bounds[i];
            Param {
                lo,
                hi,
                scale: t.design.scales[i],
            }
        };
        let mut params: Vec<Param> = match self.searched {
            Searched::Fstsmc => (0..SLIDING).map(controller).collect(),
            _ => self
                .law_gains()
                .iter()
                .map(|g| t.law_bound(g, &damper))
                .collect(),
        };
        if self.through_loop() {
            match self.force_loop {
                ForceLoopKind::Pid => params.extend((SLIDING..TUNED_NAMES.len()).map(controller)),
                _ => params.extend(self.loop_gains().iter().map(|g| t.loop_bound(g.key))),
            }
        }
        params
    }

    /// The vector of a candidate.
    pub fn of(&self, c: &Candidate) -> Vec<f64> {
        let tuned = c.gains.tuned_vector();
        let mut v: Vec<f64> = match self.searched {
            Searched::Fstsmc => tuned[..SLIDING].to_vec(),
            _ => self.law_gains().iter().map(|g| (g.get)(&c.gains)).collect(),
        };
        if self.through_loop() {
            match self.force_loop {
                ForceLoopKind::Pid => v.extend_from_slice(&tuned[SLIDING..]),
                _ => v.extend(self.loop_gains().iter().map(|g| (g.get)(&c.force_loop))),
            }
        }
        v
    }

    /// `base` with the entries of `v` (of length [`Self::len`]) written in; the kind of
    /// `base.force_loop` becomes this vector's (a semi-active law's keeps `base`'s loop).
    pub fn apply(&self, base: &Candidate, v: &[f64]) -> Candidate {
        assert_eq!(
            v.len(),
            self.len(),
            "the decision vector through `{}` has {} entries",
            self.force_loop,
            self.len()
        );
        let mut gains = base.gains;
        let head = self.head_names().len();
        match self.searched {
            Searched::Fstsmc => {
                let mut tuned = gains.tuned_vector();
                tuned[..SLIDING].copy_from_slice(&v[..SLIDING]);
                gains = gains.with_tuned_vector(&tuned);
            }
            _ => {
                for (g, &value) in self.law_gains().iter().zip(v) {
                    (g.set)(&mut gains, value);
                }
            }
        }
        if self.is_semi_active() {
            return Candidate {
                gains,
                force_loop: base.force_loop,
            };
        }
        let mut force_loop = ForceLoopGains {
            kind: self.force_loop,
            ..base.force_loop
        };
        let rest = &v[head..];
        match self.force_loop {
            ForceLoopKind::Pid if self.through_loop() => {
                let mut tuned = gains.tuned_vector();
                tuned[SLIDING..].copy_from_slice(rest);
                gains = gains.with_tuned_vector(&tuned);
            }
            _ => {
                for (g, &value) in self.loop_gains().iter().zip(rest) {
                    (g.set)(&mut force_loop, value);
                }
            }
        }
        Candidate { gains, force_loop }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_loop_maps_its_vector_to_its_gains_and_back() {
        let base = Candidate {
            gains: Gains::paper(),
            force_loop: ForceLoopGains::default(),
        };
        for kind in ForceLoopKind::ALL {
            let d = DecisionVector::new(kind);
            let v: Vec<f64> = (0..d.len()).map(|i| 1.5 + i as f64).collect();
            let c = d.apply(&base, &v);
            assert_eq!(d.of(&c), v, "{kind}: round trip");
            assert_eq!(d.names().len(), d.len());
            assert_eq!(c.force_loop.kind, kind);
            // the sliding-mode gains are the first five entries
            assert_eq!(c.gains.tuned_vector()[..5], v[..5]);
            for (name, value) in d.names().into_iter().zip(&v) {
                let read = match LOOP_GAINS.iter().find(|g| g.key == name) {
                    Some(g) => (g.get)(&c.force_loop),
                    None => crate::control::gains::GAINS
                        .iter()
                        .find(|g| g.key == name)
                        .map(|g| (g.get)(&c.gains))
                        .unwrap(),
                };
                assert_eq!(read, *value, "{kind}: `{name}`");
            }
            // every other gain is the base's
            let untouched_pid = kind != ForceLoopKind::Pid;
            assert_eq!(
                (c.gains.kp, c.gains.ki, c.gains.kd)
                    == (base.gains.kp, base.gains.ki, base.gains.kd),
                untouched_pid
            );
            assert_eq!(c.force_loop.horizon, base.force_loop.horizon);
        }
        assert_eq!(DecisionVector::new(ForceLoopKind::Pid).names(), TUNED_NAMES);
        assert_eq!(
            DecisionVector::new(ForceLoopKind::Flow).names(),
            ["c", "gamma", "mu", "k1", "k2", "k_f"]
        );
        let flow = DecisionVector::new(ForceLoopKind::Flow).apply(&base, &[1.0; 6]);
        assert_eq!(
            (flow.force_loop.k_v, flow.force_loop.k_c),
            (base.force_loop.k_v, base.force_loop.k_c),
            "flow does not search k_v, k_c"
        );
    }

    #[test]
    fn each_semi_active_law_maps_its_gains_and_its_boxes_are_gains_the_config_reads() {
        use crate::control::gains::{GAINS, Sign};
        let base = Candidate {
            gains: Gains::paper(),
            force_loop: ForceLoopGains::default(),
        };
        let damper = SemiActiveDamper::default();
        let laws = [
            SemiActiveLaw::Skyhook,
            SemiActiveLaw::SkyhookOnOff,
            SemiActiveLaw::Groundhook,
            SemiActiveLaw::Hybrid,
            SemiActiveLaw::Add,
            SemiActiveLaw::ShAdd,
            SemiActiveLaw::ClippedLqr,
        ];
        for law in laws {
            let d = DecisionVector::semi_active(law, damper, ForceLoopKind::Pid);
            let params = d.params(&TuneSettings::for_road(crate::road::RoadKind::Bump));
            assert_eq!(params.len(), d.len());
            let v: Vec<f64> = params.iter().map(|p| 0.5 * (p.lo + p.hi)).collect();
            let c = d.apply(&base, &v);
            assert_eq!(d.of(&c), v, "{law:?}");
            // nothing else moved: the eight fstsmc gains, the loop
            assert_eq!(c.gains.tuned_vector(), base.gains.tuned_vector());
            assert_eq!(c.force_loop, base.force_loop);
            for (g, p) in d.law_gains().iter().zip(&params) {
                let info = GAINS.iter().find(|i| i.key == g.key).unwrap();
                let ok = |x: f64| match info.sign {
                    Sign::Positive => x > 0.0,
                    Sign::Fraction => (0.0..=1.0).contains(&x),
                    Sign::Weight => (1e-4..=1e7).contains(&x),
                    _ => true,
                };
                assert!(ok(p.lo) && ok(p.hi), "{}: [{}, {}]", g.key, p.lo, p.hi);
                assert_eq!(g.unit, info.unit, "{}", g.key);
            }
        }
        let none = |law| DecisionVector::semi_active(law, damper, ForceLoopKind::Pid).is_empty();
        assert!(none(SemiActiveLaw::SkyhookOnOff) && none(SemiActiveLaw::Add));
        let sky = DecisionVector::semi_active(SemiActiveLaw::Skyhook, damper, ForceLoopKind::Pid);
        let p = sky.params(&TuneSettings::for_road(crate::road::RoadKind::Bump))[0];
        assert_eq!((p.lo, p.hi), (300.0, 30000.0));
    }

    #[test]
    fn lqrs_vector_is_its_weights_then_fstsmcs_loop_part_and_none_on_the_ideal_actuator() {
        let base = Candidate {
            gains: Gains::paper(),
            force_loop: ForceLoopGains::default(),
        };
        let t = TuneSettings::for_road(crate::road::RoadKind::Bump);
        for kind in ForceLoopKind::ALL {
            let fstsmc = DecisionVector::new(kind);
            let lqr = DecisionVector::lqr(kind, true);
            // the same loop part as fstsmc's, after the two weights
            assert_eq!(lqr.names()[..2], LQR_WEIGHTS);
            assert_eq!(lqr.names()[2..], fstsmc.names()[SLIDING..], "{kind}");
            assert_eq!(lqr.params(&t)[2..], fstsmc.params(&t)[SLIDING..], "{kind}");
            let v: Vec<f64> = (0..lqr.len()).map(|i| 2.5 + i as f64).collect();
            let c = lqr.apply(&base, &v);
            assert_eq!(lqr.of(&c), v, "{kind}: round trip");
            assert_eq!((c.gains.lqr_rho_tyre, c.gains.lqr_rho_defl), (2.5, 3.5));
            // the sliding-mode gains stay the base's
            assert_eq!(
                c.gains.tuned_vector()[..SLIDING],
                base.gains.tuned_vector()[..SLIDING]
            );
            assert_eq!(c.force_loop.kind, kind);
            // fstsmc's vector with the same loop entries moves the same loop gains
            let mut fv = fstsmc.of(&base);
            fv[SLIDING..].copy_from_slice(&v[2..]);
            let f = fstsmc.apply(&base, &fv);
            assert_eq!(f.force_loop, c.force_loop, "{kind}");
            assert_eq!(
                f.gains.tuned_vector()[SLIDING..],
                c.gains.tuned_vector()[SLIDING..]
            );
            // the ideal actuator runs no loop: the weights alone
            let ideal = DecisionVector::lqr(kind, false);
            assert_eq!(ideal.names(), LQR_WEIGHTS);
            let c = ideal.apply(&base, &[0.5, 600.0]);
            assert_eq!(
                c.gains,
                Gains {
                    lqr_rho_tyre: 0.5,
                    lqr_rho_defl: 600.0,
                    ..base.gains
                }
            );
            assert_eq!(
                c.force_loop,
                ForceLoopGains {
                    kind,
                    ..base.force_loop
                }
            );
        }
        // the weights' boxes are clipped-lqr's, and move with [tune.bounds]
        let clipped = DecisionVector::semi_active(
            SemiActiveLaw::ClippedLqr,
            SemiActiveDamper::default(),
            ForceLoopKind::Pid,
        );
        let lqr = DecisionVector::lqr(ForceLoopKind::Pid, false);
        assert_eq!(lqr.params(&t), clipped.params(&t));
        let mut moved = t.clone();
        moved.law_bounds[4] = Some(Param::log(1.0, 10.0));
        assert_eq!(lqr.params(&moved)[0], Param::log(1.0, 10.0));
        assert_eq!(lqr.params(&moved)[1], lqr.params(&t)[1]);
    }

    #[test]
    fn the_default_boxes_hold_the_defaults_and_the_config_ranges() {
        let defaults = ForceLoopGains::default();
        for g in LOOP_GAINS {
            let b = g.bounds;
            assert!(
                b.lo < (g.get)(&defaults) && (g.get)(&defaults) < b.hi,
                "{}",
                g.key
            );
            let (_, rule, _, _) = crate::config::force_loop::GAIN_RULES
                .iter()
                .find(|r| r.0 == g.key)
                .unwrap();
            assert!(rule.admits(b.lo) && rule.admits(b.hi), "{}", g.key);
        }
    }
}
