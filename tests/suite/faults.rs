//! The faults a hostile user finds (issue 19): huge and endless inputs,
//! FIFOs, two runs into one folder, a grade over no frame, outputs that
//! collide, labels that break `report.md`. Each test failed before its fix.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use crate::util::*;

fn text(path: &Path) -> String {
    path.display().to_string()
}

/// Runs the binary with `envs`, killed after `limit` (a hang fails the test
/// instead of stopping the suite), under an 8 GiB address-space limit (a
/// reader that grows without end fails instead of exhausting the machine).
fn run_bounded(args: &[&str], envs: &[(&str, &str)], limit: Duration) -> Output {
    let mut command = Command::new("sh");
    command
        .arg("-c")
        .arg("ulimit -v 8388608; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_mocap-interp"))
        .args(args)
        .envs(envs.iter().copied());
    output_within(&mut command, limit)
}

/// `report SPEC --data DATA --out OUT --only graphs`, bounded as
/// [`run_bounded`] bounds it.
fn report_graphs(spec: &Path, data: &Path, out: &Path) -> Output {
    let args = [
        "report",
        &text(spec),
        "--data",
        &text(data),
        "--out",
        &text(out),
        "--only",
        "graphs",
    ];
    run_bounded(&args, &[], Duration::from_secs(120))
}

fn run_asf() -> PathBuf {
    data_file("09-run.asf.gz")
}

fn run_amc() -> PathBuf {
    data_file("09_06-run.amc.gz")
}

/// `interpolate` of the run clip (SLERP, N = 10) into `output`, with its
/// keyframes into `keyframes_out`.
fn interpolate_run_with_keyframes_out(output: &Path, keyframes_out: &Path) -> Output {
    let (asf, amc) = (run_asf(), run_amc());
    let rest = ["--method", "slerp", "-n", "10", "-o", path_str(output)];
    TestCommand::on_motion("interpolate", &asf, &amc, &rest)
        .arg("--keyframes-out")
        .arg(keyframes_out)
        .output()
}

/// A failed command: exit 1, one `error:` line, no panic or backtrace.
fn assert_clean_failure(output: &Output) -> String {
    let message = stderr(output);
    assert_eq!(output.status.code(), Some(1), "{message}");
    assert!(message.starts_with("error: "), "{message}");
    assert!(
        !message.contains("panicked") && !message.contains("backtrace"),
        "{message}"
    );
    message
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    encoder.write_all(bytes).unwrap();
    encoder.finish().unwrap()
}

// ------------------------------------------------ item 3: huge inputs

#[test]
fn a_gzip_bomb_is_refused_at_the_stated_cap() {
    let dir = tempfile::tempdir().unwrap();
    // 24 MiB of short valid-looking lines, a few hundred KiB compressed.
    let mut body = String::from(":FULLY-SPECIFIED\n:DEGREES\n");
    while body.len() < 24 << 20 {
        body.push_str("# a comment line, as many as fit\n");
    }
    let bomb = dir.path().join("bomb.amc.gz");
    std::fs::write(&bomb, gzip(body.as_bytes())).unwrap();
    let by_variable = run_bounded(
        &["info", &text(&run_asf()), &text(&bomb)],
        &[("MOCAP_INTERP_MAX_INPUT_SIZE", "4MiB")],
        Duration::from_secs(60),
    );
    let message = assert_clean_failure(&by_variable);
    assert!(message.contains(&text(&bomb)), "{message}");
    assert!(message.contains("more than 4 MiB"), "{message}");
    assert!(message.contains("--max-input-size"), "{message}");
    let by_option = run_bounded(
        &[
            "info",
            "--max-input-size",
            "8M",
            &text(&run_asf()),
            &text(&bomb),
        ],
        &[],
        Duration::from_secs(60),
    );
    assert!(assert_clean_failure(&by_option).contains("more than 8 MiB"));
}

#[test]
fn dev_zero_as_a_candidate_ends_with_an_error() {
    let (asf, amc) = (run_asf(), run_amc());
    let args = motion_args("compare", &asf, &amc, &["/dev/zero", "-n", "4"]);
    let output = run_bounded(&args, &[], Duration::from_secs(60));
    let message = assert_clean_failure(&output);
    assert!(
        message.contains("/dev/zero:1: the line is longer than 1 MiB"),
        "{message}"
    );
    assert!(message.len() < 400, "{} bytes", message.len());
}

