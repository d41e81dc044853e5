//! Adaptive keyframes: `--keys K` gives K sorted keys with both ends,
//! `--max-error CM` keeps every joint within CM (checked by a forward
//! kinematics written here from docs/MOCAP.md, not the selector's bookkeeping),
//! `--keyframes-out` reproduces the output exactly, and adaptive keys are
//! never worse than the same number of evenly spread keys.

use std::path::Path;

use crate::util::*;
use glam::{DMat3, DVec3};
use mocap_interp::adaptive::{
    Budget, Problem, Proof, SelectionError, evenly_spread, forget_shared_searches, select_keys,
};
use mocap_interp::formats::read_amc;
use mocap_interp::{Keyframes, Motion, Scheme, Skeleton, interpolate};
use proptest::prelude::*;

/// Joint positions (each bone's end, the root's at the root translation) by
/// docs/MOCAP.md: `G_b = G_p · C_b · M_b · C_b⁻¹`, `M = Rz·Ry·Rx`.
fn joint_positions(skeleton: &Skeleton, motion: &Motion, frame: usize) -> Vec<DVec3> {
    let pose = motion.pose(frame);
    let bones = skeleton.bones();
    let mut world = vec![DMat3::IDENTITY; bones.len()];
    let mut end = vec![DVec3::ZERO; bones.len()];
    for &bone in skeleton.parents_first() {
        let [rx, ry, rz] = pose.rotation(bone).to_array().map(f64::to_radians);
        let m =
            DMat3::from_rotation_z(rz) * DMat3::from_rotation_y(ry) * DMat3::from_rotation_x(rx);
        let c = bones[bone].axis_matrix();
        let local = c * m * c.transpose();
        let (rotation, start) = match bones[bone].parent {
            Some(parent) => (world[parent] * local, end[parent]),
            None => (local, pose.root_translation()),
        };
        world[bone] = rotation;
        end[bone] = start + rotation * (bones[bone].direction * bones[bone].length);
    }
    end
}

/// RMS and max joint-position error of `result` against `input`, all frames, cm.
fn position_error(skeleton: &Skeleton, input: &Motion, result: &Motion) -> (f64, f64) {
    let centimetres = 2.54 / skeleton.units.length;
    let (mut squared, mut count, mut worst) = (0.0, 0usize, 0.0f64);
    for frame in 0..input.frame_count() {
        let (a, b) = (
            joint_positions(skeleton, input, frame),
            joint_positions(skeleton, result, frame),
        );
        for (p, q) in a.iter().zip(&b) {
            let distance = (*p - *q).length() * centimetres;
            squared += distance * distance;
            count += 1;
            worst = worst.max(distance);
        }
    }
    ((squared / count as f64).sqrt(), worst)
}

#[test]
fn keys_k_gives_k_sorted_keys_with_both_ends_for_every_scheme() {
    let (skeleton, motion) = read_cmu(3);
    for scheme in Scheme::ALL {
        for count in [2, 3, 10, 40] {
            let selection = select_keys(&skeleton, &motion, scheme, Budget::Keys(count)).unwrap();
            let frames = selection.keys.frames();
            assert_eq!(frames.len(), count, "{scheme}");
            assert_eq!(frames[0], 0);
            assert_eq!(*frames.last().unwrap(), motion.frame_count() - 1);
            assert!(frames.windows(2).all(|pair| pair[0] < pair[1]));
            // What it reports is what the keys give.
            let result = interpolate(&motion, &selection.keys, scheme);
            let (rms, max) = position_error(&skeleton, &motion, &result);
            assert!(
                (rms - selection.rms_cm).abs() < 1e-6,
                "{scheme} K={count}: {rms} vs {}",
                selection.rms_cm
            );
            assert!((max - selection.max_cm).abs() < 1e-6);
        }
    }
}

