//! A whole report through the library call, `pipeline::run`: every file it
//! says it wrote is there, and the report lists exactly those; a second run
//! reuses them, and a report-only run shows the graphs and videos an
//! earlier run left.

use std::path::Path;

use crate::util::data_dir;
use mocap_interp::pipeline::{Progress, Quiet, RunOptions, RunOutcome, run};
use mocap_interp::spec::Spec;
use mocap_interp::stage::{Made, Stage};

/// A small spec over the CMU run: a graph, a keyframe study, a video of a
/// few frames, and an analysis.
fn small_spec(dir: &Path) -> Spec {
    let path = dir.join("small.toml");
    let text = format!(
        "data = {:?}\n\
         [[motion]]\nname = \"run\"\nskeleton = \"09-run.asf.gz\"\nmotion = \"09_06-run.amc.gz\"\n\
         [[graph]]\nname = \"run-femur\"\nmotion = \"run\"\njoint = \"lfemur\"\naxis = \"x\"\n\
         frames = [0, 60]\nn = 10\nschemes = [\"slerp\", \"bezier-euler\"]\n\
         [[video]]\nname = \"run-slerp\"\nmotion = \"run\"\nscheme = \"slerp\"\nn = 10\n\
         frames = [0, 40]\nstride = 10\nexports = [\"bvh\", \"glb\"]\n\
         [[keyframe_study]]\nname = \"run-keys\"\nmotion = \"run\"\nkeys = [10, 20]\n\
         [[analysis]]\nmotion = \"run\"\nn = [10, 20]\n",
        data_dir().display().to_string()
    );
    std::fs::write(&path, text).unwrap();
    Spec::load(&path, None).expect("the spec is valid")
}

/// The lines a run says.
#[derive(Default)]
struct Lines(Vec<String>);

impl Progress for Lines {
    fn line(&mut self, line: &str) {
        self.0.push(line.to_string());
    }
}

fn run_or_skip(
    spec: &Spec,
    options: &RunOptions,
    progress: &mut impl Progress,
) -> Option<RunOutcome> {
    match run(spec, options, progress) {
        Ok(outcome) => Some(outcome),
        Err(error) if format!("{error:#}").contains("no graphics adapter") => {
            assert_ne!(
                std::env::var("CI").as_deref(),
                Ok("true"),
                "CI=true and no renderer: {error:#}"
            );
            eprintln!("skipping: {error:#}");
            None
        }
        Err(error) => panic!("the run fails: {error:#}"),
    }
}

fn assert_all_there(outcome: &RunOutcome) {
    let files = outcome.files();
    assert!(!files.is_empty());
    for file in &files {
        assert!(file.is_file(), "{} is not there", file.display());
    }
}

#[test]
fn a_whole_report_runs_through_the_library_and_returns_the_files_it_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let spec = small_spec(dir.path());
    let out = dir.path().join("out");
    let mut lines = Lines::default();
    let Some(outcome) = run_or_skip(&spec, &RunOptions::new(&out), &mut lines) else {
        return;
    };
    assert_all_there(&outcome);
    assert_eq!(outcome.graphs.len(), 1);
    assert_eq!(outcome.study_figures.len(), 1);
    assert_eq!(
        outcome.report.len(),
        3,
        "report.html, report.md, summary.json"
    );
    let video = &outcome.videos[0];
    assert_eq!(video.made, Made::Now);
    assert_eq!(video.files.frames, vec![0, 10, 20, 30, 40]);
    assert!(video.files.mp4.is_some());
    let exports: Vec<_> = video
        .files
        .exports
        .iter()
        .map(|(format, _)| *format)
        .collect();
    assert_eq!(
        exports,
        ["bvh", "glb"],
        "the spec's exports, in its order, and no AMC"
    );
    assert!(video.files.exports.iter().all(|(_, path)| path.is_file()));
    assert!(!outcome.thumbnails.is_empty(), "each scheme's worst frame");
    assert!(!outcome.charts.is_empty(), "the summary charts");
    let stages: Vec<&str> = outcome.stages.iter().map(|time| time.stage).collect();
    assert_eq!(stages.first(), Some(&"interpolate"));
    assert_eq!(stages.last(), Some(&"report"));
    // Every file the report links is one the run returned.
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let files = outcome.files();
    assert!(files.contains(&out.join("videos/run-slerp/frame-00020.png")));
    for line in [
        "\"png\": \"graphs/run-femur.png\"",
        "\"mp4\": \"videos/run-slerp.mp4\"",
    ] {
        assert!(summary.contains(line), "{line} in summary.json");
    }
    assert!(
        lines
            .0
            .iter()
            .any(|line| line.contains("wrote") && line.contains("run-femur.png")),
        "{:?}",
        lines.0
    );

    let first_markdown = std::fs::read_to_string(out.join("report.md")).unwrap();

    // Again: everything the manifest records is reused, and still there.
    let again = run(&spec, &RunOptions::new(&out), &mut Quiet).unwrap();
    assert_all_there(&again);
    assert!(again.graphs.iter().all(|graph| graph.made == Made::Reused));
    assert_eq!(again.videos[0].made, Made::Reused);
    assert_eq!(again.videos[0].files.frames, vec![0, 10, 20, 30, 40]);
    assert_eq!(again.files().len(), files.len(), "the same files");

    // The report alone shows what the earlier runs left.
    let options = RunOptions {
        only: vec![Stage::Report],
        ..RunOptions::new(&out)
    };
    let report_only = run(&spec, &options, &mut Quiet).unwrap();
    assert_all_there(&report_only);
    assert!(
        report_only
            .graphs
            .iter()
            .all(|graph| graph.made == Made::Earlier)
    );
    assert_eq!(report_only.videos[0].made, Made::Earlier);
    assert_eq!(report_only.files().len(), files.len(), "the same files");
    let links = |markdown: &str| -> Vec<String> {
        markdown
            .split(['(', ')', '"'])
            .filter(|part| part.starts_with("videos/") || part.starts_with("thumbnails/"))
            .map(str::to_string)
            .collect()
    };
    let after = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(!links(&first_markdown).is_empty());
    assert_eq!(
        links(&after),
        links(&first_markdown),
        "the same frames and thumbnails"
    );
}
