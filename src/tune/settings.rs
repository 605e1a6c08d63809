//! What `susp tune` optimizes and how: the cost's terms, weights and normalization, the search
//! box of the eight FSTSMC gains and of the model force loops' gains, the roads, and the ABC's
//! own settings. The configuration reads
//! `[tune]` into [`TuneSettings`]; every default is the `Default` here.

use crate::metrics::MetricInfo;
use crate::model::SemiActiveDamper;
use crate::road::RoadKind;
use crate::tune::abc::AbcSettings;
use crate::tune::decision::{LOOP_GAINS, SEMI_ACTIVE_GAINS, SemiActiveGain};
use crate::tune::optimizer::Optimizer;
use crate::tune::space::{Param, Scale};

/// How the tuning cost's terms are scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Normalize {
    /// Each term divided by the same term of the passive run on the same road.
    Passive,
    /// The paper's raw sum.
    None,
}

/// Weights of the tuning cost's terms (SPEC section 6). The first three are the paper's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostWeights {
    /// Weight of J1 = mean(xs^2) (default 1).
    pub body_disp: f64,
    /// Weight of J2 = mean(vs^2) (default 1).
    pub body_vel: f64,
    /// Weight of J3 = mean((xs - xu)^2) (default 1).
    pub susp_defl: f64,
    /// Weight of mean((dvs/dt)^2) (default 0).
    pub body_accel: f64,
    /// Weight of mean((xu - xr)^2) (default 0).
    pub tire_defl: f64,
    /// Weight of mean(u^2) (default 0).
    pub valve: f64,
}

impl Default for CostWeights {
    fn default() -> Self {
        Self {
            body_disp: 1.0,
            body_vel: 1.0,
            susp_defl: 1.0,
            body_accel: 0.0,
            tire_defl: 0.0,
            valve: 0.0,
        }
    }
}

impl CostWeights {
    /// The weights in the order of [`crate::tune::cost::TERM_NAMES`].
    pub fn as_array(&self) -> [f64; 6] {
        [
            self.body_disp,
            self.body_vel,
            self.susp_defl,
            self.body_accel,
            self.tire_defl,
            self.valve,
        ]
    }
}

/// The paper's search box for `[c, gamma, mu, K1, K2, Kp, Ki, Kd]`.
pub const PAPER_BOUNDS: [(f64, f64); 8] = [
    (1.0, 10.0),
    (0.001, 0.1),
    (1.0, 10.0),
    (40.0, 70.0),
    (1e-4, 1e-3),
    (-1.0, 500.0),
    (-1.0, 500.0),
    (-1.0, 500.0),
];