#[test]
fn max_error_keeps_every_joint_of_every_frame_within_the_bound() {
    let (skeleton, motion) = read_cmu(3);
    for scheme in Scheme::ALL {
        for bound in [1.0, 3.0, 8.0] {
            let selection =
                select_keys(&skeleton, &motion, scheme, Budget::MaxErrorCm(bound)).unwrap();
            let result = interpolate(&motion, &selection.keys, scheme);
            let (_, max) = position_error(&skeleton, &motion, &result);
            assert!(max <= bound + 1e-9, "{scheme} within {bound} cm: {max}");
            assert!(
                selection.keys.len() < motion.frame_count(),
                "{scheme} {bound}"
            );
        }
    }
}

#[test]
fn bad_budgets_are_errors() {
    let (skeleton, motion) = read_cmu(3);
    let scheme = Scheme::LinearEuler;
    let error = |budget| select_keys(&skeleton, &motion, scheme, budget).unwrap_err();
    assert_eq!(error(Budget::Keys(1)), SelectionError::TooFewKeys(1));
    assert_eq!(
        error(Budget::Keys(142)),
        SelectionError::TooManyKeys {
            keys: 142,
            frames: 141
        }
    );
    for bound in [0.0, -2.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            error(Budget::MaxErrorCm(bound)),
            SelectionError::BadBound(_)
        ));
    }
}

#[test]
fn keyframes_out_reproduces_the_output_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let (asf, amc) = (data_file("09-run.asf.gz"), data_file("09_06-run.amc.gz"));
    let (adaptive, again, keys) = (
        dir.path().join("adaptive.amc"),
        dir.path().join("again.amc"),
        dir.path().join("keys.txt"),
    );
    let path = |p: &Path| p.to_str().unwrap().to_string();
    for (budget, value) in [("--keys", "12"), ("--max-error", "4")] {
        let output = mocap_interp(&[
            "interpolate",
            &path(&asf),
            &path(&amc),
            "-m",
            "squad",
            budget,
            value,
            "--keyframes-out",
            &path(&keys),
            "-o",
            &path(&adaptive),
        ]);
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(output.status.success(), "{}", stderr(&output));
        assert!(stdout.contains("chose "), "{stdout}");
        let line = std::fs::read_to_string(&keys).unwrap();
        assert!(
            line.ends_with('\n') && !line.trim().contains(char::is_whitespace),
            "{line:?}"
        );
        let frames: Vec<usize> = line
            .trim()
            .split(',')
            .map(|key| key.parse().unwrap())
            .collect();
        if budget == "--keys" {
            assert_eq!(frames.len(), 12);
        }
        assert_eq!((frames[0], *frames.last().unwrap()), (0, 140));
        mocap_interp_ok(&[
            "interpolate",
            &path(&asf),
            &path(&amc),
            "-m",
            "squad",
            "--keyframes",
            line.trim(),
            "-o",
            &path(&again),
        ]);
        assert_eq!(
            std::fs::read(&adaptive).unwrap(),
            std::fs::read(&again).unwrap()
        );
    }
    // And the file holds what the library computes.
    let (skeleton, motion) = read_cmu(3);
    let written = read_amc(&again, &skeleton).unwrap();
    let frames: Vec<usize> = std::fs::read_to_string(&keys)
        .unwrap()
        .trim()
        .split(',')
        .map(|key| key.parse().unwrap())
        .collect();
    let keys = Keyframes::explicit(motion.frame_count(), frames).unwrap();
    assert_eq!(written, interpolate(&motion, &keys, Scheme::Squad));
}

fn random_frames(values: Vec<[f64; 11]>) -> Vec<TinyFrame> {
    values
        .into_iter()
        .map(|v| TinyFrame {
            root: [v[0], v[1], v[2], v[3], v[4], v[5]],
            arm: [v[6], v[7], v[8]],
            hand: [v[9], v[10]],
        })
        .collect()
}

