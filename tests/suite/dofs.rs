//! Bones kept to their own ASF dofs (`interpolate --dofs asf`): the nearest
//! rotation a bone's dofs express, checked against a brute-force search;
//! continuity; and the files read by an independent reader that follows the
//! ASF dofs (`tests/reference/asf_fk.py`, written by someone who has not read
//! this crate), which must put the joints where this crate's own reading does.

use std::collections::HashMap;
use std::path::Path;
use std::process::Output;

use crate::util::*;
use glam::{DQuat, DVec3};
use mocap_interp::analysis::measure;
use mocap_interp::dofs::{nearest_in_dofs, restrict_to_asf_dofs};
use mocap_interp::formats::{DofLayout, read_amc, write_amc_file_with};
use mocap_interp::rotation::{euler_to_quat, rotation_angle_between};
use mocap_interp::{Dof, Keyframes, Kinematics, Motion, Scheme, Skeleton, interpolate};

/// The dof sets a bone can have short of three, in ASF orders both ways.
const DOF_SETS: [&[Dof]; 8] = [
    &[Dof::Rx],
    &[Dof::Ry],
    &[Dof::Rz],
    &[Dof::Rx, Dof::Ry],
    &[Dof::Rx, Dof::Rz],
    &[Dof::Ry, Dof::Rz],
    &[Dof::Rz, Dof::Rx],
    &[Dof::Rz, Dof::Ry],
];

/// A small deterministic generator (xorshift64*) for random rotations.
struct Random(u64);

