//! What mocap-interp promises about the user's files (docs/files.md, "What
//! mocap-interp promises about your files"): inputs are never touched under
//! any spelling of their path, outputs are complete or absent, special files
//! and symlinks follow one rule, interrupted runs leave nothing behind, and
//! everything that can be checked is checked before anything is written.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

use crate::util::*;

/// A folder with the tiny skeleton and a five-frame motion.
struct Tiny {
    dir: tempfile::TempDir,
    asf: PathBuf,
    amc: PathBuf,
    amc_text: String,
}

fn tiny_files() -> Tiny {
    let dir = tempfile::tempdir().unwrap();
    let asf = dir.path().join("tiny.asf");
    let amc = dir.path().join("tiny.amc");
    let frames: Vec<TinyFrame> = (0..5)
        .map(|index| TinyFrame {
            arm: [index as f64 * 10.0, 0.0, 0.0],
            ..TinyFrame::default()
        })
        .collect();
    let amc_text = tiny_amc(&frames);
    std::fs::write(&asf, TINY_ASF).unwrap();
    std::fs::write(&amc, &amc_text).unwrap();
    Tiny {
        dir,
        asf,
        amc,
        amc_text,
    }
}

impl Tiny {
    /// `mocap-interp COMMAND tiny.asf tiny.amc REST…`, whatever it returns.
    fn run(&self, command: &str, rest: &[&str]) -> Output {
        TestCommand::on_motion(command, &self.asf, &self.amc, rest).output()
    }
}

fn interpolate_to(tiny: &Tiny, output: &Path) -> Output {
    tiny.run(
        "interpolate",
        &["--method", "slerp", "-n", "1", "-o", path_str(output)],
    )
}

/// Names in a folder (sorted).
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn assert_refused(output: &Output, words: &str) {
    assert_eq!(output.status.code(), Some(1), "{}", stderr(output));
    assert!(stderr(output).contains(words), "{}", stderr(output));
}

// ---- 1. inputs under any spelling, special files, symlinks, modes ----

#[test]
fn an_output_through_a_missing_folder_naming_the_input_is_refused() {
    let tiny = tiny_files();
    let spelled = tiny.dir.path().join("missing").join("..").join("tiny.amc");
    let output = interpolate_to(&tiny, &spelled);
    assert_refused(&output, "is the input");
    assert_eq!(std::fs::read_to_string(&tiny.amc).unwrap(), tiny.amc_text);
    assert!(
        !tiny.dir.path().join("missing").exists(),
        "no folder is created"
    );
}

#[test]
fn a_symlink_or_hard_link_to_the_input_is_refused() {
    let tiny = tiny_files();
    let symlink = tiny.dir.path().join("symlink.amc");
    std::os::unix::fs::symlink(&tiny.amc, &symlink).unwrap();
    assert_refused(&interpolate_to(&tiny, &symlink), "is the input");
    let hard = tiny.dir.path().join("hard.amc");
    std::fs::hard_link(&tiny.amc, &hard).unwrap();
    assert_refused(&interpolate_to(&tiny, &hard), "is the input");
    // A symlinked folder on the way is resolved too.
    let folder = tiny.dir.path().join("linked-folder");
    std::os::unix::fs::symlink(tiny.dir.path(), &folder).unwrap();
    assert_refused(
        &interpolate_to(&tiny, &folder.join("tiny.amc")),
        "is the input",
    );
    assert_eq!(std::fs::read_to_string(&tiny.amc).unwrap(), tiny.amc_text);
    assert!(
        std::fs::symlink_metadata(&symlink)
            .unwrap()
            .file_type()
            .is_symlink()
    );
}

#[test]
fn render_refuses_an_mp4_beside_the_frames_that_is_the_input() {
    let tiny = tiny_files();
    let motion = tiny.dir.path().join("v.mp4");
    std::fs::write(&motion, &tiny.amc_text).unwrap();
    let folder = tiny.dir.path().join("v");
    let output = mocap_interp(&[
        "render",
        path_str(&tiny.asf),
        path_str(&motion),
        "--out",
        path_str(&folder),
    ]);
    assert_refused(&output, "is the input");
    assert_eq!(std::fs::read_to_string(&motion).unwrap(), tiny.amc_text);
    assert!(!folder.exists());
}

