//! `susp rerun DIR --out NEW`: runs the command recorded in `DIR/manifest.toml` again, with
//! the recorded configuration (its `[config]`, every key resolved) and gains file (its
//! `[gains_file]`, when the run had one), into `NEW`, and says file by file whether the bits match the record's SHA-256. Exit 0 when
//! every file matches, 1 when any differs or is missing (a different build or machine may
//! give other bits), naming the files; 2 when the record cannot be read.
//!
//! The command line is the recorded one with its `--config`, `--gains` and `--out` replaced:
//! flags such as `--road` or `--seed` set again what the recorded configuration already holds.

use std::path::{Path, PathBuf};
use std::process::Command;

use clap::Args;
use toml::{Table, Value};

use super::output::{emit, note};
use super::{InputError, RunFailed};
use crate::io::manifest::FILE_NAME;

/// Arguments of `susp rerun`.
#[derive(Debug, Args)]
pub struct RerunArgs {
    /// The output folder whose `manifest.toml` to run again.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Folder for the new run's files (created if needed; not DIR itself).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// A recorded file: path in its folder and SHA-256.
fn files_of(doc: &Table, origin: &Path) -> Result<Vec<(String, String)>, InputError> {
    let bad = |what: &str| {
        InputError(format!(
            "{}: {what}; it is not a manifest susp wrote",
            origin.display()
        ))
    };
    let files = doc
        .get("files")
        .and_then(Value::as_array)
        .ok_or_else(|| bad("`files` is missing"))?;
    files
        .iter()
        .map(|f| {
            let path = f.get("path").and_then(Value::as_str);
            let sha = f.get("sha256").and_then(Value::as_str);
            match (path, sha) {
                (Some(p), Some(s)) => Ok((p.to_string(), s.to_string())),
                _ => Err(bad("a `[[files]]` entry lacks `path` or `sha256`")),
            }
        })
        .collect()
}

fn read_manifest(dir: &Path) -> Result<Table, InputError> {
    let path = dir.join(FILE_NAME);
    let text = crate::files::read::read_text_capped(&path)
        .map_err(|e| InputError(format!("cannot read `{}`: {e}", path.display())))?;
    text.parse::<Table>()
        .map_err(|e| InputError(format!("`{}` is not TOML: {e}", path.display())))
}

/// The recorded arguments after the program name, without `--config`, `--gains` and `--out`
/// (and their values).
fn replayed_args(command: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut args = command.iter().skip(1);
    while let Some(a) = args.next() {
        if ["--config", "--gains", "--out"].contains(&a.as_str()) {
            args.next();
        } else if !["--config=", "--gains=", "--out="]
            .iter()
            .any(|p| a.starts_with(p))
        {
            out.push(a.clone());
        }
    }
    out
}

/// The value of `flag` in the recorded arguments (`--flag V` or `--flag=V`), the last if
/// given more than once.
fn flag_value(command: &[String], flag: &str) -> Option<String> {
    let mut value = None;
    let mut args = command.iter().skip(1);
    while let Some(a) = args.next() {
        if a == flag {
            value = args.next().cloned();
        } else if let Some(v) = a.strip_prefix(flag).and_then(|r| r.strip_prefix('=')) {
            value = Some(v.to_string());
        }
    }
    value
}

/// Runs `susp rerun`.
pub fn run(args: &RerunArgs) -> anyhow::Result<()> {
    let origin = args.dir.join(FILE_NAME);
    let doc = read_manifest(&args.dir)?;
    let recorded = files_of(&doc, &origin)?;
    let command: Vec<String> = doc
        .get("run")
        .and_then(|r| r.get("command"))
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .filter_map(Value::as_str)
                .map(String::from)
                .collect()
        })
        .filter(|c: &Vec<String>| c.len() >= 2)
        .ok_or_else(|| InputError(format!("{}: `run.command` is missing", origin.display())))?;
    let config = doc
        .get("config")
        .and_then(Value::as_table)
        .cloned()
        .ok_or_else(|| InputError(format!("{}: `[config]` is missing", origin.display())))?;
    let gains_file = match doc.get("gains_file") {
        None => None,
        Some(g) => Some(g.get("text").and_then(Value::as_str).ok_or_else(|| {
            InputError(format!(
                "{}: `gains_file.text` is missing",
                origin.display()
            ))
        })?),
    };
    // the recorded configuration must read before anything runs
    crate::config::from_table(&config).map_err(|problems| {
        InputError(format!(
            "{}: the recorded configuration does not read: {}",
            origin.display(),
            problems
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; ")
        ))
    })?;
    let same_dir = match (args.dir.canonicalize(), args.out.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same_dir {
        return Err(InputError(format!(
            "--out {}: is the recorded folder itself; give a new folder",
            args.out.display()
        ))
        .into());
    }

    // the recorded configuration and gains file, given again from a scratch folder
    let scratch = std::env::temp_dir().join(format!("susp-rerun-{}", std::process::id()));
    std::fs::create_dir_all(&scratch)?;
    let config_path = scratch.join("config.toml");
    std::fs::write(&config_path, config.to_string())?;
    let mut replay = replayed_args(&command);
    replay.extend(["--config".to_string(), config_path.display().to_string()]);
    if let Some(text) = gains_file {
        // the recorded path where it still holds the recorded text, as outputs may name it
        let gains_path = match flag_value(&command, "--gains") {
            Some(path) if std::fs::read_to_string(&path).is_ok_and(|t| t == text) => path,
            _ => {
                let copy = scratch.join("gains.toml");
                std::fs::write(&copy, text)?;
                copy.display().to_string()
            }
        };
        replay.extend(["--gains".to_string(), gains_path]);
    }
    replay.extend(["--out".to_string(), args.out.display().to_string()]);
    let status = Command::new(std::env::current_exe()?)
        .args(&replay)
        .stdout(std::process::Stdio::null())
        .status();
    let _ = std::fs::remove_dir_all(&scratch);
    let status = status?;
    if !status.success() {
        return Err(RunFailed(format!(
            "the recorded command `susp {}` failed again ({status})",
            replayed_args(&command).join(" ")
        ))
        .into());
    }

    let again = read_manifest(&args.out)?;
    let new_files = files_of(&again, &args.out.join(FILE_NAME))?;
    let mut text = format!(
        "rerun of {} (`susp {}`) into {}\n\n",
        args.dir.display(),
        replayed_args(&command).join(" "),
        args.out.display()
    );
    let mut differ = Vec::new();
    for (path, sha) in &recorded {
        let verdict = match new_files.iter().find(|(p, _)| p == path) {
            Some((_, s)) if s == sha => "identical",
            Some(_) => "DIFFERS",
            None => "MISSING",
        };
        if verdict != "identical" {
            differ.push(path.clone());
        }
        text.push_str(&format!("{verdict:>9}  {path}\n"));
    }
    for (path, _) in new_files.iter().filter(|(p, _)| p != FILE_NAME) {
        if !recorded.iter().any(|(p, _)| p == path) {
            text.push_str(&format!("{:>9}  {path}\n", "NEW"));
            differ.push(path.clone());
        }
    }
    emit(&text)?;
    // the record is the reference; a file of DIR changed since then is worth saying
    for (path, sha) in &recorded {
        match crate::io::manifest::hash_file(&args.dir.join(path)) {
            Ok((_, now)) if &now == sha => {}
            Ok(_) => note!(
                "note: {} does not match its record (it or the record changed since)",
                args.dir.join(path).display()
            ),
            Err(_) => note!(
                "note: {} is gone from the recorded folder",
                args.dir.join(path).display()
            ),
        }
    }
    if differ.is_empty() {
        Ok(())
    } else {
        Err(RunFailed(format!(
            "{} of the files differ from the record: {}",
            differ.len(),
            differ.join(", ")
        ))
        .into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_replayed_command_drops_config_gains_and_out() {
        let c: Vec<String> = [
            "susp", "simulate", "--road", "bump", "--config", "a.toml", "--out=x", "--gains",
            "g.toml", "--json",
        ]
        .map(String::from)
        .to_vec();
        assert_eq!(replayed_args(&c), ["simulate", "--road", "bump", "--json"]);
        assert_eq!(flag_value(&c, "--gains").as_deref(), Some("g.toml"));
        assert_eq!(flag_value(&c, "--out").as_deref(), Some("x"));
        assert_eq!(flag_value(&c, "--seed"), None);
    }
}
