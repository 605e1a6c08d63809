//! Road preview for a controller: the sensor that measures the road ahead, and the feedforward
//! force of LQ preview control `-sum_j Kf_j w[k+j]` over the measured road velocities
//! ([`crate::analysis::preview`]).
//!
//! # The sensor
//! At sample `k` (time `t = k Ts`) the controller knows the road heights up to `t + T`,
//! `T = n Ts` the preview time (`[preview] time_s`, or `distance_m` at the vehicle speed
//! `road.random.v`). A camera or a lidar measures the road at points `spacing_m` apart (`[preview]
//! spacing_m`; by default every sample, `v Ts`), each with a Gaussian height error of standard
//! deviation `noise_m` (`[preview] noise_m`, default 0; about 3 mm for the stereo camera of
//! Mercedes' Magic Body Control, Daimler 2013), drawn from the seeded generator
//! (`[preview] seed`); between points the controller interpolates linearly. The previewed road
//! velocities are the differences of the interpolated heights over one sample,
//! `w[k+j] = (h(t + (j+1) Ts) - h(t + j Ts)) / Ts`, the velocity the sampled design assumes
//! constant over each sample.
//!
//! One road for every lane of a batch ([`crate::sim::run_lanes`]), so one sensor serves them all
//! (and every lane sees the scalar run's noise); each lane has its own preview gains.

use std::collections::VecDeque;

use crate::numeric::Lane;
use crate::rng::{self, SuspRng};

/// What the controller sees of the road ahead (`[preview]`); `time_s = 0` (the default) is no
/// preview.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewSettings {
    /// Preview time T [s], >= 0 (default 0).
    pub time_s: f64,
    /// Standard deviation of the measured height [m], >= 0 (default 0).
    pub noise_m: f64,
    /// Spacing of the measured points along the road [m]; `None`: every sample.
    pub spacing_m: Option<f64>,
    /// The vehicle speed the spacing is covered at [m/s] (`road.random.v`), > 0.
    pub speed_m_s: f64,
    /// Seed of the height errors (default 1).
    pub seed: u64,
    /// On the half and full car each rear wheel previews the road its front wheel has rolled
    /// over, the wheelbase / speed ahead (default false; [`crate::analysis::car_preview`]).
    pub rear_from_front: bool,
}

impl Default for PreviewSettings {
    fn default() -> Self {
        Self {
            time_s: 0.0,
            noise_m: 0.0,
            spacing_m: None,
            speed_m_s: crate::road::RandomRoadParams::default().speed_m_s,
            seed: 1,
            rear_from_front: false,
        }
    }
}

impl PreviewSettings {
    /// Preview samples `n = round(T / Ts)`.
    pub fn steps(&self, ts_s: f64) -> usize {
        (self.time_s / ts_s).round() as usize
    }
}

/// The sensor: measured points ahead, each with its height error, read by interpolation.
#[derive(Debug, Clone)]
struct Sensor {
    noise_m: f64,
    spacing_s: Option<f64>,
    seed: u64,
    rng: SuspRng,
    /// Measured points `(time, height)` not yet behind the window, in time order.
    points: VecDeque<(f64, f64)>,
    /// Index of the next point to measure.
    next: u64,
}

impl Sensor {
    fn new(s: &PreviewSettings) -> Self {
        Self {
            noise_m: s.noise_m,
            spacing_s: s.spacing_m.map(|x| x / s.speed_m_s),
            seed: s.seed,
            rng: rng::seeded(s.seed),
            points: VecDeque::new(),
            next: 0,
        }
    }

    fn reset(&mut self) {
        self.rng = rng::seeded(self.seed);
        self.points.clear();
        self.next = 0;
    }

    /// The measured height at `t_s`: exact at every sample without spacing and noise, else the
    /// interpolation between the measured points around it.
    fn height(&mut self, t_s: f64, road: &dyn Fn(f64) -> f64) -> f64 {
        let Some(spacing) = self.spacing_s else {
            let error = if self.noise_m > 0.0 {
                self.noise_m * rng::standard_normal(&mut self.rng)
            } else {
                0.0
            };
            return road(t_s) + error;
        };
        // measure every point up to the first at or after t
        while self.points.back().is_none_or(|&(tp, _)| tp < t_s) {
            let tp = self.next as f64 * spacing;
            let error = self.noise_m * rng::standard_normal(&mut self.rng);
            self.points.push_back((tp, road(tp) + error));
            self.next += 1;
        }
        // drop the points the window has passed (keep the one before t)
        while self.points.len() >= 2 && self.points[1].0 <= t_s {
            self.points.pop_front();
        }
        let (t0, h0) = self.points[0];
        match self.points.get(1) {
            Some(&(t1, h1)) if t1 > t0 => h0 + (h1 - h0) * (t_s - t0) / (t1 - t0),
            _ => h0,
        }
    }
}

