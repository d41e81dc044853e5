//! The report as one document: a title, a byline and a list of sections,
//! each a heading and blocks (paragraphs, lists, figures, videos, frame
//! strips, tables). It is built once from the [`Report`] here, one function
//! per section, and presented by two small writers, [`super::html`] and
//! [`super::markdown`], which decide only syntax: both say the same words.
//!
//! Adding a section is adding one function to [`Document::of`]'s list.

use super::{AmcSummary, ErrorCurve, GraphSummary, Report, StudySummary, VideoSummary, fixed};

/// A table both writers present: the same cells, in their own syntax.
pub struct Table {
    /// Column headings, and whether the column holds text (left-aligned).
    pub columns: Vec<(&'static str, bool)>,
    pub rows: Vec<Vec<String>>,
}

/// A run of text inside a paragraph, list item or caption.
pub enum Inline {
    Text(String),
    /// A file or program name, set in code type.
    Code(String),
    Strong(String),
    Link {
        text: String,
        href: String,
    },
    /// Text in the colour of one of the video's two skeletons.
    Swatch {
        colour: Swatch,
        text: String,
    },
}

/// The videos' two skeleton colours.
#[derive(Clone, Copy)]
pub enum Swatch {
    Red,
    Green,
}

/// An image with its caption.
pub struct Figure {
    /// An anchor for links to it.
    pub id: Option<String>,
    /// Relative path of the image.
    pub image: String,
    pub alt: String,
    /// Intrinsic size in pixels (keeps the aspect ratio while loading).
    pub size: (u32, u32),
    pub caption: Vec<Inline>,
}

/// A part of a section.
pub enum Block {
    Paragraph(Vec<Inline>),
    List(Vec<Vec<Inline>>),
    /// A heading below the section's, with an anchor.
    Subheading {
        id: String,
        text: String,
    },
    Figure(Figure),
    /// A playable MP4, with the frame shown before it plays, and the
    /// per-frame error beside it.
    Video {
        mp4: String,
        poster: Option<String>,
        size: (u32, u32),
        curve: Option<ErrorCurve>,
    },
    /// Small frames side by side.
    Strip(Vec<Figure>),
    /// One small frame with its caption.
    Thumbnail(Figure),
    Table(Table),
}

pub struct Section {
    pub id: String,
    pub heading: String,
    pub blocks: Vec<Block>,
}

pub struct Document {
    pub title: String,
    pub byline: Vec<Inline>,
    pub sections: Vec<Section>,
}

/// Size of the graphs' PNGs and of the video frames.
pub(super) const GRAPH_SIZE: (u32, u32) = crate::plot::GRAPH_SIZE;
pub(super) const FRAME_SIZE: (u32, u32) = (640, 480);

pub(super) fn text(words: impl Into<String>) -> Inline {
    Inline::Text(words.into())
}

pub(super) fn link(words: impl Into<String>, href: impl Into<String>) -> Inline {
    Inline::Link {
        text: words.into(),
        href: href.into(),
    }
}

impl Document {
    /// The document for a report; sections without content are left out.
    pub fn of(report: &Report) -> Document {
        let mut sections = vec![
            super::glance::summary(report),
            super::glance::charts(report),
        ];
        sections.extend(super::glance::scheme_sections(report));
        sections.extend([
            graphs(report),
            videos(report),
            keyframe_studies(report),
            error_figures(report),
            computation_time(report),
            this_run(report),
            figures_file(),
        ]);
        Document {
            title: "Motion capture interpolation".to_string(),
            byline: byline(report),
            sections: sections.into_iter().flatten().collect(),
        }
    }
}

/// Who made the report from what, on which machine, and the motions.
fn byline(report: &Report) -> Vec<Inline> {
    let mut byline = vec![text(format!(
        "{} from {} on {} ({} cores)",
        report.generated_by, report.spec, report.machine.cpu, report.machine.cores
    ))];
    if let Some(adapter) = &report.renderer {
        byline.push(text(format!("; frames rendered with {adapter}")));
    }
    byline.push(text(". Motions: "));
    for (index, motion) in report.motions.iter().enumerate() {
        if index > 0 {
            byline.push(text("; "));
        }
        byline.push(text(format!("{} (", motion.name)));
        byline.push(Inline::Code(motion.motion.clone()));
        byline.push(text(format!(
            ", {} frames, {:.2} s at 120 fps)",
            motion.frames, motion.seconds
        )));
    }
    byline.push(text("."));
    byline
}

fn graphs(report: &Report) -> Option<Section> {
    (!report.graphs.is_empty()).then(|| Section {
        id: "graphs".to_string(),
        heading: "Graphs".to_string(),
        blocks: report.graphs.iter().map(graph_figure).collect(),
    })
}

fn graph_figure(graph: &GraphSummary) -> Block {
    let schemes: Vec<&str> = graph.schemes.iter().map(|scheme| scheme.title()).collect();
    Block::Figure(Figure {
        id: Some(format!("graph-{}", graph.name)),
        image: graph.png.clone(),
        alt: format!("{} {} {}", graph.joint, graph.axis, schemes.join(" vs ")),
        size: GRAPH_SIZE,
        caption: vec![
            Inline::Strong(graph.name.clone()),
            text(format!(
                ": {} rotation about {}, frames {}–{}, {}, {}: input, {}. Data: ",
                graph.joint,
                graph.axis.to_uppercase(),
                graph.frames[0],
                graph.frames[1],
                graph.schedule.label(),
                graph.motion,
                schemes.join(" and ")
            )),
            link("CSV", &graph.csv),
            text(", "),
            link("SVG", &graph.svg),
            text("."),
        ],
    })
}

fn keyframe_studies(report: &Report) -> Option<Section> {
    if report.studies.is_empty() {
        return None;
    }
    let mut blocks = vec![Block::Paragraph(vec![text(
        "Adaptive keys are chosen from the error they leave (the first and last frame always among them); the uniform schedule is the assignment's, with about as many keys (its frames after the last key are copied). Errors are joint positions over all frames.",
    )])];
    let findings = super::narrative::adaptive_findings(&report.studies);
    if !findings.is_empty() {
        blocks.push(Block::List(
            findings
                .into_iter()
                .map(|finding| vec![text(finding)])
                .collect(),
        ));
    }
    for study in &report.studies {
        blocks.extend(study_blocks(study));
    }
    Some(Section {
        id: "keyframes".to_string(),
        heading: "Adaptive keyframes".to_string(),
        blocks,
    })
}

/// A keyframe study's rate–distortion figure, if on disk.
pub(super) fn study_figure(study: &StudySummary) -> Option<Block> {
    let png = study.png.as_ref()?;
    let mut caption = vec![
        Inline::Strong(study.name.clone()),
        text(
            ": joint-position error against the number of keys, adaptive (thick) and uniform (thin).",
        ),
    ];
    if let (Some(csv), Some(svg)) = (&study.csv, &study.svg) {
        caption.extend([
            text(" Data: "),
            link("CSV", csv),
            text(", "),
            link("SVG", svg),
            text("."),
        ]);
    }
    Some(Block::Figure(Figure {
        id: Some(format!("graph-{}", study.name)),
        image: png.clone(),
        alt: format!("error against key count, {}", study.motion),
        size: GRAPH_SIZE,
        caption,
    }))
}

fn study_blocks(study: &StudySummary) -> Vec<Block> {
    let mut blocks = vec![Block::Subheading {
        id: format!("study-{}", study.name),
        text: format!("{}: {} ({} frames)", study.name, study.motion, study.frames),
    }];
    if study.png.is_some() {
        blocks.push(Block::Paragraph(vec![text(
            "Its rate–distortion figure is in the Charts section.",
        )]));
    }
    blocks.push(Block::Table(Table {
        columns: vec![
            ("scheme", true),
            ("keys", false),
            ("adaptive RMS cm", false),
            ("adaptive max cm", false),
            ("adaptive keys are", true),
            ("uniform N (keys)", false),
            ("uniform RMS cm", false),
            ("uniform max cm", false),
        ],
        rows: study
            .result
            .points
            .iter()
            .map(|point| {
                vec![
                    point.scheme.name().to_string(),
                    point.keys.to_string(),
                    fixed(point.adaptive.rms_cm, 2),
                    fixed(point.adaptive.max_cm, 1),
                    point.proof.word().to_string(),
                    format!("{} ({})", point.uniform_n, point.uniform_keys),
                    fixed(point.uniform.rms_cm, 2),
                    fixed(point.uniform.max_cm, 1),
                ]
            })
            .collect(),
    }));
    blocks.push(Block::Table(Table {
        columns: vec![
            ("scheme", true),
            ("every joint within", false),
            ("adaptive keys", false),
            ("the count is", true),
            ("of the frames", false),
            ("uniform keys (N)", true),
        ],
        rows: study
            .result
            .bounds
            .iter()
            .map(|row| {
                vec![
                    row.scheme.name().to_string(),
                    format!("{} cm", row.bound_cm),
                    row.adaptive.to_string(),
                    row.proof.word().to_string(),
                    format!("{:.1}%", 100.0 * row.adaptive as f64 / study.frames as f64),
                    row.uniform
                        .map(|(keys, n)| format!("{keys} (N = {n})"))
                        .unwrap_or_else(|| "none, not even N = 1".to_string()),
                ]
            })
            .collect(),
    }));
    blocks
}

fn videos(report: &Report) -> Option<Section> {
    if report.videos.is_empty() {
        return None;
    }
    let mut blocks = vec![Block::Paragraph(vec![
        Inline::Swatch {
            colour: Swatch::Red,
            text: "Red".to_string(),
        },
        text(": the input. "),
        Inline::Swatch {
            colour: Swatch::Green,
            text: "Green".to_string(),
        },
        text(
            ": the interpolated motion, drawn over the input with a slight depth bias, so red shows exactly where the two differ.",
        ),
    ])];
    for video in &report.videos {
        blocks.extend(video_blocks(video));
    }
    Some(Section {
        id: "videos".to_string(),
        heading: "Videos".to_string(),
        blocks,
    })
}

/// What an export is for, as the report names it.
fn export_title(format: &str) -> &'static str {
    match format {
        "bvh" => "BVH (for Blender and other tools)",
        "glb" => "glTF binary (for engines and the web)",
        _ => "glTF (for engines and the web)",
    }
}