#[test]
fn the_report_refuses_an_output_that_is_one_of_its_inputs() {
    let tiny = tiny_files();
    // The spec's own data folder doubles as the output folder's graphs/.
    let motion = TINY_MOTION_TABLE.replace("tiny.amc", "g.csv");
    let run = ReportRun::new(&format!(
        "data = \"out/graphs\"\n{motion}{}",
        graph_table("g")
    ))
    .only("graphs");
    let data = run.out().join("graphs");
    run.dir().write(data.join("tiny.asf"), TINY_ASF);
    run.dir().write(data.join("g.csv"), &tiny.amc_text);
    assert_refused(&run.output(), "is the input");
    assert_eq!(
        std::fs::read_to_string(data.join("g.csv")).unwrap(),
        tiny.amc_text
    );
    assert!(!data.join("g.png").exists(), "nothing is written");
}

#[test]
fn a_character_device_output_is_written_into_and_kept() {
    let tiny = tiny_files();
    // A null device of our own (as root); elsewhere the system's.
    let node = tiny.dir.path().join("null");
    let made = std::process::Command::new("mknod")
        .args([path_str(&node), "c", "1", "3"])
        .status()
        .is_ok_and(|status| status.success());
    let device = if made {
        node
    } else {
        PathBuf::from("/dev/null")
    };
    let output = interpolate_to(&tiny, &device);
    assert!(output.status.success(), "{}", stderr(&output));
    use std::os::unix::fs::FileTypeExt;
    let kind = std::fs::symlink_metadata(&device).unwrap().file_type();
    assert!(kind.is_char_device(), "{} was replaced", device.display());
    assert!(
        entries(tiny.dir.path())
            .iter()
            .all(|name| !name.starts_with('.'))
    );
}

#[test]
fn a_fifo_output_is_written_into_and_kept() {
    let tiny = tiny_files();
    let fifo = tiny.dir.path().join("pipe");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    // A reader of our own, so that a run that replaced the FIFO cannot hang the test.
    let reader = std::process::Command::new("cat")
        .arg(&fifo)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let output = interpolate_to(&tiny, &fifo);
    use std::os::unix::fs::FileTypeExt;
    let still_fifo = std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo();
    if !still_fifo || !output.status.success() {
        let _ = std::process::Command::new("kill")
            .arg(reader.id().to_string())
            .status();
    }
    let streamed = String::from_utf8(reader.wait_with_output().unwrap().stdout).unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(still_fifo, "the FIFO was replaced");
    let regular = tiny.dir.path().join("regular.amc");
    assert!(interpolate_to(&tiny, &regular).status.success());
    assert_eq!(streamed, std::fs::read_to_string(&regular).unwrap());
}

#[test]
fn an_existing_output_keeps_its_mode() {
    use std::os::unix::fs::PermissionsExt;
    let tiny = tiny_files();
    let out = tiny.dir.path().join("out.amc");
    std::fs::write(&out, "old").unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o600)).unwrap();
    let output = interpolate_to(&tiny, &out);
    assert!(output.status.success(), "{}", stderr(&output));
    let metadata = std::fs::metadata(&out).unwrap();
    assert_eq!(metadata.permissions().mode() & 0o777, 0o600);
    assert_ne!(std::fs::read_to_string(&out).unwrap(), "old");
}

#[test]
fn a_symlinked_output_is_written_through_to_its_target() {
    let tiny = tiny_files();
    let target = tiny.dir.path().join("target.amc");
    std::fs::write(&target, "old").unwrap();
    let link = tiny.dir.path().join("link.amc");
    std::os::unix::fs::symlink("target.amc", &link).unwrap();
    let output = interpolate_to(&tiny, &link);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let written = std::fs::read_to_string(&target).unwrap();
    assert!(written.contains(":FULLY-SPECIFIED"), "{written}");
}

/// The tiny motion as a spec's `[[motion]]` table, named `m`.
const TINY_MOTION_TABLE: &str =
    "[[motion]]\nname = \"m\"\nskeleton = \"tiny.asf\"\nmotion = \"tiny.amc\"\n";

/// A spec over the tiny data in `tiny.dir` with these extra tables.
fn tiny_spec(tiny: &Tiny, tables: &str) -> PathBuf {
    let spec = tiny.dir.path().join("spec.toml");
    std::fs::write(&spec, format!("data = \".\"\n{TINY_MOTION_TABLE}{tables}")).unwrap();
    spec
}