/// Settings of `susp tune`.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneSettings {
    /// Colony size, cycles, limit and seed of the ABC (defaults: 100, 20, food sources x
    /// dimension, 1); the seed is every optimizer's.
    pub abc: AbcSettings,
    /// `tune.optimizer`: the ABC (default), DE or CMA-ES.
    pub optimizer: Optimizer,
    /// `tune.evaluations` / `--evaluations`: the budget that ends any optimizer, >= 1;
    /// `None` (default): the ABC runs its cycles, DE and CMA-ES as many evaluations as the
    /// ABC's bees ([`crate::tune::optimizer::SearchSettings::default_evaluations`]).
    pub evaluations: Option<usize>,
    /// `tune.population`: DE's population or CMA-ES's first `lambda`; `None` (default): 5 x
    /// dimension for DE, `4 + floor(3 ln n)` for CMA-ES. Not read by the ABC (`tune.colony`).
    pub population: Option<usize>,
    /// Scaling of the cost terms (default passive).
    pub normalize: Normalize,
    /// Cost weights.
    pub weights: CostWeights,
    /// Search box per gain, in the order of [`crate::control::gains::TUNED_NAMES`] (default [`PAPER_BOUNDS`]).
    pub bounds: [(f64, f64); 8],
    /// Search box and scale of each model force-loop gain, in the order of
    /// [`LOOP_GAINS`] (`k_f`, `k_v`, `k_c`; default their `bounds`), searched when the FSTSMC
    /// runs through a loop that reads it ([`crate::tune::decision::DecisionVector`]).
    pub loop_bounds: [Param; 3],
    /// `[tune.bounds]` boxes of the semi-active laws' gains and lqr's weights, in the order of
    /// [`SEMI_ACTIVE_GAINS`] (`sky_c`, `gnd_c`, `hybrid_alpha`, `sh_add_alpha`,
    /// `lqr_rho_tyre`, `lqr_rho_defl`); `None` (default): the gain's own box, which for
    /// `sky_c` and `gnd_c` follows the damper ([`TuneSettings::law_bound`]).
    pub law_bounds: [Option<Param>; 6],
    /// Roads the cost sums over (default: the configured road).
    pub roads: Vec<RoadKind>,
    /// Objectives on metrics, constraints, scales, robust draws and the Pareto front (default:
    /// none of them, the paper's cost).
    pub design: DesignSettings,
    /// `tune.corners`: on the half and full car, one set of gains for every corner (default)
    /// or one per axle ([`crate::tune::car::CornerGains`]); the quarter car has one corner.
    pub corners: crate::tune::car::CornerGains,
}

/// How the per-draw results of a robust evaluation are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Aggregate {
    /// The mean over the nominal plant and the draws (default).
    #[default]
    Mean,
    /// The largest (worst) value over the nominal plant and the draws.
    Worst,
}

/// Robust tuning (`tune.robust`): each candidate runs on the nominal plant and on `draws`
/// perturbed plants drawn by [`crate::robust::draws`]`(seed, draws, spread)`, the same draws
/// for every candidate and cycle (common random numbers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustSettings {
    /// Perturbed plants besides the nominal one, >= 0 (default 0: the nominal plant only).
    pub draws: usize,
    /// Relative spread of each uncertain parameter, in `[0, robust::MAX_SPREAD]` (default 0.2).
    pub spread: f64,
    /// How objectives and violations combine over the plants (default mean).
    pub aggregate: Aggregate,
    /// Seed of the draws (default 1, the default of `compare --uncertainty`'s `--seed`).
    pub seed: u64,
}

impl Default for RobustSettings {
    fn default() -> Self {
        Self {
            draws: 0,
            spread: 0.2,
            aggregate: Aggregate::Mean,
            seed: 1,
        }
    }
}

