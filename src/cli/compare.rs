//! `susp compare`: every controller on every road against the passive suspension, in parallel,
//! with a table, overlaid figures and a bar chart; with `--uncertainty N`, a Monte Carlo sweep
//! of the uncertain plant parameters as well. The computation is [`crate::comparison`], the
//! text [`crate::io::report::compare`]; this module reads the arguments and writes the files.
//!
//! A run that diverges does not stop the comparison: its cells are marked as diverged, every
//! file is still written, and the command then exits 1 naming each diverged road, controller,
//! time and state.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use super::output::{emit, note};
use super::{CommonArgs, InputError, Overrides, RunFailed, prepare_out_dir};
use crate::comparison::{self, Cell, Comparison, Entrant};
use crate::control::force_loop::ForceLoopKind;
use crate::control::{ControllerDesign, ControllerKind};
use crate::files::atomic;
use crate::io::figure::bars::{BarPanel, PercentBars};
use crate::io::figure::robustness::{Robustness, Spread};
use crate::io::figure::runs::{ForcePanels, RunTrace, runs_figure};
use crate::io::figure::{Axis, Format, Unit};
use crate::io::report::compare::{self as report, MAIN_METRICS};
use crate::road::RoadKind;
use crate::robust::{self, RoadScenarios, RunOptions};

/// Arguments of `susp compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Figure files: png (default; 1050 px wide, 300 dpi), svg (3.5 in wide, vector) or both.
    #[arg(long, value_enum, default_value_t = super::figures::FormatArg::Png)]
    pub format: super::figures::FormatArg,
    /// Controllers, comma separated (default passive,pid,smc,stsmc,fstsmc,lqr; on the
    /// semi-active damper passive,skyhook,skyhook-on-off,groundhook,hybrid,add,sh-add,
    /// clipped-lqr). Passive, the baseline, is always run.
    #[arg(long, value_delimiter = ',', value_name = "LIST",
          value_parser = clap::builder::PossibleValuesParser::new(ControllerKind::NAMES))]
    pub controllers: Vec<String>,
    /// The actuator of the active controllers: hydraulic, ideal or semi-active (overrides
    /// `actuator.kind`).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(crate::model::ActuatorKind::NAMES))]
    pub actuator: Option<String>,
    /// Force loops, comma separated (pid, flow, backstepping): every active controller runs
    /// through each, one column (and CSV row) per controller and loop, with the gains of
    /// `[force_loop]`. Default: the configured loop alone, unnamed.
    #[arg(long = "force-loops", value_delimiter = ',', value_name = "LIST",
          value_parser = clap::builder::PossibleValuesParser::new(ForceLoopKind::NAMES))]
    pub force_loops: Vec<String>,
    /// Roads, comma separated (default bump,two-bumps,random; `profile` when `[road.profile]`
    /// is configured).
    #[arg(long, value_delimiter = ',', value_name = "LIST",
          value_parser = clap::builder::PossibleValuesParser::new(RoadKind::NAMES))]
    pub roads: Vec<String>,
    /// A gains TOML (as `susp tune` writes it) for fstsmc; the other controllers keep the
    /// `[gains]` of the config. Its `[force_loop]`, if any, is the loop every controller runs
    /// through, with its loop gains for fstsmc alone.
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
    /// Worker threads (default: all cores). The results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Monte Carlo draws of the uncertain plant parameters (Ms, Ks, Cs, Kt, sigma, beta,
    /// gamma_s; on the semi-active damper also its c_min, c_max and time constant) for a
    /// robustness sweep; 0 (default) skips it.
    #[arg(long, value_name = "N", default_value_t = 0,
          value_parser = clap::value_parser!(u64).range(0..=1_000_000))]
    pub uncertainty: u64,
    /// Relative spread of each uncertain parameter: uniform in nominal x [1 - S, 1 + S),
    /// 0 <= S <= 0.9.
    #[arg(long, value_name = "S", default_value_t = 0.2)]
    pub spread: f64,
    /// Seed of the Monte Carlo draws (the random road keeps `road.random.seed`).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub lanes: super::lanes::LanesArgs,
    #[command(flatten)]
    pub common: CommonArgs,
}

