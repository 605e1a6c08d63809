//! The text, CSV and JSON of `susp limit` (pure functions of a [`LimitStudy`]).

use std::path::PathBuf;

use serde_json::{Value, json};

use super::fmt_num;
use crate::analysis::{
    AnalysisError, FrontPoint, HydraulicH2Problem, HydraulicLimitPoint, LimitDistance, LimitPoint,
    RmsBounds, StationaryRms,
};
use crate::control::ControllerKind;
use crate::io::csv_out::format_number;
use crate::model::Actuator;
use crate::road::RandomRoadParams;

/// One curve of the limit: the least RMS acceleration against the tyre-load bound, at one
/// deflection bound.
#[derive(Debug, Clone)]
pub struct LimitCurve {
    /// The deflection bound as a multiple of passive's RMS deflection [-].
    pub deflection_factor: f64,
    /// The deflection bound [m].
    pub deflection_m: f64,
    /// Per tyre-load bound (as a multiple of passive's RMS tyre load): the limit, or `None`
    /// where no controller meets both bounds.
    pub points: Vec<(f64, Option<LimitPoint>)>,
}

/// One curve of the hydraulic plant's limit, at the tyre-load bounds of the ideal curve of the
/// same deflection bound.
#[derive(Debug, Clone)]
pub struct HydraulicCurve {
    /// The deflection bound as a multiple of passive's RMS deflection [-].
    pub deflection_factor: f64,
    /// The deflection bound [m].
    pub deflection_m: f64,
    /// Per tyre-load bound (multiple of passive's): the limit, or `None` where none exists.
    pub points: Vec<(f64, Option<HydraulicLimitPoint>)>,
}

/// The hydraulic plant's limit (`--limit-plant hydraulic`).
#[derive(Debug, Clone)]
pub struct HydraulicStudy {
    /// The actuator linearized.
    pub actuator: Actuator,
    /// The bound on the RMS valve command [V].
    pub valve_bound_v: f64,
    /// The valve command limit u_max the default bound is a third of [V].
    pub u_max_v: f64,
    /// The least RMS acceleration at the asked tyre and deflection bounds and the valve bound.
    pub at_bounds: Result<HydraulicLimitPoint, AnalysisError>,
    /// The figure's curves.
    pub curves: Vec<HydraulicCurve>,
    /// The limit at the asked tyre and deflection bounds by valve bound [V].
    pub sweep: Vec<(f64, Result<HydraulicLimitPoint, AnalysisError>)>,
    /// The problem (for the measured runs).
    pub problem: HydraulicH2Problem,
}

/// A controller measured on the random road and placed against the limit.
#[derive(Debug, Clone)]
pub struct MeasuredRun {
    /// The controller.
    pub kind: ControllerKind,
    /// Its measured RMS values.
    pub rms: StationaryRms,
    /// Its RMS valve command [V] (`None` without a valve: the ideal actuator).
    pub rms_valve_v: Option<f64>,
    /// Its distance to the limit at its own tyre load and deflection.
    pub distance: Result<LimitDistance, AnalysisError>,
    /// The hydraulic plant's least RMS acceleration at its own tyre load, deflection and RMS
    /// valve command [m/s^2] (with `--limit-plant hydraulic` and a valve).
    pub hydraulic_least_rms_accel: Option<Result<f64, AnalysisError>>,
}

/// Everything `susp limit` computed.
#[derive(Debug, Clone)]
pub struct LimitStudy {
    /// The road the limit is for.
    pub road: RandomRoadParams,
    /// Passive's stationary RMS values (Lyapunov equation).
    pub passive: StationaryRms,
    /// The bounds asked for (`--tyre-bound`, `--defl-bound`; default passive's).
    pub bounds: RmsBounds,
    /// The least RMS acceleration under `bounds`, or why there is none.
    pub at_bounds: Result<LimitPoint, AnalysisError>,
    /// The LQR front over the weight grid, row-major in `rho_defl`.
    pub grid: Vec<FrontPoint>,
    /// The figure's curves.
    pub curves: Vec<LimitCurve>,
    /// The hydraulic plant's limit, when asked for.
    pub hydraulic: Option<HydraulicStudy>,
    /// Measured runs (`--controllers`).
    pub measured: Vec<MeasuredRun>,
}