/// The previewed road velocities `w[k], ..., w[k+n-1]` of one wheel's road, as its sensor
/// measures them (shared by every lane and every corner that reads that road).
#[derive(Debug, Clone)]
pub struct PreviewWindow {
    ts_s: f64,
    steps: usize,
    /// The previewed velocities [m/s], oldest first.
    velocities: VecDeque<f64>,
    /// The measured height at the window's far end, `h(t + T)`.
    last_height_m: f64,
    /// Whether the window has been filled (at the first sample).
    primed: bool,
    sensor: Sensor,
}

impl PreviewWindow {
    /// A window of `steps` samples of the road measured as `settings` says.
    pub fn new(settings: &PreviewSettings, ts_s: f64, steps: usize) -> Self {
        Self {
            ts_s,
            steps,
            velocities: VecDeque::with_capacity(steps + 1),
            last_height_m: 0.0,
            primed: false,
            sensor: Sensor::new(settings),
        }
    }

    /// Preview samples n.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Reads the road ahead at the sample at `t_s` (the whole window at the first sample, then
    /// the one new sample at its far end).
    pub fn see(&mut self, t_s: f64, road: &dyn Fn(f64) -> f64) {
        let n = self.steps;
        let ts = self.ts_s;
        if !self.primed {
            self.last_height_m = self.sensor.height(t_s, road);
            for j in 1..=n {
                let h = self.sensor.height(t_s + j as f64 * ts, road);
                self.velocities.push_back((h - self.last_height_m) / ts);
                self.last_height_m = h;
            }
            self.primed = true;
        } else {
            let h = self.sensor.height(t_s + n as f64 * ts, road);
            self.velocities.pop_front();
            self.velocities.push_back((h - self.last_height_m) / ts);
            self.last_height_m = h;
        }
    }

    /// `sum_j gains[j] w[k+j]` per lane, left to right.
    pub fn feedforward<L: Lane>(&self, gains: &[L]) -> L {
        let (a, b) = self.velocities.as_slices();
        let mut sum = L::splat(0.0);
        for (k, &w) in gains.iter().zip(a.iter().chain(b)) {
            sum = sum + *k * L::splat(w);
        }
        sum
    }

    /// Back to the start of a run.
    pub fn reset(&mut self) {
        self.velocities.clear();
        self.primed = false;
        self.sensor.reset();
    }
}

/// The preview window and its feedforward force, for `L::WIDTH` lanes.
#[derive(Debug, Clone)]
pub struct RoadPreview<L> {
    ts_s: f64,
    /// `Kf_j`, j = 0 .. n-1, per lane [N s/m].
    gains: Vec<L>,
    window: PreviewWindow,
    /// The feedforward of the last sample and the one before, for dFd/dt.
    force_n: L,
    previous_force_n: L,
    /// Samples seen since the start (the rate is 0 until two have).
    seen: usize,
}

impl<L: Lane> RoadPreview<L> {
    /// The window of `gains[i]` for lane `i` (one vector per lane, all of length `n`).
    pub fn new(settings: &PreviewSettings, ts_s: f64, gains: &[Vec<f64>]) -> Self {
        assert_eq!(gains.len(), L::WIDTH, "one set of preview gains per lane");
        let n = gains[0].len();
        assert!(gains.iter().all(|g| g.len() == n), "one preview length");
        Self {
            ts_s,
            gains: (0..n).map(|j| L::from_fn(|i| gains[i][j])).collect(),
            window: PreviewWindow::new(settings, ts_s, n),
            force_n: L::splat(0.0),
            previous_force_n: L::splat(0.0),
            seen: 0,
        }
    }

    /// Preview samples n.
    pub fn steps(&self) -> usize {
        self.gains.len()
    }

    /// Reads the road ahead at the sample at `t_s` ([`PreviewWindow::see`]) and returns the
    /// feedforward `sum_j Kf_j w[k+j]` [N].
    pub fn see(&mut self, t_s: f64, road: &dyn Fn(f64) -> f64) -> L {
        self.window.see(t_s, road);
        let sum = self.window.feedforward(&self.gains);
        self.previous_force_n = self.force_n;
        self.force_n = sum;
        self.seen += 1;
        sum
    }

    /// d/dt of the feedforward [N/s], by the difference of the last two samples (0 at the
    /// first).
    pub fn rate_n_s(&self) -> L {
        if self.seen < 2 {
            return L::splat(0.0);
        }
        (self.force_n - self.previous_force_n) * L::splat(1.0 / self.ts_s)
    }

    /// This window, just built with new preview gains, takes over what `old` has seen: the
    /// previewed velocities, the sensor (its noise draws go on) and the last feedforwards
    /// (see [`crate::control::AnyController::retuned`]).
    pub fn carry_memory(&mut self, old: &Self) {
        self.window.clone_from(&old.window);
        self.force_n = old.force_n;
        self.previous_force_n = old.previous_force_n;
        self.seen = old.seen;
    }

    /// Back to the start of a run.
    pub fn reset(&mut self) {
        self.window.reset();
        self.force_n = L::splat(0.0);
        self.previous_force_n = L::splat(0.0);
        self.seen = 0;
    }

    /// Lane `lane` is parked: its feedforward memory at 0.
    pub fn park_lane(&mut self, lane: usize) {
        self.force_n.set(lane, 0.0);
        self.previous_force_n.set(lane, 0.0);
    }
}
