//! The outputs of `susp tune`: the gains file `simulate --gains` reads, the history CSV, and the
//! summary table of the tuned gains against passive and the paper's.

use super::{align, fmt_num};
use crate::control::force_loop::ForceLoopKind;
use crate::control::gains::TUNED_NAMES;
use crate::control::{ControllerKind, ForceLoopGains, Gains};
use crate::io::csv_out::format_number;
use crate::road::RoadKind;
use crate::tune::abc::{AbcResult, CycleRecord};
use crate::tune::decision::DecisionVector;
use crate::tune::summary::Summary;

/// The gains file: the eight tuned keys at the top level, as `simulate --gains` reads them,
/// then, for a model-based `force_loop` (not the paper's PID), its [`force_loop_table`]: the
/// gains were tuned through it and mean something only through it (a comment says so).
pub fn gains_toml(
    best: &Gains,
    force_loop: &ForceLoopGains,
    result: &AbcResult,
    roads: &[RoadKind],
    seed: u64,
) -> String {
    gains_toml_for(
        ControllerKind::Fstsmc,
        best,
        force_loop,
        result,
        roads,
        seed,
    )
}

/// [`gains_toml`] of the tuned mode `controller`. For lqr the header says how to run it and
/// its two weights follow the eight keys (of which it reads the pid loop's kp, ki, kd), then
/// the `[force_loop]` table as for fstsmc. For a semi-active law the header names it,
/// the eight keys are the base gains (which it does not read) and its tuned gains follow
/// ([`semi_active_keys`]); no `[force_loop]` table, since no force loop runs on the damper.
pub fn gains_toml_for(
    controller: ControllerKind,
    best: &Gains,
    force_loop: &ForceLoopGains,
    result: &AbcResult,
    roads: &[RoadKind],
    seed: u64,
) -> String {
    let semi_active = controller.is_semi_active();
    let mut text = if semi_active {
        format!(
            "# {controller} gains found by `susp tune` on the semi-active damper (read them with `susp simulate --actuator semi-active --controller {controller} --gains FILE`); the eight fstsmc keys are the base gains, which {controller} does not read\n"
        )
    } else if controller == ControllerKind::Lqr {
        String::from(
            "# lqr weights found by `susp tune` (read them with `susp simulate --controller lqr --gains FILE`, with the same config: its [preview] gives the preview gains of these weights; `compare --gains FILE` runs lqr with them, the other controllers with the config's gains); the five sliding-mode keys are the base gains, which lqr does not read\n",
        )
    } else {
        String::from(
            "# FSTSMC gains found by `susp tune` (read them with `susp simulate --gains FILE`)\n",
        )
    };
    let roads: Vec<&str> = roads.iter().map(|r| r.name()).collect();
    text.push_str(&format!(
        "# roads: {}; seed {}; {} evaluations; cost {:e}{}\n",
        roads.join(", "),
        seed,
        result.evaluations,
        result.best_cost,
        if result.interrupted {
            "; INTERRUPTED: best so far"
        } else {
            ""
        }
    ));
    if force_loop.kind != ForceLoopKind::Pid && controller == ControllerKind::Lqr {
        text.push_str(&format!(
            "# tuned through the `{}` force loop, whose tuned gains are in [force_loop] below: simulate --controller lqr --gains runs lqr through it, compare --gains gives them to lqr (kp, ki, kd are not read by it)\n",
            force_loop.kind.name(),
        ));
    } else if force_loop.kind != ForceLoopKind::Pid && !semi_active {
        text.push_str(&format!(
            "# tuned through the `{}` force loop, whose tuned gains are in [force_loop] below: simulate, compare and figures --gains run them through it (kp, ki, kd are not read by it)\n",
            force_loop.kind.name(),
        ));
    }
    if !result.is_feasible() {
        text.push_str(&format!(
            "# INFEASIBLE: no candidate met every constraint; the least-violating gains (violation {:e})\n",
            result.best_violation
        ));
    }
    for (name, value) in TUNED_NAMES.iter().zip(best.tuned_vector()) {
        // Debug formatting of f64 is the shortest text that reads back to the same bits.
        text.push_str(&format!("{name} = {value:?}\n"));
    }
    if semi_active {
        text.push_str(&semi_active_keys(controller, best));
    } else {
        if controller == ControllerKind::Lqr {
            text.push_str(&lqr_keys(best));
        }
        text.push_str(&force_loop_table(force_loop));
    }
    text
}

/// The `[rear]` table of a gains file tuned per axle (`tune.corners = "axle"`): the rear axle's
/// eight fstsmc keys (the tuned ones, or on the semi-active damper the base gains) and the
/// semi-active law's keys `tune` searched; the keys above it are the front axle's. `simulate`
/// and `compare` run the rear corners with them (`crate::config::GainsFile::rear`).
pub fn rear_table(controller: ControllerKind, rear: &Gains) -> String {
    let mut text = String::from(
        "\n# the rear axle's gains (tune.corners = \"axle\"); the keys above are the front axle's\n[rear]\n",
    );
    for (name, value) in TUNED_NAMES.iter().zip(rear.tuned_vector()) {
        text.push_str(&format!("{name} = {value:?}\n"));
    }
    if controller.is_semi_active() {
        text.push_str(&semi_active_keys(controller, rear));
    }
    text
}

