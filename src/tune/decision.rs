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

use super::settings::TuneSettings;
use super::space::Param;
use crate::control::Gains;
use crate::control::force_loop::{ForceLoopGains, ForceLoopKind};
use crate::control::gains::TUNED_NAMES;

/// The sliding-mode gains every vector starts with.
const SLIDING: usize = 5;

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

/// A candidate of the tune: the controller gains and the force loop's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Every controller gain (the tuned ones and the others).
    pub gains: Gains,
    /// The force loop and its gains (the tuned ones and the others).
    pub force_loop: ForceLoopGains,
}

/// The layout of the decision vector for one force loop; see the module documentation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DecisionVector {
    /// The loop the candidates run through.
    pub force_loop: ForceLoopKind,
}

impl DecisionVector {
    /// The vector of candidates run through `force_loop`.
    pub fn new(force_loop: ForceLoopKind) -> Self {
        Self { force_loop }
    }

    /// The force-loop gains of `[force_loop]` it searches (none for `pid`, whose kp, ki, kd
    /// are controller gains).
    pub fn loop_gains(&self) -> &'static [LoopGain] {
        match self.force_loop {
            ForceLoopKind::Pid => &[],
            ForceLoopKind::Flow => &LOOP_GAINS[..1],
            ForceLoopKind::Backstepping => &LOOP_GAINS,
        }
    }

    /// The keys of its entries, in order.
    pub fn names(&self) -> Vec<&'static str> {
        match self.force_loop {
            ForceLoopKind::Pid => TUNED_NAMES.to_vec(),
            _ => TUNED_NAMES[..SLIDING]
                .iter()
                .copied()
                .chain(self.loop_gains().iter().map(|g| g.key))
                .collect(),
        }
    }

    /// Its length: 8 for `pid` and `backstepping`, 6 for `flow`.
    pub fn len(&self) -> usize {
        match self.force_loop {
            ForceLoopKind::Pid => TUNED_NAMES.len(),
            _ => SLIDING + self.loop_gains().len(),
        }
    }

    /// Whether it has no entry (never: every vector has the sliding-mode gains).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The search box of each entry from the tune's settings: `t.bounds` and the scales of
    /// `t.design` for the controller gains, `t.loop_bounds` for the loop's.
    pub fn params(&self, t: &TuneSettings) -> Vec<Param> {
        let controller = |i: usize| {
            let (lo, hi) = t.bounds[i];
            Param {
                lo,
                hi,
                scale: t.design.scales[i],
            }
        };
        match self.force_loop {
            ForceLoopKind::Pid => (0..TUNED_NAMES.len()).map(controller).collect(),
            _ => (0..SLIDING)
                .map(controller)
                .chain(self.loop_gains().iter().map(|g| t.loop_bound(g.key)))
                .collect(),
        }
    }

    /// The vector of a candidate.
    pub fn of(&self, c: &Candidate) -> Vec<f64> {
        let tuned = c.gains.tuned_vector();
        match self.force_loop {
            ForceLoopKind::Pid => tuned.to_vec(),
            _ => tuned[..SLIDING]
                .iter()
                .copied()
                .chain(self.loop_gains().iter().map(|g| (g.get)(&c.force_loop)))
                .collect(),
        }
    }

    /// `base` with the entries of `v` (of length [`Self::len`]) written in; the kind of
    /// `base.force_loop` becomes this vector's.
    pub fn apply(&self, base: &Candidate, v: &[f64]) -> Candidate {
        assert_eq!(
            v.len(),
            self.len(),
            "the decision vector through `{}` has {} entries",
            self.force_loop,
            self.len()
        );
        let mut force_loop = ForceLoopGains {
            kind: self.force_loop,
            ..base.force_loop
        };
        let gains = match self.force_loop {
            ForceLoopKind::Pid => base.gains.with_tuned_vector(v),
            _ => {
                let mut tuned = base.gains.tuned_vector();
                tuned[..SLIDING].copy_from_slice(&v[..SLIDING]);
                for (g, &value) in self.loop_gains().iter().zip(&v[SLIDING..]) {
                    (g.set)(&mut force_loop, value);
                }
                base.gains.with_tuned_vector(&tuned)
            }
        };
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
