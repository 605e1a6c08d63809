//! The time-series CSV of a run, streamed row by row through the `csv` crate's writer (memory
//! stays flat in the duration; a row formats its numbers into one reused buffer, so the step
//! loop does not allocate).

use std::io;
use std::path::{Path, PathBuf};

use crate::control::Signals;
use crate::control::signals::SignalSlot;
use crate::files::atomic::AtomicFile;
use crate::model::{FA, VS, VU, XS, XU, XV};
use crate::sim::{Observer, Sample};

/// The columns of a run's CSV, SI units: time [s], road [m], the six states, valve command [V],
/// desired force [N], body acceleration [m/s^2], suspension deflection xs - xu [m], tyre
/// deflection xu - xr [m].
pub const COLUMNS: [&str; 13] = [
    "t",
    "xr",
    "xs",
    "vs",
    "xu",
    "vu",
    "fa",
    "xv",
    "u",
    "fd",
    "acc",
    "susp_defl",
    "tire_defl",
];

/// The values of one sample in the order of [`COLUMNS`] (the deflections derived here).
pub fn row(s: &Sample) -> [f64; 13] {
    let x = &s.x;
    [
        s.t_s,
        s.road_m,
        x[XS],
        x[VS],
        x[XU],
        x[VU],
        x[FA],
        x[XV],
        s.command.valve_v,
        s.command.desired_force_n,
        s.body_accel_m_s2,
        x[XS] - x[XU],
        x[XU] - s.road_m,
    ]
}

/// The optional columns of `simulate --signals` after [`COLUMNS`]: the controller's inner
/// signals ([`Signals::COLUMNS`]: s [m/s], phi_hat [-], m [m/s^2], xi_xi [-], f_hat [m/s^2],
/// uc [m/s^2]), empty where the mode has no such signal.
pub const SIGNAL_COLUMNS: [&str; 6] = Signals::COLUMNS;

/// The column of a run on the semi-active damper after [`COLUMNS`]: its coefficient c
/// [N s/m] (the state in the `xv` slot, which the column `xv` repeats; `fa` is the damper's
/// force on the body and `u` the commanded coefficient [N s/m]).
pub const DAMPER_COLUMN: &str = "c_damper";

/// Streams the samples of a run to a CSV file, every `every`-th integration step.
pub struct CsvSeries {
    writer: csv::Writer<AtomicFile>,
    every: usize,
    field: String,
    error: Option<io::Error>,
    signals: Option<SignalSlot>,
    damper: bool,
}

impl CsvSeries {
    /// Starts `path` (under a temporary name) with its header row.
    pub fn create(path: &Path, every: usize) -> io::Result<Self> {
        Self::create_with_signals(path, every, None)
    }

    /// As [`CsvSeries::create`], with the [`SIGNAL_COLUMNS`] read from `signals` (the slot of a
    /// [`crate::control::signals::Recording`] controller) when given.
    pub fn create_with_signals(
        path: &Path,
        every: usize,
        signals: Option<SignalSlot>,
    ) -> io::Result<Self> {
        Self::create_with_columns(path, every, signals, false)
    }

    /// As [`CsvSeries::create_with_signals`], with the [`DAMPER_COLUMN`] before the signals
    /// when `damper` (a run on the semi-active damper).
    pub fn create_with_columns(
        path: &Path,
        every: usize,
        signals: Option<SignalSlot>,
        damper: bool,
    ) -> io::Result<Self> {
        let extra: &[&str] = if signals.is_some() {
            &SIGNAL_COLUMNS
        } else {
            &[]
        };
        let damper_column: &[&str] = if damper { &[DAMPER_COLUMN] } else { &[] };
        let header: Vec<String> = COLUMNS
            .iter()
            .chain(damper_column)
            .chain(extra)
            .map(|c| c.to_string())
            .collect();
        Ok(Self {
            signals,
            damper,
            ..Self::create_named(path, every, &header)?
        })
    }

