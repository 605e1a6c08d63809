//! Measured road profiles: a longitudinal height profile read from a CSV file (or from one track
//! of an OpenCRG grid, see [`super::crg`]) and played back under the tyre.
//!
//! # File format
//! A CSV file with a header naming the columns and their units, exactly one of
//! - `x_m,z_m`: distance along the road [m] and height [m]; needs the vehicle speed [m/s],
//! - `t_s,z_m`: time [s] and height [m], a time series; takes no speed.
//!
//! then at least 2 rows of numbers. Blank lines are skipped, fields may be padded with spaces;
//! nothing else is accepted (no comments, no other columns, no other units), so a file that means
//! something else is refused instead of being misread.
//!
//! # Reading
//! The file is read one line at a time and each row checked as it comes, so memory holds the
//! samples (16 bytes a row: the time and the height), not the file, and an error names the
//! first bad line without reading further. A file must be a regular file (a FIFO or a device is
//! refused before it is opened) of at most [`MAX_PROFILE_BYTES`] (refused from its size), with
//! lines of at most [`MAX_LINE_BYTES`].
//!
//! # Playback
//! - Time origin: the first sample is at t = 0 (`t = (x - x_0) / v`, or `t - t_0`).
//! - Heights are taken relative to the first sample, `z - z_0`, so the car, which starts at rest
//!   with every state 0, starts on the road.
//! - Between samples the height is interpolated linearly (the error of a smooth road is at most
//!   `max|z''| dx^2 / 8` for spacing `dx`).
//! - An optional fade-in of `fade_in_s` [s] multiplies the height by the raised cosine
//!   `(1 - cos(pi t / t_fade)) / 2` for `t < t_fade`, as the random road does (see
//!   [`super::random`]); default 0 (off), since `z - z_0` already starts at 0.
//! - Before t = 0 (and for NaN) the height is 0; after the last sample the last height is held
//!   (a run defaults to [`ProfileRoad::duration_s`], so a longer run sees the road stay level
//!   at its last height rather than jump back to 0).
//!
//! # Spacing rule (a warning, not an error)
//! The road must resolve the highest frequency of interest, [`HIGHEST_FREQUENCY_HZ`] = 25 Hz
//! (the top of the frequency-response grid, above the ~10 Hz wheel hop), with at least
//! [`SAMPLES_PER_WAVELENGTH`] = 4 samples per wavelength: spacing `dx <= v / (4 * 25 Hz)`
//! (0.2 m at 20 m/s) or `dt <= 10 ms`. A coarser file is still used, with a
//! [`ProfileWarning::CoarseSpacing`] naming its coarsest interval.

use super::Road;
use std::fmt;
use std::io::{BufRead, Write};
use std::path::Path;
use std::sync::Arc;

/// Largest data file read, a profile CSV or an OpenCRG file [bytes]: 2 GiB, about 70 million
/// rows of `x_m,z_m` (3 500 km at 5 cm), or a measured test-track surface of a few hundred
/// long sections; its samples then take about half the file's size in memory.
pub const MAX_PROFILE_BYTES: u64 = 2 * 1024 * 1024 * 1024;
/// Longest line of a data file [bytes]: a row of two numbers needs under 60, an OpenCRG record
/// 80; a longer line (a file of zeros, a binary file) is refused at the cap.
pub const MAX_LINE_BYTES: usize = 64 * 1024;
/// Highest road-input frequency the sample spacing must resolve [Hz].
pub const HIGHEST_FREQUENCY_HZ: f64 = 25.0;
/// Samples per wavelength of [`HIGHEST_FREQUENCY_HZ`] a profile should have.
pub const SAMPLES_PER_WAVELENGTH: f64 = 4.0;
/// Largest vehicle speed accepted [m/s] (as the random road).
pub const MAX_SPEED_M_S: f64 = 100.0;

/// The two accepted headers.
const HEADERS: &str = "`x_m,z_m` (distance [m], height [m]; needs a speed) or `t_s,z_m` \
                       (time [s], height [m]; no speed)";

/// What the first column of a profile measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Abscissa {
    /// Distance along the road [m] (`x_m`); played back at a speed.
    DistanceM,
    /// Time [s] (`t_s`).
    TimeS,
}

