//! Tuning: the one problem trait every optimizer takes ([`problem`], with the outputs of
//! [`evaluation`]) and the cycle driver they share (`driver`), a generic constrained Artificial
//! Bee Colony ([`abc`]), differential evolution ([`de`]) and IPOP-CMA-ES ([`cmaes`]) beside it
//! (chosen by [`optimizer`]), two front optimizers, a multi-objective ABC ([`moabc`]) and
//! NSGA-II ([`nsga2`]), on one trait ([`front`]) with their [`hypervolume`], log/linear search spaces ([`space`]), the suspension
//! cost they minimize ([`cost`]), the decision vector of each force loop ([`decision`]), the
//! design problem ([`design`]), what `susp tune` is asked to
//! do ([`settings`]) and its single-objective flow as one call ([`run`], shared by the CLI and
//! the Python package).

pub mod abc;
pub mod car;
pub mod cmaes;
pub mod cost;
pub mod de;
pub mod decision;
pub mod design;
pub(crate) mod driver;
pub mod evaluation;
pub mod front;
pub mod hypervolume;
pub mod moabc;
pub mod nsga2;
pub mod optimizer;
pub mod problem;
pub mod run;
pub mod settings;
pub mod space;
pub mod summary;

pub use settings::{CostWeights, Normalize, PAPER_BOUNDS, TuneSettings};
