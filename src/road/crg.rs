//! One longitudinal track of an ASAM OpenCRG road surface, read from the text formats LRFI and
//! LDFI, as a measured road profile ([`super::profile`]).
//!
//! # What is read (ASAM OpenCRG 1.2, section "OpenCRG data format")
//! An OpenCRG file is a text header of sections and then the road data:
//! - Header records of at most 72 characters (the rest of a longer record is ignored, as the
//!   standard says); `*` in column 1 makes a comment line, `!` starts an inline comment.
//! - A section starts with `$KEYWORD` (case-insensitive) and ends with a line starting with a
//!   single `$` (e.g. `$!*****`) or at the next `$KEYWORD`; the header ends with a line starting
//!   with `$$`.
//! - `$CT`: free text, ignored. `$ROAD_CRG`: `KEY = value` road parameters; used are
//!   `REFERENCE_LINE_INCREMENT` (required, the spacing along the road u [m]),
//!   `REFERENCE_LINE_START_U` (default 0), `REFERENCE_LINE_END_U` (checked against the number of
//!   rows when given) and `LONG_SECTION_V_RIGHT` / `LONG_SECTION_V_INCREMENT` (to place
//!   `long section N` channels); the placement of the reference line in x/y/z and WGS 84 does
//!   not change heights along the road and is ignored.
//! - `$KD_DEFINITION`: `#:LRFI` (reals, 10 characters each, 8 per 80-character record) or
//!   `#:LDFI` (doubles, 20 characters, 4 per record), then one `D:name,unit` line per data
//!   column: `reference line phi,rad` (the heading: skipped, it bends the road in plan only),
//!   `long section at v = X,m` or `long section N,m` (heights [m] of the cut at lateral
//!   position v). `U:` virtual channels are ignored.
//! - Data: each row of the grid (one u) starts a new record and wraps onto the next records
//!   when it has more columns than fit one; fields are fixed width (they may touch, as in
//!   `0.0111111-0.0222222`), in fixpoint or scientific form (`E` or Fortran's `D`), and a field
//!   starting with `*` is a missing value (NaN).
//!
//! # What is refused (strictly, each with the file, the line and the rule)
//! The binary formats KRBI/KDBI (and a missing `#:` line, which means KRBI); reference-line
//! slope and banking (channels or nonzero `REFERENCE_LINE_START_S/END_S/START_B/END_B`), which
//! change the heights along a track and would need the reference line's reconstruction;
//! `$ROAD_CRG_MODS` (modifiers rescale or offset the data) and `$ROAD_CRG_FILE` (data in other
//! files); unknown sections, keys and channels; a missing value on the chosen track; fields that
//! are not numbers; a row cut short. `$ROAD_CRG_OPTS` (evaluation options: border and
//! continuation modes, which act off the grid) and `$ROAD_CRG_MPRO` (map projection) are
//! ignored.
//!
//! The track's heights go through [`ProfileRoad::from_samples`] as an `x_m,z_m` profile (u as
//! x), with its rules: relative to the first sample, linear interpolation, the last held.

use super::profile::{
    Abscissa, Lines, LoadedProfile, MAX_PROFILE_BYTES, ProfileError, ProfileRoad, ProfileSamples,
    SampleSink, open_data_file,
};
use std::io::BufRead;
use std::path::Path;

/// Which longitudinal cut of the grid to take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CrgTrack {
    /// The cut on the reference line, v = 0.
    Centre,
    /// The cut at lateral position `v_m` [m] (left positive), which must be a column of the
    /// grid (within 1 um).
    AtV {
        /// Lateral position [m].
        v_m: f64,
    },
}

/// Why an OpenCRG track cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum CrgError {
    /// A rule of the format (or of this reader) broken at a line (0: the file as a whole).
    #[error("OpenCRG file {file}, line {line}: {rule}")]
    Format {
        /// The file.
        file: String,
        /// 1-based line, 0 for the whole file.
        line: u64,
        /// What is wrong and what is allowed.
        rule: String,
    },
    /// The requested track is not a column of the grid.
    #[error("OpenCRG file {file}: no long section at v = {v_m} m; the grid has v = {available} m")]
    NoTrack {
        /// The file.
        file: String,
        /// The v asked for [m].
        v_m: f64,
        /// The columns' v, listed.
        available: String,
    },
    /// Reading the file, its size, or the track as a profile failed.
    #[error(transparent)]
    Profile(#[from] ProfileError),
}

/// The long sections of an OpenCRG grid, as read.
#[derive(Debug, Clone, PartialEq)]
pub struct CrgGrid {
    /// u of the first row [m].
    pub start_u_m: f64,
    /// Spacing of the rows along u [m].
    pub increment_u_m: f64,
    /// Lateral position of each long section [m], in column order.
    pub v_m: Vec<f64>,
    /// Heights [m], `rows[r][c]` for row r and long section c (NaN where missing).
    pub rows: Vec<Vec<f64>>,
    /// Line of each row's first record.
    pub row_lines: Vec<u64>,
}