/// The work limit decides whether K keys are searched exactly, and a search
/// shared within the process is one run under the same limit: a problem
/// whose limit rules the search out keeps the local search's keys, and one
/// with the default limit still gets the exact keys afterwards.
#[test]
fn the_work_limit_decides_whether_k_keys_are_exact_and_is_part_of_a_shared_search() {
    let skeleton = tiny_skeleton();
    let motion = wiggly_motion(40, 11);
    for scheme in EXACT_SCHEMES {
        let mut limited = Problem::new(&skeleton, &motion, scheme);
        limited.work_limit = 0;
        let heuristic = limited.select(Budget::Keys(6)).unwrap();
        assert_eq!(heuristic.proof, Proof::Heuristic, "{scheme}");
        let local = limited.select_by_local_search(Budget::Keys(6)).unwrap();
        assert_eq!(heuristic.keys.frames(), local.keys.frames(), "{scheme}");
        let exact = Problem::new(&skeleton, &motion, scheme)
            .select(Budget::Keys(6))
            .unwrap();
        assert_eq!(exact.proof, Proof::Optimal, "{scheme}");
        assert!(exact.rms_cm <= heuristic.rms_cm + 1e-12, "{scheme}");
    }
}

/// A smooth scheme's selection is shared within the process too, and each
/// scheme gets its own: asked again for the same motion and budget, each
/// scheme's keys are those it chose when nothing was shared.
#[test]
fn a_smooth_schemes_shared_selection_is_its_own() {
    let skeleton = tiny_skeleton();
    let motion = wiggly_motion(40, 5);
    let smooth = [Scheme::BezierEuler, Scheme::BezierSlerp, Scheme::Squad];
    let select = |scheme| {
        let selection = Problem::new(&skeleton, &motion, scheme)
            .select(Budget::Keys(7))
            .unwrap();
        (selection.keys.frames().to_vec(), selection.rms_cm)
    };
    let alone: Vec<_> = smooth
        .iter()
        .map(|&scheme| {
            forget_shared_searches();
            select(scheme)
        })
        .collect();
    assert!(
        alone.windows(2).any(|pair| pair[0].0 != pair[1].0),
        "the schemes choose different keys here, so a mix-up would show"
    );
    forget_shared_searches();
    for &scheme in &smooth {
        select(scheme);
    }
    for (&scheme, alone) in smooth.iter().zip(&alone) {
        assert_eq!(&select(scheme), alone, "{scheme}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(if in_ci() { 200 } else { 48 }))]

    /// On random short motions, adaptive keys for linear Euler are never
    /// worse (RMS, all frames) than the same number of evenly spread keys.
    #[test]
    fn adaptive_keys_are_never_worse_than_evenly_spread_ones(
        values in prop::collection::vec(prop::array::uniform11(-90.0f64..90.0), 4..30),
        fraction in 0.0f64..1.0,
    ) {
        let frames = random_frames(values);
        let motion = tiny_motion(&frames);
        let skeleton = tiny_skeleton();
        let count = 2 + ((motion.frame_count() - 2) as f64 * fraction) as usize;
        let selection = select_keys(&skeleton, &motion, Scheme::LinearEuler, Budget::Keys(count)).unwrap();
        let adaptive = interpolate(&motion, &selection.keys, Scheme::LinearEuler);
        let even = interpolate(&motion, &evenly_spread(motion.frame_count(), count), Scheme::LinearEuler);
        let (adaptive_rms, _) = position_error(&skeleton, &motion, &adaptive);
        let (even_rms, _) = position_error(&skeleton, &motion, &even);
        prop_assert!(adaptive_rms <= even_rms + 1e-9, "{count} keys: adaptive {adaptive_rms} > even {even_rms}");
    }
}

fn study_spec(study: &str) -> String {
    format!(
        "data = {:?}\n\n{RUN_MOTION}\n[[keyframe_study]]\nname = \"run-keys\"\nmotion = \"run\"\n{study}",
        data_dir().display().to_string()
    )
}

#[test]
fn keyframe_study_spec_errors_give_line_and_column() {
    use mocap_interp::spec::Spec;
    let cases = [
        (
            "keys = [10, 5]\n",
            "spec.toml:11:13: key counts must be increasing",
        ),
        (
            "keys = [1]\n",
            "spec.toml:11:9: a key count must be from 2 (the first and last frame) to the motion's 141 frames, found 1",
        ),
        (
            "keys = [200]\n",
            "spec.toml:11:9: a key count must be from 2 (the first and last frame) to the motion's 141 frames, found 200",
        ),
        (
            "keys = []\n",
            "spec.toml:11:8: keys lists no key count (e.g. keys = [26, 52, 104])",
        ),
        (
            "keys = [10]\nbounds = [2, 0]\n",
            "spec.toml:12:14: a bound must be a positive number of centimetres, found 0",
        ),
        (
            "keys = [10]\nschemes = [\"squad\", \"squad\"]\n",
            "spec.toml:12:21: scheme 'squad' is listed twice",
        ),
    ];
    for (study, expected) in cases {
        let error = Spec::parse(Path::new("spec.toml"), &study_spec(study), None).unwrap_err();
        assert_eq!(error.to_string(), expected, "{study}");
    }
    // A study shares the graphs' folder: its name may not be a graph's.
    let clash = format!(
        "{}\n[[graph]]\nname = \"run-keys\"\nmotion = \"run\"\njoint = \"lfemur\"\naxis = \"x\"\nframes = [0, 100]\nn = 5\nschemes = [\"slerp\"]\n",
        study_spec("keys = [10]\n")
    )
    .replacen("[[keyframe_study]]\nname = \"run-keys\"\nmotion = \"run\"\nkeys = [10]\n", "", 1)
        + "[[keyframe_study]]\nname = \"run-keys\"\nmotion = \"run\"\nkeys = [10]\n";
    let error = Spec::parse(Path::new("spec.toml"), &clash, None).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("graph or keyframe study 'run-keys' is declared twice"),
        "{error}"
    );
}

#[test]
fn a_keyframe_study_writes_its_figure_and_reports_what_the_selector_gives() {
    let run = ReportRun::new(&study_spec(
        "schemes = [\"linear-euler\", \"squad\"]\nkeys = [5, 12]\nbounds = [4]\n",
    ))
    .only("graphs,report");
    run.run();
    let out = run.out();
    for extension in ["png", "svg", "csv"] {
        let path = out.join(format!("graphs/run-keys.{extension}"));
        assert!(path.metadata().unwrap().len() > 0, "{}", path.display());
    }
    let svg = run.read("graphs/run-keys.svg");
    roxmltree::Document::parse(&svg).expect("the SVG is well-formed");
    let csv = run.read("graphs/run-keys.csv");
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|line| line.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4, "{csv}");
    let (skeleton, motion) = read_cmu(3);
    for row in &rows {
        let scheme: Scheme = row[0].parse().unwrap();
        let keys: usize = row[1].parse().unwrap();
        let selection = select_keys(&skeleton, &motion, scheme, Budget::Keys(keys)).unwrap();
        let result = interpolate(&motion, &selection.keys, scheme);
        let (rms, max) = position_error(&skeleton, &motion, &result);
        // The CSV's RMS and largest error in columns `at` and `at + 1`.
        let assert_columns = |at: usize, (rms, max): (f64, f64)| {
            for (column, expected) in [(at, rms), (at + 1, max)] {
                let written: f64 = row[column].parse().unwrap();
                assert!((written - expected).abs() < 1e-6, "{row:?}");
            }
        };
        assert_columns(2, (rms, max));
        // The uniform schedule with about as many keys, measured independently.
        let n: usize = row[4].parse().unwrap();
        let uniform_keys = Keyframes::uniform(motion.frame_count(), n).unwrap();
        assert_eq!(uniform_keys.len(), row[5].parse::<usize>().unwrap());
        let uniform = interpolate(&motion, &uniform_keys, scheme);
        let (rms, max) = position_error(&skeleton, &motion, &uniform);
        assert_columns(6, (rms, max));
    }
    let summary: serde_json::Value = run.summary();
    let bounds = summary["studies"][0]["bounds"].as_array().unwrap();
    assert_eq!(bounds.len(), 2);
    let html = run.read("report.html");
    assert!(html.contains("graphs/run-keys.png") && html.contains("Adaptive keyframes"));
    let findings = summary["findings"].as_array().unwrap();
    assert!(
        findings
            .iter()
            .any(|finding| finding.as_str().unwrap().contains("within 4 cm takes")),
        "{findings:?}"
    );
}

