//! The `report` pipeline: an ordered list of named stages run on a checked
//! [`Spec`], each writing its outputs under the output folder. For now the
//! stage is the graphs: `out/graphs/<name>.{png,svg,csv}`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use rayon::prelude::*;

use crate::graphs::{GraphSeries, graph_series};
use crate::interpolation::{Keyframes, Scheme, interpolate};
use crate::motion::Motion;
use crate::output::write_bytes_atomically;
use crate::plot::{GraphLabels, joint_angle_figure, line_chart_png, line_chart_svg};
use crate::spec::{GraphSpec, Spec};

/// Interpolated motions, computed once per (motion, scheme, N) and shared by
/// every graph (and later video and figure) that uses them.
#[derive(Default)]
pub struct Interpolations {
    results: HashMap<(usize, Scheme, usize), Motion>,
}

impl Interpolations {
    /// Computes (in parallel) every interpolation the graphs need.
    pub fn for_graphs(spec: &Spec) -> Interpolations {
        let mut wanted: Vec<(usize, Scheme, usize)> = spec
            .graphs
            .iter()
            .flat_map(|graph| {
                graph
                    .schemes
                    .iter()
                    .map(move |&scheme| (graph.motion, scheme, graph.dropped))
            })
            .collect();
        wanted.sort();
        wanted.dedup();
        let results = wanted
            .into_par_iter()
            .map(|key| {
                let (motion, scheme, dropped) = key;
                let input = &spec.motions[motion].motion;
                let keys =
                    Keyframes::uniform(input.frame_count(), dropped).expect("the spec checked N");
                (key, interpolate(input, &keys, scheme))
            })
            .collect();
        Interpolations { results }
    }

    pub fn get(&self, motion: usize, scheme: Scheme, dropped: usize) -> &Motion {
        &self.results[&(motion, scheme, dropped)]
    }
}

/// The files one graph was written to.
#[derive(Clone, Debug)]
pub struct GraphOutput {
    pub name: String,
    pub png: PathBuf,
    pub svg: PathBuf,
    pub csv: PathBuf,
    pub series: GraphSeries,
}

/// The series a graph of the spec shows.
pub fn series_for(spec: &Spec, graph: &GraphSpec, interpolations: &Interpolations) -> GraphSeries {
    let input = &spec.motions[graph.motion].motion;
    let keys = Keyframes::uniform(input.frame_count(), graph.dropped).expect("the spec checked N");
    let results: Vec<(Scheme, &Motion)> = graph
        .schemes
        .iter()
        .map(|&scheme| {
            (
                scheme,
                interpolations.get(graph.motion, scheme, graph.dropped),
            )
        })
        .collect();
    graph_series(
        input,
        graph.joint,
        graph.axis,
        graph.frames.clone(),
        &keys,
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
) -> Result<GraphOutput> {
    let (layout, chart) = joint_angle_figure(&series, labels);
    let png = folder.join(format!("{name}.png"));
    let svg = folder.join(format!("{name}.svg"));
    let csv = folder.join(format!("{name}.csv"));
    let png_bytes = line_chart_png(&layout, &chart)?;
    let svg_text = line_chart_svg(&layout, &chart)?;
    for (path, bytes) in [
        (&png, png_bytes.as_slice()),
        (&svg, svg_text.as_bytes()),
        (&csv, series.to_csv().as_bytes()),
    ] {
        write_bytes_atomically(path, bytes)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(GraphOutput {
        name: name.to_string(),
        png,
        svg,
        csv,
        series,
    })
}

/// Writes every graph of the spec into `<out>/graphs/`.
pub fn make_graphs(
    spec: &Spec,
    interpolations: &Interpolations,
    out: &Path,
) -> Result<Vec<GraphOutput>> {
    let folder = out.join("graphs");
    spec.graphs
        .par_iter()
        .map(|graph| {
            let motion = &spec.motions[graph.motion];
            let axis = ["x", "y", "z"][graph.axis.index()];
            let motion_label = motion
                .motion_path
                .file_stem()
                .map(|stem| stem.to_string_lossy().into_owned())
                .unwrap_or_else(|| motion.name.clone());
            let labels = GraphLabels {
                motion: &motion_label,
                joint: &motion.skeleton.bone(graph.joint).name,
                axis,
                dropped: graph.dropped,
                title: graph.title.as_deref(),
            };
            let series = series_for(spec, graph, interpolations);
            write_graph(&folder, &graph.name, series, &labels)
                .with_context(|| format!("graph '{}'", graph.name))
        })
        .collect()
}

/// How long a stage took.
#[derive(Clone, Debug)]
pub struct StageTime {
    pub stage: &'static str,
    pub took: Duration,
}

/// Times a closure as a named stage.
pub fn timed<T>(
    stage: &'static str,
    times: &mut Vec<StageTime>,
    run: impl FnOnce() -> Result<T>,
) -> Result<T> {
    let started = Instant::now();
    let result = run().with_context(|| format!("stage '{stage}' failed"));
    times.push(StageTime {
        stage,
        took: started.elapsed(),
    });
    result
}