/// The columns of `limit.csv`.
pub const CSV_COLUMNS: [&str; 8] = [
    "row",
    "rho_tyre",
    "rho_defl",
    "tyre_bound",
    "defl_bound_m",
    "rms_body_accel_m_s2",
    "rms_tire_load_ratio",
    "rms_susp_defl_m",
];

/// The columns `limit.csv` adds for the hydraulic plant (`--limit-plant hydraulic`).
pub const HYDRAULIC_CSV_COLUMNS: [&str; 3] = ["rho_valve", "valve_bound_v", "rms_valve_v"];

/// `limit.csv`: one row per point, `row` saying what it is: `passive` (stationary), `lqr_grid`
/// (a design of the weight grid), `limit` (a point of a figure curve), `limit_at_bounds` (the
/// least RMS acceleration under the asked bounds), or a controller's name (a measured run);
/// cells that do not apply are empty. With the hydraulic plant, the columns of
/// [`HYDRAULIC_CSV_COLUMNS`] follow and the rows `hydraulic_limit` (a point of its curves),
/// `hydraulic_limit_at_bounds` and `hydraulic_valve_sweep` (the asked bounds at another valve
/// bound) are added.
pub fn limit_csv(study: &LimitStudy) -> String {
    let hydraulic = study.hydraulic.is_some();
    let mut text = CSV_COLUMNS.join(",");
    if hydraulic {
        text.push(',');
        text.push_str(&HYDRAULIC_CSV_COLUMNS.join(","));
    }
    text.push('\n');
    let mut row_with = |name: &str, cells: [Option<f64>; 7], valve: [Option<f64>; 3]| {
        text.push_str(name);
        let extra = if hydraulic { &valve[..] } else { &[] };
        for c in cells.iter().chain(extra) {
            text.push(',');
            if let Some(v) = c {
                format_number(&mut text, *v);
            }
        }
        text.push('\n');
    };
    let rms = |r: &StationaryRms| {
        [
            Some(r.body_accel_m_s2),
            Some(r.tyre_load_ratio),
            Some(r.deflection_m),
        ]
    };
    let mut row = |name: &str, cells: [Option<f64>; 7]| row_with(name, cells, [None; 3]);
    let p = rms(&study.passive);
    row("passive", [None, None, None, None, p[0], p[1], p[2]]);
    for f in &study.grid {
        let r = rms(&f.rms);
        let w = f.weights;
        row(
            "lqr_grid",
            [
                Some(w.rho_tyre),
                Some(w.rho_defl),
                None,
                None,
                r[0],
                r[1],
                r[2],
            ],
        );
    }
    let limit_row = |l: &LimitPoint| {
        let r = rms(&l.point.rms);
        let w = l.point.weights;
        [
            Some(w.rho_tyre),
            Some(w.rho_defl),
            Some(l.bounds.tyre_load_ratio),
            Some(l.bounds.deflection_m),
            r[0],
            r[1],
            r[2],
        ]
    };
    for c in &study.curves {
        for l in c.points.iter().filter_map(|(_, l)| l.as_ref()) {
            row("limit", limit_row(l));
        }
    }
    if let Ok(l) = &study.at_bounds {
        row("limit_at_bounds", limit_row(l));
    }
    if let Some(h) = &study.hydraulic {
        let hydraulic_row = |l: &HydraulicLimitPoint| {
            let r = rms(&l.point.rms);
            let w = l.point.weights;
            (
                [
                    Some(w.rho_tyre),
                    Some(w.rho_defl),
                    Some(l.bounds.rms.tyre_load_ratio),
                    Some(l.bounds.rms.deflection_m),
                    r[0],
                    r[1],
                    r[2],
                ],
                [
                    Some(w.rho_valve),
                    Some(l.bounds.valve_v),
                    Some(l.point.rms_valve_v),
                ],
            )
        };
        for c in &h.curves {
            for l in c.points.iter().filter_map(|(_, l)| l.as_ref()) {
                let (cells, valve) = hydraulic_row(l);
                row_with("hydraulic_limit", cells, valve);
            }
        }
        if let Ok(l) = &h.at_bounds {
            let (cells, valve) = hydraulic_row(l);
            row_with("hydraulic_limit_at_bounds", cells, valve);
        }
        for (_, l) in &h.sweep {
            if let Ok(l) = l {
                let (cells, valve) = hydraulic_row(l);
                row_with("hydraulic_valve_sweep", cells, valve);
            }
        }
    }
    for m in &study.measured {
        let r = rms(&m.rms);
        row_with(
            m.kind.name(),
            [None, None, None, None, r[0], r[1], r[2]],
            [None, None, m.rms_valve_v],
        );
    }
    text
}

