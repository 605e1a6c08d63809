//! The comparison of `susp compare`: every controller on every road against the passive
//! suspension, in parallel, and optionally the Monte Carlo sweep of [`crate::robust`]. This is
//! the computation only; [`crate::io::report::compare`] renders it and the command writes it.
//!
//! A run that diverges does not stop the comparison: its cell holds the divergence. In the
//! robustness sweep a divergence is a result (it lowers the fraction of finite runs).

use rayon::prelude::*;

use crate::analysis::{AnalysisError, H2Problem, LimitDistance, distance_to_limit, measured_rms};
use crate::control::{AnyController, ControllerDesign, ControllerKind, Gains};
use crate::metrics::{self, Metrics};
use crate::model::Vehicle;
use crate::road::{RandomRoadParams, RoadKind};
use crate::robust::{Draw, RoadScenarios, RobustCell, RunOptions, robustness};
use crate::sim::Divergence;
use crate::sim::trace::Trace;

/// Points kept per run for the figures (the trace is decimated to about this many).
pub const TRACE_POINTS: usize = 3000;

/// One run of the main comparison.
pub struct Cell {
    /// Road.
    pub road: RoadKind,
    /// Controller.
    pub kind: ControllerKind,
    /// Its metrics, or where it diverged.
    pub outcome: Result<Metrics, Divergence>,
    /// What the figure shows (up to the divergence, if any).
    pub trace: Trace,
}

/// The Monte Carlo sweep and what it was run with.
pub struct Sweep {
    /// Number of plant draws.
    pub draws: usize,
    /// Relative spread of each uncertain parameter.
    pub spread: f64,
    /// Seed of the draws.
    pub seed: u64,
    /// One cell per road and controller, road-major.
    pub cells: Vec<RobustCell>,
}

/// A whole comparison.
pub struct Comparison {
    /// The roads, in the user's order.
    pub roads: Vec<RoadKind>,
    /// The controllers, passive first.
    pub kinds: Vec<ControllerKind>,
    /// One cell per road and controller, road-major.
    pub cells: Vec<Cell>,
    /// The robustness sweep, if one was asked for.
    pub sweep: Option<Sweep>,
    /// The distance of each controller to the H2 limit on the random road ([`limit_column`]);
    /// `None` when the random road was not run.
    pub limit: Option<LimitColumn>,
}

/// One controller's distance to the H2 limit at its own measured RMS tyre load and deflection
/// (definition: [`crate::analysis::distance`]), or why there is none (the bounds are
/// infeasible for every controller).
#[derive(Debug, Clone)]
pub struct LimitRow {
    /// The controller.
    pub kind: ControllerKind,
    /// Its distance.
    pub distance: Result<LimitDistance, AnalysisError>,
}

/// The limit rows of the random road, or why the limit is not computed (road PSD exponent
/// w != 2).
pub type LimitColumn = Result<Vec<LimitRow>, AnalysisError>;

/// The H2 limit column: for every controller that finished on the random road, the least RMS
/// acceleration at its measured RMS tyre load and deflection against its measured RMS
/// acceleration, for the nominal `vehicle` and the `random` road; in parallel on the current rayon
/// pool. `None` without a random-road cell.
pub fn limit_column(
    vehicle: &Vehicle,
    random: &RandomRoadParams,
    cells: &[Cell],
) -> Option<LimitColumn> {
    let finished: Vec<(ControllerKind, &Metrics)> = cells
        .iter()
        .filter(|c| c.road == RoadKind::Random)
        .filter_map(|c| Some((c.kind, c.outcome.as_ref().ok()?)))
        .collect();
    if !cells.iter().any(|c| c.road == RoadKind::Random) {
        return None;
    }
    let problem = match H2Problem::new(vehicle, random) {
        Ok(p) => p,
        Err(e) => return Some(Err(e)),
    };
    Some(Ok(finished
        .par_iter()
        .map(|&(kind, m)| LimitRow {
            kind,
            distance: distance_to_limit(&problem, &measured_rms(m)),
        })
        .collect()))
}

/// Every controller of `kinds` on every road (road-major), in parallel on the current rayon
/// pool, one at a time through the scalar run loop (with the trace the figures draw);
/// `gains_of` gives each controller its gains. No new run starts once `options.stop` is set;
/// `options.done` is called after each finished run. The cells returned are the finished
/// runs, in order: a stopped comparison lacks the others.
pub fn compare_runs(
    design: &ControllerDesign,
    roads: &[RoadScenarios],
    kinds: &[ControllerKind],
    gains_of: &(dyn Fn(ControllerKind) -> Gains + Sync),
    options: &RunOptions<'_>,
) -> Vec<Cell> {
    let tasks: Vec<(usize, ControllerKind)> = (0..roads.len())
        .flat_map(|r| kinds.iter().map(move |&k| (r, k)))
        .collect();
    let cells: Vec<Option<Cell>> = tasks
        .par_iter()
        .map(|&(r, kind)| {
            if options.stopped() {
                return None;
            }
            let scenario = roads[r].for_controller(kind);
            let mut trace = Trace::new(scenario.timing.steps(), TRACE_POINTS);
            let mut controller = AnyController::new(kind, &gains_of(kind), design);
            let outcome = crate::scenario::run(scenario, &mut controller, &mut trace);
            options.tick();
            Some(Cell {
                road: roads[r].road,
                kind,
                outcome,
                trace: trace.finish(),
            })
        })
        .collect();
    cells.into_iter().flatten().collect()
}

/// The Monte Carlo sweep of every controller on every road over `draws` ([`robustness`] with
/// `options`); `None` when `options.stop` stopped it.
pub fn sweep(
    design: &ControllerDesign,
    roads: &[RoadScenarios],
    controllers: &[(ControllerKind, Gains)],
    draws: &[Draw],
    spread: f64,
    seed: u64,
    options: &RunOptions<'_>,
) -> Option<Sweep> {
    Some(Sweep {
        draws: draws.len(),
        spread,
        seed,
        cells: robustness(design, roads, controllers, draws, options)?,
    })
}

impl Comparison {
    /// The cell of a road and controller.
    pub fn cell(&self, road: RoadKind, kind: ControllerKind) -> Option<&Cell> {
        self.cells.iter().find(|c| c.road == road && c.kind == kind)
    }

    /// The limit row of a controller on the random road, if there is one.
    pub fn limit_row(&self, kind: ControllerKind) -> Option<&LimitRow> {
        self.limit
            .as_ref()?
            .as_ref()
            .ok()?
            .iter()
            .find(|r| r.kind == kind)
    }

    /// The passive metrics of a road, if that run finished.
    pub fn passive(&self, road: RoadKind) -> Option<&Metrics> {
        self.cell(road, ControllerKind::Passive)
            .and_then(|c| c.outcome.as_ref().ok())
    }

    /// One line per run that diverged: which controller, which road, where and how.
    pub fn diverged(&self) -> Vec<String> {
        self.cells
            .iter()
            .filter_map(|c| {
                let d = c.outcome.as_ref().err()?;
                Some(format!("{} on the {} road: {d}", c.kind, c.road))
            })
            .collect()
    }

    /// What a reader of the finished runs' numbers should know ([`metrics::warnings`]).
    pub fn warnings(&self) -> Vec<String> {
        self.cells
            .iter()
            .filter_map(|c| Some((c, c.outcome.as_ref().ok()?)))
            .flat_map(|(c, m)| metrics::warnings(&format!("{} on the {} road", c.kind, c.road), m))
            .collect()
    }
}