    /// Starts `path` with the header `columns`, for rows given by [`Self::push_row`] (the
    /// half and full car's CSV, [`car_columns`]).
    pub fn create_named(path: &Path, every: usize, columns: &[String]) -> io::Result<Self> {
        let file = AtomicFile::create(path)?;
        let mut writer = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(file);
        writer.write_record(columns).map_err(io::Error::other)?;
        Ok(Self {
            writer,
            every: every.max(1),
            field: String::with_capacity(32),
            error: None,
            signals: None,
            damper: false,
        })
    }

    /// Writes the row of step `step`, if it is one of every `every`-th.
    pub fn push_row(&mut self, step: usize, values: &[f64]) {
        if self.error.is_some() || !step.is_multiple_of(self.every) {
            return;
        }
        let mut write = || -> csv::Result<()> {
            for &v in values {
                self.field.clear();
                format_number(&mut self.field, v);
                self.writer.write_field(&self.field)?;
            }
            self.writer.write_record(None::<&[u8]>)
        };
        let result = write();
        self.keep_error(result);
    }

    /// Keeps the first write error, to report at [`Self::commit`].
    fn keep_error(&mut self, result: csv::Result<()>) {
        if let Err(e) = result {
            self.error = Some(match e.into_kind() {
                csv::ErrorKind::Io(e) => e,
                other => io::Error::other(format!("{other:?}")),
            });
        }
    }

    /// Renames the finished file into place.
    pub fn commit(self) -> io::Result<PathBuf> {
        self.finish()?.commit()
    }

    /// Keeps the rows written so far under another name (for a run that diverged).
    pub fn commit_as(self, path: &Path) -> io::Result<PathBuf> {
        self.finish()?.commit_as(path)
    }

    /// The file with every row flushed into it, or the first write error (the temporary file is
    /// then removed when the writer drops).
    fn finish(mut self) -> io::Result<AtomicFile> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.writer
            .into_inner()
            .map_err(|e| io::Error::new(e.error().kind(), e.error().to_string()))
    }

    fn write_row(&mut self, s: &Sample) -> csv::Result<()> {
        for v in row(s) {
            self.field.clear();
            format_number(&mut self.field, v);
            self.writer.write_field(&self.field)?;
        }
        if self.damper {
            self.field.clear();
            format_number(&mut self.field, s.x[XV]);
            self.writer.write_field(&self.field)?;
        }
        if let Some(slot) = &self.signals {
            for v in slot.get().values() {
                self.field.clear();
                if let Some(v) = v {
                    format_number(&mut self.field, v);
                }
                self.writer.write_field(&self.field)?;
            }
        }
        self.writer.write_record(None::<&[u8]>)
    }
}

impl Observer for CsvSeries {
    fn observe(&mut self, sample: &Sample) {
        if self.error.is_some() || !sample.step.is_multiple_of(self.every) {
            return;
        }
        let result = self.write_row(sample);
        self.keep_error(result);
    }
}

/// The columns of a half or full car's CSV, SI units: time [s]; the road under each wheel
/// `xr_<corner>` [m]; the body's states `z` [m], `vz` [m/s], `theta` [rad], `omega_theta`
/// [rad/s] (and `phi`, `omega_phi` for the full car; theta positive nose down, phi left up);
/// the seat's vertical displacement `seat_z` [m] and acceleration `seat_acc` [m/s^2]; the
/// heave, pitch (and roll) accelerations `heave_acc` [m/s^2], `pitch_acc`, `roll_acc`
/// [rad/s^2]; then per corner its body side `xs`, `vs`, wheel `xu`, `vu`, actuator `fa`, `xv`
/// (the damper's coefficient on the semi-active damper), command `u`, desired force `fd`,
/// suspension and tyre deflection, each with the corner's suffix (`xu_fl`).
pub fn car_columns(model: crate::model::car::CarModel) -> Vec<String> {
    let corners = model.corner_names();
    let roll = corners.len() == 4;
    let mut out = vec!["t".to_string()];
    out.extend(corners.iter().map(|c| format!("xr_{c}")));
    out.extend(["z", "vz", "theta", "omega_theta"].map(String::from));
    if roll {
        out.extend(["phi", "omega_phi"].map(String::from));
    }
    out.extend(["seat_z", "seat_acc", "heave_acc", "pitch_acc"].map(String::from));
    if roll {
        out.push("roll_acc".into());
    }
    for c in corners {
        for q in CAR_CORNER_COLUMNS {
            out.push(format!("{q}_{c}"));
        }
    }
    out
}

