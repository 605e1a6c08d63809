//! `susp limit`: the H2 limit of the configured vehicle on its random road (w = 2): passive's
//! stationary RMS values, the LQR front over a grid of weights, the least RMS body acceleration
//! any controller can reach under RMS bounds on the tyre load and the deflection
//! ([`crate::analysis::limit`]), `limit.csv` and `limit.png` (or `.svg`, `--format`); with `--controllers`, measured runs
//! placed against the limit; with `--limit-plant hydraulic`, the limit of the hydraulic plant
//! linearized at rest under a bound on the RMS valve command ([`crate::analysis::hydraulic`]),
//! beside the ideal actuator's; with `--preview T` and `--preview-curve`, the limit of a
//! controller that sees the road ahead ([`crate::analysis::preview`]).

use std::time::Instant;

use anyhow::Context;
use clap::Args;
use rayon::prelude::*;

use super::output::{emit, note};
use super::{
    CommonArgs, InputError, Overrides, RunFailed, RunGains, load_config_with_axles, prepare_out_dir,
};
use crate::analysis::preview::PreviewProblem;
use crate::analysis::{
    AnalysisError, FixedDamper, FixedDamperFront, H2Problem, HydraulicBounds, HydraulicH2Problem,
    RmsBounds, StationaryRms, distance_to_limit, measured_rms,
};
use crate::config::{self, Config};
use crate::control::{AnyController, ControllerKind};
use crate::files::atomic;
use crate::io::figure::front::Mark;
use crate::io::figure::limit::LimitFront;
use crate::io::figure::style::{ControllerStyle, Dash, SeriesStyle, Unit};
use crate::io::figure::{Axis, Format, Marker, Series, render};
use crate::io::report::limit::{
    self as report, HydraulicCurve, HydraulicStudy, LimitCurve, LimitStudy, MeasuredRun,
};
use crate::io::report::preview::{self as preview_report, PreviewPoint, PreviewStudy};
use crate::model::ActuatorKind;
use crate::road::RoadKind;
use crate::sim::Nothing;

/// The weights of the LQR grid of `limit.csv`: 1e-2 to 1e6, 4 per decade.
pub fn grid_weights() -> Vec<f64> {
    (0..=32)
        .map(|i| 10f64.powf(-2.0 + i as f64 / 4.0))
        .collect()
}

/// The deflection bounds of the figure's curves, as multiples of passive's RMS deflection.
pub const DEFLECTION_FACTORS: [f64; 4] = [0.75, 1.0, 1.5, 2.0];
/// The tyre-load bounds of each curve span this range of multiples of passive's RMS tyre load.
pub const TYRE_FACTOR_RANGE: (f64, f64) = (0.7, 3.5);
/// The valve bounds of the hydraulic plant's sweep at the asked tyre and deflection bounds, as
/// fractions of u_max.
pub const VALVE_FRACTIONS: [f64; 7] = [0.05, 0.1, 0.15, 0.2, 1.0 / 3.0, 0.5, 1.0];

/// The plant whose H2 limit is drawn (`--limit-plant`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LimitPlant {
    /// The linear quarter car with an ideal force actuator.
    Ideal,
    /// The same with the electro-hydraulic actuator linearized at rest, under a bound on the
    /// RMS valve command; drawn beside the ideal actuator's limit.
    Hydraulic,
}

