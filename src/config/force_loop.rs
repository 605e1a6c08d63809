//! `[force_loop]`: the force loop of every active controller and the gains of the model-based
//! loops ([`crate::control::force_loop`]), read and checked against their ranges; and the
//! `[force_loop]` of a gains file ([`TunedLoop`]), the loop its gains were tuned through.

use toml::Table;

use super::reader::{Problem, Rule, Section};
use crate::control::ControllerKind;
use crate::control::force_loop::{ForceLoopGains, ForceLoopKind};

/// Key, rule, getter and setter of each numeric gain, in the order of the struct.
type GainRow = (
    &'static str,
    Rule,
    fn(&ForceLoopGains) -> f64,
    fn(&mut ForceLoopGains, f64),
);

/// The numeric keys of `[force_loop]` with their allowed ranges.
pub const GAIN_RULES: [GainRow; 8] = [
    ("k_f", Rule::Within(0.0, 1e5), |g| g.k_f, |g, v| g.k_f = v),
    ("k_v", Rule::Within(0.0, 1e5), |g| g.k_v, |g, v| g.k_v = v),
    ("k_c", Rule::Within(0.0, 1e4), |g| g.k_c, |g, v| g.k_c = v),
    (
        "horizon",
        Rule::Within(0.0, 4.0),
        |g| g.horizon,
        |g, v| g.horizon = v,
    ),
    (
        "rate_ff",
        Rule::Within(0.0, 1.0),
        |g| g.rate_ff,
        |g, v| g.rate_ff = v,
    ),
    (
        "rate_filter_s",
        Rule::Within(0.0, 1.0),
        |g| g.rate_filter_s,
        |g, v| g.rate_filter_s = v,
    ),
    (
        "adapt_rate",
        Rule::Within(0.0, 1e6),
        |g| g.adapt_rate,
        |g, v| g.adapt_rate = v,
    ),
    (
        "adapt_range",
        Rule::Within(0.0, 0.9),
        |g| g.adapt_range,
        |g, v| g.adapt_range = v,
    ),
];

/// The section name of the force loop in the configuration.
pub const SECTION: &str = "force_loop";

impl ForceLoopGains {
    /// Every gain outside its range (negative, NaN, infinite, too large), each naming its key
    /// (`force_loop.k_f`) and the range; `Ok` if there is none.
    pub fn validate(&self) -> Result<(), Vec<Problem>> {
        let problems: Vec<Problem> = GAIN_RULES
            .iter()
            .filter(|(_, rule, get, _)| !rule.admits(get(self)))
            .map(|(key, rule, get, _)| Problem {
                key: format!("{SECTION}.{key}"),
                value: format!("{}", get(self)),
                rule: rule.describe(),
            })
            .collect();
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems)
        }
    }

    /// Reads `[force_loop]` of a configuration document (absent: the defaults), reporting
    /// every bad value and unknown key.
    pub fn from_document(doc: &Table) -> Result<Self, Vec<Problem>> {
        let mut problems = Vec::new();
        let mut section = Section::of(doc, "", SECTION, &mut problems);
        let mut gains = Self::default();
        if let Some(name) = section.opt_choice("kind", &ForceLoopKind::NAMES, &mut problems) {
            gains.kind = ForceLoopKind::from_name(&name).expect("a name of the list");
        }
        for (key, rule, get, set) in GAIN_RULES {
            let value = section.f64(key, get(&gains), rule, &mut problems);
            set(&mut gains, value);
        }
        if let Some(adapt) = section.opt_bool("adapt", &mut problems) {
            gains.adapt = adapt;
        }
        section.finish(&mut problems);
        if problems.is_empty() {
            Ok(gains)
        } else {
            Err(problems)
        }
    }
}

/// The `[force_loop]` table of a gains file (`susp tune` writes one when it tuned through a
/// model loop): the loop the gains were tuned through and the loop gains the file gives (the
/// tuned ones, e.g. `k_f`); the keys it does not give keep the configuration's values.
#[derive(Debug, Clone, PartialEq)]
pub struct TunedLoop {
    /// The loop the gains were tuned through (`kind`, required).
    pub kind: ForceLoopKind,
    /// The numeric keys the table gives, in the order of [`GAIN_RULES`], with their values.
    pub values: Vec<(&'static str, f64)>,
}

impl TunedLoop {
    /// Reads `[force_loop]` of a gains file (`None` when there is none), reporting a missing
    /// `kind`, a bad value (the ranges of a configuration's `[force_loop]`) and an unknown key.
    pub fn from_document(doc: &Table, problems: &mut Vec<Problem>) -> Option<Self> {
        doc.get(SECTION)?;
        let mut section = Section::of(doc, "", SECTION, problems);
        section.table()?;
        let kind = section.opt_choice("kind", &ForceLoopKind::NAMES, problems);
        let present = section.table().is_some_and(|t| t.contains_key("kind"));
        if !present {
            problems.push(Problem {
                key: format!("{SECTION}.kind"),
                value: String::new(),
                rule: format!(
                    "is missing; a gains file's [force_loop] names the loop its gains were tuned through, one of {}",
                    ForceLoopKind::NAMES.join(", ")
                ),
            });
        }
        let values = GAIN_RULES
            .iter()
            .filter_map(|&(key, rule, _, _)| Some((key, section.opt_f64(key, rule, problems)?)))
            .collect();
        section.finish(problems);
        Some(Self {
            kind: ForceLoopKind::from_name(&kind?)?,
            values,
        })
    }

