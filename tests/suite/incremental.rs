//! Incremental report runs: each output (a graph's files, a video's frames
//! and MP4, a keyframe study's results and figure) is made only when its
//! inputs changed. Each test copies two shipped clips into a temporary data
//! folder, writes a small spec of its own, and runs `mocap-interp report`
//! twice or more with a short `--preview-stride`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use crate::util::*;

const CLIPS: [&str; 4] = [
    "09-run.asf.gz",
    "09_06-run.amc.gz",
    "07-walk.asf.gz",
    "07_05-walk.amc.gz",
];

/// Two motions; a graph, a video and (for run) a keyframe study on each.
fn spec_text(walk_video_n: usize) -> String {
    format!(
        r#"data = "data"

[[motion]]
name = "run"
skeleton = "09-run.asf.gz"
motion = "09_06-run.amc.gz"

[[motion]]
name = "walk"
skeleton = "07-walk.asf.gz"
motion = "07_05-walk.amc.gz"

[[graph]]
name = "run-lfemur"
motion = "run"
joint = "lfemur"
axis = "x"
frames = [0, 100]
n = 10
schemes = ["linear-euler", "slerp"]

[[graph]]
name = "walk-root"
motion = "walk"
joint = "root"
axis = "z"
frames = [0, 200]
n = 10
schemes = ["bezier-euler"]

[[video]]
name = "run-slerp"
motion = "run"
scheme = "slerp"
n = 10

[[video]]
name = "walk-bezier"
motion = "walk"
scheme = "bezier-slerp"
n = {walk_video_n}
frames = [0, 160]

[[keyframe_study]]
name = "run-keys"
motion = "run"
keys = [10, 20]
schemes = ["linear-euler", "slerp"]
bounds = [2]
"#
    )
}

/// A spec and its data in a temporary folder, and its report runs.
struct Project {
    run: ReportRun,
}

impl Project {
    fn new() -> Project {
        let run = ReportRun::new(&spec_text(10)).preview_stride(4);
        for clip in CLIPS {
            run.dir().write(
                Path::new("data").join(clip),
                std::fs::read(data_file(clip)).unwrap(),
            );
        }
        Project { run }
    }

    /// A project after its first report run, and its outputs then; `None`
    /// where there is no renderer (outside CI).
    fn after_a_first_run() -> Option<(Project, Snapshot)> {
        let project = Project::new();
        project.report(&[])?;
        let outputs = project.outputs();
        Some((project, outputs))
    }

    fn out(&self) -> PathBuf {
        self.run.out()
    }

    fn write_spec(&self, text: &str) {
        std::fs::write(self.run.spec(), text).unwrap();
    }

    fn append_to_spec(&self, text: &str) {
        let mut spec = std::fs::read_to_string(self.run.spec()).unwrap();
        spec.push_str(text);
        self.write_spec(&spec);
    }

    /// Runs the report; `None` where there is no renderer (outside CI).
    fn report(&self, extra: &[&str]) -> Option<String> {
        let output = self.run.run_rendered_with(extra)?;
        Some(stdout(&output))
    }

    fn summary(&self) -> serde_json::Value {
        self.run.summary()
    }

    /// Every file under `out/graphs` and `out/videos`, as it is now.
    fn outputs(&self) -> Snapshot {
        let mut files = BTreeMap::new();
        for folder in ["graphs", "videos"] {
            collect_files(&self.out(), &self.out().join(folder), &mut files);
        }
        Snapshot(files)
    }
}

/// A file's bytes and identity on disk: rewriting it changes its
/// modification time (and, replaced atomically, its inode).
#[derive(PartialEq)]
struct FileState {
    bytes: Vec<u8>,
    modified: SystemTime,
    inode: u64,
}

fn inode(meta: &std::fs::Metadata) -> u64 {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        meta.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = meta;
        0
    }
}

fn collect_files(out: &Path, folder: &Path, files: &mut BTreeMap<String, FileState>) {
    for entry in std::fs::read_dir(folder).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            collect_files(out, &path, files);
            continue;
        }
        let meta = std::fs::metadata(&path).unwrap();
        let name = path
            .strip_prefix(out)
            .unwrap()
            .to_string_lossy()
            .into_owned();
        files.insert(
            name,
            FileState {
                bytes: std::fs::read(&path).unwrap(),
                modified: meta.modified().unwrap(),
                inode: inode(&meta),
            },
        );
    }
}

