//! `susp tune`: ABC (or DE, CMA-ES: `--optimizer`, at a budget `--evaluations`) over the FSTSMC's decision vector (its sliding-mode gains and its force
//! loop's, [`crate::tune::decision`]), in parallel, the same bits on any number of threads; Ctrl-C ends after the current phase and still writes the best so far.
//!
//! The flow is [`crate::tune::run::Tuning`] (shared with the Python package), its problem
//! [`crate::tune::design::DesignProblem`]: the paper's cost by default, or
//! `[tune.objective]` on metrics, `[tune.constraints]`, log-scaled bounds and robust draws;
//! with `[tune.pareto]` / `--pareto` a front by the front optimizer of `[tune.pareto] optimizer` (the multi-objective ABC or NSGA-II, [`pareto`]).
//!
//! Exit codes: 0 when a feasible point was found; 1 when no candidate met every constraint
//! (the least-violating gains are still written, marked `INFEASIBLE`, and the summary says
//! which constraints fail) or every candidate diverged; 2 for bad input; 130 on Ctrl-C.

mod h2_limit;
mod pareto;

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use super::output::{emit, note};
use super::{CommonArgs, InputError, Interrupted, Overrides, RunFailed, SeedKey, prepare_out_dir};
use crate::batch::Isa;
use crate::config::{self, Config, Edit};
use crate::control::force_loop::ForceLoopKind;
use crate::control::{ControllerKind, Gains};
use crate::files::atomic;
use crate::io::report::tune::{gains_toml_for, history_csv};
use crate::io::report::{align, metrics_table_on};
use crate::metrics::Metrics;
use crate::road::RoadKind;
use crate::tune::Normalize;
use crate::tune::abc::CycleRecord;
use crate::tune::decision::Candidate;
use crate::tune::optimizer::Optimizer;
use crate::tune::run::{TuneError, Tuning};

/// Arguments of `susp tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// Figure files: png (default; 1050 px wide, 300 dpi), svg (3.5 in wide, vector) or both.
    #[arg(long, value_enum, default_value_t = super::figures::FormatArg::Png)]
    pub format: super::figures::FormatArg,
    /// Road(s) the cost sums over; repeat for several (overrides `tune.roads`; default the
    /// configured road, bump).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(RoadKind::NAMES))]
    pub road: Vec<String>,
    /// ABC cycles after the initial population (overrides `tune.cycles`; default 20).
    #[arg(long, allow_negative_numbers = true)]
    pub cycles: Option<i64>,
    /// Employed plus onlooker bees (overrides `tune.colony`; default 100).
    #[arg(long, allow_negative_numbers = true)]
    pub colony: Option<i64>,
    /// Trials before a food source is abandoned (overrides `tune.limit`; default food sources x 8).
    #[arg(long, allow_negative_numbers = true)]
    pub limit: Option<i64>,
    /// Seed of the search (overrides `tune.seed`; default 1).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Optimizer: abc (default, the paper's), de (jDE) or cmaes (IPOP-CMA-ES) (overrides
    /// `tune.optimizer`).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(crate::tune::optimizer::Optimizer::NAMES))]
    pub optimizer: Option<String>,
    /// Budget: stop the optimizer after N evaluations (overrides `tune.evaluations`; default:
    /// the ABC runs its cycles, de and cmaes colony / 2 + cycles x colony evaluations).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub evaluations: Option<i64>,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Gains for the modes and keys not tuned (a gains TOML, its `[force_loop]` not applied;
    /// default the `[gains]` of the config).
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
    /// Robust tuning: run each candidate on the nominal plant and N perturbed plants
    /// (overrides `tune.robust.draws`; spread and aggregate from `tune.robust`).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub robust: Option<i64>,
    /// The actuator: hydraulic, ideal or semi-active (overrides `actuator.kind`). On the
    /// semi-active damper tune searches the gains of `--controller` (default skyhook).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(crate::model::ActuatorKind::NAMES))]
    pub actuator: Option<String>,
    /// The mode whose gains are tuned (overrides `controller.kind`): on a force actuator
    /// fstsmc (default) or lqr (its two weights and its force loop's gains; with `[preview]`
    /// the preview LQR's weights); on the semi-active damper skyhook, groundhook, hybrid,
    /// sh-add or clipped-lqr.
    #[arg(long)]
    pub controller: Option<String>,
    /// Multi-objective tuning: 2 or 3 metric keys, comma-separated, e.g.
    /// `weighted_rms_accel_m_s2,rms_tire_load_ratio` (overrides `tune.pareto.objectives`).
    #[arg(long, value_name = "KEYS", value_delimiter = ',')]
    pub pareto: Vec<String>,
    #[command(flatten)]
    pub lanes: super::lanes::LanesArgs,
    #[command(flatten)]
    pub common: CommonArgs,
}

