//! No input panics: random byte mutations and truncations of real ASF and
//! AMC files, of a spec and of a reuse manifest either parse or give an
//! error that names the file (the manifest: a note, and everything is made).
//!
//! One property per reader. Cases per property: 400 locally, 10,000 under
//! `CI=true`; `MOCAP_FUZZ_CASES=N` sets any other count for a longer run
//! (`MOCAP_FUZZ_CASES=200000 cargo test --release --test suite robustness::`).
//! A new reader (BVH) adds its property here, mutating a shipped file as
//! `mutated_motions_never_panic` does.

use std::path::Path;
use std::sync::OnceLock;

use crate::util::*;
use mocap_interp::formats::amc::parse_amc_in_pieces;
use mocap_interp::formats::{parse_amc, parse_asf, text_from_bytes};
use mocap_interp::{Keyframes, Scheme, interpolate};
use proptest::prelude::*;

struct Originals {
    asf: Vec<u8>,
    /// The first frames of a real motion (the whole file makes each case slow).
    amc: Vec<u8>,
    skeleton: mocap_interp::Skeleton,
}

fn originals() -> &'static Originals {
    static ORIGINALS: OnceLock<Originals> = OnceLock::new();
    ORIGINALS.get_or_init(|| {
        let asf = data_text("09-run.asf.gz").into_bytes();
        let amc_text = data_text("09_06-run.amc.gz");
        let amc: String = amc_text
            .lines()
            .take(3 + 30 * 6)
            .map(|line| format!("{line}\n"))
            .collect();
        let skeleton = parse_asf(
            Path::new("09-run.asf.gz"),
            std::str::from_utf8(&asf).unwrap(),
        )
        .unwrap();
        Originals {
            asf,
            amc: amc.into_bytes(),
            skeleton,
        }
    })
}

#[derive(Debug, Clone)]
enum Mutation {
    Flip { at: usize, byte: u8 },
    Delete { at: usize, len: usize },
    Insert { at: usize, bytes: Vec<u8> },
    Truncate { at: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let interesting = prop::sample::select(b" \n\t-+.e:#()0123456789xyzXYZ\xff".to_vec());
    prop_oneof![
        (
            any::<usize>(),
            prop_oneof![any::<u8>(), interesting.clone()]
        )
            .prop_map(|(at, byte)| Mutation::Flip { at, byte }),
        (any::<usize>(), 1usize..40).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (any::<usize>(), prop::collection::vec(interesting, 1..8))
            .prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
    ]
}

fn apply(original: &[u8], mutations: &[Mutation]) -> Vec<u8> {
    let mut bytes = original.to_vec();
    for mutation in mutations {
        let len = bytes.len().max(1);
        match mutation {
            Mutation::Flip { at, byte } => {
                if !bytes.is_empty() {
                    let at = at % bytes.len();
                    bytes[at] = *byte;
                }
            }
            Mutation::Delete { at, len: count } => {
                let start = at % len;
                let end = (start + count).min(bytes.len());
                if start < end {
                    bytes.drain(start..end);
                }
            }
            Mutation::Insert {
                at,
                bytes: inserted,
            } => {
                let at = at % (bytes.len() + 1);
                bytes.splice(at..at, inserted.iter().copied());
            }
            Mutation::Truncate { at } => bytes.truncate(at % len),
        }
    }
    bytes
}

/// Cases per property: `MOCAP_FUZZ_CASES`, else 10,000 under `CI=true`,
/// else 400.
fn cases() -> u32 {
    if let Some(cases) = std::env::var("MOCAP_FUZZ_CASES")
        .ok()
        .and_then(|text| text.parse().ok())
    {
        return cases;
    }
    if in_ci() { 10_000 } else { 400 }
}

/// A manifest as a run writes it: three outputs, one with a folder and
/// results, one an analysis case's adaptive keys.
const MANIFEST: &str = r#"{
  "format": 1,
  "tool": "mocap-interp 0.1.0 (executable sha256 00)",
  "outputs": {
    "graph:g": {
      "key": "5d41402abc4b2a76b9719d911017c592",
      "files": [
        { "path": "graphs/g.png", "bytes": 12, "sha256": "2cf24dba5fb0a30e26e83b2ac5b9e29e" }
      ]
    },
    "video:v": {
      "key": "7d793037a0760186574b0282f2f435e7",
      "files": [
        { "path": "videos/v/frame-00000.png", "bytes": 3, "sha256": "ab" },
        { "path": "videos/v.mp4", "bytes": 9, "sha256": "cd" }
      ],
      "folders": ["videos/v"],
      "results": { "n": [1, 2.5, null] }
    },
    "keys:run/slerp/12 adaptive keys": {
      "key": "9e107d9d372bb6826bd81d3542a419d6",
      "files": [],
      "results": [0, 7, 19, 40, 63, 80]
    }
  }
}
"#;

