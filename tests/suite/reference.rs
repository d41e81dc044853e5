//! Cross-check against an independent implementation: the pure-Python
//! reference in `tests/reference/` (written from docs/MOCAP.md alone, without
//! reading this crate) interpolates each CMU motion with each scheme; our
//! result must match it rotation by rotation.

use std::path::Path;
use std::process::Command;

use crate::util::*;
use mocap_interp::formats::{read_amc, read_asf};
use mocap_interp::rotation::euler_angle_between;
use mocap_interp::{Keyframes, Scheme, interpolate};

/// The issue asks for 1e-3° of rotation; the two agree far closer than
/// that (about 1e-12°), so this catches any real divergence.
const REFERENCE_ROTATION_DEGREES: f64 = 1e-9;
/// Root translations (ASF units) agree to this.
const REFERENCE_TRANSLATION: f64 = 1e-9;

/// The keyframes of a case: the assignment's N, or explicit (uneven) keys.
#[derive(Clone, Copy)]
enum Schedule {
    Uniform(usize),
    Explicit(&'static [usize]),
}

impl std::fmt::Display for Schedule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Schedule::Uniform(dropped) => write!(f, "N={dropped}"),
            Schedule::Explicit(frames) => write!(f, "keys {frames:?}"),
        }
    }
}

/// Uneven keys on the dance (1086 frames): short intervals next to long ones.
const DANCE_UNEVEN: [usize; 16] = [
    0, 13, 30, 37, 80, 81, 150, 152, 300, 333, 500, 640, 700, 702, 900, 1085,
];
/// Uneven keys on the run (141 frames), not starting or ending at the ends.
const RUN_UNEVEN: [usize; 8] = [4, 5, 17, 20, 48, 61, 90, 133];

fn check(asf: &str, amc: &str, scheme: Scheme, schedule: Schedule) -> Result<(), String> {
    let dir = tempfile::tempdir().unwrap();
    let reference_output = dir.path().join("reference.amc");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/reference_interp.py");
    let schedule_args = match schedule {
        Schedule::Uniform(dropped) => vec![dropped.to_string()],
        Schedule::Explicit(frames) => {
            let list: Vec<String> = frames.iter().map(|frame| frame.to_string()).collect();
            vec!["--keyframes".to_string(), list.join(",")]
        }
    };
    let status = Command::new("python3")
        .arg(&script)
        .args([data_file(asf), data_file(amc)])
        .arg(scheme.name())
        .args(&schedule_args)
        .arg(&reference_output)
        .status()
        .map_err(|error| format!("python3 is needed for the reference check: {error}"))?;
    if !status.success() {
        return Err(format!(
            "the reference implementation failed on {amc} {scheme}"
        ));
    }
    let skeleton = read_asf(data_file(asf)).unwrap();
    let motion = read_amc(data_file(amc), &skeleton).unwrap();
    let reference = read_amc(&reference_output, &skeleton).unwrap();
    let keys = match schedule {
        Schedule::Uniform(dropped) => Keyframes::uniform(motion.frame_count(), dropped),
        Schedule::Explicit(frames) => Keyframes::explicit(motion.frame_count(), frames.to_vec()),
    };
    let ours = interpolate(&motion, &keys.unwrap(), scheme);
    assert_eq!(reference.frame_count(), ours.frame_count());
    let (mut worst, mut worst_at) = (0.0f64, (0, 0));
    for frame in 0..ours.frame_count() {
        let (a, b) = (ours.pose(frame), reference.pose(frame));
        let translation = (a.root_translation() - b.root_translation())
            .abs()
            .max_element();
        if translation > REFERENCE_TRANSLATION {
            return Err(format!(
                "{amc} {scheme} {schedule}: frame {frame} root translation differs by {translation}"
            ));
        }
        for bone in 0..ours.bone_count() {
            let angle = euler_angle_between(a.rotation(bone), b.rotation(bone));
            if angle > worst {
                (worst, worst_at) = (angle, (frame, bone));
            }
        }
    }
    if worst > REFERENCE_ROTATION_DEGREES {
        return Err(format!(
            "{amc} {scheme} {schedule}: frame {} bone {} differs by {worst}°",
            worst_at.0,
            skeleton.bone(worst_at.1).name
        ));
    }
    Ok(())
}

#[test]
fn every_motion_and_scheme_matches_the_independent_reference() {
    let mut cases = Vec::new();
    for (asf, amc, _) in CMU_MOTIONS {
        for scheme in Scheme::ALL {
            cases.push((asf, amc, scheme, Schedule::Uniform(40)));
        }
    }
    for scheme in Scheme::ALL {
        let (dance, run) = (CMU_MOTIONS[0], CMU_MOTIONS[3]);
        // The graphs' setting too: dance at N = 20.
        cases.push((dance.0, dance.1, scheme, Schedule::Uniform(20)));
        // Uneven keys: the interval-aware control points.
        cases.push((dance.0, dance.1, scheme, Schedule::Explicit(&DANCE_UNEVEN)));
        cases.push((run.0, run.1, scheme, Schedule::Explicit(&RUN_UNEVEN)));
    }
    let failures: Vec<String> = std::thread::scope(|scope| {
        let workers: Vec<_> = cases
            .chunks(cases.len().div_ceil(2))
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .filter_map(|&(asf, amc, scheme, schedule)| {
                            check(asf, amc, scheme, schedule).err()
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|worker| worker.join().unwrap())
            .collect()
    });
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
