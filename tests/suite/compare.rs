//! `mocap-interp compare`: a scheme's output written by `interpolate` and
//! measured by `compare` gives the report's own figures for that scheme and
//! schedule; mismatched files are clear errors; `--max-rms-cm` sets the exit
//! status for graders' scripts.

use std::path::{Path, PathBuf};

use crate::util::*;
use mocap_interp::analysis::{ErrorFigures, Spread, error_figures};
use mocap_interp::formats::read_amc;
use mocap_interp::schedule::Schedule;
use mocap_interp::{Keyframes, Scheme, interpolate};
use serde_json::Value;

/// `write_amc` writes every value in the shortest form that reads back as
/// the same f64 (ryu), so the file loses nothing (checked below: it reads
/// back equal to the result); compare prints f64s the same way, but
/// serde_json's default parsing is best-effort and may land an ulp off.
/// 1e-9 is the brief's bound, some 10⁶ ulps above that.
const FIGURE_TOLERANCE: f64 = 1e-9;

fn path_text(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Runs `compare … --json` and parses the object it prints.
fn compare_json(asf: &Path, input: &Path, candidate: &Path, schedule: &[&str]) -> Value {
    let mut args = vec![
        "compare",
        path_text(asf),
        path_text(input),
        path_text(candidate),
        "--json",
    ];
    args.extend_from_slice(schedule);
    let output = mocap_interp(&args);
    assert!(output.status.success(), "{output:?}");
    serde_json::from_slice(&output.stdout).expect("one JSON object")
}

fn same_number(json: &Value, expected: f64, what: &str) {
    let printed = json.as_f64().unwrap_or_else(|| panic!("{what}: {json}"));
    assert!(
        (printed - expected).abs() <= FIGURE_TOLERANCE,
        "{what}: compare says {printed}, the report {expected}"
    );
}

fn same_spread(json: &Value, expected: &Spread, what: &str) {
    same_number(&json["rms"], expected.rms, &format!("{what} RMS"));
    same_number(&json["max"], expected.max, &format!("{what} max"));
    assert_eq!(json["max_frame"], expected.max_frame, "{what} frame");
    assert_eq!(
        json["max_bone"].as_str(),
        expected.max_bone.as_deref(),
        "{what} bone"
    );
}

/// Every figure of the JSON equals the report's.
fn same_figures(json: &Value, expected: &ErrorFigures) {
    assert_eq!(json["frames"], expected.frames);
    assert_eq!(json["worst_frame"], expected.worst_frame);
    same_spread(
        &json["joint_angle_degrees"],
        &expected.joint_angle_degrees,
        "angle",
    );
    same_spread(
        &json["joint_position_cm"],
        &expected.joint_position_cm,
        "position",
    );
    same_spread(
        &json["root_position_cm"],
        &expected.root_position_cm,
        "root",
    );
    let bones = json["bones"].as_array().unwrap();
    assert_eq!(bones.len(), expected.bones.len());
    for (json, bone) in bones.iter().zip(&expected.bones) {
        assert_eq!(json["bone"], bone.bone.as_str());
        same_number(&json["rms_degrees"], bone.rms_degrees, &bone.bone);
        same_number(&json["max_degrees"], bone.max_degrees, &bone.bone);
        assert_eq!(json["max_frame"], bone.max_frame, "{}", bone.bone);
    }
}

/// Writes `scheme`'s result for these `interpolate` schedule arguments.
fn write_with_interpolate(dir: &Path, scheme: Scheme, schedule: &[&str]) -> PathBuf {
    let (asf, amc) = (data_file(CMU_MOTIONS[0].0), data_file(CMU_MOTIONS[0].1));
    let out = dir.join(format!("{}.amc", scheme.name()));
    let mut args = vec![
        "interpolate",
        path_text(&asf),
        path_text(&amc),
        "--method",
        scheme.name(),
        "-o",
        path_text(&out),
    ];
    args.extend_from_slice(schedule);
    let output = mocap_interp(&args);
    assert!(output.status.success(), "{output:?}");
    out
}

#[test]
fn compare_reproduces_the_reports_figures_for_every_scheme() {
    let (skeleton, input) = read_cmu(0);
    let (asf, amc) = (data_file(CMU_MOTIONS[0].0), data_file(CMU_MOTIONS[0].1));
    let dir = tempfile::tempdir().unwrap();
    let dropped = 20;
    let keys = Keyframes::uniform(input.frame_count(), dropped).unwrap();
    for scheme in Scheme::ALL {
        let written = write_with_interpolate(dir.path(), scheme, &["-n", "20"]);
        let json = compare_json(&asf, &amc, &written, &["-n", "20"]);
        let result = interpolate(&input, &keys, scheme);
        assert_eq!(
            read_amc(&written, &skeleton).unwrap(),
            result,
            "exact round trip"
        );
        let expected = error_figures(
            &skeleton,
            "131_04-dance",
            &input,
            &result,
            &keys,
            scheme.into(),
            Schedule::Uniform(dropped),
        );
        same_figures(&json, &expected);
        assert_eq!(json["motion"], "131_04-dance");
        // The same object as a summary.json errors[] entry, for a file.
        assert_eq!(json["label"], scheme.name());
        assert!(json["scheme"].is_null());
        assert_eq!(json["file"], path_text(&written));
        assert_eq!(json["schedule"]["n"], dropped);
        assert_eq!(json["keys"], keys.len());
    }
}

#[test]
fn compare_with_explicit_keyframes_measures_the_frames_they_interpolate() {
    let (skeleton, input) = read_cmu(0);
    let (asf, amc) = (data_file(CMU_MOTIONS[0].0), data_file(CMU_MOTIONS[0].1));
    let dir = tempfile::tempdir().unwrap();
    let frames = "3,40,41,100,180,400,401,700,1000";
    let written = write_with_interpolate(dir.path(), Scheme::Squad, &["--keyframes", frames]);
    let json = compare_json(&asf, &amc, &written, &["--keyframes", frames]);
    let list = frames
        .split(',')
        .map(|frame| frame.parse().unwrap())
        .collect();
    let keys = Keyframes::explicit(input.frame_count(), list).unwrap();
    let result = interpolate(&input, &keys, Scheme::Squad);
    let expected = error_figures(
        &skeleton,
        "dance",
        &input,
        &result,
        &keys,
        Scheme::Squad.into(),
        Schedule::Uniform(0),
    );
    same_figures(&json, &expected);
    assert!(json["schedule"].is_null());
    assert_eq!(json["keys"], 9);
    // Over all frames, the copied frames (before 3 and after 1000) and the
    // keys add nothing but count.
    let all = compare_json(&asf, &amc, &written, &[]);
    assert_eq!(all["frames"], input.frame_count());
    let all_rms = all["joint_position_cm"]["rms"].as_f64().unwrap();
    let ratio = expected.frames as f64 / input.frame_count() as f64;
    let rms_over_interpolated = expected.joint_position_cm.rms;
    assert!((all_rms - rms_over_interpolated * ratio.sqrt()).abs() < 1e-9);
}

/// The tiny skeleton and an input of five frames, written to `dir`.
fn tiny_files(dir: &Path) -> (PathBuf, PathBuf) {
    let (asf, input) = (dir.join("tiny.asf"), dir.join("input.amc"));
    std::fs::write(&asf, TINY_ASF).unwrap();
    let frames: Vec<TinyFrame> = (0..5)
        .map(|frame| TinyFrame {
            arm: [0.0, 0.0, 10.0 * frame as f64],
            ..TinyFrame::default()
        })
        .collect();
    std::fs::write(&input, tiny_amc(&frames)).unwrap();
    (asf, input)
}

#[test]
fn the_readable_form_names_the_figures_and_a_bound_sets_the_exit_status() {
    let dir = tempfile::tempdir().unwrap();
    let (asf, input) = tiny_files(dir.path());
    let candidate = dir.path().join("mine.amc");
    // The arm 10° off at every frame.
    let frames: Vec<TinyFrame> = (0..5)
        .map(|frame| TinyFrame {
            arm: [0.0, 0.0, 10.0 * frame as f64 + 10.0],
            ..TinyFrame::default()
        })
        .collect();
    std::fs::write(&candidate, tiny_amc(&frames)).unwrap();
    let (asf, input, mine) = (path_text(&asf), path_text(&input), path_text(&candidate));
    let output = mocap_interp(&["compare", asf, input, mine]);
    assert!(output.status.success(), "{output:?}");
    let stdout = String::from_utf8(output.stdout).unwrap();
    assert!(stdout.contains("5 of 5 frames (all frames)"), "{stdout}");
    assert!(
        stdout.contains("joint angle     5.774° RMS, 10.00° at most (frame "),
        "{stdout}"
    );
    assert!(stdout.contains(", arm)\njoint position"), "{stdout}");
    assert!(
        stdout
            .lines()
            .any(|line| line.trim_start().starts_with("arm ")),
        "{stdout}"
    );

    let json = compare_json(
        Path::new(asf),
        Path::new(input),
        Path::new(mine),
        &["-n", "1"],
    );
    let rms = json["joint_position_cm"]["rms"].as_f64().unwrap();
    assert_eq!(json["frames"], 2, "N = 1 interpolates frames 1 and 3");
    assert_eq!(json["label"], "mine");

    let above = format!("{}", rms * 0.99);
    let compare_at_n1 = |extra: &[&str]| {
        mocap_interp(&[&["compare", asf, input, mine, "-n", "1"][..], extra].concat())
    };
    let output = compare_at_n1(&["--max-rms-cm", &above]);
    assert_eq!(output.status.code(), Some(3), "{output:?}");
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert!(
        stderr.contains("mine.amc") && stderr.contains("above --max-rms-cm"),
        "{stderr}"
    );
    assert!(
        String::from_utf8(output.stdout)
            .unwrap()
            .contains("joint position")
    );

    let within = format!("{}", rms * 1.01);
    let output = compare_at_n1(&["--json", "--max-rms-cm", &within]);
    assert_eq!(output.status.code(), Some(0), "{output:?}");
    let parsed: Value = serde_json::from_slice(&output.stdout).expect("JSON alone on stdout");
    assert_eq!(parsed["joint_position_cm"]["rms"], rms);

    let output = mocap_interp(&["compare", asf, input, mine, "--label", "mine, v2", "--json"]);
    let parsed: Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(parsed["label"], "mine, v2");
    assert!(parsed["schedule"].is_null());
}

/// Runs compare on a broken candidate; it must fail with status 1 and a
/// message holding each of `expected`, without a panic.
fn fails_clearly(candidate_text: &str, schedule: &[&str], expected: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let (asf, input) = tiny_files(dir.path());
    let candidate = dir.path().join("theirs.amc");
    std::fs::write(&candidate, candidate_text).unwrap();
    let mut args = vec![
        "compare",
        path_text(&asf),
        path_text(&input),
        path_text(&candidate),
    ];
    args.extend_from_slice(schedule);
    let output = mocap_interp(&args);
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        output.stdout.is_empty(),
        "nothing is printed before the error"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    for words in expected {
        assert!(stderr.contains(words), "expected '{words}' in: {stderr}");
    }
}

#[test]
fn mismatched_candidates_are_clear_errors() {
    let frames = [TinyFrame::default(); 5];
    let five = tiny_amc(&frames);
    // Too few frames.
    fails_clearly(
        &tiny_amc(&frames[..4]),
        &[],
        &["theirs.amc", "4 frames", "the input has 5"],
    );
    // A bone the skeleton does not have, on its line.
    let unknown = five.replacen("hand 0 0\n", "hand 0 0\nelbow 1 2 3\n", 1);
    fails_clearly(&unknown, &[], &["theirs.amc:8:", "unknown bone 'elbow'"]);
    // A bone line missing from a frame.
    let missing = five.replacen("hand 0 0\n", "", 1);
    fails_clearly(
        &missing,
        &[],
        &["theirs.amc:7:", "no line for 1 of 3 bones: hand"],
    );
    // Three values on a two-dof bone without :FORCE-ALL-JOINTS-BE-3DOF.
    let extra = five.replacen("hand 0 0\n", "hand 0 0 0\n", 1);
    fails_clearly(
        &extra,
        &[],
        &["theirs.amc:7:", "'hand' needs 2 values, found 3"],
    );
    // Keyframes beyond the motion.
    fails_clearly(&five, &["--keyframes", "0,9"], &["--keyframes", "beyond"]);
}

#[test]
fn help_says_what_the_exit_statuses_mean() {
    let output = mocap_interp(&["compare", "--help"]);
    assert!(output.status.success());
    let help = String::from_utf8(output.stdout).unwrap();
    assert!(help.contains("3 when the joint-position"), "{help}");
    let output = mocap_interp(&["compare", "a.asf", "b.amc", "c.amc", "--max-rms-cm=-1"]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert!(
        stderr.contains("expected a distance in centimetres"),
        "{stderr}"
    );
}