/// One data column as the `$KD_DEFINITION` section declares it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Channel {
    /// Reference-line heading: not a height, skipped.
    Heading,
    /// Long section at an explicit v [m].
    AtV(f64),
    /// The N-th long section (1-based), placed by the road parameters.
    Index(usize),
}

const HEADER_RECORD_BYTES: usize = 72;
const DATA_RECORD_BYTES: usize = 80;

impl CrgGrid {
    /// Parses an OpenCRG text file (module docs) with every long section; `file` names it in
    /// messages. (A road reads one track, streaming: [`ProfileRoad::from_crg_file`].)
    pub fn parse(file: &str, bytes: &[u8]) -> Result<Self, CrgError> {
        let mut lines = Lines::new(bytes, file, MAX_PROFILE_BYTES);
        let header = Header::read(&mut lines)?;
        let mut rows = Vec::new();
        let mut row_lines = Vec::new();
        header.read_data(&mut lines, |line, row| {
            rows.push(header.columns.iter().map(|&(k, _)| row[k]).collect());
            row_lines.push(line);
            Ok(())
        })?;
        Ok(CrgGrid {
            start_u_m: header.start_u_m,
            increment_u_m: header.increment_u_m,
            v_m: header.columns.iter().map(|&(_, v)| v).collect(),
            rows,
            row_lines,
        })
    }
}

/// An OpenCRG header as read: what the data rows hold.
struct Header {
    /// The file, for messages.
    file: String,
    /// u of the first row [m].
    start_u_m: f64,
    /// Spacing of the rows along u [m].
    increment_u_m: f64,
    /// `REFERENCE_LINE_END_U` [m] and its line, when given.
    end_u: Option<(f64, u64)>,
    /// `LRFI` or `LDFI`.
    format: &'static str,
    /// Data channels of a row (the heading and the long sections).
    channels: usize,
    /// (data column, v [m]) of each long section.
    columns: Vec<(usize, f64)>,
}

