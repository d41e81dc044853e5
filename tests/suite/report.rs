//! The report: error figures on hand-built cases with known answers, and an
//! end-to-end run whose three outputs agree with each other and whose HTML
//! refers only to files that exist.

use std::path::Path;

use crate::util::*;
use mocap_interp::Scheme;
use mocap_interp::analysis::{ErrorFigures, error_figures};
use mocap_interp::schedule::Schedule;
use mocap_interp::{Keyframes, Motion};

/// Figures computed from a handful of frames agree with the hand values to this.
const HAND_TOLERANCE: f64 = 1e-9;

fn close(actual: f64, expected: f64, what: &str) {
    assert!(
        (actual - expected).abs() < HAND_TOLERANCE,
        "{what}: expected {expected}, got {actual}"
    );
}

/// The error figures of `interpolated` against `input` (tiny skeleton),
/// with keys every N + 1 frames.
fn tiny_figures(input: &Motion, interpolated: &Motion, scheme: Scheme, n: usize) -> ErrorFigures {
    let keys = Keyframes::uniform(input.frame_count(), n).unwrap();
    error_figures(
        &tiny_skeleton(),
        "tiny",
        input,
        interpolated,
        &keys,
        scheme.into(),
        Schedule::Uniform(n),
    )
}

#[test]
fn a_bone_turned_ten_degrees_off_gives_ten_degrees_and_known_centimetres() {
    let input = tiny_motion(&[TinyFrame::default(); 5]);
    let off = TinyFrame {
        arm: [0.0, 0.0, 10.0],
        ..TinyFrame::default()
    };
    // Keys 0 and 4 (N = 3) are exact; frames 1–3 have the arm 10° off about z.
    let interpolated = tiny_motion(&[TinyFrame::default(), off, off, off, TinyFrame::default()]);
    let figures = tiny_figures(&input, &interpolated, Scheme::Slerp, 3);
    assert_eq!(figures.frames, 3);
    close(figures.joint_angle_degrees.max, 10.0, "max angle");
    assert_eq!(figures.joint_angle_degrees.max_bone.as_deref(), Some("arm"));
    // Three bones have dofs (root, arm, hand): RMS over them is 10/√3.
    close(
        figures.joint_angle_degrees.rms,
        10.0 / 3f64.sqrt(),
        "RMS angle",
    );
    let arm = figures
        .bones
        .iter()
        .find(|bone| bone.bone == "arm")
        .unwrap();
    close(arm.rms_degrees, 10.0, "arm RMS");
    assert_eq!(figures.bones[0].bone, "arm", "worst bone first");
    // The arm (2 units along x) turns 10° about z: its end moves 2·2·sin 5°;
    // the tip, at (2, 1.5, 0), moves 2·2.5·sin 5°. One unit is 2.54/0.45 cm.
    let centimetres = 2.54 / 0.45;
    let chord = 2.0 * 5f64.to_radians().sin();
    close(
        figures.joint_position_cm.max,
        chord * 2.5 * centimetres,
        "max joint position",
    );
    assert_eq!(figures.joint_position_cm.max_bone.as_deref(), Some("tip"));
    let joints = [0.0, chord * 2.0, chord * 5f64.sqrt(), chord * 2.5];
    let rms = (joints.iter().map(|d| d * d).sum::<f64>() / 4.0).sqrt() * centimetres;
    close(figures.joint_position_cm.rms, rms, "RMS joint position");
    close(figures.root_position_cm.max, 0.0, "root");
}

#[test]
fn a_root_offset_gives_a_known_root_error() {
    let input = tiny_motion(&[TinyFrame::default(); 3]);
    let moved = TinyFrame {
        root: [3.0, 4.0, 0.0, 0.0, 0.0, 0.0],
        ..TinyFrame::default()
    };
    let interpolated = tiny_motion(&[TinyFrame::default(), moved, TinyFrame::default()]);
    let figures = tiny_figures(&input, &interpolated, Scheme::LinearEuler, 1);
    let expected = 5.0 * 2.54 / 0.45;
    close(figures.root_position_cm.rms, expected, "root RMS");
    close(figures.root_position_cm.max, expected, "root max");
    // Every joint moves with the root.
    close(
        figures.joint_position_cm.max,
        expected,
        "joints move with the root",
    );
    close(figures.joint_angle_degrees.max, 0.0, "no rotation error");
    assert_eq!(figures.worst_frame, 1);
}

