//! The measures of a half or full car ([`crate::model::car`]): the body's heave, pitch and roll
//! at the centre of mass, the vertical motion and the ISO 2631-1 point vibration total value at
//! the driver's seat, and each corner's tyre load, lift-off and deflection.
//!
//! The quarter car's rows of [`super::METRICS`] keep their meaning where a car has one: the
//! body rows are the vertical motion at the seat (what the driver feels; a_w, VDV and the
//! crest factor of the Wk-weighted seat acceleration); the suspension, tyre and valve rows are
//! the worst corner's (the largest over the corners); the actuator power is the corners' sum.
//! Each corner's own rows are in [`CAR_METRICS`], with the corner's suffix (`_f`, `_r`; `_fl`,
//! `_fr`, `_rl`, `_rr`).
//!
//! The seat's point vibration total value follows ISO 2631-1:1997 clause 8.2 and Table 1 for a
//! seated person's comfort at the seat surface:
//! `a_v = sqrt(a_wz^2 + (0.63 a_w,roll)^2 + (0.40 a_w,pitch)^2)`, with Wk on the vertical and
//! We on the rotations (rad/s^2, k in m/rad); the fore-aft and lateral terms (Wd) are zero, since
//! the model's seat has no height above the roll and pitch axes.

use super::iso2631::{ComfortAccumulator, ComfortError, Weighting};
use super::{Better, MetricInfo, Metrics, MetricsAccumulator};
use crate::model::car::{Car, CarDynamics, CarModel};
use crate::model::{Actuation, N_STATES};
use crate::numeric::{Lane, States};
use crate::sim::{Command, Observer, Sample};

/// ISO 2631-1:1997 Table 1, comfort at the seat surface: multiplying factor of the roll
/// acceleration (r_x) [m/rad].
pub const K_ROLL_M_RAD: f64 = 0.63;
/// Likewise, of the pitch acceleration (r_y) [m/rad].
pub const K_PITCH_M_RAD: f64 = 0.40;

/// The measures a half or full car adds to the quarter car's ([`Metrics::car`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CarMetrics {
    /// RMS heave acceleration at the centre of mass [m/s^2].
    pub rms_heave_accel_m_s2: f64,
    /// Peak |heave acceleration| at the centre of mass [m/s^2].
    pub peak_heave_accel_m_s2: f64,
    /// RMS pitch acceleration [rad/s^2].
    pub rms_pitch_accel_rad_s2: f64,
    /// Peak |pitch acceleration| [rad/s^2].
    pub peak_pitch_accel_rad_s2: f64,
    /// RMS roll acceleration [rad/s^2] (0 for the half car).
    pub rms_roll_accel_rad_s2: f64,
    /// Peak |roll acceleration| [rad/s^2].
    pub peak_roll_accel_rad_s2: f64,
    /// We-weighted RMS pitch acceleration a_w,pitch [rad/s^2].
    pub weighted_pitch_rad_s2: f64,
    /// We-weighted RMS roll acceleration a_w,roll [rad/s^2].
    pub weighted_roll_rad_s2: f64,
    /// The seat's point vibration total value a_v [m/s^2] (module docs).
    pub vibration_total_m_s2: f64,
    /// Each corner's RMS dynamic tyre load ratio [-] (corner order; the half car's first two).
    pub rms_tire_load_ratio: [f64; 4],
    /// Each corner's fraction of the time with its tyre off the road [-].
    pub tire_liftoff_fraction: [f64; 4],
    /// Each corner's RMS suspension deflection [m].
    pub rms_susp_defl_m: [f64; 4],
    /// Each corner's peak suspension deflection [m].
    pub peak_susp_defl_m: [f64; 4],
}

/// A row of [`CAR_METRICS`]: the measure and the models that have it.
#[derive(Debug, Clone, Copy)]
pub struct CarRow {
    /// The measure (its `get` reads [`Metrics::car`], NaN without one).
    pub info: MetricInfo,
    /// Whether the half car has it.
    pub half: bool,
    /// Whether the full car has it.
    pub full: bool,
}

impl CarRow {
    /// Whether `model` has the row.
    pub fn of(&self, model: CarModel) -> bool {
        match model {
            CarModel::Quarter => false,
            CarModel::Half => self.half,
            CarModel::Full => self.full,
        }
    }
}

