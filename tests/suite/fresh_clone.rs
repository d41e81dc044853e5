//! The repository on its own: a clone into a folder that has nothing beside
//! it (no sibling folder, no data anywhere else) runs the shipped spec's graphs
//! and a short preview of its videos, and a successful run prints nothing on
//! stderr (no lines from C libraries). What is checked is the committed
//! state (HEAD), as a user cloning it would get.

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

    let report = TestCommand::new([
        "report",
        "report.toml",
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
