//! Warnings about inputs that are valid but almost certainly not what the user meant: said on
//! stderr before the run, the run still goes ahead (exit 0).

use std::path::Path;

use crate::config::Config;
use crate::control::{ControllerKind, Gains};
use crate::road::{Road, RoadKind};
use crate::tune::decision::{Candidate, DecisionVector};
use crate::tune::space::Param;

/// Whether the road is exactly flat at every integration step of a run of `steps` steps of
/// `dt_s` (what the plant sees): e.g. `[road.bump] t0` after the run ends. Stops at the first
/// step off zero, so a road that rises costs next to nothing.
pub fn road_is_flat(road: &(impl Road + ?Sized), dt_s: f64, steps: usize) -> bool {
    (0..=steps).all(|k| road.height(k as f64 * dt_s) == 0.0)
}

/// The entries of the FSTSMC's decision vector through the configured force loop (its tuned
/// gains, and a model loop's `k_f`, ...) outside the tuning box `tune.bounds`, one message each.
pub fn gains_outside_bounds(config: &Config, gains: &Gains) -> Vec<String> {
    let decision = DecisionVector::new(config.force_loop.kind);
    let candidate = Candidate {
        gains: *gains,
        force_loop: config.force_loop,
    };
    decision
        .names()
        .into_iter()
        .zip(decision.of(&candidate))
        .zip(decision.params(&config.tune))
        .filter(|((_, v), p)| !(p.lo..=p.hi).contains(v))
        .map(|((name, v), Param { lo, hi, .. })| {
            format!(
                "gain `{name}` = {v} is outside the tuning box `tune.bounds` [{lo}, {hi}]; the controller was not tuned there"
            )
        })
        .collect()
}

/// The warnings `susp simulate` gives before its runs.
pub fn simulate_warnings(
    config: &Config,
    road_kind: RoadKind,
    road: &(impl Road + ?Sized),
    gains_file: Option<&Path>,
    gains: &Gains,
) -> Vec<String> {
    let mut out = Vec::new();
    let timing = config.timing_for(road_kind);
    if road_is_flat(road, timing.dt_s, timing.steps()) {
        out.push(format!(
            "the {road_kind} road stays flat during the whole {} s run (is the bump after the end of the run?): every metric will be zero",
            timing.duration_s
        ));
    }
    match (config.controller, gains_file) {
        (ControllerKind::Passive, Some(file)) => out.push(format!(
            "--gains `{}` is ignored: the passive controller has no gains",
            file.display()
        )),
        (ControllerKind::Fstsmc, _) => out.extend(gains_outside_bounds(config, gains)),
        _ => {}
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::RoadProfile;

    #[test]
    fn a_bump_after_the_run_is_flat_and_the_default_is_not() {
        let config = crate::testing::paper_config();
        let road = config.road(RoadKind::Bump).unwrap();
        let timing = config.timing_for(RoadKind::Bump);
        assert!(!road_is_flat(&*road, timing.dt_s, timing.steps()));
        assert!(road_is_flat(
            &RoadProfile::Flat,
            timing.dt_s,
            timing.steps()
        ));
        let late: Config = crate::config::from_str("[road.bump]\nt0 = 1e308\n").unwrap();
        let w = simulate_warnings(
            &late,
            RoadKind::Bump,
            &*late.road(RoadKind::Bump).unwrap(),
            None,
            &late.gains,
        );
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("stays flat"), "{w:?}");
    }

    #[test]
    fn gains_outside_the_box_are_named() {
        let config = crate::testing::paper_config();
        assert!(gains_outside_bounds(&config, &config.gains).is_empty());
        let mut gains = config.gains;
        gains.k1 = config.tune.bounds[3].1 * 2.0;
        let w = gains_outside_bounds(&config, &gains);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("`k1`") && w[0].contains("tune.bounds"),
            "{w:?}"
        );
    }
}