macro_rules! body_row {
    ($key:literal, $unit:literal, $description:literal, $label:literal, $full_only:literal, $field:ident) => {
        CarRow {
            info: MetricInfo {
                key: $key,
                unit: $unit,
                description: $description,
                label: $label,
                monotone: true,
                better: Better::Lower,
                get: |m| m.car.map_or(f64::NAN, |c| c.$field),
            },
            half: !$full_only,
            full: true,
        }
    };
}

macro_rules! corner_rows {
    ($field:ident, $key:literal, $unit:literal, $description:literal, $label:literal) => {
        [
            corner_row!(
                $field,
                0,
                concat!($key, "_f"),
                $unit,
                $description,
                concat!($label, " f"),
                true,
                false
            ),
            corner_row!(
                $field,
                1,
                concat!($key, "_r"),
                $unit,
                $description,
                concat!($label, " r"),
                true,
                false
            ),
            corner_row!(
                $field,
                0,
                concat!($key, "_fl"),
                $unit,
                $description,
                concat!($label, " fl"),
                false,
                true
            ),
            corner_row!(
                $field,
                1,
                concat!($key, "_fr"),
                $unit,
                $description,
                concat!($label, " fr"),
                false,
                true
            ),
            corner_row!(
                $field,
                2,
                concat!($key, "_rl"),
                $unit,
                $description,
                concat!($label, " rl"),
                false,
                true
            ),
            corner_row!(
                $field,
                3,
                concat!($key, "_rr"),
                $unit,
                $description,
                concat!($label, " rr"),
                false,
                true
            ),
        ]
    };
}

macro_rules! corner_row {
    ($field:ident, $i:literal, $key:expr, $unit:literal, $description:literal, $label:expr, $half:literal, $full:literal) => {
        CarRow {
            info: MetricInfo {
                key: $key,
                unit: $unit,
                description: $description,
                label: $label,
                monotone: true,
                better: Better::Lower,
                get: |m| m.car.map_or(f64::NAN, |c| c.$field[$i]),
            },
            half: $half,
            full: $full,
        }
    };
}

const BODY_ROWS: [CarRow; 9] = [
    body_row!(
        "rms_heave_accel_m_s2",
        "m/s^2",
        "RMS heave acceleration at the centre of mass",
        "RMS heave accel.",
        false,
        rms_heave_accel_m_s2
    ),
    body_row!(
        "peak_heave_accel_m_s2",
        "m/s^2",
        "peak |heave acceleration| at the centre of mass",
        "Peak heave accel.",
        false,
        peak_heave_accel_m_s2
    ),
    body_row!(
        "rms_pitch_accel_rad_s2",
        "rad/s^2",
        "RMS pitch acceleration",
        "RMS pitch accel.",
        false,
        rms_pitch_accel_rad_s2
    ),
    body_row!(
        "peak_pitch_accel_rad_s2",
        "rad/s^2",
        "peak |pitch acceleration|",
        "Peak pitch accel.",
        false,
        peak_pitch_accel_rad_s2
    ),
    body_row!(
        "rms_roll_accel_rad_s2",
        "rad/s^2",
        "RMS roll acceleration",
        "RMS roll accel.",
        true,
        rms_roll_accel_rad_s2
    ),
    body_row!(
        "peak_roll_accel_rad_s2",
        "rad/s^2",
        "peak |roll acceleration|",
        "Peak roll accel.",
        true,
        peak_roll_accel_rad_s2
    ),
    body_row!(
        "weighted_pitch_rad_s2",
        "rad/s^2",
        "ISO 2631-1 We-weighted RMS pitch acceleration",
        "Weighted pitch a_w",
        false,
        weighted_pitch_rad_s2
    ),
    body_row!(
        "weighted_roll_rad_s2",
        "rad/s^2",
        "ISO 2631-1 We-weighted RMS roll acceleration",
        "Weighted roll a_w",
        true,
        weighted_roll_rad_s2
    ),
    body_row!(
        "vibration_total_m_s2",
        "m/s^2",
        "ISO 2631-1 point vibration total value a_v at the seat",
        "Seat a_v",
        false,
        vibration_total_m_s2
    ),
];

