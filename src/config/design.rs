//! The design-tool keys of `[tune]` (issues 13 and 14): `[tune.objective]`,
//! `[tune.constraints]`, the `{ lo, hi, scale }` form of `[tune.bounds]`, `tune.robust`,
//! `tune.modification_rate` and `[tune.pareto]`. Read with the same [`Section`] rules as the
//! rest of the file: every problem names the key, the value and the rule.

use toml::{Table, Value};

use super::reader::{Problem, Rule, Section};
use crate::metrics::{self, Better, MetricInfo};
use crate::robust::MAX_SPREAD;
use crate::tune::front::FrontOptimizer;
use crate::tune::settings::{Aggregate, DesignSettings, RobustSettings};
use crate::tune::space::Scale;

/// Most robust draws accepted (each candidate runs `1 + draws` times per road).
pub const MAX_DRAWS: i64 = 10_000;

/// One entry of `[tune.bounds]`: `key = [lo, hi]` (linear) or
/// `key = { lo = .., hi = .., scale = "linear" | "log" }` (`lo > 0` for log). `None` when the
/// key is absent or wrong (the problem is recorded).
pub fn read_bound(
    b: &mut Section,
    key: &'static str,
    p: &mut Vec<Problem>,
) -> Option<(f64, f64, Scale)> {
    let table = b.table()?;
    match table.get(key) {
        None => None,
        Some(Value::Table(_)) => {
            b.known(key);
            let mut s = Section::of(table, b.path(), key, p);
            let lo = s.opt_f64("lo", Rule::Finite, p);
            let hi = s.opt_f64("hi", Rule::Finite, p);
            let scale = match s.opt_choice("scale", &["linear", "log"], p).as_deref() {
                Some("log") => Scale::Log,
                _ => Scale::Linear,
            };
            let path = s.path().to_string();
            s.finish(p);
            let (Some(lo), Some(hi)) = (lo, hi) else {
                for (name, v) in [("lo", lo), ("hi", hi)] {
                    let present = table
                        .get(key)
                        .and_then(Value::as_table)
                        .is_some_and(|t| t.contains_key(name));
                    if v.is_none() && !present {
                        p.push(Problem {
                            key: format!("{path}.{name}"),
                            value: String::new(),
                            rule: "is missing; a bound table needs lo and hi".into(),
                        });
                    }
                }
                return None;
            };
            if lo >= hi {
                p.push(Problem {
                    key: format!("{path}.lo"),
                    value: lo.to_string(),
                    rule: format!("must be < {path}.hi = {hi}"),
                });
                return None;
            }
            if scale == Scale::Log && lo <= 0.0 {
                p.push(Problem {
                    key: format!("{path}.lo"),
                    value: lo.to_string(),
                    rule: "must be > 0 with scale = \"log\" (log10 of the gain is searched)".into(),
                });
                return None;
            }
            Some((lo, hi, scale))
        }
        Some(_) => b.opt_bounds(key, p).map(|(lo, hi)| (lo, hi, Scale::Linear)),
    }
}