/// Whether a path is one of the report's summary charts.
fn is_summary_chart(path: &str) -> bool {
    ["graphs/error-against-n-", "graphs/bone-error-"]
        .iter()
        .any(|prefix| path.starts_with(prefix))
}

/// Output files by path relative to the output folder.
struct Snapshot(BTreeMap<String, FileState>);

impl Snapshot {
    /// The files whose path starts with `prefix`, but for the report's
    /// summary charts: they follow the error figures (an analysis added, a
    /// video's N changed), are written only when their bytes change, and
    /// are checked on their own below.
    fn under<'a>(&'a self, prefix: &'a str) -> impl Iterator<Item = (&'a String, &'a FileState)> {
        self.0
            .iter()
            .filter(move |(path, _)| path.starts_with(prefix) && !is_summary_chart(path))
    }

    /// Every file under `prefix` is still there, with the same bytes,
    /// modification time and inode.
    fn untouched_in(&self, now: &Snapshot, prefix: &str) {
        let mut count = 0;
        for (path, before) in self.under(prefix) {
            let after = now.0.get(path).unwrap_or_else(|| panic!("{path} is gone"));
            assert!(after == before, "{path} was left as it was");
            count += 1;
        }
        assert!(count > 0, "files under {prefix}");
        assert_eq!(
            count,
            now.under(prefix).count(),
            "no file added under {prefix}"
        );
    }

    /// Every file under `prefix` was written anew (a new modification time).
    fn remade_in(&self, now: &Snapshot, prefix: &str) {
        let mut count = 0;
        for (path, before) in self.under(prefix) {
            let after = now.0.get(path).unwrap_or_else(|| panic!("{path} is gone"));
            assert!(after.modified != before.modified, "{path} was written anew");
            count += 1;
        }
        assert!(count > 0, "files under {prefix}");
    }
}

const RUN_VIDEO: &str = "videos/run-slerp";
const WALK_VIDEO: &str = "videos/walk-bezier";

/// `reused` of the summary's entry `name` in `list` (graphs, videos, studies).
fn reused(summary: &serde_json::Value, list: &str, name: &str) -> bool {
    summary[list]
        .as_array()
        .unwrap()
        .iter()
        .find(|entry| entry["name"] == name)
        .unwrap_or_else(|| panic!("{list} has {name}"))["reused"]
        .as_bool()
        .unwrap()
}

#[test]
fn adding_an_analysis_or_a_graph_renders_no_video_and_leaves_every_frame() {
    let project = Project::new();
    let Some(first) = project.report(&[]) else {
        return;
    };
    assert!(!first.contains("reused"), "nothing to reuse yet:\n{first}");
    let markdown = std::fs::read_to_string(project.out().join("report.md")).unwrap();
    assert!(markdown.contains("No output was reused from an earlier run."));
    let before = project.outputs();
    let first_summary = project.summary();

    project.append_to_spec("\n[[analysis]]\nmotion = \"walk\"\nn = [5]\n");
    let second = project.report(&[]).unwrap();
    let after = project.outputs();
    before.untouched_in(&after, "videos/");
    before.untouched_in(&after, "graphs/");
    // The summary charts follow the figures: the per-bone charts at the
    // videos' N did not change, so their files are left as they were.
    for path in ["graphs/bone-error-run.png", "graphs/bone-error-walk.png"] {
        assert!(before.0[path] == after.0[path], "{path} was left as it was");
    }
    for video in [RUN_VIDEO, WALK_VIDEO] {
        assert!(second.contains(&format!("reused {}", project.out().join(video).display())));
    }
    assert!(second.contains("reused the results of keyframe study 'run-keys'"));
    let summary = project.summary();
    assert!(reused(&summary, "videos", "walk-bezier") && reused(&summary, "videos", "run-slerp"));
    assert!(
        summary["videos"][0].get("rendered").is_none(),
        "not rendered now: the key is absent, as the README says"
    );
    assert!(summary["renderer"].is_null(), "no renderer was started");
    // The report reflects the whole spec: the new analysis is measured.
    let walk_n5 = summary["errors"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|figures| figures["motion"] == "walk" && figures["schedule"]["n"] == 5)
        .count();
    assert_eq!(walk_n5, mocap_interp::Scheme::ALL.len());
    // The reused study results are the computed ones, to the last bit.
    let study = |summary: &serde_json::Value| {
        let mut study = summary["studies"][0].clone();
        study.as_object_mut().unwrap().remove("reused");
        study
    };
    assert_eq!(study(&summary), study(&first_summary));
    assert!(reused(&summary, "studies", "run-keys"));

    project.append_to_spec(
        "\n[[graph]]\nname = \"run-root\"\nmotion = \"run\"\njoint = \"root\"\naxis = \"y\"\n\
         frames = [0, 140]\nn = 5\nschemes = [\"squad\"]\n",
    );
    let third = project.report(&[]).unwrap();
    let latest = project.outputs();
    before.untouched_in(&latest, "videos/");
    before.untouched_in(&latest, "graphs/walk-root.");
    assert!(third.contains(&format!(
        "wrote {}",
        project.out().join("graphs/run-root.png").display()
    )));
    let summary = project.summary();
    assert!(!reused(&summary, "graphs", "run-root"));
    assert!(reused(&summary, "graphs", "run-lfemur"));
    let markdown = std::fs::read_to_string(project.out().join("report.md")).unwrap();
    assert!(
        markdown.contains("Reused from an earlier run (inputs, settings and tool unchanged): graphs run-lfemur, walk-root; videos run-slerp, walk-bezier; keyframe study results run-keys."),
        "{markdown}"
    );
}

