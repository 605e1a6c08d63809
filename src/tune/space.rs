//! Search spaces with linear and logarithmic parameters, shared by both optimizers.
//!
//! A gain that matters over decades (a force-loop `kp` between `1e-4` and `1e2`) is searched
//! badly on a linear box: uniform draws put 99% of the points above `1`. A [`Param`] with
//! [`Scale::Log`] is searched in `log10` coordinates instead: the optimizer sees the box
//! `[log10 lo, log10 hi]` and the problem receives `10^y`. [`SearchSpace`] maps between the
//! two, and [`Mapped`] wraps a [`Problem`] so that any optimizer of this crate searches the
//! mapped coordinates without knowing about them.

use super::problem::{Bounds, BoundsError, Problem};

/// How a parameter is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// The optimizer moves the parameter itself (default).
    #[default]
    Linear,
    /// The optimizer moves `log10` of the parameter; requires `lo > 0`.
    Log,
}

/// One parameter of a search space: `lo <= x <= hi`, searched on `scale`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    /// Lower bound (the parameter's unit), finite; `> 0` for [`Scale::Log`].
    pub lo: f64,
    /// Upper bound (the parameter's unit), finite, `> lo`.
    pub hi: f64,
    /// Search scale (default linear).
    pub scale: Scale,
}

impl Param {
    /// A linearly searched parameter in `[lo, hi]`.
    pub const fn linear(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            scale: Scale::Linear,
        }
    }

    /// A parameter in `[lo, hi]` searched in `log10`.
    pub const fn log(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            scale: Scale::Log,
        }
    }
}

/// An invalid search space; the message names the parameter, its value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpaceError {
    /// A log-scaled parameter whose lower bound is not positive.
    #[error(
        "parameter {index}: lo = {lo} must be > 0 for scale = \"log\" (log10 is searched); use a positive lo or scale = \"linear\""
    )]
    LogNeedsPositiveLo {
        /// Parameter index.
        index: usize,
        /// The offending lower bound.
        lo: f64,
    },
    /// The bounds (linear, or their `log10`) break a rule of [`Bounds`].
    #[error("{0}")]
    Bounds(#[from] BoundsError),
}

/// A list of parameters and the box the optimizers search for them.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSpace {
    params: Vec<Param>,
    /// The box in search coordinates (`log10` for log parameters).
    bounds: Bounds,
}

impl SearchSpace {
    /// A validated space: every rule of [`Bounds`] on `lo`/`hi`, and `lo > 0` for log
    /// parameters.
    pub fn new(params: Vec<Param>) -> Result<Self, SpaceError> {
        // the physical box first, so that its errors name the caller's numbers
        Bounds::new(
            params.iter().map(|p| p.lo).collect(),
            params.iter().map(|p| p.hi).collect(),
        )?;
        for (index, p) in params.iter().enumerate() {
            if p.scale == Scale::Log && p.lo <= 0.0 {
                return Err(SpaceError::LogNeedsPositiveLo { index, lo: p.lo });
            }
        }
        let to_search = |p: &Param, v: f64| match p.scale {
            Scale::Linear => v,
            Scale::Log => v.log10(),
        };
        let bounds = Bounds::new(
            params.iter().map(|p| to_search(p, p.lo)).collect(),
            params.iter().map(|p| to_search(p, p.hi)).collect(),
        )?;
        Ok(Self { params, bounds })
    }

    /// The parameters.
    pub fn params(&self) -> &[Param] {
        &self.params
    }

    /// The box in search coordinates, to hand to an optimizer.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    /// The physical point of search coordinates `y`: `10^y_j` for log parameters, clamped to
    /// `[lo_j, hi_j]` (`10^log10(hi)` can round past `hi`).
    pub fn to_physical(&self, y: &[f64]) -> Vec<f64> {
        let mut x = Vec::with_capacity(y.len());
        self.push_physical(y, &mut x);
        x
    }

    fn push_physical(&self, y: &[f64], out: &mut Vec<f64>) {
        out.extend(y.iter().zip(&self.params).map(|(&v, p)| match p.scale {
            Scale::Linear => v,
            Scale::Log => 10f64.powf(v).clamp(p.lo, p.hi),
        }));
    }

    /// The search coordinates of the physical point `x` (`log10` for log parameters).
    pub fn to_search(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(&self.params)
            .map(|(&v, p)| match p.scale {
                Scale::Linear => v,
                Scale::Log => v.log10(),
            })
            .collect()
    }
}

/// A [`Problem`] in physical coordinates seen through a [`SearchSpace`]: the optimizer
/// searches [`SearchSpace::bounds`], the inner problem receives [`SearchSpace::to_physical`]
/// points (batches are mapped as a whole, so a batched inner problem keeps its lanes full).
/// The optimizer's best point is in search coordinates: map it back with `to_physical`.
pub struct Mapped<'a, P: ?Sized> {
    /// The space.
    pub space: &'a SearchSpace,
    /// The problem in physical coordinates.
    pub problem: &'a P,
}

impl<P: Problem + ?Sized> Problem for Mapped<'_, P> {
    type Output = P::Output;

    fn evaluate(&self, y: &[f64]) -> P::Output {
        self.problem.evaluate(&self.space.to_physical(y))
    }

    fn evaluate_batch(&self, points: &[f64], out: &mut [P::Output]) {
        let mut physical = Vec::with_capacity(points.len());
        let dim = self.space.params.len();
        for y in points.chunks_exact(dim) {
            self.space.push_physical(y, &mut physical);
        }
        self.problem.evaluate_batch(&physical, out);
    }

    fn batch_width(&self) -> usize {
        self.problem.batch_width()
    }

    fn objective_count(&self) -> usize {
        self.problem.objective_count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_parameters_map_both_ways_and_stay_in_the_box() {
        let space =
            SearchSpace::new(vec![Param::log(1e-5, 1e2), Param::linear(-1.0, 500.0)]).unwrap();
        assert_eq!(space.bounds().lo, vec![-5.0, -1.0]);
        assert_eq!(space.bounds().hi, vec![2.0, 500.0]);
        let x = space.to_physical(&[-3.0, 7.5]);
        assert!((x[0] - 1e-3).abs() < 1e-18, "{x:?}");
        assert_eq!(x[1], 7.5);
        let y = space.to_search(&[1e-3, 7.5]);
        assert!((y[0] + 3.0).abs() < 1e-15);
        // the ends map into [lo, hi] exactly
        let ends = space.to_physical(&space.bounds().hi.clone());
        assert!(ends[0] <= 1e2 && ends[0] > 99.99999);
        let ends = space.to_physical(&space.bounds().lo.clone());
        assert!(ends[0] >= 1e-5);
    }

    #[test]
    fn log_needs_a_positive_lo_and_the_message_says_so() {
        for lo in [0.0, -1e-3] {
            let e =
                SearchSpace::new(vec![Param::linear(0.0, 1.0), Param::log(lo, 10.0)]).unwrap_err();
            let msg = e.to_string();
            assert!(
                msg.contains("parameter 1") && msg.contains("must be > 0"),
                "{msg}"
            );
            assert!(msg.contains(&format!("lo = {lo}")), "{msg}");
        }
        let msg = SearchSpace::new(vec![Param::log(5.0, 1.0)])
            .unwrap_err()
            .to_string();
        assert!(msg.contains("lo[0] = 5 must be < hi[0] = 1"), "{msg}");
    }
}