fn graph_table(name: &str) -> String {
    format!(
        "[[graph]]\nname = \"{name}\"\nmotion = \"m\"\njoint = \"arm\"\naxis = \"x\"\nframes = [0, 4]\nn = 1\nschemes = [\"slerp\"]\n"
    )
}

fn report(spec: &Path, out: &Path, only: &str) -> Output {
    mocap_interp(&[
        "report",
        path_str(spec),
        "--out",
        path_str(out),
        "--only",
        only,
    ])
}

#[test]
fn a_frame_folder_with_foreign_files_is_refused_before_anything_is_written() {
    let tiny = tiny_files();
    let spec = tiny_spec(
        &tiny,
        &(graph_table("g") + "[[video]]\nname = \"v\"\nmotion = \"m\"\n"),
    );
    let out = tiny.dir.path().join("out");
    std::fs::create_dir_all(out.join("videos/v")).unwrap();
    std::fs::write(out.join("videos/v/notes.txt"), "mine").unwrap();
    let output = report(&spec, &out, "graphs,videos");
    assert_refused(&output, "notes.txt");
    assert!(!out.join("graphs").exists(), "no graph is written first");
    assert_eq!(
        std::fs::read_to_string(out.join("videos/v/notes.txt")).unwrap(),
        "mine"
    );
}

// ---- 2. clean-up ----

/// A process id that no process has (above Linux's largest pid_max).
const DEAD_PID: u32 = 4_999_999;

#[test]
fn stale_temporary_files_of_a_killed_run_are_removed_by_the_next_run() {
    let tiny = tiny_files();
    let out = tiny.dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let stale_file = out.join(format!(".mocap-interp-{DEAD_PID}-Ab12Cd.tmp"));
    let stale_folder = out.join(format!(".mocap-interp-{DEAD_PID}-Ef34Gh.partial"));
    std::fs::write(&stale_file, "half").unwrap();
    std::fs::create_dir(&stale_folder).unwrap();
    std::fs::write(stale_folder.join("frame-00000.png"), "half").unwrap();
    // Names like the tool's but not its own are the user's and stay.
    let users = [".notes.tmp", ".mocap-interp-notes.tmp", "x.partial"];
    for name in users {
        std::fs::write(out.join(name), "mine").unwrap();
    }
    let output = interpolate_to(&tiny, &out.join("result.amc"));
    assert!(output.status.success(), "{}", stderr(&output));
    let mut expected: Vec<String> = users.iter().map(|name| name.to_string()).collect();
    expected.push("result.amc".to_string());
    expected.sort();
    assert_eq!(entries(&out), expected);
}

/// Starts the binary, waits until `started(dir)` says it is writing, sends
/// `signal`, and returns the exit status and how long it waited.
fn interrupt(
    args: &[&str],
    dir: &Path,
    signal: &str,
    started: impl Fn(&Path) -> bool,
) -> std::process::ExitStatus {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_mocap-interp"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let begun = Instant::now();
    while !started(dir) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was interrupted"
        );
        assert!(begun.elapsed() < Duration::from_secs(120), "never started");
        std::thread::sleep(Duration::from_millis(2));
    }
    let sent = std::process::Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    child.wait().unwrap()
}

fn hidden_entries(dir: &Path) -> Vec<String> {
    entries(dir)
        .into_iter()
        .filter(|name| name.starts_with('.'))
        .collect()
}

/// A long motion: the dance clip's frames repeated, as plain text.
fn long_motion(dir: &Path, repeats: usize) -> PathBuf {
    let original = data_text("131_04-dance.amc.gz");
    let mut lines = original.lines();
    let mut header = String::new();
    let mut frames: Vec<Vec<&str>> = Vec::new();
    for line in lines.by_ref() {
        if line.trim().parse::<usize>().is_ok() {
            frames.push(Vec::new());
            break;
        }
        header.push_str(line);
        header.push('\n');
    }
    for line in lines {
        if line.trim().parse::<usize>().is_ok() {
            frames.push(Vec::new());
        } else {
            frames.last_mut().unwrap().push(line);
        }
    }
    let mut text = header;
    let mut number = 1;
    for _ in 0..repeats {
        for frame in &frames {
            text.push_str(&format!("{number}\n"));
            for line in frame {
                text.push_str(line);
                text.push('\n');
            }
            number += 1;
        }
    }
    let path = dir.join("long.amc");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_terminated_or_interrupted_interpolate_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let asf = data_file("131-dance.asf.gz");
    let amc = long_motion(dir.path(), 60);
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    for (signal, code) in [("-TERM", 143), ("-INT", 130)] {
        let result = out.join("long.amc.gz");
        let rest = [
            "--method",
            "bezier-slerp",
            "-n",
            "4",
            "-o",
            path_str(&result),
        ];
        let args = motion_args("interpolate", &asf, &amc, &rest);
        let status = interrupt(&args, &out, signal, |dir| !hidden_entries(dir).is_empty());
        assert_eq!(status.code(), Some(code), "{signal}: {status:?}");
        assert_eq!(entries(&out), Vec::<String>::new(), "{signal}");
    }
}

