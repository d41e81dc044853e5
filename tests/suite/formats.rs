//! ASF and AMC: parsing what the CMU files use, writing the course layout,
//! round trips, and every error message.

use std::path::Path;

use crate::util::*;
use glam::DVec3;
use mocap_interp::formats::{parse_amc, parse_asf, read_amc, read_asf, write_amc, write_amc_file};
use mocap_interp::skeleton::Dof;

#[test]
fn tiny_skeleton_parses_with_its_hierarchy() {
    let skeleton = tiny_skeleton();
    assert_eq!(skeleton.name.as_deref(), Some("TINY"));
    assert_eq!(skeleton.units.length, 0.45);
    assert!((skeleton.units.centimetres_per_unit() - 5.644444444444445).abs() < 1e-12);
    let names: Vec<&str> = skeleton.bone_names().collect();
    assert_eq!(names, ["root", "arm", "hand", "tip"]);
    let hand = skeleton.bone(HAND);
    assert_eq!(hand.dofs, [Dof::Rx, Dof::Rz]);
    assert_eq!(hand.limits, [(-90.0, 90.0), (-90.0, 90.0)]);
    assert_eq!(hand.parent, Some(ARM));
    assert_eq!(hand.axis, DVec3::new(0.0, 0.0, 90.0));
    assert_eq!(hand.forced_3dof_order(), [Dof::Rx, Dof::Rz, Dof::Ry]);
    assert_eq!(skeleton.bone(ROOT).children, [ARM]);
    assert_eq!(skeleton.bone_index("tip"), Some(TIP));
    assert!(!skeleton.bone(TIP).has_dofs());
    assert_eq!(skeleton.dof_count(), 6 + 3 + 2);
}

#[test]
fn the_four_cmu_motions_parse_with_their_frame_counts() {
    for (index, (asf, _, frames)) in CMU_MOTIONS.iter().enumerate() {
        let (skeleton, motion) = read_cmu(index);
        assert_eq!(motion.frame_count(), *frames, "{asf}");
        assert_eq!(skeleton.bone_count(), 31, "{asf}");
        assert_eq!(
            skeleton.bone(skeleton.bone_index("lfemur").unwrap()).dofs,
            [Dof::Rx, Dof::Ry, Dof::Rz]
        );
        // `7.62852e-016` style numbers.
        let lfoot = skeleton.bone(skeleton.bone_index("lfoot").unwrap());
        assert!(lfoot.axis.y.abs() < 1e-14 && lfoot.axis.y != 0.0);
    }
    let (_, dance) = read_cmu(0);
    // First frame of 131_04-dance: root 6.24314 16.836 -28.1378 9.0217 -2.52979 -3.05774
    let first = dance.pose(0);
    assert_eq!(
        first.root_translation(),
        DVec3::new(6.24314, 16.836, -28.1378)
    );
    assert_eq!(first.rotation(0), DVec3::new(9.0217, -2.52979, -3.05774));
}

#[test]
fn each_cmu_motion_round_trips_through_the_writer() {
    for (index, (_, amc, _)) in CMU_MOTIONS.iter().enumerate() {
        let (skeleton, motion) = read_cmu(index);
        let mut written = Vec::new();
        write_amc(&mut written, &skeleton, &motion).unwrap();
        let text = String::from_utf8(written).unwrap();
        let back = parse_amc(Path::new("written.amc"), &text, &skeleton).unwrap();
        assert_eq!(
            back, motion,
            "{amc}: written and read back gives identical motion"
        );
    }
}

#[test]
fn the_writer_uses_the_course_layout() {
    let motion = tiny_motion(&[TinyFrame {
        root: [1.5, -2.0, 3.25, 10.0, 20.0, 30.0],
        arm: [1.0, 2.0, 3.0],
        hand: [-45.5, 7.62852e-16],
    }]);
    let mut written = Vec::new();
    write_amc(&mut written, &tiny_skeleton(), &motion).unwrap();
    assert_eq!(
        String::from_utf8(written).unwrap(),
        ":FULLY-SPECIFIED\n:FORCE-ALL-JOINTS-BE-3DOF\n:DEGREES\n1\n\
         root 1.5 -2 3.25 10 20 30\n\
         arm 1 2 3\n\
         hand -45.5 7.62852e-16 0\n"
    );
}