/// The design-tool settings of `susp tune`: what is minimized and under which
/// constraints. Empty lists mean the paper's cost, unconstrained.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DesignSettings {
    /// `[tune.objective]`: metrics and their weights (> 0), in the order of
    /// [`crate::metrics::METRICS`]; empty means the paper's `[tune.weights]` cost.
    pub objective: Vec<(&'static MetricInfo, f64)>,
    /// `[tune.constraints]`: metrics and their upper bounds in the metric's unit, in the order
    /// of [`crate::metrics::METRICS`].
    pub constraints: Vec<(&'static MetricInfo, f64)>,
    /// Search scale of each tuned gain, in the order of
    /// [`crate::control::gains::TUNED_NAMES`] (default linear).
    pub scales: [Scale; 8],
    /// Robust draws (default none).
    pub robust: RobustSettings,
    /// `tune.modification_rate`: each gain changes with this probability in a neighbour (Karaboga &
    /// Akay 2011's MR), in `(0, 1]`; `None` (default) the basic ABC's one gain.
    pub modification_rate: Option<f64>,
    /// `[tune.pareto] objectives`: 2 or 3 metrics for the multi-objective search (empty: a
    /// single-objective tune).
    pub pareto: Vec<&'static MetricInfo>,
    /// `[tune.pareto] archive`: largest archive size, >= 2 (default 100).
    pub archive_size: usize,
    /// `[tune.pareto] optimizer`: the front optimizer (default the multi-objective ABC).
    pub pareto_optimizer: crate::tune::front::FrontOptimizer,
}

/// The ABC's defaults for a design problem (a single-objective tune with `[tune.objective]` or
/// `[tune.constraints]`), where the configuration does not set them: the paper's ABC (colony
/// 100, one gain per neighbour) is for its cost on its box; on this project's design problems
/// a smaller colony whose neighbours change most gains measured better. On three problems
/// (a_w on the bump at Ts = 1 ms and on the random road, each within the rattle space without
/// lift-off, and `configs/design-1khz.toml` on its nominal plant; eight log-scaled gains, 1050
/// evaluations, seeds 1-5) the median normalized cost was 0.149, 0.767 and 2.94 with the
/// paper's settings, 0.123, 0.784 and 2.93 with `modification_rate = 0.8` alone, and 0.078,
/// 0.763 and 2.84 with it and `colony = 40`. A limit of 20 instead of the default
/// `sources x dimension` changed the medians by less than the spread of the seeds (docs/tuning.md).
/// `cycles = 50` keeps the default budget of evaluations about the paper's (2020 instead of 2050).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignAbc {
    /// `tune.colony`.
    pub colony_size: usize,
    /// `tune.cycles`.
    pub cycles: usize,
    /// `tune.modification_rate` (Karaboga & Akay 2011's MR).
    pub modification_rate: f64,
}

/// See [`DesignAbc`].
pub const DESIGN_ABC: DesignAbc = DesignAbc {
    colony_size: 40,
    cycles: 50,
    modification_rate: 0.8,
};

impl DesignSettings {
    /// Whether `[tune.objective]` or `[tune.constraints]` is given, i.e. the tune is a design
    /// problem rather than the paper's cost (for [`DESIGN_ABC`]).
    pub fn is_design_problem(&self) -> bool {
        !self.objective.is_empty() || !self.constraints.is_empty()
    }

    /// Whether every setting is the default, i.e. `susp tune` minimizes the paper's cost
    /// exactly as before the design settings existed.
    pub fn is_paper(&self) -> bool {
        *self
            == Self {
                archive_size: self.archive_size,
                ..Self::default()
            }
    }
}

impl TuneSettings {
    /// The defaults for tuning on `road`.
    pub fn for_road(road: RoadKind) -> Self {
        Self {
            abc: AbcSettings::default(),
            optimizer: Optimizer::Abc,
            evaluations: None,
            population: None,
            normalize: Normalize::Passive,
            weights: CostWeights::default(),
            bounds: PAPER_BOUNDS,
            loop_bounds: LOOP_GAINS.map(|g| g.bounds),
            law_bounds: [None; 6],
            roads: vec![road],
            design: DesignSettings {
                archive_size: 100,
                ..DesignSettings::default()
            },
            corners: crate::tune::car::CornerGains::Shared,
        }
    }

    /// The search box of the force-loop gain `key` (one of [`LOOP_GAINS`]).
    pub fn loop_bound(&self, key: &str) -> Param {
        let i = LOOP_GAINS
            .iter()
            .position(|g| g.key == key)
            .unwrap_or_else(|| panic!("`{key}` is not a tuned force-loop gain"));
        self.loop_bounds[i]
    }

    /// The search box of the semi-active law's gain (or lqr's weight) `g` on `damper`: its
    /// `[tune.bounds]` box if given, else [`SemiActiveGain::bounds`] of `damper`.
    pub fn law_bound(&self, g: &SemiActiveGain, damper: &SemiActiveDamper) -> Param {
        let i = SEMI_ACTIVE_GAINS
            .iter()
            .position(|s| s.key == g.key)
            .unwrap_or_else(|| panic!("`{}` is not a semi-active law's gain", g.key));
        self.law_bounds[i].unwrap_or_else(|| (g.bounds)(damper))
    }
}