#[test]
fn a_terminated_render_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (asf, amc) = cmu_files(1);
    let out = dir.path().join("videos");
    std::fs::create_dir(&out).unwrap();
    let folder = out.join("martial");
    let args = motion_args("render", &asf, &amc, &["--out", path_str(&folder)]);
    // Interrupt once frames are being written into the partial folder.
    let status = interrupt(&args, &out, "-TERM", |dir| {
        hidden_entries(dir).iter().any(|name| {
            std::fs::read_dir(dir.join(name)).is_ok_and(|mut inside| inside.next().is_some())
        })
    });
    assert_eq!(status.code(), Some(143), "{status:?}");
    assert_eq!(entries(&out), Vec::<String>::new());
}

// ---- 3. validation before writing ----

#[test]
fn a_frame_range_of_three_numbers_or_with_junk_is_an_error() {
    let tiny = tiny_files();
    let out = tiny.dir.path().join("out");
    for frames in ["[1, 2, 3]", "[1, 2, \"x\"]", "[1]"] {
        let table = graph_table("g").replace("[0, 4]", frames);
        let spec = tiny_spec(&tiny, &table);
        let output = report(&spec, &out, "graphs");
        assert_eq!(
            output.status.code(),
            Some(1),
            "{frames}: {}",
            stderr(&output)
        );
        assert!(
            stderr(&output).contains("spec.toml:11:"),
            "{frames}: {}",
            stderr(&output)
        );
        assert!(!out.exists(), "{frames}");
    }
}

#[test]
fn output_names_that_collide_are_refused_before_anything_is_written() {
    let tiny = tiny_files();
    let out = tiny.dir.path().join("out");
    let cases = [
        (
            graph_table("g")
                + "[[video]]\nname = \"v\"\nmotion = \"m\"\n[[video]]\nname = \"v.mp4\"\nmotion = \"m\"\n",
            "v.mp4",
        ),
        (graph_table("g") + &graph_table("G"), "'G'"),
    ];
    for (tables, words) in cases {
        let spec = tiny_spec(&tiny, &tables);
        let output = report(&spec, &out, "graphs,videos");
        assert_refused(&output, words);
        assert!(
            stderr(&output).contains("spec.toml:"),
            "{}",
            stderr(&output)
        );
        assert!(!out.exists());
    }
}

#[test]
fn a_name_too_long_for_a_file_is_refused_up_front_and_one_that_fits_works() {
    let tiny = tiny_files();
    let out = tiny.dir.path().join("out");
    // 251 bytes + ".png" is 255, the most a file name may have.
    let fits = "a".repeat(251);
    let spec = tiny_spec(&tiny, &graph_table(&fits));
    let output = report(&spec, &out, "graphs");
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(out.join("graphs").join(format!("{fits}.png")).exists());
    std::fs::remove_dir_all(&out).unwrap();
    let long = "b".repeat(252);
    let spec = tiny_spec(&tiny, &(graph_table("first") + &graph_table(&long)));
    let output = report(&spec, &out, "graphs");
    assert_refused(&output, "too long");
    assert!(
        stderr(&output).contains("spec.toml:15:"),
        "{}",
        stderr(&output)
    );
    assert!(!out.exists(), "nothing is written");
}

/// `plot` of the tiny motion's arm x over frames 0..4, `-n n`, into `out`.
fn plot(tiny: &Tiny, out: &Path, n: &str, extra: &[&str]) -> Output {
    let mut rest = vec!["--joint", "arm", "--axis", "x", "--frames", "0..4"];
    rest.extend(["-n", n, "--out", path_str(out)]);
    rest.extend_from_slice(extra);
    tiny.run("plot", &rest)
}