impl Abscissa {
    /// The column name, with its unit.
    pub fn column(self) -> &'static str {
        match self {
            Abscissa::DistanceM => "x_m",
            Abscissa::TimeS => "t_s",
        }
    }
}

/// Why a profile cannot be used. Every variant names the file (`file`, as given) and, where
/// one line is at fault, its 1-based line number.
#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    /// The file cannot be opened or read.
    #[error("road profile {file}: cannot read it: {source}")]
    Read {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The path names something other than a regular file (a FIFO, a device, a directory).
    #[error(
        "road profile {file}: it is {kind}, not a regular file; a road's data must be a file \
         (save the stream to a file first)"
    )]
    NotAFile {
        /// The file.
        file: String,
        /// What it is, e.g. `a FIFO (named pipe)`.
        kind: &'static str,
    },
    /// The file is larger than the cap.
    #[error(
        "road profile {file}: larger than the cap of {cap_bytes} bytes ({} MiB); \
         resample it more coarsely or cut it",
        cap_bytes / (1024 * 1024)
    )]
    TooLarge {
        /// The file.
        file: String,
        /// The cap [bytes], [`MAX_PROFILE_BYTES`].
        cap_bytes: u64,
    },
    /// A line is longer than [`MAX_LINE_BYTES`].
    #[error(
        "road profile {file}, line {line}: longer than {max_bytes} bytes; a row holds two \
         numbers (is this a text file?)"
    )]
    LineTooLong {
        /// The file.
        file: String,
        /// Its line.
        line: u64,
        /// The cap [bytes], [`MAX_LINE_BYTES`].
        max_bytes: usize,
    },
    /// The samples do not fit in memory.
    #[error(
        "road profile {file}: its samples do not fit in memory ({rows} rows need {bytes} bytes); \
         resample it more coarsely or cut it"
    )]
    OutOfMemory {
        /// The file.
        file: String,
        /// Rows being held when the allocation failed.
        rows: usize,
        /// Bytes asked for.
        bytes: usize,
    },
    /// The header is not one of the two accepted.
    #[error("road profile {file}, line {line}: header `{found}` must be {HEADERS}")]
    Header {
        /// The file.
        file: String,
        /// Its line.
        line: u64,
        /// The header as read (fields joined by commas).
        found: String,
    },
    /// A row has fewer than two fields.
    #[error(
        "road profile {file}, line {line}: column `{column}` is missing (each row needs 2 fields)"
    )]
    MissingColumn {
        /// The file.
        file: String,
        /// Its line.
        line: u64,
        /// The column that has no field.
        column: &'static str,
    },
    /// A row has more than two fields.
    #[error("road profile {file}, line {line}: {fields} fields, but each row must have exactly 2")]
    ExtraColumn {
        /// The file.
        file: String,
        /// Its line.
        line: u64,
        /// How many fields the row has.
        fields: usize,
    },
    /// A field is not a number.
    #[error("road profile {file}, line {line}: `{column}` = `{text}` is not a number")]
    BadNumber {
        /// The file.
        file: String,
        /// Its line.
        line: u64,
        /// The column.
        column: &'static str,
        /// The field as written.
        text: String,
    },
    /// A field is infinite or NaN.
    #[error("road profile {file}, line {line}: `{column}` = {value} must be finite")]
    NonFinite {
        /// The file.
        file: String,
        /// Its line.
        line: u64,
        /// The column.
        column: &'static str,
        /// The value read.
        value: f64,
    },
    /// The first column does not increase strictly.
    #[error(
        "road profile {file}, line {line}: `{column}` = {value} must be greater than {previous} \
         on the line before (strictly increasing)"
    )]
    NotIncreasing {
        /// The file.
        file: String,
        /// Its line.
        line: u64,
        /// The column, `x_m` or `t_s`.
        column: &'static str,
        /// The value read.
        value: f64,
        /// The value of the row before.
        previous: f64,
    },
    /// Fewer than two rows of data.
    #[error("road profile {file}: {rows} data row(s), but a profile needs at least 2")]
    TooFewRows {
        /// The file.
        file: String,
        /// Rows read.
        rows: usize,
    },
    /// The speed is missing, not allowed, or out of range.
    #[error("road profile {file}: speed {given} is invalid: {rule}")]
    Speed {
        /// The file.
        file: String,
        /// The speed as given (`none` when missing).
        given: String,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// The fade-in duration is negative or not finite.
    #[error("road profile {file}: `fade_in` = {value} s is invalid: must be finite and >= 0 s")]
    FadeIn {
        /// The file.
        file: String,
        /// The value given.
        value: f64,
    },
}

