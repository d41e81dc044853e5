//! The repository on its own: a clone into a folder that has nothing beside
//! it (no sibling folder, no data anywhere else) runs the shipped spec's graphs
//! and a short preview of its videos, and a successful run prints nothing on
//! stderr (no lines from C libraries). What is checked is the committed
//! state (HEAD), as a user cloning it would get. The spec run is the shipped
//! one without its keyframe studies (written beside it, the clone left as
//! cloned): they read the same motions as the rest, and take most of the
//! run's time; tests/suite/adaptive.rs and library_run.rs run studies.

use std::path::Path;
use std::process::Command;

use crate::util::{TestCommand, program_succeeds, stderr};

#[test]
fn a_clone_with_nothing_beside_it_makes_the_graphs_and_videos() {
    let scratch = tempfile::tempdir().unwrap();
    let clone = scratch.path().join("mocap-interp");
    let repository = Path::new(env!("CARGO_MANIFEST_DIR"));
    program_succeeds(
        Command::new("git")
            .args(["clone", "--quiet", "--no-hardlinks"])
            .arg(repository)
            .arg(&clone),
        "git is needed to clone the repository",
    );
    let beside: Vec<_> = std::fs::read_dir(scratch.path()).unwrap().collect();
    assert_eq!(beside.len(), 1, "the clone is alone in its folder");

    let shipped = std::fs::read_to_string(clone.join("report.toml")).unwrap();
    let without_studies = without_tables(&shipped, "[[keyframe_study]]");
    assert!(
        without_studies.len() < shipped.len(),
        "the shipped spec has studies"
    );
    let spec = scratch.path().join("no-studies.toml");
    std::fs::write(&spec, without_studies).unwrap();
    let report = TestCommand::new([
        "report",
        spec.to_str().unwrap(),
        "--data",
        clone.join("data").to_str().unwrap(),
        "--out",
        clone.join("out").to_str().unwrap(),
        "--only",
        "graphs,videos",
        "--preview-stride",
        "400",
    ])
    .current_dir(&clone)
    .succeeds();
    let stderr = stderr(&report);
    assert_eq!(stderr, "", "a successful run prints nothing on stderr");

    let out = clone.join("out");
    for graph in ["graph1", "graph2", "graph3", "graph4"] {
        for extension in ["png", "svg", "csv"] {
            let path = out.join(format!("graphs/{graph}.{extension}"));
            assert!(path.metadata().unwrap().len() > 0, "{}", path.display());
        }
    }
    for video in [
        "martial-bezier-euler",
        "martial-slerp",
        "martial-bezier-slerp",
    ] {
        // 3261 frames at stride 400: frames 0, 400, …, 3200.
        let frames = std::fs::read_dir(out.join("videos").join(video))
            .unwrap()
            .count();
        assert_eq!(frames, 9, "{video}");
        let mp4 = out.join(format!("videos/{video}.mp4"));
        assert!(mp4.metadata().unwrap().len() > 0, "{}", mp4.display());
    }
}

/// `spec` without the tables headed `header` (each up to the next table).
fn without_tables(spec: &str, header: &str) -> String {
    let mut kept = String::new();
    let mut skipping = false;
    for line in spec.lines() {
        if line.trim_start().starts_with('[') {
            skipping = line.trim() == header;
        }
        if !skipping {
            kept.push_str(line);
            kept.push('\n');
        }
    }
    kept
}