#[test]
fn a_studys_uniform_schedule_has_the_closest_key_count() {
    use mocap_interp::adaptive::n_for_key_count;
    // The assignment's counts: N = 20 on the dance, N = 40 on the martial arts.
    assert_eq!(n_for_key_count(1086, 52), 20);
    assert_eq!(n_for_key_count(3261, 80), 40);
    // 104 keys: N = 9 gives 109 keys, N = 10 gives 99; equally close, fewer wins.
    assert_eq!(n_for_key_count(1086, 104), 10);
    assert_eq!(n_for_key_count(141, 2), 139);
    assert_eq!(n_for_key_count(141, 141), 0);
    for (frames, keys) in [(1086, 30), (3261, 333), (141, 17)] {
        let n = n_for_key_count(frames, keys);
        let count = Keyframes::uniform(frames, n).unwrap().len();
        for other in [n.saturating_sub(1), n + 1] {
            let other_count = Keyframes::uniform(frames, other).unwrap().len();
            assert!(
                count.abs_diff(keys) <= other_count.abs_diff(keys),
                "{frames} {keys}"
            );
        }
    }
}

#[test]
fn a_study_asked_to_stop_ends_with_stopped_and_one_not_asked_runs_to_the_end() {
    use mocap_interp::adaptive::{StudyWatch, keyframe_study_with_progress};
    use std::sync::atomic::AtomicBool;
    let (skeleton, motion) = (tiny_skeleton(), wiggly_motion(40, 7));
    let progress = indicatif::ProgressBar::hidden();
    let study = |stop: bool| {
        let watch = StudyWatch {
            progress: &progress,
            stop: &AtomicBool::new(stop),
        };
        keyframe_study_with_progress(&skeleton, &motion, &Scheme::ALL, &[6], &[2.0], watch)
    };
    assert!(matches!(study(true), Err(SelectionError::Stopped)));
    let done = study(false).expect("the study runs");
    assert_eq!(done.points.len() + done.bounds.len(), 2 * Scheme::ALL.len());
    assert_eq!(progress.position(), 2 * Scheme::ALL.len() as u64);
}