fn percent_vs(value: f64, base: f64) -> String {
    format!("{:+.1}%", 100.0 * (value / base - 1.0))
}

/// [`percent_vs`] to 0.01 %: the hydraulic limit is within a few hundredths of the ideal one
/// over most of the front.
fn percent_vs_fine(value: f64, base: f64) -> String {
    format!("{:+.2}%", 100.0 * (value / base - 1.0))
}

/// What the command prints: the model, passive, the least RMS acceleration at the bounds, the
/// front (the limit by tyre-load and deflection bound) and the measured runs.
pub fn limit_text(study: &LimitStudy) -> String {
    let r = &study.road;
    let p = &study.passive;
    let mut t = format!(
        "# H2 limit on the random road\n\nLinear quarter car with an ideal force actuator on the \
         w = 2 road (white road velocity): Phi(n0) = {} m^3 at n0 = {} cycles/m, v = {} m/s.\n\n\
         passive (stationary, Lyapunov): RMS body accel {} m/s^2, RMS tyre load ratio {}, \
         RMS deflection {} mm\n\n",
        fmt_num(r.phi_n0_m3),
        fmt_num(r.n0_cycles_per_m),
        fmt_num(r.speed_m_s),
        fmt_num(p.body_accel_m_s2),
        fmt_num(p.tyre_load_ratio),
        fmt_num(1e3 * p.deflection_m),
    );
    let b = &study.bounds;
    t.push_str(&format!(
        "Least RMS body acceleration with RMS tyre load ratio <= {} and RMS deflection <= {} mm: ",
        fmt_num(b.tyre_load_ratio),
        fmt_num(1e3 * b.deflection_m)
    ));
    match &study.at_bounds {
        Ok(l) => {
            let w = l.point.weights;
            let k = l.point.gain;
            t.push_str(&format!(
                "{} m/s^2 ({} vs passive), reached by LQR with rho_tyre = {}, rho_defl = {}, \
                 K = [{}, {}, {}, {}] (N/m, N s/m, N/m, N s/m)\n",
                fmt_num(l.point.rms.body_accel_m_s2),
                percent_vs(l.point.rms.body_accel_m_s2, p.body_accel_m_s2),
                fmt_num(w.rho_tyre),
                fmt_num(w.rho_defl),
                fmt_num(k[0]),
                fmt_num(k[1]),
                fmt_num(k[2]),
                fmt_num(k[3]),
            ));
        }
        Err(e) => t.push_str(&format!("none: {e}\n")),
    }
    t.push_str(
        "\n## The front: least RMS body acceleration [m/s^2] by bound\n\n| RMS tyre load bound |",
    );
    let columns: Vec<FrontColumn> = study
        .curves
        .iter()
        .map(|c| {
            FrontColumn::of(c.deflection_m, c.deflection_factor, &c.points, |l| {
                l.point.rms.body_accel_m_s2
            })
        })
        .collect();
    push_front_table(&mut t, &columns, p.tyre_load_ratio);
    if let Some(h) = &study.hydraulic {
        hydraulic_text(&mut t, study, h);
    }
    if !study.measured.is_empty() {
        t.push_str(if study.hydraulic.is_some() {
            "\n## Measured on the random road\n\n| controller | RMS body accel | RMS tyre load \
             | RMS defl [mm] | ideal actuator's limit at these | distance to it |"
        } else {
            "\n## Measured on the random road\n\n| controller | RMS body accel | RMS tyre load \
             | RMS defl [mm] | least possible at these | distance to the limit |"
        });
        if study.hydraulic.is_some() {
            t.push_str(" RMS valve [V] | hydraulic limit at these | distance to it |");
        }
        t.push_str("\n|---|---:|---:|---:|---:|---:|");
        if study.hydraulic.is_some() {
            t.push_str("---:|---:|---:|");
        }
        t.push('\n');
        for m in &study.measured {
            let (least, distance) = match &m.distance {
                Ok(d) => (
                    fmt_num(d.least_rms_accel_m_s2()),
                    format!("{:+.1}%", d.distance_percent()),
                ),
                Err(_) => ("infeasible".into(), "-".into()),
            };
            t.push_str(&format!(
                "| {} | {} | {} | {} | {least} | {distance} |",
                m.kind,
                fmt_num(m.rms.body_accel_m_s2),
                fmt_num(m.rms.tyre_load_ratio),
                fmt_num(1e3 * m.rms.deflection_m),
            ));
            if study.hydraulic.is_some() {
                let valve = m.rms_valve_v.map_or("-".into(), fmt_num);
                let (least, distance) = match &m.hydraulic_least_rms_accel {
                    Some(Ok(least)) => (fmt_num(*least), percent_vs(m.rms.body_accel_m_s2, *least)),
                    Some(Err(_)) => ("infeasible".into(), "-".into()),
                    None => ("-".into(), "-".into()),
                };
                t.push_str(&format!(" {valve} | {least} | {distance} |"));
            }
            t.push('\n');
        }
    }
    t.push('\n');
    t
}

