//! The command line: one module per subcommand; this one parses, dispatches and maps errors to
//! exit codes (0 ok, 1 a run that failed, 2 bad usage or input, 130 interrupted).

pub mod car;
pub mod compare;
pub mod figures;
pub mod fmu;
pub mod lanes;
pub mod limit;
pub mod limit_car;
pub mod output;
pub mod overrides;
pub mod report;
pub mod rerun;
pub mod response;
pub mod response_car;
pub mod signals;
pub mod simulate;
pub mod tune;
pub mod warnings;

pub use overrides::{Overrides, SeedKey};

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};

use output::note;

use crate::config::{self, Config, ConfigError, TunedLoop};
use crate::control::force_loop::ForceLoopGains;
use crate::control::{ControllerKind, Gains};

/// Quarter-car active suspension: simulate the paper's FSTSMC and the controllers it is
/// compared with on its road cases, and tune the gains with a parallel Artificial Bee Colony.
#[derive(Debug, Parser)]
#[command(name = "susp", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a controller and the passive baseline on one road; write CSVs, a figure and metrics.
    Simulate(simulate::SimulateArgs),
    /// Tune the FSTSMC gains (and a model force loop's) with the Artificial Bee Colony.
    Tune(tune::TuneArgs),
    /// Run every controller on every road against passive; write a comparison table and figures.
    Compare(compare::CompareArgs),
    /// The H2 limit on the random road: passive, the LQR front, the least RMS acceleration.
    Limit(limit::LimitArgs),
    /// Write every figure of the paper (Figs 3-18), passive against fstsmc, as SVG and/or PNG.
    Figures(figures::FiguresArgs),
    /// Frequency response of each controller by a stepped-sine dwell; write a CSV and a Bode figure.
    Response(response::ResponseArgs),
    /// Run the command recorded in DIR/manifest.toml again into --out; say file by file whether the bits match.
    Rerun(rerun::RerunArgs),
    /// Write an FMI 2.0 co-simulation FMU of a controller, of the plant, or of both in one.
    Fmu(fmu::FmuArgs),
    /// Write DIR/report.html: one self-contained page of the folder's tables, figures, provenance and configuration.
    Report(report::ReportArgs),
}

/// Options every subcommand shares.
#[derive(Debug, Args, Clone)]
pub struct CommonArgs {
    /// A TOML configuration (default: the paper's parameters, built in).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Folder for the output files (created if needed).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Print the result as one JSON document on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Integration step dt [s] (overrides `sim.dt`).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Controller sample period Ts [s], a whole multiple of dt (overrides `sim.ts`; default 1e-4).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub ts: Option<f64>,
    /// Length of each run [s] (overrides `sim.duration`; default per road: 3, 5, 10).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// The force loop of the active controllers: pid (the paper's), flow or backstepping
    /// (overrides `force_loop.kind`; default pid).
    #[arg(long, value_name = "LOOP", value_parser = ["pid", "flow", "backstepping"])]
    pub force_loop: Option<String>,
}

/// Bad usage or bad input: exit code 2, nothing written.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// A run that failed (divergence, a file that could not be written mid-run): exit code 1.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct RunFailed(pub String);

/// The user pressed Ctrl-C (SIGINT) or sent SIGTERM; the best result so far was written. Exit
/// code 130 or 143 ([`signals::interrupted_exit_code`]).
#[derive(Debug, thiserror::Error)]
#[error("interrupted")]
pub struct Interrupted;

/// Parses the command line, runs it, and returns the exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // clap prints help and version to stdout with exit 0, and usage errors with exit 2.
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let result = match cli.command {
        Command::Simulate(args) => simulate::run(&args),
        Command::Tune(args) => tune::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Limit(args) => limit::run(&args),
        Command::Figures(args) => figures::run(&args),
        Command::Response(args) => response::run(&args),
        Command::Rerun(args) => rerun::run(&args),
        Command::Report(args) => report::run(&args),
        Command::Fmu(args) => fmu::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => exit_code(&e),
    }
}

fn exit_code(e: &anyhow::Error) -> ExitCode {
    if is_broken_pipe(e) {
        // The reader went away (`susp ... | head`): not our failure.
        return ExitCode::SUCCESS;
    }
    if e.downcast_ref::<Interrupted>().is_some() {
        note!("susp: interrupted; the best result so far was written");
        return ExitCode::from(signals::interrupted_exit_code());
    }
    note!("error: {}", message(e));
    let input =
        e.downcast_ref::<InputError>().is_some() || e.downcast_ref::<ConfigError>().is_some();
    ExitCode::from(if input { 2 } else { 1 })
}

/// The error and its causes, `: `-joined, leaving out a cause the text already contains
/// (errors that print their source in their own message, as `ConfigError::Read`).
fn message(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
        }
    }
    text
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