/// The per-corner columns of [`car_columns`], before the corner's suffix.
pub const CAR_CORNER_COLUMNS: [&str; 10] = [
    "xs",
    "vs",
    "xu",
    "vu",
    "fa",
    "xv",
    "u",
    "fd",
    "susp_defl",
    "tire_defl",
];

/// Streams a half or full car's samples to its CSV ([`car_columns`]).
pub struct CarCsv<const C: usize> {
    csv: CsvSeries,
    car: crate::model::car::CarDynamics<f64, C>,
    row: Vec<f64>,
}

impl<const C: usize> CarCsv<C> {
    /// Starts `path` for a run of `car`, every `every`-th step.
    pub fn create(
        path: &Path,
        every: usize,
        model: crate::model::car::CarModel,
        car: crate::model::car::CarDynamics<f64, C>,
    ) -> io::Result<Self> {
        let columns = car_columns(model);
        Ok(Self {
            csv: CsvSeries::create_named(path, every, &columns)?,
            car,
            row: Vec::with_capacity(columns.len()),
        })
    }

    /// Renames the finished file into place.
    pub fn commit(self) -> io::Result<PathBuf> {
        self.csv.commit()
    }

    /// Keeps the rows written so far under another name (for a run that diverged).
    pub fn commit_as(self, path: &Path) -> io::Result<PathBuf> {
        self.csv.commit_as(path)
    }
}

impl<S: crate::numeric::States<f64>, const C: usize> Observer<f64, S, [f64; C], [f64; C]>
    for CarCsv<C>
{
    fn observe(&mut self, s: &Sample<f64, S, [f64; C], [f64; C]>) {
        if !s.step.is_multiple_of(self.csv.every) {
            return;
        }
        car_row(&self.car, s, &mut self.row);
        let row = std::mem::take(&mut self.row);
        self.csv.push_row(s.step, &row);
        self.row = row;
    }
}

/// The row of [`car_columns`] of sample `s` of a run of `car`, into `row` (cleared first): what
/// [`CarCsv`] writes, and the columns `susp.simulate` returns for a car.
pub fn car_row<S: crate::numeric::States<f64>, const C: usize>(
    car: &crate::model::car::CarDynamics<f64, C>,
    s: &Sample<f64, S, [f64; C], [f64; C]>,
    row: &mut Vec<f64>,
) {
    let body_states = crate::model::car::body_states(C);
    let body = car.body_accel(&s.x);
    let (seat_z, _) = car.seat(&s.x);
    row.clear();
    row.push(s.t_s);
    row.extend_from_slice(&s.road_m);
    row.extend((0..body_states).map(|i| s.x[i]));
    row.extend([
        seat_z,
        s.body_accel_m_s2,
        body.heave_m_s2,
        body.pitch_rad_s2,
    ]);
    if C == 4 {
        row.push(body.roll_rad_s2);
    }
    for c in 0..C {
        let q = car.corner_state(&s.x, c);
        row.extend(q);
        row.extend([
            s.command.valve_v[c],
            s.command.desired_force_n[c],
            q[XS] - q[XU],
            q[XU] - s.road_m[c],
        ]);
    }
}

/// Writes `v` in the shortest form that reads back to the same bits: plain decimals for
/// moderate magnitudes, exponent form for very small or large ones.
pub fn format_number(out: &mut String, v: f64) {
    use std::fmt::Write;
    let magnitude = v.abs();
    if v == 0.0 || (1e-3..1e7).contains(&magnitude) {
        let _ = write!(out, "{v}");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_to_the_same_bits() {
        for v in [
            0.0,
            1e-4,
            0.05,
            -3.25e-9,
            123456.789,
            2.5e12,
            -1.0 / 3.0,
            f64::MIN_POSITIVE,
        ] {
            let mut s = String::new();
            format_number(&mut s, v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
    }
}
