//! `report.html`: one self-contained page (inline style, relative links) that
//! opens from disk: findings, the graphs, each video with a poster frame and
//! a strip of frames around its worst moment, and the tables.

use std::fmt::Write as _;

use super::{Report, Table};

/// Escapes text for HTML element content and attribute values.
fn escape(text: &str) -> String {
    let mut escaped = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => escaped.push_str("&amp;"),
            '<' => escaped.push_str("&lt;"),
            '>' => escaped.push_str("&gt;"),
            '"' => escaped.push_str("&quot;"),
            '\'' => escaped.push_str("&#39;"),
            _ => escaped.push(c),
        }
    }
    escaped
}

const STYLE: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1100px;margin:2rem auto;padding:0 1rem;color:#222;line-height:1.45}\
h1{font-size:1.8rem;margin-bottom:.2rem}h2{margin-top:2.2rem;border-bottom:1px solid #ddd;padding-bottom:.2rem}\
.meta{color:#666;font-size:.9rem}figure{margin:1rem 0}figure img{max-width:100%;height:auto;border:1px solid #eee}\
figcaption{color:#555;font-size:.9rem}table{border-collapse:collapse;margin:.6rem 0;font-size:.9rem}\
th,td{border:1px solid #ddd;padding:.25rem .55rem;text-align:right;white-space:nowrap}.table{overflow-x:auto}th{background:#f6f6f6}td.l,th.l{text-align:left}\
.strip{display:flex;gap:4px;flex-wrap:wrap}.strip figure{margin:0;width:19%}.strip img{width:100%;height:auto}\
video{max-width:100%;height:auto;border:1px solid #eee;background:#fff}ul.findings li{margin:.35rem 0}\
.legend .red{color:#db211f;font-weight:600}.legend .green{color:#1aa838;font-weight:600}";

fn table(w: &mut String, table: &Table) {
    let class = |text: bool| if text { " class=\"l\"" } else { "" };
    let _ = write!(w, "<div class=\"table\"><table><tr>");
    for (heading, text) in &table.columns {
        let _ = write!(w, "<th{}>{}</th>", class(*text), escape(heading));
    }
    let _ = writeln!(w, "</tr>");
    for row in &table.rows {
        let _ = write!(w, "<tr>");
        for (value, (_, text)) in row.iter().zip(&table.columns) {
            let _ = write!(w, "<td{}>{}</td>", class(*text), escape(value));
        }
        let _ = writeln!(w, "</tr>");
    }
    let _ = writeln!(w, "</table></div>");
}

pub fn render(report: &Report) -> String {
    let mut html = String::new();
    let w = &mut html;
    let _ = write!(
        w,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Motion capture interpolation report</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
    );
    let _ = writeln!(w, "<h1>Motion capture interpolation</h1>");
    let _ = writeln!(
        w,
        "<p class=\"meta\">{} from {} on {} ({} cores){}.</p>",
        escape(&report.generated_by),
        escape(&report.spec),
        escape(&report.machine.cpu),
        report.machine.cores,
        report
            .renderer
            .as_deref()
            .map(|adapter| format!("; frames rendered with {}", escape(adapter)))
            .unwrap_or_default()
    );
    let _ = writeln!(w, "<p>Motions: {}.</p>", {
        let list: Vec<String> = report
            .motions
            .iter()
            .map(|motion| {
                format!(
                    "{} (<code>{}</code>, {} frames, {:.2} s at 120 fps)",
                    escape(&motion.name),
                    escape(&motion.motion),
                    motion.frames,
                    motion.seconds
                )
            })
            .collect();
        list.join("; ")
    });

    let _ = writeln!(w, "<h2>Findings</h2>\n<ul class=\"findings\">");
    for finding in &report.findings {
        let _ = writeln!(w, "<li>{}</li>", escape(finding));
    }
    let _ = writeln!(w, "</ul>");

    if !report.graphs.is_empty() {
        let _ = writeln!(w, "<h2>Graphs</h2>");
        for graph in &report.graphs {
            let schemes: Vec<&str> = graph.schemes.iter().map(|scheme| scheme.title()).collect();
            let _ = writeln!(
                w,
                "<figure id=\"{name}\"><img src=\"{png}\" alt=\"{alt}\" width=\"1600\" height=\"900\" loading=\"lazy\"><figcaption><b>{name}</b>: {joint} rotation about {axis}, frames {first}–{last}, N = {n}, {motion}: input, {schemes}. Data: <a href=\"{csv}\">CSV</a>, <a href=\"{svg}\">SVG</a>.</figcaption></figure>",
                name = escape(&graph.name),
                png = escape(&graph.png),
                alt = escape(&format!(
                    "{} {} {}",
                    graph.joint,
                    graph.axis,
                    schemes.join(" vs ")
                )),
                joint = escape(&graph.joint),
                axis = graph.axis.to_uppercase(),
                first = graph.frames[0],
                last = graph.frames[1],
                n = graph.n,
                motion = escape(&graph.motion),
                schemes = escape(&schemes.join(" and ")),
                csv = escape(&graph.csv),
                svg = escape(&graph.svg),
            );
        }
    }

    if !report.videos.is_empty() {
        let _ = writeln!(w, "<h2>Videos</h2>");
        let _ = writeln!(
            w,
            "<p class=\"legend\"><span class=\"red\">Red</span>: the input. <span class=\"green\">Green</span>: the interpolated motion, drawn over the input with a slight depth bias, so red shows exactly where the two differ.</p>"
        );
        for video in &report.videos {
            let title = video.title();
            let _ = writeln!(
                w,
                "<h3 id=\"{}\">{}</h3>",
                escape(&video.name),
                escape(&title)
            );
            match &video.mp4 {
                Some(mp4) => {
                    let poster = video
                        .poster
                        .as_ref()
                        .map(|frame| format!(" poster=\"{}\"", escape(&frame.png)))
                        .unwrap_or_default();
                    let _ = writeln!(
                        w,
                        "<video controls preload=\"metadata\" width=\"640\" height=\"480\"{poster}><source src=\"{}\" type=\"video/mp4\"></video>",
                        escape(mp4)
                    );
                }
                None => {
                    let _ = writeln!(w, "<p>No MP4 for this video in this output folder.</p>");
                }
            }
            let _ = writeln!(
                w,
                "<p>PNG sequence: <a href=\"{0}/\">{0}/</a>.",
                escape(&video.frames_folder)
            );
            if let Some(stats) = &video.rendered {
                let _ = write!(w, " Rendered {}.", escape(&stats.describe()));
            }
            let _ = writeln!(w, "</p>");
            if !video.strip.is_empty() {
                let around = video
                    .worst_frame
                    .map(|frame| format!("around frame {frame}, where the interpolated pose is furthest from the input"))
                    .unwrap_or_else(|| "from the start".to_string());
                let _ = writeln!(
                    w,
                    "<p>Frames {}:</p>\n<div class=\"strip\">",
                    escape(&around)
                );
                for frame in &video.strip {
                    let _ = writeln!(
                        w,
                        "<figure><img src=\"{}\" alt=\"frame {}\" width=\"640\" height=\"480\" loading=\"lazy\"><figcaption>frame {}</figcaption></figure>",
                        escape(&frame.png),
                        frame.frame,
                        frame.frame
                    );
                }
                let _ = writeln!(w, "</div>");
            }
        }
    }

    if !report.errors.is_empty() {
        let _ = writeln!(w, "<h2>Error figures</h2>");
        let _ = writeln!(
            w,
            "<p>Over the interpolated frames only (keyframes are exact). Joint angle: the angle of the rotation between interpolated and input rotation of each bone with dofs (root included), degrees. Joint position: distance between interpolated and input joint positions by forward kinematics, centimetres (one ASF unit = 2.54/length cm). Root: distance between root positions.</p>"
        );
        table(w, &report.error_table());
    }
    if !report.timings.is_empty() {
        let _ = writeln!(w, "<h2>Computation time</h2>");
        let _ = writeln!(
            w,
            "<p>Each scheme run repeatedly in-process on the whole motion (all interpolated frames, all bones) on {} with {} cores: median, fastest and slowest run.</p>",
            escape(&report.machine.cpu),
            report.machine.cores
        );
        table(w, &report.timing_table());
    }
    if !report.stages.is_empty() {
        let _ = writeln!(w, "<h2>This run</h2>");
        table(w, &report.stage_table());
    }
    let _ = writeln!(
        w,
        "<p class=\"meta\">All figures are in <a href=\"summary.json\">summary.json</a>.</p>\n</body>\n</html>"
    );
    html
}