/// The hydraulic plant's section of the text: the limit at the bounds against the ideal
/// actuator's, its front by bound, and the sweep of the valve bound.
fn hydraulic_text(t: &mut String, study: &LimitStudy, h: &HydraulicStudy) {
    let b = &study.bounds;
    t.push_str(&format!(
        "\n## The hydraulic plant: the electro-hydraulic actuator linearized at rest, RMS valve \
         command <= {} V\n\nThe valve command u is the input (spool lag tau = {} s, Kc = {} m/V, \
         Psup = {} Pa); u_max = {} V.\n\n",
        fmt_num(h.valve_bound_v),
        fmt_num(h.actuator.valve_time_constant_s),
        fmt_num(h.actuator.valve_gain_m_v),
        fmt_num(h.actuator.supply_pressure_pa),
        fmt_num(h.u_max_v),
    ));
    let ideal = study
        .at_bounds
        .as_ref()
        .ok()
        .map(|l| l.point.rms.body_accel_m_s2);
    let versus_ideal = |acc: f64| match ideal {
        Some(i) => format!("{} vs the ideal actuator's limit", percent_vs_fine(acc, i)),
        None => "the ideal actuator has none here".into(),
    };
    t.push_str(&format!(
        "Least RMS body acceleration with RMS tyre load ratio <= {}, RMS deflection <= {} mm and \
         RMS valve command <= {} V: ",
        fmt_num(b.tyre_load_ratio),
        fmt_num(1e3 * b.deflection_m),
        fmt_num(h.valve_bound_v),
    ));
    match &h.at_bounds {
        Ok(l) => {
            let w = l.point.weights;
            let k = l.point.gain;
            t.push_str(&format!(
                "{} m/s^2 ({}), reached by LQR of the valve command with rho_tyre = {}, \
                 rho_defl = {}, rho_valve = {}, u = -K z with K = [{}, {}, {}, {}, {}, {}] on \
                 z = [xs - xu, vs, xu - xr, vu, Fa, xv] (V/m, V s/m, V/m, V s/m, V/N, V/m): a \
                 bound on what any controller can do, not a design for the clamped valve\n",
                fmt_num(l.point.rms.body_accel_m_s2),
                versus_ideal(l.point.rms.body_accel_m_s2),
                fmt_num(w.rho_tyre),
                fmt_num(w.rho_defl),
                fmt_num(w.rho_valve),
                fmt_num(k[0]),
                fmt_num(k[1]),
                fmt_num(k[2]),
                fmt_num(k[3]),
                fmt_num(k[4]),
                fmt_num(k[5]),
            ));
        }
        Err(AnalysisError::InfeasibleValveBound { .. }) => t.push_str(
            "none: no controller meets the three bounds together, because the valve cannot pass \
             the flow this tyre load and deflection need; raise --valve-bound\n",
        ),
        Err(e) => t.push_str(&format!("none: {e}\n")),
    }
    t.push_str(
        "\nBy valve bound, at the same tyre load and deflection bounds:\n\n| RMS valve bound [V] \
         | least RMS body accel [m/s^2] | vs the ideal actuator's limit |\n|---:|---:|---:|\n",
    );
    for (valve_v, l) in &h.sweep {
        let (acc, versus) = match l {
            Ok(l) => (
                fmt_num(l.point.rms.body_accel_m_s2),
                ideal.map_or("-".into(), |i| {
                    percent_vs_fine(l.point.rms.body_accel_m_s2, i)
                }),
            ),
            Err(_) => ("infeasible".into(), "-".into()),
        };
        t.push_str(&format!("| {} | {acc} | {versus} |\n", fmt_num(*valve_v)));
    }
    t.push_str(&format!(
        "\n### Its front: least RMS body acceleration [m/s^2] by bound, RMS valve <= {} V\n\n\
         | RMS tyre load bound |",
        fmt_num(h.valve_bound_v)
    ));
    let columns: Vec<FrontColumn> = h
        .curves
        .iter()
        .map(|c| {
            FrontColumn::of(c.deflection_m, c.deflection_factor, &c.points, |l| {
                l.point.rms.body_accel_m_s2
            })
        })
        .collect();
    push_front_table(t, &columns, study.passive.tyre_load_ratio);
}

