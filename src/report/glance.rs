//! The sections that make the report readable at a glance: the summary with
//! its scheme × motion table, the charts, and a section per scheme (how it
//! is computed, how it did, strengths, weaknesses, where it fails, with a
//! thumbnail of its worst frame). Blocks only: the writers present them.

use super::document::{Block, FRAME_SIZE, Figure, GRAPH_SIZE, Inline, Section, Table, link, text};
use super::review::SchemeReview;
use super::{ChartSummary, Report, fixed};
use crate::headline::{at_headline, figures_label, timing_at};
use crate::stage::ChartKind;

/// "At a glance": the summary lines and the scheme × motion table.
pub fn summary(report: &Report) -> Option<Section> {
    if report.summary.is_empty() && report.headlines.is_empty() {
        return None;
    }
    let mut blocks = vec![Block::List(
        report
            .summary
            .iter()
            .map(|line| vec![text(line.clone())])
            .collect(),
    )];
    if !report.headlines.is_empty() {
        let at: Vec<String> = report
            .headlines
            .iter()
            .map(|headline| format!("{} at {}", headline.motion, headline.label()))
            .collect();
        blocks.push(Block::Paragraph(vec![text(format!(
            "Each scheme on each motion at the spec's N ({}): rank by RMS joint-position error (1: closest to the input), RMS and largest joint-position error over the interpolated frames, the frame of the largest, and the median time to interpolate the whole motion.",
            at.join("; ")
        ))]));
        blocks.push(Block::Table(summary_table(report)));
    }
    Some(Section {
        id: "summary".to_string(),
        heading: "At a glance".to_string(),
        blocks,
    })
}

/// Scheme × motion at each motion's headline N: RMS and largest
/// joint-position error, the worst frame, and the computation time.
pub fn summary_table(report: &Report) -> Table {
    let columns = vec![
        ("motion", true),
        ("N", false),
        ("scheme", true),
        ("rank", false),
        ("RMS cm", false),
        ("max cm", false),
        ("worst frame", false),
        ("time ms", false),
    ];
    let mut rows = Vec::new();
    for headline in &report.headlines {
        let group = at_headline(&report.errors, headline);
        for &figures in &group {
            let label = figures_label(figures);
            let rank = 1 + group
                .iter()
                .filter(|other| other.joint_position_cm.rms < figures.joint_position_cm.rms)
                .count();
            let time = timing_at(&report.timings, headline, label)
                .map(|timing| fixed(timing.median_ms, 2))
                .unwrap_or_else(|| "not timed".to_string());
            rows.push(vec![
                headline.motion.clone(),
                headline.n.to_string(),
                label.to_string(),
                rank.to_string(),
                fixed(figures.joint_position_cm.rms, 2),
                fixed(figures.joint_position_cm.max, 1),
                figures.worst_frame.to_string(),
                time,
            ]);
        }
    }
    Table { columns, rows }
}

/// "Charts": error against N, per-bone error, and the keyframe studies'
/// rate–distortion figures.
pub fn charts(report: &Report) -> Option<Section> {
    let mut blocks: Vec<Block> = report.charts.iter().map(chart_figure).collect();
    blocks.extend(
        report
            .studies
            .iter()
            .filter_map(super::document::study_figure),
    );
    (!blocks.is_empty()).then(|| Section {
        id: "charts".to_string(),
        heading: "Charts".to_string(),
        blocks,
    })
}

fn chart_figure(chart: &ChartSummary) -> Block {
    let (alt, words) = match chart.kind {
        ChartKind::ErrorGrowth => (
            format!("joint-position error against N, {}", chart.motion),
            format!(
                ": RMS (left) and largest (right) joint-position error against N on {}, per scheme; both axes logarithmic, so equal slopes mean equal powers of N.",
                chart.motion
            ),
        ),
        ChartKind::BoneErrors => (
            format!("joint-angle error per bone, {}", chart.motion),
            format!(
                ": RMS joint-angle error of the {} worst bones on {}{}, one bar per scheme: which bones fail.",
                crate::plot::charts::BONES_SHOWN,
                chart.motion,
                chart.n.map(|n| format!(" at N = {n}")).unwrap_or_default()
            ),
        ),
    };
    Block::Figure(Figure {
        id: Some(format!("graph-{}", chart.name)),
        image: chart.png.clone(),
        alt,
        size: GRAPH_SIZE,
        caption: vec![
            Inline::Strong(chart.name.clone()),
            text(words),
            text(" Data: "),
            link("CSV", &chart.csv),
            text(", "),
            link("SVG", &chart.svg),
            text("."),
        ],
    })
}

/// A section per reviewed scheme, in the registry's order.
pub fn scheme_sections(report: &Report) -> Vec<Option<Section>> {
    report
        .reviews
        .iter()
        .map(|review| Some(scheme_section(review)))
        .collect()
}

fn list(sentences: &[String]) -> Block {
    Block::List(sentences.iter().map(|s| vec![text(s.clone())]).collect())
}

/// One scheme's section: method, results, strengths, weaknesses, failures.
pub fn scheme_section(review: &SchemeReview) -> Section {
    let slug = super::review::thumbnail_folder_name(review);
    let part = |name: &str| Block::Subheading {
        id: format!("scheme-{slug}-{}", name.to_lowercase().replace(' ', "-")),
        text: name.to_string(),
    };
    let mut blocks = Vec::new();
    if let Some(method) = &review.method {
        blocks.push(Block::Paragraph(vec![
            Inline::Strong("How it is computed:".to_string()),
            text(format!(" {method}.")),
        ]));
    }
    blocks.extend([part("How it did"), list(&review.results)]);
    let none = |what: &str| vec![format!("No {what} stands out in this run's numbers.")];
    for (name, sentences, what) in [
        ("Strengths", &review.strengths, "strength"),
        ("Weaknesses", &review.weaknesses, "weakness"),
    ] {
        blocks.push(part(name));
        let fallback = none(what);
        blocks.push(list(if sentences.is_empty() {
            &fallback
        } else {
            sentences
        }));
    }
    blocks.extend([part("Where it fails"), list(&review.failures)]);
    if let (Some(png), Some(worst)) = (&review.thumbnail, &review.worst) {
        blocks.push(Block::Thumbnail(Figure {
            id: None,
            image: png.clone(),
            alt: format!("{} at frame {} of {}", review.label, worst.frame, worst.motion),
            size: FRAME_SIZE,
            caption: vec![text(format!(
                "Its worst frame: {} frame {} at N = {}, where {} is {:.1} cm off (red: input, green: {}).",
                worst.motion, worst.frame, worst.n, worst.bone, worst.cm, review.label
            ))],
        }));
    }
    Section {
        id: format!("scheme-{slug}"),
        heading: format!("Scheme: {}", review.label),
        blocks,
    }
}
