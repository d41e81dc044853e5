//! BVH export: the file's structure and numbers on a hand-checkable
//! skeleton, `convert` and `interpolate -o x.bvh`, bad input, and the
//! independent check: bvhio (a Python BVH reader from pip) reads each shipped
//! clip's BVH, and its world joint positions must match the project's forward
//! kinematics within 0.01 cm on every frame and every joint.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::util::*;
use mocap_interp::formats::{bvh_text, read_amc, read_asf};
use mocap_interp::{Kinematics, Motion, Skeleton};

/// The bound on every joint of every frame.
const POSITION_TOLERANCE_CM: f64 = 0.01;

/// The MOTION section's rows, each split into numbers.
fn motion_rows(text: &str) -> Vec<Vec<f64>> {
    let motion = text.find("\nMOTION\n").expect("a MOTION section");
    text[motion..]
        .lines()
        .skip(4)
        .map(|line| line.split(' ').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn hierarchy_has_one_joint_per_bone_at_its_start_and_end_sites_at_leaves() {
    let skeleton = tiny_skeleton();
    let text = bvh_text(&skeleton, &tiny_motion(&[TinyFrame::default(); 3]));
    // One ASF unit is 2.54 / 0.45 cm; arm is 2 units along x, hand 1 along y,
    // tip 0.5 along y.
    let expected = "\
HIERARCHY
ROOT root
{
\tOFFSET 0.00000000 0.00000000 0.00000000
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
\tJOINT arm
\t{
\t\tOFFSET 0.00000000 0.00000000 0.00000000
\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\tJOINT hand
\t\t{
\t\t\tOFFSET 11.28888889 0.00000000 0.00000000
\t\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\t\tJOINT tip
\t\t\t{
\t\t\t\tOFFSET 0.00000000 5.64444444 0.00000000
\t\t\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\t\t\tEnd Site
\t\t\t\t{
\t\t\t\t\tOFFSET 0.00000000 2.82222222 0.00000000
\t\t\t\t}
\t\t\t}
\t\t}
\t}
}
MOTION
Frames: 3
Frame Time: 0.00833333
";
    assert!(text.starts_with(expected), "{text}");
    let rows = motion_rows(&text);
    assert_eq!(rows.len(), 3);
    assert!(rows.iter().all(|row| row.len() == 6 + 3 * 3));
}

#[test]
fn rotations_are_turned_into_the_rest_frame_and_written_z_y_x() {
    let frame = TinyFrame {
        root: [1.0, 2.0, -3.0, 10.0, 20.0, 30.0],
        arm: [0.0, 0.0, 45.0],
        // hand's axis is Rz(90): its rx turns about the rest frame's y.
        hand: [30.0, 0.0],
    };
    let text = bvh_text(&tiny_skeleton(), &tiny_motion(&[frame]));
    let row = &motion_rows(&text)[0];
    let cm = 2.54 / 0.45;
    let expected = [
        1.0 * cm,
        2.0 * cm,
        -3.0 * cm,
        30.0,
        20.0,
        10.0,
        45.0,
        0.0,
        0.0,
        0.0,
        30.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ];
    for (index, (&got, want)) in row.iter().zip(expected).enumerate() {
        assert!(
            (got - want).abs() < 1e-6,
            "channel {index}: {got} vs {want}"
        );
    }
}

#[test]
fn angles_stay_continuous_across_the_half_turn() {
    // The arm's rz crosses ±180° (written wrapped, as some inputs hold it);
    // the root spins on about x past a full turn.
    let (arm_z, root_x) = ([170.0, 179.0, -179.0, -170.0], [0.0, 100.0, 200.0, 300.0]);
    let frames: Vec<TinyFrame> = (0..4)
        .map(|index| TinyFrame {
            root: [0.0, 0.0, 0.0, root_x[index], 0.0, 0.0],
            arm: [0.0, 0.0, arm_z[index]],
            hand: [0.0, 0.0],
        })
        .collect();
    let rows = motion_rows(&bvh_text(&tiny_skeleton(), &tiny_motion(&frames)));
    let arm: Vec<f64> = rows.iter().map(|row| row[6]).collect();
    let root: Vec<f64> = rows.iter().map(|row| row[5]).collect();
    assert_eq!(arm, [170.0, 179.0, 181.0, 190.0]);
    assert_eq!(root, [0.0, 100.0, 200.0, 300.0]);
}

/// Where the project's forward kinematics puts each point bvhio names (a
/// joint is its bone's start, `NAME/end` its end), in cm.
fn expected_points(skeleton: &Skeleton, motion: &Motion, names: &[String]) -> Vec<Vec<f64>> {
    let kinematics = Kinematics::new(skeleton);
    let cm = skeleton.units.centimetres_per_unit();
    let points: Vec<(usize, bool)> = names
        .iter()
        .map(|name| {
            let (bone, end) = match name.strip_suffix("/end") {
                Some(bone) => (bone, true),
                None => (name.as_str(), false),
            };
            let index = skeleton
                .bone_index(bone)
                .unwrap_or_else(|| panic!("{name}"));
            let leaf = skeleton.bone(index).children.is_empty();
            assert!(leaf || !end, "{name}: End Sites are at leaves only");
            (index, end)
        })
        .collect();
    motion
        .poses()
        .map(|pose| {
            let placements = kinematics.solve(pose);
            let mut values = Vec::with_capacity(3 * points.len());
            for &(bone, end) in &points {
                let point = match end {
                    true => placements[bone].end,
                    false => placements[bone].start,
                };
                values.extend_from_slice(&(point * cm).to_array());
            }
            values
        })
        .collect()
}

/// Converts one shipped clip with the binary and compares bvhio's positions
/// with forward kinematics; returns the largest difference (cm) and where.
fn check_clip(index: usize, dir: &Path) -> Option<(f64, String)> {
    let (asf, amc, frames) = CMU_MOTIONS[index];
    let bvh = dir.join(format!("{index}.bvh"));
    let output = mocap_interp(&[
        "convert",
        path_str(&data_file(asf)),
        path_str(&data_file(amc)),
        path_str(&bvh),
    ]);
    assert!(output.status.success(), "{amc}: {}", stderr(&output));
    let (names, read) = bvhio_positions(&bvh)?;
    let (skeleton, motion) = read_cmu(index);
    let leaves = skeleton
        .bones()
        .iter()
        .filter(|bone| bone.children.is_empty())
        .count();
    assert_eq!(names.len(), skeleton.bone_count() + leaves, "{names:?}");
    assert_eq!(read.len(), frames, "{amc}: frames bvhio read");
    let expected = expected_points(&skeleton, &motion, &names);
    let mut worst = (0.0f64, String::new());
    for (frame, (got, want)) in read.iter().zip(&expected).enumerate() {
        assert_eq!(got.len(), want.len(), "{amc} frame {frame}");
        for (point, name) in names.iter().enumerate() {
            let distance = (0..3)
                .map(|axis| (got[3 * point + axis] - want[3 * point + axis]).powi(2))
                .sum::<f64>()
                .sqrt();
            if distance > worst.0 {
                worst = (distance, format!("{amc} frame {frame} {name}"));
            }
        }
    }
    Some(worst)
}

#[test]
fn every_shipped_clip_read_by_bvhio_matches_forward_kinematics() {
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let results: Vec<Option<(f64, String)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..CMU_MOTIONS.len())
            .map(|index| scope.spawn(move || check_clip(index, dir)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (worst, at) in results.into_iter().flatten() {
        eprintln!("bvhio vs forward kinematics: {worst:.2e} cm at worst ({at})");
        assert!(
            worst <= POSITION_TOLERANCE_CM,
            "{at}: bvhio puts the joint {worst} cm from forward kinematics"
        );
    }
}

fn gunzip(path: &Path) -> String {
    let mut text = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(path).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    text
}

#[test]
fn interpolate_writes_bvh_when_the_output_ends_in_bvh() {
    let dir = tempfile::tempdir().unwrap();
    let (asf, amc) = (data_file("09-run.asf.gz"), data_file("09_06-run.amc.gz"));
    let run = |output: &PathBuf| {
        mocap_interp_ok(&[
            "interpolate",
            path_str(&asf),
            path_str(&amc),
            "--method",
            "slerp",
            "-n",
            "10",
            "-o",
            path_str(output),
        ]);
    };
    let [as_amc, as_bvh, as_bvh_gz] =
        ["out.amc", "out.BVH", "out.bvh.gz"].map(|n| dir.path().join(n));
    for path in [&as_amc, &as_bvh, &as_bvh_gz] {
        run(path);
    }
    // The AMC holds the interpolated motion exactly (shortest round-trip
    // numbers), so its BVH is the one interpolate wrote.
    let skeleton = read_asf(&asf).unwrap();
    let interpolated = read_amc(&as_amc, &skeleton).unwrap();
    let expected = bvh_text(&skeleton, &interpolated);
    assert!(expected.starts_with("HIERARCHY\nROOT root\n"));
    assert_eq!(std::fs::read_to_string(&as_bvh).unwrap(), expected);
    assert_eq!(gunzip(&as_bvh_gz), expected);
    let input = read_amc(&amc, &skeleton).unwrap();
    assert_ne!(
        expected,
        bvh_text(&skeleton, &input),
        "the file is interpolated"
    );
}

#[test]
fn convert_writes_bvh_or_amc_by_the_output_name() {
    let dir = tempfile::tempdir().unwrap();
    let (asf, amc) = (data_file("09-run.asf.gz"), data_file("09_06-run.amc.gz"));
    let (bvh, again) = (dir.path().join("run.bvh"), dir.path().join("run.amc"));
    for output in [&bvh, &again] {
        let result =
            mocap_interp_ok(&["convert", path_str(&asf), path_str(&amc), path_str(output)]);
        let said = String::from_utf8_lossy(&result.stdout).into_owned();
        assert!(
            said.contains(&format!("wrote {}", output.display())),
            "{said}"
        );
    }
    let skeleton = read_asf(&asf).unwrap();
    let motion = read_amc(&amc, &skeleton).unwrap();
    assert_eq!(
        std::fs::read_to_string(&bvh).unwrap(),
        bvh_text(&skeleton, &motion)
    );
    assert_eq!(read_amc(&again, &skeleton).unwrap(), motion);
}

#[test]
fn bad_input_to_convert_is_explained_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let asf = dir.path().join("tiny.asf");
    std::fs::write(&asf, TINY_ASF).unwrap();
    let good = tiny_amc(&[TinyFrame::default(); 4]);
    let amc = dir.path().join("tiny.amc");
    std::fs::write(&amc, &good).unwrap();
    let broken = dir.path().join("broken.amc");
    std::fs::write(&broken, good.replace("hand 0 0\n", "hand 0 x\n")).unwrap();
    let out = dir.path().join("out.bvh");
    let respelled = dir.path().join("missing/../tiny.amc");
    let cases: [(&[&str], &str); 6] = [
        (
            &["convert", "nowhere.asf", path_str(&amc), path_str(&out)],
            "error: nowhere.asf: No such file",
        ),
        (
            &["convert", path_str(&asf), path_str(&broken), path_str(&out)],
            "broken.amc:7: value 2 of 'hand' must be a number, found 'x'",
        ),
        (
            &["convert", path_str(&asf), path_str(&amc), path_str(&amc)],
            "inputs are never overwritten",
        ),
        (
            &[
                "convert",
                path_str(&asf),
                path_str(&amc),
                path_str(dir.path()),
            ],
            path_str(dir.path()),
        ),
        (
            &[
                "convert",
                path_str(&asf),
                path_str(&amc),
                path_str(&respelled),
            ],
            "inputs are never overwritten",
        ),
        (
            &["convert", path_str(&asf), path_str(&amc)],
            "an ASF skeleton needs its AMC motion file after it",
        ),
    ];
    for (args, message) in cases {
        let output = mocap_interp(args);
        assert_eq!(output.status.code(), Some(1), "{args:?}");
        let said = stderr(&output);
        assert!(said.contains(message), "{args:?}: {said}");
        assert!(!said.contains("panicked"), "{said}");
        assert!(!out.exists(), "{args:?} left an output");
    }
    assert_eq!(
        std::fs::read_to_string(&amc).unwrap(),
        good,
        "inputs are never modified"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|entry| entry.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 3, "no temporaries left: {leftovers:?}");
}

#[test]
fn convert_help_says_how_the_format_is_chosen() {
    let output = mocap_interp(&["convert", "--help"]);
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout).into_owned();
    for words in [
        "Usage:",
        ".bvh or .bvh.gz",
        "any other name",
        "Y up",
        "Blender",
    ] {
        assert!(text.contains(words), "{words}: {text}");
    }
    let output = mocap_interp(&["interpolate", "--help"]);
    let text = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(text.contains(".bvh or .bvh.gz writes BVH"), "{text}");
}

#[test]
fn only_the_file_name_picks_bvh() {
    // Only the file name decides: a folder called x.bvh holding out.amc
    // gets AMC.
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("x.bvh");
    let output = folder.join("out.amc");
    mocap_interp_ok(&[
        "convert",
        path_str(&data_file("09-run.asf.gz")),
        path_str(&data_file("09_06-run.amc.gz")),
        path_str(&output),
    ]);
    let text = std::fs::read_to_string(&output).unwrap();
    assert!(text.starts_with(":FULLY-SPECIFIED"), "{}", &text[..40]);
}

#[test]
fn a_video_with_bvh_true_writes_its_green_motion_beside_its_mp4() {
    let run = ReportRun::new(&format!(
        "{RUN_MOTION}\n\
         [[video]]\nname = \"v\"\nmotion = \"run\"\nscheme = \"bezier-slerp\"\nn = 10\nframes = [0, 20]\nbvh = true\n"
    ))
    .only("videos,report")
    .preview_stride(10);
    if run.run_rendered().is_none() {
        return;
    }
    let dir = run.dir();
    // The same text `interpolate … -o x.bvh` writes: every frame of the
    // scheme's result, not only the frames the video shows.
    let written = run.read("videos/v.bvh");
    let expected_path = dir.path().join("expected.bvh");
    mocap_interp_ok(&[
        "interpolate",
        path_str(&data_file("09-run.asf.gz")),
        path_str(&data_file("09_06-run.amc.gz")),
        "--method",
        "bezier-slerp",
        "-n",
        "10",
        "-o",
        path_str(&expected_path),
    ]);
    assert_eq!(written, std::fs::read_to_string(&expected_path).unwrap());
    assert!(written.contains("Frames: 141"));
    let html = run.read("report.html");
    assert!(
        html.contains("href=\"videos/v.bvh\""),
        "the report links the BVH"
    );
}