/// The lines `key = value` of the gains `tune` searches for the semi-active mode `controller`
/// ([`crate::tune::decision::semi_active_gains`]; empty for any other mode).
pub fn semi_active_keys(controller: ControllerKind, gains: &Gains) -> String {
    let mut text = String::new();
    if let Some(law) = controller.semi_active_law() {
        for g in crate::tune::decision::semi_active_gains(law) {
            text.push_str(&format!("{} = {:?}\n", g.key, (g.get)(gains)));
        }
    }
    text
}

/// The lines of an lqr tune's file: the mode it was tuned for (`controller = "lqr"`, so that
/// `compare`, `response` and `limit --gains` give lqr the file's gains and loop gains:
/// [`crate::config::GainsFile::tuned_for`]) and lqr's two weights, which its tune searches.
pub fn lqr_keys(gains: &Gains) -> String {
    format!(
        "controller = \"lqr\"\nlqr_rho_tyre = {:?}\nlqr_rho_defl = {:?}\n",
        gains.lqr_rho_tyre, gains.lqr_rho_defl
    )
}

/// The `[force_loop]` table of a gains file tuned through a model loop: its `kind` and the loop
/// gains of its decision vector ([`DecisionVector::loop_gains`]), read back by
/// [`crate::config::TunedLoop`]. Empty for the paper's PID, whose gains are top-level keys.
pub fn force_loop_table(force_loop: &ForceLoopGains) -> String {
    if force_loop.kind == ForceLoopKind::Pid {
        return String::new();
    }
    let mut text = format!("\n[force_loop]\nkind = \"{}\"\n", force_loop.kind.name());
    for g in DecisionVector::new(force_loop.kind).loop_gains() {
        text.push_str(&format!("{} = {:?}\n", g.key, (g.get)(force_loop)));
    }
    text
}

/// The history CSV: per cycle the evaluations so far, the best point's cost and violation (0 once
/// a feasible point was found), the mean cost of the feasible food sources and the fraction of
/// the food sources that are feasible.
pub fn history_csv(history: &[CycleRecord]) -> String {
    let mut text =
        String::from("cycle,evaluations,best_cost,mean_cost,feasible_fraction,best_violation\n");
    for h in history {
        let mut fields = format!("{},{}", h.cycle, h.evaluations);
        for v in [
            h.best_cost,
            h.mean_cost,
            h.feasible_fraction,
            h.best_violation,
        ] {
            fields.push(',');
            format_number(&mut fields, v);
        }
        text.push_str(&fields);
        text.push('\n');
    }
    text
}

/// The tables and sentences of a tune's [`Summary`] (passive, the paper's and the tuned gains
/// on every road), as `susp tune` prints them.
pub fn summary_text(summary: &Summary) -> String {
    let mut out = String::new();
    for road in &summary.roads {
        out.push_str(&format!(
            "\non the {} road (nominal plant{}):\n",
            road.road,
            if summary.plants > 1 {
                format!(
                    "; `holds` = the bound holds on all {} plants, worst value in brackets",
                    summary.plants
                )
            } else {
                String::new()
            }
        ));
        let mut header = vec!["metric".to_string(), "unit".into(), "role".into()];
        header.extend(summary.labels.iter().cloned());
        let mut table = vec![header];
        for row in &road.rows {
            let role = match (row.objective, row.bound) {
                (true, Some(b)) => format!("objective, <= {b}"),
                (true, None) => "objective".into(),
                (false, Some(b)) => format!("<= {b}"),
                (false, None) => String::new(),
            };
            let mut line = vec![row.key.to_string(), row.unit.to_string(), role];
            for cell in &row.cells {
                let mut text = cell.nominal.map_or("diverged".into(), fmt_num);
                if let Some(holds) = cell.holds {
                    if summary.plants > 1 {
                        text.push_str(&format!(
                            " [{}]",
                            cell.worst.map_or("diverged".into(), fmt_num)
                        ));
                    }
                    text.push_str(if holds { " holds" } else { " FAILS" });
                }
                line.push(text);
            }
            table.push(line);
        }
        out.push_str(&align(&table));
    }
    let costs: Vec<String> = summary
        .labels
        .iter()
        .zip(&summary.costs)
        .zip(&summary.feasible)
        .map(|((l, c), f)| {
            format!(
                "{l} {}{}",
                c.map_or("diverged".into(), |c| format!("{c:.6}")),
                if *f { "" } else { " (infeasible)" }
            )
        })
        .collect();
    out.push_str(&format!(
        "\noptimizer's cost (lower is better; the metrics above are what it means): {}\n",
        costs.join(", ")
    ));
    if summary.notes.is_empty() {
        out.push_str(&format!(
            "the {} gains are no worse than the others on any objective metric of any road and meet every constraint\n",
            summary.labels.last().map_or("", String::as_str)
        ));
    }
    for note in &summary.notes {
        out.push_str(note);
        out.push('\n');
    }
    out
}
