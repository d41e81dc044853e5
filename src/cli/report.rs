//! `mocap-interp report`: everything a spec declares.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use mocap_interp::pipeline::{Interpolations, StageTime, make_graphs, timed};
use mocap_interp::spec::Spec;

use super::{millis, say};

/// A stage of the report pipeline that `--only` can pick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Stage {
    /// The spec's joint-angle graphs: out/graphs/<name>.{png,svg,csv}.
    Graphs,
}

#[derive(clap::Args)]
pub struct Args {
    /// The spec file.
    #[arg(default_value = "report.toml")]
    pub spec: PathBuf,
    /// The data folder (overrides the spec's `data`).
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
    /// The output folder.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Run only these stages (comma-separated).
    #[arg(long, value_delimiter = ',', value_name = "STAGES")]
    pub only: Vec<Stage>,
}

impl Default for Args {
    fn default() -> Self {
        Args {
            spec: PathBuf::from("report.toml"),
            data: None,
            out: PathBuf::from("out"),
            only: Vec::new(),
        }
    }
}

pub fn run(args: Args) -> Result<()> {
    let started = Instant::now();
    let wants = |stage: Stage| args.only.is_empty() || args.only.contains(&stage);
    let mut times: Vec<StageTime> = Vec::new();
    let spec = timed("read spec and data", &mut times, || {
        Ok(Spec::load(&args.spec, args.data.as_deref())?)
    })?;
    say!(
        "read {}: {} motion(s), {} graph(s); data from {}",
        args.spec.display(),
        spec.motions.len(),
        spec.graphs.len(),
        spec.data_dir.display()
    );
    if wants(Stage::Graphs) {
        let interpolations = timed("interpolate", &mut times, || {
            Ok(Interpolations::for_graphs(&spec))
        })?;
        let graphs = timed("graphs", &mut times, || {
            make_graphs(&spec, &interpolations, &args.out)
        })?;
        for graph in &graphs {
            say!("  wrote {} (and .svg, .csv)", graph.png.display());
        }
    }
    let summary: Vec<String> = times
        .iter()
        .map(|time| format!("{} {:.0} ms", time.stage, millis(time.took)))
        .collect();
    say!(
        "done in {:.2} s: {}",
        started.elapsed().as_secs_f64(),
        summary.join(", ")
    );
    Ok(())
}