/// Runs `susp compare`.
pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let started_at = std::time::SystemTime::now();
    let overrides = Overrides {
        actuator: args.actuator.clone(),
        ..Overrides::default()
    };
    let (config, file) =
        super::load_config_with_axles(&args.common, overrides, args.gains.as_deref())?;
    let kinds = controllers_on(&args.controllers, config.actuator_kind)?;
    let loops = force_loops_of(&args.force_loops);
    if !loops.is_empty() && args.common.force_loop.is_some() {
        return Err(InputError(
            "--force-loop and --force-loops: give one (--force-loops runs every loop it lists)"
                .into(),
        )
        .into());
    }
    let entrants = Entrant::through(&kinds, &loops);
    let roads = roads_of(&args.roads);
    // Checked before any work; the draws themselves are cheap and made here, serially.
    let draws = robust::draws(args.seed, args.uncertainty as usize, args.spread)
        .map_err(|e| InputError(format!("--spread: {e}")))?;
    // on the semi-active damper its range and lag are uncertain too (their own stream)
    let draws = if config.actuator_kind == crate::model::ActuatorKind::SemiActive {
        robust::with_damper_draws(draws, args.seed, args.spread)
    } else {
        draws
    };
    if let (Some(tuned), Some(path)) = (&file.tuned_loop, &args.gains)
        && kinds.contains(&file.file_mode())
        && !loops.is_empty()
        && !loops.contains(&tuned.kind)
    {
        return Err(InputError(format!(
            "--force-loops {} does not list `{}`, the force loop the gains file `{}` was tuned through (its [force_loop] kind): add it, or compare without the file",
            args.force_loops.join(","),
            tuned.kind,
            path.display()
        ))
        .into());
    }
    let gains_of = |kind: ControllerKind| file.of_mode(kind, &config);
    // the file's mode (fstsmc, or its `controller`) runs with the file's loop gains through
    // the loop they were tuned through
    let design = config.controller_design();
    let design_of = |e: Entrant| {
        let d = e.design(&design);
        ControllerDesign {
            force_loop: file.loop_of_mode(e.kind, &d.force_loop),
            ..d
        }
    };
    if config.car.model != crate::model::car::CarModel::Quarter {
        let model = config.car.model;
        if !loops.is_empty() {
            return Err(InputError(format!(
                "--force-loops: with vehicle.model = \"{model}\" every corner runs through the configured loop (force_loop.kind, or --force-loop); one loop per comparison"
            ))
            .into());
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(args.threads.unwrap_or(0) as usize)
            .build()
            .context("cannot start the worker threads")?;
        // each axle's gains: the file's (its [rear] for the rear) for the tuned modes, the
        // configuration's ([gains], [gains.rear]) for the others
        let axles_of = |kind: ControllerKind| crate::config::car::AxleGains {
            front: gains_of(kind),
            rear: file.rear_of_mode(kind, &config),
        };
        let isa = args.lanes.isa()?;
        return pool.install(|| {
            super::car::compare_in_lanes(
                &config,
                &kinds,
                &roads,
                &axles_of,
                (args.uncertainty > 0).then_some(super::car::SweepArgs {
                    draws: args.uncertainty as usize,
                    spread: args.spread,
                    seed: args.seed,
                }),
                &args.common.out,
                args.common.json,
                isa,
            )
        });
    }
    let scenarios: Vec<RoadScenarios> = roads
        .iter()
        .map(|&r| {
            config
                .road_scenarios(r)
                .map_err(|e| InputError(e.to_string()))
        })
        .collect::<Result<_, InputError>>()?;
    let isa = args.lanes.isa()?;
    let out = &args.common.out;
    let formats = args.format.formats();
    let _out_lock = prepare_out_dir(out)?;

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0) as usize)
        .build()
        .context("cannot start the worker threads")?;
    let threads = pool.current_num_threads();
    note!(
        "comparing {} on {} ({} runs, {} thread{})",
        entrants
            .iter()
            .map(|e| e.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        roads
            .iter()
            .map(|r| r.name())
            .collect::<Vec<_>>()
            .join(", "),
        entrants.len() * roads.len(),
        threads,
        if threads == 1 { "" } else { "s" }
    );
    // Ctrl-C (or SIGTERM) starts no new run: the finished rows are written, exit 130 (143).
    let stop = super::signals::stop_on_signal();
    let runs = entrants.len() * roads.len();
    let bar = progress_bar(runs as u64, "runs", args.common.json);
    let tick = || bar.inc(1);
    let options = RunOptions {
        isa,
        stop: Some(&stop),
        done: Some(&tick),
    };
    let cells = pool.install(|| {
        comparison::compare_runs_with(&design_of, &scenarios, &entrants, &gains_of, &options)
    });
    bar.finish_and_clear();
    let interrupted = || stop.load(std::sync::atomic::Ordering::SeqCst);
    if interrupted() {
        note!(
            "interrupted: {} of {runs} runs finished; the table and figures show those",
            cells.len()
        );
    }

    let sweep = if draws.is_empty() || interrupted() {
        None
    } else {
        note!(
            "robustness: {} plants within ±{}% of nominal (seed {}), {} runs",
            draws.len(),
            100.0 * args.spread,
            args.seed,
            draws.len() * entrants.len() * roads.len()
        );
        let bar = progress_bar(
            (draws.len() * entrants.len() * roads.len()) as u64,
            "robustness runs",
            args.common.json,
        );
        let tick = || bar.inc(1);
        let options = RunOptions {
            isa,
            stop: Some(&stop),
            done: Some(&tick),
        };
        let sweep = pool.install(|| {
            comparison::sweep(
                &design_of,
                &scenarios,
                &entrants,
                &gains_of,
                &draws,
                args.spread,
                args.seed,
                &options,
            )
        });
        bar.finish_and_clear();
        if sweep.is_none() {
            note!(
                "interrupted: the robustness sweep is left out (its statistics would cover an arbitrary subset of the draws)"
            );
        }
        sweep
    };
    let limit = pool.install(|| comparison::limit_column(&config.vehicle, &config.random, &cells));
    // on the semi-active damper, the other yardstick: the best fixed damper of its range
    let fixed_damper = (config.actuator_kind == crate::model::ActuatorKind::SemiActive)
        .then(|| {
            comparison::fixed_damper_column(
                &config.vehicle,
                &config.random,
                &config.actuator.semi_active,
                &cells,
            )
        })
        .flatten();
    let comparison = Comparison {
        roads,
        entrants,
        cells,
        sweep,
        limit,
        fixed_damper,
    };

    let warnings = comparison.warnings();
    for w in &warnings {
        note!("warning: {w}");
    }
    let gains_note = args.gains.as_ref().map(|p| {
        format!(
            "{} the gains of `{}`; the other controllers the config's.",
            match file.tuned_for {
                Some(mode) => format!("{mode} uses"),
                None if config.actuator_kind == crate::model::ActuatorKind::SemiActive => {
                    "the semi-active controllers use".to_string()
                }
                None => "fstsmc uses".to_string(),
            },
            p.display()
        )
    });

    let mut written = Vec::new();
    let write = |name: &str, text: &str, written: &mut Vec<PathBuf>| -> anyhow::Result<()> {
        let path = out.join(name);
        written.push(
            atomic::write_bytes(&path, text.as_bytes())
                .map_err(|e| RunFailed(format!("cannot write `{}`: {e}", path.display())))?,
        );
        Ok(())
    };
    let markdown = report::compare_markdown(&config, &comparison, &warnings, gains_note.as_deref());
    write(
        "compare.csv",
        &report::compare_csv(&comparison),
        &mut written,
    )?;
    write("compare.md", &markdown, &mut written)?;
    if let Some(s) = &comparison.sweep {
        write("robust.csv", &report::robust_csv(&s.cells), &mut written)?;
    }
    // one set of figures per force loop (`-<loop>` in the names) when several are compared:
    // a figure compares the outer laws through one loop, the table compares the loops
    let figure_loops: Vec<Option<ForceLoopKind>> = if loops.is_empty() {
        vec![None]
    } else {
        loops.iter().copied().map(Some).collect()
    };
    for force_loop in figure_loops {
        let shown: Vec<Entrant> = comparison
            .entrants
            .iter()
            .copied()
            .filter(|e| e.force_loop.is_none() || e.force_loop == force_loop)
            .collect();
        let suffix = force_loop.map_or(String::new(), |l| format!("-{}", l.name()));
        for &road in &comparison.roads {
            written.extend(road_figure(
                out,
                road,
                &comparison.cells,
                &shown,
                &suffix,
                formats,
            )?);
        }
        written.extend(bars_figure(out, &comparison, &shown, &suffix, formats)?);
        if let Some(sweep) = &comparison.sweep {
            written.extend(robust_figure(
                out,
                &comparison.roads,
                sweep,
                &shown,
                &suffix,
                formats,
            )?);
        }
    }

    let mut provenance =
        super::provenance(&config, &file.gains, args.gains.as_deref(), started_at)?;
    if comparison.roads.contains(&RoadKind::Random) {
        provenance
            .seeds
            .push(("road.random.seed".into(), config.random.seed));
    }
    if args.uncertainty > 0 {
        provenance
            .seeds
            .push(("uncertainty.seed".into(), args.seed));
    }
    provenance.isa = Some((isa.name(), isa.width()));
    provenance.threads = threads;
    let records = super::record(out, &mut provenance, &mut written)?;

    if args.common.json {
        let mut doc = report::compare_json(
            &comparison,
            &warnings,
            args.gains.as_deref(),
            threads,
            &written,
        );
        doc["provenance"] = crate::io::manifest::json(&provenance, &records);
        for path in &written {
            note!("wrote {}", path.display());
        }
        emit(&(serde_json::to_string_pretty(&doc)? + "\n"))?;
    } else {
        let mut text = markdown;
        text.push('\n');
        for path in &written {
            text.push_str(&format!("wrote {}\n", path.display()));
        }
        emit(&text)?;
    }
    note!("done in {:.2} s", started.elapsed().as_secs_f64());

    if interrupted() {
        return Err(super::Interrupted.into());
    }
    let diverged = comparison.diverged();
    if !diverged.is_empty() {
        return Err(RunFailed(format!(
            "{} of {} runs diverged (marked as diverged in compare.csv and compare.md; every other result was written): {}",
            diverged.len(),
            comparison.cells.len(),
            diverged.join("; ")
        ))
        .into());
    }
    Ok(())
}