impl CommonArgs {
    /// Writes the flags every subcommand takes (`--dt`, `--ts`, `--duration`, `--force-loop`)
    /// into `overrides`, so no subcommand can forget one.
    pub fn apply_to(&self, overrides: &mut Overrides) {
        overrides.dt_s = self.dt;
        overrides.ts_s = self.ts;
        overrides.duration_s = self.duration;
        overrides.force_loop = self.force_loop.clone();
    }
}

/// Loads the configuration and the gains: `--gains` replaces `[gains]`, and the file's
/// `[force_loop]` (the loop it was tuned through, see [`load_config_with_axles`]) the
/// configured loop's kind and the keys it gives, for every mode.
pub fn load_config(
    common: &CommonArgs,
    overrides: Overrides,
    gains_file: Option<&std::path::Path>,
) -> anyhow::Result<(Config, Gains)> {
    let (mut config, run) = load_config_with_axles(common, overrides, gains_file)?;
    if let Some(tuned) = &run.tuned_loop {
        config.force_loop = tuned.apply_to(&config.force_loop);
    }
    // the rear axle's gains of the gains returned: the file's `[rear]` replaces `[gains.rear]`
    config.car.rear_gains = run.rear;
    Ok((config, run.gains))
}

/// What the modes of a run beside each other (`compare`, `response`, `limit`) take from the
/// gains file (`--gains`), or from the configuration without one.
#[derive(Debug, Clone)]
pub struct RunGains {
    /// The file's gains; without a file the configuration's `[gains]`.
    pub gains: Gains,
    /// The file's `[force_loop]`: the loop gains it was tuned through, not applied.
    pub tuned_loop: Option<TunedLoop>,
    /// The rear axle's gains: the file's `[rear]` (a car tuned per axle), or without a file
    /// the configuration's `[gains.rear]`; `None` when the rear runs with the front's.
    pub rear: Option<Gains>,
    /// The mode the file was tuned for (its `controller`; `None` without one, or without a
    /// file).
    pub tuned_for: Option<ControllerKind>,
}

impl RunGains {
    /// The gains of mode `kind` beside the others ([`Gains::of_mode`]): the file's for the mode
    /// it was tuned for, `config`'s `[gains]` for the others.
    pub fn of_mode(&self, kind: ControllerKind, config: &Config) -> Gains {
        Gains::of_mode(kind, self.tuned_for, &self.gains, &config.gains)
    }

    /// The rear axle's gains of mode `kind`: as [`Self::of_mode`], from the file's `[rear]`
    /// and the configuration's `[gains.rear]` (each the front's when absent).
    pub fn rear_of_mode(&self, kind: ControllerKind, config: &Config) -> Gains {
        Gains::of_mode(
            kind,
            self.tuned_for,
            &self.rear.unwrap_or(self.gains),
            &config.car.rear_gains.unwrap_or(config.gains),
        )
    }

    /// The force loop of mode `kind`: `configured` with the file's loop gains for the mode it
    /// was tuned for ([`TunedLoop::for_mode`]), `configured` itself for the others.
    pub fn loop_of_mode(
        &self,
        kind: ControllerKind,
        configured: &ForceLoopGains,
    ) -> ForceLoopGains {
        self.tuned_loop.as_ref().map_or(*configured, |t| {
            t.for_mode(kind, self.tuned_for, configured)
        })
    }

    /// The mode whose gains the file holds: its `controller`, fstsmc without one.
    pub fn file_mode(&self) -> ControllerKind {
        self.tuned_for.unwrap_or(ControllerKind::Fstsmc)
    }
}

/// Loads the configuration and what its modes take from the gains file ([`RunGains`]). A
/// file tuned through a loop runs through it: the configuration takes the file's loop kind,
/// and one that names another loop (`force_loop.kind` or `--force-loop`) is bad input naming
/// both ([`Config::check_tuned_loop`]). The file's loop gains are returned, not applied, for a
/// caller that gives them to the file's mode alone ([`RunGains::loop_of_mode`]). A `[rear]`
/// table on the quarter car is bad input.
pub fn load_config_with_axles(
    common: &CommonArgs,
    mut overrides: Overrides,
    gains_file: Option<&std::path::Path>,
) -> anyhow::Result<(Config, RunGains)> {
    common.apply_to(&mut overrides);
    let config = config::load(common.config.as_deref(), &overrides.edits());
    if let Ok(config) = &config {
        for w in config.profile.iter().flat_map(|p| &p.warnings) {
            note!("warning: {w}");
        }
    }
    let file_gains = gains_file.map(config::load_gains_file);
    match (config, file_gains) {
        (Ok(config), None) => {
            let run = RunGains {
                gains: config.gains,
                tuned_loop: None,
                rear: config.car.rear_gains,
                tuned_for: None,
            };
            Ok((config, run))
        }
        (Ok(mut config), Some(Ok(file))) => {
            if let (Some(tuned), Some(path)) = (&file.force_loop, gains_file) {
                config.check_tuned_loop(tuned, path)?;
                config.force_loop.kind = tuned.kind;
            }
            if file.rear.is_some() && config.car.model == crate::model::car::CarModel::Quarter {
                return Err(InputError(format!(
                    "the gains file `{}` has a [rear] table, the rear axle's gains of a half or full car tuned per axle; with vehicle.model = \"quarter\" there is no rear axle (use a half or full car, or a file without [rear])",
                    gains_file.map_or(String::new(), |p| p.display().to_string())
                ))
                .into());
            }
            let run = RunGains {
                gains: file.gains,
                tuned_loop: file.force_loop,
                rear: file.rear,
                tuned_for: file.tuned_for,
            };
            Ok((config, run))
        }
        (Err(e), None) | (Ok(_), Some(Err(e))) | (Err(e), Some(Ok(_))) => Err(e.into()),
        // Both wrong: one run tells everything to fix.
        (Err(config), Some(Err(gains))) => {
            Err(anyhow::Error::new(InputError(format!("{config}\n{gains}"))))
        }
    }
}