#[test]
fn changing_one_videos_n_renders_that_video_only() {
    let Some((project, before)) = Project::after_a_first_run() else {
        return;
    };
    project.write_spec(&spec_text(20));
    let second = project.report(&[]).unwrap();
    let after = project.outputs();
    before.remade_in(&after, WALK_VIDEO);
    before.untouched_in(&after, RUN_VIDEO);
    before.untouched_in(&after, "graphs/");
    assert!(second.contains(&format!(
        "wrote {}/",
        project.out().join(WALK_VIDEO).display()
    )));
    let summary = project.summary();
    assert!(!reused(&summary, "videos", "walk-bezier"));
    assert!(summary["videos"][1]["rendered"].is_object());
    assert!(reused(&summary, "videos", "run-slerp"));
}

#[test]
fn force_makes_everything_anew() {
    let Some((project, before)) = Project::after_a_first_run() else {
        return;
    };
    let second = project.report(&["--force"]).unwrap();
    before.remade_in(&project.outputs(), "");
    assert!(!second.contains("reused"), "{second}");
    let summary = project.summary();
    for (list, name) in [
        ("graphs", "run-lfemur"),
        ("videos", "run-slerp"),
        ("studies", "run-keys"),
    ] {
        assert!(!reused(&summary, list, name), "{name} made anew");
    }
    // What --force made is recorded: the next run reuses it all.
    let forced = project.outputs();
    let third = project.report(&[]).unwrap();
    forced.untouched_in(&project.outputs(), "");
    assert!(!third.contains("frames/s"), "no video rendered:\n{third}");
}

#[test]
fn a_deleted_or_corrupted_frame_renders_its_video_again() {
    let project = Project::new();
    let Some(_) = project.report(&[]) else {
        return;
    };
    let out = project.out();
    let deleted = out.join(RUN_VIDEO).join("frame-00004.png");
    std::fs::remove_file(&deleted).unwrap();
    let corrupted = out.join(WALK_VIDEO).join("frame-00008.png");
    let mut damaged = std::fs::read(&corrupted).unwrap();
    let middle = damaged.len() / 2;
    damaged[middle] ^= 0x5a;
    std::fs::write(&corrupted, &damaged).unwrap();
    let before = project.outputs();

    let second = project.report(&[]).unwrap();
    let after = project.outputs();
    for video in [RUN_VIDEO, WALK_VIDEO] {
        before.remade_in(&after, video);
        assert!(second.contains(&format!("wrote {}/", out.join(video).display())));
    }
    before.untouched_in(&after, "graphs/");
    assert!(deleted.exists(), "the deleted frame is there again");
    // (Rendering the same frame twice need not give the same bytes, so the
    // check is that the damage is gone and the frame decodes.)
    let repaired = std::fs::read(&corrupted).unwrap();
    assert!(repaired != damaged, "the corrupted frame is replaced");
    let mut decoder = png::Decoder::new(std::io::Cursor::new(repaired))
        .read_info()
        .unwrap();
    let mut pixels = vec![0; decoder.output_buffer_size().unwrap()];
    decoder
        .next_frame(&mut pixels)
        .expect("the new frame decodes");
    assert_eq!((decoder.info().width, decoder.info().height), (640, 480));
}