/// Reads the design keys of the `[tune]` section `s` (whose table is `tune_table`); `scales`
/// are the scales read with [`read_bound`]. Marks every key it reads as known in `s`.
pub fn read_design(
    tune_table: &Table,
    s: &mut Section,
    scales: [Scale; 8],
    model: crate::model::car::CarModel,
    p: &mut Vec<Problem>,
) -> DesignSettings {
    // the quarter car's rows, or the car's: the quarter car's with the car's own after them
    let rows = metrics::car::rows(model);
    let mut design = DesignSettings {
        scales,
        archive_size: 100,
        ..DesignSettings::default()
    };

    s.known("objective");
    let mut o = Section::of(tune_table, "tune", "objective", p);
    design.objective = read_metric_map(&mut o, &rows, model, Rule::NonNegative, true, p);
    if o.table().is_some() {
        if tune_table.contains_key("weights") {
            p.push(Problem {
                key: "tune.objective".into(),
                value: String::new(),
                rule: "and `tune.weights` are both given; give one: [tune.objective] (weights on metrics) or [tune.weights] (the paper's cost terms)".into(),
            });
        }
        if design.objective.iter().all(|(_, w)| *w == 0.0) && !o.table().unwrap().is_empty() {
            p.push(Problem {
                key: "tune.objective".into(),
                value: String::new(),
                rule: "has every weight 0; at least one must be > 0".into(),
            });
        }
        if o.table().is_some_and(Table::is_empty) {
            p.push(Problem {
                key: "tune.objective".into(),
                value: "{}".into(),
                rule: format!(
                    "is empty; name at least one metric: {}",
                    rows.iter().map(|m| m.key).collect::<Vec<_>>().join(", ")
                ),
            });
        }
    }
    design.objective.retain(|(_, w)| *w > 0.0);
    o.finish(p);

    s.known("constraints");
    let mut c = Section::of(tune_table, "tune", "constraints", p);
    design.constraints = read_metric_map(&mut c, &rows, model, Rule::Finite, false, p);
    c.finish(p);

    s.known("robust");
    let mut r = Section::of(tune_table, "tune", "robust", p);
    let d = RobustSettings::default();
    design.robust = RobustSettings {
        draws: r
            .opt_int("draws", 0, MAX_DRAWS, p)
            .map_or(d.draws, |v| v as usize),
        spread: r.f64("spread", d.spread, Rule::Within(0.0, MAX_SPREAD), p),
        aggregate: match r.opt_choice("aggregate", &["mean", "worst"], p).as_deref() {
            Some("worst") => Aggregate::Worst,
            Some(_) => Aggregate::Mean,
            None => d.aggregate,
        },
        seed: r
            .opt_int("seed", i64::MIN, i64::MAX, p)
            .map_or(d.seed, |v| v as u64),
    };
    r.finish(p);

    design.modification_rate = s.opt_f64("modification_rate", Rule::Within(0.0, 1.0), p);
    if design.modification_rate == Some(0.0) {
        p.push(Problem {
            key: "tune.modification_rate".into(),
            value: "0".into(),
            rule: "must be in (0, 1]: the probability that a gain changes in a neighbour".into(),
        });
        design.modification_rate = None;
    }

    s.known("pareto");
    let mut q = Section::of(tune_table, "tune", "pareto", p);
    let allowed: Vec<&str> = rows
        .iter()
        .filter(|m| m.better != Better::Neither)
        .map(|m| m.key)
        .collect();
    if let Some(names) = q.opt_choices("objectives", &allowed, p) {
        let mut list: Vec<&'static MetricInfo> = Vec::new();
        for name in &names {
            if let Some(info) = metrics::car::info(model, name).filter(|i| !list.contains(i)) {
                list.push(info);
            }
        }
        if (2..=3).contains(&list.len()) {
            design.pareto = list;
        } else {
            p.push(Problem {
                key: "tune.pareto.objectives".into(),
                value: format!("{names:?}"),
                rule: format!("must name 2 or 3 different metrics, not {}", list.len()),
            });
        }
    }
    if let Some(n) = q.opt_int("archive", 2, 100_000, p) {
        design.archive_size = n as usize;
    }
    if let Some(name) = q.opt_choice("optimizer", &FrontOptimizer::NAMES, p) {
        design.pareto_optimizer = FrontOptimizer::from_name(&name).unwrap_or_default();
    }
    q.finish(p);
    design
}

/// A table of metric keys to numbers, in the order of `rows` (the rows of `model`:
/// [`metrics::METRICS`] for the quarter car). Unknown keys are reported by the section's `finish` with
/// the allowed list, a row of another model naming the models that have it; a metric without a
/// direction (the crest factor) is refused as an objective (`objective = true`).
fn read_metric_map(
    s: &mut Section,
    rows: &[&'static MetricInfo],
    model: crate::model::car::CarModel,
    rule: Rule,
    objective: bool,
    p: &mut Vec<Problem>,
) -> Vec<(&'static MetricInfo, f64)> {
    let mut out = Vec::new();
    for row in metrics::car::CAR_METRICS.iter().filter(|r| !r.of(model)) {
        if let Some(v) = s.table().and_then(|t| t.get(row.info.key)) {
            s.known(row.info.key);
            let models: Vec<&str> = [(row.half, "\"half\""), (row.full, "\"full\"")]
                .iter()
                .filter(|(has, _)| *has)
                .map(|(_, name)| *name)
                .collect();
            p.push(Problem {
                key: s.key_path(row.info.key),
                value: v.to_string(),
                rule: format!(
                    "is a metric of vehicle.model = {}, not of vehicle.model = \"{model}\"; its metrics are {}",
                    models.join(" and "),
                    rows.iter().map(|m| m.key).collect::<Vec<_>>().join(", ")
                ),
            });
        }
    }
    for &info in rows {
        if objective && info.better == Better::Neither {
            if let Some(v) = s.table().and_then(|t| t.get(info.key)) {
                s.known(info.key);
                p.push(Problem {
                    key: s.key_path(info.key),
                    value: v.to_string(),
                    rule: "cannot be an objective: the metric has no better direction (a shape of the signal)".into(),
                });
            }
            continue;
        }
        if let Some(v) = s.opt_f64(info.key, rule, p) {
            out.push((info, v));
        }
    }
    out
}