/// The controllers named (`default` when none is), passive (the baseline) first, each once, in
/// the user's order; the names were checked by clap.
pub fn with_passive_first(
    names: &[String],
    default: &[crate::control::ControllerKind],
) -> Vec<crate::control::ControllerKind> {
    use crate::control::ControllerKind;
    let asked: Vec<ControllerKind> = if names.is_empty() {
        default.to_vec()
    } else {
        names
            .iter()
            .filter_map(|n| ControllerKind::from_name(n))
            .collect()
    };
    let mut kinds = vec![ControllerKind::Passive];
    for k in asked {
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    kinds
}

/// Checks that the output folder can be written, before any work starts, locks it for this
/// run (a second run into it fails with exit 2, see `crate::files::lock`), and removes the temp
/// files that killed runs left there. Keep the returned lock alive until the run ends.
/// Refuses a half or full car (`vehicle.model`) in a command that runs the quarter car only,
/// which would otherwise run it silently.
pub fn quarter_car_only(config: &crate::config::Config, command: &str) -> Result<(), InputError> {
    let model = config.car.model;
    if model == crate::model::car::CarModel::Quarter {
        return Ok(());
    }
    Err(InputError(format!(
        "`vehicle.model` = \"{model}\": `susp {command}` runs the quarter car only so far; the half and full car run in `susp simulate` and `susp compare` (docs/models.md)"
    )))
}

pub fn prepare_out_dir(dir: &std::path::Path) -> anyhow::Result<crate::files::lock::DirLock> {
    crate::files::atomic::ensure_writable_dir(dir).map_err(|e| {
        anyhow::Error::new(InputError(format!(
            "the output folder `{}` cannot be created or written: {e}",
            dir.display()
        )))
    })?;
    let lock = crate::files::lock::lock_dir(dir)
        .map_err(|e| anyhow::Error::new(InputError(e.to_string())))?;
    for stale in crate::files::atomic::remove_stale_temp_files(dir) {
        note!(
            "removed `{}`, left unfinished by a run that was killed",
            stale.display()
        );
    }
    Ok(lock)
}

/// The record of a run that started at `started`: its configuration, the gains its controllers
/// ran with and the text of the `--gains` file, if one was given (read again here: the file was
/// read moments ago, so an error now is a failed run).
pub fn provenance(
    config: &crate::config::Config,
    gains: &crate::control::Gains,
    gains_file: Option<&Path>,
    started: std::time::SystemTime,
) -> anyhow::Result<crate::io::manifest::Provenance> {
    let mut p = crate::io::manifest::Provenance::new(config, gains, started);
    if let Some(path) = gains_file {
        p.gains_file = Some(
            crate::files::read::read_text_capped(path)
                .map_err(|e| RunFailed(format!("cannot read `{}` again: {e}", path.display())))?,
        );
    }
    Ok(p)
}

/// Writes `out/manifest.toml` for the files of `written` (the record of where they came from,
/// see [`crate::io::manifest`]) and adds it to `written`; returns the files' records for the
/// JSON output's `"provenance"`. The wall time is taken now.
pub fn record(
    out: &Path,
    provenance: &mut crate::io::manifest::Provenance,
    written: &mut Vec<PathBuf>,
) -> anyhow::Result<Vec<crate::io::manifest::FileRecord>> {
    provenance.wall = provenance.started.elapsed().unwrap_or_default();
    let (path, records) =
        crate::io::manifest::write(out, provenance, written).with_context(|| {
            format!(
                "cannot write `{}`",
                out.join(crate::io::manifest::FILE_NAME).display()
            )
        })?;
    written.push(path);
    Ok(records)
}
