//! The profile's CSV: reading it (with a size cap and the rules of the module documentation),
//! writing a road as one, and the example file of `configs/`.

use super::*;

/// Reads at most `MAX_PROFILE_BYTES + 1` bytes of `path`: enough to tell an oversized file
/// without reading all of it.
pub(crate) fn read_capped(path: &Path, file: &str) -> Result<Vec<u8>, ProfileError> {
    let read_err = |source| ProfileError::Read {
        file: file.to_owned(),
        source,
    };
    let handle = std::fs::File::open(path).map_err(read_err)?;
    let mut bytes = Vec::new();
    handle
        .take(MAX_PROFILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(read_err)?;
    if bytes.len() as u64 > MAX_PROFILE_BYTES {
        return Err(ProfileError::TooLarge {
            file: file.to_owned(),
            cap_bytes: MAX_PROFILE_BYTES,
        });
    }
    Ok(bytes)
}

/// Parses the CSV text of a profile into samples: the header, the field count and the number
/// syntax (the value rules are checked by [`ProfileRoad::from_samples`]). Lines end in LF or
/// CRLF; a UTF-8 byte-order mark is skipped; blank lines are skipped; quoting is not supported
/// (two numeric columns never need it).
pub fn parse_csv(file: &str, bytes: &[u8]) -> Result<ProfileSamples, ProfileError> {
    let err_file = || file.to_owned();
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut lines = bytes
        .split(|&b| b == b'\n')
        .enumerate()
        .map(|(i, l)| {
            (
                i as u64 + 1,
                String::from_utf8_lossy(l.strip_suffix(b"\r").unwrap_or(l)),
            )
        })
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((header_line, header)) = lines.next() else {
        return Err(ProfileError::TooFewRows {
            file: err_file(),
            rows: 0,
        });
    };
    let fields: Vec<&str> = header.split(',').map(str::trim).collect();
    let abscissa = match fields[..] {
        ["x_m", "z_m"] => Abscissa::DistanceM,
        ["t_s", "z_m"] => Abscissa::TimeS,
        _ => {
            return Err(ProfileError::Header {
                file: err_file(),
                line: header_line,
                found: fields.join(","),
            });
        }
    };
    let columns = [abscissa.column(), "z_m"];
    let mut samples = ProfileSamples {
        abscissa,
        positions: Vec::new(),
        heights_m: Vec::new(),
        lines: Vec::new(),
    };
    for (line, text) in lines {
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        if fields.len() > 2 {
            return Err(ProfileError::ExtraColumn {
                file: err_file(),
                line,
                fields: fields.len(),
            });
        }
        let mut values = [0.0; 2];
        for (k, column) in columns.into_iter().enumerate() {
            // an empty last field is a missing column; an empty first one a bad number
            let Some(&field) = fields.get(k).filter(|f| k == 0 || !f.is_empty()) else {
                return Err(ProfileError::MissingColumn {
                    file: err_file(),
                    line,
                    column,
                });
            };
            values[k] = field.parse::<f64>().map_err(|_| ProfileError::BadNumber {
                file: err_file(),
                line,
                column,
                text: field.to_owned(),
            })?;
        }
        samples.positions.push(values[0]);
        samples.heights_m.push(values[1]);
        samples.lines.push(line);
    }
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
