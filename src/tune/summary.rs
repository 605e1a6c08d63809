//! The honest summary of a design tune: every objective and constrained metric of passive, the
//! paper's gains and the tuned gains on every road, which constraints hold, and plain sentences
//! wherever the tuned gains are worse than passive or the paper's on an objective metric. Pure:
//! assessments in, a [`Summary`] (serializable) and its text out.

use serde::Serialize;

use super::design::{Assessment, DesignProblem};
use crate::metrics::{self, MetricInfo, fmt_num};

/// The metrics shown when the paper's cost is minimized (its terms J1..J3 are not metrics): the
/// body and travel measures the cost stands for, and the comfort measures a reader judges it by.
pub const PAPER_COST_METRICS: [&str; 5] = [
    "rms_body_disp_m",
    "peak_body_disp_m",
    "peak_susp_defl_m",
    "rms_body_accel_m_s2",
    "weighted_rms_accel_m_s2",
];

/// One candidate's value of one metric on one road.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    /// The column's label (`passive`, `paper`, `tuned`, `knee`, ...).
    pub label: String,
    /// The nominal plant's value (`None`: the run diverged).
    pub nominal: Option<f64>,
    /// The worst value over every plant (nominal and draws).
    pub worst: Option<f64>,
    /// Whether the constraint holds on every plant (`None` for an unconstrained metric).
    pub holds: Option<bool>,
}

/// One metric on one road.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Metric key.
    pub key: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// Whether it is (part of) the objective.
    pub objective: bool,
    /// Its upper bound, if constrained.
    pub bound: Option<f64>,
    /// One cell per candidate, in column order.
    pub cells: Vec<Cell>,
}

/// One road.
#[derive(Debug, Clone, Serialize)]
pub struct RoadRows {
    /// Road name.
    pub road: &'static str,
    /// Rows in [`METRICS`] order.
    pub rows: Vec<Row>,
}

/// The summary of candidates (the last one is the subject: the tuned gains or a front point).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Column labels.
    pub labels: Vec<String>,
    /// Aggregated cost of each candidate (the optimizer's number), `None` if diverged.
    pub costs: Vec<Option<f64>>,
    /// Whether each candidate meets every constraint on every road and plant.
    pub feasible: Vec<bool>,
    /// Plants per road (1 nominal + draws).
    pub plants: usize,
    /// Per road.
    pub roads: Vec<RoadRows>,
    /// Plain sentences: where the subject is worse than another candidate on an objective
    /// metric, and which constraints fail.
    pub notes: Vec<String>,
}

fn shown_metrics(problem: &DesignProblem) -> Vec<(&'static MetricInfo, bool, Option<f64>)> {
    let objective: Vec<&MetricInfo> = if !problem.pareto_objectives().is_empty() {
        problem.pareto_objectives().to_vec()
    } else if problem.objective().is_empty() {
        PAPER_COST_METRICS
            .iter()
            .filter_map(|k| metrics::info(k))
            .collect()
    } else {
        problem.objective().iter().map(|(i, _)| *i).collect()
    };
    problem
        .metric_rows()
        .into_iter()
        .filter_map(|info| {
            let is_objective = objective.contains(&info);
            let bound = problem
                .constraints()
                .iter()
                .find(|(c, _)| *c == info)
                .map(|(_, b)| *b);
            (is_objective || bound.is_some()).then_some((info, is_objective, bound))
        })
        .collect()
}

/// The summary of `columns` (label, assessment), the subject last.
pub fn summarize(problem: &DesignProblem, columns: &[(&str, &Assessment)]) -> Summary {
    let shown = shown_metrics(problem);
    // the valve measures of a semi-active law are its commanded coefficient's
    let actuator = if problem.controller().is_semi_active() {
        crate::model::ActuatorKind::SemiActive
    } else {
        crate::model::ActuatorKind::Hydraulic
    };
    let mut roads = Vec::new();
    let mut notes = Vec::new();
    let subject = columns.len() - 1;
    for (r, road) in problem.roads().iter().enumerate() {
        let mut rows = Vec::new();
        for &(info, objective, bound) in &shown {
            let cells: Vec<Cell> = columns
                .iter()
                .map(|(label, a)| {
                    let worst = a.worst(r, info);
                    Cell {
                        label: label.to_string(),
                        nominal: a.nominal(r).map(|m| (info.get)(m)),
                        worst,
                        holds: bound.map(|b| worst.is_some_and(|w| w <= b)),
                    }
                })
                .collect();
            if objective && let Some(s) = cells[subject].nominal {
                for other in &cells[..subject] {
                    if let Some(o) = other.nominal.filter(|&o| s > o) {
                        let pct = info
                            .improvement_percent(o, s)
                            .map_or(String::new(), |p| format!(" ({:.1}% worse)", -p));
                        notes.push(format!(
                            "the {} gains are WORSE than {} on {} on the {} road: {} vs {} {}{}",
                            columns[subject].0,
                            other.label,
                            info.key,
                            road.kind,
                            fmt_num(s),
                            fmt_num(o),
                            info.unit_on(actuator),
                            pct
                        ));
                    }
                }
            }
            if let (Some(b), Some(false)) = (bound, cells[subject].holds) {
                notes.push(format!(
                    "the {} gains break the constraint {} <= {} on the {} road: worst {} over {} plant{}",
                    columns[subject].0,
                    info.key,
                    b,
                    road.kind,
                    cells[subject].worst.map_or("diverged".into(), fmt_num),
                    problem.plant_count(),
                    if problem.plant_count() == 1 { "" } else { "s" }
                ));
            }
            rows.push(Row {
                key: info.key,
                unit: info.unit_on(actuator),
                objective,
                bound,
                cells,
            });
        }
        roads.push(RoadRows {
            road: road.kind.name(),
            rows,
        });
    }
    Summary {
        labels: columns.iter().map(|(l, _)| l.to_string()).collect(),
        costs: columns
            .iter()
            .map(|(_, a)| a.cost.is_finite().then_some(a.cost))
            .collect(),
        feasible: columns
            .iter()
            .map(|(_, a)| a.evaluation().is_feasible())
            .collect(),
        plants: problem.plant_count(),
        roads,
        notes,
    }
}