// ---- Exact selection (issue 21): brute force, never worse than the local
// search, and the bound checked by the independent Python forward kinematics.

/// Every key subset with both end frames, as sorted frame lists.
fn every_key_subset(frame_count: usize) -> Vec<Vec<usize>> {
    let inner = frame_count - 2;
    (0..1u32 << inner)
        .map(|mask| {
            let mut keys = vec![0];
            keys.extend(
                (0..inner)
                    .filter(|bit| mask >> bit & 1 == 1)
                    .map(|bit| bit + 1),
            );
            keys.push(frame_count - 1);
            keys
        })
        .collect()
}

/// Summed squared and largest joint-position error of `keys`, by this
/// file's forward kinematics on the interpolated motion.
fn brute_error(skeleton: &Skeleton, motion: &Motion, scheme: Scheme, keys: &[usize]) -> (f64, f64) {
    let keys = Keyframes::explicit(motion.frame_count(), keys.to_vec()).unwrap();
    let result = interpolate(motion, &keys, scheme);
    let (rms, max) = position_error(skeleton, motion, &result);
    let joints = motion.frame_count() * skeleton.bone_count();
    (rms * rms * joints as f64, max)
}

/// A deterministic wiggly motion of `frames` frames (angles up to ±80°,
/// root moving a little), different per `seed`.
fn wiggly_motion(frames: usize, seed: u64) -> Motion {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut values: Vec<[f64; 11]> = Vec::new();
    let mut current = [0.0f64; 11];
    for _ in 0..frames {
        for (slot, value) in current.iter_mut().enumerate() {
            let step = if slot < 3 { 0.4 } else { 25.0 };
            *value = (*value + step * next()).clamp(-80.0, 80.0);
        }
        values.push(current);
    }
    tiny_motion(&random_frames(values))
}