/// One deflection bound's column of a front table: per tyre-load bound (a multiple of
/// passive's), the least RMS acceleration or `None` (infeasible).
struct FrontColumn {
    deflection_m: f64,
    deflection_factor: f64,
    cells: Vec<(f64, Option<f64>)>,
}

impl FrontColumn {
    /// The column of a curve's `points` (per tyre-load bound, a limit point or `None`), each
    /// point read by `accel` [m/s^2].
    fn of<T>(
        deflection_m: f64,
        deflection_factor: f64,
        points: &[(f64, Option<T>)],
        accel: impl Fn(&T) -> f64,
    ) -> Self {
        Self {
            deflection_m,
            deflection_factor,
            cells: points
                .iter()
                .map(|(f, l)| (*f, l.as_ref().map(&accel)))
                .collect(),
        }
    }
}

/// The rest of a front table after its title: the header (one column per deflection bound)
/// and a row per tyre-load bound.
fn push_front_table(t: &mut String, columns: &[FrontColumn], passive_tyre_load_ratio: f64) {
    for c in columns {
        t.push_str(&format!(
            " defl <= {} mm ({}x) |",
            fmt_num(1e3 * c.deflection_m),
            c.deflection_factor
        ));
    }
    t.push_str("\n|---|");
    t.push_str(&"---:|".repeat(columns.len()));
    t.push('\n');
    let rows = columns.first().map_or(0, |c| c.cells.len());
    for i in 0..rows {
        let factor = columns[0].cells[i].0;
        t.push_str(&format!(
            "| {} ({factor:.2}x) |",
            fmt_num(factor * passive_tyre_load_ratio)
        ));
        for c in columns {
            let cell = c.cells[i].1.map_or("infeasible".into(), fmt_num);
            t.push_str(&format!(" {cell} |"));
        }
        t.push('\n');
    }
}

fn rms_json(r: &StationaryRms) -> Value {
    json!({
        "rms_body_accel_m_s2": r.body_accel_m_s2,
        "rms_tire_load_ratio": r.tyre_load_ratio,
        "rms_susp_defl_m": r.deflection_m,
    })
}

