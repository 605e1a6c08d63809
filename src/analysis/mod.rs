//! Analyses of the quarter car: its linear frequency response and the H2 limit on a random
//! road (what no controller can beat), and the stepped-sine frequency response of the
//! nonlinear closed loop.
//!
//! - [`linear`]: the 4-state model with an ideal force actuator, `z = [xs - xu, vs, xu - xr,
//!   vu]`, driven by road velocity and force, and its frequency response.
//! - [`lyapunov`], [`riccati`]: the matrix equations, solved with nalgebra only.
//! - [`lqr`]: the LQR gain of `J = E[acc^2 + rho_tyre tyre_ratio^2 + rho_defl defl^2]`.
//! - [`limit`]: stationary RMS values of passive and LQR on the w = 2 road (white road
//!   velocity), the LQR front over a weight grid, and the least RMS acceleration under RMS
//!   bounds on tyre load and deflection.
//! - [`hydraulic`]: the same limit for the quarter car with the electro-hydraulic actuator
//!   linearized at rest (six states, the valve command as input), under a third bound on the
//!   RMS valve command.
//! - [`preview`]: LQ preview control of the sampled car (the road `T` ahead known) and the H2
//!   limit with preview.
//! - [`car`]: the linear half and full car, their centralized LQR and frequency response, and
//!   the half car's H2 limit with the wheelbase delay as a [`pade`] approximant.
//! - [`response`]: the stepped-sine dwell (ramped sine road, settling, single-bin DFT).

pub mod car;
pub mod car_preview;
pub mod distance;
pub mod fixed_damper;
pub mod hydraulic;
pub mod limit;
pub mod linear;
pub mod lqr;
pub mod lyapunov;
pub mod pade;
pub mod preview;
pub mod response;
pub mod riccati;

pub use distance::{LimitDistance, distance_to_limit, measured_rms};
pub use fixed_damper::{FixedDamper, FixedDamperFront};
pub use hydraulic::{HydraulicBounds, HydraulicH2Problem, HydraulicLimitPoint, HydraulicPoint};
pub use limit::{FrontPoint, H2Problem, LimitPoint, RmsBounds, StationaryRms};
pub use linear::{FrequencyResponse, Gain, LinearQuarterCar, passive_frequency_response};
pub use lqr::{LqrDesign, LqrWeights, lqr_design};

/// Why an analysis cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// A parameter outside its allowed range.
    #[error("analysis: `{name}` = {value} is invalid: must be {rule}")]
    InvalidParameter {
        /// Parameter name (as the config key will be).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// The H2 limit needs a white road velocity, i.e. PSD exponent w = 2.
    #[error(
        "H2 limit: road `waviness` = {waviness} is not computed: the limit needs w = 2 (white \
         road velocity)"
    )]
    UnsupportedWaviness {
        /// The road's PSD exponent.
        waviness: f64,
    },
    /// A Lyapunov equation whose solution is not unique.
    #[error(
        "Lyapunov equation singular: two eigenvalues of A sum to zero (largest real part \
         {spectral_abscissa:.3e} 1/s); the system is not asymptotically stable"
    )]
    SingularLyapunov {
        /// Largest real part of A's eigenvalues [1/s].
        spectral_abscissa: f64,
    },
    /// Newton-Kleinman needs a stabilizing initial gain.
    #[error(
        "Riccati: the initial gain does not stabilize A - B K0 (largest real part \
         {spectral_abscissa:.3e} 1/s must be < 0)"
    )]
    NotStabilizing {
        /// Largest real part of the eigenvalues of A - B K0 [1/s].
        spectral_abscissa: f64,
    },
    /// The input weight R is singular.
    #[error("Riccati: the input weight R must be positive definite")]
    SingularInputWeight,
    /// Newton-Kleinman did not settle.
    #[error(
        "Riccati: no convergence after {iterations} Newton steps (relative residual \
         {residual_rel:.3e})"
    )]
    RiccatiNoConvergence {
        /// Steps taken.
        iterations: usize,
        /// Relative residual at the last step.
        residual_rel: f64,
    },
    /// No LQR weights in the searched range meet both RMS bounds.
    #[error(
        "H2 limit: no controller keeps RMS tyre load ratio <= {tyre_load_ratio} and RMS \
         deflection <= {deflection_m} m together (searched rho_tyre and rho_defl up to \
         {rho_max:e})"
    )]
    InfeasibleBounds {
        /// The RMS tyre load ratio bound [-].
        tyre_load_ratio: f64,
        /// The RMS deflection bound [m].
        deflection_m: f64,
        /// The largest weight searched.
        rho_max: f64,
    },
    /// No controller of the linearized hydraulic plant meets the three RMS bounds.
    #[error(
        "H2 limit of the hydraulic plant: no controller keeps RMS tyre load ratio <= \
         {tyre_load_ratio}, RMS deflection <= {deflection_m} m and RMS valve command <= \
         {valve_v} V together (the valve cannot pass the flow those bounds need; raise the \
         valve bound)"
    )]
    InfeasibleValveBound {
        /// The RMS tyre load ratio bound [-].
        tyre_load_ratio: f64,
        /// The RMS deflection bound [m].
        deflection_m: f64,
        /// The RMS valve command bound [V].
        valve_v: f64,
    },
}