const EXACT_SCHEMES: [Scheme; 2] = [Scheme::LinearEuler, Scheme::Slerp];

#[test]
fn exact_selection_applies_to_the_schemes_of_reach_zero_only() {
    for scheme in Scheme::ALL {
        assert_eq!(
            mocap_interp::adaptive::is_exact(scheme),
            EXACT_SCHEMES.contains(&scheme),
            "{scheme}"
        );
    }
}

#[test]
fn fewest_keys_within_a_bound_equal_brute_force_over_every_key_subset() {
    let skeleton = tiny_skeleton();
    for (seed, frames) in [(1, 9), (2, 12), (3, 14), (4, 14)] {
        let motion = wiggly_motion(frames, seed);
        let subsets = every_key_subset(frames);
        for scheme in EXACT_SCHEMES {
            let errors: Vec<(usize, f64)> = subsets
                .iter()
                .map(|keys| (keys.len(), brute_error(&skeleton, &motion, scheme, keys).1))
                .collect();
            for bound in [0.5, 2.0, 5.0, 20.0] {
                let fewest = errors
                    .iter()
                    .filter(|(_, max)| *max <= bound)
                    .map(|(count, _)| *count)
                    .min()
                    .unwrap();
                let selection =
                    select_keys(&skeleton, &motion, scheme, Budget::MaxErrorCm(bound)).unwrap();
                assert_eq!(selection.proof, Proof::Optimal, "{scheme}");
                assert_eq!(
                    selection.keys.len(),
                    fewest,
                    "{scheme}, {frames} frames, within {bound} cm"
                );
                assert!(
                    selection.max_cm <= bound,
                    "{scheme} {bound}: {}",
                    selection.max_cm
                );
            }
        }
    }
}

