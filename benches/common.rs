//! Fixtures shared by the benches beyond those of [`susp::testing`] (the paper's
//! configuration, the bump scenario, points in a box): the default tuning problem. Each bench
//! file includes this module and uses the part it needs.
#![allow(dead_code)]

use susp::config::Config;
use susp::control::Gains;
use susp::tune::abc::AbcSettings;
use susp::tune::cost::SuspensionCost;
use susp::tune::problem::Bounds;

/// The default tuning problem of `susp tune`: its cost (bump road, normalized by passive),
/// the paper's search box and the default ABC settings (colony 100, 20 cycles).
pub fn tuning(config: &Config) -> (SuspensionCost, Bounds, AbcSettings) {
    let cost = config
        .suspension_cost(&Gains::paper())
        .expect("the passive run settles");
    let t = &config.tune;
    let (lo, hi): (Vec<f64>, Vec<f64>) = t.bounds.iter().copied().unzip();
    let bounds = Bounds::new(lo, hi).expect("the paper's bounds are valid");
    (cost, bounds, t.abc.clone())
}

/// A rayon pool of `threads` workers.
pub fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a small thread pool")
}