    /// `gains` with this table's kind and values.
    pub fn apply_to(&self, gains: &ForceLoopGains) -> ForceLoopGains {
        let mut out = ForceLoopGains {
            kind: self.kind,
            ..*gains
        };
        for &(key, value) in &self.values {
            let (_, _, _, set) = GAIN_RULES
                .iter()
                .find(|r| r.0 == key)
                .expect("a key of the table");
            set(&mut out, value);
        }
        out
    }

    /// The loop of mode `kind` beside other modes, as [`crate::control::Gains::of_mode`] gives
    /// the gains: `configured` with this table applied for the mode the gains file is for
    /// (`tuned_for`, its `controller`; fstsmc without one) when `configured` is the loop the
    /// gains were tuned through, `configured` itself otherwise.
    pub fn for_mode(
        &self,
        kind: ControllerKind,
        tuned_for: Option<ControllerKind>,
        configured: &ForceLoopGains,
    ) -> ForceLoopGains {
        if kind == tuned_for.unwrap_or(ControllerKind::Fstsmc) && configured.kind == self.kind {
            self.apply_to(configured)
        } else {
            *configured
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_gains_are_rejected_naming_their_key() {
        assert!(ForceLoopGains::default().validate().is_ok());
        for (key, value) in [
            ("k_f", -1.0),
            ("k_v", f64::NAN),
            ("k_c", f64::INFINITY),
            ("horizon", 5.0),
            ("rate_ff", 1.5),
            ("rate_filter_s", -1e-3),
            ("adapt_rate", -2.0),
            ("adapt_range", 0.95),
        ] {
            let mut g = ForceLoopGains::default();
            let (_, _, _, set) = GAIN_RULES.iter().find(|r| r.0 == key).unwrap();
            set(&mut g, value);
            let problems = g.validate().unwrap_err();
            assert_eq!(problems.len(), 1);
            assert_eq!(problems[0].key, format!("force_loop.{key}"));
            assert!(problems[0].to_string().contains("must be a finite number"));
        }
        let doc: Table = toml::from_str(
            "[force_loop]\nkind = \"flow\"\nk_f = 200\nhorizon = 1.5\nadapt = true\n",
        )
        .unwrap();
        let g = ForceLoopGains::from_document(&doc).unwrap();
        assert_eq!(
            (g.kind, g.k_f, g.horizon, g.adapt),
            (ForceLoopKind::Flow, 200.0, 1.5, true)
        );
        assert_eq!(
            ForceLoopGains::from_document(&Table::new()).unwrap(),
            ForceLoopGains::default()
        );
        let doc: Table = toml::from_str("[force_loop]\nkind = \"pd\"\nk_f = -3\nkf = 1\n").unwrap();
        let keys: Vec<String> = ForceLoopGains::from_document(&doc)
            .unwrap_err()
            .into_iter()
            .map(|p| p.key)
            .collect();
        assert_eq!(keys, ["force_loop.kind", "force_loop.k_f", "force_loop.kf"]);
        for k in ForceLoopKind::ALL {
            assert_eq!(ForceLoopKind::from_name(k.name()), Some(k));
        }
    }

    #[test]
    fn a_gains_file_loop_needs_its_kind_and_gives_only_its_keys() {
        let read = |text: &str| {
            let doc: Table = toml::from_str(text).unwrap();
            let mut problems = Vec::new();
            let got = TunedLoop::from_document(&doc, &mut problems);
            (got, problems)
        };
        assert_eq!(read("c = 1.0\n"), (None, vec![]));
        let (got, problems) = read("[force_loop]\nkind = \"flow\"\nk_f = 812.5\n");
        assert!(problems.is_empty(), "{problems:?}");
        let got = got.unwrap();
        assert_eq!(got.values, [("k_f", 812.5)]);
        let configured = ForceLoopGains {
            horizon: 2.0,
            ..ForceLoopGains::default()
        };
        let applied = got.apply_to(&configured);
        assert_eq!(
            applied,
            ForceLoopGains {
                kind: ForceLoopKind::Flow,
                k_f: 812.5,
                ..configured
            }
        );
        let keys =
            |text: &str| -> Vec<String> { read(text).1.into_iter().map(|p| p.key).collect() };
        assert_eq!(keys("[force_loop]\nk_f = 1.0\n"), ["force_loop.kind"]);
        assert_eq!(
            keys("[force_loop]\nkind = \"flow\"\nk_f = -1.0\nkp = 2.0\n"),
            ["force_loop.k_f", "force_loop.kp"]
        );
        assert_eq!(keys("[force_loop]\nkind = \"pd\"\n"), ["force_loop.kind"]);
    }
}