impl Header {
    /// Reads the header, up to and including its `$$` line, and checks it.
    fn read<R: BufRead>(lines: &mut Lines<R>) -> Result<Self, CrgError> {
        let file = lines.file().to_owned();
        let fail = |line: u64, rule: String| CrgError::Format {
            file: file.clone(),
            line,
            rule,
        };

        // --- header
        let mut section: Option<String> = None;
        let mut seen: Vec<String> = Vec::new();
        let mut params: Vec<(String, f64, u64)> = Vec::new();
        let mut format: Option<(&'static str, u64)> = None;
        let mut channels: Vec<(Channel, u64)> = Vec::new();
        let mut separator = false;
        while let Some((n, raw)) = lines.next_line()? {
            let raw = std::str::from_utf8(raw)
                .map_err(|e| fail(n, format!("not ASCII/UTF-8 text ({e})")))?;
            if raw.starts_with("$$") {
                separator = true;
                break;
            }
            if raw.starts_with('*') {
                continue;
            }
            let record = truncate(raw, HEADER_RECORD_BYTES);
            let content = record.split('!').next().unwrap_or("").trim_end();
            if let Some(rest) = content.strip_prefix('$') {
                let keyword: String = rest
                    .trim()
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect::<String>()
                    .to_ascii_uppercase();
                if keyword.is_empty() || !keyword.starts_with(|c: char| c.is_ascii_alphabetic()) {
                    section = None; // `$` alone (or `$!...`): the section ends
                    continue;
                }
                if seen.contains(&keyword) {
                    return Err(fail(n, format!("section `${keyword}` appears twice")));
                }
                match keyword.as_str() {
                    "CT" | "ROAD_CRG" | "KD_DEFINITION" | "ROAD_CRG_OPTS" | "ROAD_CRG_MPRO" => {}
                    "ROAD_CRG_MODS" | "ROAD_CRG_FILE" => {
                        return Err(fail(
                            n,
                            format!(
                                "section `${keyword}` is not supported (modifiers and file \
                                 references change the data); apply it with the OpenCRG tools \
                                 and write the result out"
                            ),
                        ));
                    }
                    _ => {
                        return Err(fail(
                            n,
                            format!(
                                "unknown section `${keyword}`: must be one of $CT, $ROAD_CRG, \
                                 $KD_DEFINITION, $ROAD_CRG_OPTS, $ROAD_CRG_MPRO"
                            ),
                        ));
                    }
                }
                seen.push(keyword.clone());
                section = Some(keyword);
                continue;
            }
            let content = content.trim();
            match section.as_deref() {
                Some("CT") | Some("ROAD_CRG_OPTS") | Some("ROAD_CRG_MPRO") => {}
                _ if content.is_empty() => {}
                None => {
                    return Err(fail(
                        n,
                        format!("`{content}` is outside a section (`$KEYWORD` ... `$`)"),
                    ));
                }
                Some("ROAD_CRG") => {
                    let Some((key, value)) = content.split_once('=') else {
                        return Err(fail(n, format!("`{content}` must be `KEY = value`")));
                    };
                    let key = key.trim().to_ascii_uppercase();
                    let value = parse_number(value.trim()).ok_or_else(|| {
                        fail(n, format!("`{key}` = `{}` is not a number", value.trim()))
                    })?;
                    if params.iter().any(|(k, _, _)| *k == key) {
                        return Err(fail(n, format!("`{key}` is given twice")));
                    }
                    params.push((key, value, n));
                }
                Some(_) => {
                    // $KD_DEFINITION
                    if let Some(code) = content.strip_prefix("#:") {
                        let code = code.trim().to_ascii_uppercase();
                        format = Some(match code.as_str() {
                            "LRFI" => ("LRFI", n),
                            "LDFI" => ("LDFI", n),
                            "KRBI" | "KDBI" => {
                                return Err(fail(
                                    n,
                                    format!(
                                        "format `#:{code}` is binary; this reader reads the text \
                                         formats LRFI and LDFI (convert with the OpenCRG tools)"
                                    ),
                                ));
                            }
                            _ => {
                                return Err(fail(
                                    n,
                                    format!(
                                        "format `#:{code}` must be one of LRFI, LDFI, KRBI, KDBI"
                                    ),
                                ));
                            }
                        });
                    } else if content.starts_with("U:") {
                        // virtual channel: derived data, ignored as the standard allows
                    } else if let Some(def) = content.strip_prefix("D:") {
                        channels.push((parse_channel(def).map_err(|rule| fail(n, rule))?, n));
                    } else {
                        return Err(fail(
                            n,
                            format!(
                                "`{content}` in $KD_DEFINITION must start with `#:`, `D:` or `U:`"
                            ),
                        ));
                    }
                }
            }
        }
        if !separator {
            return Err(fail(
                0,
                "no `$$$$` line ending the header: the file has no road data".into(),
            ));
        }

        // --- road parameters
        let param = |key: &str| {
            params
                .iter()
                .find(|(k, _, _)| k == key)
                .map(|(_, v, n)| (*v, *n))
        };
        let known = [
            "REFERENCE_LINE_START_U",
            "REFERENCE_LINE_END_U",
            "REFERENCE_LINE_INCREMENT",
            "LONG_SECTION_V_RIGHT",
            "LONG_SECTION_V_LEFT",
            "LONG_SECTION_V_INCREMENT",
        ];
        let sloped = [
            "REFERENCE_LINE_START_S",
            "REFERENCE_LINE_END_S",
            "REFERENCE_LINE_START_B",
            "REFERENCE_LINE_END_B",
        ];
        let placement = [
            "REFERENCE_LINE_START_X",
            "REFERENCE_LINE_START_Y",
            "REFERENCE_LINE_END_X",
            "REFERENCE_LINE_END_Y",
            "REFERENCE_LINE_OFFSET_X",
            "REFERENCE_LINE_OFFSET_Y",
            "REFERENCE_LINE_START_PHI",
            "REFERENCE_LINE_END_PHI",
            "REFERENCE_LINE_OFFSET_PHI",
            "REFERENCE_LINE_START_Z",
            "REFERENCE_LINE_END_Z",
            "REFERENCE_LINE_OFFSET_Z",
            "REFERENCE_LINE_START_LON",
            "REFERENCE_LINE_START_LAT",
            "REFERENCE_LINE_END_LON",
            "REFERENCE_LINE_END_LAT",
            "REFERENCE_LINE_START_ALT",
            "REFERENCE_LINE_END_ALT",
        ];
        for (key, value, n) in &params {
            if sloped.contains(&key.as_str()) {
                if *value != 0.0 {
                    return Err(fail(
                        *n,
                        format!(
                            "`{key}` = {value}: a sloped or banked reference line is not \
                             supported (it changes the heights along the road); must be 0"
                        ),
                    ));
                }
            } else if !known.contains(&key.as_str()) && !placement.contains(&key.as_str()) {
                return Err(fail(
                    *n,
                    format!("unknown road parameter `{key}` in $ROAD_CRG"),
                ));
            }
        }
        let Some((increment_u_m, inc_line)) = param("REFERENCE_LINE_INCREMENT") else {
            return Err(fail(
                0,
                "$ROAD_CRG must define `REFERENCE_LINE_INCREMENT` (the row spacing along u [m])"
                    .into(),
            ));
        };
        if !(increment_u_m > 0.0 && increment_u_m.is_finite()) {
            return Err(fail(
                inc_line,
                format!("`REFERENCE_LINE_INCREMENT` = {increment_u_m} must be finite and > 0 m"),
            ));
        }
        let start_u_m = param("REFERENCE_LINE_START_U").map_or(0.0, |(v, _)| v);

        // --- channels
        let Some((format, _)) = format else {
            return Err(fail(
                0,
                "$KD_DEFINITION has no `#:` format line, so the data are KRBI \
                               (binary), which this reader does not read; use LRFI or LDFI"
                    .into(),
            ));
        };
        if channels.is_empty() {
            return Err(fail(0, "$KD_DEFINITION defines no `D:` channel".into()));
        }
        let explicit = channels.iter().any(|(c, _)| matches!(c, Channel::AtV(_)));
        let indexed = channels
            .iter()
            .find(|(c, _)| matches!(c, Channel::Index(_)));
        if let (true, Some((_, n))) = (explicit, indexed) {
            return Err(fail(
                *n,
                "`long section N` and `long section at v = X` forms are mixed; use one".into(),
            ));
        }
        let mut columns: Vec<(usize, f64)> = Vec::new(); // (data column, v)
        for (k, (channel, n)) in channels.iter().enumerate() {
            let v = match channel {
                Channel::Heading => continue,
                Channel::AtV(v) => *v,
                Channel::Index(i) => {
                    let (Some((right, _)), Some((inc, _))) = (
                        param("LONG_SECTION_V_RIGHT"),
                        param("LONG_SECTION_V_INCREMENT"),
                    ) else {
                        return Err(fail(*n, "`long section N` needs `LONG_SECTION_V_RIGHT` and `LONG_SECTION_V_INCREMENT` in $ROAD_CRG".into()));
                    };
                    right + (*i as f64 - 1.0) * inc
                }
            };
            columns.push((k, v));
        }
        if columns.is_empty() {
            return Err(fail(
                0,
                "$KD_DEFINITION defines no long section (heights)".into(),
            ));
        }

        Ok(Header {
            file: file.clone(),
            start_u_m,
            increment_u_m,
            end_u: param("REFERENCE_LINE_END_U"),
            format,
            channels: channels.len(),
            columns,
        })
    }

    /// Reads the data rows after the header, passing each row's values (one per channel, NaN
    /// where missing) and the line of its first record to `row`; returns the number of rows.
    fn read_data<R: BufRead>(
        &self,
        lines: &mut Lines<R>,
        mut row_values: impl FnMut(u64, &[f64]) -> Result<(), CrgError>,
    ) -> Result<usize, CrgError> {
        let fail = |line: u64, rule: String| CrgError::Format {
            file: self.file.clone(),
            line,
            rule,
        };
        let format = self.format;
        let (start_u_m, increment_u_m) = (self.start_u_m, self.increment_u_m);
        let (width, per_record) = if format == "LRFI" { (10, 8) } else { (20, 4) };
        let records_per_row = self.channels.div_ceil(per_record);
        let mut rows = 0;
        let mut row: Vec<f64> = Vec::with_capacity(self.channels);
        let mut row_line = 0;
        let mut blank_at: Option<u64> = None;
        while let Some((n, record)) = lines.next_line()? {
            let Ok(record) = std::str::from_utf8(record) else {
                return Err(fail(
                    n,
                    format!(
                        "a data record must be ASCII and at most {DATA_RECORD_BYTES} characters"
                    ),
                ));
            };
            if record.trim().is_empty() {
                blank_at.get_or_insert(n);
                continue;
            }
            if let Some(b) = blank_at {
                return Err(fail(b, "empty record inside the road data".into()));
            }
            if !record.is_ascii() || record.len() > DATA_RECORD_BYTES {
                return Err(fail(
                    n,
                    format!(
                        "a data record must be ASCII and at most {DATA_RECORD_BYTES} characters"
                    ),
                ));
            }
            if row.is_empty() {
                row_line = n;
            }
            let expected = (self.channels - row.len()).min(per_record);
            let used = record.trim_end();
            if used.len() <= (expected - 1) * width || used.len() > expected * width {
                return Err(fail(
                    n,
                    format!(
                        "record holds {} characters, but {expected} field(s) of {width} \
                         ({format}) need {}..={}",
                        used.len(),
                        (expected - 1) * width + 1,
                        expected * width
                    ),
                ));
            }
            for k in 0..expected {
                let field = &used[k * width..((k + 1) * width).min(used.len())];
                let text = field.trim();
                let value = if text.starts_with('*') {
                    f64::NAN
                } else {
                    parse_number(text).ok_or_else(|| {
                        fail(
                            n,
                            format!(
                                "field {} `{text}` is not a number (or a `*` placeholder)",
                                k + 1
                            ),
                        )
                    })?
                };
                row.push(value);
            }
            if row.len() == self.channels {
                row_values(row_line, &row)?;
                rows += 1;
                row.clear();
            }
        }
        if !row.is_empty() {
            return Err(fail(
                row_line,
                format!(
                    "the last row is cut short: {} of {} values ({records_per_row} record(s) per row)",
                    row.len(),
                    self.channels
                ),
            ));
        }
        if let Some((end_u, n)) = self.end_u {
            let steps = (end_u - start_u_m) / increment_u_m;
            if (steps + 1.0 - rows as f64).abs() > 1e-6 * (steps.abs() + 1.0) {
                return Err(fail(
                    n,
                    format!(
                        "`REFERENCE_LINE_END_U` = {end_u} implies {} rows from u = {start_u_m} \
                         every {increment_u_m} m, but the data has {}",
                        steps + 1.0,
                        rows
                    ),
                ));
            }
        }
        Ok(rows)
    }
}

/// The index in `v_m` of the long section `track` asks for (within 1 um).
fn find_track(file: &str, v_m: &[f64], track: CrgTrack) -> Result<usize, CrgError> {
    let want = match track {
        CrgTrack::Centre => 0.0,
        CrgTrack::AtV { v_m } => v_m,
    };
    v_m.iter()
        .position(|v| (v - want).abs() <= 1e-6)
        .ok_or_else(|| CrgError::NoTrack {
            file: file.to_owned(),
            v_m: want,
            available: v_m
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// The error of a missing value (`*`) on the track at `v_m`, on `line`.
fn missing_on_track(file: &str, line: u64, v_m: f64) -> CrgError {
    CrgError::Format {
        file: file.to_owned(),
        line,
        rule: format!(
            "the long section at v = {v_m} m is missing here (`*` placeholder); the track must \
             be defined along the whole road"
        ),
    }
}

impl CrgGrid {
    /// The samples of one long section, u as distance (`x_m`); refuses a track with a missing
    /// value.
    pub fn track(&self, file: &str, track: CrgTrack) -> Result<ProfileSamples, CrgError> {
        let column = find_track(file, &self.v_m, track)?;
        let mut heights_m = Vec::with_capacity(self.rows.len());
        for (row, &line) in self.rows.iter().zip(&self.row_lines) {
            let z = row[column];
            if z.is_nan() {
                return Err(missing_on_track(file, line, self.v_m[column]));
            }
            heights_m.push(z);
        }
        Ok(ProfileSamples {
            abscissa: Abscissa::DistanceM,
            positions: (0..self.rows.len())
                .map(|r| self.start_u_m + r as f64 * self.increment_u_m)
                .collect(),
            heights_m,
            lines: self.row_lines.clone(),
        })
    }
}

impl ProfileRoad {
    /// Reads one track of an OpenCRG text file (LRFI/LDFI) as a profile played back at
    /// `speed_m_s` [m/s] with a fade-in of `fade_in_s` [s] (0 for none); the file rules, the
    /// size cap, the profile rules and the spacing warning are those of a CSV profile. The file
    /// is read one record at a time and only the track's heights are kept, so memory holds
    /// 16 bytes a row (the time and the height), whatever the width of the grid.
    pub fn from_crg_file(
        path: &Path,
        track: CrgTrack,
        speed_m_s: f64,
        fade_in_s: f64,
    ) -> Result<LoadedProfile, CrgError> {
        let file = path.display().to_string();
        read_track(open_data_file(path, &file)?, track, speed_m_s, fade_in_s)
    }

    /// [`Self::from_crg_file`] on the file's contents; `file` names it in messages.
    pub fn from_crg_bytes(
        file: &str,
        bytes: &[u8],
        track: CrgTrack,
        speed_m_s: f64,
        fade_in_s: f64,
    ) -> Result<LoadedProfile, CrgError> {
        let lines = Lines::new(bytes, file, MAX_PROFILE_BYTES);
        read_track(lines, track, speed_m_s, fade_in_s)
    }
}

/// One track of the OpenCRG file of `lines` as a road, streamed into a [`SampleSink`].
fn read_track<R: BufRead>(
    mut lines: Lines<R>,
    track: CrgTrack,
    speed_m_s: f64,
    fade_in_s: f64,
) -> Result<LoadedProfile, CrgError> {
    let header = Header::read(&mut lines)?;
    let file = header.file.as_str();
    let v_m: Vec<f64> = header.columns.iter().map(|&(_, v)| v).collect();
    let (column, v_m) = {
        let k = find_track(file, &v_m, track)?;
        (header.columns[k].0, v_m[k])
    };
    let mut sink = SampleSink::new(file, Abscissa::DistanceM, Some(speed_m_s), fade_in_s)?;
    let mut r = 0usize;
    header.read_data(&mut lines, |line, row| {
        let z = row[column];
        if z.is_nan() {
            return Err(missing_on_track(file, line, v_m));
        }
        let u_m = header.start_u_m + r as f64 * header.increment_u_m;
        r += 1;
        Ok(sink.push(u_m, z, line)?)
    })?;
    Ok(sink.finish()?)
}

/// The first `max` bytes of a header record (fewer if that would split a character).
fn truncate(line: &str, max: usize) -> &str {
    if line.len() <= max {
        return line;
    }
    let mut end = max;
    while !line.is_char_boundary(end) {
        end -= 1;
    }
    &line[..end]
}

/// A number in fixpoint or scientific form, with `E` or Fortran's `D` exponent.
fn parse_number(text: &str) -> Option<f64> {
    let normal: String = text
        .chars()
        .map(|c| if c == 'D' || c == 'd' { 'E' } else { c })
        .collect();
    // only digits, signs, a point and an exponent: no `inf`, `nan`
    if normal.is_empty()
        || !normal
            .chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '+' | '-' | '.' | 'E' | 'e'))
    {
        return None;
    }
    normal.parse().ok()
}

/// A `D:` channel definition, `name,unit`.
fn parse_channel(def: &str) -> Result<Channel, String> {
    let Some((name, unit)) = def.rsplit_once(',') else {
        return Err(format!("channel `D:{def}` must be `D:name,unit`"));
    };
    let name = name
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_ascii_lowercase();
    let unit = unit.trim();
    let need_unit = |want: &str, channel: Channel| {
        if unit.eq_ignore_ascii_case(want) {
            Ok(channel)
        } else {
            Err(format!(
                "channel `{name}` has unit `{unit}`, must be `{want}`"
            ))
        }
    };
    if name == "reference line phi" {
        return need_unit("rad", Channel::Heading);
    }
    if name == "reference line slope" || name == "reference line banking" {
        return Err(format!(
            "channel `{name}` is not supported: a sloped or banked reference line changes the \
             heights along the road"
        ));
    }
    if let Some(rest) = name.strip_prefix("long section at v") {
        let v = rest
            .trim()
            .strip_prefix('=')
            .and_then(|x| parse_number(x.trim()))
            .ok_or_else(|| format!("channel `{name}` must be `long section at v = X,m`"))?;
        return need_unit("m", Channel::AtV(v));
    }
    if let Some(rest) = name.strip_prefix("long section ") {
        let i: usize = rest
            .trim()
            .parse()
            .ok()
            .filter(|&i| i >= 1)
            .ok_or_else(|| format!("channel `{name}`: N in `long section N` must be 1, 2, ..."))?;
        return need_unit("m", Channel::Index(i));
    }
    Err(format!(
        "unknown channel `{name}`: must be `reference line phi,rad`, `long section at v = X,m` \
         or `long section N,m`"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::Road;

    /// A small LRFI grid written for the test: 10 channels (the heading and 9 long sections at
    /// v = -2..2 every 0.5 m), so each row wraps onto a second record; 4 rows 0.5 m apart.
    /// Fields touch (`-0.0200000` after a 10-character field), one uses a `D` exponent, the
    /// outer sections have missing values. The centre track (section 5) is 0.01, 0.03, -0.02,
    /// 0.05 m.
    const LRFI: &str = "\
$CT                                  ! comment text block
test grid for susp: 2 m either side, 4 rows
$
$ROAD_CRG                            ! road parameters
REFERENCE_LINE_START_U   = 10.0
REFERENCE_LINE_END_U     = 11.5
REFERENCE_LINE_INCREMENT = 0.5
REFERENCE_LINE_START_X   = 100.0
LONG_SECTION_V_RIGHT     = -2.0
LONG_SECTION_V_LEFT      = 2.0
LONG_SECTION_V_INCREMENT = 0.5
$!*******************************************************************
$KD_Definition
#:LRFI
U:reference line u,m,10,0.5
D:reference line phi,rad
D:long section 1,m
D:long section 2,m
D:long section 3,m
D:long section 4,m
D:long section 5,m
D:long section 6,m
D:long section 7,m
D:long section 8,m
D:long section 9,m
$
* data: 10 channels, 8 per record
$$$$$$$$10$$$$$$$$20$$$$$$$$30$$$$$$$$40$$$$$$$$50$$$$$$$$60$$$$$$$$70$$$$$$$$80
 *missing* *missing* 0.0000000 0.0000000 0.0000000 0.0100000 0.0000000 0.0000000
 0.0000000 *missing*
 0.0000000 0.1000000 0.0000000 0.0000000 0.0000000 3.000D-02 0.0000000 0.0000000
 0.0000000 0.2000000
 0.0000000 0.1000000 0.0000000 0.0000000 0.0000000-0.0200000 0.0000000 0.0000000
 0.0000000 0.2000000
 0.0000000 0.1000000 0.0000000 0.0000000 0.0000000 0.0500000 0.0000000 0.0000000
 0.0000000 0.2000000
";

    #[test]
    fn lrfi_grid_reads_with_wrapped_rows_touching_fields_and_placeholders() {
        let g = CrgGrid::parse("t.crg", LRFI.as_bytes()).unwrap();
        assert_eq!(g.v_m, [-2.0, -1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5, 2.0]);
        assert_eq!((g.start_u_m, g.increment_u_m), (10.0, 0.5));
        assert_eq!(g.rows.len(), 4);
        assert_eq!(g.row_lines, [29, 31, 33, 35]);
        assert!(g.rows[0][0].is_nan() && g.rows[0][8].is_nan());
        assert_eq!(g.rows[1][0], 0.1);
        assert_eq!(g.rows[3][8], 0.2);
        let t = g.track("t.crg", CrgTrack::Centre).unwrap();
        assert_eq!(t.positions, [10.0, 10.5, 11.0, 11.5]);
        assert_eq!(t.heights_m, [0.01, 0.03, -0.02, 0.05]);
        let left = g.track("t.crg", CrgTrack::AtV { v_m: 2.0 });
        assert!(
            left.unwrap_err()
                .to_string()
                .contains("line 29: the long section at v = 2 m is missing")
        );
        let e = g.track("t.crg", CrgTrack::AtV { v_m: 0.25 }).unwrap_err();
        assert!(
            e.to_string()
                .contains("no long section at v = 0.25 m; the grid has v = -2, -1.5"),
            "{e}"
        );

        // as a road at 5 m/s: u from 10 m is t from 0, heights from the first
        let p = ProfileRoad::from_crg_bytes("t.crg", LRFI.as_bytes(), CrgTrack::Centre, 5.0, 0.0)
            .unwrap();
        assert_eq!(p.road.duration_s(), 0.3);
        assert!((p.road.height(0.1) - 0.02).abs() < 1e-15);
        assert!((p.road.height(0.15) - (0.02 - 0.025)).abs() < 1e-15);
        assert!((p.road.height(1.0) - 0.04).abs() < 1e-15);
        // 0.5 m rows at 5 m/s: coarser than 5 / 100 = 0.05 m
        assert_eq!(p.warnings.len(), 1);
    }

    #[test]
    fn a_file_streams_the_track_the_grid_gives_and_refuses_what_is_not_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.crg");
        std::fs::write(&path, LRFI).unwrap();
        let track = CrgTrack::AtV { v_m: -1.5 };
        let streamed = ProfileRoad::from_crg_file(&path, track, 5.0, 0.0).unwrap();
        let grid = CrgGrid::parse("t.crg", LRFI.as_bytes()).unwrap();
        let samples = grid.track("t.crg", track).unwrap();
        let built = ProfileRoad::from_samples("t.crg", &samples, Some(5.0), 0.0).unwrap();
        assert_eq!(streamed.road, built.road);
        assert_eq!(streamed.warnings.len(), built.warnings.len());
        // a missing value on the streamed track names its line, as the grid's track does
        let e = ProfileRoad::from_crg_file(&path, CrgTrack::AtV { v_m: 2.0 }, 5.0, 0.0);
        assert!(
            e.unwrap_err()
                .to_string()
                .contains("line 29: the long section at v = 2 m is missing")
        );
        let e = ProfileRoad::from_crg_file(Path::new("/dev/zero"), track, 5.0, 0.0).unwrap_err();
        assert!(
            e.to_string()
                .contains("a character device, not a regular file"),
            "{e}"
        );
    }

    #[test]
    fn ldfi_with_explicit_positions_reads() {
        let text = "\
$ROAD_CRG
REFERENCE_LINE_INCREMENT = 0.01
$
$KD_DEFINITION
#:LDFI
D:long section at v = -0.500,m
D:long section at v =  0.000,m
$
$$$$
 1.0000000000000E-03-2.5000000000000E-03
 2.0000000000000E-03 1.2500000000000D-03
        0.0000000000        0.0000000000
";
        let p = ProfileRoad::from_crg_bytes("d.crg", text.as_bytes(), CrgTrack::Centre, 1.0, 0.0)
            .unwrap();
        assert!(p.warnings.is_empty());
        assert!((p.road.height(0.01) - 3.75e-3).abs() < 1e-17);
        assert!((p.road.height(0.02) - 2.5e-3).abs() < 1e-17);
        let side = ProfileRoad::from_crg_bytes(
            "d.crg",
            text.as_bytes(),
            CrgTrack::AtV { v_m: -0.5 },
            1.0,
            0.0,
        )
        .unwrap();
        assert!((side.road.height(0.005) - 0.5e-3).abs() < 1e-17);
        assert!(side.road.height(0.015).abs() < 1e-17);
    }

    /// Every refusal names the line and the rule.
    #[test]
    fn every_unsupported_or_broken_file_is_refused_with_its_line() {
        let edit = |from: &str, to: &str| {
            assert!(LRFI.contains(from), "{from}");
            LRFI.replacen(from, to, 1)
        };
        let cases: Vec<(String, &str)> = vec![
            (
                edit("#:LRFI", "#:KRBI"),
                "line 14: format `#:KRBI` is binary",
            ),
            (
                edit("#:LRFI", "#:XYZW"),
                "line 14: format `#:XYZW` must be one of",
            ),
            (
                edit("#:LRFI\n", ""),
                "line 0: $KD_DEFINITION has no `#:` format line",
            ),
            (
                edit("D:long section 9,m", "D:reference line slope,m/m"),
                "line 25: channel `reference line slope` is not supported",
            ),
            (
                edit("D:long section 9,m", "D:friction,-"),
                "line 25: unknown channel `friction`",
            ),
            (
                edit("D:long section 9,m", "D:long section 9,mm"),
                "line 25: channel `long section 9` has unit `mm`, must be `m`",
            ),
            (
                edit("D:long section 9,m", "D:long section at v = 2.0,m"),
                "line 17: `long section N` and `long section at v = X` forms are mixed",
            ),
            (
                edit(
                    "REFERENCE_LINE_START_X   = 100.0",
                    "REFERENCE_LINE_START_S   = 0.01",
                ),
                "line 8: `REFERENCE_LINE_START_S` = 0.01: a sloped or banked",
            ),
            (
                edit("REFERENCE_LINE_START_X   = 100.0", "REFERENCE_LINE_FOO = 1"),
                "line 8: unknown road parameter `REFERENCE_LINE_FOO`",
            ),
            (
                edit(
                    "REFERENCE_LINE_INCREMENT = 0.5",
                    "REFERENCE_LINE_INCREMENT = -0.5",
                ),
                "line 7: `REFERENCE_LINE_INCREMENT` = -0.5 must be finite and > 0 m",
            ),
            (
                edit("REFERENCE_LINE_INCREMENT = 0.5\n", ""),
                "must define `REFERENCE_LINE_INCREMENT`",
            ),
            (
                edit(
                    "REFERENCE_LINE_END_U     = 11.5",
                    "REFERENCE_LINE_END_U     = 12.0",
                ),
                "line 6: `REFERENCE_LINE_END_U` = 12 implies 5 rows",
            ),
            (
                edit(
                    "REFERENCE_LINE_END_U     = 11.5",
                    "REFERENCE_LINE_END_U     = eleven",
                ),
                "line 6: `REFERENCE_LINE_END_U` = `eleven` is not a number",
            ),
            (
                edit(
                    "REFERENCE_LINE_START_X   = 100.0",
                    "REFERENCE_LINE_INCREMENT = 0.5",
                ),
                "line 8: `REFERENCE_LINE_INCREMENT` is given twice",
            ),
            (
                edit("$ROAD_CRG ", "$ROAD_CRG_MODS "),
                "line 4: section `$ROAD_CRG_MODS` is not supported",
            ),
            (
                edit("$ROAD_CRG ", "$ROAD_STUFF "),
                "line 4: unknown section `$ROAD_STUFF`",
            ),
            (
                edit("$ROAD_CRG ", "$CT "),
                "line 4: section `$CT` appears twice",
            ),
            (
                edit("* data", "stray text"),
                "line 27: `stray text: 10 channels, 8 per record` is outside a section",
            ),
            (
                edit(" 0.0000000-0.0200000", " 0.0000000-0.02x0000"),
                "line 33: field 6 `-0.02x0000` is not a number",
            ),
            (
                edit(
                    "0.0000000 0.2000000\n 0.0000000 0.1000000 0.0000000 0.0000000 0.0000000-",
                    "0.0000000\n 0.0000000 0.1000000 0.0000000 0.0000000 0.0000000-",
                ),
                "line 32: record holds 10 characters, but 2 field(s) of 10 (LRFI) need 11..=20",
            ),
            (
                edit(
                    " 0.0000000 0.2000000\n 0.0000000 0.1000000 0.0000000 0.0000000 0.0000000-",
                    " 0.0000000 0.2000000\n\n 0.0000000 0.1000000 0.0000000 0.0000000 0.0000000-",
                ),
                "line 33: empty record inside the road data",
            ),
            (
                LRFI[..LRFI.len() - 21].to_owned(),
                "line 35: the last row is cut short: 8 of 10 values",
            ),
            (
                LRFI[..LRFI.find("$$$$").unwrap()].to_owned(),
                "line 0: no `$$$$` line ending the header",
            ),
        ];
        for (text, want) in cases {
            let e =
                ProfileRoad::from_crg_bytes("t.crg", text.as_bytes(), CrgTrack::Centre, 5.0, 0.0)
                    .unwrap_err();
            let msg = e.to_string();
            assert!(msg.starts_with("OpenCRG file t.crg"), "{msg}");
            assert!(msg.contains(want), "want {want:?}\n got {msg}");
        }
        // the profile rules apply to the track: a missing centre value
        let holed = LRFI.replacen(" 3.000D-02", " *missing*", 1);
        let e = ProfileRoad::from_crg_bytes("t.crg", holed.as_bytes(), CrgTrack::Centre, 5.0, 0.0)
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("line 31: the long section at v = 0 m is missing"),
            "{e}"
        );
        let e = ProfileRoad::from_crg_bytes("t.crg", LRFI.as_bytes(), CrgTrack::Centre, 0.0, 0.0)
            .unwrap_err();
        assert!(
            e.to_string().contains("must be finite and in (0, 100] m/s"),
            "{e}"
        );
    }

    #[test]
    fn header_records_are_cut_at_72_characters_and_comments_dropped() {
        // a value past column 72 is ignored, so the increment reads 0.5, not 0.55
        let long = format!("REFERENCE_LINE_INCREMENT = 0.5{}5", " ".repeat(72 - 30));
        let text = LRFI.replacen("REFERENCE_LINE_INCREMENT = 0.5", &long, 1);
        let g = CrgGrid::parse("t.crg", text.as_bytes()).unwrap();
        assert_eq!(g.increment_u_m, 0.5);
        let crlf = LRFI.replace('\n', "\r\n");
        // (compared as text: NaN placeholders are not equal to themselves)
        assert_eq!(
            format!("{:?}", CrgGrid::parse("t.crg", crlf.as_bytes()).unwrap()),
            format!("{:?}", CrgGrid::parse("t.crg", LRFI.as_bytes()).unwrap())
        );
    }
}