#[test]
fn shortest_numbers_read_back_exactly() {
    let values = [
        0.1,
        1.0 / 3.0,
        -1234.5678901234567,
        1e-300,
        123456789.12345679,
        -0.0,
    ];
    let frames: Vec<TinyFrame> = values
        .iter()
        .map(|&value| TinyFrame {
            root: [value; 6],
            arm: [value; 3],
            hand: [value; 2],
        })
        .collect();
    let motion = tiny_motion(&frames);
    let mut written = Vec::new();
    write_amc(&mut written, &tiny_skeleton(), &motion).unwrap();
    let back = parse_amc(
        Path::new("x.amc"),
        std::str::from_utf8(&written).unwrap(),
        &tiny_skeleton(),
    )
    .unwrap();
    assert_eq!(back, motion);
}

#[test]
fn forced_3dof_files_read_with_the_appended_order() {
    let text = ":FULLY-SPECIFIED\n:FORCE-ALL-JOINTS-BE-3DOF\n:DEGREES\n1\nroot 0 0 0 0 0 0\narm 1 2 3\nhand 4 5 6\n";
    let motion = parse_amc(Path::new("f.amc"), text, &tiny_skeleton()).unwrap();
    // hand's dofs are rx rz, so its three values are rx rz ry.
    assert_eq!(motion.pose(0).rotation(HAND), DVec3::new(4.0, 6.0, 5.0));
}

#[test]
fn angles_outside_the_principal_range_are_data() {
    let motion = tiny_motion(&[TinyFrame {
        root: [0.0, 0.0, 0.0, 1251.0, -987.0, 360.0],
        ..TinyFrame::default()
    }]);
    assert_eq!(
        motion.pose(0).rotation(ROOT),
        DVec3::new(1251.0, -987.0, 360.0)
    );
}

#[test]
fn written_files_are_atomic_and_complete() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nested/out.amc");
    let motion = tiny_motion(&[TinyFrame::default(); 3]);
    write_amc_file(&path, &tiny_skeleton(), &motion).unwrap();
    let back = read_amc(&path, &tiny_skeleton()).unwrap();
    assert_eq!(back, motion);
    let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap())
        .unwrap()
        .map(|entry| entry.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "no temporary files left: {leftovers:?}");
}

/// The error text for an AMC body under the tiny skeleton.
fn amc_error(body: &str) -> String {
    parse_amc(Path::new("bad.amc"), body, &tiny_skeleton())
        .unwrap_err()
        .to_string()
}

fn asf_error(text: &str) -> String {
    parse_asf(Path::new("bad.asf"), text)
        .unwrap_err()
        .to_string()
}

const GOOD_FRAME: &str = "root 0 0 0 0 0 0\narm 1 2 3\nhand 4 5\n";

#[test]
fn amc_errors_name_the_file_line_and_expectation() {
    let header = ":FULLY-SPECIFIED\n:DEGREES\n";
    let cases: Vec<(String, &str)> = vec![
        (
            format!("{header}1\nroot 0 0 0 0 0 0\narm 1 2\nhand 4 5\n"),
            "bad.amc:5: bone 'arm' needs 3 values, found 2",
        ),
        (
            format!("{header}1\nroot 0 0 0 0 0 0\narm 1 2 3 4\nhand 4 5\n"),
            "bad.amc:5: bone 'arm' needs 3 values, found 4",
        ),
        (
            format!("{header}1\nroot 0 0 0 0 0 0\nelbow 1 2 3\n"),
            "bad.amc:5: unknown bone 'elbow' (the skeleton has: root, arm, hand, tip)",
        ),
        (
            format!("{header}1\nroot 0 0 0 0 0 0\ntip 1\n"),
            "bad.amc:5: bone 'tip' has no dof in the skeleton, so it has no line in a motion",
        ),
        (
            format!("{header}1\nroot 0 0 0 0 0 0\narm 1 x 3\n"),
            "bad.amc:5: value 2 of 'arm' must be a number, found 'x'",
        ),
        (
            format!("{header}1\nroot 0 0 0 0 0 0\narm 1 nan 3\n"),
            "bad.amc:5: value 2 of 'arm' must be a finite number, found 'nan'",
        ),
        (
            format!("{header}1\nroot 0 0 0 0 0 0\narm 1 1e300 3\n"),
            "bad.amc:5: value 2 of 'arm' is 1e300, beyond the supported ±1e9",
        ),
        (
            format!("{header}1\n{GOOD_FRAME}3\n{GOOD_FRAME}"),
            "bad.amc:7: frame numbers must be consecutive: expected 2, found 3",
        ),
        (
            format!("{header}1\n{GOOD_FRAME}2\nroot 0 0 0 0 0 0\narm 1 2 3\n"),
            "bad.amc:9: the file ends inside frame 2 (begun on line 7): no line for 1 of 3 bones: hand",
        ),
        (
            format!("{header}1\nroot 0 0 0 0 0 0\n2\n{GOOD_FRAME}"),
            "bad.amc:5: incomplete frame 1 (begun on line 3): no line for 2 of 3 bones: arm, hand",
        ),
        (
            format!("{header}1\n{GOOD_FRAME}arm 1 2 3\n"),
            "bad.amc:7: bone 'arm' appears twice in frame 1",
        ),
        (
            format!("{header}arm 1 2 3\n"),
            "bad.amc:3: expected a frame number before the first bone line, found 'arm'",
        ),
        (
            format!("{header}1 2\n"),
            "bad.amc:3: a frame number stands alone on its line; found '2' after 1",
        ),
        (
            format!("{header}1.5\n"),
            "bad.amc:3: expected a frame number, found '1.5'",
        ),
        (
            format!("{header}1\n{GOOD_FRAME}:DEGREES\n"),
            "bad.amc:7: header keyword ':DEGREES' after the frames began",
        ),
        (
            ":FULLY-SPECIFIED\n:RADIANS\n1\n".to_string(),
            "bad.amc:2: angles in radians (:RADIANS) are not supported; expected :DEGREES",
        ),
        (
            header.to_string(),
            "bad.amc: no frames (expected a frame number after the header)",
        ),
        (
            String::new(),
            "bad.amc: no frames (expected a frame number after the header)",
        ),
    ];
    for (text, expected) in cases {
        assert_eq!(amc_error(&text), expected, "for input:\n{text}");
    }
}

