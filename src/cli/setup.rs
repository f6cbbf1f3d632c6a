//! `pileseg setup --print`: the effective setup (the default settings merged with the
//! `--setup` file) as pretty JSON on stdout, ranges as `[lo, hi]`.

use super::Global;
use pileseg::data::Setup;
use pileseg::{Error, Result};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `pileseg setup`.
#[derive(clap::Args)]
pub struct SetupArgs {
    /// Print the effective setup: every generator setting, ranges as [lo, hi].
    #[arg(long, required = true)]
    print: bool,
    /// Setup file: a JSON object of generator settings over the defaults (numbers may be [lo, hi]).
    #[arg(long, value_name = "FILE")]
    setup: Option<PathBuf>,
}

pub fn run(args: &SetupArgs, _global: &Global) -> Result<()> {
    let setup = match &args.setup {
        Some(path) => Setup::from_file(path)?,
        None => Setup::default(),
    };
    if args.print {
        let text = setup.to_json_pretty();
        std::io::stdout().lock().write_all(text.as_bytes()).map_err(|e| Error::io("stdout", e))?;
    }
    Ok(())
}
