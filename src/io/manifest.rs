//! `manifest.toml`: the record of where every file of an output folder came from: the build
//! (`susp` version and commit), the command line, the resolved configuration in full
//! ([`Config::to_toml`]), the gains, every seed, the lanes and threads, the start and wall
//! time, and each file written with its size and SHA-256 (FIPS 180-4, by the `sha2` crate).
//! The same block goes into the JSON output under `"provenance"`.
//!
//! The configuration is the `[config]` table, the gains the `[gains]` table: both read back
//! with the configuration reader ([`crate::config::from_table`], and a gains file's rules).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use sha2::{Digest, Sha256};
use toml::{Table, Value};

use crate::config::Config;
use crate::control::Gains;
use crate::control::gains::GAINS;
use crate::files::atomic;

/// The name of the record in every output folder.
pub const FILE_NAME: &str = "manifest.toml";

/// The commit this build was made from (`git rev-parse HEAD` at build time), empty when
/// unknown.
pub const COMMIT: &str = env!("SUSP_COMMIT");

/// What a run records about itself besides its files.
#[derive(Debug, Clone)]
pub struct Provenance {
    /// The command line, program name first.
    pub command: Vec<String>,
    /// The resolved configuration.
    pub config: Config,
    /// The gains the controllers ran with (a gains file's, or the configuration's).
    pub gains: Gains,
    /// The text of the gains file given with `--gains`, as read: `susp rerun` gives it again,
    /// so that its gains and `[force_loop]` apply as they did (to fstsmc alone in `compare`).
    pub gains_file: Option<String>,
    /// Every seed the run drew from, by name (`road.random.seed`, `tune.seed`, ...).
    pub seeds: Vec<(String, u64)>,
    /// The instruction set the runs were stepped on (`scalar`, `avx2`, ...), and its lanes.
    pub isa: Option<(&'static str, usize)>,
    /// Threads of the rayon pool.
    pub threads: usize,
    /// When the run started.
    pub started: SystemTime,
    /// How long it took, to the manifest (set when it is written, [`crate::cli::record`]).
    pub wall: Duration,
}

impl Provenance {
    /// A record of a run that started at `started` with `config` and `gains`, on the current
    /// rayon pool and command line; seeds and lanes are added by the caller.
    pub fn new(config: &Config, gains: &Gains, started: SystemTime) -> Self {
        Self {
            command: std::env::args().collect(),
            config: config.clone(),
            gains: *gains,
            gains_file: None,
            seeds: Vec::new(),
            isa: None,
            threads: rayon::current_num_threads(),
            started,
            wall: Duration::ZERO,
        }
    }
}

/// A file of the folder: its name relative to the folder, size and SHA-256 (hex).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileRecord {
    /// The path relative to the output folder, `/`-separated.
    pub path: String,
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256 of the content, 64 lowercase hex digits.
    pub sha256: String,
}

/// The SHA-256 and size of the file at `path`, read in blocks.
pub fn hash_file(path: &Path) -> std::io::Result<(u64, String)> {
    let mut file = std::fs::File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buffer = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = file.read(&mut buffer)?;
        if n == 0 {
            break;
        }
        hasher.update(&buffer[..n]);
        bytes += n as u64;
    }
    let digest = hasher.finalize();
    Ok((bytes, digest.iter().map(|b| format!("{b:02x}")).collect()))
}

/// The records of `files` (paths inside `dir`), in the order given.
pub fn records(dir: &Path, files: &[PathBuf]) -> std::io::Result<Vec<FileRecord>> {
    files
        .iter()
        .map(|f| {
            let (bytes, sha256) = hash_file(f)?;
            let rel = f.strip_prefix(dir).unwrap_or(f);
            let path = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy())
                .collect::<Vec<_>>()
                .join("/");
            Ok(FileRecord {
                path,
                bytes,
                sha256,
            })
        })
        .collect()
}