/// A video's AMC link, and what keeping to the ASF dofs costs it.
fn amc_note(amc: &AmcSummary) -> Vec<Inline> {
    let kind = match amc.dofs {
        "asf" => "AMC with each bone's own ASF dofs",
        _ => "AMC (the course's 3-dof format)",
    };
    let mut note = vec![
        text(format!(" {kind}: ")),
        link(amc.path.clone(), amc.path.clone()),
        text("."),
    ];
    if let Some(cost) = &amc.asf_dof_cost_cm {
        note.push(text(format!(
            " Keeping each bone to its ASF dofs (the nearest rotation they express) moves the joints from the 3-dof motion by {:.3} cm RMS, {:.2} cm at most (frame {}, {}).",
            cost.rms,
            cost.max,
            cost.max_frame,
            cost.max_bone.as_deref().unwrap_or("a joint")
        )));
    }
    note
}

fn video_blocks(video: &VideoSummary) -> Vec<Block> {
    let mut blocks = vec![Block::Subheading {
        id: format!("video-{}", video.name),
        text: video.title(),
    }];
    match &video.mp4 {
        Some(mp4) => blocks.push(Block::Video {
            mp4: mp4.clone(),
            poster: video.poster.as_ref().map(|frame| frame.png.clone()),
            size: FRAME_SIZE,
            curve: video.curve.clone(),
        }),
        None => blocks.push(Block::Paragraph(vec![text(
            "No MP4 for this video in this output folder.",
        )])),
    }
    let mut files = vec![
        text("PNG sequence: "),
        link(
            format!("{}/", video.frames_folder),
            format!("{}/", video.frames_folder),
        ),
        text("."),
    ];
    if let Some(amc) = &video.amc {
        files.extend(amc_note(amc));
    }
    for export in video.exports.iter().filter(|export| export.format != "amc") {
        files.extend([
            text(format!(" {}: ", export_title(export.format))),
            link(export.path.clone(), export.path.clone()),
            text("."),
        ]);
    }
    if let Some(stats) = &video.rendered {
        files.push(text(format!(" Rendered {}.", stats.describe())));
    } else if video.reused {
        files.push(text(" Reused from an earlier run."));
    }
    blocks.push(Block::Paragraph(files));
    if !video.strip.is_empty() {
        let around = video
            .worst_frame
            .map(|frame| {
                format!(
                    "around frame {frame}, where the interpolated pose is furthest from the input"
                )
            })
            .unwrap_or_else(|| "from the start".to_string());
        blocks.push(Block::Paragraph(vec![text(format!("Frames {around}:"))]));
        blocks.push(Block::Strip(
            video
                .strip
                .iter()
                .map(|frame| Figure {
                    id: None,
                    image: frame.png.clone(),
                    alt: format!("frame {}", frame.frame),
                    size: FRAME_SIZE,
                    caption: vec![text(format!("frame {}", frame.frame))],
                })
                .collect(),
        ));
    }
    blocks
}

