//! `mocap-interp report`: everything a spec declares (graphs for now).

use std::path::PathBuf;

use anyhow::{Result, bail};

#[derive(clap::Args, Default)]
pub struct Args {
    /// The spec file.
    #[arg(default_value = "report.toml")]
    pub spec: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    bail!(
        "the report command is not built yet (spec {})",
        args.spec.display()
    )
}
