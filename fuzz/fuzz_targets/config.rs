//! Fuzzes config parsing and validation: any input must give a config or a clean error, never
//! a panic; a config that validates must also build its scenario and run a short simulation
//! without panicking (a divergence is a clean result).
//!
//! Everything goes through the public validated API: the run is shortened by writing
//! `sim.duration` into the document and validating it again, never by editing a `Config`. So
//! that the short run reaches the controllers' active paths (a sliding surface away from 0, the
//! force loop working), the bumps start at once: `road.bump.t0` and `road.two_bumps.t1` are
//! written 0 (which keeps every road rule: the second bump still starts after the first ends).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use toml::{Table, Value};

/// Steps a fuzz run takes at most, so each case stays fast: 1000 steps of the default 0.1 ms
/// are 0.1 s, in which the default bump (0.5 s long from t0 = 0) rises to a third of its height.
const MAX_STEPS: f64 = 1000.0;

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
    if !start_bumps_at_once(&mut doc) {
        return;
    }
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

/// Writes `road.bump.t0 = 0` and `road.two_bumps.t1 = 0` into `doc`; false when `road` (or one
/// of the two tables) is not a table, which the validated document never has.
fn start_bumps_at_once(doc: &mut Table) -> bool {
    let road = doc
        .entry("road")
        .or_insert_with(|| Value::Table(Table::new()));
    let Some(road) = road.as_table_mut() else {
        return false;
    };
    for (table, key) in [("bump", "t0"), ("two_bumps", "t1")] {
        let entry = road
            .entry(table)
            .or_insert_with(|| Value::Table(Table::new()));
        let Some(entry) = entry.as_table_mut() else {
            return false;
        };
        entry.insert(key.into(), Value::Float(0.0));
    }
    true
}