/// A progress bar on stderr (drawn only on a terminal, as tune's), `len` steps of `unit`.
fn progress_bar(len: u64, unit: &str, json: bool) -> indicatif::ProgressBar {
    if json || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} {unit} [{{elapsed_precise}}, eta {{eta}}]"
    )) {
        bar.set_style(style);
    }
    bar
}

/// The controllers asked for (all of them by default), passive first, each once.
fn controllers_of(names: &[String]) -> Vec<ControllerKind> {
    super::with_passive_first(names, &ControllerKind::ALL)
}

/// The controllers asked for on the actuator `kind` (by default every mode that runs on it),
/// passive first; a mode that cannot drive it is an input error naming it.
fn controllers_on(
    names: &[String],
    kind: crate::model::ActuatorKind,
) -> Result<Vec<ControllerKind>, InputError> {
    if kind == crate::model::ActuatorKind::SemiActive {
        let kinds = super::with_passive_first(names, &ControllerKind::SEMI_ACTIVE);
        check_actuator(&kinds, kind)?;
        return Ok(kinds);
    }
    let kinds = controllers_of(names);
    check_actuator(&kinds, kind)?;
    Ok(kinds)
}

/// An input error for the first of `kinds` that cannot drive the actuator `kind`.
pub(super) fn check_actuator(
    kinds: &[ControllerKind],
    kind: crate::model::ActuatorKind,
) -> Result<(), InputError> {
    match kinds.iter().find(|k| !k.runs_on(kind)) {
        Some(&bad) => Err(InputError(
            crate::config::mismatched_controller("--controllers", bad, kind).to_string(),
        )),
        None => Ok(()),
    }
}