/// Runs `susp tune`.
pub fn run(args: &TuneArgs) -> anyhow::Result<()> {
    let started_at = std::time::SystemTime::now();
    let overrides = Overrides {
        seed: args.seed,
        seed_key: SeedKey::Tune,
        cycles: args.cycles,
        colony: args.colony,
        limit: args.limit,
        tune_roads: (!args.road.is_empty()).then(|| args.road.clone()),
        actuator: args.actuator.clone(),
        controller: args.controller.clone(),
        ..Overrides::default()
    };
    let (config, base_gains) = load_tune_config(args, overrides)?;
    let semi_active = config.actuator_kind == crate::model::ActuatorKind::SemiActive;
    if args.controller.is_some()
        && !semi_active
        && !matches!(
            config.controller,
            ControllerKind::Fstsmc | ControllerKind::Lqr
        )
    {
        return Err(InputError(format!(
            "--controller {}: on the {} actuator tune tunes fstsmc or lqr; --controller chooses another law on the semi-active damper (--actuator semi-active)",
            config.controller,
            config.actuator_kind.name()
        ))
        .into());
    }
    let settings = config.tune.abc.clone();
    Tuning::check(&config.tune).map_err(|e| InputError(e.to_string()))?;
    let car = config.car.model != crate::model::car::CarModel::Quarter;
    // a car's candidates run scalar: the lanes run the quarter car
    let isa = if car { Isa::Scalar } else { args.lanes.isa()? };
    let _out_lock = prepare_out_dir(&args.common.out)?;

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0) as usize)
        .build()
        .context("cannot start the worker threads")?;
    let threads = pool.current_num_threads();

    // --lanes 1 is the scalar run loop, as for the paper's cost
    let lanes = (isa != Isa::Scalar).then_some(isa);
    // A bad road is bad input (exit 2, as simulate and compare); a diverging passive reference
    // is a failed run.
    let tuning = config.tuning(&base_gains, lanes).map_err(|e| {
        if e.is_input() {
            anyhow::Error::new(InputError(e.to_string()))
        } else {
            anyhow::Error::new(RunFailed(e.to_string()))
        }
    })?;
    let problem = tuning.problem();
    if !config.tune.design.pareto.is_empty() {
        return pareto::run(
            args,
            &config,
            &base_gains,
            problem,
            &pool,
            (isa, started_at),
        );
    }

    // SIGINT or SIGTERM ends the search after the current phase; the best so far is written.
    let stop = super::signals::stop_on_signal();

    let roads: Vec<&str> = config.tune.roads.iter().map(|r| r.name()).collect();
    let search = tuning.search();
    let budget = search.budget();
    let dim = problem.space().bounds().dimension();
    let method = match (search.optimizer, budget) {
        (Optimizer::Abc, None) => format!(
            "ABC: colony {}, {} cycle{}",
            settings.colony_size,
            settings.cycles,
            if settings.cycles == 1 { "" } else { "s" },
        ),
        (Optimizer::Abc, Some(n)) => {
            format!("ABC: colony {}, {n} evaluations", settings.colony_size)
        }
        (Optimizer::De, n) => format!(
            "DE (jDE): population {}, {} evaluations",
            crate::tune::de::DeSettings {
                population: search.population,
                ..Default::default()
            }
            .population_for(dim),
            n.unwrap_or(0)
        ),
        (Optimizer::Cmaes, n) => format!(
            "IPOP-CMA-ES: first population {}, {} evaluations",
            crate::tune::cmaes::CmaesSettings {
                population: search.population,
                ..Default::default()
            }
            .population_for(dim),
            n.unwrap_or(0)
        ),
    };
    note!(
        "tuning {}{}{} on {} ({} plant{} each) with {}, seed {}, {} thread{}, {} lane{}",
        problem.controller(),
        if car {
            format!(
                " on the {} car ({})",
                config.car.model,
                match problem.corners() {
                    crate::tune::car::CornerGains::Shared => "one set of gains for every corner",
                    crate::tune::car::CornerGains::Axle => "one set of gains per axle",
                }
            )
        } else {
            String::new()
        },
        match config.force_loop.kind {
            _ if semi_active => " on the semi-active damper".to_string(),
            _ if config.actuator_kind == crate::model::ActuatorKind::Ideal
                && problem.controller() == ControllerKind::Lqr =>
            {
                " on the ideal actuator".to_string()
            }
            ForceLoopKind::Pid => String::new(),
            other => format!(" through the {} force loop", other.name()),
        } + &match config.preview.time_s {
            t if t > 0.0 && problem.controller() == ControllerKind::Lqr => {
                format!(
                    " with {t} s of road preview (the preview gains of each candidate's weights)"
                )
            }
            _ => String::new(),
        },
        roads.join(" + "),
        problem.plant_count(),
        if problem.plant_count() == 1 { "" } else { "s" },
        method,
        settings.seed,
        threads,
        if threads == 1 { "" } else { "s" },
        isa.width(),
        if isa.width() == 1 { "" } else { "s" }
    );
    let mut progress = Progress::new(settings.cycles, budget, !args.common.json);
    let tuned = pool
        .install(|| tuning.run(&stop, &mut |record| progress.cycle(record)))
        .map_err(|e| match e {
            TuneError::AllDiverged { evaluations } => anyhow::Error::new(RunFailed(format!(
                "every one of the {evaluations} candidate gain sets diverged; nothing was written (check the bounds and the plant parameters)"
            ))),
            TuneError::Diverged { kind, .. } => anyhow::Error::new(RunFailed(
                if kind == ControllerKind::Passive {
                    "the passive run diverged"
                } else {
                    "the tuned gains diverged"
                }
                .into(),
            )),
            e if e.is_input() => anyhow::Error::new(InputError(e.to_string())),
            e => anyhow::Error::new(RunFailed(e.to_string())),
        })?;
    progress.finish();
    let elapsed_s = tuned.search_seconds;
    let paper = Gains::paper();
    let paper_cost = tuned.paper.cost;
    let passive_cost = tuned.passive.cost;
    let (best, result, summary) = (&tuned.best, &tuned.search, &tuned.summary);
    // the decision vector of the tuned gains and of the paper's through the same loop
    let names = problem.names();
    let best_front = Candidate {
        gains: *best,
        force_loop: tuned.best_force_loop,
    };
    let best_rear = Candidate {
        gains: tuned.best_rear.unwrap_or(*best),
        ..best_front
    };
    let best_vector = problem.vector_of(&[best_front, best_rear]);
    let paper_candidate = Candidate {
        gains: paper,
        force_loop: config.force_loop,
    };
    let paper_vector = problem.vector_of(&[paper_candidate, paper_candidate]);
    let out = &args.common.out;
    let mut written = Vec::new();
    let gains_path = out.join("gains.toml");
    let mut gains_text = gains_toml_for(
        problem.controller(),
        best,
        &tuned.best_force_loop,
        result,
        &config.tune.roads,
        settings.seed,
    );
    if let Some(rear) = &tuned.best_rear {
        gains_text.push_str(&crate::io::report::tune::rear_table(
            problem.controller(),
            rear,
        ));
    }
    written.push(atomic::write_bytes(&gains_path, gains_text.as_bytes())?);
    written.push(atomic::write_bytes(
        &out.join("history.csv"),
        history_csv(&result.history).as_bytes(),
    )?);
    let best_points: Vec<(f64, f64)> = result
        .history
        .iter()
        .map(|h| (h.cycle as f64, h.best_cost))
        .collect();
    let mean_points: Vec<(f64, f64)> = result
        .history
        .iter()
        .map(|h| (h.cycle as f64, h.mean_cost))
        .collect();
    written.extend(super::figures::save_as(
        &out.join("convergence.png"),
        &crate::io::figure::convergence::convergence_figure(&best_points, &mean_points),
        args.format.formats(),
    )?);

    // The tuned controller next to the paper's gains and passive, on the first tuned road.
    let road_kind = tuned.road;
    let (passive_metrics, paper_metrics, tuned_metrics) = (
        tuned.passive_metrics,
        tuned.paper_metrics,
        tuned.tuned_metrics,
    );
    let feasible = result.is_feasible();
    let mut provenance = provenance(args, &config, &base_gains, isa, threads, started_at)?;
    let records = super::record(out, &mut provenance, &mut written)?;

    if args.common.json {
        let doc = serde_json::json!({
            "roads": roads,
            "seed": settings.seed,
            "optimizer": search.optimizer.name(),
            "threads": threads,
            "interrupted": result.interrupted,
            "evaluations": result.evaluations,
            "seconds": elapsed_s,
            "plants": problem.plant_count(),
            "feasible": feasible,
            "best_violation": result.best_violation,
            "best_cost": result.best_cost,
            "paper_cost": finite_or_null(paper_cost),
            "passive_cost": passive_cost,
            "force_loop": config.force_loop.kind.name(),
            "best_gains": names.iter().zip(&best_vector).map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect::<serde_json::Map<_, _>>(),
            "history": result.history.iter().map(|h| serde_json::json!({"cycle": h.cycle, "evaluations": h.evaluations, "best_cost": h.best_cost, "mean_cost": finite_or_null(h.mean_cost), "feasible_fraction": h.feasible_fraction, "best_violation": finite_or_null(h.best_violation)})).collect::<Vec<_>>(),
            "summary": summary,
            "metrics": {
                "road": road_kind.name(),
                "passive": passive_metrics,
                "paper": paper_metrics,
                "tuned": tuned_metrics,
            },
            "files": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "provenance": crate::io::manifest::json(&provenance, &records),
        });
        for path in &written {
            note!("wrote {}", path.display());
        }
        emit(&(serde_json::to_string_pretty(&doc)? + "\n"))?;
    } else {
        let mut text = String::new();
        if result.interrupted {
            text.push_str("INTERRUPTED: the best gains found so far\n\n");
        }
        // a semi-active law's gains and lqr's weights start from their defaults, not from a
        // paper
        let reference = if semi_active || problem.controller() == ControllerKind::Lqr {
            "default"
        } else {
            "paper"
        };
        let mut rows = vec![vec![
            "gain".to_string(),
            "".to_string(),
            "tuned".to_string(),
            reference.to_string(),
        ]];
        for ((name, tuned), paper) in names.iter().zip(&best_vector).zip(&paper_vector) {
            rows.push(vec![
                name.to_string(),
                String::new(),
                format!("{tuned:.6}"),
                format!("{paper:.6}"),
            ]);
        }
        text.push_str(&align(&rows));
        let normalized = matches!(config.tune.normalize, Normalize::Passive);
        text.push_str(&format!(
            "\n{} evaluations in {:.1} s on {} thread{}; cost {}\n",
            result.evaluations,
            elapsed_s,
            threads,
            if threads == 1 { "" } else { "s" },
            if normalized {
                "normalized by passive"
            } else {
                "raw"
            },
        ));
        if !feasible {
            text.push_str(&format!(
                "INFEASIBLE: no candidate met every constraint; these are the least-violating gains (total normalized violation {:.6})\n",
                result.best_violation
            ));
        }
        text.push_str(&crate::io::report::tune::summary_text(summary));
        text.push_str(&format!("\nmetrics on the {road_kind} road:\n"));
        let mut table: Vec<(&str, &Metrics)> = vec![("passive", &passive_metrics)];
        if let Some(m) = &paper_metrics {
            table.push((reference, m));
        }
        table.push(("tuned", &tuned_metrics));
        if car {
            text.push_str(&crate::io::report::metrics_table_of(
                &table,
                &problem.metric_rows(),
                config.actuator_kind,
            ));
        } else {
            text.push_str(&metrics_table_on(&table, config.actuator_kind));
        }
        text.push('\n');
        for path in &written {
            text.push_str(&format!("wrote {}\n", path.display()));
        }
        emit(&text)?;
    }
    if result.interrupted {
        return Err(Interrupted.into());
    }
    if !feasible {
        return Err(RunFailed(format!(
            "no candidate of {} met every constraint of [tune.constraints]; the least-violating gains were written, marked INFEASIBLE (widen the bounds, relax a constraint or search longer)",
            result.evaluations
        ))
        .into());
    }
    Ok(())
}