fn limit_point_json(l: &LimitPoint) -> Value {
    json!({
        "tyre_bound": l.bounds.tyre_load_ratio,
        "defl_bound_m": l.bounds.deflection_m,
        "least_rms_accel_m_s2": l.point.rms.body_accel_m_s2,
        "rms": rms_json(&l.point.rms),
        "rho_tyre": l.point.weights.rho_tyre,
        "rho_defl": l.point.weights.rho_defl,
        "gain": l.point.gain.as_slice(),
    })
}

fn hydraulic_point_json(l: &HydraulicLimitPoint) -> Value {
    json!({
        "tyre_bound": l.bounds.rms.tyre_load_ratio,
        "defl_bound_m": l.bounds.rms.deflection_m,
        "valve_bound_v": l.bounds.valve_v,
        "least_rms_accel_m_s2": l.point.rms.body_accel_m_s2,
        "rms": rms_json(&l.point.rms),
        "rms_valve_v": l.point.rms_valve_v,
        "rho_tyre": l.point.weights.rho_tyre,
        "rho_defl": l.point.weights.rho_defl,
        "rho_valve": l.point.weights.rho_valve,
        "gain": l.point.gain.as_slice(),
    })
}

fn hydraulic_json(h: &HydraulicStudy) -> Value {
    let point_or_error = |l: &Result<HydraulicLimitPoint, AnalysisError>| match l {
        Ok(l) => hydraulic_point_json(l),
        Err(e) => json!({ "error": e.to_string() }),
    };
    json!({
        "valve_bound_v": h.valve_bound_v,
        "u_max_v": h.u_max_v,
        "least_rms_accel": point_or_error(&h.at_bounds),
        "valve_sweep": h.sweep.iter().map(|(v, l)| json!({
            "valve_bound_v": v,
            "limit": point_or_error(l),
        })).collect::<Vec<_>>(),
        "curves": h.curves.iter().map(|c| json!({
            "defl_bound_m": c.deflection_m,
            "points": c.points.iter().filter_map(|(_, l)| l.as_ref()).map(hydraulic_point_json)
                .collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

/// The JSON document of `susp limit --json`.
pub fn limit_json(study: &LimitStudy, written: &[PathBuf]) -> Value {
    json!({
        "road": {
            "phi_n0_m3": study.road.phi_n0_m3,
            "n0_cycles_per_m": study.road.n0_cycles_per_m,
            "speed_m_s": study.road.speed_m_s,
            "waviness": study.road.waviness,
        },
        "passive": rms_json(&study.passive),
        "bounds": {
            "tyre_bound": study.bounds.tyre_load_ratio,
            "defl_bound_m": study.bounds.deflection_m,
        },
        "least_rms_accel": match &study.at_bounds {
            Ok(l) => limit_point_json(l),
            Err(e) => json!({ "error": e.to_string() }),
        },
        "front": study.grid.iter().map(|f| json!({
            "rho_tyre": f.weights.rho_tyre,
            "rho_defl": f.weights.rho_defl,
            "rms": rms_json(&f.rms),
        })).collect::<Vec<_>>(),
        "curves": study.curves.iter().map(|c| json!({
            "defl_bound_m": c.deflection_m,
            "points": c.points.iter().filter_map(|(_, l)| l.as_ref()).map(limit_point_json)
                .collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "hydraulic": study.hydraulic.as_ref().map(hydraulic_json),
        "measured": study.measured.iter().map(|m| {
            let mut v = json!({
                "controller": m.kind.name(),
                "rms": rms_json(&m.rms),
                "least_rms_accel_m_s2": m.distance.as_ref().ok()
                    .map(|d| d.least_rms_accel_m_s2()),
                "distance_percent": m.distance.as_ref().ok().map(|d| d.distance_percent()),
            });
            if study.hydraulic.is_some() {
                let least = m.hydraulic_least_rms_accel.as_ref().and_then(|l| l.as_ref().ok());
                v["rms_valve_v"] = json!(m.rms_valve_v);
                v["hydraulic_least_rms_accel_m_s2"] = json!(least);
                v["hydraulic_distance_percent"] =
                    json!(least.map(|l| 100.0 * (m.rms.body_accel_m_s2 / l - 1.0)));
            }
            v
        }).collect::<Vec<_>>(),
        "files": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    })
}
