//! BVH input and glTF output (issue 18), checked against independent
//! readers and players: the ASF/AMC round trip through our BVH, bvhio and
//! the independent Python reference (tests/reference/bvh_reference.py, its
//! variants from make_bvh_variants.py: six rotation orders, mixed orders,
//! position channels everywhere, CRLF and tabs), the reader's errors, and
//! glTF through the Khronos validator and three.js's AnimationMixer.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::util::{CMU_MOTIONS, bvhio_positions, ci_requires, data_file, mocap_interp, read_cmu};
use mocap_interp::formats::gltf::{node_names, node_positions_cm};
use mocap_interp::formats::{bvh_text, parse_bvh, read_bvh};
use mocap_interp::rotation::rotation_angle_between;
use mocap_interp::skeleton::{Channel, LengthUnit};
use mocap_interp::{Keyframes, Kinematics, Motion, Scheme, Skeleton, interpolate};
use serde_json::Value;

/// Quaternion schemes commute with the fixed change of frame C·M·C⁻¹: the
/// round trip through our BVH (eight decimals) keeps every point this close.
const ROUND_TRIP_CM: f64 = 1e-6;
/// bvhio against our forward kinematics, in the file's units (cm).
const BVHIO_UNITS: f64 = 1e-4;
/// The independent reference's schemes against ours.
const REFERENCE_DEGREES: f64 = 1e-9;
/// Positions from the reference (their rounding on human-sized skeletons).
const REFERENCE_CM: f64 = 1e-7;
/// three.js playing our glTF (f32 values) against our forward kinematics.
const GLTF_PLAYER_CM: f64 = 0.01;