/// The configuration with the flags of `tune` written into it (`--robust`, `--pareto` besides
/// the common ones), and the gains (`--gains` replaces `[gains]`).
fn load_tune_config(args: &TuneArgs, mut overrides: Overrides) -> anyhow::Result<(Config, Gains)> {
    args.common.apply_to(&mut overrides);
    let mut edits = overrides.edits();
    if let Some(name) = &args.optimizer {
        edits.push(Edit::new(
            "tune.optimizer",
            toml::Value::String(name.clone()),
            "--optimizer",
        ));
    }
    if let Some(n) = args.evaluations {
        edits.push(Edit::new(
            "tune.evaluations",
            toml::Value::Integer(n),
            "--evaluations",
        ));
    }
    if let Some(n) = args.robust {
        edits.push(Edit::new(
            "tune.robust.draws",
            toml::Value::Integer(n),
            "--robust",
        ));
    }
    if !args.pareto.is_empty() {
        let keys = args
            .pareto
            .iter()
            .map(|k| toml::Value::String(k.trim().to_string()))
            .collect();
        edits.push(Edit::new(
            "tune.pareto.objectives",
            toml::Value::Array(keys),
            "--pareto",
        ));
    }
    let config = config::load(args.common.config.as_deref(), &edits)?;
    if config.car.model != crate::model::car::CarModel::Quarter {
        super::car::check_supported(&config, "tune")?;
    }
    let gains = match args.gains.as_deref() {
        Some(path) => config::load_gains(path)?,
        None => config.gains,
    };
    Ok((config, gains))
}