/// Something odd about a profile that does not stop its use.
#[derive(Debug, Clone, PartialEq)]
pub enum ProfileWarning {
    /// Some sample intervals are coarser than the spacing rule of the module docs.
    CoarseSpacing {
        /// The file.
        file: String,
        /// Line of the sample that ends the coarsest interval.
        line: u64,
        /// The coarsest interval, in the unit of the first column ([m] or [s]).
        spacing: f64,
        /// The largest interval the rule allows, same unit.
        limit: f64,
        /// The unit, `m` or `s`.
        unit: &'static str,
        /// How many intervals break the rule.
        intervals: usize,
    },
}

impl fmt::Display for ProfileWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::CoarseSpacing {
                file,
                line,
                spacing,
                limit,
                unit,
                intervals,
            } => write!(
                f,
                "road profile {file}, line {line}: sample spacing {spacing} {unit} is coarser \
                 than {limit} {unit}, which resolves {HIGHEST_FREQUENCY_HZ} Hz with \
                 {SAMPLES_PER_WAVELENGTH} samples per wavelength ({intervals} interval(s) \
                 coarser); the road above {:.1} Hz is lost to linear interpolation",
                HIGHEST_FREQUENCY_HZ * limit / spacing
            ),
        }
    }
}

/// A profile read and checked, with what was noticed on the way.
#[derive(Debug, Clone)]
pub struct LoadedProfile {
    /// The road.
    pub road: ProfileRoad,
    /// Warnings to show the user (empty when none).
    pub warnings: Vec<ProfileWarning>,
}

/// Samples of a profile as read, before playback: the first column, the heights and the line
/// each row came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileSamples {
    /// What the first column measures.
    pub abscissa: Abscissa,
    /// First column, [m] or [s].
    pub positions: Vec<f64>,
    /// Heights [m].
    pub heights_m: Vec<f64>,
    /// 1-based line number of each row, for messages.
    pub lines: Vec<u64>,
}

/// A measured road profile played back in time (see the module docs for every rule). Its
/// samples are shared: a clone (each run's road) costs no copy of a long profile.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileRoad {
    samples: Arc<Playback>,
    /// Fade-in duration [s], 0 for none.
    fade_in_s: f64,
}

/// The samples a [`ProfileRoad`] plays back.
#[derive(Debug, PartialEq)]
struct Playback {
    /// Sample times from 0, strictly increasing [s].
    times_s: Vec<f64>,
    /// Heights relative to the first sample [m] (the first is 0).
    heights_m: Vec<f64>,
}

impl ProfileRoad {
    /// Reads a CSV profile file (module docs) for playback at `speed_m_s` (required for
    /// `x_m,z_m`, refused for `t_s,z_m`) with a fade-in of `fade_in_s` [s] (0 for none).
    pub fn from_csv_file(
        path: &Path,
        speed_m_s: Option<f64>,
        fade_in_s: f64,
    ) -> Result<LoadedProfile, ProfileError> {
        let file = path.display().to_string();
        csv::read_profile(open_data_file(path, &file)?, speed_m_s, fade_in_s)
    }

    /// [`Self::from_csv_file`] on the file's contents; `file` names it in messages.
    pub fn from_csv_bytes(
        file: &str,
        bytes: &[u8],
        speed_m_s: Option<f64>,
        fade_in_s: f64,
    ) -> Result<LoadedProfile, ProfileError> {
        Self::from_csv_reader(file, bytes, MAX_PROFILE_BYTES, speed_m_s, fade_in_s)
    }

    /// [`Self::from_csv_file`] on any reader, at most `cap_bytes` of it (tests use a small
    /// cap); `file` names it in messages.
    pub fn from_csv_reader(
        file: &str,
        reader: impl BufRead,
        cap_bytes: u64,
        speed_m_s: Option<f64>,
        fade_in_s: f64,
    ) -> Result<LoadedProfile, ProfileError> {
        csv::read_profile(Lines::new(reader, file, cap_bytes), speed_m_s, fade_in_s)
    }

