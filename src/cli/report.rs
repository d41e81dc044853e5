//! `mocap-interp report`: everything a spec declares. The run is the
//! library's ([`pipeline::run`]); this reads the arguments and the spec, and
//! prints the run's lines with a bar per video.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use mocap_interp::pipeline::{self, Progress, RunOptions, video_progress_bar};
use mocap_interp::spec::Spec;
use mocap_interp::stage::{Stage, timed};

use super::{millis, say};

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
    /// Quick preview: render only every K-th frame of each video (on top of
    /// the spec's own stride).
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub preview_stride: u64,
    /// Make every output anew, also those an earlier run left up to date
    /// (see the manifest, out/.mocap-interp-manifest.json).
    #[arg(long)]
    pub force: bool,
}

impl Default for Args {
    fn default() -> Self {
        Args {
            spec: PathBuf::from("report.toml"),
            data: None,
            out: PathBuf::from("out"),
            only: Vec::new(),
            preview_stride: 1,
            force: false,
        }
    }
}

pub fn run(args: Args) -> Result<()> {
    // Reuse keys hash the bytes each input gave as it was read.
    mocap_interp::formats::input::record_input_hashes();
    let started = Instant::now();
    let mut earlier_stages = Vec::new();
    let spec = timed("read spec and data", &mut earlier_stages, || {
        Ok(Spec::load(&args.spec, args.data.as_deref())?)
    })?;
    say!(
        "read {}: {} motion(s), {} graph(s), {} video(s); data from {}",
        args.spec.display(),
        spec.motions.len(),
        spec.graphs.len(),
        spec.videos.len(),
        spec.data_dir.display()
    );
    let options = RunOptions {
        out: args.out,
        only: args.only,
        preview_stride: args.preview_stride as usize,
        force: args.force,
        earlier_stages,
    };
    let outcome = pipeline::run(&spec, &options, &mut Printed::default())?;
    let summary: Vec<String> = outcome
        .stages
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

/// The run's lines on stdout, and its video bars on the terminal.
#[derive(Default)]
struct Printed {
    bars: indicatif::MultiProgress,
}

impl Progress for Printed {
    fn line(&mut self, line: &str) {
        say!("{line}");
    }

    fn video_bar(&mut self, name: &str, frames: usize) -> indicatif::ProgressBar {
        self.bars.add(video_progress_bar(name, frames))
    }

    fn stage_bar(&mut self, stage: &str) -> indicatif::ProgressBar {
        self.bars.add(mocap_interp::adaptive::stage_bar(stage, 0))
    }
}