/// Arguments of `susp limit`.
#[derive(Debug, Args)]
pub struct LimitArgs {
    /// Figure files: png (default; 1050 px wide, 300 dpi), svg (3.5 in wide, vector) or both.
    #[arg(long, value_enum, default_value_t = super::figures::FormatArg::Png)]
    pub format: super::figures::FormatArg,
    /// Bound on the RMS dynamic tyre load ratio Kt (xu - xr) / ((Ms + Mu) g) [-] (default:
    /// passive's).
    #[arg(long, value_name = "RATIO", allow_negative_numbers = true)]
    pub tyre_bound: Option<f64>,
    /// Bound on the RMS suspension deflection [m] (default: passive's).
    #[arg(long, value_name = "METRES", allow_negative_numbers = true)]
    pub defl_bound: Option<f64>,
    /// Points per limit curve of the figure (one curve per deflection bound).
    #[arg(long, value_name = "N", default_value_t = 24,
          value_parser = clap::value_parser!(u64).range(2..=1000))]
    pub points: u64,
    /// Controllers to run on the random road and place against the limit, comma separated.
    #[arg(long, value_delimiter = ',', value_name = "LIST",
          value_parser = clap::builder::PossibleValuesParser::new(ControllerKind::NAMES))]
    pub controllers: Vec<String>,
    /// A gains TOML (as `susp tune` writes it) for fstsmc's run; the other controllers keep
    /// the `[gains]` of the config. Its `[force_loop]`, if any, is the loop every run goes
    /// through, with its loop gains for fstsmc alone (as in `susp compare`).
    #[arg(long, value_name = "FILE")]
    pub gains: Option<std::path::PathBuf>,
    /// The actuator of those runs (overrides `actuator.kind`).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(ActuatorKind::NAMES))]
    pub actuator: Option<String>,
    /// Whose limit: the ideal force actuator's, or also the hydraulic plant's (linearized at
    /// rest, the valve command as input, RMS u bounded).
    #[arg(long, value_enum, default_value = "ideal")]
    pub limit_plant: LimitPlant,
    /// Bound on the RMS valve command of the hydraulic plant's limit [V] (default u_max / 3:
    /// a Gaussian command of that RMS stays within +-u_max 99.7 % of the time).
    #[arg(long, value_name = "VOLTS", allow_negative_numbers = true)]
    pub valve_bound: Option<f64>,
    /// The limit of a controller sampled at `sim.ts` that sees the road this far ahead [s]
    /// (discrete LQ preview), at the same bounds.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub preview: Option<f64>,
    /// The limit with preview against the preview time, 0 to 0.5 s: limit-preview.csv and
    /// limit-preview.png (or .svg, --format).
    #[arg(long)]
    pub preview_curve: bool,
    /// The half car's wheelbase delay as the [n/n] Pade approximant of this order (1 to 16;
    /// the limit is also computed at order 16 and its difference shown).
    #[arg(long, value_name = "N", default_value_t = crate::analysis::car::DEFAULT_PADE_ORDER as u64,
          value_parser = clap::value_parser!(u64).range(1..=16))]
    pub pade_order: u64,
    #[command(flatten)]
    pub common: CommonArgs,
}

