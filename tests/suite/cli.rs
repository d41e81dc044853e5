//! The `mocap-interp` binary: the course driver's arguments, long forms,
//! messages, exit codes, and that failures leave no output and inputs alone.

use std::path::Path;

use crate::util::*;
use mocap_interp::formats::read_amc;
use mocap_interp::{Keyframes, Scheme, interpolate};

#[test]
fn course_form_and_long_form_give_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let (asf, amc) = cmu_files(3);
    let course = dir.path().join("course.amc");
    let long = dir.path().join("long.amc");
    let run = |rest: &[&str]| TestCommand::on_motion("interpolate", &asf, &amc, rest).succeeds();
    let output = run(&["b", "q", "20", path_str(&course)]);
    let text = stdout(&output);
    assert!(text.contains("bezier-slerp with N = 20: 7 keyframes of 141 frames (120 interpolated); 14 frame(s) outside the keyframes copied"), "{text}");
    assert!(text.contains("interpolation took"), "{text}");
    run(&[
        "--method",
        "bezier-slerp",
        "-n",
        "20",
        "-o",
        path_str(&long),
    ]);
    assert_eq!(
        std::fs::read(&course).unwrap(),
        std::fs::read(&long).unwrap()
    );

    // The file holds what the library computes.
    let (skeleton, motion) = read_cmu(3);
    let expected = interpolate(
        &motion,
        &Keyframes::uniform(motion.frame_count(), 20).unwrap(),
        Scheme::BezierSlerp,
    );
    assert_eq!(read_amc(&course, &skeleton).unwrap(), expected);
}

#[test]
fn bad_arguments_are_explained() {
    let (asf, amc) = cmu_files(3);
    let (asf, amc) = (path_str(&asf), path_str(&amc));
    let cases: [(&[&str], &str); 6] = [
        (
            &["b", "x", "20", "out.amc"],
            "error: expected `l` or `b` (linear or Bezier) then `e` or `q` (Euler or quaternion), found `b x`",
        ),
        (
            &["b", "q", "-3", "out.amc"],
            "error: N must be a whole number ≥ 0 (frames dropped between keyframes), found '-3'",
        ),
        (
            &["b", "q", "twenty", "out.amc"],
            "error: N must be a whole number ≥ 0 (frames dropped between keyframes), found 'twenty'",
        ),
        (
            &["out.amc", "-n", "3"],
            "error: no scheme: give --method (linear-euler, bezier-euler, slerp, bezier-slerp or squad) or the course form `<l|b> <e|q> <N> <out.amc>`",
        ),
        (
            &["out.amc", "--method", "slerp"],
            "error: no N: give -n <N> (frames dropped between keyframes), --keyframes <FRAMES>, --keys <K> or --max-error <CM>",
        ),
        (
            &["b", "q", "20"],
            "error: expected `<l|b> <e|q> <N> <out.amc>` after the two input files, found 3 argument(s): b q 20",
        ),
    ];
    for (rest, expected) in cases {
        let mut args = vec!["interpolate", asf, amc];
        args.extend_from_slice(rest);
        let output = mocap_interp(&args);
        assert_eq!(output.status.code(), Some(1), "{rest:?}");
        assert_eq!(stderr(&output).trim_end(), expected, "{rest:?}");
        assert!(!Path::new("out.amc").exists());
    }
    let output = mocap_interp(&[
        "interpolate",
        asf,
        amc,
        "--method",
        "bezier_slerp",
        "-n",
        "2",
        "-o",
        "x.amc",
    ]);
    assert_eq!(output.status.code(), Some(1));
    // clap names the bad value and lists the registry's names.
    let message = stderr(&output);
    assert!(
        message.contains("invalid value 'bezier_slerp' for '--method <METHOD>'")
            && message.contains(
                "[possible values: linear-euler, bezier-euler, slerp, bezier-slerp, squad]"
            ),
        "{message}"
    );
}

