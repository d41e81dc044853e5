//! The demuxer path the MP4 tests rely on (`mp4parse` plus the checks in
//! `mp4_common`) reads malformed files as errors, never a panic: every
//! truncation of an encoded file is an error, and random bytes, mutated
//! files and hand-built adversarial boxes come back as `Ok` or `Err`.

use std::sync::OnceLock;

use crate::util::mp4::{encode_scene, read_video};
use proptest::prelude::*;

/// A small encoded file (64×48, 10 frames) to mutate.
fn small_file() -> &'static [u8] {
    static FILE: OnceLock<Vec<u8>> = OnceLock::new();
    FILE.get_or_init(|| encode_scene(64, 48, 120, 10))
}

/// Offset of the `mdat` box header: everything before it is `ftyp` and
/// `moov`, where a demuxer makes its decisions.
fn mdat_at(mp4: &[u8]) -> usize {
    mp4.windows(4).position(|w| w == b"mdat").unwrap() - 4
}

#[test]
fn every_truncated_prefix_is_an_error() {
    let mp4 = encode_scene(64, 48, 120, 20);
    assert_eq!(read_video(&mp4).unwrap().frames(), 20);
    for len in 0..mp4.len() {
        let result = read_video(&mp4[..len]);
        assert!(
            result.is_err(),
            "prefix of {len}/{} bytes was accepted: {result:?}",
            mp4.len()
        );
    }
}

#[test]
fn truncations_of_a_full_size_file_are_errors() {
    let mp4 = encode_scene(640, 480, 120, 240);
    let n = mp4.len();
    // The whole header region byte by byte, then a sweep through the payload.
    let header_end = mdat_at(&mp4) + 8;
    let points = (0..header_end)
        .chain((header_end..n).step_by(97))
        .chain([n - 1]);
    let mut tested = 0;
    for len in points {
        assert!(
            read_video(&mp4[..len]).is_err(),
            "prefix {len}/{n} accepted"
        );
        tested += 1;
    }
    println!("{tested} truncation points rejected (file {n} bytes)");
}

/// A box: size, fourcc, payload.
fn mp4_box(kind: &[u8; 4], payload: &[u8]) -> Vec<u8> {
    let mut bytes = ((payload.len() + 8) as u32).to_be_bytes().to_vec();
    bytes.extend_from_slice(kind);
    bytes.extend_from_slice(payload);
    bytes
}

#[test]
fn adversarial_boxes_are_errors() {
    let ftyp = mp4_box(b"ftyp", b"isom\0\0\x02\0isom");
    let cases: Vec<Vec<u8>> = vec![
        vec![],
        ftyp.clone(),
        [ftyp.clone(), mp4_box(b"moov", &[])].concat(),
        [ftyp.clone(), mp4_box(b"moov", &mp4_box(b"trak", &[]))].concat(),
        // 64-bit size pointing far beyond the buffer
        [
            ftyp.clone(),
            vec![0, 0, 0, 1],
            b"moov".to_vec(),
            vec![0x7F, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF],
        ]
        .concat(),
        // size 0 ("to end of file") moov that is empty
        [ftyp.clone(), vec![0, 0, 0, 0], b"moov".to_vec()].concat(),
        // deeply nested but empty hierarchy
        [
            ftyp.clone(),
            mp4_box(
                b"moov",
                &mp4_box(b"trak", &mp4_box(b"mdia", &mp4_box(b"hdlr", &[0; 12]))),
            ),
        ]
        .concat(),
    ];
    for (index, case) in cases.iter().enumerate() {
        assert!(read_video(case).is_err(), "case {index} accepted");
    }
}

#[test]
fn huge_sample_counts_are_errors_quickly() {
    let mp4 = encode_scene(64, 48, 120, 5);
    let stsz = mp4.windows(4).position(|w| w == b"stsz").unwrap();
    // stsz: version/flags, then sample_size and sample_count.
    for (sample_size, sample_count) in [(1000u32, u32::MAX), (0, u32::MAX), (0, 1 << 24)] {
        let mut damaged = mp4.clone();
        damaged[stsz + 8..stsz + 12].copy_from_slice(&sample_size.to_be_bytes());
        damaged[stsz + 12..stsz + 16].copy_from_slice(&sample_count.to_be_bytes());
        let started = std::time::Instant::now();
        assert!(
            read_video(&damaged).is_err(),
            "{sample_size}, {sample_count}"
        );
        assert!(
            started.elapsed().as_secs() < 2,
            "{sample_size}, {sample_count}"
        );
    }
}

/// A mutation of one byte in a file's `ftyp`/`moov` region.
#[derive(Debug, Clone)]
enum Mutation {
    Set { at: usize, byte: u8 },
    FlipBit { at: usize, bit: u8 },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    // Extremes and small values hit sizes, counts and offsets hardest.
    let byte = prop_oneof![
        any::<u8>(),
        prop::sample::select(vec![0x00, 0x01, 0x80, 0xFF])
    ];
    prop_oneof![
        (any::<usize>(), byte).prop_map(|(at, byte)| Mutation::Set { at, byte }),
        (any::<usize>(), 0..8u8).prop_map(|(at, bit)| Mutation::FlipBit { at, bit }),
    ]
}

/// Bytes that begin like an MP4 (`ftyp`, then a `moov` header claiming the
/// rest), so parsing goes past the first box, or plain random bytes.
fn garbage() -> impl Strategy<Value = Vec<u8>> {
    (any::<bool>(), prop::collection::vec(any::<u8>(), 0..4096)).prop_map(
        |(mp4_like, mut bytes)| {
            if mp4_like && bytes.len() >= 16 {
                let rest = (bytes.len() - 8) as u32;
                bytes[0..4].copy_from_slice(&8u32.to_be_bytes());
                bytes[4..8].copy_from_slice(b"ftyp");
                bytes[8..12].copy_from_slice(&rest.to_be_bytes());
                bytes[12..16].copy_from_slice(b"moov");
            }
            bytes
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(5000))]

    #[test]
    fn mutated_files_never_panic(mutations in prop::collection::vec(mutation(), 1..5)) {
        let mut mp4 = small_file().to_vec();
        let header_len = mdat_at(&mp4);
        for mutation in mutations {
            match mutation {
                Mutation::Set { at, byte } => mp4[at % header_len] = byte,
                Mutation::FlipBit { at, bit } => mp4[at % header_len] ^= 1 << bit,
            }
        }
        // Ok or Err: either is fine, a panic fails.
        let _ = read_video(&mp4);
    }

    #[test]
    fn random_bytes_never_panic(bytes in garbage()) {
        let _ = read_video(&bytes);
    }
}