#[test]
fn least_squared_error_for_k_keys_equals_brute_force_over_every_key_subset() {
    let skeleton = tiny_skeleton();
    for (seed, frames) in [(5, 10), (6, 13), (7, 14)] {
        let motion = wiggly_motion(frames, seed);
        let subsets = every_key_subset(frames);
        for scheme in EXACT_SCHEMES {
            let problem = Problem::new(&skeleton, &motion, scheme);
            let errors: Vec<(usize, f64, f64)> = subsets
                .iter()
                .map(|keys| {
                    let (squared, max) = brute_error(&skeleton, &motion, scheme, keys);
                    (keys.len(), squared, max)
                })
                .collect();
            for count in [2, 3, 4, 6, frames - 1] {
                // The objective: least summed squared error among the
                // placements whose worst joint is within the local search's.
                let local = problem.select_by_local_search(Budget::Keys(count)).unwrap();
                let least = errors
                    .iter()
                    .filter(|(keys, _, max)| *keys == count && *max <= local.max_cm + 1e-9)
                    .map(|(_, squared, _)| *squared)
                    .fold(f64::INFINITY, f64::min);
                let selection = problem.select(Budget::Keys(count)).unwrap();
                assert_eq!(selection.proof, Proof::Optimal, "{scheme} K={count}");
                let (squared, max) =
                    brute_error(&skeleton, &motion, scheme, selection.keys.frames());
                assert!(
                    (squared - least).abs() <= 1e-9 * (1.0 + least),
                    "{scheme}, {frames} frames, K={count}: {squared} against brute force {least}"
                );
                assert!(max <= local.max_cm + 1e-9);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(if std::env::var("CI").as_deref() == Ok("true") { 120 } else { 32 }))]

    /// On random short motions the exact answer is never worse than the
    /// local search's: no more keys within a bound; for K keys no more
    /// summed squared error and no worse joint.
    #[test]
    fn exact_selection_is_never_worse_than_the_local_search(
        values in prop::collection::vec(prop::array::uniform11(-90.0f64..90.0), 4..40),
        fraction in 0.0f64..1.0,
        bound in 0.5f64..30.0,
        quaternions in any::<bool>(),
    ) {
        let scheme = if quaternions { Scheme::Slerp } else { Scheme::LinearEuler };
        let motion = tiny_motion(&random_frames(values));
        let skeleton = tiny_skeleton();
        let problem = Problem::new(&skeleton, &motion, scheme);
        let within = Budget::MaxErrorCm(bound);
        let (exact, local) = (problem.select(within).unwrap(), problem.select_by_local_search(within).unwrap());
        prop_assert!(exact.keys.len() <= local.keys.len(), "{} keys against {}", exact.keys.len(), local.keys.len());
        prop_assert!(exact.max_cm <= bound);
        let count = 2 + ((motion.frame_count() - 2) as f64 * fraction) as usize;
        let (exact, local) = (problem.select(Budget::Keys(count)).unwrap(), problem.select_by_local_search(Budget::Keys(count)).unwrap());
        prop_assert!(exact.rms_cm <= local.rms_cm + 1e-9, "K={count}: RMS {} against {}", exact.rms_cm, local.rms_cm);
        prop_assert!(exact.max_cm <= local.max_cm + 1e-9, "K={count}: max {} against {}", exact.max_cm, local.max_cm);
    }
}

/// Every joint's position per frame from `tests/reference/asf_fk.py` (an
/// independent reader and forward kinematics), cm, frame-major.
fn python_joint_positions(asf: &Path, amc: &Path) -> Vec<Vec<[f64; 3]>> {
    let mut frames: Vec<Vec<[f64; 3]>> = Vec::new();
    for joint in reference_joints(asf, amc) {
        if frames.len() <= joint.frame {
            frames.push(Vec::new());
        }
        frames[joint.frame].push(joint.position);
    }
    frames
}

#[test]
fn exact_keys_keep_every_joint_within_the_bound_by_the_python_forward_kinematics() {
    let dir = tempfile::tempdir().unwrap();
    let (asf, amc) = (data_file("07-walk.asf.gz"), data_file("07_05-walk.amc.gz"));
    let input = python_joint_positions(&asf, &amc);
    let path = |p: &Path| p.to_str().unwrap().to_string();
    for scheme in ["linear-euler", "slerp"] {
        let output_file = dir.path().join(format!("{scheme}.amc"));
        let output = mocap_interp(&[
            "interpolate",
            &path(&asf),
            &path(&amc),
            "-m",
            scheme,
            "--max-error",
            "2",
            "-o",
            &path(&output_file),
        ]);
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        assert!(
            stdout.contains("optimal: no fewer keys keep every joint within 2 cm"),
            "{stdout}"
        );
        let result = python_joint_positions(&asf, &output_file);
        assert_eq!(result.len(), input.len());
        let mut worst = 0.0f64;
        for (a, b) in input.iter().zip(&result) {
            for (p, q) in a.iter().zip(b) {
                let distance =
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
                worst = worst.max(distance);
            }
        }
        // The AMC is written with 6 decimals: allow what rounding the angles costs.
        assert!(worst <= 2.0 + 1e-3, "{scheme}: {worst} cm");
        assert!(worst > 1.0, "{scheme}: the bound is used ({worst} cm)");
    }
}