fn error_figures(report: &Report) -> Option<Section> {
    (!report.errors.is_empty()).then(|| Section {
        id: "errors".to_string(),
        heading: "Error figures".to_string(),
        blocks: vec![
            Block::Paragraph(vec![text(
                "Over the interpolated frames only (keyframes are exact). Joint angle: the angle of the rotation between interpolated and input rotation of each bone with dofs (root included), degrees. Joint position: distance between interpolated and input joint positions by forward kinematics, centimetres (one ASF unit = 2.54/length cm). Root: distance between root positions.",
            )]),
            Block::Table(error_table(report)),
        ],
    })
}

fn computation_time(report: &Report) -> Option<Section> {
    (!report.timings.is_empty()).then(|| Section {
        id: "timing".to_string(),
        heading: "Computation time".to_string(),
        blocks: vec![
            Block::Paragraph(vec![text(format!(
                "Each scheme run repeatedly in-process on the whole motion (all interpolated frames, all bones) on {} with {} cores: median, fastest and slowest run.",
                report.machine.cpu, report.machine.cores
            ))]),
            Block::Table(timing_table(report)),
        ],
    })
}

fn this_run(report: &Report) -> Option<Section> {
    (!report.stages.is_empty()).then(|| Section {
        id: "run".to_string(),
        heading: "This run".to_string(),
        blocks: vec![
            Block::Table(Table {
                columns: vec![("stage", true), ("seconds", false)],
                rows: report
                    .stages
                    .iter()
                    .map(|stage| vec![stage.stage.clone(), fixed(stage.seconds, 2)])
                    .collect(),
            }),
            Block::Paragraph(vec![text(reused_outputs(report))]),
        ],
    })
}