#[test]
fn plot_names_and_methods_follow_the_spec_rules() {
    let tiny = tiny_files();
    let out = tiny.dir.path().join("a").join("b");
    for name in ["../../x", "", ".hidden", "a/b"] {
        let output = plot(&tiny, &out, "1", &["--methods", "slerp", "--name", name]);
        assert_refused(&output, "--name");
        assert!(!tiny.dir.path().join("a").exists(), "{name:?}");
        assert!(!tiny.dir.path().join("x.png").exists(), "{name:?}");
    }
    let output = plot(&tiny, &out, "1", &["--methods", "slerp,linear-euler,slerp"]);
    assert_refused(&output, "twice");
    assert!(!tiny.dir.path().join("a").exists());
    let output = plot(&tiny, &out, "1", &["--methods", "slerp", "--name", "fine"]);
    assert!(output.status.success(), "{}", stderr(&output));
}

#[test]
fn plot_refuses_an_n_that_leaves_nothing_to_interpolate() {
    let tiny = tiny_files();
    let out = tiny.dir.path().join("graphs");
    let huge = usize::MAX.to_string();
    let output = plot(&tiny, &out, &huge, &["--methods", "slerp"]);
    assert_refused(&output, "nothing is interpolated");
    assert!(!out.exists());
}

fn asf_error(replace: &str, with: &str) -> String {
    let tiny = tiny_files();
    let asf = TINY_ASF.replacen(replace, with, 1);
    assert_ne!(asf, TINY_ASF, "{replace}");
    std::fs::write(&tiny.asf, asf).unwrap();
    let output = mocap_interp(&["info", path_str(&tiny.asf)]);
    assert_eq!(output.status.code(), Some(1), "{with}: {}", stderr(&output));
    stderr(&output)
}

#[test]
fn absurd_skeleton_numbers_are_errors_with_file_and_line() {
    let cases = [
        ("length 2", "length 1e300", "tiny.asf:18:"),
        ("direction 1 0 0", "direction 1e300 0 0", "tiny.asf:17:"),
        ("direction 1 0 0", "direction 0 0 0", "tiny.asf:17:"),
        ("axis 0 0 0 XYZ", "axis 1e300 0 0 XYZ", "tiny.asf:19:"),
        ("(-180.0 180.0)", "(-1e300 180.0)", "tiny.asf:21:"),
        ("(-180.0 180.0)", "(180.0 -180.0)", "tiny.asf:21:"),
        ("length 0.45", "length 1e-300", "tiny.asf:6:"),
        ("position 0 0 0", "position 0 1e300 0", "tiny.asf:11:"),
    ];
    for (replace, with, place) in cases {
        let message = asf_error(replace, with);
        assert!(message.contains(place), "{with}: {message}");
        assert!(!message.contains("inf"), "{with}: {message}");
    }
}

#[test]
fn a_bone_key_given_twice_is_an_error_with_file_and_line() {
    let cases = [
        (
            "     length 2\n",
            "     length 2\n     length 3\n",
            "tiny.asf:19:",
        ),
        (
            "    dof rx ry rz\n",
            "    dof rx ry rz\n    dof rx\n",
            "tiny.asf:21:",
        ),
        ("     id 1\n", "     id 1\n     id 7\n", "tiny.asf:16:"),
        (
            "     direction 1 0 0\n",
            "     direction 1 0 0\n     direction 0 1 0\n",
            "tiny.asf:18:",
        ),
    ];
    for (replace, with, place) in cases {
        let message = asf_error(replace, with);
        assert!(message.contains(place), "{with}: {message}");
        assert!(message.contains("twice"), "{with}: {message}");
    }
}

#[test]
fn a_preview_stride_times_a_video_stride_beyond_any_number_is_an_error_not_a_panic() {
    let tiny = tiny_files();
    let run = ReportRun::new(&format!(
        "{TINY_MOTION_TABLE}[[video]]\nname = \"v\"\nmotion = \"m\"\nstride = 4\n"
    ))
    .data(tiny.dir.path())
    .only("videos")
    .arg("--preview-stride")
    .arg(u64::MAX.to_string());
    let output = run.output();
    assert_refused(&output, "stride");
    assert!(!stderr(&output).contains("panicked"), "{}", stderr(&output));
    assert!(!run.out().exists());
}

