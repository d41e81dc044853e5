//! `report.md`: the [`Document`] for a code-hosting site (relative links,
//! pipe tables; videos as links with their poster frame).

use std::fmt::Write as _;

use super::document::{Block, Document, Figure, Inline, Section, Table};

/// The document as Markdown.
pub fn render(document: &Document) -> String {
    let mut md = format!("# {}\n\n{}\n", document.title, inlines(&document.byline));
    for section in &document.sections {
        section_markdown(&mut md, section);
    }
    md
}

fn section_markdown(md: &mut String, section: &Section) {
    let _ = writeln!(md, "\n## {}", section.heading);
    for block in &section.blocks {
        md.push('\n');
        block_markdown(md, block);
    }
}

fn block_markdown(md: &mut String, block: &Block) {
    match block {
        Block::Paragraph(content) => {
            let _ = writeln!(md, "{}", inlines(content));
        }
        Block::List(items) => {
            for item in items {
                let _ = writeln!(md, "- {}", inlines(item));
            }
        }
        Block::Subheading { text, .. } => {
            let _ = writeln!(md, "### {text}");
        }
        Block::Figure(figure) | Block::Thumbnail(figure) => figure_markdown(md, figure),
        Block::Video {
            mp4, poster, curve, ..
        } => {
            match poster {
                Some(poster) => {
                    let _ = writeln!(md, "[![the video's worst frame]({poster})]({mp4})");
                }
                None => {
                    let _ = writeln!(md, "[MP4]({mp4})");
                }
            }
            if let Some(curve) = curve {
                let _ = writeln!(md, "\n{}", curve_summary(curve));
            }
        }
        Block::Strip(figures) => strip_markdown(md, figures),
        Block::Table(table) => table_markdown(md, table),
    }
}

fn figure_markdown(md: &mut String, figure: &Figure) {
    let _ = writeln!(
        md,
        "{}\n\n![{}]({})",
        inlines(&figure.caption),
        figure.alt,
        figure.image
    );
}

/// Frames side by side: a one-row table of images under their captions.
fn strip_markdown(md: &mut String, figures: &[Figure]) {
    let captions: Vec<String> = figures
        .iter()
        .map(|figure| cell(&inlines(&figure.caption)))
        .collect();
    let _ = writeln!(md, "| {} |", captions.join(" | "));
    let _ = writeln!(md, "|{}|", vec!["---"; figures.len()].join("|"));
    let images: Vec<String> = figures
        .iter()
        .map(|figure| format!("![{}]({})", figure.alt, figure.image))
        .collect();
    let _ = writeln!(md, "| {} |", images.join(" | "));
}

fn table_markdown(md: &mut String, table: &Table) {
    let headings: Vec<String> = table
        .columns
        .iter()
        .map(|(heading, _)| cell(heading))
        .collect();
    let _ = writeln!(md, "| {} |", headings.join(" | "));
    let rules: Vec<&str> = table
        .columns
        .iter()
        .map(|(_, text)| if *text { "---" } else { "---:" })
        .collect();
    let _ = writeln!(md, "|{}|", rules.join("|"));
    for row in &table.rows {
        let cells: Vec<String> = row.iter().map(|value| cell(value)).collect();
        let _ = writeln!(md, "| {} |", cells.join(" | "));
    }
}

fn inlines(content: &[Inline]) -> String {
    content
        .iter()
        .map(|inline| match inline {
            Inline::Text(text) => text.clone(),
            Inline::Code(text) => format!("`{text}`"),
            Inline::Strong(text) => format!("**{text}**"),
            Inline::Link { text, href } => format!("[{text}]({href})"),
            Inline::Swatch { text, .. } => format!("**{text}**"),
        })
        .collect()
}

/// The error curve in words (the page draws it beside the video).
fn curve_summary(curve: &super::ErrorCurve) -> String {
    let (at, worst) = curve
        .values
        .iter()
        .enumerate()
        .fold((0, 0.0f32), |best, (index, &value)| {
            if value > best.1 { (index, value) } else { best }
        });
    format!(
        "Largest joint-position error per frame over frames {}–{}: up to {worst:.1} cm (frame {}); {} keyframes in the range.",
        curve.frames[0],
        curve.frames[1],
        curve.frames[0] + at,
        curve.keys.len()
    )
}

/// Makes text safe inside a Markdown table cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}