#[test]
fn a_truncated_cmu_motion_names_the_bone_and_line() {
    let skeleton = read_asf(data_file("131-dance.asf.gz")).unwrap();
    let text = data_text("131_04-dance.amc.gz");
    // Cut the file inside the first lfemur line from line 4400 on, after its second value.
    let lines: Vec<&str> = text.lines().collect();
    let index = (4399..lines.len())
        .find(|&index| lines[index].starts_with("lfemur "))
        .unwrap();
    let cut = lines[index].rsplit_once(' ').unwrap().0;
    let truncated = format!("{}\n{cut}", lines[..index].join("\n"));
    let error = parse_amc(Path::new("131_04-dance.amc.gz"), &truncated, &skeleton).unwrap_err();
    let line = index + 1;
    assert_eq!(
        error.to_string(),
        format!("131_04-dance.amc.gz:{line}: bone 'lfemur' needs 3 values, found 2")
    );
    assert_eq!(error.line(), Some(line));
}

#[test]
fn missing_and_non_text_files_are_errors() {
    let error = read_asf("no/such/skeleton.asf").unwrap_err().to_string();
    assert!(error.starts_with("no/such/skeleton.asf: "), "{error}");
    assert!(error.contains("No such file"), "{error}");
    let dir = tempfile::tempdir().unwrap();
    let binary = dir.path().join("binary.amc");
    std::fs::write(&binary, b":DEGREES\n1\nroot \xff\xfe\n").unwrap();
    let error = read_amc(&binary, &tiny_skeleton()).unwrap_err().to_string();
    assert!(
        error.ends_with("binary.amc:3: the file is not text (invalid UTF-8 byte)"),
        "{error}"
    );
}