/// The force loops asked for, each once, in the user's order (none: the configured loop).
fn force_loops_of(names: &[String]) -> Vec<ForceLoopKind> {
    let mut loops = Vec::new();
    for l in names.iter().filter_map(|n| ForceLoopKind::from_name(n)) {
        if !loops.contains(&l) {
            loops.push(l);
        }
    }
    loops
}

/// The roads asked for, each once, in the user's order.
fn roads_of(names: &[String]) -> Vec<RoadKind> {
    if names.is_empty() {
        return RoadKind::ALL.to_vec();
    }
    let mut roads = Vec::new();
    for r in names.iter().filter_map(|n| RoadKind::from_name(n)) {
        if !roads.contains(&r) {
            roads.push(r);
        }
    }
    roads
}

/// `compare-<road><suffix>.png`: the runs of the `entrants` on `road`, overlaid.
fn road_figure(
    out: &Path,
    road: RoadKind,
    cells: &[Cell],
    entrants: &[Entrant],
    suffix: &str,
    formats: &[Format],
) -> anyhow::Result<Vec<PathBuf>> {
    let shown: Vec<&Cell> = cells
        .iter()
        .filter(|c| c.road == road && entrants.contains(&c.entrant))
        .collect();
    let labels: Vec<String> = shown
        .iter()
        .map(|c| match &c.outcome {
            Ok(_) => c.entrant.to_string(),
            Err(d) => format!("{} (diverged at {:.3} s)", c.entrant, d.t_s),
        })
        .collect();
    let runs: Vec<RunTrace> = shown
        .iter()
        .zip(&labels)
        .map(|(c, label)| RunTrace {
            controller: c.entrant.kind,
            label,
            trace: &c.trace,
        })
        .collect();
    let path = out.join(format!("compare-{road}{suffix}.png"));
    // the force of four controllers in one panel is unreadable: simulate draws it per controller
    let figure = runs_figure(&runs, ForcePanels::Omitted).map_err(|e| RunFailed(e.to_string()))?;
    super::figures::save_as(&path, &figure, formats)
}

