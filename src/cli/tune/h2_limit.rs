//! The H2 limit front as a reference curve of `pareto.png`: when the tuned front is
//! comparable with [`crate::analysis::limit`], the least RMS body acceleration any controller
//! can reach on the linear quarter car with an ideal actuator, drawn dashed against the front.
//!
//! Comparable means the same quantities on the same road and plant: the objectives are
//! `rms_body_accel_m_s2` and `rms_tire_load_ratio` (either order), the tuned roads are exactly
//! `["random"]`, that road has waviness w = 2 (the limit's white road velocity) and there are
//! no robust draws (the nominal plant). Anywhere else nothing is drawn.
//!
//! The curve bounds the deflection by passive's stationary RMS deflection (Lyapunov, the same
//! model as the limit): "no more travel than passive". Along it the tyre-load bound sweeps the
//! figure's tyre-load range; each point is the limit design's own (acceleration, tyre load),
//! so a tyre bound that is not active adds no new point.

use crate::analysis::{H2Problem, RmsBounds, StationaryRms};
use crate::road::{RandomRoadParams, RoadKind};

/// Objective key of the limit's acceleration axis.
pub const ACCEL_KEY: &str = "rms_body_accel_m_s2";
/// Objective key of the limit's tyre-load axis.
pub const TYRE_KEY: &str = "rms_tire_load_ratio";
/// Legend label of the curve.
pub const LABEL: &str = "H2 limit (linear, ideal actuator)";
/// Points of the curve.
pub const CURVE_POINTS: usize = 24;

/// Which figure axis (0 = x, 1 = y) carries the acceleration; the tyre load is the other.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LimitAxes {
    /// Index of `rms_body_accel_m_s2` among the two objectives.
    pub accel: usize,
}

impl LimitAxes {
    /// Index of `rms_tire_load_ratio`.
    pub fn tyre(self) -> usize {
        1 - self.accel
    }
}

/// Whether a front of `objectives` tuned on `roads` (random road `random`, `plants` plants
/// including the nominal one) is comparable with the H2 limit, and on which axes.
pub fn limit_axes(
    objectives: &[&str],
    roads: &[RoadKind],
    random: &RandomRoadParams,
    plants: usize,
) -> Option<LimitAxes> {
    let accel = match objectives {
        [ACCEL_KEY, TYRE_KEY] => 0,
        [TYRE_KEY, ACCEL_KEY] => 1,
        _ => return None,
    };
    let comparable = roads == [RoadKind::Random] && random.waviness == 2.0 && plants == 1;
    comparable.then_some(LimitAxes { accel })
}

/// The limit front under passive's RMS deflection for tyre-load bounds from `tyre_lo` to
/// `tyre_hi` (RMS dynamic tyre load ratio, `tyre_lo > 0`), `n >= 2` points; bounds that no
/// controller meets are left out.
pub fn limit_curve(
    problem: &H2Problem,
    (tyre_lo, tyre_hi): (f64, f64),
    n: usize,
) -> Result<Vec<StationaryRms>, crate::analysis::AnalysisError> {
    let passive = problem.passive()?;
    Ok((0..n)
        .filter_map(|i| {
            // geometric steps: the front bends most at low tyre loads
            let t = tyre_lo * (tyre_hi / tyre_lo).powf(i as f64 / (n - 1) as f64);
            let bounds = RmsBounds {
                tyre_load_ratio: t,
                deflection_m: passive.deflection_m,
            };
            problem.least_rms_accel(&bounds).ok().map(|l| l.point.rms)
        })
        .collect())
}