impl Random {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A rotation uniform on SO(3) (Shoemake's subgroup algorithm).
    fn rotation(&mut self) -> DQuat {
        let (u1, u2, u3) = (self.unit(), self.unit(), self.unit());
        let tau = std::f64::consts::TAU;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        DQuat::from_xyzw(
            a * (tau * u2).sin(),
            a * (tau * u2).cos(),
            b * (tau * u3).sin(),
            b * (tau * u3).cos(),
        )
    }
}

/// The triple with `angles` on the dofs' axes (in dof order) and 0 elsewhere.
fn triple(dofs: &[Dof], angles: &[f64]) -> DVec3 {
    let mut triple = DVec3::ZERO;
    for (dof, angle) in dofs.iter().zip(angles) {
        triple[dof.axis_index()] = *angle;
    }
    triple
}

fn distance(target: DQuat, euler: DVec3) -> f64 {
    rotation_angle_between(target, euler_to_quat(euler))
}

/// The smallest distance to `target` over a grid of `step` degrees on each
/// dof, centred on `centre` and `span` degrees wide, with its angles.
fn grid_search(
    target: DQuat,
    dofs: &[Dof],
    centre: &[f64],
    span: f64,
    step: f64,
) -> (f64, Vec<f64>) {
    let steps = (span / step).round() as i64;
    let offsets = move || (-steps / 2..=steps / 2).map(move |i| i as f64 * step);
    let mut best = (f64::INFINITY, centre.to_vec());
    let mut consider = |angles: Vec<f64>| {
        let d = distance(target, triple(dofs, &angles));
        if d < best.0 {
            best = (d, angles);
        }
    };
    match centre {
        [a] => offsets().for_each(|x| consider(vec![a + x])),
        [a, b] => {
            for x in offsets() {
                offsets().for_each(|y| consider(vec![a + x, b + y]));
            }
        }
        _ => unreachable!("one or two dofs"),
    }
    best
}

#[test]
fn the_nearest_rotation_in_one_or_two_dofs_beats_a_brute_force_search() {
    let mut random = Random(0x9E37_79B9_7F4A_7C15);
    // The coarse grid's points lie within step/2 of the optimum on each axis,
    // and a rotation moves by at most the angle change on each axis: the
    // fine search around the best coarse point must come within this of ours.
    const FINE_STEP: f64 = 0.02;
    for dofs in DOF_SETS {
        for _ in 0..30 {
            let target = random.rotation();
            let ours = nearest_in_dofs(target, dofs, DVec3::ZERO);
            for axis in 0..3 {
                if !dofs.iter().any(|dof| dof.axis_index() == axis) {
                    assert_eq!(ours[axis], 0.0, "{dofs:?}: axis {axis} has no dof");
                }
            }
            let ours_distance = distance(target, ours);
            let zeros = vec![0.0; dofs.len()];
            let (coarse, at) = grid_search(target, dofs, &zeros, 360.0, 2.0);
            let (fine, _) = grid_search(target, dofs, &at, 4.0, FINE_STEP);
            assert!(
                ours_distance <= coarse.min(fine) + 1e-9,
                "{dofs:?} {target:?}: ours {ours_distance}°, the search found {}°",
                coarse.min(fine)
            );
            assert!(
                fine - ours_distance < 2.0 * FINE_STEP,
                "{dofs:?} {target:?}: ours {ours_distance}°, the fine search only {fine}°"
            );
        }
    }
}

#[test]
fn a_rotation_the_dofs_express_comes_back_and_angles_follow_the_reference() {
    let mut random = Random(7);
    for dofs in DOF_SETS {
        for _ in 0..50 {
            let angles: Vec<f64> = dofs.iter().map(|_| 720.0 * random.unit() - 360.0).collect();
            let exact = triple(dofs, &angles);
            // Referred to the angles themselves, the same angles come back.
            let back = nearest_in_dofs(euler_to_quat(exact), dofs, exact);
            assert!(
                (back - exact).abs().max_element() < 1e-9,
                "{dofs:?}: {exact} came back as {back}"
            );
        }
    }
    // A half-turn about y is 180° from every rotation about x: the
    // reference's angle is kept.
    let half_turn = DQuat::from_rotation_y(std::f64::consts::PI);
    let kept = nearest_in_dofs(half_turn, &[Dof::Rx], DVec3::new(30.0, 0.0, 0.0));
    assert_eq!(kept, DVec3::new(30.0, 0.0, 0.0));
}

/// The tiny skeleton's hand has `dof rx rz`; its rx turns twice round while
/// a small ry (which the hand cannot express) wobbles.
fn spinning_hand() -> (Skeleton, Motion) {
    let skeleton = tiny_skeleton();
    let frames = 73;
    let mut motion = Motion::zeros(skeleton.bone_count(), frames);
    for frame in 0..frames {
        let rx = 10.0 * frame as f64;
        let ry = 3.0 * (frame as f64 / 5.0).sin();
        motion.set_rotation(frame, HAND, DVec3::new(rx, ry, 0.0));
        motion.set_rotation(frame, ARM, DVec3::new(rx, ry, 1.0));
    }
    (skeleton, motion)
}

#[test]
fn restricted_angles_stay_continuous_through_whole_turns() {
    let (skeleton, motion) = spinning_hand();
    let restricted = restrict_to_asf_dofs(&skeleton, &motion);
    for frame in 0..motion.frame_count() {
        let (kept, original) = (
            restricted.pose(frame).rotation(HAND),
            motion.pose(frame).rotation(HAND),
        );
        assert_eq!(kept.y, 0.0, "the hand has no ry");
        // rx follows the ramp to 720° (no wrap into (−180°, 180°]); the
        // wobble of at most 3° in ry costs little in rx and rz.
        assert!(
            (kept.x - original.x).abs() < 1.0 && kept.z.abs() < 1.0,
            "frame {frame}: {original} kept as {kept}"
        );
        // The arm has all three dofs: copied as it is.
        assert_eq!(
            restricted.pose(frame).rotation(ARM),
            motion.pose(frame).rotation(ARM)
        );
    }
}

/// The dance interpolated with Bezier SLERP at N = 20, the case.
fn dance_bezier_slerp() -> (Skeleton, Motion, Motion) {
    let (skeleton, input) = read_cmu(0);
    let keys = Keyframes::uniform(input.frame_count(), 20).unwrap();
    let result = interpolate(&input, &keys, Scheme::BezierSlerp);
    (skeleton, input, result)
}

#[test]
fn restricting_zeroes_only_the_axes_a_bone_lacks() {
    let (skeleton, input, result) = dance_bezier_slerp();
    // The input holds only the ASF dofs already: nothing changes.
    assert_eq!(restrict_to_asf_dofs(&skeleton, &input), input);
    let restricted = restrict_to_asf_dofs(&skeleton, &result);
    let mut changed = 0;
    for frame in 0..result.frame_count() {
        let (before, after) = (result.pose(frame), restricted.pose(frame));
        assert_eq!(before.root_translation(), after.root_translation());
        for (index, bone) in skeleton.bones().iter().enumerate() {
            let (was, kept) = (before.rotation(index), after.rotation(index));
            if index == 0 || bone.dofs.len() == 3 {
                assert_eq!(was, kept, "{} is copied", bone.name);
                continue;
            }
            for dof in Dof::ALL {
                if !bone.dofs.contains(&dof) {
                    assert_eq!(kept[dof.axis_index()], 0.0, "{} {dof:?}", bone.name);
                }
            }
            changed += usize::from(was != kept);
        }
    }
    assert!(changed > 0, "the quaternion result uses axes bones lack");
}

/// Joint positions (cm) by frame and joint name, from the reference reader.
fn reference_joints_by_name(asf: &Path, amc: &Path) -> HashMap<(usize, String), DVec3> {
    reference_joints(asf, amc)
        .into_iter()
        .map(|joint| ((joint.frame, joint.bone), DVec3::from_array(joint.position)))
        .collect()
}

/// The largest distance (cm) between the reference reader's joints for
/// `amc` and this crate's reading of the same file (`read_amc` + kinematics).
fn largest_disagreement(skeleton: &Skeleton, asf: &Path, amc: &Path) -> f64 {
    let reference = reference_joints_by_name(asf, amc);
    let ours = read_amc(amc, skeleton).unwrap();
    let kinematics = Kinematics::new(skeleton);
    let centimetres = skeleton.units.centimetres_per_unit();
    assert_eq!(reference.len(), ours.frame_count() * skeleton.bone_count());
    let mut largest = 0.0f64;
    for (frame, pose) in ours.poses().enumerate() {
        for (bone, point) in kinematics.joint_positions(pose).into_iter().enumerate() {
            let name = &skeleton.bone(bone).name;
            let theirs = reference[&(frame, name.clone())];
            largest = largest.max((point * centimetres - theirs).length());
        }
    }
    largest
}

/// The reference prints 9 decimals of a centimetre; the two readings agree
/// to rounding, far inside the 1e-4 cm asked for.
const SAME_JOINTS_CM: f64 = 1e-4;

/// `interpolate` of the dance (Bezier SLERP, N = 20) with `--dofs dofs` into
/// `out`, required to succeed.
fn interpolate_dance(dofs: &str, out: &Path) -> Output {
    let (asf, amc) = cmu_files(0);
    let rest = ["--method", "bezier-slerp", "-n", "20", "--dofs", dofs];
    TestCommand::on_motion("interpolate", &asf, &amc, &rest)
        .arg("-o")
        .arg(out)
        .succeeds()
}

#[test]
fn asf_dofs_output_reads_the_same_in_a_reader_that_follows_the_asf_dofs() {
    let (skeleton, _, result) = dance_bezier_slerp();
    let dir = tempfile::tempdir().unwrap();
    let (course, standard) = (dir.path().join("3dof.amc"), dir.path().join("asf.amc"));
    let (asf, _) = cmu_files(0);
    let mut cost_line = String::new();
    for (path, dofs) in [(&course, "3"), (&standard, "asf")] {
        let output = interpolate_dance(dofs, path);
        let stdout = String::from_utf8(output.stdout).unwrap();
        let cost = stdout.lines().find(|line| line.starts_with("--dofs asf:"));
        assert_eq!(cost.is_some(), dofs == "asf", "{stdout}");
        cost_line = cost.unwrap_or(&cost_line).to_string();
    }
    // (a) The standard file reads the same in both readers.
    let standard_gap = largest_disagreement(&skeleton, &asf, &standard);
    assert!(
        standard_gap < SAME_JOINTS_CM,
        "--dofs asf: {standard_gap} cm apart"
    );
    // (b) The 3-dof file does not: the ASF reader drops the values on axes a
    // bone lacks (the issue: up to about 1.5 cm).
    let course_gap = largest_disagreement(&skeleton, &asf, &course);
    assert!(
        course_gap > 0.5,
        "the 3-dof file read by the ASF reader: {course_gap} cm"
    );
    // (c) The cost printed is the distance from the 3-dof result to what the
    // standard file holds, and no more than dropping the values costs.
    let written = read_amc(&standard, &skeleton).unwrap();
    assert_eq!(written, restrict_to_asf_dofs(&skeleton, &result));
    let cost = measure(&skeleton, &result, &written, 0..result.frame_count()).unwrap();
    let printed = format!(
        "{:.4} cm RMS, {:.3} cm at most (frame {}, {})",
        cost.joint_position_cm.rms,
        cost.joint_position_cm.max,
        cost.joint_position_cm.max_frame,
        cost.joint_position_cm.max_bone.as_deref().unwrap()
    );
    assert!(cost_line.ends_with(&printed), "{cost_line} vs {printed}");
    assert!(
        cost.joint_position_cm.max > 0.0
            && cost.joint_position_cm.max <= course_gap + SAME_JOINTS_CM,
        "keeping to the dofs costs {} cm at most; dropping the values {course_gap} cm",
        cost.joint_position_cm.max
    );
    println!(
        "dance N = 20 bezier-slerp: ASF reading of the 3-dof file moves joints by up to {course_gap:.3} cm; --dofs asf costs {printed}; the two readers of the standard file agree to {standard_gap:.2e} cm"
    );
}

#[test]
fn compare_reads_asf_dofs_files_and_reports_their_cost() {
    let (skeleton, spinning) = spinning_hand();
    let restricted = restrict_to_asf_dofs(&skeleton, &spinning);
    let dir = tempfile::tempdir().unwrap();
    let asf = dir.path().join("tiny.asf");
    let (course, standard) = (dir.path().join("3dof.amc"), dir.path().join("asf.amc"));
    std::fs::write(&asf, TINY_ASF).unwrap();
    write_amc_file_with(&course, &skeleton, &spinning, DofLayout::ThreeDof).unwrap();
    write_amc_file_with(&standard, &skeleton, &restricted, DofLayout::Asf).unwrap();
    let text = std::fs::read_to_string(&standard).unwrap();
    assert!(!text.contains(":FORCE-ALL-JOINTS-BE-3DOF"));
    assert!(
        text.lines()
            .any(|line| line.starts_with("hand ") && line.split(' ').count() == 3)
    );
    let output = mocap_interp(&[
        "compare",
        asf.to_str().unwrap(),
        course.to_str().unwrap(),
        standard.to_str().unwrap(),
        "--json",
    ]);
    assert!(output.status.success(), "{output:?}");
    let figures: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let cost = measure(&skeleton, &spinning, &restricted, 0..spinning.frame_count()).unwrap();
    assert_eq!(figures["frames"], 73);
    let printed = figures["joint_position_cm"]["max"].as_f64().unwrap();
    assert!(
        printed > 0.0,
        "the wobble the hand cannot express costs something"
    );
    assert_eq!(printed, cost.joint_position_cm.max);
}

/// `report` of this spec's videos and report, over the shipped data.
fn report_with(spec_text: &str) -> ReportRun {
    ReportRun::new(spec_text)
        .only("videos,report")
        .preview_stride(20)
}

const DANCE_SPEC: &str = "[[motion]]\nname = \"dance\"\nskeleton = \"131-dance.asf.gz\"\nmotion = \"131_04-dance.amc.gz\"\n\n[[video]]\nname = \"v\"\nmotion = \"dance\"\nscheme = \"bezier-slerp\"\nn = 20\nframes = [0, 100]\n";

#[test]
fn a_video_with_amc_and_asf_dofs_writes_standard_amc_and_reports_its_cost() {
    let run = report_with(&format!(
        "{DANCE_SPEC}exports = [\"amc\"]\ndofs = \"asf\"\n"
    ));
    run.run();
    let dir = run.dir();
    // The same file `interpolate --dofs asf` writes.
    let expected = dir.path().join("expected.amc");
    interpolate_dance("asf", &expected);
    let written = run.read("videos/v.amc");
    assert_eq!(written, std::fs::read_to_string(&expected).unwrap());
    assert!(!written.contains(":FORCE-ALL-JOINTS-BE-3DOF"));
    // The cost, in summary.json and on the page, is measured against the
    // 3-dof result: the same figure the library gives.
    let (skeleton, input) = read_cmu(0);
    let keys = Keyframes::uniform(input.frame_count(), 20).unwrap();
    let three = interpolate(&input, &keys, Scheme::BezierSlerp);
    let restricted = restrict_to_asf_dofs(&skeleton, &three);
    let cost = measure(&skeleton, &three, &restricted, 0..three.frame_count()).unwrap();
    let summary = run.summary();
    let amc = &summary["videos"][0]["amc"];
    assert_eq!(amc["dofs"], "asf");
    assert_eq!(amc["path"], "videos/v.amc");
    let rms = amc["asf_dof_cost_cm"]["rms"].as_f64().unwrap();
    assert!((rms - cost.joint_position_cm.rms).abs() < 1e-9, "{rms}");
    let html = run.read("report.html");
    assert!(html.contains(&format!("{:.3} cm RMS", cost.joint_position_cm.rms)));
}

#[test]
fn a_video_dofs_setting_needs_amc_and_a_known_layout() {
    for (extra, message) in [
        (
            "dofs = \"asf\"\n",
            "spec.toml:12:8: dofs is only used with an AMC export (it chooses the AMC's channels)",
        ),
        (
            "exports = [\"amc\"]\ndofs = \"6\"\n",
            "spec.toml:13:8: dofs = \"6\": expected \"3\" (the course's 3-dof AMC) or \"asf\" (each bone's own ASF dofs)",
        ),
    ] {
        let run = report_with(&format!("{DANCE_SPEC}{extra}"));
        let stderr = run.fails();
        assert!(stderr.contains(message), "{stderr}");
        assert!(!run.out().join("videos").exists(), "nothing written");
    }
}