/// `compare-robust<suffix>.png`: per entrant the median and 5-95 % interval of each main
/// metric over the sampled plants, one panel per road and metric (diverged draws left out;
/// the table's `finite` column says how many).
fn robust_figure(
    out: &Path,
    roads: &[RoadKind],
    sweep: &comparison::Sweep,
    entrants: &[Entrant],
    suffix: &str,
    formats: &[Format],
) -> anyhow::Result<Vec<PathBuf>> {
    let unit_of = |key: &str| match crate::metrics::info(key).map(|i| i.unit) {
        Some("m") => Unit::Millimetre,
        Some("m/s^2") => Unit::MetrePerSecond2,
        _ => Unit::Dimensionless,
    };
    let mut metrics = Vec::new();
    let mut keys = Vec::new();
    for &road in roads {
        for (key, label) in MAIN_METRICS {
            metrics.push(Axis::new(format!("{label}, {road}"), unit_of(key)));
            keys.push((road, key));
        }
    }
    let mut shown: Vec<Entrant> = Vec::new();
    for (e, _) in &sweep.cells {
        if entrants.contains(e) && !shown.contains(e) {
            shown.push(*e);
        }
    }
    let rows = shown
        .iter()
        .map(|&entrant| {
            let spreads = keys
                .iter()
                .map(|&(road, key)| {
                    let (_, cell) = sweep
                        .cells
                        .iter()
                        .find(|(e, c)| c.road == road && *e == entrant)?;
                    let samples: Vec<f64> = cell
                        .runs
                        .iter()
                        .flatten()
                        .filter_map(|m| m.get(key))
                        .collect();
                    Spread::from_samples(&samples)
                })
                .collect();
            (entrant.kind, spreads)
        })
        .collect();
    let figure = Robustness { metrics, rows };
    super::figures::save_as(
        &out.join(format!("compare-robust{suffix}.png")),
        &figure,
        formats,
    )
}

/// `compare-bars<suffix>.png`: the main metrics of the active `entrants` in % of passive.
fn bars_figure(
    out: &Path,
    comparison: &Comparison,
    entrants: &[Entrant],
    suffix: &str,
    formats: &[Format],
) -> anyhow::Result<Vec<PathBuf>> {
    let roads = &comparison.roads;
    let active: Vec<Entrant> = entrants
        .iter()
        .copied()
        .filter(|e| e.kind.is_active())
        .collect();
    let panels: Vec<BarPanel> = roads
        .iter()
        .map(|&road| {
            let passive = comparison.passive(road);
            let values = MAIN_METRICS
                .iter()
                .map(|(key, _)| {
                    active
                        .iter()
                        .map(|&e| {
                            let m = comparison.cell(road, e)?.outcome.as_ref().ok()?;
                            let base = passive?.get(key)?;
                            let value = m.get(key)?;
                            (base > 0.0).then(|| 100.0 * value / base)
                        })
                        .collect()
                })
                .collect();
            BarPanel {
                caption: format!("{road} road"),
                values,
            }
        })
        .collect();
    let figure = PercentBars {
        groups: MAIN_METRICS.iter().map(|m| m.1.to_string()).collect(),
        series: active.iter().map(|e| e.kind).collect(),
        panels,
        x_title: crate::io::figure::bars::PERCENT_OF_PASSIVE.into(),
    };
    super::figures::save_as(
        &out.join(format!("compare-bars{suffix}.png")),
        &figure,
        formats,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passive_comes_first_and_names_once() {
        let kinds = controllers_of(&["fstsmc".into(), "smc".into(), "fstsmc".into()]);
        assert_eq!(
            kinds,
            [
                ControllerKind::Passive,
                ControllerKind::Fstsmc,
                ControllerKind::Smc
            ]
        );
        assert_eq!(controllers_of(&[]).len(), ControllerKind::ALL.len());
        assert_eq!(
            roads_of(&["random".into(), "random".into()]),
            [RoadKind::Random]
        );
    }
}
