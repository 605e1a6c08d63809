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
//! something else is refused instead of being misread. A file over [`MAX_PROFILE_BYTES`] is
//! refused after reading at most that many bytes plus one.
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
use std::io::{Read, Write};
use std::path::Path;

/// Largest profile file read [bytes]: 8 MiB, about 300 000 rows of `x_m,z_m` (15 km at 5 cm).
pub const MAX_PROFILE_BYTES: u64 = 8 * 1024 * 1024;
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

/// A measured road profile played back in time (see the module docs for every rule).
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileRoad {
    /// Sample times from 0, strictly increasing [s].
    times_s: Vec<f64>,
    /// Heights relative to the first sample [m] (the first is 0).
    heights_m: Vec<f64>,
    /// Fade-in duration [s], 0 for none.
    fade_in_s: f64,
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
        let bytes = read_capped(path, &file)?;
        Self::from_csv_bytes(&file, &bytes, speed_m_s, fade_in_s)
    }

    /// [`Self::from_csv_file`] on the file's contents; `file` names it in messages.
    pub fn from_csv_bytes(
        file: &str,
        bytes: &[u8],
        speed_m_s: Option<f64>,
        fade_in_s: f64,
    ) -> Result<LoadedProfile, ProfileError> {
        if bytes.len() as u64 > MAX_PROFILE_BYTES {
            return Err(ProfileError::TooLarge {
                file: file.to_owned(),
                cap_bytes: MAX_PROFILE_BYTES,
            });
        }
        let samples = parse_csv(file, bytes)?;
        Self::from_samples(file, &samples, speed_m_s, fade_in_s)
    }

    /// Builds the road from samples already read (used by the CSV and OpenCRG readers): checks
    /// the rows (at least 2, finite, strictly increasing first column), the speed and the
    /// fade-in, and the spacing rule (a warning).
    pub fn from_samples(
        file: &str,
        samples: &ProfileSamples,
        speed_m_s: Option<f64>,
        fade_in_s: f64,
    ) -> Result<LoadedProfile, ProfileError> {
        let err_file = || file.to_owned();
        let s = samples;
        let column = s.abscissa.column();
        if s.positions.len() < 2 {
            return Err(ProfileError::TooFewRows {
                file: err_file(),
                rows: s.positions.len(),
            });
        }
        for (i, ((&p, &z), &line)) in s
            .positions
            .iter()
            .zip(&s.heights_m)
            .zip(&s.lines)
            .enumerate()
        {
            for (column, value) in [(column, p), ("z_m", z)] {
                if !value.is_finite() {
                    return Err(ProfileError::NonFinite {
                        file: err_file(),
                        line,
                        column,
                        value,
                    });
                }
            }
            if i > 0 && p <= s.positions[i - 1] {
                return Err(ProfileError::NotIncreasing {
                    file: err_file(),
                    line,
                    column,
                    value: p,
                    previous: s.positions[i - 1],
                });
            }
        }
        // units of the first column per second: the speed, or 1 for a time series
        let units_per_s = match (s.abscissa, speed_m_s) {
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

        // Spacing rule: dt <= 1 / (4 * 25 Hz), i.e. dx <= v dt.
        let limit = match speed_m_s {
            Some(v) => v / (SAMPLES_PER_WAVELENGTH * HIGHEST_FREQUENCY_HZ),
            None => 1.0 / (SAMPLES_PER_WAVELENGTH * HIGHEST_FREQUENCY_HZ),
        };
        let mut warnings = Vec::new();
        let (mut coarsest, mut coarsest_line, mut intervals) = (0.0f64, 0, 0);
        for (i, w) in s.positions.windows(2).enumerate() {
            let spacing = w[1] - w[0];
            if spacing > limit {
                intervals += 1;
                if spacing > coarsest {
                    (coarsest, coarsest_line) = (spacing, s.lines[i + 1]);
                }
            }
        }
        if intervals > 0 {
            warnings.push(ProfileWarning::CoarseSpacing {
                file: err_file(),
                line: coarsest_line,
                spacing: coarsest,
                limit,
                unit: if s.abscissa == Abscissa::DistanceM {
                    "m"
                } else {
                    "s"
                },
                intervals,
            });
        }

        let (p0, z0) = (s.positions[0], s.heights_m[0]);
        let road = ProfileRoad {
            times_s: s
                .positions
                .iter()
                // divided, not multiplied by 1/v: a sample written at x by
                // `write_profile_csv` is then at exactly the time x / v it was sampled at
                .map(|p| (p - p0) / units_per_s)
                .collect(),
            heights_m: s.heights_m.iter().map(|z| z - z0).collect(),
            fade_in_s,
        };
        Ok(LoadedProfile { road, warnings })
    }

    /// Time of the last sample [s]: the default length of a run on this profile.
    pub fn duration_s(&self) -> f64 {
        *self.times_s.last().expect("a profile has >= 2 samples")
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times_s.len()
    }

    /// Always false: a profile has at least 2 samples (for clippy's `len` rule).
    pub fn is_empty(&self) -> bool {
        self.times_s.is_empty()
    }

    /// Fade-in duration [s] (0 for none).
    pub fn fade_in_s(&self) -> f64 {
        self.fade_in_s
    }
}

impl Road for ProfileRoad {
    fn height(&self, t_s: f64) -> f64 {
        let (t, z) = (&self.times_s, &self.heights_m);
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

pub(crate) use csv::read_capped;
pub use csv::{
    EXAMPLE_ROWS, EXAMPLE_SEED, EXAMPLE_SPACING_M, example_profile_csv, parse_csv,
    write_profile_csv,
};