/// Runs `susp limit`.
pub fn run(args: &LimitArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let started_at = std::time::SystemTime::now();
    let (config, file) = load(args)?;
    if config.car.model != crate::model::car::CarModel::Quarter {
        return super::limit_car::run(args, &config);
    }
    let problem = H2Problem::new(&config.vehicle, &config.random).map_err(|e| match e {
        AnalysisError::UnsupportedWaviness { .. } => InputError(format!(
            "{e}; set road.random.w = 2 for `susp limit` (other waviness: not computed)"
        )),
        other => InputError(other.to_string()),
    })?;
    // bad bounds are refused before the output folder is made
    let inputs = inputs(&config, &problem, args)?;
    let out = &args.common.out;
    let _out_lock = prepare_out_dir(out)?;
    let study = compute(&config, &problem, args, inputs, &file)?;

    let mut written = Vec::new();
    let csv_path = out.join("limit.csv");
    written.push(
        atomic::write_bytes(&csv_path, report::limit_csv(&study).as_bytes())
            .map_err(|e| RunFailed(format!("cannot write `{}`: {e}", csv_path.display())))?,
    );
    for &format in args.format.formats() {
        let path = out.join(format!("limit.{}", format.extension()));
        let bytes = limit_figure(&study, format).map_err(|e| RunFailed(e.to_string()))?;
        written.push(
            atomic::write_bytes(&path, &bytes)
                .map_err(|e| RunFailed(format!("cannot write `{}`: {e}", path.display())))?,
        );
    }
    let preview = preview_study(&config, &problem, &study, args)?;
    if let Some(p) = preview.as_ref().filter(|_| args.preview_curve) {
        let csv_path = out.join("limit-preview.csv");
        written.push(
            atomic::write_bytes(&csv_path, preview_report::preview_csv(p).as_bytes())
                .map_err(|e| RunFailed(format!("cannot write `{}`: {e}", csv_path.display())))?,
        );
        for &format in args.format.formats() {
            let path = out.join(format!("limit-preview.{}", format.extension()));
            let bytes = preview_figure(p, format).map_err(|e| RunFailed(e.to_string()))?;
            written.push(
                atomic::write_bytes(&path, &bytes)
                    .map_err(|e| RunFailed(format!("cannot write `{}`: {e}", path.display())))?,
            );
        }
    }
    let mut provenance =
        super::provenance(&config, &file.gains, args.gains.as_deref(), started_at)?;
    // the controllers' points are simulated on the random road, one run at a time
    provenance
        .seeds
        .push(("road.random.seed".into(), config.random.seed));
    provenance.isa = Some(("scalar", 1));
    let records = super::record(out, &mut provenance, &mut written)?;
    let semi_active = (config.actuator_kind == ActuatorKind::SemiActive)
        .then(|| {
            FixedDamperFront::new(
                &config.vehicle,
                &config.random,
                &config.actuator.semi_active,
            )
        })
        .transpose()
        .map_err(|e| RunFailed(e.to_string()))?;
    let text = if args.common.json {
        let mut doc = report::limit_json(&study, &written);
        if let Some(p) = &preview {
            doc["preview"] = preview_report::preview_json(p);
        }
        if let Some(front) = &semi_active {
            doc["semi_active"] = semi_active_json(&config, &problem, &study, front);
        }
        doc["provenance"] = crate::io::manifest::json(&provenance, &records);
        serde_json::to_string_pretty(&doc)? + "\n"
    } else {
        let mut text = report::limit_text(&study);
        if let Some(p) = &preview {
            text.push_str(&preview_report::preview_text(p));
        }
        if let Some(front) = &semi_active {
            text.push_str(&semi_active_text(&config, &problem, &study, front));
        }
        for p in &written {
            text.push_str(&format!("wrote {}\n", p.display()));
        }
        text
    };
    emit(&text)?;
    note!("done in {:.2} s", started.elapsed().as_secs_f64());
    Ok(())
}

/// The active limit's least RMS acceleration at `rms`'s own tyre load and deflection.
fn limit_at(problem: &H2Problem, rms: &StationaryRms) -> Option<f64> {
    problem
        .least_rms_accel(&RmsBounds {
            tyre_load_ratio: rms.tyre_load_ratio,
            deflection_m: rms.deflection_m,
        })
        .ok()
        .map(|l| l.point.rms.body_accel_m_s2)
}

/// A measured run, the fixed damper at its own RMS values with its distance [%], and the
/// active limit there.
type MeasuredAgainst = (
    ControllerKind,
    StationaryRms,
    Option<(FixedDamper, f64)>,
    Option<f64>,
);

/// The semi-active damper's yardsticks, and each measured run against them.
struct Yardsticks {
    /// The fixed damper of least RMS acceleration.
    most_comfortable: FixedDamper,
    /// The active limit at its tyre load and deflection.
    limit_at_most_comfortable: Option<f64>,
    /// The fixed damper of least RMS acceleration within the asked bounds.
    at_bounds: Option<FixedDamper>,
    /// Per measured run: the fixed damper at its own RMS values with its distance [%], and
    /// the active limit there.
    runs: Vec<MeasuredAgainst>,
}

fn yardsticks(problem: &H2Problem, study: &LimitStudy, front: &FixedDamperFront) -> Yardsticks {
    let most_comfortable = front.most_comfortable();
    Yardsticks {
        most_comfortable,
        limit_at_most_comfortable: limit_at(problem, &most_comfortable.rms),
        at_bounds: front.at(&study.bounds),
        runs: study
            .measured
            .iter()
            .map(|m| {
                (
                    m.kind,
                    m.rms,
                    front.distance_percent(&m.rms),
                    limit_at(problem, &m.rms),
                )
            })
            .collect(),
    }
}