/// `src="…"` and `href="…"` values of an HTML page.
fn references(html: &str) -> Vec<String> {
    let mut found = Vec::new();
    for attribute in ["src=\"", "href=\"", "poster=\""] {
        let mut rest = html;
        while let Some(at) = rest.find(attribute) {
            rest = &rest[at + attribute.len()..];
            let end = rest.find('"').unwrap();
            found.push(rest[..end].replace("&amp;", "&"));
            rest = &rest[end..];
        }
    }
    found
}

fn escape_html(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[test]
fn report_end_to_end_outputs_agree_and_reference_existing_files() {
    let run = ReportRun::new(&format!(
        "{RUN_MOTION}\n\
         [[graph]]\nname = \"run-lfemur\"\nmotion = \"run\"\njoint = \"lfemur\"\naxis = \"x\"\nframes = [0, 100]\nn = 10\n\
         schemes = [\"linear-euler\", \"bezier-slerp\"]\n\n\
         [[video]]\nname = \"run-slerp\"\nmotion = \"run\"\nscheme = \"slerp\"\nn = 10\nframes = [0, 60]\nstride = 6\n\n\
         [[analysis]]\nmotion = \"run\"\nn = [4, 10]\n"
    ));
    let Some(output) = run.run_rendered() else {
        return;
    };
    let (out, stdout) = (run.out(), stdout(&output));
    for file in [
        "report.html",
        "report.md",
        "summary.json",
        "graphs/run-lfemur.png",
        "videos/run-slerp.mp4",
    ] {
        assert!(out.join(file).exists(), "{file} exists");
    }
    assert!(stdout.contains("done in"), "{stdout}");

    let html = run.read("report.html");
    let markdown = run.read("report.md");
    let summary: serde_json::Value = run.summary();

    // Every figure the JSON holds is what the HTML and Markdown tables show.
    let errors = summary["errors"].as_array().unwrap();
    // Every scheme × N ∈ {4, 10}, the graph's two at N = 10 and the video's being among them.
    assert_eq!(errors.len(), 2 * Scheme::ALL.len());
    for figures in errors {
        let scheme = figures["scheme"].as_str().unwrap();
        let n = figures["schedule"]["n"].as_u64().unwrap();
        let rms = format!(
            "{:.2}",
            figures["joint_angle_degrees"]["rms"].as_f64().unwrap()
        );
        let position = format!(
            "{:.2}",
            figures["joint_position_cm"]["rms"].as_f64().unwrap()
        );
        let root = format!(
            "{:.2}",
            figures["root_position_cm"]["rms"].as_f64().unwrap()
        );
        let md_row = format!(
            "| run | N = {n} | {scheme} | {} | {rms} |",
            figures["frames"]
        );
        assert!(markdown.contains(&md_row), "Markdown has {md_row}");
        let html_row = format!(
            "<tr><td class=\"l\" data-label=\"motion\">run</td><td class=\"l\" data-label=\"keys\">N = {n}</td><td class=\"l\" data-label=\"scheme\">{scheme}</td><td data-label=\"frames\">{}</td><td data-label=\"angle RMS °\">{rms}</td>",
            figures["frames"]
        );
        assert!(html.contains(&html_row), "HTML has {html_row}");
        for shown in [&position, &root] {
            assert!(
                html.contains(&format!(">{shown}</td>"))
                    && markdown.contains(&format!("| {shown} |"))
            );
        }
    }
    let timings = summary["timings"].as_array().unwrap();
    assert_eq!(
        timings.len(),
        Scheme::ALL.len(),
        "every scheme timed at the graph's and video's N = 10"
    );
    for timing in timings {
        let median = format!("{:.3}", timing["median_ms"].as_f64().unwrap());
        assert!(
            html.contains(&median) && markdown.contains(&median),
            "timing {median} shown"
        );
        assert!(timing["runs"].as_u64().unwrap() >= 5);
    }
    let findings = summary["findings"].as_array().unwrap();
    assert!(!findings.is_empty());
    for finding in findings {
        let text = finding.as_str().unwrap();
        assert!(markdown.contains(text), "Markdown states: {text}");
        assert!(html.contains(&escape_html(text)), "HTML states: {text}");
    }
    assert!(summary["machine"]["cores"].as_u64().unwrap() >= 1);

    // The video's poster and strip come from its worst frame's neighbourhood.
    let video = &summary["videos"][0];
    let worst = video["worst_frame"].as_u64().unwrap();
    let poster = video["poster"]["frame"].as_u64().unwrap();
    assert!(
        poster.abs_diff(worst) <= 6,
        "poster {poster} near worst frame {worst} (stride 6)"
    );
    assert!(video["strip"].as_array().unwrap().len() >= 3);

    // Every file the HTML refers to exists.
    let referenced = references(&html);
    assert!(referenced.iter().any(|path| path.ends_with(".mp4")));
    assert!(
        referenced
            .iter()
            .any(|path| path.starts_with("graphs/") && path.ends_with(".png"))
    );
    for path in referenced {
        if let Some(anchor) = path.strip_prefix('#') {
            assert!(
                html.contains(&format!("id=\"{anchor}\"")),
                "{path} is on the page"
            );
            continue;
        }
        let target = out.join(path.trim_end_matches('/'));
        assert!(
            target.exists(),
            "report.html refers to {path}, which exists"
        );
    }
    // And so does every file the summary lists.
    let listed: Vec<String> = summary["graphs"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|graph| ["png", "svg", "csv"].map(|key| graph[key].as_str().unwrap().to_string()))
        .collect();
    for path in listed {
        assert!(Path::new(&out).join(&path).exists(), "{path}");
    }
    at_a_glance_parts_are_there(&out, &html, &markdown, &summary);
}

/// The summary, the charts, a section per scheme with its parts and worst
/// frame, each video's error curve; the Markdown has the same sections.
fn at_a_glance_parts_are_there(
    out: &Path,
    html: &str,
    markdown: &str,
    summary: &serde_json::Value,
) {
    let lines = summary["summary"].as_array().unwrap();
    assert!(
        (3..=5).contains(&lines.len()),
        "three to five summary lines: {lines:?}"
    );
    assert_eq!(
        summary["headlines"][0]["n"], 10,
        "the graph's and video's N"
    );
    assert!(html.contains("<section id=\"summary\"><h2>At a glance</h2>"));
    let kinds: Vec<&str> = summary["charts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|chart| chart["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["error-growth", "bone-errors"]);
    for name in ["error-against-n-run", "bone-error-run"] {
        for extension in ["png", "svg", "csv"] {
            assert!(out.join(format!("graphs/{name}.{extension}")).exists());
        }
        assert!(html.contains(&format!("src=\"graphs/{name}.png\"")));
        assert!(markdown.contains(&format!("(graphs/{name}.png)")));
    }
    // The charts' data are the error figures: every scheme at every N, and
    // the bones with the largest RMS angle error at the headline N.
    let growth = std::fs::read_to_string(out.join("graphs/error-against-n-run.csv")).unwrap();
    let errors = summary["errors"].as_array().unwrap();
    assert_eq!(growth.lines().count(), 1 + errors.len());
    for figures in errors {
        let scheme: Scheme = figures["scheme"].as_str().unwrap().parse().unwrap();
        let position = &figures["joint_position_cm"];
        let expected = [
            position["rms"].as_f64().unwrap(),
            position["max"].as_f64().unwrap(),
        ];
        let prefix = format!("{},{},", scheme.title(), figures["schedule"]["n"]);
        let line = growth
            .lines()
            .find(|line| line.starts_with(&prefix))
            .unwrap_or_else(|| panic!("{prefix} in\n{growth}"));
        let values: Vec<f64> = line[prefix.len()..]
            .split(',')
            .map(|value| value.parse().unwrap())
            .collect();
        // The JSON reader may round the last digit differently.
        for (value, expected) in values.iter().zip(expected) {
            assert!(
                (value - expected).abs() < 1e-9 * expected.abs().max(1.0),
                "{line}"
            );
        }
    }
    let bones = std::fs::read_to_string(out.join("graphs/bone-error-run.csv")).unwrap();
    let worst_at_10 = errors
        .iter()
        .filter(|figures| figures["schedule"]["n"] == 10)
        .map(|figures| &figures["bones"][0])
        .max_by(|x, y| {
            let value = |bone: &serde_json::Value| bone["rms_degrees"].as_f64().unwrap();
            value(x).total_cmp(&value(y))
        })
        .unwrap();
    let first_bone = bones.lines().nth(1).unwrap().split(',').next().unwrap();
    assert_eq!(first_bone, worst_at_10["bone"].as_str().unwrap(), "{bones}");
    let reviews = summary["reviews"].as_array().unwrap();
    assert_eq!(reviews.len(), Scheme::ALL.len());
    for (review, scheme) in reviews.iter().zip(Scheme::ALL) {
        assert_eq!(review["label"], scheme.title());
        let id = format!("scheme-{}", scheme.name());
        let section = &html[html.find(&format!("<section id=\"{id}\">")).unwrap()..];
        let section = &section[..section.find("</section>").unwrap()];
        for part in [
            "Strengths",
            "Weaknesses",
            "Where it fails",
            scheme.info().method,
        ] {
            assert!(section.contains(part), "{id} has {part}");
        }
        let thumbnail = review["thumbnail"].as_str().unwrap();
        assert!(out.join(thumbnail).exists(), "{thumbnail}");
        assert!(section.contains(&format!("src=\"{thumbnail}\"")));
        assert!(markdown.contains(&format!("## Scheme: {}", scheme.title())));
    }
    // One error curve per video, spanning its frames, with its keyframes.
    assert_eq!(html.matches("<div class=\"player\">").count(), 1);
    assert!(html.contains("data-from=\"0\" data-to=\"60\""));
    // Its ticks are the keys of N = 10 in frames 0–60: 0, 11, 22, 33, 44, 55.
    assert_eq!(html.matches("<line class=\"key\"").count(), 6);
    // A print stylesheet: the page is handed in as a document.
    assert!(html.contains("@media print{"));
    let headings = |text: &str, mark: &str| -> Vec<String> {
        text.lines()
            .filter_map(|line| line.strip_prefix(mark))
            .map(str::to_string)
            .collect()
    };
    let html_headings: Vec<String> = html
        .split("<h2>")
        .skip(1)
        .map(|rest| rest[..rest.find("</h2>").unwrap()].to_string())
        .collect();
    assert_eq!(
        headings(markdown, "## "),
        html_headings,
        "the same sections"
    );
    assert!(!markdown.contains("<script"), "no script in Markdown");
}

#[test]
fn a_graph_named_like_a_summary_chart_is_refused_before_anything_is_written() {
    let run = ReportRun::new(&format!(
        "{RUN_MOTION}\n\
         [[graph]]\nname = \"bone-error-run\"\nmotion = \"run\"\njoint = \"lfemur\"\naxis = \"x\"\nframes = [0, 100]\nn = 10\n\
         schemes = [\"slerp\"]\n"
    ))
    .only("graphs,report");
    let stderr = run.fails();
    let out = run.out();
    assert!(
        stderr.contains("graph 'bone-error-run'") && stderr.contains("summary chart"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing written");
}