    /// Builds the road from samples already read: checks the speed and the fade-in, the rows
    /// (at least 2, finite, strictly increasing first column) and the spacing rule (a
    /// warning), as the readers do row by row.
    pub fn from_samples(
        file: &str,
        samples: &ProfileSamples,
        speed_m_s: Option<f64>,
        fade_in_s: f64,
    ) -> Result<LoadedProfile, ProfileError> {
        let s = samples;
        let mut sink = SampleSink::new(file, s.abscissa, speed_m_s, fade_in_s)?;
        for ((&p, &z), &line) in s.positions.iter().zip(&s.heights_m).zip(&s.lines) {
            sink.push(p, z, line)?;
        }
        sink.finish()
    }

    /// Time of the last sample [s]: the default length of a run on this profile.
    pub fn duration_s(&self) -> f64 {
        *self
            .samples
            .times_s
            .last()
            .expect("a profile has >= 2 samples")
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.times_s.len()
    }

    /// Always false: a profile has at least 2 samples (for clippy's `len` rule).
    pub fn is_empty(&self) -> bool {
        self.samples.times_s.is_empty()
    }

    /// Fade-in duration [s] (0 for none).
    pub fn fade_in_s(&self) -> f64 {
        self.fade_in_s
    }
}

/// A profile's samples gathered as a reader streams them, each row checked as it comes (module
/// docs): finite, the first column strictly increasing, the spacing rule counted; the speed
/// and the fade-in are checked before the first row. Memory grows fallibly, so a profile too
/// large for memory is an error ([`ProfileError::OutOfMemory`]), not an abort.
pub(crate) struct SampleSink<'a> {
    file: &'a str,
    abscissa: Abscissa,
    /// Units of the first column per second: the speed, or 1 for a time series.
    units_per_s: f64,
    fade_in_s: f64,
    /// The spacing rule's largest interval, in the unit of the first column.
    spacing_limit: f64,
    positions: Vec<f64>,
    heights_m: Vec<f64>,
    /// The coarsest interval over the limit and the line that ends it.
    coarsest: (f64, u64),
    /// Intervals over the limit.
    coarse_intervals: usize,
}

impl<'a> SampleSink<'a> {
    /// A sink for samples of `abscissa` played back at `speed_m_s` with a fade-in of
    /// `fade_in_s` [s]; checks both.
    pub(crate) fn new(
        file: &'a str,
        abscissa: Abscissa,
        speed_m_s: Option<f64>,
        fade_in_s: f64,
    ) -> Result<Self, ProfileError> {
        let err_file = || file.to_owned();
        let units_per_s = match (abscissa, speed_m_s) {
            (Abscissa::DistanceM, None) => {
                return Err(ProfileError::Speed {
                    file: err_file(),
                    given: "none".into(),
                    rule: "an `x_m,z_m` profile needs the vehicle speed [m/s]",
                });
            }
            (Abscissa::DistanceM, Some(v)) if !(v > 0.0 && v <= MAX_SPEED_M_S) => {
                return Err(ProfileError::Speed {
                    file: err_file(),
                    given: format!("{v} m/s"),
                    rule: "must be finite and in (0, 100] m/s",
                });
            }
            (Abscissa::DistanceM, Some(v)) => v,
            (Abscissa::TimeS, Some(v)) => {
                return Err(ProfileError::Speed {
                    file: err_file(),
                    given: format!("{v} m/s"),
                    rule: "a `t_s,z_m` profile is already in time: give no speed",
                });
            }
            (Abscissa::TimeS, None) => 1.0,
        };
        if !(fade_in_s >= 0.0 && fade_in_s.is_finite()) {
            return Err(ProfileError::FadeIn {
                file: err_file(),
                value: fade_in_s,
            });
        }
        Ok(Self {
            file,
            abscissa,
            units_per_s,
            fade_in_s,
            // dt <= 1 / (4 * 25 Hz), i.e. dx <= v dt
            spacing_limit: units_per_s / (SAMPLES_PER_WAVELENGTH * HIGHEST_FREQUENCY_HZ),
            positions: Vec::new(),
            heights_m: Vec::new(),
            coarsest: (0.0, 0),
            coarse_intervals: 0,
        })
    }

