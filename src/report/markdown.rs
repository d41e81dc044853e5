//! `report.md`: the same report for a code-hosting site (relative links,
//! pipe tables; videos as links with their poster frame).

use std::fmt::Write as _;

use super::{Report, Table};

/// Makes text safe inside a Markdown table cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

fn table(w: &mut String, table: &Table) {
    let headings: Vec<String> = table
        .columns
        .iter()
        .map(|(heading, _)| cell(heading))
        .collect();
    let _ = writeln!(w, "| {} |", headings.join(" | "));
    let rules: Vec<&str> = table
        .columns
        .iter()
        .map(|(_, text)| if *text { "---" } else { "---:" })
        .collect();
    let _ = writeln!(w, "|{}|", rules.join("|"));
    for row in &table.rows {
        let cells: Vec<String> = row.iter().map(|value| cell(value)).collect();
        let _ = writeln!(w, "| {} |", cells.join(" | "));
    }
}

pub fn render(report: &Report) -> String {
    let mut md = String::new();
    let w = &mut md;
    let _ = writeln!(w, "# Motion capture interpolation\n");
    let _ = writeln!(
        w,
        "{} from `{}` on {} ({} cores){}.\n",
        report.generated_by,
        report.spec,
        report.machine.cpu,
        report.machine.cores,
        report
            .renderer
            .as_deref()
            .map(|adapter| format!("; frames rendered with {adapter}"))
            .unwrap_or_default()
    );
    for motion in &report.motions {
        let _ = writeln!(
            w,
            "- {}: `{}`, {} frames ({:.2} s at 120 fps)",
            motion.name, motion.motion, motion.frames, motion.seconds
        );
    }
    let _ = writeln!(w, "\n## Findings\n");
    for finding in &report.findings {
        let _ = writeln!(w, "- {finding}");
    }
    if !report.graphs.is_empty() {
        let _ = writeln!(w, "\n## Graphs\n");
        for graph in &report.graphs {
            let schemes: Vec<&str> = graph.schemes.iter().map(|scheme| scheme.title()).collect();
            let _ = writeln!(
                w,
                "**{}**: {} rotation about {}, frames {}–{}, N = {}, {}: input, {} ([CSV]({}), [SVG]({}))\n\n![{}]({})\n",
                graph.name,
                graph.joint,
                graph.axis.to_uppercase(),
                graph.frames[0],
                graph.frames[1],
                graph.n,
                graph.motion,
                schemes.join(" and "),
                graph.csv,
                graph.svg,
                graph.name,
                graph.png
            );
        }
    }
    if !report.videos.is_empty() {
        let _ = writeln!(
            w,
            "\n## Videos\n\nRed: the input. Green: the interpolated motion, drawn over the input with a slight depth bias, so red shows exactly where the two differ.\n"
        );
        for video in &report.videos {
            let title = video.title();
            let _ = writeln!(w, "### {title}\n");
            if let Some(mp4) = &video.mp4 {
                let _ = write!(w, "[MP4]({mp4}) · ");
            }
            let _ = write!(w, "[PNG sequence]({}/)", video.frames_folder);
            if let Some(stats) = &video.rendered {
                let _ = write!(w, " · {}", stats.describe());
            }
            let _ = writeln!(w, "\n");
            if !video.strip.is_empty() {
                if let Some(frame) = video.worst_frame {
                    let _ = writeln!(
                        w,
                        "Around frame {frame}, where the interpolated pose is furthest from the input:\n"
                    );
                }
                let header: Vec<String> = video
                    .strip
                    .iter()
                    .map(|frame| format!("frame {}", frame.frame))
                    .collect();
                let _ = writeln!(w, "| {} |", header.join(" | "));
                let _ = writeln!(w, "|{}|", vec!["---"; video.strip.len()].join("|"));
                let images: Vec<String> = video
                    .strip
                    .iter()
                    .map(|frame| format!("![frame {}]({})", frame.frame, frame.png))
                    .collect();
                let _ = writeln!(w, "| {} |\n", images.join(" | "));
            }
        }
    }
    if !report.errors.is_empty() {
        let _ = writeln!(
            w,
            "\n## Error figures\n\nOver the interpolated frames only. Angles: rotation between interpolated and input rotation per bone with dofs, degrees. Positions: forward-kinematics joint distance, centimetres.\n"
        );
        table(w, &report.error_table());
    }
    if !report.timings.is_empty() {
        let _ = writeln!(
            w,
            "\n## Computation time\n\nRepeated in-process runs on {} ({} cores): median, fastest, slowest.\n",
            report.machine.cpu, report.machine.cores
        );
        table(w, &report.timing_table());
    }
    if !report.stages.is_empty() {
        let _ = writeln!(w, "\n## This run\n");
        table(w, &report.stage_table());
    }
    let _ = writeln!(w, "\nAll figures are in [summary.json](summary.json).");
    md
}