#[test]
fn a_huge_line_and_a_long_token_are_quoted_in_sixty_characters() {
    let dir = tempfile::tempdir().unwrap();
    let header = ":FULLY-SPECIFIED\n:DEGREES\n1\n";
    let cases = [
        ("line.amc", format!("{header}{}\n", "x".repeat(3 << 20))),
        (
            "token.amc",
            format!("{header}root {} 0 0 0 0 0\n", "7".repeat(5000) + "q"),
        ),
    ];
    for (name, contents) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, contents).unwrap();
        let output = run_bounded(
            &["info", &text(&run_asf()), &text(&path)],
            &[],
            Duration::from_secs(60),
        );
        let message = assert_clean_failure(&output);
        assert!(
            message.contains(&format!("{}:4:", path.display())),
            "{message}"
        );
        assert!(message.contains("…'"), "the quote is cut: {message}");
        assert!(
            message.len() < 400,
            "{name}: {} bytes: {message}",
            message.len()
        );
    }
}

// -------------------------------------------- item 10: ASF keys twice

#[test]
fn an_asf_key_given_twice_is_an_error_naming_both_lines() {
    let cases = [
        (
            "  length 0.45\n",
            "  length 0.45\n  length 3.0\n",
            "'length' is given twice in :units: on line 6 and on line 7",
        ),
        (
            "   axis XYZ\n",
            "   axis XYZ\n   axis ZYX\n",
            "'axis' is given twice in :root: on line 10 and on line 11",
        ),
        (
            ":bonedata\n",
            ":units\n  mass 1\n:bonedata\n",
            "':units' is given twice: on line 4 and on line 13",
        ),
    ];
    for (original, doubled, expected) in cases {
        let asf = TINY_ASF.replacen(original, doubled, 1);
        let error = mocap_interp::formats::parse_asf(Path::new("twice.asf"), &asf)
            .map(|_| "(no error)".to_string())
            .unwrap_or_else(|error| error.to_string());
        assert!(error.contains(expected), "{error}");
    }
}

// -------------------------------------- item 4: a grade over no frame

#[test]
fn compare_measuring_no_frame_is_an_error_naming_the_frames_left() {
    let (asf, amc) = (text(&run_asf()), text(&run_amc()));
    for schedule in [&["-n", "200"][..], &["-n", "0"], &["--keyframes", "0"]] {
        for json in [false, true] {
            let mut args = vec!["compare", &asf, &amc, &amc, "--max-rms-cm", "0.001"];
            args.extend_from_slice(schedule);
            if json {
                args.push("--json");
            }
            let output = mocap_interp(&args);
            let message = assert_clean_failure(&output);
            assert!(
                output.stdout.is_empty(),
                "{:?}",
                String::from_utf8_lossy(&output.stdout)
            );
            assert!(message.contains("no frame to measure"), "{message}");
            assert!(message.contains("141-frame motion"), "{message}");
        }
    }
    let output = mocap_interp(&["compare", &asf, &amc, &amc, "-n", "200"]);
    let message = stderr(&output);
    assert!(
        message.contains("frames 1–140 come after the last keyframe"),
        "{message}"
    );
}

// --------------------------------------- item 8: two outputs in one file

#[test]
fn keyframes_out_over_the_output_is_refused_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let same = dir.path().join("k.txt");
    let link = dir.path().join("link.txt");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&same, &link).unwrap();
    for keyframes_out in [&same, &link] {
        let output = interpolate_run_with_keyframes_out(&same, keyframes_out);
        let message = assert_clean_failure(&output);
        assert!(message.contains("is the output file"), "{message}");
        assert!(!same.exists(), "nothing is written");
    }
}

#[cfg(target_os = "linux")]
#[test]
fn keyframes_out_on_a_full_device_names_it_once() {
    let dir = tempfile::tempdir().unwrap();
    let output =
        interpolate_run_with_keyframes_out(&dir.path().join("out.amc"), Path::new("/dev/full"));
    let message = assert_clean_failure(&output);
    assert_eq!(message.matches("/dev/full").count(), 1, "{message}");
    assert!(message.contains("No space left on device"), "{message}");
}

// ------------------------------------------ item 9: report.md escapes