/// The text section of `limit --actuator semi-active`.
fn semi_active_text(
    config: &Config,
    problem: &H2Problem,
    study: &LimitStudy,
    front: &FixedDamperFront,
) -> String {
    let d = &config.actuator.semi_active;
    let y = yardsticks(problem, study, front);
    let rms = |r: &StationaryRms| {
        format!(
            "RMS body accel {:.4} m/s^2, RMS tyre load {:.4}, RMS defl {:.3} mm",
            r.body_accel_m_s2,
            r.tyre_load_ratio,
            1e3 * r.deflection_m
        )
    };
    let mut t = format!(
        "\nsemi-active damper, c in [{}, {}] N s/m (stationary, the linear car): the fixed dampers c of that range and the active limit\n",
        d.c_min_n_s_m, d.c_max_n_s_m
    );
    let m = &y.most_comfortable;
    t.push_str(&format!(
        "  most comfortable fixed damper: c = {:.0} N s/m, {}\n",
        m.c_n_s_m,
        rms(&m.rms)
    ));
    if let Some(l) = y.limit_at_most_comfortable {
        t.push_str(&format!(
            "    the active limit at its tyre load and deflection: {l:.4} m/s^2 ({:+.1} %)\n",
            100.0 * (l / m.rms.body_accel_m_s2 - 1.0)
        ));
    }
    match &y.at_bounds {
        Some(f) => t.push_str(&format!(
            "  best fixed damper within the bounds (RMS tyre load <= {:.4}, RMS defl <= {:.3} mm): c = {:.0} N s/m, {}\n",
            study.bounds.tyre_load_ratio,
            1e3 * study.bounds.deflection_m,
            f.c_n_s_m,
            rms(&f.rms)
        )),
        None => t.push_str("  no fixed damper of the range is within the bounds\n"),
    }
    if let Ok(l) = &study.at_bounds {
        t.push_str(&format!(
            "  the active limit within the bounds: {:.4} m/s^2\n",
            l.point.rms.body_accel_m_s2
        ));
    }
    if !y.runs.is_empty() {
        t.push_str("\n  measured (10 s runs) | RMS accel | best fixed damper at its tyre load and defl | distance | active limit there | distance\n");
        for (kind, r, fixed, limit) in &y.runs {
            let fixed_text = match fixed {
                Some((f, dist)) => format!(
                    "c = {:.0}: {:.4} | {dist:+.1} %",
                    f.c_n_s_m, f.rms.body_accel_m_s2
                ),
                None => "none in the range | -".into(),
            };
            let limit_text = match limit {
                Some(l) => format!("{l:.4} | {:+.1} %", 100.0 * (r.body_accel_m_s2 / l - 1.0)),
                None => "- | -".into(),
            };
            t.push_str(&format!(
                "  {kind} | {:.4} | {fixed_text} | {limit_text}\n",
                r.body_accel_m_s2
            ));
        }
    }
    t
}

/// The `semi_active` block of `limit --actuator semi-active --json`.
fn semi_active_json(
    config: &Config,
    problem: &H2Problem,
    study: &LimitStudy,
    front: &FixedDamperFront,
) -> serde_json::Value {
    let d = &config.actuator.semi_active;
    let y = yardsticks(problem, study, front);
    let rms = |r: &StationaryRms| {
        serde_json::json!({
            "rms_body_accel_m_s2": r.body_accel_m_s2,
            "rms_tyre_load_ratio": r.tyre_load_ratio,
            "rms_deflection_m": r.deflection_m,
        })
    };
    let fixed = |f: &FixedDamper| serde_json::json!({ "c_n_s_m": f.c_n_s_m, "rms": rms(&f.rms) });
    serde_json::json!({
        "c_min_n_s_m": d.c_min_n_s_m,
        "c_max_n_s_m": d.c_max_n_s_m,
        "most_comfortable_fixed_damper": fixed(&y.most_comfortable),
        "h2_limit_at_most_comfortable_m_s2": y.limit_at_most_comfortable,
        "fixed_damper_at_bounds": y.at_bounds.as_ref().map(fixed),
        "runs": y.runs.iter().map(|(kind, r, f, l)| serde_json::json!({
            "controller": kind.name(),
            "rms": rms(r),
            "fixed_damper": f.as_ref().map(|(f, _)| fixed(f)),
            "distance_to_fixed_damper_percent": f.as_ref().map(|(_, d)| *d),
            "h2_least_rms_accel_m_s2": l,
            "distance_to_h2_limit_percent": l.map(|l| 100.0 * (r.body_accel_m_s2 / l - 1.0)),
        })).collect::<Vec<_>>(),
    })
}

