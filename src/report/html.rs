//! `report.html`: the [`Document`] as one self-contained page (inline style,
//! relative links) that opens from disk. Written with maud: its templates are
//! Rust, checked when the crate compiles, and every piece of text is escaped
//! by construction (only the fixed style sheet is inserted unescaped), so no
//! spec name or file name can break the page.

use maud::{DOCTYPE, Markup, PreEscaped, html};

use super::ErrorCurve;
use super::document::{Block, Document, Figure, Inline, Section, Swatch, Table};

const STYLE: &str = "\
*,*::before,*::after{box-sizing:border-box}\
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1100px;margin:2rem auto;padding:0 1rem;color:#222;line-height:1.45;overflow-wrap:break-word}\
h1{font-size:1.8rem;margin-bottom:.2rem}h2{margin-top:2.2rem;border-bottom:1px solid #ddd;padding-bottom:.2rem}h3{margin:1.2rem 0 .3rem}\
.meta{color:#666;font-size:.9rem}nav.contents{font-size:.9rem;line-height:1.7}figure{margin:1rem 0}figure img{max-width:100%;height:auto;border:1px solid #eee}\
figcaption{color:#555;font-size:.9rem}table{border-collapse:collapse;margin:.6rem 0;font-size:.85rem;max-width:100%}\
th,td{border:1px solid #ddd;padding:.25rem .45rem;text-align:right}th{background:#f6f6f6;font-weight:600;vertical-align:bottom}td{white-space:nowrap}td.l,th.l{text-align:left}\
.strip{display:flex;gap:4px;flex-wrap:wrap}.strip figure{margin:0;width:19%}.strip img{width:100%;height:auto}\
figure.thumb{max-width:400px}\
video{display:block;max-width:100%;height:auto;border:1px solid #eee;background:#fff}ul li{margin:.35rem 0}\
.player{display:flex;flex-wrap:wrap;gap:1rem;align-items:flex-start}.player video{flex:0 1 480px;min-width:0;width:480px}\
.curve{flex:1 1 300px;min-width:0}.curve svg{display:block;width:100%;height:160px;border:1px solid #ddd;background:#fafafa;cursor:crosshair}\
.curve polyline{fill:none;stroke:#1aa838;stroke-width:1.5;vector-effect:non-scaling-stroke}.curve .key{stroke:#555;stroke-width:1;vector-effect:non-scaling-stroke}\
.curve .axis{display:flex;justify-content:space-between;color:#555;font-size:.8rem}.curve .cursor{stroke:#db211f;stroke-width:2;vector-effect:non-scaling-stroke}.curve p{margin:.2rem 0;color:#555;font-size:.85rem}\
.print-only{display:none}\
.red{color:#db211f;font-weight:600}.green{color:#1aa838;font-weight:600}\
@media (max-width:1000px){table.wide,table.wide tbody,table.wide tr,table.wide td{display:block}table.wide thead{display:none}\
table.wide tr{display:flex;flex-wrap:wrap;gap:0 .9rem;border:1px solid #ddd;margin:.3rem 0;padding:.2rem .4rem}\
table.wide td{display:inline;border:none;text-align:left;white-space:nowrap;padding:0}table.wide td::before{content:attr(data-label) ' ';color:#777}}\
@media print{body{max-width:none;margin:0;font-size:10.5pt}video,.curve,.player{display:none}.print-only{display:block;max-width:60%;height:auto}\
section{break-before:page}section#summary{break-before:auto}figure,table,tr,img{break-inside:avoid}\
figure img{max-width:100%;max-height:24cm;height:auto}a{color:inherit}}";