#[test]
fn report_md_escapes_markdown_and_html_in_user_strings() {
    use mocap_interp::report::document::{Block, Document, Inline, Section};
    let hostile = "<script>alert(1)</script> `y`*z* [a](b) _c_ | d";
    let document = Document {
        title: hostile.to_string(),
        byline: vec![Inline::Text(hostile.to_string())],
        sections: vec![Section {
            id: "s".to_string(),
            heading: format!("Scheme: {hostile}"),
            blocks: vec![
                Block::Paragraph(vec![
                    Inline::Strong(hostile.to_string()),
                    Inline::Code("a `b` <i>".to_string()),
                ]),
                Block::List(vec![vec![Inline::Text(hostile.to_string())]]),
            ],
        }],
    };
    let md = mocap_interp::report::markdown::render(&document);
    for raw in ["<script>", "`y`", "*z*", "[a](b)", "_c_", " | d"] {
        assert!(!md.contains(raw), "{raw} left raw in:\n{md}");
    }
    assert!(
        md.contains("&lt;script&gt;alert(1)&lt;/script&gt; \\`y\\`\\*z\\*"),
        "{md}"
    );
    assert!(md.contains("``a `b` <i>``"), "code keeps its text: {md}");
}

// --------------------------------- items 5 and 6: thumbnails of labels

#[test]
fn labels_that_fold_alike_get_their_own_thumbnail_folders() {
    use mocap_interp::layout::thumbnail_name as thumbnail_name_for;
    for (a, b) in [("Mine", "mine"), ("a b", "a-b"), ("日本", "中文")] {
        let (first, second) = (thumbnail_name_for(a, None), thumbnail_name_for(b, None));
        assert_ne!(first, second, "{a} and {b}");
        for name in [&first, &second] {
            mocap_interp::output::check_output_name(name, "").unwrap();
        }
    }
    assert_eq!(thumbnail_name_for("mine", None), "file-mine");
}

/// A data folder with the run clip and `mine.amc` (the input itself).
/// The files are hard links to `data/`, beside the build: inputs this test
/// process registers keep their inodes, never reused by another test's files.
fn data_with_mine() -> tempfile::TempDir {
    let dir = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    for (name, link) in [
        ("09-run.asf.gz", "09-run.asf.gz"),
        ("09_06-run.amc.gz", "09_06-run.amc.gz"),
        ("09_06-run.amc.gz", "mine.amc"),
    ] {
        std::fs::hard_link(data_file(name), dir.path().join(link)).unwrap();
    }
    dir
}

const RUN_SPEC: &str =
    "[[motion]]\nname = \"run\"\nskeleton = \"09-run.asf.gz\"\nmotion = \"09_06-run.amc.gz\"\n";

fn graph_spec(file: &str) -> String {
    format!(
        "{RUN_SPEC}\n[[graph]]\nname = \"g\"\nmotion = \"run\"\njoint = \"lfemur\"\naxis = \"x\"\n\
         frames = [0, 140]\nn = 10\nschemes = [\"slerp\", {{ file = \"{file}\", label = \"mine\" }}]\n"
    )
}

/// A graphs run in a [`data_with_mine`] folder: `spec.toml` there holds
/// [`graph_spec`] of one file, and the outputs go to `out/` (not made).
struct GraphRun {
    data: tempfile::TempDir,
    spec: PathBuf,
    out: PathBuf,
}

impl GraphRun {
    fn new(file: &str) -> Self {
        let data = data_with_mine();
        let spec = data.path().join("spec.toml");
        std::fs::write(&spec, graph_spec(file)).unwrap();
        let out = data.path().join("out");
        GraphRun { data, spec, out }
    }

    /// [`report_graphs`] of it.
    fn report(&self) -> Output {
        report_graphs(&self.spec, self.data.path(), &self.out)
    }
}

#[test]
fn a_candidates_thumbnail_folder_is_checked_before_anything_is_written() {
    let data = data_with_mine();
    let spec_text = format!(
        "{}\n[[video]]\nname = \"v\"\nmotion = \"run\"\nscheme = \"slerp\"\nn = 10\nframes = [0, 8]\n",
        graph_spec("mine.amc")
    );
    let spec =
        mocap_interp::spec::Spec::parse(Path::new("spec.toml"), &spec_text, Some(data.path()))
            .unwrap();
    let out = data.path().join("out");
    let folder = out.join("thumbnails/file-mine");
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::write(folder.join("notes.txt"), "mine").unwrap();
    let options = mocap_interp::pipeline::RunOptions::new(&out);
    let error = mocap_interp::pipeline::check_outputs(&spec, &options)
        .map(|()| "(no error)".to_string())
        .unwrap_or_else(|error| format!("{error:#}"));
    assert!(error.contains("the thumbnail of mine"), "{error}");
    assert!(error.contains("notes.txt"), "{error}");
}

