//! Fuzzes the gains-file reader (`susp simulate --gains FILE`, the file `susp tune` writes):
//! any input must give gains or a clean error, never a panic. Gains that read must also drive
//! each controller that reads them (pid, smc, stsmc, fstsmc), through the force loop the file's
//! `[force_loop]` names (the paper's PID when it names none), over the first 0.1 s of a bump
//! that starts at once, so the controllers' active paths run with the fuzzed gains.
//!
//! The run is set up through the public validated API: the file's `[force_loop]` table goes
//! into a configuration document, which is validated like a user's.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use susp::control::ControllerKind;
use toml::Table;

/// The run: the default car on a bump from t = 0, 0.1 s (1000 steps of 0.1 ms).
const RUN: &str = "[sim]\nduration = 0.1\n[road.bump]\nt0 = 0.0\n";

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(file) = susp::config::gains_file_from_str(text, Path::new("fuzz-gains.toml")) else {
        return;
    };
    let mut doc: Table = RUN.parse().expect("the run's document is TOML");
    if file.force_loop.is_some() {
        let gains_doc: Table = text.parse().expect("gains_file_from_str parsed this text");
        // a configuration's [force_loop] takes every key a gains file's may hold
        doc.insert("force_loop".into(), gains_doc["force_loop"].clone());
    }
    let Ok(config) = susp::config::from_table(&doc) else {
        return;
    };
    for kind in [
        ControllerKind::Pid,
        ControllerKind::Smc,
        ControllerKind::Stsmc,
        ControllerKind::Fstsmc,
    ] {
        let Ok(scenario) = config.scenario(config.road, kind) else {
            return;
        };
        let mut controller = config.controller(kind, &file.gains);
        let _ = susp::scenario::run(&scenario, &mut controller, &mut susp::sim::Nothing);
    }
});