/// Moves the walk's root by one unit at frame 2 (AMC frame 3), written back
/// as plain text under the same name.
fn change_walk_motion(project: &Project) {
    let path = project.run.dir().join("data/07_05-walk.amc.gz");
    let text = String::from_utf8(mocap_interp::formats::read_file(&path).unwrap()).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let frame = lines.iter().position(|line| line.trim() == "3").unwrap();
    let root = &mut lines[frame + 1];
    let mut values: Vec<String> = root.split_whitespace().map(str::to_string).collect();
    assert_eq!(values[0], "root");
    let x: f64 = values[1].parse().unwrap();
    values[1] = (x + 1.0).to_string();
    *root = values.join(" ");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn a_changed_amc_remakes_what_uses_it() {
    let Some((project, before)) = Project::after_a_first_run() else {
        return;
    };
    change_walk_motion(&project);
    let second = project.report(&[]).unwrap();
    let after = project.outputs();
    before.remade_in(&after, WALK_VIDEO);
    before.remade_in(&after, "graphs/walk-root.");
    before.untouched_in(&after, RUN_VIDEO);
    before.untouched_in(&after, "graphs/run-");
    assert!(second.contains("reused the results of keyframe study 'run-keys'"));
    let summary = project.summary();
    assert!(!reused(&summary, "graphs", "walk-root"));
    assert!(reused(&summary, "graphs", "run-lfemur"));
}

#[test]
fn a_corrupt_manifest_gives_a_full_run_and_no_error() {
    let Some((project, before)) = Project::after_a_first_run() else {
        return;
    };
    let manifest = project.out().join(".mocap-interp-manifest.json");
    assert!(manifest.exists());
    std::fs::write(&manifest, b"{\"format\": 1, \"outputs\": [tru").unwrap();
    let second = project.report(&[]).unwrap();
    assert!(second.contains("is not a manifest"), "{second}");
    assert!(!second.contains("reused"), "{second}");
    before.remade_in(&project.outputs(), "");

    // The manifest written anew makes the next run reuse everything.
    let remade = project.outputs();
    let third = project.report(&[]).unwrap();
    remade.untouched_in(&project.outputs(), "");
    assert!(third.contains("reused the results of keyframe study 'run-keys'"));
}

#[test]
fn a_rerun_takes_the_adaptive_keys_it_selected_from_the_manifest() {
    let project = Project::new();
    project.append_to_spec("\n[[analysis]]\nmotion = \"walk\"\nkeys = [12]\n");
    let Some(first) = project.report(&[]) else {
        return;
    };
    assert!(!first.contains("reused the adaptive keys"), "{first}");
    let first_errors = project.summary()["errors"].clone();

    let second = project.report(&[]).unwrap();
    let cases = mocap_interp::Scheme::ALL.len();
    let reused_keys = format!("reused the adaptive keys of {cases} analysis cases");
    assert!(second.contains(&reused_keys), "{second}");
    assert_eq!(project.summary()["errors"], first_errors);

    // Another input: the keys are selected again.
    change_walk_motion(&project);
    let third = project.report(&[]).unwrap();
    assert!(!third.contains("reused the adaptive keys"), "{third}");
}

#[test]
fn a_bvh_motion_read_in_another_unit_is_studied_again() {
    let spec = |unit: &str| {
        format!(
            "data = \"data\"\n\n[[motion]]\nname = \"run\"\nfile = \"run.bvh\"\nunit = \"{unit}\"\n\n\
             [[keyframe_study]]\nname = \"run-keys\"\nmotion = \"run\"\nkeys = [10]\n\
             schemes = [\"linear-euler\"]\nbounds = [2]\n"
        )
    };
    let run = ReportRun::new(&spec("cm")).only("graphs");
    let bvh = run.dir().join("data/run.bvh");
    std::fs::create_dir_all(bvh.parent().unwrap()).unwrap();
    let (asf, amc) = (data_file("09-run.asf.gz"), data_file("09_06-run.amc.gz"));
    mocap_interp_ok(&["convert", path_str(&asf), path_str(&amc), path_str(&bvh)]);
    let studied = "keyframe study 'run-keys': 1 key counts and 1 bounds selected";
    assert!(stdout(&run.run()).contains(studied));
    let again = stdout(&run.run());
    assert!(
        again.contains("reused the results of keyframe study 'run-keys'"),
        "{again}"
    );
    std::fs::write(run.spec(), spec("mm")).unwrap();
    let in_millimetres = stdout(&run.run());
    assert!(in_millimetres.contains(studied), "{in_millimetres}");
}