/// The record of a tune: its configuration and starting gains, and its seeds (the search's,
/// the random road's and the robust draws' where they are used).
pub(crate) fn provenance(
    args: &TuneArgs,
    config: &Config,
    base_gains: &Gains,
    isa: Isa,
    threads: usize,
    started_at: std::time::SystemTime,
) -> anyhow::Result<crate::io::manifest::Provenance> {
    let mut p = super::provenance(config, base_gains, args.gains.as_deref(), started_at)?;
    p.seeds.push(("tune.seed".into(), config.tune.abc.seed));
    if config.tune.roads.contains(&RoadKind::Random) {
        p.seeds
            .push(("road.random.seed".into(), config.random.seed));
    }
    if config.tune.design.robust.draws > 0 {
        p.seeds
            .push(("tune.robust.seed".into(), config.tune.design.robust.seed));
    }
    p.isa = Some((isa.name(), isa.width()));
    p.threads = threads;
    Ok(p)
}

fn finite_or_null(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else {
        serde_json::Value::Null
    }
}

/// A bar on a terminal, plain lines otherwise (logs, CI).
struct Progress {
    bar: Option<ProgressBar>,
    /// Whether the bar counts evaluations (a budget) rather than cycles.
    evaluations: bool,
}

impl Progress {
    fn new(cycles: usize, budget: Option<usize>, allow_bar: bool) -> Self {
        let bar = (allow_bar && std::io::stderr().is_terminal()).then(|| {
            let (len, template) = match budget {
                None => (
                    cycles as u64 + 1,
                    "{bar:40} cycle {pos}/{len} {msg} [{elapsed_precise}, eta {eta}]",
                ),
                Some(n) => (
                    n as u64,
                    "{bar:40} evaluation {pos}/{len} {msg} [{elapsed_precise}, eta {eta}]",
                ),
            };
            let bar = ProgressBar::new(len);
            if let Ok(style) = ProgressStyle::with_template(template) {
                bar.set_style(style);
            }
            bar
        });
        Self {
            bar,
            evaluations: budget.is_some(),
        }
    }

    fn cycle(&mut self, r: &CycleRecord) {
        match &self.bar {
            Some(bar) => {
                bar.set_position(if self.evaluations {
                    r.evaluations as u64
                } else {
                    r.cycle as u64 + 1
                });
                bar.set_message(format!("best {:.6}", r.best_cost));
            }
            None => note!(
                "cycle {:>3}: {:>6} evaluations, best cost {:.6e}{}, mean cost {:.6e}, feasible {:.2}",
                r.cycle,
                r.evaluations,
                r.best_cost,
                if r.best_violation > 0.0 {
                    format!(" (infeasible, violation {:.4e})", r.best_violation)
                } else {
                    String::new()
                },
                r.mean_cost,
                r.feasible_fraction
            ),
        }
    }

    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}
