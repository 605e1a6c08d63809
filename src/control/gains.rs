//! Controller gains: the paper's ABC result as the default, and the one table [`GAINS`] of
//! their keys, units and sign rules that the config reader, the gains file and the tuner share.

/// Gains of every mode. The first eight are the paper's decision vector
/// `[c, gamma, mu, K1, K2, Kp, Ki, Kd]`; the inner force loop (`kp`, `ki`, `kd`) is shared by
/// every active mode, and `c`, `mu`, `k1`, `k2` by the sliding-mode laws, so a comparison
/// changes one thing at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Sliding-surface slope c [1/s], > 0: s = vs + c xs.
    pub c: f64,
    /// Adaptation rate gamma of phi_hat [-], > 0.
    pub gamma: f64,
    /// Reaching gain mu [1/s], > 0 (also sets the leakage kappa gamma = 2 mu).
    pub mu: f64,
    /// Super-twisting proportional gain K1 [m^0.5/s^1.5], > 0.
    pub k1: f64,
    /// Super-twisting integral gain K2 [m/s^3], > 0.
    pub k2: f64,
    /// Force loop proportional gain Kp [V/N].
    pub kp: f64,
    /// Force loop integral gain Ki [V/(N s)].
    pub ki: f64,
    /// Force loop derivative gain Kd [V s/N].
    pub kd: f64,
    /// First-order SMC switching gain K [m/s^2], > 0 (`smc` only).
    pub smc_k: f64,
    /// Outer PID proportional gain on body displacement [N/m] (`pid` only).
    pub body_kp: f64,
    /// Outer PID integral gain [N/(m s)] (`pid` only).
    pub body_ki: f64,
    /// Outer PID derivative gain [N s/m] (`pid` only).
    pub body_kd: f64,
    /// LQR weight of the squared dynamic tyre load ratio [(m/s^2)^2], in [1e-4, 1e7]
    /// (`lqr` only; default 17, see [`crate::analysis::lqr::DEFAULT_RHO_TYRE`]).
    pub lqr_rho_tyre: f64,
    /// LQR weight of the squared suspension deflection [1/s^4], in [1e-4, 1e7] (`lqr` and
    /// `clipped-lqr`; default 42).
    pub lqr_rho_defl: f64,
    /// Skyhook damping c_sky [N s/m], > 0 (`skyhook`, `hybrid`; default 3000, the default
    /// damper's c_max: the on-off law's firm level).
    pub sky_c: f64,
    /// Groundhook damping c_gnd [N s/m], > 0 (`groundhook`, `hybrid`; default 3000).
    pub gnd_c: f64,
    /// Hybrid's share of skyhook alpha [-], in [0, 1] (`hybrid`; default 0.5, the even blend).
    pub hybrid_alpha: f64,
    /// SH-ADD's switching frequency alpha [rad/s], > 0 (`sh-add`; default 21, the geometric mean
    /// of the default car's body (7.6 rad/s) and wheel-hop (59 rad/s) frequencies, between
    /// which Savaresi & Spelta 2007 place it).
    pub sh_add_alpha: f64,
}

/// Defaults of the non-paper modes, from coarse grids on the bump road with the paper's inner
/// loop (see docs/controllers.md): `smc_k` in {0.1, 0.5, 2, 5, 10, 20} for the lowest RMS body
/// acceleration; the body PID over Kp in {5, 20, 50} kN/m x Kd in {2, 5, 10, 20} kN s/m for the
/// best balance of RMS body acceleration, peak body displacement and peak deflection.
mod defaults {
    pub fn smc_k() -> f64 {
        0.5
    }
    pub fn body_kp() -> f64 {
        20_000.0
    }
    pub fn body_ki() -> f64 {
        10_000.0
    }
    pub fn body_kd() -> f64 {
        20_000.0
    }
}

/// The names of the paper's eight tuned gains, in decision-vector order.
pub const TUNED_NAMES: [&str; 8] = ["c", "gamma", "mu", "k1", "k2", "kp", "ki", "kd"];