/// Which outputs this run reused from an earlier one.
fn reused_outputs(report: &Report) -> String {
    let group = |kind: &str, names: Vec<&str>| {
        (!names.is_empty()).then(|| format!("{kind} {}", names.join(", ")))
    };
    let graphs = report.graphs.iter().filter(|graph| graph.reused);
    let videos = report.videos.iter().filter(|video| video.reused);
    let studies = report.studies.iter().filter(|study| study.reused);
    let groups: Vec<String> = [
        group("graphs", graphs.map(|graph| graph.name.as_str()).collect()),
        group("videos", videos.map(|video| video.name.as_str()).collect()),
        group(
            "keyframe study results",
            studies.map(|study| study.name.as_str()).collect(),
        ),
    ]
    .into_iter()
    .flatten()
    .collect();
    match groups.is_empty() {
        true => "No output was reused from an earlier run.".to_string(),
        false => format!(
            "Reused from an earlier run (inputs, settings and tool unchanged): {}.",
            groups.join("; ")
        ),
    }
}

fn figures_file() -> Option<Section> {
    Some(Section {
        id: "data".to_string(),
        heading: "Data".to_string(),
        blocks: vec![Block::Paragraph(vec![
            text("All figures are in "),
            link("summary.json", "summary.json"),
            text("."),
        ])],
    })
}

/// The error figures, one row per motion × schedule × scheme.
pub fn error_table(report: &Report) -> Table {
    let columns = vec![
        ("motion", true),
        ("keys", true),
        ("scheme", true),
        ("frames", false),
        ("angle RMS °", false),
        ("angle max °", false),
        ("at (bone, frame)", true),
        ("position RMS cm", false),
        ("position max cm", false),
        ("root RMS cm", false),
        ("root max cm", false),
        ("worst bone (RMS °)", true),
    ];
    let rows = report
        .errors
        .iter()
        .map(|figures| {
            let worst_bone = figures
                .bones
                .first()
                .map(|bone| format!("{} ({})", bone.bone, fixed(bone.rms_degrees, 2)))
                .unwrap_or_default();
            let angle = &figures.joint_angle_degrees;
            vec![
                figures.motion.clone(),
                figures.schedule_label(),
                figures.scheme.name().to_string(),
                figures.frames.to_string(),
                fixed(angle.rms, 2),
                fixed(angle.max, 1),
                format!(
                    "{}, {}",
                    angle.max_bone.as_deref().unwrap_or(""),
                    angle.max_frame
                ),
                fixed(figures.joint_position_cm.rms, 2),
                fixed(figures.joint_position_cm.max, 1),
                fixed(figures.root_position_cm.rms, 2),
                fixed(figures.root_position_cm.max, 1),
                worst_bone,
            ]
        })
        .collect();
    Table { columns, rows }
}

/// The scheme timings.
pub fn timing_table(report: &Report) -> Table {
    let columns = vec![
        ("motion", true),
        ("N", false),
        ("scheme", true),
        ("frames", false),
        ("runs", false),
        ("median ms", false),
        ("min ms", false),
        ("max ms", false),
        ("ns per frame", false),
    ];
    let rows = report
        .timings
        .iter()
        .map(|timing| {
            vec![
                timing.motion.clone(),
                timing.dropped.to_string(),
                timing.scheme.name().to_string(),
                timing.frames.to_string(),
                timing.runs.to_string(),
                fixed(timing.median_ms, 3),
                fixed(timing.min_ms, 3),
                fixed(timing.max_ms, 3),
                fixed(timing.median_ns_per_frame, 0),
            ]
        })
        .collect();
    Table { columns, rows }
}
