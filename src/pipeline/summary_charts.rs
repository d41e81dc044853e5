//! The report's summary charts: each motion's error against N, and its
//! per-bone error at its headline N, in `<out>/graphs/`.

use std::path::Path;

use anyhow::{Context, Result};

use crate::analysis::ErrorFigures;
use crate::headline::{Headline, at_headline};
use crate::layout::{bone_error_chart_name, error_growth_chart_name};
use crate::output::{write_bytes_atomically, write_bytes_if_changed};
use crate::plot::charts::{BoneErrors, ErrorGrowth};
use crate::spec::Spec;
use crate::stage::{ChartKind, GraphFiles, Made, Output, SummaryChart};

/// A chart's PNG, SVG and CSV bytes.
type ChartBytes = [Vec<u8>; 3];

/// Writes the summary charts into `<out>/graphs/`: each motion's error
/// against N, and its per-bone error at its headline N.
/// A chart whose bytes did not change is left as it is
/// ([`Made::Unchanged`]), unless `force`.
pub fn make_summary_charts(
    spec: &Spec,
    errors: &[ErrorFigures],
    headlines: &[Headline],
    out: &Path,
    force: bool,
) -> Result<Vec<Output<SummaryChart>>> {
    let mut written = Vec::new();
    for motion in &spec.motions {
        let mut files: Vec<(ChartKind, Option<usize>, String, ChartBytes)> = Vec::new();
        if let Some(chart) = ErrorGrowth::of(&motion.name, errors) {
            let files_of = [
                chart.png()?,
                chart.svg()?.into_bytes(),
                chart.csv().into_bytes(),
            ];
            let name = error_growth_chart_name(&motion.name);
            files.push((ChartKind::ErrorGrowth, None, name, files_of));
        }
        let headline = headlines.iter().find(|h| h.motion == motion.name);
        if let Some(headline) = headline {
            let title = format!(
                "{}: RMS joint-angle error of the worst bones at N = {}",
                motion.name, headline.n
            );
            if let Some(chart) = BoneErrors::of(title, at_headline(errors, headline)) {
                let files_of = [
                    chart.png()?,
                    chart.svg()?.into_bytes(),
                    chart.csv().into_bytes(),
                ];
                let name = bone_error_chart_name(&motion.name);
                files.push((ChartKind::BoneErrors, Some(headline.n), name, files_of));
            }
        }
        for (kind, n, name, contents) in files {
            let files = GraphFiles::of(out, &name);
            let mut changed = false;
            for (path, bytes) in files.paths().into_iter().zip(&contents) {
                // Derived from the error figures alone: a chart whose
                // figures did not change keeps its files as they are.
                let wrote = match force {
                    true => write_bytes_atomically(path, bytes).map(|()| true),
                    false => write_bytes_if_changed(path, bytes),
                };
                changed |= wrote.with_context(|| format!("summary chart '{name}'"))?;
            }
            written.push(Output {
                made: if changed { Made::Now } else { Made::Unchanged },
                files: SummaryChart {
                    kind,
                    motion: motion.name.clone(),
                    n,
                    files,
                },
            });
        }
    }
    Ok(written)
}