#[test]
fn a_bad_input_fails_cleanly_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let skeleton_text = TINY_ASF;
    let asf = dir.path().join("tiny.asf");
    std::fs::write(&asf, skeleton_text).unwrap();
    let good = tiny_amc(&[TinyFrame::default(); 5]);
    // Truncate inside the last line: `hand 0` lacks its second value.
    let truncated = &good[..good.trim_end().len() - 2];
    let amc = dir.path().join("truncated.amc");
    std::fs::write(&amc, truncated).unwrap();
    let out = dir.path().join("out.amc");
    let interpolate = || {
        let args = ["interpolate", path_str(&asf), path_str(&amc), "l", "e", "1"];
        mocap_interp(&[&args[..], &[path_str(&out)]].concat())
    };
    let output = interpolate();
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert!(
        message.starts_with("error: ")
            && message.contains("truncated.amc:23: bone 'hand' needs 2 values, found 1"),
        "{message}"
    );
    assert!(!out.exists(), "a failed run leaves no output");
    assert_eq!(
        std::fs::read_to_string(&amc).unwrap(),
        truncated,
        "inputs are never modified"
    );
    assert!(!message.contains("panicked"));

    // An existing output survives a failed run untouched.
    std::fs::write(&out, "previous").unwrap();
    let output = interpolate();
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous");
}

#[test]
fn missing_files_and_output_over_input_are_refused() {
    let output = mocap_interp(&[
        "interpolate",
        "nowhere.asf",
        "nowhere.amc",
        "l",
        "e",
        "3",
        "o.amc",
    ]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).starts_with("error: nowhere.asf: No such file"),
        "{}",
        stderr(&output)
    );

    let dir = tempfile::tempdir().unwrap();
    let asf = dir.path().join("tiny.asf");
    let amc = dir.path().join("tiny.amc");
    std::fs::write(&asf, TINY_ASF).unwrap();
    let original = tiny_amc(&[TinyFrame::default(); 5]);
    std::fs::write(&amc, &original).unwrap();
    let output = mocap_interp(&[
        "interpolate",
        path_str(&asf),
        path_str(&amc),
        "l",
        "e",
        "1",
        path_str(&amc),
    ]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("inputs are never overwritten"),
        "{}",
        stderr(&output)
    );
    assert_eq!(std::fs::read_to_string(&amc).unwrap(), original);
}

#[test]
fn info_describes_skeleton_and_motion() {
    let output = mocap_interp_ok(&[
        "info",
        path_str(&data_file("131-dance.asf.gz")),
        path_str(&data_file("131_04-dance.amc.gz")),
    ]);
    let text = stdout(&output);
    assert!(
        text.contains("31 bones (29 with dofs), 62 values per frame"),
        "{text}"
    );
    assert!(text.contains("lfoot        ltibia       rx rz"), "{text}");
    assert!(text.contains("1086 frames, 9.050 s at 120 fps"), "{text}");
}

#[test]
fn explicit_keyframes_are_non_uniform_in_time() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("explicit.amc");
    let (asf, amc) = cmu_files(3);
    let output = TestCommand::on_motion(
        "interpolate",
        &asf,
        &amc,
        &[
            "--method",
            "slerp",
            "--keyframes",
            "5,12,40,41,100",
            "-o",
            path_str(&out),
        ],
    )
    .succeeds();
    assert!(
        stdout(&output).contains(
            "slerp with explicit keyframes: 5 keyframes of 141 frames (91 interpolated); 45 frame(s) outside the keyframes copied"
        ),
        "{}",
        stdout(&output)
    );
    let (skeleton, motion) = read_cmu(3);
    let keys = Keyframes::explicit(motion.frame_count(), vec![5, 12, 40, 41, 100]).unwrap();
    assert_eq!(
        read_amc(&out, &skeleton).unwrap(),
        interpolate(&motion, &keys, Scheme::Slerp)
    );

    let base = [
        "interpolate",
        path_str(&asf),
        path_str(&amc),
        "-m",
        "slerp",
        "-o",
        path_str(&out),
        "--keyframes",
    ];
    let output = mocap_interp(&[&base[..], &["5,5"]].concat());
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(
        stderr(&output).trim_end(),
        "error: --keyframes: keyframes must be strictly increasing: 5 is followed by 5"
    );
    let output = mocap_interp(&[&base[..], &["0,141"]].concat());
    assert_eq!(
        stderr(&output).trim_end(),
        "error: --keyframes: keyframe 141 is beyond the motion's last frame 140"
    );
}

#[test]
fn every_command_has_help() {
    for command in [
        vec!["--help"],
        vec!["interpolate", "--help"],
        vec!["info", "--help"],
        vec!["report", "--help"],
    ] {
        let output = mocap_interp(&command);
        assert!(output.status.success(), "{command:?}");
        assert!(stdout(&output).contains("Usage:"), "{command:?}");
    }
}
