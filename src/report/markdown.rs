//! `report.md`: the [`Document`] for a code-hosting site (relative links,
//! pipe tables; videos as links with their poster frame).
//!
//! Every string is escaped ([`escape`]): labels, titles and file names come
//! from the user, and the document's structure (its [`Inline`] kinds) is
//! the only formatting, so `*`, `_`, `` ` ``, `[` and HTML such as
//! `<script>` show as the characters they are.

use std::fmt::Write as _;

use super::document::{Block, Document, Figure, Inline, Section, Table};

/// The document as Markdown.
pub fn render(document: &Document) -> String {
    let mut md = format!(
        "# {}\n\n{}\n",
        escape(&document.title),
        inlines(&document.byline)
    );
    for section in &document.sections {
        section_markdown(&mut md, section);
    }
    md
}

fn section_markdown(md: &mut String, section: &Section) {
    let _ = writeln!(md, "\n## {}", escape(&section.heading));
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
            let _ = writeln!(md, "### {}", escape(text));
        }
        Block::Figure(figure) | Block::Thumbnail(figure) => figure_markdown(md, figure),
        Block::Video {
            mp4, poster, curve, ..
        } => {
            match poster {
                Some(poster) => {
                    let (poster, mp4) = (destination(poster), destination(mp4));
                    let _ = writeln!(md, "[![the video's worst frame]({poster})]({mp4})");
                }
                None => {
                    let _ = writeln!(md, "[MP4]({})", destination(mp4));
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
        escape(&figure.alt),
        destination(&figure.image)
    );
}

/// Frames side by side: a one-row table of images under their captions.
fn strip_markdown(md: &mut String, figures: &[Figure]) {
    let captions: Vec<String> = figures
        .iter()
        .map(|figure| inlines(&figure.caption))
        .collect();
    let _ = writeln!(md, "| {} |", captions.join(" | "));
    let _ = writeln!(md, "|{}|", vec!["---"; figures.len()].join("|"));
    let images: Vec<String> = figures
        .iter()
        .map(|figure| format!("![{}]({})", escape(&figure.alt), destination(&figure.image)))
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
            Inline::Text(text) => escape(text),
            Inline::Code(text) => code(text),
            Inline::Strong(text) | Inline::Swatch { text, .. } => format!("**{}**", escape(text)),
            Inline::Link { text, href } => format!("[{}]({})", escape(text), destination(href)),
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
    escape(text)
}

/// Text as itself in Markdown (and in a table cell): Markdown's
/// metacharacters backslash-escaped, HTML's as entities, line breaks as
/// spaces (a label cannot end a paragraph or a table row).
pub fn escape(text: &str) -> String {
    let mut escaped = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\\' | '`' | '*' | '_' | '[' | ']' | '|' | '~' | '#' | '!' => {
                escaped.push('\\');
                escaped.push(c);
            }
            '<' => escaped.push_str("&lt;"),
            '>' => escaped.push_str("&gt;"),
            '&' => escaped.push_str("&amp;"),
            '\n' | '\r' => escaped.push(' '),
            _ => escaped.push(c),
        }
    }
    escaped
}

/// Text as a code span: fenced by more backticks than it holds in a row,
/// so no content ends it early (HTML inside a code span is shown as text).
fn code(text: &str) -> String {
    let text = text.replace(['\n', '\r'], " ");
    let longest_run = text.split(|c| c != '`').map(str::len).max().unwrap_or(0);
    let fence = "`".repeat(longest_run + 1);
    let pad = match text.starts_with('`') || text.ends_with('`') {
        true => " ",
        false => "",
    };
    format!("{fence}{pad}{text}{pad}{fence}")
}

/// A link destination that cannot end the link early or start HTML.
fn destination(href: &str) -> String {
    let mut encoded = String::with_capacity(href.len());
    for c in href.chars() {
        match c {
            ' ' | '(' | ')' | '<' | '>' | '[' | ']' | '`' | '"' | '\'' | '\\' => {
                let mut buffer = [0u8; 4];
                for byte in c.encode_utf8(&mut buffer).bytes() {
                    encoded.push_str(&format!("%{byte:02X}"));
                }
            }
            _ => encoded.push(c),
        }
    }
    encoded
}
