//! The profile's CSV: reading it line by line (with a size cap and the rules of the module
//! documentation), writing a road as one, and the example file of `configs/`; the line reader
//! and the opening of a data file are shared with the OpenCRG reader.

use super::*;
use std::fs::File;
use std::io::{BufRead, BufReader};

/// Opens a data file (a profile CSV or an OpenCRG file) for [`Lines`]: it must be a regular
/// file (a FIFO or a device could be read forever; it is refused before it is opened, so
/// opening a FIFO cannot block) of at most [`MAX_PROFILE_BYTES`] (refused from its size,
/// before a byte is read).
pub(crate) fn open_data_file(
    path: &Path,
    file: &str,
) -> Result<Lines<BufReader<File>>, ProfileError> {
    let read_err = |source| ProfileError::Read {
        file: file.to_owned(),
        source,
    };
    let not_a_file = |meta: &std::fs::Metadata| {
        (!meta.is_file()).then(|| ProfileError::NotAFile {
            file: file.to_owned(),
            kind: file_kind(meta.file_type()),
        })
    };
    if let Some(e) = not_a_file(&std::fs::metadata(path).map_err(read_err)?) {
        return Err(e);
    }
    let handle = File::open(path).map_err(read_err)?;
    // the file as opened, in case the path was replaced in between
    let meta = handle.metadata().map_err(read_err)?;
    if let Some(e) = not_a_file(&meta) {
        return Err(e);
    }
    if meta.len() > MAX_PROFILE_BYTES {
        return Err(ProfileError::TooLarge {
            file: file.to_owned(),
            cap_bytes: MAX_PROFILE_BYTES,
        });
    }
    Ok(Lines::new(
        BufReader::with_capacity(1 << 16, handle),
        file,
        MAX_PROFILE_BYTES,
    ))
}