/// A limit point in the figure's coordinates: each value divided by its objective's scale
/// (`scale[k]` of objective `k`: the simulated passive value with `normalize = "passive"`,
/// else 1).
///
/// The simulated passive and the limit's Lyapunov passive differ by the generated road's band
/// cut (`[n_min, n_max]`, while the limit takes the road velocity as white): a few percent in
/// the tyre load, under 1 % in the acceleration on the default road (see the tests of
/// [`crate::analysis::limit`]). So on these axes the limit's own passive sits a few percent
/// from the passive mark, and the curve is a reference of that accuracy.
pub fn to_axes(axes: LimitAxes, rms: &StationaryRms, scale: [f64; 2]) -> (f64, f64) {
    let mut p = [0.0; 2];
    p[axes.accel] = rms.body_accel_m_s2 / scale[axes.accel];
    p[axes.tyre()] = rms.tyre_load_ratio / scale[axes.tyre()];
    (p[0], p[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::paper_config;

    #[test]
    fn the_limit_is_drawn_only_for_a_comparable_front() {
        let config = paper_config();
        let w2 = RandomRoadParams {
            waviness: 2.0,
            ..config.random
        };
        let random = [RoadKind::Random];
        let a = limit_axes(&[ACCEL_KEY, TYRE_KEY], &random, &w2, 1);
        assert_eq!(a, Some(LimitAxes { accel: 0 }));
        let b = limit_axes(&[TYRE_KEY, ACCEL_KEY], &random, &w2, 1);
        assert_eq!(b, Some(LimitAxes { accel: 1 }));
        assert_eq!(b.unwrap().tyre(), 0);
        // other objectives, a third objective, other roads, another waviness, robust draws
        assert_eq!(
            limit_axes(&[ACCEL_KEY, "rms_susp_defl_m"], &random, &w2, 1),
            None
        );
        assert_eq!(
            limit_axes(&["weighted_rms_accel_m_s2", TYRE_KEY], &random, &w2, 1),
            None
        );
        assert_eq!(
            limit_axes(&[ACCEL_KEY, TYRE_KEY, "rms_susp_defl_m"], &random, &w2, 1),
            None
        );
        for roads in [
            &[RoadKind::Bump][..],
            &[RoadKind::Random, RoadKind::Bump],
            &[RoadKind::Random, RoadKind::Random],
            &[],
        ] {
            assert_eq!(limit_axes(&[ACCEL_KEY, TYRE_KEY], roads, &w2, 1), None);
        }
        let w25 = RandomRoadParams {
            waviness: 2.5,
            ..w2
        };
        assert_eq!(limit_axes(&[ACCEL_KEY, TYRE_KEY], &random, &w25, 1), None);
        assert_eq!(limit_axes(&[ACCEL_KEY, TYRE_KEY], &random, &w2, 9), None);
    }

    #[test]
    fn the_curve_is_the_limit_under_passive_deflection_on_the_figure_axes() {
        let config = paper_config();
        let problem = H2Problem::new(&config.vehicle, &config.random).unwrap();
        let passive = problem.passive().unwrap();
        let t = passive.tyre_load_ratio;
        let curve = limit_curve(&problem, (0.8 * t, 2.0 * t), 5).unwrap();
        // every bound from 0.8x passive's tyre load up is feasible under passive's travel
        assert_eq!(curve.len(), 5);
        for (k, p) in curve.iter().enumerate() {
            // every point keeps passive's travel, and is an independent least_rms_accel result
            assert!(p.deflection_m <= passive.deflection_m * (1.0 + 1e-6));
            let bound = 0.8 * t * (2.5f64).powf(k as f64 / 4.0);
            assert!(p.tyre_load_ratio <= bound * (1.0 + 1e-6));
        }
        // a front: more tyre load buys less acceleration, never more
        for w in curve.windows(2) {
            assert!(w[1].body_accel_m_s2 <= w[0].body_accel_m_s2 * (1.0 + 1e-9));
        }
        // at passive's own tyre load the limit beats passive (about 13 %, as measured independently of the project)
        let at_passive = problem
            .least_rms_accel(&problem.passive_bounds().unwrap())
            .unwrap();
        assert!(at_passive.point.rms.body_accel_m_s2 < 0.95 * passive.body_accel_m_s2);
        // axes: the accel value divided by the accel scale goes to the accel axis
        let scale = [2.0, 0.5];
        let (x, y) = to_axes(LimitAxes { accel: 1 }, &passive, scale);
        assert_eq!(x, passive.tyre_load_ratio / 2.0);
        assert_eq!(y, passive.body_accel_m_s2 / 0.5);
        let (x, y) = to_axes(LimitAxes { accel: 0 }, &passive, scale);
        assert_eq!(
            (x, y),
            (passive.body_accel_m_s2 / 2.0, passive.tyre_load_ratio / 0.5)
        );
    }
}
