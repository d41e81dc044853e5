//! `mocap-interp report`: everything a spec declares.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use mocap_interp::layout::thumbnail_folder;
use mocap_interp::pipeline::{
    GraphOutput, Interpolations, Made, StageTime, Writing, analyse, asf_dof_costs, check_outputs,
    make_graphs, make_summary_charts, make_thumbnails, make_videos, run_studies, time_schemes,
    timed, write_studies,
};
use mocap_interp::report::review::headlines;
use mocap_interp::report::{Report, RunResults};
use mocap_interp::reuse::Reuse;
use mocap_interp::spec::Spec;
use mocap_interp::video::{VideoOutput, mp4_path};

use super::{millis, say};

/// A stage of the report pipeline that `--only` can pick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Stage {
    /// The spec's joint-angle graphs: out/graphs/<name>.{png,svg,csv}.
    Graphs,
    /// The spec's overlay videos: out/videos/<name>/frame-00000.png …, out/videos/<name>.mp4.
    Videos,
    /// Error figures, timings and the written report: out/report.html, out/report.md, out/summary.json.
    Report,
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

/// Runs the report with the output folder locked for the whole run.
pub fn run(args: Args) -> Result<()> {
    let lock = mocap_interp::lock::OutputLock::acquire(&args.out)?;
    mocap_interp::formats::input::record_input_hashes();
    let result = run_locked(args);
    lock.release(result.is_ok());
    result
}