fn replace_once(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

#[test]
fn asf_errors_name_the_file_line_and_expectation() {
    let cases = vec![
        (
            replace_once(TINY_ASF, ":units", ":unit"),
            "bad.asf:4: unknown section ':unit' (expected :version, :name, :units, :documentation, :root, :bonedata or :hierarchy)",
        ),
        (
            replace_once(TINY_ASF, "angle deg", "angle rad"),
            "bad.asf:7: angle unit 'rad' is not supported (expected deg)",
        ),
        (
            replace_once(TINY_ASF, "length 0.45", "length -1"),
            "bad.asf:6: units 'length' must be positive, found -1",
        ),
        (
            replace_once(TINY_ASF, "order TX TY TZ RX RY RZ", "order TX TY TZ RX RY"),
            "bad.asf:9: 'order' needs 6 channels, found 5",
        ),
        (
            replace_once(
                TINY_ASF,
                "order TX TY TZ RX RY RZ",
                "order TX TY TZ RX RY RX",
            ),
            "bad.asf:9: root order names 'RX' twice",
        ),
        (
            replace_once(TINY_ASF, "     length 2\n", ""),
            "bad.asf:23: bone 'arm' (begun on line 14) has no 'length'",
        ),
        (
            replace_once(TINY_ASF, "direction 1 0 0", "direction 1 0"),
            "bad.asf:17: 'direction' needs 3 numbers, found 2",
        ),
        (
            replace_once(TINY_ASF, "direction 1 0 0", "direction 1 zero 0"),
            "bad.asf:17: 'direction' value 2 must be a number, found 'zero'",
        ),
        (
            replace_once(TINY_ASF, "axis 0 0 0 XYZ", "axis 0 0 0 XYX"),
            "bad.asf:19: expected an axis order such as XYZ (each of X, Y, Z once), found 'XYX'",
        ),
        (
            replace_once(TINY_ASF, "dof rx ry rz", "dof rx ry tx"),
            "bad.asf:20: dof 'tx' is not supported (expected rx, ry or rz)",
        ),
        (
            replace_once(TINY_ASF, "dof rx ry rz", "dof rx rx"),
            "bad.asf:20: dof 'rx' is listed twice",
        ),
        (
            replace_once(TINY_ASF, "(-180.0 180.0)\n  end", "\n  end"),
            "bad.asf:24: bone 'arm' has 3 dofs but 2 limits",
        ),
        (
            replace_once(TINY_ASF, "(-90 90) (-90 90)", "(-90 90) (-90"),
            "bad.asf:32: a '(min max)' limit pair is not closed",
        ),
        (
            replace_once(TINY_ASF, "     id 2", "     idx 2"),
            "bad.asf:26: unknown bone field 'idx' (expected id, name, direction, length, axis, dof, limits or end)",
        ),
        (
            replace_once(TINY_ASF, "name hand", "name arm"),
            "bad.asf:33: bone 'arm' is declared twice",
        ),
        (
            replace_once(TINY_ASF, "    arm hand\n", "    arm hand\n    root hand\n"),
            "bad.asf:45: bone 'hand' already has parent 'arm'",
        ),
        (
            replace_once(TINY_ASF, "    hand tip", "    hand toe"),
            "bad.asf:45: unknown bone 'toe' in :hierarchy (not declared in :bonedata)",
        ),
        (
            replace_once(TINY_ASF, "    hand tip\n", ""),
            "bad.asf: bones not attached by :hierarchy: tip",
        ),
        (
            replace_once(TINY_ASF, "    root arm\n", "    tip arm\n"),
            "bad.asf: :hierarchy has a cycle; not reachable from root: arm, hand, tip",
        ),
        (
            replace_once(TINY_ASF, "  end\n", ""),
            "bad.asf:24: 'begin' inside a bone (the bone begun on line 14 has no 'end')",
        ),
        (
            TINY_ASF.trim_end().strip_suffix("end").unwrap().to_string(),
            "bad.asf:45: :hierarchy needs 'begin' ... 'end'; the 'end' is missing",
        ),
        (
            TINY_ASF[..TINY_ASF.find(":hierarchy").unwrap()].to_string(),
            "bad.asf: no :hierarchy section",
        ),
        (
            TINY_ASF[..TINY_ASF.find("     direction 1 0 0").unwrap()].to_string(),
            "bad.asf:16: bone 'arm' (begun on line 14) has no 'end'",
        ),
        (
            "hello\n".to_string(),
            "bad.asf:1: expected a section keyword (:version, :name, :units, :documentation, :root, :bonedata or :hierarchy), found 'hello'",
        ),
    ];
    for (text, expected) in cases {
        assert_eq!(asf_error(&text), expected);
    }
}

#[test]
fn a_byte_order_mark_is_not_content() {
    let text = format!("\u{feff}{}", tiny_amc(&[TinyFrame::default()]));
    let bytes = text.into_bytes();
    let text = mocap_interp::formats::text_from_bytes(Path::new("bom.amc"), bytes).unwrap();
    assert!(parse_amc(Path::new("bom.amc"), &text, &tiny_skeleton()).is_ok());
}

#[test]
fn asf_accepts_other_axis_orders_and_crlf() {
    let text = replace_once(TINY_ASF, "axis 0 0 90 XYZ", "axis 0 0 90 ZYX").replace('\n', "\r\n");
    let skeleton = parse_asf(Path::new("crlf.asf"), &text).unwrap();
    assert_eq!(skeleton.bone(HAND).axis_order.to_string(), "ZYX");
}
