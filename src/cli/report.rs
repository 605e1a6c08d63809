//! `susp report DIR`: writes `DIR/report.html`, one self-contained page of the folder's
//! tables, figures, provenance and configuration ([`crate::io::page`]), from its
//! `manifest.toml`. Exit 2 when the folder has no manifest that reads.

use std::path::PathBuf;

use clap::Args;
use toml::Table;

use super::InputError;
use super::output::emit;
use crate::files::atomic;
use crate::io::manifest;
use crate::io::page;

/// Arguments of `susp report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The output folder to describe (it must hold the `manifest.toml` a run wrote).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

/// Runs `susp report`.
pub fn run(args: &ReportArgs) -> anyhow::Result<()> {
    let path = args.dir.join(manifest::FILE_NAME);
    let text = crate::files::read::read_text_capped(&path)
        .map_err(|e| InputError(format!("cannot read `{}`: {e}", path.display())))?;
    let doc: Table = text
        .parse()
        .map_err(|e| InputError(format!("`{}` is not TOML: {e}", path.display())))?;
    if !doc.contains_key("files") {
        return Err(InputError(format!(
            "{}: `files` is missing; it is not a manifest susp wrote",
            path.display()
        ))
        .into());
    }
    let html = page::page(&args.dir, &doc).map_err(|e| {
        super::RunFailed(format!("cannot read a file of {}: {e}", args.dir.display()))
    })?;
    let out = args.dir.join(page::FILE_NAME);
    atomic::write_bytes(&out, html.as_bytes())
        .map_err(|e| super::RunFailed(format!("cannot write `{}`: {e}", out.display())))?;
    emit(&format!("wrote {}\n", out.display()))?;
    Ok(())
}
