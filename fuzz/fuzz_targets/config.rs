//! Fuzzes config parsing and validation: any input must give a config or a clean error, never
//! a panic; a config that validates must also build its scenario and run a short simulation
//! without panicking (a divergence is a clean result).
//!
//! Everything goes through the public validated API: the run is shortened by writing
//! `sim.duration` into the document and validating it again, never by editing a `Config`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use toml::{Table, Value};

/// Steps a fuzz run takes at most, so each case stays fast; a few hundred steps reach every
/// code path of the loop, the controllers and the metrics.
const MAX_STEPS: f64 = 200.0;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = susp::config::gains_from_str(text, Path::new("fuzz.toml"));
    let Ok(config) = susp::config::from_str(text) else {
        return;
    };
    // The shortened run: at most MAX_STEPS steps, but at least one controller sample (the rule
    // Ts <= duration), and never longer than the run the document asked for.
    let timing = config.timing_for(config.road);
    let duration_s = timing
        .duration_s
        .min((MAX_STEPS * timing.dt_s).max(timing.ts_s));
    let mut doc: Table = text.parse().expect("from_str parsed this text");
    let sim = doc
        .entry("sim")
        .or_insert_with(|| Value::Table(Table::new()));
    let Some(sim) = sim.as_table_mut() else {
        return;
    };
    sim.insert("duration".into(), Value::Float(duration_s));
    // A shorter run of a valid document should stay valid; a rule that says otherwise is a
    // clean rejection, not a crash.
    let Ok(config) = susp::config::from_table(&doc) else {
        return;
    };
    let Ok(scenario) = config.scenario(config.road, config.controller) else {
        return;
    };
    let mut controller = config.controller(config.controller, &config.gains);
    let _ = susp::scenario::run(&scenario, &mut controller, &mut susp::sim::Nothing);
});
