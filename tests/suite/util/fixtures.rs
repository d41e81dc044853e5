//! The tests' data: the CMU clips the project ships in `data/`, and tiny
//! hand-checkable skeletons and motions written by the tests themselves.

use std::path::{Path, PathBuf};

use mocap_interp::formats::{parse_amc, parse_asf};
use mocap_interp::{Motion, Skeleton};

/// The four CMU motions the project ships in `data/`: (skeleton, motion, frames).
pub const CMU_MOTIONS: [(&str, &str, usize); 4] = [
    ("131-dance.asf.gz", "131_04-dance.amc.gz", 1086),
    ("135-martialArts.asf.gz", "135_06-martialArts.amc.gz", 3261),
    ("07-walk.asf.gz", "07_05-walk.amc.gz", 517),
    ("09-run.asf.gz", "09_06-run.amc.gz", 141),
];

/// The run clip (09_06-run, 141 frames) as a spec's `[[motion]]` table,
/// named `run`: the small motion the report tests use.
pub const RUN_MOTION: &str =
    "[[motion]]\nname = \"run\"\nskeleton = \"09-run.asf.gz\"\nmotion = \"09_06-run.amc.gz\"\n";

/// The repository's `data/` folder, where the CMU clips ship (gzipped).
pub fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data")
}

pub fn data_file(name: &str) -> PathBuf {
    data_dir().join(name)
}

/// A shipped data file's text, decompressed.
pub fn data_text(name: &str) -> String {
    let bytes = mocap_interp::formats::read_file(&data_file(name)).unwrap();
    String::from_utf8(bytes).unwrap()
}

/// A tiny skeleton: root, `arm` (rx ry rz) under root, `hand` (rx rz)
/// under arm, `tip` (no dofs) under hand. Length unit 0.45 as in CMU.
pub const TINY_ASF: &str = "\
# a tiny test skeleton
:version 1.10
:name TINY
:units
  mass 1.0
  length 0.45
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name arm
     direction 1 0 0
     length 2
     axis 0 0 0 XYZ
    dof rx ry rz
    limits (-180.0 180.0)
           (-180.0 180.0)
           (-180.0 180.0)
  end
  begin
     id 2
     name hand
     direction 0 1 0
     length 1
     axis 0 0 90 XYZ
    dof rx rz
    limits (-90 90) (-90 90)
  end
  begin
     id 3
     name tip
     direction 0 1 0
     length 0.5
     axis 0 0 0 XYZ
  end
:hierarchy
  begin
    root arm
    arm hand
    hand tip
  end
";

pub fn tiny_skeleton() -> Skeleton {
    parse_asf(Path::new("tiny.asf"), TINY_ASF).expect("the tiny skeleton parses")
}

/// One frame of the tiny skeleton: root translation and rotation, arm
/// (rx, ry, rz), hand (rx, rz).
#[derive(Clone, Copy, Default)]
pub struct TinyFrame {
    pub root: [f64; 6],
    pub arm: [f64; 3],
    pub hand: [f64; 2],
}

/// AMC text for the tiny skeleton.
pub fn tiny_amc(frames: &[TinyFrame]) -> String {
    let mut text = String::from("# written by the test\n:FULLY-SPECIFIED\n:DEGREES\n");
    for (index, frame) in frames.iter().enumerate() {
        let join = |values: &[f64]| {
            values
                .iter()
                .map(|value| value.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        };
        text.push_str(&format!("{}\n", index + 1));
        text.push_str(&format!("root {}\n", join(&frame.root)));
        text.push_str(&format!("arm {}\n", join(&frame.arm)));
        text.push_str(&format!("hand {}\n", join(&frame.hand)));
    }
    text
}

pub fn tiny_motion(frames: &[TinyFrame]) -> Motion {
    parse_amc(Path::new("tiny.amc"), &tiny_amc(frames), &tiny_skeleton())
        .expect("the tiny motion parses")
}

/// The skeleton and motion files of [`CMU_MOTIONS`]`[index]` in `data/`.
pub fn cmu_files(index: usize) -> (PathBuf, PathBuf) {
    let (asf, amc, _) = CMU_MOTIONS[index];
    (data_file(asf), data_file(amc))
}

/// [`CMU_MOTIONS`]`[index]`, read.
pub fn read_cmu(index: usize) -> (Skeleton, Motion) {
    let (asf, amc) = cmu_files(index);
    let skeleton = mocap_interp::formats::read_asf(asf).expect("CMU skeleton parses");
    let motion = mocap_interp::formats::read_amc(amc, &skeleton).expect("CMU motion parses");
    (skeleton, motion)
}

/// Bone indices of the tiny skeleton.
pub const ROOT: usize = 0;
pub const ARM: usize = 1;
pub const HAND: usize = 2;
pub const TIP: usize = 3;