/// The configuration and what its modes take from the gains file (`--gains`).
fn load(args: &LimitArgs) -> anyhow::Result<(Config, RunGains)> {
    let overrides = Overrides {
        actuator: args.actuator.clone(),
        ..Overrides::default()
    };
    load_config_with_axles(&args.common, overrides, args.gains.as_deref())
}

/// The checked bounds of a run: passive's RMS values, the tyre and deflection bounds, the
/// valve bound and the u_max it defaults from.
struct Inputs {
    passive: crate::analysis::StationaryRms,
    bounds: RmsBounds,
    valve_bound_v: f64,
    u_max_v: f64,
}

/// The bounds asked for (default passive's; the valve's u_max / 3), each checked.
fn inputs(config: &Config, problem: &H2Problem, args: &LimitArgs) -> anyhow::Result<Inputs> {
    let passive = problem.passive().map_err(|e| RunFailed(e.to_string()))?;
    let bounds = RmsBounds {
        tyre_load_ratio: args.tyre_bound.unwrap_or(passive.tyre_load_ratio),
        deflection_m: args.defl_bound.unwrap_or(passive.deflection_m),
    };
    let u_max_v = config.u_max_v.unwrap_or(config::DEFAULT_U_MAX_V);
    let valve_bound_v = args.valve_bound.unwrap_or(u_max_v / 3.0);
    for (flag, value) in [
        ("--tyre-bound", bounds.tyre_load_ratio),
        ("--defl-bound", bounds.deflection_m),
        ("--valve-bound", valve_bound_v),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(
                InputError(format!("{flag} = {value}: must be a finite RMS bound > 0")).into(),
            );
        }
    }
    if let Some(t) = args.preview
        && !(t.is_finite() && (0.0..=MAX_PREVIEW_S).contains(&t))
    {
        return Err(InputError(format!(
            "--preview = {t}: must be a preview time in [0, {MAX_PREVIEW_S}] s"
        ))
        .into());
    }
    if args.valve_bound.is_some() && args.limit_plant != LimitPlant::Hydraulic {
        return Err(InputError(
            "--valve-bound bounds the hydraulic plant's limit: give it with --limit-plant \
             hydraulic"
                .into(),
        )
        .into());
    }
    Ok(Inputs {
        passive,
        bounds,
        valve_bound_v,
        u_max_v,
    })
}

/// The longest `--preview` [s]: the benefit has saturated long before (the default car's
/// slowest closed-loop mode decays in well under a second).
pub const MAX_PREVIEW_S: f64 = 2.0;

