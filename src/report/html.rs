//! `report.html`: the [`Document`] as one self-contained page (inline style,
//! relative links) that opens from disk. Written with maud: its templates are
//! Rust, checked when the crate compiles, and every piece of text is escaped
//! by construction (only the fixed style sheet is inserted unescaped), so no
//! spec name or file name can break the page.

use maud::{DOCTYPE, Markup, PreEscaped, html};

use super::document::{Block, Document, Figure, Inline, Section, Swatch, Table};

const STYLE: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1100px;margin:2rem auto;padding:0 1rem;color:#222;line-height:1.45}\
h1{font-size:1.8rem;margin-bottom:.2rem}h2{margin-top:2.2rem;border-bottom:1px solid #ddd;padding-bottom:.2rem}\
.meta{color:#666;font-size:.9rem}figure{margin:1rem 0}figure img{max-width:100%;height:auto;border:1px solid #eee}\
figcaption{color:#555;font-size:.9rem}table{border-collapse:collapse;margin:.6rem 0;font-size:.9rem}\
th,td{border:1px solid #ddd;padding:.25rem .55rem;text-align:right;white-space:nowrap}.table{overflow-x:auto}th{background:#f6f6f6}td.l,th.l{text-align:left}\
.strip{display:flex;gap:4px;flex-wrap:wrap}.strip figure{margin:0;width:19%}.strip img{width:100%;height:auto}\
video{max-width:100%;height:auto;border:1px solid #eee;background:#fff}ul.findings li{margin:.35rem 0}\
.red{color:#db211f;font-weight:600}.green{color:#1aa838;font-weight:600}";

/// The page's HTML.
pub fn render(document: &Document) -> String {
    html! {
        (DOCTYPE)
        html lang="en" {
            head {
                meta charset="utf-8";
                meta name="viewport" content="width=device-width, initial-scale=1";
                title { (document.title) " report" }
                style { (PreEscaped(STYLE)) }
            }
            body {
                h1 { (document.title) }
                p.meta { (inlines(&document.byline)) }
                @for section in &document.sections { (section_html(section)) }
            }
        }
    }
    .into_string()
}

fn section_html(section: &Section) -> Markup {
    html! {
        section id=(section.id) {
            h2 { (section.heading) }
            @for block in &section.blocks { (block_html(block)) }
        }
    }
}

fn block_html(block: &Block) -> Markup {
    match block {
        Block::Paragraph(content) => html! { p { (inlines(content)) } },
        Block::List(items) => html! {
            ul.findings { @for item in items { li { (inlines(item)) } } }
        },
        Block::Subheading { id, text } => html! { h3 id=(id) { (text) } },
        Block::Figure(figure) => figure_html(figure),
        Block::Video { mp4, poster, size } => html! {
            video controls preload="metadata" width=(size.0) height=(size.1) poster=[poster] {
                source src=(mp4) type="video/mp4";
            }
        },
        Block::Strip(figures) => html! {
            div.strip { @for figure in figures { (figure_html(figure)) } }
        },
        Block::Table(table) => table_html(table),
    }
}

fn figure_html(figure: &Figure) -> Markup {
    html! {
        figure id=[&figure.id] {
            img src=(figure.image) alt=(figure.alt) width=(figure.size.0) height=(figure.size.1) loading="lazy";
            figcaption { (inlines(&figure.caption)) }
        }
    }
}

fn table_html(table: &Table) -> Markup {
    let class = |text: bool| text.then_some("l");
    html! {
        div.table {
            table {
                tr { @for (heading, text) in &table.columns { th class=[class(*text)] { (heading) } } }
                @for row in &table.rows {
                    tr {
                        @for (value, (_, text)) in row.iter().zip(&table.columns) {
                            td class=[class(*text)] { (value) }
                        }
                    }
                }
            }
        }
    }
}

fn inlines(content: &[Inline]) -> Markup {
    html! {
        @for inline in content {
            @match inline {
                Inline::Text(text) => (text),
                Inline::Code(text) => code { (text) },
                Inline::Strong(text) => b { (text) },
                Inline::Link { text, href } => a href=(href) { (text) },
                Inline::Swatch { colour, text } => span class=(swatch_class(*colour)) { (text) },
            }
        }
    }
}

fn swatch_class(colour: Swatch) -> &'static str {
    match colour {
        Swatch::Red => "red",
        Swatch::Green => "green",
    }
}