fn run_locked(args: Args) -> Result<()> {
    let started = Instant::now();
    let wants = |stage: Stage| args.only.is_empty() || args.only.contains(&stage);
    let mut times: Vec<StageTime> = Vec::new();
    let spec = timed("read spec and data", &mut times, || {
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
    let writing = Writing {
        graphs: wants(Stage::Graphs),
        videos: wants(Stage::Videos),
        report: wants(Stage::Report),
    };
    check_outputs(&spec, &args.out, writing, args.preview_stride as usize)?;
    let reuse = Reuse::load(&args.out, args.force);
    for note in reuse.notes() {
        say!("  {note}");
    }
    // Interpolate what the chosen stages show (the report measures all).
    let cases = if wants(Stage::Report) {
        spec.analysis_cases()
    } else {
        let mut cases = Vec::new();
        if wants(Stage::Graphs) {
            cases.extend(spec.graph_cases());
        }
        if wants(Stage::Videos) {
            cases.extend(spec.video_cases());
        }
        cases
    };
    let interpolations = timed("interpolate", &mut times, || {
        Interpolations::for_cases(&spec, &cases)
    })?;
    let mut videos = Vec::new();
    let mut adapter = None;
    let studies = if (wants(Stage::Graphs) || wants(Stage::Report)) && !spec.studies.is_empty() {
        timed("keyframe studies", &mut times, || {
            run_studies(&spec, &reuse)
        })?
    } else {
        Vec::new()
    };
    for study in studies.iter().filter(|study| study.reused) {
        say!("  reused the results of keyframe study '{}'", study.name);
    }
    if wants(Stage::Graphs) {
        let graphs = timed("graphs", &mut times, || {
            make_graphs(&spec, &interpolations, &args.out, &reuse)
        })?;
        let figures = write_studies(&spec, &studies, &args.out, &reuse)?;
        say_graphs(graphs, figures);
    }
    if wants(Stage::Videos) && !spec.videos.is_empty() {
        let progress = indicatif::MultiProgress::new();
        let stride = args.preview_stride as usize;
        let rendered = timed("videos", &mut times, || {
            make_videos(&spec, &interpolations, &args.out, stride, &progress, &reuse)
        })?;
        adapter = rendered.adapter;
        for (video, made) in spec.videos.iter().zip(rendered.videos) {
            match made {
                Made::Now(output) => {
                    say_rendered(&output);
                    videos.push(output);
                }
                Made::Reused(folder) => {
                    let mp4 = video
                        .mp4
                        .then(|| format!(" and {}", mp4_path(&folder).display()));
                    say!("  reused {}/{}", folder.display(), mp4.unwrap_or_default());
                }
            }
        }
    }
    if wants(Stage::Report) {
        let errors = timed("error figures", &mut times, || {
            Ok(analyse(&spec, &interpolations))
        })?;
        let timings = timed("timing", &mut times, || time_schemes(&spec))?;
        let headlines = headlines(&spec, &errors);
        let charts = timed("summary charts", &mut times, || {
            make_summary_charts(&spec, &errors, &headlines, &args.out, args.force)
        })?;
        for (png, changed) in charts {
            match changed {
                true => say!("  wrote {} (and .svg, .csv)", png.display()),
                false => say!("  kept {} (and .svg, .csv): unchanged", png.display()),
            }
        }
        // Each scheme's worst frame, when this run renders (it has videos).
        if wants(Stage::Videos) && !spec.videos.is_empty() {
            let thumbnails = timed("thumbnails", &mut times, || {
                make_thumbnails(
                    &spec,
                    &interpolations,
                    &errors,
                    &headlines,
                    &args.out,
                    &reuse,
                )
            })?;
            let made = thumbnails
                .iter()
                .filter(|made| matches!(made, Made::Now(_)))
                .count();
            let folder = thumbnail_folder(&args.out, "");
            if let Some(line) = thumbnails_line(&folder, made, thumbnails.len() - made) {
                say!("  {line}");
            }
        }
        // The report lists the stages before it (its own time is printed below).
        let stages = times.clone();
        let report = Report::build(
            &spec,
            RunResults {
                out: &args.out,
                videos: &videos,
                renderer: adapter,
                errors,
                timings,
                studies: &studies,
                stages: &stages,
                reused: &reuse.reused(),
                asf_dof_costs: &asf_dof_costs(&spec, &interpolations),
            },
        );
        let written = timed("report", &mut times, || report.write(&args.out))?;
        for path in written {
            say!("  wrote {}", path.display());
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

/// The lines for the graphs and study figures, written now or reused.
fn say_graphs(graphs: Vec<Made<GraphOutput>>, figures: Vec<Made<PathBuf>>) {
    let pngs = graphs.into_iter().map(|graph| match graph {
        Made::Now(graph) => Made::Now(graph.png),
        Made::Reused(png) => Made::Reused(png),
    });
    for png in pngs.chain(figures) {
        let (verb, png) = match png {
            Made::Now(png) => ("wrote", png),
            Made::Reused(png) => ("reused", png),
        };
        say!("  {verb} {} (and .svg, .csv)", png.display());
    }
}

/// The line for a video rendered in this run.
fn say_rendered(video: &VideoOutput) {
    say!(
        "  wrote {}/ ({} frames, {:.1} KB per PNG{}) at {:.0} frames/s",
        video.folder.display(),
        video.frames,
        video.png_bytes as f64 / video.frames as f64 / 1024.0,
        video
            .mp4
            .as_ref()
            .map(|path| format!(
                ", {} {:.2} MB",
                path.display(),
                video.mp4_bytes as f64 / 1e6
            ))
            .unwrap_or_default(),
        video.frames_per_second()
    );
}

/// What the thumbnail stage did, in words (nothing when it made nothing).
fn thumbnails_line(folder: &std::path::Path, made: usize, kept: usize) -> Option<String> {
    let frames = |count: usize| match count {
        1 => "1 worst frame".to_string(),
        _ => format!("{count} worst frames"),
    };
    match (made, kept) {
        (0, 0) => None,
        (_, 0) => Some(format!("wrote {} ({})", folder.display(), frames(made))),
        _ => Some(format!(
            "{}: {} rendered, {kept} reused",
            folder.display(),
            frames(made)
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_thumbnail_line_counts_in_words() {
        let folder = std::path::Path::new("out/thumbnails");
        assert_eq!(
            thumbnails_line(folder, 1, 0).as_deref(),
            Some("wrote out/thumbnails (1 worst frame)")
        );
        assert_eq!(
            thumbnails_line(folder, 5, 0).as_deref(),
            Some("wrote out/thumbnails (5 worst frames)")
        );
        assert_eq!(
            thumbnails_line(folder, 1, 4).as_deref(),
            Some("out/thumbnails: 1 worst frame rendered, 4 reused")
        );
        assert_eq!(thumbnails_line(folder, 0, 0), None);
    }
}