fn repository(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Runs a tool; `None` (with a note) when it is missing outside CI, a
/// failure under CI=true or when it ran and failed.
fn run_tool(program: &str, args: &[&str], missing_status: Option<i32>) -> Option<String> {
    let output: Output = match Command::new(program).args(args).output() {
        Ok(output) => output,
        Err(error) => {
            ci_requires(program, error);
            return None;
        }
    };
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() {
        if output.status.code() == missing_status {
            ci_requires("a Python package", stderr.trim());
            return None;
        }
        panic!("{program} {args:?} failed: {stderr}");
    }
    Some(String::from_utf8(output.stdout).expect("tools print UTF-8"))
}

/// The first `frames` frames of a motion.
fn first_frames(motion: &Motion, frames: usize) -> Motion {
    let channels: Vec<f64> = (0..frames)
        .flat_map(|frame| motion.pose(frame).channels().to_vec())
        .collect();
    Motion::from_channels(motion.bone_count(), frames, channels)
}

/// A CMU clip's first `frames` frames as our BVH export, in `dir`.
fn clip_bvh(index: usize, frames: usize, dir: &Path) -> PathBuf {
    let (skeleton, motion) = read_cmu(index);
    let motion = first_frames(&motion, frames.min(motion.frame_count()));
    let path = dir.join(format!("clip{index}.bvh"));
    std::fs::write(&path, bvh_text(&skeleton, &motion)).unwrap();
    path
}

/// Every point (joint, then End Site) of every frame, by name, in cm.
fn points_by_name(skeleton: &Skeleton, motion: &Motion) -> Vec<(String, Vec<[f64; 3]>)> {
    let kinematics = Kinematics::new(skeleton);
    let centimetres = skeleton.units.centimetres_per_unit();
    let names: Vec<String> = (0..skeleton.point_count())
        .map(|point| skeleton.point_name(point))
        .collect();
    let mut tracks: Vec<(String, Vec<[f64; 3]>)> =
        names.into_iter().map(|name| (name, Vec::new())).collect();
    for pose in motion.poses() {
        for (track, placement) in tracks.iter_mut().zip(kinematics.solve(pose)) {
            track.1.push((placement.end * centimetres).to_array());
        }
    }
    tracks
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

// ---------------------------------------------------------------------------
// Round trip: ASF/AMC → our BVH → read back.

/// glTF node positions (bone starts and leaf ends for ASF, joints and End
/// Sites for BVH: the same points under the same names) of every frame.
fn node_tracks(skeleton: &Skeleton, motion: &Motion) -> Vec<(String, Vec<[f64; 3]>)> {
    let names = node_names(skeleton);
    let mut tracks: Vec<(String, Vec<[f64; 3]>)> =
        names.into_iter().map(|name| (name, Vec::new())).collect();
    for frame in 0..motion.frame_count() {
        for (track, point) in tracks
            .iter_mut()
            .zip(node_positions_cm(skeleton, motion, frame))
        {
            track.1.push(point.to_array());
        }
    }
    tracks.sort_by(|a, b| a.0.cmp(&b.0));
    tracks
}

#[test]
fn quaternion_schemes_on_our_bvh_export_match_the_asf_amc_result() {
    for (index, (_, clip, _)) in CMU_MOTIONS.iter().enumerate() {
        let (skeleton, motion) = read_cmu(index);
        let text = bvh_text(&skeleton, &motion);
        let (bvh_skeleton, bvh_motion) =
            parse_bvh(Path::new("export.bvh"), &text, LengthUnit::Cm.units()).unwrap();
        let keys = Keyframes::uniform(motion.frame_count(), 20).unwrap();
        for scheme in [Scheme::Slerp, Scheme::BezierSlerp, Scheme::Squad] {
            let asf = node_tracks(&skeleton, &interpolate(&motion, &keys, scheme));
            let bvh = node_tracks(&bvh_skeleton, &interpolate(&bvh_motion, &keys, scheme));
            assert_eq!(asf.len(), bvh.len());
            let mut worst = (0.0f64, String::new(), 0);
            for ((name, a), (other, b)) in asf.iter().zip(&bvh) {
                assert_eq!(name, other);
                for (frame, (p, q)) in a.iter().zip(b).enumerate() {
                    let d = distance(*p, *q);
                    if d > worst.0 {
                        worst = (d, name.clone(), frame);
                    }
                }
            }
            assert!(
                worst.0 <= ROUND_TRIP_CM,
                "{clip} {scheme}: {} cm at {} frame {}",
                worst.0,
                worst.1,
                worst.2
            );
        }
    }
}

// ---------------------------------------------------------------------------
// bvhio and the independent reference on re-expressed exports.

/// make_bvh_variants.py's files for our export of the first `frames` frames
/// of CMU clip `index` ([`clip_bvh`]), all written into `dir`.
fn clip_variants(dir: &Path, index: usize, frames: usize) -> Option<Vec<PathBuf>> {
    let source = clip_bvh(index, frames, dir);
    let script = repository("tests/reference/make_bvh_variants.py");
    let out = dir.join("variants");
    let listed = run_tool(
        "python3",
        &[
            script.to_str().unwrap(),
            source.to_str().unwrap(),
            out.to_str().unwrap(),
        ],
        None,
    )?;
    let files: Vec<PathBuf> = listed
        .lines()
        .filter(|line| !line.trim().is_empty())
        .map(|line| {
            let path = PathBuf::from(line.trim());
            match path.is_absolute() || path.exists() {
                true => path,
                false => out.join(path),
            }
        })
        .collect();
    for expected in [
        "order-XYZ",
        "order-XZY",
        "order-YXZ",
        "order-YZX",
        "order-ZXY",
        "order-ZYX",
        "mixed-orders",
        "positions-everywhere",
        "crlf-tabs",
    ] {
        assert!(
            files
                .iter()
                .any(|file| file.file_stem().unwrap() == expected),
            "make_bvh_variants.py made no {expected}.bvh: {files:?}"
        );
    }
    Some(files)
}

#[test]
fn every_layout_reads_as_bvhio_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let Some(files) = clip_variants(dir.path(), 0, 90) else {
        return;
    };
    for file in files {
        let (skeleton, motion) = read_bvh(&file, LengthUnit::Cm.units()).unwrap();
        let ours = points_by_name(&skeleton, &motion);
        let Some((names, frames)) = bvhio_positions(&file) else {
            return;
        };
        assert_eq!(frames.len(), motion.frame_count(), "{}", file.display());
        let mut worst = 0.0f64;
        for (slot, name) in names.iter().enumerate() {
            let (_, track) = ours
                .iter()
                .find(|(ours, _)| ours == name)
                .unwrap_or_else(|| panic!("{}: no point {name} of bvhio's", file.display()));
            for (frame, values) in frames.iter().enumerate() {
                let theirs = [values[3 * slot], values[3 * slot + 1], values[3 * slot + 2]];
                worst = worst.max(distance(track[frame], theirs));
            }
        }
        assert!(
            worst <= BVHIO_UNITS,
            "{}: {worst} units from bvhio",
            file.display()
        );
    }
}

/// Every channel value of every frame, in file order (the reference's form).
fn channel_values(skeleton: &Skeleton, motion: &Motion) -> Vec<Vec<f64>> {
    motion
        .poses()
        .map(|pose| {
            let mut values = Vec::new();
            for (joint, bone) in skeleton.bones().iter().enumerate() {
                for channel in &bone.channels {
                    values.push(match channel {
                        Channel::Position(axis) => {
                            let slot = skeleton.translation_slot(joint).unwrap();
                            pose.translation(slot)[axis.index()]
                        }
                        Channel::Rotation(axis) => pose.rotation(joint)[axis.index()],
                    });
                }
            }
            values
        })
        .collect()
}

fn numbers(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

/// Our scheme against bvh_reference.py's on one file and schedule.
fn check_against_reference(file: &Path, scheme: Scheme, keys: &[usize]) -> Option<()> {
    let script = repository("tests/reference/bvh_reference.py");
    let keyframes: Vec<String> = keys.iter().map(usize::to_string).collect();
    let text = run_tool(
        "python3",
        &[
            script.to_str().unwrap(),
            "interpolate",
            file.to_str().unwrap(),
            scheme.name(),
            "--keyframes",
            &keyframes.join(","),
        ],
        None,
    )?;
    let reference: Value = serde_json::from_str(&text).unwrap();
    let (skeleton, motion) = read_bvh(file, LengthUnit::Cm.units()).unwrap();
    let keys = Keyframes::explicit(motion.frame_count(), keys.to_vec()).unwrap();
    let ours = interpolate(&motion, &keys, scheme);
    let place = format!("{} {scheme}", file.display());
    let names: Vec<&str> = reference["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|name| name.as_str().unwrap())
        .collect();
    assert_eq!(names, skeleton.bone_names().collect::<Vec<_>>(), "{place}");
    if scheme.uses_quaternions() {
        for (frame, joints) in reference["rotations"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            for (joint, q) in joints.as_array().unwrap().iter().enumerate() {
                let q = numbers(q);
                let theirs = glam::DQuat::from_xyzw(q[1], q[2], q[3], q[0]).normalize();
                let mine = ours.pose(frame).rotation_quat(joint);
                let angle = rotation_angle_between(mine, theirs);
                assert!(
                    angle <= REFERENCE_DEGREES,
                    "{place}: frame {frame} {}: {angle}°",
                    names[joint]
                );
            }
        }
    } else {
        let mine = channel_values(&skeleton, &ours);
        for (frame, values) in reference["channels"].as_array().unwrap().iter().enumerate() {
            for (index, (a, b)) in mine[frame].iter().zip(numbers(values)).enumerate() {
                assert!(
                    (a - b).abs() <= REFERENCE_DEGREES,
                    "{place}: frame {frame} channel {index}: {a} vs {b}"
                );
            }
        }
    }
    // The reference lists each joint, then its End Site if it has one.
    let tracks = points_by_name(&skeleton, &ours);
    let mut order = Vec::new();
    for (joint, name) in skeleton.bone_names().enumerate() {
        order.push(name.to_string());
        if skeleton.end_sites.iter().any(|site| site.joint == joint) {
            order.push(format!("{name}/end"));
        }
    }
    let positions = reference["positions"].as_array().unwrap();
    for (frame, points) in positions.iter().enumerate() {
        for (point, value) in points.as_array().unwrap().iter().enumerate() {
            let theirs = numbers(value);
            let (name, track) = tracks
                .iter()
                .find(|(name, _)| *name == order[point])
                .unwrap();
            let d = distance(track[frame], [theirs[0], theirs[1], theirs[2]]);
            assert!(
                d <= REFERENCE_CM,
                "{place}: frame {frame} {name}: {d} cm: ours {:?}, theirs {theirs:?}",
                track[frame]
            );
        }
    }
    Some(())
}

#[test]
fn the_five_schemes_on_bvh_match_the_independent_reference() {
    let dir = tempfile::tempdir().unwrap();
    let Some(files) = clip_variants(dir.path(), 1, 70) else {
        return;
    };
    let uniform: Vec<usize> = (0..70).step_by(9).collect();
    let uneven = vec![0, 3, 11, 14, 30, 33, 52, 69];
    for file in &files {
        let stem = file.file_stem().unwrap().to_string_lossy().into_owned();
        if ![
            "mixed-orders",
            "positions-everywhere",
            "order-YZX",
            "crlf-tabs",
        ]
        .contains(&stem.as_str())
        {
            continue;
        }
        for scheme in Scheme::ALL {
            for keys in [&uniform, &uneven] {
                if check_against_reference(file, scheme, keys).is_none() {
                    return;
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------
// The reader's rules and errors.

const TWO_JOINTS: &str = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 90 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\tJOINT mixamorig:Spine\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Yrotation Xposition Zrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 20 0\n\t\t}\n\t}\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n1 2 3 10 20 30 40 5 50\n4 5 6 11 21 31 41 6 51\n";

fn parse(text: &str) -> Result<(Skeleton, Motion), String> {
    parse_bvh(Path::new("walk.bvh"), text, LengthUnit::Cm.units()).map_err(|e| e.to_string())
}

#[test]
fn channels_land_where_the_file_puts_them() {
    let (skeleton, motion) = parse(TWO_JOINTS).unwrap();
    assert_eq!(
        skeleton.bone_names().collect::<Vec<_>>(),
        ["Hips", "mixamorig:Spine"]
    );
    assert_eq!(skeleton.end_sites.len(), 1);
    assert_eq!(skeleton.translated, vec![0, 1]);
    assert_eq!(skeleton.frame_time, 0.0333333);
    let pose = motion.pose(1);
    assert_eq!(pose.translation(0).to_array(), [4.0, 5.0, 6.0]);
    // Spine: Xposition replaces OFFSET x; y and z stay the OFFSET's.
    assert_eq!(pose.translation(1).to_array(), [6.0, 10.0, 0.0]);
    assert_eq!(pose.rotation(0).to_array(), [21.0, 31.0, 11.0]);
    assert_eq!(pose.rotation(1).to_array(), [0.0, 41.0, 51.0]);
    // R = Rz · Rx · Ry for `Zrotation Xrotation Yrotation`.
    let expected = mocap_interp::rotation::Axis::Z.rotation(11.0)
        * mocap_interp::rotation::Axis::X.rotation(21.0)
        * mocap_interp::rotation::Axis::Y.rotation(31.0);
    assert!(pose.rotation_matrix(0).abs_diff_eq(expected, 1e-15));
    // The output keeps the layout: the text written back is the input's.
    let written = bvh_text(&skeleton, &motion);
    assert!(
        written.contains("CHANNELS 3 Yrotation Xposition Zrotation"),
        "{written}"
    );
    assert_eq!(parse(&written).unwrap().1, motion);
}

#[test]
fn crlf_tabs_and_frame_time_spacing_read_as_plain_text() {
    let plain = parse(TWO_JOINTS).unwrap().1;
    let crlf = TWO_JOINTS
        .replace('\n', "\r\n")
        .replace("Frame Time: ", "Frame Time:\t  ")
        .replace("Frames: 2", "Frames:2")
        .replace(' ', "\t");
    assert_eq!(parse(&crlf).unwrap().1, plain);
}

/// Reading `text` as `walk.bvh` fails at `line`, the message naming the file
/// and line first and saying `words`.
fn assert_error_at(what: &str, text: &str, line: usize, words: &str) {
    let error = parse_bvh(Path::new("walk.bvh"), text, LengthUnit::Cm.units()).expect_err(what);
    let message = error.to_string();
    assert_eq!(error.line(), Some(line), "{what}: {message}");
    assert!(
        message.starts_with(&format!("walk.bvh:{line}: ")),
        "{what}: {message}"
    );
    assert!(message.contains(words), "{what}: {message}");
}

#[test]
fn each_malformed_file_is_an_error_naming_its_line() {
    // (what, the text in TWO_JOINTS, what it becomes, line, words)
    let edits: [(&str, &str, &str, usize, &str); 9] = [
        ("unbalanced }", "\t}\n}\n", "\t}\n}\n}\n", 16, "unbalanced"),
        ("missing }", "\t}\n}\n", "\t}\n", 15, "unbalanced"),
        (
            "unknown channel",
            "Yrotation Xposition",
            "Yrotation Wposition",
            9,
            "unknown channel 'Wposition'",
        ),
        (
            "few values",
            "4 5 6 11 21 31 41 6 51",
            "4 5 6 11 21 31 41 6",
            20,
            "8 values, expected 9",
        ),
        (
            "many values",
            "4 5 6 11 21 31 41 6 51",
            "4 5 6 11 21 31 41 6 51 7",
            20,
            "10 values, expected 9",
        ),
        ("few frames", "Frames: 2", "Frames: 3", 17, "Frames says 3"),
        (
            "many frames",
            "Frames: 2",
            "Frames: 1",
            20,
            "more frame lines",
        ),
        ("non-finite", "4 5 6 11", "4 5 nan 11", 20, "finite"),
        (
            "duplicate",
            "mixamorig:Spine",
            "Hips",
            6,
            "a second joint named 'Hips'",
        ),
    ];
    for (what, from, to, line, words) in edits {
        assert_eq!(
            TWO_JOINTS.matches(from).count(),
            1,
            "{what}: one place to edit"
        );
        assert_error_at(what, &TWO_JOINTS.replacen(from, to, 1), line, words);
    }
    let no_joint = "HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 0.01\n";
    assert_error_at("no joint", no_joint, 2, "no joint");
}

#[test]
fn every_truncation_and_stray_byte_is_an_error_not_a_panic() {
    let lines: Vec<&str> = TWO_JOINTS.lines().collect();
    for cut in 0..lines.len() {
        let text = lines[..cut].join("\n");
        let error = parse(&text).expect_err(&format!("cut after {cut} lines"));
        assert!(error.starts_with("walk.bvh"), "{error}");
    }
    for (at, _) in TWO_JOINTS.char_indices() {
        for stray in ["{", "}", "x", "\n", "-"] {
            let mut text = TWO_JOINTS.to_string();
            text.insert_str(at, stray);
            // Either reads or says where it stopped; never panics.
            if let Err(error) = parse(&text) {
                assert!(error.starts_with("walk.bvh"), "{error}");
            }
        }
    }
}

#[test]
fn gzip_is_found_by_its_bytes_whatever_the_name() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    encoder.write_all(TWO_JOINTS.as_bytes()).unwrap();
    let bytes = encoder.finish().unwrap();
    for name in ["walk.bvh.gz", "walk.bvh"] {
        let path = dir.path().join(name);
        std::fs::write(&path, &bytes).unwrap();
        let info = run_ok(&["info", path.to_str().unwrap()]);
        assert!(info.contains("2 joints, 1 End Sites"), "{info}");
    }
}

// ---------------------------------------------------------------------------
// Commands.

fn run_ok(args: &[&str]) -> String {
    let output = mocap_interp(args);
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).unwrap()
}

#[test]
fn interpolate_on_bvh_keeps_the_input_layout_and_its_keyframes_verbatim() {
    let dir = tempfile::tempdir().unwrap();
    let source = clip_bvh(2, 120, dir.path());
    let input = std::fs::read_to_string(&source).unwrap();
    for scheme in Scheme::ALL {
        let out = dir.path().join(format!("{scheme}.bvh"));
        run_ok(&[
            "interpolate",
            source.to_str().unwrap(),
            "-m",
            scheme.name(),
            "-n",
            "9",
            "-o",
            out.to_str().unwrap(),
        ]);
        let output = std::fs::read_to_string(&out).unwrap();
        let (head_in, frames_in) = input.split_once("Frame Time").unwrap();
        let (head_out, frames_out) = output.split_once("Frame Time").unwrap();
        assert_eq!(head_in, head_out, "{scheme}: the hierarchy is the input's");
        let lines_in: Vec<&str> = frames_in.lines().skip(1).collect();
        let lines_out: Vec<&str> = frames_out.lines().skip(1).collect();
        assert_eq!(lines_in.len(), lines_out.len());
        for frame in (0..120).step_by(10) {
            assert_eq!(
                lines_in[frame], lines_out[frame],
                "{scheme}: keyframe {frame}"
            );
        }
        let json = run_ok(&[
            "compare",
            source.to_str().unwrap(),
            out.to_str().unwrap(),
            "-n",
            "9",
            "--json",
        ]);
        let figures: Value = serde_json::from_str(&json).unwrap();
        assert!(
            figures["joint_position_cm"]["rms"].as_f64().unwrap() > 0.0,
            "{json}"
        );
        assert_eq!(figures["keys"], 12, "{json}");
    }
}

#[test]
fn a_skeleton_in_another_unit_gets_one_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let source = clip_bvh(3, 5, dir.path());
    let out = dir.path().join("copy.bvh");
    let output = mocap_interp(&[
        "convert",
        source.to_str().unwrap(),
        out.to_str().unwrap(),
        "--unit",
        "in",
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let notes: Vec<&str> = stderr
        .lines()
        .filter(|line| line.starts_with("note:"))
        .collect();
    assert_eq!(notes.len(), 1, "{stderr}");
    assert!(
        notes[0].contains("likely in centimetres") && notes[0].contains("--unit cm"),
        "{stderr}"
    );
    let output = mocap_interp(&["convert", source.to_str().unwrap(), out.to_str().unwrap()]);
    assert!(
        output.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

// ---------------------------------------------------------------------------
// glTF: the Khronos validator and three.js.

fn gltf_tool(args: &[&str]) -> Option<String> {
    let script = repository("tools/gltf-check/check.mjs");
    let modules = repository("tools/gltf-check/node_modules/three");
    if !modules.exists() {
        ci_requires(
            "tools/gltf-check/node_modules",
            "the glTF checks need three and gltf-validator",
        );
        return None;
    }
    let mut all = vec![script.to_str().unwrap()];
    all.extend_from_slice(args);
    run_tool("node", &all, None)
}

/// Validates `file` and plays it in three.js against `expected` (every
/// node at every frame, cm).
fn check_gltf(file: &Path, expected: &[Vec<[f64; 3]>], frame_time: f64) -> Option<()> {
    let report: Value =
        serde_json::from_str(&gltf_tool(&["validate", file.to_str().unwrap()])?).unwrap();
    assert_eq!(report["errors"], 0, "{}: {report}", file.display());
    let frames = expected.len().to_string();
    let time = format!("{frame_time:.17}");
    let played: Value = serde_json::from_str(&gltf_tool(&[
        "play",
        file.to_str().unwrap(),
        &frames,
        &time,
    ])?)
    .unwrap();
    let mut worst = 0.0f64;
    for (frame, nodes) in played["frames"].as_array().unwrap().iter().enumerate() {
        let nodes = nodes.as_array().unwrap();
        assert_eq!(nodes.len(), expected[frame].len());
        for (node, value) in nodes.iter().enumerate() {
            let p = numbers(value);
            worst = worst.max(distance(expected[frame][node], [p[0], p[1], p[2]]));
        }
    }
    assert!(
        worst <= GLTF_PLAYER_CM,
        "{}: three.js {worst} cm from our kinematics",
        file.display()
    );
    Some(())
}

fn expected_nodes(skeleton: &Skeleton, motion: &Motion) -> Vec<Vec<[f64; 3]>> {
    (0..motion.frame_count())
        .map(|frame| {
            node_positions_cm(skeleton, motion, frame)
                .iter()
                .map(|p| p.to_array())
                .collect()
        })
        .collect()
}

#[test]
fn gltf_of_asf_amc_and_bvh_plays_in_three_js_as_our_kinematics_say() {
    let dir = tempfile::tempdir().unwrap();
    let (skeleton, motion) = read_cmu(0);
    let (asf, amc, _) = CMU_MOTIONS[0];
    let out = dir.path().join("dance.glb");
    run_ok(&[
        "convert",
        data_file(asf).to_str().unwrap(),
        data_file(amc).to_str().unwrap(),
        out.to_str().unwrap(),
    ]);
    if check_gltf(&out, &expected_nodes(&skeleton, &motion), 1.0 / 120.0).is_none() {
        return;
    }
    let Some(files) = clip_variants(dir.path(), 1, 80) else {
        return;
    };
    for stem in ["mixed-orders", "positions-everywhere"] {
        let file = files
            .iter()
            .find(|f| f.file_stem().unwrap() == stem)
            .unwrap();
        let (skeleton, motion) = read_bvh(file, LengthUnit::Cm.units()).unwrap();
        let out = dir.path().join(format!("{stem}.gltf"));
        run_ok(&["convert", file.to_str().unwrap(), out.to_str().unwrap()]);
        if check_gltf(
            &out,
            &expected_nodes(&skeleton, &motion),
            skeleton.frame_time,
        )
        .is_none()
        {
            return;
        }
    }
}

#[test]
fn a_slerp_schedule_as_keyframes_only_plays_back_as_our_slerp() {
    let dir = tempfile::tempdir().unwrap();
    let source = clip_bvh(1, 150, dir.path());
    let out = dir.path().join("slerp.glb");
    run_ok(&[
        "interpolate",
        source.to_str().unwrap(),
        "-m",
        "slerp",
        "-n",
        "12",
        "-o",
        out.to_str().unwrap(),
    ]);
    let (skeleton, motion) = read_bvh(&source, LengthUnit::Cm.units()).unwrap();
    let keys = Keyframes::uniform(motion.frame_count(), 12).unwrap();
    let result = interpolate(&motion, &keys, Scheme::Slerp);
    // The file holds the keys (and the copied frames after the last) only.
    let bytes = std::fs::read(&out).unwrap();
    let json_length = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let document: Value = serde_json::from_slice(&bytes[20..20 + json_length]).unwrap();
    let times = document["accessors"][0]["count"].as_u64().unwrap() as usize;
    assert_eq!(times, keys.len() + (149 - keys.frames().last().unwrap()));
    check_gltf(
        &out,
        &expected_nodes(&skeleton, &result),
        skeleton.frame_time,
    );
}

#[test]
fn the_format_is_found_from_the_path_or_the_export_name() {
    use mocap_interp::formats::{DofLayout, GltfContainer, MotionFormat};
    let layout = DofLayout::ThreeDof;
    for (path, format) in [
        ("out.bvh", MotionFormat::Bvh),
        ("OUT.BVH.GZ", MotionFormat::Bvh),
        ("out.glb", MotionFormat::Gltf(GltfContainer::Binary)),
        ("out.gltf", MotionFormat::Gltf(GltfContainer::Json)),
        ("out.amc", MotionFormat::Amc(layout)),
        ("out.amc.gz", MotionFormat::Amc(layout)),
    ] {
        assert_eq!(
            MotionFormat::of_path(Path::new(path), layout),
            format,
            "{path}"
        );
        assert_eq!(MotionFormat::of_name(format.name(), layout), Some(format));
    }
    assert_eq!(MotionFormat::of_name("fbx", layout), None);
}

#[test]
fn amc_output_of_a_bvh_motion_is_refused_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let source = clip_bvh(3, 5, dir.path());
    let out = dir.path().join("out.amc");
    let output = mocap_interp(&["convert", source.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("AMC holds motions of ASF skeletons only"),
        "{stderr}"
    );
    assert!(!out.exists());
}

// ---------------------------------------------------------------------------
// The spec: `[[motion]] file = "….bvh"`, `unit`.

fn spec_result(data: &Path, text: &str) -> Result<mocap_interp::spec::Spec, String> {
    mocap_interp::spec::Spec::parse(Path::new("spec.toml"), text, Some(data))
        .map_err(|error| error.to_string())
}

#[test]
fn a_bvh_file_is_a_spec_motion_and_its_graphs_name_its_channels() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = clip_bvh(3, 141, dir.path());
    let name = bvh.file_name().unwrap().to_str().unwrap();
    let motion = format!("[[motion]]\nname = \"run\"\nfile = \"{name}\"\nunit = \"cm\"\n");
    let graph = |joint: &str, axis: &str| {
        format!(
            "{motion}[[graph]]\nname = \"g\"\nmotion = \"run\"\njoint = \"{joint}\"\naxis = \"{axis}\"\nframes = [0, 100]\nn = 9\nschemes = [\"slerp\"]\n"
        )
    };
    let spec = spec_result(dir.path(), &graph("lfemur", "x")).unwrap();
    assert!(spec.motions[0].skeleton.is_bvh());
    assert_eq!(spec.motions[0].motion.frame_count(), 141);
    // The BVH root has rotation channels about every axis, and a joint
    // without a channel about an axis is refused by name.
    assert!(spec_result(dir.path(), &graph("root", "z")).is_ok());
    let (skeleton, _) = read_bvh(&bvh, LengthUnit::Cm.units()).unwrap();
    assert!(
        skeleton
            .bone_names()
            .all(|joint| spec_result(dir.path(), &graph(joint, "y")).is_ok())
    );

    let cases = [
        (
            motion.replace("unit = \"cm\"", "unit = \"ft\""),
            "spec.toml:4:8: unit = \"ft\": expected \"m\", \"cm\", \"mm\" or \"in\"",
        ),
        (
            motion.replace("unit = \"cm\"\n", "skeleton = \"09-run.asf.gz\"\n"),
            "spec.toml:3:8: give either file (a BVH file, skeleton and motion in one) or skeleton and motion",
        ),
        (
            "[[motion]]\nname = \"run\"\nskeleton = \"a.asf\"\nmotion = \"a.amc\"\nunit = \"in\"\n"
                .to_string(),
            "spec.toml:5:8: unit is for a BVH file",
        ),
        (
            "[[motion]]\nname = \"run\"\n".to_string(),
            "spec.toml:2:8: motion 'run' needs file = \"….bvh\", or skeleton = \"….asf\" and motion = \"….amc\"",
        ),
        (
            format!("{motion}[[video]]\nname = \"v\"\nmotion = \"run\"\namc = true\n"),
            "an AMC export needs an ASF/AMC motion, and motion 'run' is a BVH file",
        ),
        (
            format!(
                "{motion}[[video]]\nname = \"v\"\nmotion = \"run\"\nexports = [\"glb\", \"amc\"]\n"
            ),
            "spec.toml:8:19: an AMC export needs an ASF/AMC motion, and motion 'run' is a BVH file",
        ),
        (
            format!("{motion}[[video]]\nname = \"v\"\nmotion = \"run\"\nexports = [\"fbx\"]\n"),
            "spec.toml:8:12: unknown export \"fbx\": expected \"bvh\", \"amc\", \"glb\", \"gltf\"",
        ),
        (
            format!(
                "{motion}[[video]]\nname = \"v\"\nmotion = \"run\"\nexports = [\"bvh\", \"bvh\"]\n"
            ),
            "spec.toml:8:19: \"bvh\" is listed twice",
        ),
        (
            format!(
                "{motion}[[video]]\nname = \"v\"\nmotion = \"run\"\nexports = [\"bvh\"]\nbvh = true\n"
            ),
            "spec.toml:8:11: exports = [...] replaces bvh = … and amc = …",
        ),
    ];
    for (text, expected) in cases {
        let error = spec_result(dir.path(), &text)
            .map(|_| "(no error)".to_string())
            .unwrap_or_else(|e| e);
        assert!(
            error.starts_with(expected) || error.contains(expected),
            "{text}\n→ {error}\nexpected {expected}"
        );
    }
}

/// Rows of a rendered frame above its caption (whose text is coloured too).
const FRAME_ROWS_ABOVE_CAPTION: u32 = 480 - 64;

/// The bounding box (left, top, right, bottom) of a frame PNG's red (input
/// skeleton) pixels above the caption, if there are any.
fn red_box(png: &Path) -> Option<[u32; 4]> {
    let image = image::open(png).unwrap().to_rgb8();
    let red = |p: &image::Rgb<u8>| {
        let [r, g, b] = p.0.map(i32::from);
        r > g + 60 && r > b + 60
    };
    let mut found: Option<[u32; 4]> = None;
    for (x, y, pixel) in image.enumerate_pixels() {
        if y < FRAME_ROWS_ABOVE_CAPTION && red(pixel) {
            let b = found.get_or_insert([x, y, x, y]);
            *b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
        }
    }
    found
}

#[test]
fn a_bvh_skeleton_of_any_size_stands_whole_in_its_fitted_camera() {
    use mocap_interp::camera::CameraMode;
    use mocap_interp::render::Renderer;
    use mocap_interp::video::{VideoRequest, make_video};
    let dir = tempfile::tempdir().unwrap();
    let bvh = clip_bvh(0, 120, dir.path());
    let mut renderer = match Renderer::new(640, 480) {
        Ok(renderer) => renderer,
        Err(error) => return ci_requires("a graphics adapter", error),
    };
    // The same file read in three units: a person 1.6 m, 16 m and 16 cm tall.
    for unit in [LengthUnit::Cm, LengthUnit::M, LengthUnit::Mm] {
        let (skeleton, motion) = read_bvh(&bvh, unit.units()).unwrap();
        let folder = dir.path().join(format!("video-{unit:?}"));
        let request = VideoRequest {
            folder: folder.clone(),
            skeleton: &skeleton,
            input: &motion,
            input_label: "clip0.bvh",
            overlay: None,
            frames: vec![0, 60, 119],
            motion_fps: 120.0,
            write_mp4: false,
            camera: CameraMode::Course,
            crop: None,
        };
        make_video(&mut renderer, &request, &indicatif::ProgressBar::hidden()).unwrap();
        for frame in [0, 60, 119] {
            let png = folder.join(format!("frame-{frame:05}.png"));
            let [left, top, right, bottom] =
                red_box(&png).unwrap_or_else(|| panic!("{unit:?}: no skeleton in {png:?}"));
            let height = bottom - top;
            assert!(
                left > 0 && top > 0 && right < 639 && bottom < FRAME_ROWS_ABOVE_CAPTION - 1,
                "{unit:?} frame {frame}: the skeleton leaves the picture ({left}, {top})–({right}, {bottom})"
            );
            assert!(
                height > 480 / 6,
                "{unit:?} frame {frame}: the skeleton is {height} px tall, too small to see"
            );
        }
    }
}
