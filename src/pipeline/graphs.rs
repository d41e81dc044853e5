//! The graphs stage: each joint-angle graph of the spec drawn and written
//! as `<out>/graphs/<name>.{png,svg,csv}`, but for those an earlier run
//! left up to date.

use std::path::Path;

use anyhow::{Context, Result};
use rayon::prelude::*;

use super::Interpolations;
use crate::formats::file_label;
use crate::layout::graphs_folder;
use crate::output::write_bytes_atomically;
use crate::plot::series::{GraphSeries, SchemeResult, graph_series};
use crate::plot::{GraphLabels, LineFigure, joint_angle_figure, png_of, svg_of};
use crate::reuse::{OutputKind, Reuse};
use crate::spec::{AnalysisCase, GraphSpec, Spec};
use crate::stage::{GraphFiles, Made, Output};

/// The series a graph of the spec shows.
pub fn series_for(spec: &Spec, graph: &GraphSpec, interpolations: &Interpolations) -> GraphSeries {
    let input = &spec.motions[graph.motion].motion;
    let results: Vec<SchemeResult<'_>> = graph
        .schemes
        .iter()
        .map(|scheme| {
            let interpolated = interpolations.get(&AnalysisCase {
                motion: graph.motion,
                scheme: scheme.clone(),
                schedule: graph.schedule,
            });
            SchemeResult {
                scheme: scheme.clone(),
                motion: &interpolated.motion,
                keys: &interpolated.keys,
            }
        })
        .collect();
    graph_series(
        input,
        graph.joint,
        graph.axis,
        graph.frames.clone(),
        &results,
    )
}

/// Draws one graph's series and writes its PNG, SVG and CSV as
/// `<folder>/<name>.{png,svg,csv}`.
pub fn write_graph(
    folder: &Path,
    name: &str,
    series: GraphSeries,
    labels: &GraphLabels<'_>,
) -> Result<GraphFiles> {
    let (layout, chart) = joint_angle_figure(&series, labels);
    let files = GraphFiles::in_folder(folder, name);
    let figure = LineFigure {
        layout: &layout,
        chart: &chart,
    };
    let png_bytes = png_of(&figure)?;
    let svg_text = svg_of(&figure)?;
    let csv_text = series.to_csv();
    let contents = [
        png_bytes.as_slice(),
        svg_text.as_bytes(),
        csv_text.as_bytes(),
    ];
    for (path, bytes) in files.paths().into_iter().zip(contents) {
        write_bytes_atomically(path, bytes)?;
    }
    Ok(files)
}

/// Writes every graph of the spec into `<out>/graphs/`, but for those
/// `reuse` finds up to date.
pub fn make_graphs(
    spec: &Spec,
    interpolations: &Interpolations,
    out: &Path,
    reuse: &Reuse,
) -> Result<Vec<Output<GraphFiles>>> {
    let made = spec
        .graphs
        .par_iter()
        .map(|graph| {
            let key = reuse.graph_key(spec, graph);
            if reuse.reuse(OutputKind::Graph, &graph.name, key.as_ref()) {
                let files = GraphFiles::of(out, &graph.name);
                return Ok(Output {
                    made: Made::Reused,
                    files,
                });
            }
            let files = make_graph(spec, graph, interpolations, out)
                .with_context(|| format!("graph '{}'", graph.name))?;
            let paths = files.paths().map(Path::to_path_buf);
            reuse.record(OutputKind::Graph, &graph.name, key, &paths, &[], None);
            Ok(Output {
                made: Made::Now,
                files,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    reuse.save()?;
    Ok(made)
}

/// Draws and writes one graph of the spec into `<out>/graphs/`.
fn make_graph(
    spec: &Spec,
    graph: &GraphSpec,
    interpolations: &Interpolations,
    out: &Path,
) -> Result<GraphFiles> {
    let motion = &spec.motions[graph.motion];
    let axis = graph.axis.name();
    let motion_label = file_label(&motion.motion_path).unwrap_or_else(|| motion.name.clone());
    let labels = GraphLabels {
        motion: &motion_label,
        joint: &motion.skeleton.bone(graph.joint).name,
        axis,
        schedule: &graph.schedule,
        title: graph.title.as_deref(),
    };
    let series = series_for(spec, graph, interpolations);
    write_graph(&graphs_folder(out), &graph.name, series, &labels)
}

/// The graphs an earlier run left (the graphs stage not running now).
pub fn earlier_graphs(spec: &Spec, out: &Path, reuse: &Reuse) -> Vec<Output<GraphFiles>> {
    spec.graphs
        .iter()
        .filter(|graph| {
            reuse
                .earlier_files(OutputKind::Graph, &graph.name)
                .is_some()
        })
        .map(|graph| Output {
            made: Made::Earlier,
            files: GraphFiles::of(out, &graph.name),
        })
        .collect()
}