/// What values a gain may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sign {
    /// > 0: the sliding-mode gains, whose laws assume it.
    Positive,
    /// Any finite value: the PID gains (the paper's search box starts at -1).
    Any,
    /// A share, in [0, 1].
    Fraction,
    /// An LQR cost weight, in [`crate::analysis::limit::RHO_MIN`]..=
    /// [`crate::analysis::limit::RHO_MAX`] (1e-4..1e7): the range over which the Riccati
    /// solver is tested to converge with a stable closed loop.
    Weight,
}

/// One gain: its key (in config, gains files and messages), unit, sign rule, whether it is one
/// of the paper's eight tuned gains, and how to read and write it.
#[derive(Debug, Clone, Copy)]
pub struct GainInfo {
    /// The key, as in `[gains]` and gains files.
    pub key: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// The values it may take.
    pub sign: Sign,
    /// One of the paper's eight tuned gains (a gains file must hold these).
    pub tuned: bool,
    /// Reads it.
    pub get: fn(&Gains) -> f64,
    /// Writes it.
    pub set: fn(&mut Gains, f64),
}

/// Every gain, in file order; the first eight are the decision vector, in [`TUNED_NAMES`] order.
#[rustfmt::skip]
pub const GAINS: [GainInfo; 18] = [
    GainInfo { key: "c", unit: "1/s", sign: Sign::Positive, tuned: true, get: |g| g.c, set: |g, v| g.c = v },
    GainInfo { key: "gamma", unit: "-", sign: Sign::Positive, tuned: true, get: |g| g.gamma, set: |g, v| g.gamma = v },
    GainInfo { key: "mu", unit: "1/s", sign: Sign::Positive, tuned: true, get: |g| g.mu, set: |g, v| g.mu = v },
    GainInfo { key: "k1", unit: "m^0.5/s^1.5", sign: Sign::Positive, tuned: true, get: |g| g.k1, set: |g, v| g.k1 = v },
    GainInfo { key: "k2", unit: "m/s^3", sign: Sign::Positive, tuned: true, get: |g| g.k2, set: |g, v| g.k2 = v },
    GainInfo { key: "kp", unit: "V/N", sign: Sign::Any, tuned: true, get: |g| g.kp, set: |g, v| g.kp = v },
    GainInfo { key: "ki", unit: "V/(N s)", sign: Sign::Any, tuned: true, get: |g| g.ki, set: |g, v| g.ki = v },
    GainInfo { key: "kd", unit: "V s/N", sign: Sign::Any, tuned: true, get: |g| g.kd, set: |g, v| g.kd = v },
    GainInfo { key: "smc_k", unit: "m/s^2", sign: Sign::Positive, tuned: false, get: |g| g.smc_k, set: |g, v| g.smc_k = v },
    GainInfo { key: "body_kp", unit: "N/m", sign: Sign::Any, tuned: false, get: |g| g.body_kp, set: |g, v| g.body_kp = v },
    GainInfo { key: "body_ki", unit: "N/(m s)", sign: Sign::Any, tuned: false, get: |g| g.body_ki, set: |g, v| g.body_ki = v },
    GainInfo { key: "body_kd", unit: "N s/m", sign: Sign::Any, tuned: false, get: |g| g.body_kd, set: |g, v| g.body_kd = v },
    GainInfo { key: "lqr_rho_tyre", unit: "(m/s^2)^2", sign: Sign::Weight, tuned: false, get: |g| g.lqr_rho_tyre, set: |g, v| g.lqr_rho_tyre = v },
    GainInfo { key: "lqr_rho_defl", unit: "1/s^4", sign: Sign::Weight, tuned: false, get: |g| g.lqr_rho_defl, set: |g, v| g.lqr_rho_defl = v },
    GainInfo { key: "sky_c", unit: "N s/m", sign: Sign::Positive, tuned: false, get: |g| g.sky_c, set: |g, v| g.sky_c = v },
    GainInfo { key: "gnd_c", unit: "N s/m", sign: Sign::Positive, tuned: false, get: |g| g.gnd_c, set: |g, v| g.gnd_c = v },
    GainInfo { key: "hybrid_alpha", unit: "-", sign: Sign::Fraction, tuned: false, get: |g| g.hybrid_alpha, set: |g, v| g.hybrid_alpha = v },
    GainInfo { key: "sh_add_alpha", unit: "rad/s", sign: Sign::Positive, tuned: false, get: |g| g.sh_add_alpha, set: |g, v| g.sh_add_alpha = v },
];

