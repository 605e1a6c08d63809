//! The series a run's figure shows (road, body displacement, deflection, body acceleration,
//! actuator and desired force), thinned as the run goes so memory stays flat in its length.

use super::{Observer, Sample};
use crate::model::{FA, XS, XU};

/// The series a run's figure shows, thinned to about `target_points` per series while keeping
/// every bucket's minimum and maximum, so spikes (chattering, shocks) stay visible.
#[derive(Debug, Clone)]
pub struct Trace {
    bucket: usize,
    count: usize,
    /// Per series: finished points (t, value).
    pub series: [Vec<(f64, f64)>; SERIES],
    open: [Bucket; SERIES],
}

/// Number of series in a [`Trace`].
pub const SERIES: usize = 6;
/// Index of the road height [m].
pub const ROAD: usize = 0;
/// Index of the body displacement [m].
pub const BODY: usize = 1;
/// Index of the suspension deflection [m].
pub const DEFL: usize = 2;
/// Index of the body acceleration [m/s^2].
pub const ACC: usize = 3;
/// Index of the actuator force [N].
pub const FORCE: usize = 4;
/// Index of the desired force [N].
pub const DESIRED: usize = 5;

#[derive(Debug, Clone, Copy)]
struct Bucket {
    min: (f64, f64),
    max: (f64, f64),
}

const EMPTY: Bucket = Bucket {
    min: (0.0, f64::INFINITY),
    max: (0.0, f64::NEG_INFINITY),
};

impl Trace {
    /// A trace for a run of `steps` integration steps.
    pub fn new(steps: usize, target_points: usize) -> Self {
        let bucket = (2 * steps / target_points.max(2)).max(1);
        Self {
            bucket,
            count: 0,
            series: Default::default(),
            open: [EMPTY; SERIES],
        }
    }

    fn flush(&mut self) {
        for (open, out) in self.open.iter_mut().zip(self.series.iter_mut()) {
            if open.min.1.is_finite() {
                let (a, b) = if open.min.0 <= open.max.0 {
                    (open.min, open.max)
                } else {
                    (open.max, open.min)
                };
                out.push(a);
                if b.0 != a.0 {
                    out.push(b);
                }
            }
            *open = EMPTY;
        }
    }

    /// Closes the last bucket.
    pub fn finish(mut self) -> Self {
        self.flush();
        self
    }
}

impl Observer for Trace {
    fn observe(&mut self, s: &Sample) {
        let values = [
            s.road_m,
            s.x[XS],
            s.x[XS] - s.x[XU],
            s.body_accel_m_s2,
            s.x[FA],
            s.command.desired_force_n,
        ];
        for (open, v) in self.open.iter_mut().zip(values) {
            if v < open.min.1 {
                open.min = (s.t_s, v);
            }
            if v > open.max.1 {
                open.max = (s.t_s, v);
            }
        }
        self.count += 1;
        if self.count.is_multiple_of(self.bucket) {
            self.flush();
        }
    }
}