#[rustfmt::skip]
const CORNER_ROWS: [[CarRow; 6]; 4] = [
    corner_rows!(rms_tire_load_ratio, "rms_tire_load_ratio", "-", "RMS dynamic tyre load ratio of the corner", "RMS tyre load"),
    corner_rows!(tire_liftoff_fraction, "tire_liftoff_fraction", "-", "fraction of the time the corner's tyre leaves the road", "Lift-off time"),
    corner_rows!(rms_susp_defl_m, "rms_susp_defl_m", "m", "RMS suspension deflection of the corner", "RMS susp. travel"),
    corner_rows!(peak_susp_defl_m, "peak_susp_defl_m", "m", "peak suspension deflection of the corner", "Peak susp. travel"),
];

/// Every measure a half or full car adds to [`super::METRICS`], in table order: the body's,
/// then each corner's.
pub static CAR_METRICS: std::sync::LazyLock<Vec<CarRow>> = std::sync::LazyLock::new(|| {
    BODY_ROWS
        .into_iter()
        .chain(CORNER_ROWS.into_iter().flatten())
        .collect()
});

/// The rows of every table of a run of `model`: [`super::METRICS`], then the model's own.
pub fn rows(model: CarModel) -> Vec<&'static MetricInfo> {
    super::METRICS
        .iter()
        .chain(CAR_METRICS.iter().filter(|r| r.of(model)).map(|r| &r.info))
        .collect()
}

/// The row of `key` for a run of `model`, if it has one.
pub fn info(model: CarModel, key: &str) -> Option<&'static MetricInfo> {
    rows(model).into_iter().find(|m| m.key == key)
}

/// Accumulates the [`Metrics`] of a run of a car of C corners (or of `L::WIDTH` runs, one car
/// per lane, the same bits in each): each corner's quarter-car measures from its corner state
/// ([`CarDynamics::corner_state`]), the seat's, and the body's.
#[derive(Clone)]
pub struct CarMetricsAccumulator<const C: usize, L: Lane = f64> {
    car: CarDynamics<L, C>,
    corners: [MetricsAccumulator<L>; C],
    seat_comfort: ComfortAccumulator<L>,
    pitch_comfort: ComfortAccumulator<L>,
    roll_comfort: ComfortAccumulator<L>,
    count: usize,
    peak_seat_z: L,
    sum_seat_z2: L,
    peak_seat_acc: L,
    sum_seat_acc2: L,
    peak_heave: L,
    sum_heave2: L,
    peak_pitch: L,
    sum_pitch2: L,
    peak_roll: L,
    sum_roll2: L,
}

impl<const C: usize, L: Lane> std::fmt::Debug for CarMetricsAccumulator<C, L> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CarMetricsAccumulator")
            .field("corners", &C)
            .field("lanes", &L::WIDTH)
            .field("count", &self.count)
            .finish_non_exhaustive()
    }
}

impl<const C: usize> CarMetricsAccumulator<C> {
    /// An accumulator for a run of `car` (with the structure `actuation`) at step `dt_s`, with
    /// the rattle-space limit `rattle_space_m` and valve limit `u_max_v` at every corner.
    pub fn new(
        car: &Car<C>,
        actuation: Actuation,
        dt_s: f64,
        rattle_space_m: f64,
        u_max_v: Option<f64>,
    ) -> Result<Self, ComfortError> {
        Self::for_lanes(
            std::slice::from_ref(car),
            actuation,
            dt_s,
            &[rattle_space_m],
            &[u_max_v],
        )
    }

    /// The measures of the samples seen so far.
    pub fn finish(&self) -> Metrics {
        self.finish_lane(0)
    }
}