/// What a file that is not a regular file is, for [`ProfileError::NotAFile`].
fn file_kind(kind: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_dir() {
        "a directory"
    } else if kind.is_fifo() {
        "a FIFO (named pipe)"
    } else if kind.is_char_device() {
        "a character device"
    } else if kind.is_block_device() {
        "a block device"
    } else if kind.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

/// The lines of a data file, read one at a time (so memory holds one line, not the file): each
/// without its LF or CRLF, numbered from 1, at most [`MAX_LINE_BYTES`] long, and at most
/// `cap_bytes` in all (the file's size is checked when it is opened, but a file can grow while
/// it is read).
pub(crate) struct Lines<R> {
    reader: R,
    file: String,
    cap_bytes: u64,
    read_bytes: u64,
    line: u64,
    buffer: Vec<u8>,
}

impl<R: BufRead> Lines<R> {
    /// Lines of `reader`; `file` names it in messages.
    pub(crate) fn new(reader: R, file: &str, cap_bytes: u64) -> Self {
        Self {
            reader,
            file: file.to_owned(),
            cap_bytes,
            read_bytes: 0,
            line: 0,
            buffer: Vec::new(),
        }
    }

    /// The file's name as given, for messages.
    pub(crate) fn file(&self) -> &str {
        &self.file
    }

    /// The next line and its 1-based number, `None` at the end of the file.
    pub(crate) fn next_line(&mut self) -> Result<Option<(u64, &[u8])>, ProfileError> {
        self.buffer.clear();
        let limit = MAX_LINE_BYTES as u64 + 1;
        let n = std::io::Read::take(self.reader.by_ref(), limit)
            .read_until(b'\n', &mut self.buffer)
            .map_err(|source| ProfileError::Read {
                file: self.file.clone(),
                source,
            })?;
        if n == 0 {
            return Ok(None);
        }
        self.line += 1;
        self.read_bytes += n as u64;
        if self.read_bytes > self.cap_bytes {
            return Err(ProfileError::TooLarge {
                file: self.file.clone(),
                cap_bytes: self.cap_bytes,
            });
        }
        let mut text = &self.buffer[..];
        if let Some(t) = text.strip_suffix(b"\n") {
            text = t.strip_suffix(b"\r").unwrap_or(t);
        } else if text.len() > MAX_LINE_BYTES {
            return Err(ProfileError::LineTooLong {
                file: self.file.clone(),
                line: self.line,
                max_bytes: MAX_LINE_BYTES,
            });
        }
        Ok(Some((self.line, text)))
    }
}

/// Reads a profile CSV's header (the first line that is not blank, after a UTF-8 byte-order
/// mark): which of the two accepted headers it is.
fn read_header<R: BufRead>(lines: &mut Lines<R>) -> Result<Abscissa, ProfileError> {
    let file = lines.file().to_owned();
    while let Some((line, bytes)) = lines.next_line()? {
        let bytes = if line == 1 {
            bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
        } else {
            bytes
        };
        let text = String::from_utf8_lossy(bytes);
        if text.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        return match fields[..] {
            ["x_m", "z_m"] => Ok(Abscissa::DistanceM),
            ["t_s", "z_m"] => Ok(Abscissa::TimeS),
            _ => Err(ProfileError::Header {
                file,
                line,
                found: fields.join(","),
            }),
        };
    }
    Err(ProfileError::TooFewRows { file, rows: 0 })
}

/// Reads a profile CSV's rows after its header, passing each row's two numbers and its line to
/// `row`: the field count and the number syntax are checked here, the values' rules by `row`.
fn read_rows<R: BufRead>(
    lines: &mut Lines<R>,
    abscissa: Abscissa,
    mut row: impl FnMut(f64, f64, u64) -> Result<(), ProfileError>,
) -> Result<(), ProfileError> {
    let columns = [abscissa.column(), "z_m"];
    let file = lines.file().to_owned();
    while let Some((line, bytes)) = lines.next_line()? {
        let text = String::from_utf8_lossy(bytes);
        if text.trim().is_empty() {
            continue;
        }
        let mut fields = text.split(',').map(str::trim);
        let given = [fields.next(), fields.next()];
        let extra = fields.count();
        if extra > 0 {
            return Err(ProfileError::ExtraColumn {
                file: file.clone(),
                line,
                fields: 2 + extra,
            });
        }
        let mut values = [0.0; 2];
        for (k, column) in columns.into_iter().enumerate() {
            // an empty last field is a missing column; an empty first one a bad number
            let Some(field) = given[k].filter(|f| k == 0 || !f.is_empty()) else {
                return Err(ProfileError::MissingColumn {
                    file: file.clone(),
                    line,
                    column,
                });
            };
            values[k] = field.parse::<f64>().map_err(|_| ProfileError::BadNumber {
                file: file.clone(),
                line,
                column,
                text: field.to_owned(),
            })?;
        }
        row(values[0], values[1], line)?;
    }
    Ok(())
}

/// Reads a profile CSV from `lines` into a road played back at `speed_m_s` with a fade-in of
/// `fade_in_s` [s]: the header, then the rows one at a time into a [`SampleSink`] (so memory
/// holds the samples, 16 bytes a row, not the file).
pub(crate) fn read_profile<R: BufRead>(
    mut lines: Lines<R>,
    speed_m_s: Option<f64>,
    fade_in_s: f64,
) -> Result<LoadedProfile, ProfileError> {
    let abscissa = read_header(&mut lines)?;
    let file = lines.file().to_owned();
    let mut sink = SampleSink::new(&file, abscissa, speed_m_s, fade_in_s)?;
    read_rows(&mut lines, abscissa, |p, z, line| sink.push(p, z, line))?;
    sink.finish()
}

/// Parses the CSV text of a profile into samples: the header, the field count and the number
/// syntax (the value rules are checked by [`ProfileRoad::from_samples`]). Lines end in LF or
/// CRLF; a UTF-8 byte-order mark is skipped; blank lines are skipped; quoting is not supported
/// (two numeric columns never need it).
pub fn parse_csv(file: &str, bytes: &[u8]) -> Result<ProfileSamples, ProfileError> {
    let mut lines = Lines::new(bytes, file, MAX_PROFILE_BYTES);
    let abscissa = read_header(&mut lines)?;
    let mut samples = ProfileSamples {
        abscissa,
        positions: Vec::new(),
        heights_m: Vec::new(),
        lines: Vec::new(),
    };
    read_rows(&mut lines, abscissa, |p, z, line| {
        samples.positions.push(p);
        samples.heights_m.push(z);
        samples.lines.push(line);
        Ok(())
    })?;
    Ok(samples)
}

/// Writes `rows` samples of `road` as an `x_m,z_m` profile: `x_i = i * spacing_m` (written
/// with 6 decimals, 1 um) and `z_i = road.height(x_i / speed_m_s)` at full precision (Rust's
/// shortest round-trip form), so reading the file back gives exactly the heights sampled.
pub fn write_profile_csv<W: Write, R: Road + ?Sized>(
    mut out: W,
    road: &R,
    speed_m_s: f64,
    spacing_m: f64,
    rows: usize,
) -> std::io::Result<()> {
    writeln!(out, "x_m,z_m")?;
    for i in 0..rows {
        let x_text = format!("{:.6}", i as f64 * spacing_m);
        // the height at the position the file states, not at the unrounded one
        let x_m: f64 = x_text.parse().expect("a formatted number parses");
        // + 0.0 writes a height of -0 as 0
        writeln!(out, "{x_text},{}", road.height(x_m / speed_m_s) + 0.0)?;
    }
    out.flush()
}

/// Seed of the random road the example profile `configs/road-profile-example.csv` is sampled
/// from (the other parameters are the random road's defaults: ISO 8608 class B level, 20 m/s).
pub const EXAMPLE_SEED: u64 = 17;
/// Sample spacing of the example profile [m] (half the 0.2 m the spacing rule asks at 20 m/s).
pub const EXAMPLE_SPACING_M: f64 = 0.1;
/// Rows of the example profile: 60 m of road, 3 s at 20 m/s.
pub const EXAMPLE_ROWS: usize = 601;

/// The text of `configs/road-profile-example.csv`: the default random road (fade-in 0.5 s
/// included, so it starts level) with seed [`EXAMPLE_SEED`], sampled every
/// [`EXAMPLE_SPACING_M`] over [`EXAMPLE_ROWS`] rows by [`write_profile_csv`]. A test
/// regenerates it and compares, so the file cannot drift from the code.
pub fn example_profile_csv() -> String {
    let params = crate::road::RandomRoadParams {
        seed: EXAMPLE_SEED,
        ..Default::default()
    };
    let length_s = (EXAMPLE_ROWS - 1) as f64 * EXAMPLE_SPACING_M / params.speed_m_s;
    let road =
        crate::road::RandomRoad::new(&params, length_s).expect("the default parameters are valid");
    let mut out = Vec::new();
    write_profile_csv(
        &mut out,
        &road,
        params.speed_m_s,
        EXAMPLE_SPACING_M,
        EXAMPLE_ROWS,
    )
    .expect("writing to memory cannot fail");
    String::from_utf8(out).expect("the profile is ASCII")
}