/// Moves each video's cursor along its error curve and seeks the video where
/// the curve is clicked (plain JavaScript, nothing fetched).
const SCRIPT: &str = "\
document.querySelectorAll('.player').forEach(function(player){\
var video=player.querySelector('video'),svg=player.querySelector('svg'),cursor=svg.querySelector('.cursor'),d=svg.dataset;\
var first=+d.first,step=+d.step,fps=+d.fps,from=+d.from,to=+d.to,span=Math.max(1,to-from);\
function frameAt(t){return first+Math.floor(t*fps+1e-6)*step;}\
function show(){var x=(frameAt(video.currentTime)-from)/span*1000;cursor.setAttribute('x1',x);cursor.setAttribute('x2',x);}\
function follow(){show();if(!video.paused&&!video.ended){requestAnimationFrame(follow);}}\
video.addEventListener('timeupdate',show);video.addEventListener('seeked',show);video.addEventListener('play',follow);\
svg.addEventListener('click',function(event){var box=svg.getBoundingClientRect();\
var frame=from+(event.clientX-box.left)/box.width*span;var t=Math.max(0,((frame-first)/step+0.5)/fps);\
if(isFinite(video.duration)){t=Math.min(t,video.duration);}video.currentTime=t;show();});\
show();});";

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
                nav.contents {
                    "Contents: "
                    @for (index, section) in document.sections.iter().enumerate() {
                        @if index > 0 { " · " }
                        a href=(format!("#{}", section.id)) { (section.heading) }
                    }
                }
                @for section in &document.sections { (section_html(section)) }
                script { (PreEscaped(SCRIPT)) }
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
        Block::Video {
            mp4,
            poster,
            size,
            curve,
        } => {
            let video = html! {
                video controls preload="metadata" width=(size.0) height=(size.1) poster=[poster] {
                    source src=(mp4) type="video/mp4";
                }
                @if let Some(poster) = poster {
                    img.print-only src=(poster) alt="the video's worst frame" width=(size.0) height=(size.1);
                }
            };
            match curve {
                Some(curve) => html! { div.player { (video) (curve_html(curve)) } },
                None => video,
            }
        }
        Block::Thumbnail(figure) => {
            html! { div.thumb-wrap { (figure_html_class(figure, Some("thumb"))) } }
        }
        Block::Strip(figures) => html! {
            div.strip { @for figure in figures { (figure_html(figure)) } }
        },
        Block::Table(table) => table_html(table),
    }
}

fn figure_html(figure: &Figure) -> Markup {
    figure_html_class(figure, None)
}

fn figure_html_class(figure: &Figure, class: Option<&str>) -> Markup {
    html! {
        figure id=[&figure.id] class=[class] {
            img src=(figure.image) alt=(figure.alt) width=(figure.size.0) height=(figure.size.1) loading="lazy";
            figcaption { (inlines(&figure.caption)) }
        }
    }
}

fn table_html(table: &Table) -> Markup {
    let class = |text: bool| text.then_some("l");
    // Tables of many columns reflow into one block per row on narrow pages.
    let wide = (table.columns.len() > WIDE_TABLE_COLUMNS).then_some("wide");
    html! {
        table class=[wide] {
            thead {
                tr { @for (heading, text) in &table.columns { th class=[class(*text)] { (heading) } } }
            }
            tbody {
                @for row in &table.rows {
                    tr {
                        @for (value, (heading, text)) in row.iter().zip(&table.columns) {
                            td class=[class(*text)] data-label=(heading) { (value) }
                        }
                    }
                }
            }
        }
    }
}

/// Tables with more columns than this reflow on narrow pages.
const WIDE_TABLE_COLUMNS: usize = 8;

/// Width and height of an error curve's drawing, in its own units.
const CURVE_BOX: (f64, f64) = (1000.0, 200.0);

/// A video's per-frame error as an inline SVG (frames across, keyframes as
/// ticks, a cursor the script moves), under a line that says what it shows.
fn curve_html(curve: &ErrorCurve) -> Markup {
    let [from, to] = curve.frames;
    let span = (to - from).max(1) as f64;
    let top = curve.top_cm.max(1e-3) as f64;
    let (worst_index, worst) =
        curve
            .values
            .iter()
            .enumerate()
            .fold((0, 0.0f32), |best, (index, &value)| {
                if value > best.1 { (index, value) } else { best }
            });
    let x = |frame: usize| (frame - from) as f64 / span * CURVE_BOX.0;
    let y = |value: f32| CURVE_BOX.1 - value as f64 / top * (CURVE_BOX.1 * 0.92);
    let points: Vec<String> = curve
        .values
        .iter()
        .enumerate()
        .map(|(index, &value)| format!("{:.1},{:.1}", x(from + index), y(value)))
        .collect();
    let view_box = format!("0 0 {} {}", CURVE_BOX.0, CURVE_BOX.1);
    html! {
        div.curve {
            svg viewBox=(view_box) preserveAspectRatio="none" role="img"
                aria-label="largest joint-position error per frame; click to seek"
                data-first=(curve.first) data-step=(curve.step) data-fps=(curve.fps)
                data-from=(from) data-to=(to) {
                @for &key in &curve.keys {
                    line.key x1=(format!("{:.1}", x(key))) x2=(format!("{:.1}", x(key))) y1=(CURVE_BOX.1) y2=(CURVE_BOX.1 - 14.0) {}
                }
                polyline points=(points.join(" ")) {}
                line.cursor x1="0" x2="0" y1="0" y2=(CURVE_BOX.1) {}
            }
            div.axis { span { (from) } span { "frame" } span { (to) } }
            p {
                "Largest joint-position error of each frame (height: 0 to " (format!("{top:.1}")) " cm, the same for every video of this motion); up to "
                (format!("{worst:.1}")) " cm at frame " (from + worst_index) ". Ticks: the " (curve.keys.len())
                " keyframes; red line: the video's frame. Click the curve to go to a frame."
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