impl<const C: usize, L: Lane> CarMetricsAccumulator<C, L> {
    /// [`CarMetricsAccumulator::new`] for `L::WIDTH` runs, lane `i` of `cars[i]` with
    /// `rattle_space_m[i]` and `u_max_v[i]` at every corner (one structure `actuation`).
    pub fn for_lanes(
        cars: &[Car<C>],
        actuation: Actuation,
        dt_s: f64,
        rattle_space_m: &[f64],
        u_max_v: &[Option<f64>],
    ) -> Result<Self, ComfortError> {
        assert!(cars.len() == L::WIDTH && rattle_space_m.len() == L::WIDTH);
        let mut corners = Vec::with_capacity(C);
        for c in 0..C {
            let plants: Vec<_> = cars.iter().map(|car| car.corners[c]).collect();
            corners.push(MetricsAccumulator::for_lanes(
                &plants,
                dt_s,
                rattle_space_m,
                u_max_v,
            )?);
        }
        let zero = L::splat(0.0);
        Ok(Self {
            car: CarDynamics::new(actuation, cars),
            corners: corners
                .try_into()
                .unwrap_or_else(|_| unreachable!("one per corner")),
            seat_comfort: ComfortAccumulator::lanes(dt_s)?,
            pitch_comfort: ComfortAccumulator::weighted(Weighting::We, dt_s)?,
            roll_comfort: ComfortAccumulator::weighted(Weighting::We, dt_s)?,
            count: 0,
            peak_seat_z: zero,
            sum_seat_z2: zero,
            peak_seat_acc: zero,
            sum_seat_acc2: zero,
            peak_heave: zero,
            sum_heave2: zero,
            peak_pitch: zero,
            sum_pitch2: zero,
            peak_roll: zero,
            sum_roll2: zero,
        })
    }

    /// The measures of lane `lane`'s samples so far.
    pub fn finish_lane(&self, lane: usize) -> Metrics {
        let corner: Vec<Metrics> = self.corners.iter().map(|c| c.finish_lane(lane)).collect();
        let worst = |f: fn(&Metrics) -> f64| corner.iter().map(f).fold(0.0, f64::max);
        let per = |f: fn(&Metrics) -> f64| {
            let mut out = [0.0; 4];
            for (o, m) in out.iter_mut().zip(&corner) {
                *o = f(m);
            }
            out
        };
        let n = self.count.max(1) as f64;
        let seat = self.seat_comfort.finish_lane(lane);
        let pitch = self.pitch_comfort.finish_lane(lane);
        let roll = self.roll_comfort.finish_lane(lane);
        let a_v = (seat.a_w_rms_m_s2.powi(2)
            + (K_ROLL_M_RAD * roll.a_w_rms_m_s2).powi(2)
            + (K_PITCH_M_RAD * pitch.a_w_rms_m_s2).powi(2))
        .sqrt();
        let roll_on = C == 4;
        let get = |v: L| v.get(lane);
        Metrics {
            peak_body_disp_m: get(self.peak_seat_z),
            rms_body_disp_m: (get(self.sum_seat_z2) / n).sqrt(),
            rms_body_accel_m_s2: (get(self.sum_seat_acc2) / n).sqrt(),
            peak_body_accel_m_s2: get(self.peak_seat_acc),
            peak_susp_defl_m: worst(|m| m.peak_susp_defl_m),
            rms_susp_defl_m: worst(|m| m.rms_susp_defl_m),
            rms_tire_defl_m: worst(|m| m.rms_tire_defl_m),
            peak_tire_load_ratio: worst(|m| m.peak_tire_load_ratio),
            rms_tire_load_ratio: worst(|m| m.rms_tire_load_ratio),
            tire_liftoff_fraction: worst(|m| m.tire_liftoff_fraction),
            working_space_used: worst(|m| m.working_space_used),
            peak_actuator_force_n: worst(|m| m.peak_actuator_force_n),
            mean_actuator_power_w: corner.iter().map(|m| m.mean_actuator_power_w).sum(),
            rms_valve_v: worst(|m| m.rms_valve_v),
            valve_chatter_v_s: worst(|m| m.valve_chatter_v_s),
            valve_saturation_fraction: worst(|m| m.valve_saturation_fraction),
            weighted_rms_accel_m_s2: seat.a_w_rms_m_s2,
            vdv_m_s175: seat.vdv_m_s175,
            crest_factor: seat.crest_factor,
            car: Some(CarMetrics {
                rms_heave_accel_m_s2: (get(self.sum_heave2) / n).sqrt(),
                peak_heave_accel_m_s2: get(self.peak_heave),
                rms_pitch_accel_rad_s2: (get(self.sum_pitch2) / n).sqrt(),
                peak_pitch_accel_rad_s2: get(self.peak_pitch),
                rms_roll_accel_rad_s2: if roll_on {
                    (get(self.sum_roll2) / n).sqrt()
                } else {
                    0.0
                },
                peak_roll_accel_rad_s2: get(self.peak_roll),
                weighted_pitch_rad_s2: pitch.a_w_rms_m_s2,
                weighted_roll_rad_s2: if roll_on { roll.a_w_rms_m_s2 } else { 0.0 },
                vibration_total_m_s2: a_v,
                rms_tire_load_ratio: per(|m| m.rms_tire_load_ratio),
                tire_liftoff_fraction: per(|m| m.tire_liftoff_fraction),
                rms_susp_defl_m: per(|m| m.rms_susp_defl_m),
                peak_susp_defl_m: per(|m| m.peak_susp_defl_m),
            }),
        }
    }
}