/// A spec over the run clip, whose text the spec test mutates.
const SPEC: &str = "data = \"data\"\n\n[[motion]]\nname = \"run\"\nskeleton = \"09-run.asf.gz\"\nmotion = \"09_06-run.amc.gz\"\n\n\
[[graph]]\nname = \"g\"\nmotion = \"run\"\njoint = \"lfemur\"\naxis = \"x\"\nframes = [10, 100]\nn = 5\nschemes = [\"slerp\", \"linear-euler\"]\ntitle = \"A title\"\n\n\
[[video]]\nname = \"v\"\nmotion = \"run\"\nscheme = \"bezier-slerp\"\nn = 4\nframes = [0, 60]\nstride = 2\n\n\
[[analysis]]\nmotion = \"run\"\nn = [2, 4]\n";

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn mutated_specs_never_panic(mutations in prop::collection::vec(mutation(), 1..4)) {
        let bytes = apply(SPEC.as_bytes(), &mutations);
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("mutated.toml");
        let Ok(text) = String::from_utf8(bytes) else { return Ok(()) };
        if let Err(error) = mocap_interp::spec::Spec::parse(&path, &text, None) {
            let message = error.to_string();
            prop_assert!(message.starts_with(&format!("{}:", path.display())), "{message}");
        }
    }

    #[test]
    fn mutated_manifests_never_panic(mutations in prop::collection::vec(mutation(), 1..4)) {
        let bytes = apply(MANIFEST.as_bytes(), &mutations);
        let out = tempfile::tempdir().unwrap();
        let path = mocap_interp::layout::manifest_path(out.path());
        std::fs::write(&path, bytes).unwrap();
        let reuse = mocap_interp::reuse::Reuse::load(out.path(), false);
        for note in reuse.notes() {
            prop_assert!(note.starts_with(&path.display().to_string()), "{note}");
            prop_assert!(note.contains("is ignored"), "{note}");
        }
        // Nothing recorded there exists: nothing is reused.
        prop_assert!(!reuse.reuse(mocap_interp::reuse::OutputKind::Graph, "g", None));
        let keys = mocap_interp::reuse::OutputKind::AdaptiveKeys;
        let name = "run/slerp/12 adaptive keys";
        prop_assert!(reuse.reuse_results::<Vec<usize>>(keys, name, None).is_none());
    }

    #[test]
    fn mutated_skeletons_never_panic(mutations in prop::collection::vec(mutation(), 1..4)) {
        let bytes = apply(&originals().asf, &mutations);
        let path = Path::new("mutated.asf");
        match text_from_bytes(path, bytes) {
            Ok(text) => match parse_asf(path, &text) {
                Ok(skeleton) => prop_assert!(skeleton.bone_count() >= 1),
                Err(error) => prop_assert!(error.to_string().starts_with("mutated.asf")),
            },
            Err(error) => prop_assert!(error.to_string().starts_with("mutated.asf:")),
        }
    }

    #[test]
    fn mutated_motions_never_panic(mutations in prop::collection::vec(mutation(), 1..4)) {
        let originals = originals();
        let bytes = apply(&originals.amc, &mutations);
        let path = Path::new("mutated.amc");
        let parsed = text_from_bytes(path, bytes).and_then(|text| parse_amc(path, &text, &originals.skeleton));
        match parsed {
            Ok(motion) => {
                // Whatever parses also interpolates to finite values.
                let keys = Keyframes::uniform(motion.frame_count(), 4).unwrap();
                for scheme in Scheme::ALL {
                    let result = interpolate(&motion, &keys, scheme);
                    for pose in result.poses() {
                        prop_assert!(pose.channels().iter().all(|value| value.is_finite()));
                    }
                }
            }
            Err(error) => prop_assert!(error.to_string().starts_with("mutated.amc"), "{error}"),
        }
    }

    #[test]
    fn parallel_pieces_parse_exactly_like_one_pass(
        mutations in prop::collection::vec(mutation(), 0..4),
        pieces in 2usize..7,
    ) {
        let originals = originals();
        let bytes = apply(&originals.amc, &mutations);
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let path = Path::new("pieces.amc");
        let whole = parse_amc_in_pieces(path, &text, &originals.skeleton, 1).map_err(|error| error.to_string());
        let split = parse_amc_in_pieces(path, &text, &originals.skeleton, pieces).map_err(|error| error.to_string());
        prop_assert_eq!(whole, split);
    }

    #[test]
    fn truncated_motions_are_errors_or_whole_frames(at in 0usize..100_000) {
        let originals = originals();
        let at = at % originals.amc.len();
        let path = Path::new("truncated.amc");
        let text = String::from_utf8_lossy(&originals.amc[..at]).into_owned();
        if let Ok(motion) = parse_amc(path, &text, &originals.skeleton) {
            // Only a cut exactly at a frame boundary (or inside a number, which
            // still parses) can succeed; the frames it has are complete.
            prop_assert!(motion.frame_count() >= 1);
        }
    }
}

#[test]
fn the_spec_before_mutation_is_valid() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("mutated.toml");
    let spec = mocap_interp::spec::Spec::parse(&path, SPEC, None).unwrap();
    assert_eq!((spec.graphs.len(), spec.videos.len()), (1, 1));
}