/// The limit with preview (`--preview T`, `--preview-curve`, or both: the curve's times and
/// T), at the bounds of `study`, for a controller sampled at `sim.ts`; `None` without either.
fn preview_study(
    config: &Config,
    problem: &H2Problem,
    study: &LimitStudy,
    args: &LimitArgs,
) -> anyhow::Result<Option<PreviewStudy>> {
    let mut times: Vec<f64> = if args.preview_curve {
        preview_report::CURVE_PREVIEW_S.to_vec()
    } else {
        Vec::new()
    };
    if let Some(t) = args.preview
        && !times.contains(&t)
    {
        times.push(t);
        times.sort_by(f64::total_cmp);
    }
    if times.is_empty() {
        return Ok(None);
    }
    let ts_s = config.timing.ts_s;
    let points = times
        .par_iter()
        .map(|&preview_s| -> anyhow::Result<PreviewPoint> {
            let p = PreviewProblem::new(problem, ts_s, preview_s)
                .map_err(|e| InputError(e.to_string()))?;
            Ok(PreviewPoint {
                preview_s,
                limit: p.least_rms_accel(&study.bounds),
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(Some(PreviewStudy {
        ts_s,
        bounds: study.bounds,
        causal_m_s2: study
            .at_bounds
            .as_ref()
            .ok()
            .map(|l| l.point.rms.body_accel_m_s2),
        passive_m_s2: study.passive.body_accel_m_s2,
        points,
    }))
}

/// `limit-preview.png`: the curve, the causal limit and passive over its span of T.
fn preview_figure(
    p: &PreviewStudy,
    format: Format,
) -> Result<Vec<u8>, crate::io::figure::FigureError> {
    let curve: Vec<(f64, f64)> = p
        .points
        .iter()
        .filter_map(|q| {
            q.limit
                .as_ref()
                .ok()
                .map(|d| (q.preview_s, d.rms.body_accel_m_s2))
        })
        .collect();
    let span = |v: f64| {
        let first = p.points.first().map_or(0.0, |q| q.preview_s);
        let last = p.points.last().map_or(0.0, |q| q.preview_s);
        vec![(first, v), (last, v)]
    };
    let causal = p.causal_m_s2.map(span).unwrap_or_default();
    crate::io::figure::preview::preview(&curve, &causal, &span(p.passive_m_s2), format)
}

/// Everything `susp limit` reports.
fn compute(
    config: &Config,
    problem: &H2Problem,
    args: &LimitArgs,
    inputs: Inputs,
    file: &RunGains,
) -> anyhow::Result<LimitStudy> {
    let Inputs {
        passive,
        bounds,
        valve_bound_v,
        u_max_v,
    } = inputs;
    let weights = grid_weights();
    let grid = problem
        .front(&weights, &weights)
        .map_err(|e| RunFailed(e.to_string()))?;
    let at_bounds = problem.least_rms_accel(&bounds);
    let n = args.points as usize;
    let (lo, hi) = TYRE_FACTOR_RANGE;
    let curves: Vec<LimitCurve> = DEFLECTION_FACTORS
        .iter()
        .map(|&factor| {
            let deflection_m = factor * passive.deflection_m;
            // feasibility is checked per point: a tight deflection bound has no controller
            // at the lowest tyre loads
            let points = (0..n)
                .into_par_iter()
                .map(|i| {
                    let t = lo + (hi - lo) * i as f64 / (n - 1) as f64;
                    let b = RmsBounds {
                        tyre_load_ratio: t * passive.tyre_load_ratio,
                        deflection_m,
                    };
                    (t, problem.least_rms_accel(&b).ok())
                })
                .collect();
            LimitCurve {
                deflection_factor: factor,
                deflection_m,
                points,
            }
        })
        .collect();
    let hydraulic = match args.limit_plant {
        LimitPlant::Ideal => None,
        LimitPlant::Hydraulic => Some(hydraulic_study(
            config,
            &curves,
            passive.tyre_load_ratio,
            bounds,
            valve_bound_v,
            u_max_v,
        )?),
    };
    let measured = measure(config, problem, hydraulic.as_ref(), &args.controllers, file)?;
    Ok(LimitStudy {
        road: config.random,
        passive,
        bounds,
        at_bounds,
        grid,
        curves,
        hydraulic,
        measured,
    })
}

/// The hydraulic plant's limit at the bounds, along the ideal curves' bounds, and over a sweep
/// of valve bounds.
fn hydraulic_study(
    config: &Config,
    ideal_curves: &[LimitCurve],
    passive_tyre_load_ratio: f64,
    bounds: RmsBounds,
    valve_bound_v: f64,
    u_max_v: f64,
) -> anyhow::Result<HydraulicStudy> {
    let problem = HydraulicH2Problem::new(&config.vehicle, &config.actuator, &config.random)
        .map_err(|e| InputError(e.to_string()))?;
    let at =
        |rms: RmsBounds, valve_v: f64| problem.least_rms_accel(&HydraulicBounds { rms, valve_v });
    let at_bounds = at(bounds, valve_bound_v);
    let curves = ideal_curves
        .iter()
        .map(|c| {
            let points = c
                .points
                .par_iter()
                .map(|(t, ideal)| {
                    let rms = RmsBounds {
                        tyre_load_ratio: t * passive_tyre_load_ratio,
                        deflection_m: c.deflection_m,
                    };
                    // what the ideal actuator cannot reach, no valve can: skip the search
                    (*t, ideal.as_ref().and_then(|_| at(rms, valve_bound_v).ok()))
                })
                .collect();
            HydraulicCurve {
                deflection_factor: c.deflection_factor,
                deflection_m: c.deflection_m,
                points,
            }
        })
        .collect();
    let sweep = VALVE_FRACTIONS
        .par_iter()
        .map(|f| (f * u_max_v, at(bounds, f * u_max_v)))
        .collect();
    Ok(HydraulicStudy {
        actuator: config.actuator,
        valve_bound_v,
        u_max_v,
        at_bounds,
        curves,
        sweep,
        problem,
    })
}

/// Runs each controller asked for on the configured random road and places it.
fn measure(
    config: &Config,
    problem: &H2Problem,
    hydraulic: Option<&HydraulicStudy>,
    names: &[String],
    file: &RunGains,
) -> anyhow::Result<Vec<MeasuredRun>> {
    let mut kinds: Vec<ControllerKind> = Vec::new();
    for k in names.iter().filter_map(|n| ControllerKind::from_name(n)) {
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    if kinds.is_empty() {
        return Ok(Vec::new());
    }
    super::compare::check_actuator(&kinds, config.actuator_kind)?;
    let road = config
        .road(RoadKind::Random)
        .map_err(|e| InputError(e.to_string()))?;
    note!(
        "running {} on the random road ({} actuator)",
        kinds
            .iter()
            .map(|k| k.name())
            .collect::<Vec<_>>()
            .join(", "),
        config.actuator_kind.name()
    );
    kinds
        .par_iter()
        .map(|&kind| {
            let scenario = config.scenario_on(RoadKind::Random, road.clone(), kind);
            let gains = file.of_mode(kind, config);
            let mut design = config.controller_design();
            design.force_loop = file.loop_of_mode(kind, &design.force_loop);
            let mut controller = AnyController::new(kind, &gains, &design);
            let metrics = crate::scenario::run(&scenario, &mut controller, &mut Nothing)
                .map_err(|d| RunFailed(format!("{kind} on the random road: {d}")))?;
            let rms = measured_rms(&metrics);
            // the hydraulic limit at the run's own RMS valve command; a run without a valve
            // (the ideal actuator, passive) has none
            let valve = (config.actuator_kind == ActuatorKind::Hydraulic
                && kind != ControllerKind::Passive)
                .then_some(metrics.rms_valve_v);
            let hydraulic_distance = hydraulic.zip(valve).map(|(h, valve_v)| {
                h.problem
                    .least_rms_accel(&HydraulicBounds {
                        rms: RmsBounds {
                            tyre_load_ratio: rms.tyre_load_ratio,
                            deflection_m: rms.deflection_m,
                        },
                        valve_v,
                    })
                    .map(|l| l.point.rms.body_accel_m_s2)
            });
            Ok(MeasuredRun {
                kind,
                rms,
                rms_valve_v: valve,
                distance: distance_to_limit(problem, &rms),
                hydraulic_least_rms_accel: hydraulic_distance,
            })
        })
        .collect::<Result<Vec<_>, RunFailed>>()
        .context("a measured run failed")
}

/// A curve of `limit.png`: its points (tyre-load bound, least RMS acceleration), label, style.
type Line = (Vec<(f64, f64)>, String, SeriesStyle);

/// `limit.png`: one limit curve per deflection bound, passive and the measured runs marked.
fn limit_figure(
    study: &LimitStudy,
    format: Format,
) -> Result<Vec<u8>, crate::io::figure::FigureError> {
    use plotters::style::RGBColor;
    const DASHES: [Dash; 4] = [Dash::DOTTED, Dash::SOLID, Dash::DASHED, Dash::LONG_DASH];
    const COLOURS: [RGBColor; 4] = [
        RGBColor(120, 160, 215),
        RGBColor(20, 60, 140),
        RGBColor(70, 110, 180),
        RGBColor(150, 150, 150),
    ];
    // the hydraulic plant's curves in warm colours
    const HYDRAULIC_COLOURS: [RGBColor; 4] = [
        RGBColor(240, 160, 90),
        RGBColor(200, 70, 20),
        RGBColor(225, 115, 50),
        RGBColor(170, 120, 90),
    ];
    let ideal_name = if study.hydraulic.is_some() {
        "ideal actuator"
    } else {
        "limit"
    };
    // per curve: its points (tyre-load bound, least RMS acceleration), label and style
    let mut lines: Vec<Line> = study
        .curves
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let points = c
                .points
                .iter()
                .filter_map(|(_, p)| p.as_ref())
                .map(|p| (p.bounds.tyre_load_ratio, p.point.rms.body_accel_m_s2))
                .collect();
            let label = format!(
                "{ideal_name}, RMS defl ≤ {:.1} mm ({}× passive)",
                1e3 * c.deflection_m,
                c.deflection_factor
            );
            (
                points,
                label,
                SeriesStyle::new(COLOURS[i % 4], DASHES[i % 4]),
            )
        })
        .collect();
    if let Some(h) = &study.hydraulic {
        lines.extend(h.curves.iter().enumerate().map(|(i, c)| {
            let points = c
                .points
                .iter()
                .filter_map(|(_, p)| p.as_ref())
                .map(|p| (p.bounds.rms.tyre_load_ratio, p.point.rms.body_accel_m_s2))
                .collect();
            let label = format!(
                "hydraulic, RMS u ≤ {:.2} V, defl ≤ {:.1} mm",
                h.valve_bound_v,
                1e3 * c.deflection_m
            );
            // the dash of the ideal curve of the same deflection bound
            (
                points,
                label,
                SeriesStyle::new(HYDRAULIC_COLOURS[i % 4], DASHES[i % 4]),
            )
        }));
    }
    let curves: Vec<Series> = lines
        .iter()
        .map(|(points, label, style)| Series {
            label,
            style: *style,
            points,
        })
        .collect();
    let passive_label = format!(
        "passive (RMS defl {:.1} mm)",
        1e3 * study.passive.deflection_m
    );
    let run_labels: Vec<String> = study
        .measured
        .iter()
        .map(|r| format!("{} (RMS defl {:.1} mm)", r.kind, 1e3 * r.rms.deflection_m))
        .collect();
    let mut marks = vec![Mark {
        label: &passive_label,
        objectives: [study.passive.tyre_load_ratio, study.passive.body_accel_m_s2],
        marker: Marker::Square,
        color: ControllerKind::Passive.style().color,
    }];
    for (run, label) in study.measured.iter().zip(&run_labels) {
        marks.push(Mark {
            label,
            objectives: [run.rms.tyre_load_ratio, run.rms.body_accel_m_s2],
            marker: match run.kind {
                ControllerKind::Lqr => Marker::Diamond,
                ControllerKind::Stsmc => Marker::Triangle,
                _ => Marker::Circle,
            },
            color: run.kind.style().color,
        });
    }
    let figure = LimitFront {
        x: Axis::new("RMS tyre load ratio", Unit::Dimensionless),
        y: Axis::new("RMS body acceleration", Unit::MetrePerSecond2),
        curves,
        marks,
    };
    render(&figure, format)
}
