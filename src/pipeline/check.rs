//! The check before any stage writes: every output of the chosen stages may
//! be written (the rules are [`crate::output`]'s).

use std::path::Path;

use anyhow::{Context, Result};

use super::RunOptions;
use super::videos::video_frames;
use crate::interpolation::Scheme;
use crate::layout::{
    GRAPH_EXTENSIONS, REPORT_FILES, bone_error_chart_name, error_growth_chart_name, graph_path,
    manifest_path, strip_folder, thumbnail_folder, video_export_path, video_folder,
};
use crate::output::check_file;
use crate::spec::Spec;
use crate::stage::Stage;
use crate::video::check_video_outputs;

/// Checks every output the chosen stages will write, before any is
/// written: none is (or would replace) an input, no frame folder holds
/// anything but frame PNGs, and every video's strides fit. The manifest of
/// reusable outputs is written by every run.
pub fn check_outputs(spec: &Spec, options: &RunOptions) -> Result<()> {
    let out = options.out.as_path();
    check_file(&manifest_path(out)).context("the manifest of reusable outputs")?;
    if options.runs(Stage::Graphs) {
        let names = spec.graphs.iter().map(|graph| &graph.name);
        for name in names.chain(spec.studies.iter().map(|study| &study.name)) {
            for extension in GRAPH_EXTENSIONS {
                check_file(&graph_path(out, name, extension))
                    .with_context(|| format!("graph '{name}'"))?;
            }
        }
    }
    if options.runs(Stage::Videos) {
        for video in &spec.videos {
            video_frames(video, options.preview_stride)?;
            check_video_outputs(&video_folder(out, &video.name), video.mp4)
                .with_context(|| format!("video '{}'", video.name))?;
            for format in &video.exports {
                check_file(&video_export_path(out, &video.name, format.name()))
                    .with_context(|| format!("video '{}'", video.name))?;
            }
        }
    }
    if options.runs(Stage::Report) {
        for name in REPORT_FILES {
            check_file(&out.join(name))?;
        }
        check_summary_charts(spec, out)?;
    }
    if options.renders_thumbnails(spec) {
        for video in &spec.videos {
            check_video_outputs(&strip_folder(out, &video.name), false)
                .with_context(|| format!("the strip of video '{}'", video.name))?;
        }
        for scheme in Scheme::ALL {
            check_video_outputs(&thumbnail_folder(out, scheme.name()), false)
                .with_context(|| format!("the thumbnail of {}", scheme.title()))?;
        }
        for file in &spec.files {
            let label = &file.candidate.label;
            let folder = thumbnail_folder(out, &crate::layout::thumbnail_name(label, None));
            check_video_outputs(&folder, false)
                .with_context(|| format!("the thumbnail of {label}"))?;
        }
    }
    Ok(())
}

/// The summary charts' names, per motion of the spec.
fn summary_chart_names(spec: &Spec) -> Vec<String> {
    spec.motions
        .iter()
        .flat_map(|motion| {
            [
                error_growth_chart_name(&motion.name),
                bone_error_chart_name(&motion.name),
            ]
        })
        .collect()
}

/// The summary charts may be written, and no graph or study of the spec
/// has one's name (it would be overwritten).
fn check_summary_charts(spec: &Spec, out: &Path) -> Result<()> {
    let taken = spec.graphs.iter().map(|graph| (&graph.name, "graph"));
    let taken = taken.chain(
        spec.studies
            .iter()
            .map(|study| (&study.name, "keyframe study")),
    );
    let charts = summary_chart_names(spec);
    for (name, what) in taken {
        anyhow::ensure!(
            !charts.contains(name),
            "{what} '{name}' in {}: the name is the report's own summary chart's; give it another name",
            spec.path.display()
        );
    }
    for name in &charts {
        for extension in GRAPH_EXTENSIONS {
            check_file(&graph_path(out, name, extension))
                .with_context(|| format!("summary chart '{name}'"))?;
        }
    }
    Ok(())
}