    /// Adds the sample at position `p` ([m] or [s]) of height `z_m` [m], read on `line`.
    pub(crate) fn push(&mut self, p: f64, z_m: f64, line: u64) -> Result<(), ProfileError> {
        let column = self.abscissa.column();
        for (column, value) in [(column, p), ("z_m", z_m)] {
            if !value.is_finite() {
                return Err(ProfileError::NonFinite {
                    file: self.file.to_owned(),
                    line,
                    column,
                    value,
                });
            }
        }
        if let Some(&previous) = self.positions.last() {
            if p <= previous {
                return Err(ProfileError::NotIncreasing {
                    file: self.file.to_owned(),
                    line,
                    column,
                    value: p,
                    previous,
                });
            }
            let spacing = p - previous;
            if spacing > self.spacing_limit {
                self.coarse_intervals += 1;
                if spacing > self.coarsest.0 {
                    self.coarsest = (spacing, line);
                }
            }
        }
        if self.positions.len() == self.positions.capacity() {
            // doubling, as `push` would, but an allocation that fails is an error
            let more = self.positions.len().max(1024);
            let bytes = 2 * more * std::mem::size_of::<f64>();
            let (file, rows) = (self.file, self.positions.len());
            let out_of_memory = |_| ProfileError::OutOfMemory {
                file: file.to_owned(),
                rows,
                bytes,
            };
            self.positions
                .try_reserve_exact(more)
                .map_err(out_of_memory)?;
            self.heights_m
                .try_reserve_exact(more)
                .map_err(out_of_memory)?;
        }
        self.positions.push(p);
        self.heights_m.push(z_m);
        Ok(())
    }

    /// The road (times from 0, heights from the first sample's) and its warnings; needs at
    /// least 2 samples.
    pub(crate) fn finish(self) -> Result<LoadedProfile, ProfileError> {
        let Self {
            file,
            abscissa,
            units_per_s,
            fade_in_s,
            spacing_limit,
            positions: mut times_s,
            mut heights_m,
            coarsest,
            coarse_intervals,
        } = self;
        if times_s.len() < 2 {
            return Err(ProfileError::TooFewRows {
                file: file.to_owned(),
                rows: times_s.len(),
            });
        }
        let mut warnings = Vec::new();
        if coarse_intervals > 0 {
            warnings.push(ProfileWarning::CoarseSpacing {
                file: file.to_owned(),
                line: coarsest.1,
                spacing: coarsest.0,
                limit: spacing_limit,
                unit: if abscissa == Abscissa::DistanceM {
                    "m"
                } else {
                    "s"
                },
                intervals: coarse_intervals,
            });
        }
        // in place, so the road takes no more memory than the samples read
        let (p0, z0) = (times_s[0], heights_m[0]);
        for p in &mut times_s {
            // divided, not multiplied by 1/v: a sample written at x by `write_profile_csv` is
            // then at exactly the time x / v it was sampled at
            *p = (*p - p0) / units_per_s;
        }
        for z in &mut heights_m {
            *z -= z0;
        }
        times_s.shrink_to_fit();
        heights_m.shrink_to_fit();
        let road = ProfileRoad {
            samples: Arc::new(Playback { times_s, heights_m }),
            fade_in_s,
        };
        Ok(LoadedProfile { road, warnings })
    }
}

impl Road for ProfileRoad {
    fn height(&self, t_s: f64) -> f64 {
        let (t, z) = (&self.samples.times_s, &self.samples.heights_m);
        // before the start, and NaN: the first height, 0
        if t_s.is_nan() || t_s <= 0.0 {
            return 0.0;
        }
        let last = t.len() - 1;
        let raw = if t_s >= t[last] {
            z[last]
        } else {
            // the interval [t_i, t_{i+1}) holding t_s: t_0 = 0 < t_s < t_last, so 1 <= k <= last
            let k = t.partition_point(|&ti| ti <= t_s);
            let i = k - 1;
            let frac = (t_s - t[i]) / (t[k] - t[i]);
            z[i] + frac * (z[k] - z[i])
        };
        if t_s < self.fade_in_s {
            raw * 0.5 * (1.0 - (std::f64::consts::PI * t_s / self.fade_in_s).cos())
        } else {
            raw
        }
    }
}

mod csv;
#[cfg(test)]
mod tests;

pub use csv::{
    EXAMPLE_ROWS, EXAMPLE_SEED, EXAMPLE_SPACING_M, example_profile_csv, parse_csv,
    write_profile_csv,
};
pub(crate) use csv::{Lines, open_data_file};