impl<L: Lane, S: States<L>, const C: usize> Observer<L, S, [L; C], [f64; C]>
    for CarMetricsAccumulator<C, L>
{
    #[inline(always)]
    fn observe(&mut self, s: &Sample<L, S, [L; C], [f64; C]>) {
        let body = self.car.body_accel(&s.x);
        // the run loop's body acceleration is the seat's (`CarDynamics::body_accel_m_s2`)
        let seat_acc = s.body_accel_m_s2;
        let (seat_z, _) = self.car.seat(&s.x);
        self.count += 1;
        // `max_peak` is `f64::max` on these non-negative peaks (its docs)
        self.peak_seat_z = self.peak_seat_z.max_peak(seat_z.abs());
        self.sum_seat_z2 = self.sum_seat_z2 + seat_z * seat_z;
        self.peak_seat_acc = self.peak_seat_acc.max_peak(seat_acc.abs());
        self.sum_seat_acc2 = self.sum_seat_acc2 + seat_acc * seat_acc;
        self.peak_heave = self.peak_heave.max_peak(body.heave_m_s2.abs());
        self.sum_heave2 = self.sum_heave2 + body.heave_m_s2 * body.heave_m_s2;
        self.peak_pitch = self.peak_pitch.max_peak(body.pitch_rad_s2.abs());
        self.sum_pitch2 = self.sum_pitch2 + body.pitch_rad_s2 * body.pitch_rad_s2;
        self.peak_roll = self.peak_roll.max_peak(body.roll_rad_s2.abs());
        self.sum_roll2 = self.sum_roll2 + body.roll_rad_s2 * body.roll_rad_s2;
        self.seat_comfort.push(seat_acc);
        self.pitch_comfort.push(body.pitch_rad_s2);
        self.roll_comfort.push(body.roll_rad_s2);
        for (c, corner) in self.corners.iter_mut().enumerate() {
            corner.observe(&corner_sample(&self.car, s, c, &body));
        }
    }

    fn park_lane(&mut self, lane: usize) {
        self.seat_comfort.park_lane(lane);
        self.pitch_comfort.park_lane(lane);
        self.roll_comfort.park_lane(lane);
        for corner in &mut self.corners {
            corner.park_lane(lane);
        }
    }
}

/// Corner `c`'s view of a car's sample: its corner state, its command, its road, and the
/// body side's vertical acceleration at the corner.
#[inline(always)]
pub fn corner_sample<L: Lane, S: States<L>, const C: usize>(
    car: &CarDynamics<L, C>,
    s: &Sample<L, S, [L; C], [f64; C]>,
    c: usize,
    body: &crate::model::car::BodyAccel<L>,
) -> Sample<L, [L; N_STATES], L, f64> {
    let (lx, ly) = car.levers_m(c);
    Sample {
        step: s.step,
        t_s: s.t_s,
        road_m: s.road_m[c],
        x: car.corner_state(&s.x, c),
        command: Command {
            desired_force_n: s.command.desired_force_n[c],
            valve_v: s.command.valve_v[c],
        },
        body_accel_m_s2: body.heave_m_s2 + body.pitch_rad_s2 * lx + body.roll_rad_s2 * ly,
    }
}