// ---- 4. messages ----

#[test]
fn each_cause_is_said_once() {
    let tiny = tiny_files();
    let folder = tiny.dir.path().join("a-folder");
    std::fs::create_dir(&folder).unwrap();
    let output = interpolate_to(&tiny, &folder);
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert!(message.contains("folder"), "{message}");
    let missing = tiny.dir.path().join("missing.amc");
    let output = mocap_interp(&["info", path_str(&tiny.asf), path_str(&missing)]);
    let message = stderr(&output);
    assert_eq!(
        message.matches("No such file or directory").count(),
        1,
        "{message}"
    );
    let output = mocap_interp(&["report", path_str(&missing)]);
    let message = stderr(&output);
    assert_eq!(
        message.matches("No such file or directory").count(),
        1,
        "{message}"
    );
}

#[test]
fn control_bytes_in_user_text_are_escaped_in_messages() {
    let tiny = tiny_files();
    std::fs::write(&tiny.asf, TINY_ASF.replace("name arm", "nam\u{1b}[31m arm")).unwrap();
    let output = mocap_interp(&["info", path_str(&tiny.asf)]);
    assert_eq!(output.status.code(), Some(1));
    assert!(!output.stderr.contains(&0x1b), "{:?}", stderr(&output));
    assert!(
        stderr(&output).contains("\\u{1b}[31m"),
        "{}",
        stderr(&output)
    );
}

#[test]
fn a_spec_that_is_not_utf8_gives_its_line_and_column() {
    let tiny = tiny_files();
    let spec = tiny.dir.path().join("spec.toml");
    std::fs::write(&spec, b"data = \".\"\n# caf\xe9\n").unwrap();
    let output = mocap_interp(&["report", path_str(&spec)]);
    assert_refused(&output, "spec.toml:2:6:");
}

#[test]
fn a_control_character_in_a_title_is_refused_with_its_place() {
    let tiny = tiny_files();
    let out = tiny.dir.path().join("out");
    for title in ["a\\u0000b", "bell\\u0007", "esc\\u001b[31m"] {
        let table = graph_table("g") + &format!("title = \"{title}\"\n");
        let spec = tiny_spec(&tiny, &table);
        let output = report(&spec, &out, "graphs");
        assert_refused(&output, "spec.toml:14:");
        assert!(!out.exists());
    }
    // Accents and markup characters are fine, and the SVG stays well-formed.
    let table = graph_table("g") + "title = \"caf\u{e9} <&>\"\n";
    let spec = tiny_spec(&tiny, &table);
    let output = report(&spec, &out, "graphs");
    assert!(output.status.success(), "{}", stderr(&output));
    let svg = std::fs::read_to_string(out.join("graphs/g.svg")).unwrap();
    roxmltree::Document::parse(&svg).unwrap();
}

#[test]
fn usage_errors_exit_with_1() {
    for args in [
        &["interpolate"][..],
        &["no-such-command"],
        &["plot", "--axis", "w"],
        &["report", "--preview-stride", "0"],
    ] {
        let output = mocap_interp(args);
        assert_eq!(
            output.status.code(),
            Some(1),
            "{args:?}: {}",
            stderr(&output)
        );
    }
    assert_eq!(mocap_interp(&["--help"]).status.code(), Some(0));
    assert_eq!(mocap_interp(&["--version"]).status.code(), Some(0));
}

#[test]
fn a_failed_write_leaves_neither_temporary_file_nor_partial_folder() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out").join("x.amc");
    let failed = mocap_interp::output::write_atomically(&path, |out| {
        use std::io::Write;
        out.write_all(&[b'x'; 100_000])?;
        Err(std::io::Error::other("the fill failed"))
    });
    assert!(failed.unwrap_err().to_string().contains("the fill failed"));
    assert_eq!(entries(&dir.path().join("out")), Vec::<String>::new());
    let folder = dir.path().join("frames");
    {
        let partial =
            mocap_interp::output::PartialFolder::create(&folder, |_| true, "a frame").unwrap();
        std::fs::write(partial.path().join("frame-00000.png"), "x").unwrap();
        // Dropped without commit: the run failed.
    }
    assert_eq!(entries(dir.path()), vec!["out".to_string()]);
}
