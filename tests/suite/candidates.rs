//! Motion files as candidates: `{ file = "…", label = "…" }` wherever a
//! scheme name goes in the spec gives a graph column, an overlay video and
//! error rows, measured exactly as a built-in scheme's result would be.

use std::path::Path;

use crate::util::*;
use mocap_interp::spec::Spec;
use serde_json::Value;

/// A data folder holding the run clip and `mine.amc`: SLERP's result at
/// N = 10, written by `interpolate`, as a student's own output would be.
fn data_with_a_candidate() -> Dir {
    let dir = Dir::new();
    for name in ["09-run.asf.gz", "09_06-run.amc.gz"] {
        std::fs::copy(data_file(name), dir.join(name)).unwrap();
    }
    mocap_interp_ok(&[
        "interpolate",
        path_str(&dir.join("09-run.asf.gz")),
        path_str(&dir.join("09_06-run.amc.gz")),
        "--method",
        "slerp",
        "-n",
        "10",
        "-o",
        path_str(&dir.join("mine.amc")),
    ]);
    dir
}

const MINE: &str = "{ file = \"mine.amc\", label = \"mine\" }";

#[test]
fn a_motion_file_gets_a_graph_column_an_overlay_video_and_error_rows() {
    let data = data_with_a_candidate();
    let spec = format!(
        "{RUN_MOTION}\n[[graph]]\nname = \"g\"\nmotion = \"run\"\njoint = \"lfemur\"\naxis = \"x\"\nframes = [0, 140]\nn = 10\nschemes = [\"slerp\", {MINE}]\n\n\
         [[video]]\nname = \"v\"\nmotion = \"run\"\nscheme = {MINE}\nn = 10\nframes = [0, 40]\n\n\
         [[analysis]]\nmotion = \"run\"\nn = [10]\nschemes = [\"slerp\", {MINE}]\n"
    );
    let run = ReportRun::new(&spec).data(data.path()).preview_stride(8);
    run.run();
    let out = run.out();

    // The graph's CSV: a column named by the label, equal to SLERP's (the
    // file is SLERP's result, written exactly).
    let csv = run.read("graphs/g.csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("frame,input,slerp,mine"));
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[2], cells[3], "row {line}");
    }

    // The overlay video: frames and MP4.
    assert!(out.join("videos/v/frame-00000.png").is_file());
    assert!(out.join("videos/v/frame-00040.png").is_file());
    assert!(out.join("videos/v.mp4").is_file());

    // The error rows: the file's figures are SLERP's, named by label and file.
    let summary: Value = run.summary();
    let errors = summary["errors"].as_array().unwrap();
    let row = |label: &str| {
        errors
            .iter()
            .find(|figures| figures["label"] == label)
            .unwrap_or_else(|| panic!("an errors[] row for {label}"))
    };
    let (mine, slerp) = (row("mine"), row("slerp"));
    assert!(mine["scheme"].is_null());
    assert_eq!(mine["file"], "mine.amc");
    assert_eq!(mine["schedule"]["n"], 10);
    for figure in [
        "joint_angle_degrees",
        "joint_position_cm",
        "root_position_cm",
        "frames",
        "worst_frame",
    ] {
        assert_eq!(mine[figure], slerp[figure], "{figure}");
    }
    assert_eq!(summary["videos"][0]["scheme"], "mine");
    assert_eq!(summary["graphs"][0]["schemes"][1], "mine");
    let html = run.read("report.html");
    // A section of its own, saying where its frames come from.
    assert!(html.contains("read from mine.amc"), "the file's section");
    assert!(
        out.join("thumbnails/file-mine/frame-00000.png").exists()
            || html.contains("thumbnails/file-mine/")
    );
}

fn spec_error(data: &Path, text: &str) -> String {
    Spec::parse(Path::new("spec.toml"), text, Some(data))
        .map(|_| String::from("(no error)"))
        .unwrap_or_else(|error| error.to_string())
}

