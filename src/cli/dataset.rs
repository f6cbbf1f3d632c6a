//! `pileseg dataset verify DIR`: one line per scene (`scene_NNNNNN ok HASH`, `missing` or
//! `bad: WHY`), then a summary with the dataset's hash; exit 1 unless every scene is ok.

use super::Global;
use clap::{Args, Subcommand};
use pileseg::data::verify::{verify_dataset, SceneStatus};
use pileseg::{Error, Result};
use std::io::Write;
use std::path::PathBuf;

/// What to do with a dataset.
#[derive(Args)]
pub struct DatasetArgs {
    #[command(subcommand)]
    what: DatasetCommand,
}

#[derive(Subcommand)]
enum DatasetCommand {
    /// Check every scene of DIR (complete, readable, consistent with dataset.json) and
    /// print a content hash per scene, so that shards made on different machines can be
    /// compared.
    Verify {
        /// The dataset root (with dataset.json).
        dir: PathBuf,
    },
}

/// Runs `dataset`.
pub fn run(_global: &Global, args: DatasetArgs) -> Result<()> {
    let DatasetCommand::Verify { dir } = args.what;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut write_error = None;
    let report = verify_dataset(&dir, &mut |i, status| {
        let line = match status {
            SceneStatus::Ok(hash) => format!("scene_{i:06} ok {hash}"),
            SceneStatus::Missing => format!("scene_{i:06} missing"),
            SceneStatus::Bad(why) => format!("scene_{i:06} bad: {why}"),
        };
        if let Err(e) = writeln!(out, "{line}") {
            write_error.get_or_insert(e);
        }
    })?;
    let summary = format!(
        "{} scenes: {} ok, {} missing, {} bad; dataset hash {}",
        report.scenes, report.ok, report.missing, report.bad, report.hash
    );
    writeln!(out, "{summary}").map_err(|e| Error::io("stdout", e))?;
    if let Some(e) = write_error {
        return Err(Error::io("stdout", e));
    }
    if report.ok != report.scenes {
        return Err(Error::invalid(dir.display().to_string(), format!("not complete: {summary}")));
    }
    Ok(())
}
