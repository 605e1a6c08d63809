//! Tests: random input never panics; it gives a config or a clean error, a finite run or a
//! clean divergence.

use proptest::prelude::*;
use susp::config;
use susp::control::{ControllerKind, Gains};

/// A TOML value of any type, including the ones no key accepts.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| if v.is_nan() {
            "nan".to_string()
        } else if v.is_infinite() {
            if v > 0.0 { "inf".into() } else { "-inf".into() }
        } else {
            format!("{v:?}")
        }),
        (-1e6..1e6f64).prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        "[a-z\\-]{0,8}".prop_map(|s| format!("\"{s}\"")),
        any::<bool>().prop_map(|b| b.to_string()),
        prop::collection::vec(-10.0..10.0f64, 0..3).prop_map(|v| format!("{v:?}")),
    ]
}

const SECTIONS: [&str; 10] = [
    "vehicle",
    "actuator",
    "sim",
    "road",
    "road.bump",
    "road.random",
    "controller",
    "gains",
    "tune",
    "tune.bounds",
];
const KEYS: [&str; 20] = [
    "ms",
    "kt",
    "sigma",
    "u_max",
    "saturate",
    "dt",
    "ts",
    "duration",
    "kind",
    "h",
    "class",
    "w",
    "seed",
    "c",
    "kp",
    "colony",
    "cycles",
    "roads",
    "normalize",
    "nonsense",
];

fn document() -> impl Strategy<Value = String> {
    prop::collection::vec(
        (
            prop::sample::select(&SECTIONS[..]),
            prop::collection::vec((prop::sample::select(&KEYS[..]), value()), 0..4),
        ),
        0..5,
    )
    .prop_map(|sections| {
        let mut text = String::new();
        let mut seen = std::collections::BTreeSet::new();
        for (section, entries) in sections {
            // TOML forbids a table twice; keep the first so the document stays about values.
            if !seen.insert(section) {
                continue;
            }
            text.push_str(&format!("[{section}]\n"));
            let mut keys = std::collections::BTreeSet::new();
            for (key, v) in entries {
                if keys.insert(key) {
                    text.push_str(&format!("{key} = {v}\n"));
                }
            }
        }
        text
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_documents_give_a_config_or_a_clean_error(doc in document()) {
        match config::from_str(&doc) {
            Ok(c) => {
                prop_assert!(c.timing.dt_s > 0.0 && c.timing.duration_s >= c.timing.dt_s);
                prop_assert!(c.vehicle.sprung_mass_kg > 0.0);
            }
            Err(e) => {
                let message = e.to_string();
                prop_assert!(!message.is_empty());
                // an invalid document names at least one key in backquotes
                prop_assert!(message.contains('`') || message.contains("TOML"), "{}", message);
            }
        }
        let _ = config::gains_from_str(&doc, std::path::Path::new("g.toml"));
    }

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        let _ = config::from_str(&text);
        let _ = config::gains_from_str(&text, std::path::Path::new("g.toml"));
    }

    #[test]
    fn random_gains_give_a_finite_run_or_a_clean_divergence(
        scale in prop::collection::vec(-3.0..3.0f64, 8),
        sign in prop::collection::vec(any::<bool>(), 8),
    ) {
        // Gains from 1e-3 to 1e3 times the paper's, either sign: far inside and far outside
        // the tuning box.
        let paper = Gains::paper().tuned_vector();
        let x: Vec<f64> = paper.iter().zip(&scale).zip(&sign)
            .map(|((p, s), neg)| p * 10f64.powf(*s) * if *neg { -1.0 } else { 1.0 })
            .collect();
        let gains = Gains::paper().with_tuned_vector(&x);
        let config = config::from_str("[sim]\nduration = 0.6\n").unwrap();
        let kind = ControllerKind::Fstsmc;
        let scenario = config.scenario(config.road, kind).unwrap();
        match susp::scenario::run(&scenario, &mut config.controller(kind, &gains), &mut susp::sim::Nothing) {
            Ok(m) => {
                for (info, v) in m.values() {
                    prop_assert!(v.is_finite(), "{} = {}", info.key, v);
                }
            }
            Err(d) => {
                let message = d.to_string();
                prop_assert!(message.contains("t = ") && message.contains("step"), "{}", message);
            }
        }
    }
}