#[test]
fn a_bad_motion_file_entry_is_an_error_at_its_place_in_the_spec() {
    let data = data_with_a_candidate();
    // The first two frames of mine.amc: a motion file that is too short.
    let text = std::fs::read_to_string(data.path().join("mine.amc")).unwrap();
    let short = &text[..text.find("\n3\n").unwrap() + 1];
    std::fs::write(data.path().join("short.amc"), short).unwrap();
    let analysis = |schemes: &str| {
        format!("{RUN_MOTION}\n[[analysis]]\nmotion = \"run\"\nn = [10]\nschemes = [{schemes}]\n")
    };
    let cases = [
        (
            analysis("{ file = \"mine.amc\" }"),
            "spec.toml:9:12: a motion file needs label, as in { file = \"mine.amc\", label = \"mine\" }",
        ),
        (
            analysis("{ file = \"mine.amc\", label = \"slerp\" }"),
            "spec.toml:9:12: label 'slerp' is taken by a built-in column or scheme",
        ),
        (
            analysis("{ file = \"mine.amc\", label = \"Bezier SLERP\" }"),
            "spec.toml:9:12: label 'Bezier SLERP' is taken by a built-in column or scheme",
        ),
        (
            analysis("{ file = \"mine.amc\", label = \"a\\tb\" }"),
            "spec.toml:9:12: label 'a\tb' holds \\t, a control character",
        ),
        (
            analysis("{ file = \"mine.amc\", label = \"m\", n = 3 }"),
            "spec.toml:9:12: unknown key `n` in a motion file: expected file and label, as in { file = \"mine.amc\", label = \"mine\" }",
        ),
        (
            analysis("{ file = \"theirs.amc\", label = \"m\" }"),
            "spec.toml:9:12: no such file: DATA/theirs.amc (data folder DATA)",
        ),
        (
            analysis("{ file = \"short.amc\", label = \"m\" }"),
            "spec.toml:9:12: DATA/short.amc has 2 frames, but motion 'run' (DATA/09_06-run.amc.gz) has 141: a motion file must be the same motion, frame for frame",
        ),
        (
            analysis(
                "{ file = \"mine.amc\", label = \"m\" }, { file = \"short.amc\", label = \"m\" }",
            ),
            "spec.toml:9:48: label 'm' already names mine.amc: give each file its own label",
        ),
        (
            analysis("3"),
            "spec.toml:9:12: expected a scheme name (linear-euler, bezier-euler, slerp, bezier-slerp or squad) or a motion file { file = \"mine.amc\", label = \"mine\" }, found integer",
        ),
        (
            format!(
                "{RUN_MOTION}\n[[video]]\nname = \"v\"\nmotion = \"run\"\nscheme = {MINE}\nkeys = 20\n"
            ),
            "spec.toml:9:10: motion file 'mine' needs n (its keys, every N+1 frames): adaptive keys (20 adaptive keys) are chosen for a scheme",
        ),
    ];
    let folder = data.path().display().to_string();
    let mismatches: Vec<String> = cases
        .iter()
        .filter_map(|(text, expected)| {
            let actual = spec_error(data.path(), text).replace(&folder, "DATA");
            (actual != *expected).then(|| format!("expected: {expected}\n  actual: {actual}"))
        })
        .collect();
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n\n"));
}

#[test]
fn a_label_with_a_comma_and_a_quote_is_quoted_in_every_csv() {
    let data = data_with_a_candidate();
    let label = r#"{ file = "mine.amc", label = "my \"best\", v2" }"#;
    let spec = format!(
        "{RUN_MOTION}\n[[graph]]\nname = \"g\"\nmotion = \"run\"\njoint = \"lfemur\"\naxis = \"x\"\nframes = [0, 20]\nn = 10\nschemes = [\"slerp\", {label}]\n\n\
         [[analysis]]\nmotion = \"run\"\nn = [10]\nschemes = [\"slerp\", {label}]\n"
    );
    let spec_path = data.path().join("spec.toml");
    std::fs::write(&spec_path, spec).unwrap();
    let out = data.path().join("out");
    let output = mocap_interp(&[
        "report",
        &spec_path.display().to_string(),
        "--data",
        &data.path().display().to_string(),
        "--out",
        &out.display().to_string(),
        "--only",
        "graphs,report",
    ]);
    assert!(output.status.success(), "{output:?}");
    let quoted = r#""my ""best"", v2""#;
    let graph = std::fs::read_to_string(out.join("graphs/g.csv")).unwrap();
    assert_eq!(
        graph.lines().next(),
        Some(format!("frame,input,slerp,{quoted}").as_str())
    );
    assert!(graph.lines().skip(1).all(|row| row.split(',').count() == 4));
    let bones = std::fs::read_to_string(out.join("graphs/bone-error-run.csv")).unwrap();
    assert!(
        bones
            .lines()
            .next()
            .unwrap()
            .ends_with(&format!(",{quoted}")),
        "{bones}"
    );
}