impl Gains {
    /// The gains mode `kind` runs with beside others: `tuned` (a gains file, as `susp tune`
    /// writes it) for the mode it was tuned for, `tuned_for` (the file's `controller`), and
    /// without one for the modes whose tunes write no `controller`, fstsmc and the
    /// semi-active laws (each reads only its own keys of the file); `others` (the
    /// configuration's `[gains]`) for every other mode.
    pub fn of_mode(
        kind: super::ControllerKind,
        tuned_for: Option<super::ControllerKind>,
        tuned: &Gains,
        others: &Gains,
    ) -> Gains {
        let for_file = match tuned_for {
            Some(mode) => kind == mode,
            None => kind == super::ControllerKind::Fstsmc || kind.is_semi_active(),
        };
        if for_file { *tuned } else { *others }
    }

    /// The gains the paper reports from its ABC run, and the default non-paper gains.
    pub fn paper() -> Self {
        Self {
            c: 5.9231,
            gamma: 0.0691,
            mu: 8.022,
            k1: 59.4735,
            k2: 0.0008,
            kp: 389.9063,
            ki: 47.3237,
            kd: 287.1795,
            smc_k: defaults::smc_k(),
            body_kp: defaults::body_kp(),
            body_ki: defaults::body_ki(),
            body_kd: defaults::body_kd(),
            // the H2 limit point at passive's RMS tyre load and deflection (analysis::lqr)
            lqr_rho_tyre: crate::analysis::lqr::DEFAULT_RHO_TYRE,
            lqr_rho_defl: crate::analysis::lqr::DEFAULT_RHO_DEFL,
            sky_c: 3000.0,
            gnd_c: 3000.0,
            hybrid_alpha: 0.5,
            sh_add_alpha: 21.0,
        }
    }

    /// The eight tuned gains as a decision vector.
    pub fn tuned_vector(&self) -> [f64; 8] {
        [
            self.c, self.gamma, self.mu, self.k1, self.k2, self.kp, self.ki, self.kd,
        ]
    }

    /// These gains with the eight tuned ones replaced by a decision vector.
    pub fn with_tuned_vector(&self, v: &[f64]) -> Self {
        assert_eq!(v.len(), 8, "the FSTSMC decision vector has 8 entries");
        Self {
            c: v[0],
            gamma: v[1],
            mu: v[2],
            k1: v[3],
            k2: v[4],
            kp: v[5],
            ki: v[6],
            kd: v[7],
            ..*self
        }
    }

    /// Every gain with its key, in file order.
    pub fn entries(&self) -> [(&'static str, f64); 18] {
        GAINS.map(|g| (g.key, (g.get)(self)))
    }
}

impl Default for Gains {
    fn default() -> Self {
        Self::paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_reads_and_writes_each_gain_and_starts_with_the_decision_vector() {
        let keys: Vec<&str> = GAINS.iter().filter(|g| g.tuned).map(|g| g.key).collect();
        assert_eq!(keys, TUNED_NAMES);
        assert!(GAINS[..8].iter().all(|g| g.tuned));
        for (i, info) in GAINS.iter().enumerate() {
            let mut g = Gains::paper();
            (info.set)(&mut g, 1000.0 + i as f64);
            let changed: Vec<&str> = GAINS
                .iter()
                .filter(|o| (o.get)(&g) != (o.get)(&Gains::paper()))
                .map(|o| o.key)
                .collect();
            assert_eq!(changed, [info.key], "`{}` writes only itself", info.key);
            assert_eq!((info.get)(&g), 1000.0 + i as f64);
        }
        let v = Gains::paper().tuned_vector();
        assert_eq!(Gains::default().with_tuned_vector(&v), Gains::paper());
    }
}