// ------------------------------------------------ item 7: FIFOs

#[cfg(unix)]
fn make_fifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success());
}

#[cfg(unix)]
#[test]
fn a_fifo_candidate_is_read_once_and_hashed_as_read() {
    let run = GraphRun::new("pipe.amc");
    let fifo = run.data.path().join("pipe.amc");
    make_fifo(&fifo);
    let bytes = std::fs::read(run.data.path().join("mine.amc")).unwrap();
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            // Opening blocks until the run opens it for reading.
            let _ = std::fs::OpenOptions::new()
                .write(true)
                .open(&fifo)
                .and_then(|mut pipe| pipe.write_all(&bytes));
        })
    };
    let output = run.report();
    writer.join().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(run.out.join("graphs/g.csv").is_file());
}

#[cfg(unix)]
#[test]
fn a_fifo_manifest_is_never_waited_on() {
    let run = GraphRun::new("mine.amc");
    std::fs::create_dir_all(&run.out).unwrap();
    make_fifo(&run.out.join(".mocap-interp-manifest.json"));
    let output = run.report();
    assert!(output.status.success(), "{}", stderr(&output));
    let said = String::from_utf8_lossy(&output.stdout);
    assert!(said.contains("is not a regular file"), "{said}");
}

// ------------------------------------- item 2: one run per output folder

#[test]
fn a_second_run_into_a_locked_output_folder_is_refused() {
    use fs4::fs_std::FileExt;
    let run = GraphRun::new("mine.amc");
    std::fs::create_dir_all(&run.out).unwrap();
    // Another run holds the lock (here this test, with a pid written in).
    let mut lock = std::fs::File::create(run.out.join(".mocap-interp.lock")).unwrap();
    assert!(FileExt::try_lock_exclusive(&lock).unwrap());
    writeln!(lock, "4242").unwrap();
    let output = run.report();
    let message = assert_clean_failure(&output);
    assert!(
        message.contains(&format!(
            "another mocap-interp run is writing to {}/ (pid 4242)",
            run.out.display()
        )),
        "{message}"
    );
    assert!(!run.out.join("graphs").exists(), "nothing is written");
    FileExt::unlock(&lock).unwrap();
    let output = run.report();
    assert!(output.status.success(), "{}", stderr(&output));
}

#[test]
fn a_failed_run_leaves_no_lock_file_and_no_output_folder() {
    let run = GraphRun::new("missing.amc");
    let output = mocap_interp(&[
        "report",
        &text(&run.spec),
        "--data",
        &text(run.data.path()),
        "--out",
        &text(&run.out),
    ]);
    assert_clean_failure(&output);
    assert!(
        !run.out.exists(),
        "the failed run made {}",
        run.out.display()
    );
}

// ----------------------------------------------- item 10: symlinks

#[cfg(unix)]
#[test]
fn frame_folders_are_never_emptied_through_a_symbolic_link() {
    use mocap_interp::output::check_replaceable_folder;
    let dir = tempfile::tempdir().unwrap();
    let is_frame = |name: &str| name.starts_with("frame-") && name.ends_with(".png");
    // A folder outside the output tree, linked in as a video's folder.
    let elsewhere = dir.path().join("elsewhere");
    std::fs::create_dir(&elsewhere).unwrap();
    std::fs::write(elsewhere.join("frame-00000.png"), "precious").unwrap();
    let videos = dir.path().join("out/videos");
    std::fs::create_dir_all(&videos).unwrap();
    std::os::unix::fs::symlink(&elsewhere, videos.join("v1")).unwrap();
    let error = check_replaceable_folder(&videos.join("v1"), is_frame, "a frame PNG").unwrap_err();
    assert!(error.to_string().contains("is a symbolic link"), "{error}");
    // A frame file that is a link.
    let v2 = videos.join("v2");
    std::fs::create_dir(&v2).unwrap();
    std::os::unix::fs::symlink(
        elsewhere.join("frame-00000.png"),
        v2.join("frame-00005.png"),
    )
    .unwrap();
    let error = check_replaceable_folder(&v2, is_frame, "a frame PNG").unwrap_err();
    assert!(
        error
            .to_string()
            .contains("'frame-00005.png', a symbolic link"),
        "{error}"
    );
    assert_eq!(
        std::fs::read_to_string(elsewhere.join("frame-00000.png")).unwrap(),
        "precious"
    );
}