/// `t` as an RFC 3339 UTC time to the second (`2026-12-18T11:21:17Z`); the civil date from
/// the days since 1970 by Hinnant's algorithm (`civil_from_days`, "chrono-Compatible Low-Level
/// Date Algorithms", 2013).
pub fn rfc3339(t: SystemTime) -> String {
    let secs = t.duration_since(UNIX_EPOCH).unwrap_or_default().as_secs() as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

fn gains_table(gains: &Gains) -> Table {
    GAINS
        .iter()
        .map(|g| (g.key.to_string(), Value::Float((g.get)(gains))))
        .collect()
}

/// The manifest of a run and its files, as a TOML table.
pub fn table(p: &Provenance, files: &[FileRecord]) -> Table {
    let mut susp = Table::new();
    susp.insert("version".into(), env!("CARGO_PKG_VERSION").into());
    susp.insert("commit".into(), COMMIT.into());
    let mut run = Table::new();
    run.insert(
        "command".into(),
        Value::Array(p.command.iter().map(|a| a.as_str().into()).collect()),
    );
    run.insert("started".into(), rfc3339(p.started).into());
    run.insert("wall_seconds".into(), p.wall.as_secs_f64().into());
    run.insert("threads".into(), (p.threads as i64).into());
    if let Some((name, lanes)) = p.isa {
        run.insert("isa".into(), name.into());
        run.insert("lanes".into(), (lanes as i64).into());
    }
    let seeds: Table = p
        .seeds
        .iter()
        .map(|(k, s)| (k.clone(), Value::Integer(*s as i64)))
        .collect();
    run.insert("seeds".into(), Value::Table(seeds));
    let config: Table = p
        .config
        .to_toml()
        .parse()
        .expect("Config::to_toml writes valid TOML");
    let files = files
        .iter()
        .map(|f| {
            let mut t = Table::new();
            t.insert("path".into(), f.path.as_str().into());
            t.insert("bytes".into(), (f.bytes as i64).into());
            t.insert("sha256".into(), f.sha256.as_str().into());
            Value::Table(t)
        })
        .collect();
    let mut doc = Table::new();
    doc.insert("susp".into(), Value::Table(susp));
    doc.insert("run".into(), Value::Table(run));
    doc.insert("gains".into(), Value::Table(gains_table(&p.gains)));
    if let Some(text) = &p.gains_file {
        let mut file = Table::new();
        file.insert("text".into(), text.as_str().into());
        doc.insert("gains_file".into(), Value::Table(file));
    }
    doc.insert("config".into(), Value::Table(config));
    doc.insert("files".into(), Value::Array(files));
    doc
}

/// The manifest as TOML text, its tables in reading order: `[susp]`, `[run]`, `[gains]`, the
/// `[gains_file]` when one was given, the `[[files]]` and the long `[config]` last (a table's keys are sorted within it).
pub fn text(p: &Provenance, files: &[FileRecord]) -> String {
    let doc = table(p, files);
    // no files is `files = []`, a plain key, which must come before the first table
    let order = if files.is_empty() {
        ["files", "susp", "run", "gains", "gains_file", "config"]
    } else {
        ["susp", "run", "gains", "gains_file", "files", "config"]
    };
    order
        .iter()
        .filter(|key| doc.contains_key(**key))
        .map(|key| {
            let part: Table = [(key.to_string(), doc[*key].clone())].into_iter().collect();
            part.to_string()
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The same record as JSON (the `"provenance"` block of `--json`).
pub fn json(p: &Provenance, files: &[FileRecord]) -> serde_json::Value {
    serde_json::to_value(table(p, files)).expect("a TOML table is JSON")
}

/// Hashes `files` (in `dir`) and writes `dir/manifest.toml` atomically; returns its path and
/// the records.
pub fn write(
    dir: &Path,
    p: &Provenance,
    files: &[PathBuf],
) -> std::io::Result<(PathBuf, Vec<FileRecord>)> {
    let records = records(dir, files)?;
    let text = format!(
        "# Where every file of this folder came from, written by susp: the build, the command, \
         the\n# resolved configuration ([config], every key) and gains, the seeds, and each \
         file's size\n# and SHA-256. `susp rerun` runs it again and compares.\n\n{}",
        text(p, &records)
    );
    let path = dir.join(FILE_NAME);
    atomic::write_bytes(&path, text.as_bytes())?;
    Ok((path, records))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_the_civil_calendar() {
        let at = |s: u64| rfc3339(UNIX_EPOCH + Duration::from_secs(s));
        assert_eq!(at(0), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day of a century leap year) and 2026-12-18 11:21:17
        assert_eq!(at(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(at(1_797_592_877), "2026-12-18T11:21:17Z");
        assert_eq!(at(4_107_542_399), "2100-02-28T23:59:59Z");
    }

    #[test]
    fn sha256_of_known_texts() {
        // FIPS 180-4 examples: "abc" and the empty message
        let dir = tempfile::tempdir().unwrap();
        for (text, hex) in [
            (
                "abc",
                "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad",
            ),
            (
                "",
                "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855",
            ),
        ] {
            let path = dir.path().join("f");
            std::fs::write(&path, text).unwrap();
            assert_eq!(hash_file(&path).unwrap(), (text.len() as u64, hex.into()));
        }
    }

    #[test]
    fn the_recorded_configuration_and_gains_read_back() {
        let config = crate::testing::paper_config();
        let mut gains = Gains::paper();
        gains.k1 = 51.25;
        let p = Provenance::new(&config, &gains, SystemTime::now());
        let doc: Table = text(&p, &[]).parse().unwrap();
        assert_eq!(doc, table(&p, &[]));
        let back = crate::config::from_table(doc["config"].as_table().unwrap()).unwrap();
        assert_eq!(back.to_toml(), config.to_toml());
        let gains_text = doc["gains"].as_table().unwrap().to_string();
        let g = crate::config::gains_from_str(&gains_text, Path::new("manifest")).unwrap();
        assert_eq!(g, gains);
        assert_eq!(
            doc["susp"]["version"].as_str(),
            Some(env!("CARGO_PKG_VERSION"))
        );
    }
}
