mod mp4_common;

use mocap_interp::video::mp4::{read_h264_access_units, read_mp4_info};
use mp4_common::encode_scene;

/// Tiny deterministic PRNG (xorshift64*), so no extra crates are needed.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn check_no_panic(bytes: &[u8]) -> bool {
    // Both readers must return (Ok or Err), never panic.
    let info = read_mp4_info(bytes);
    let _ = read_h264_access_units(bytes);
    info.is_ok()
}

#[test]
fn every_truncated_prefix_is_an_error() {
    let mp4 = encode_scene(64, 48, 120, 20);
    assert!(read_mp4_info(&mp4).is_ok());
    for len in 0..mp4.len() {
        let r = read_mp4_info(&mp4[..len]);
        assert!(
            r.is_err(),
            "prefix of {len}/{} bytes was accepted: {r:?}",
            mp4.len()
        );
        let _ = read_h264_access_units(&mp4[..len]);
    }
}

#[test]
fn truncations_of_a_full_size_file_are_errors() {
    let mp4 = encode_scene(640, 480, 120, 240);
    let n = mp4.len();
    // The whole header region byte by byte, then a sweep through the payload.
    let header_end = mp4.windows(4).position(|w| w == b"mdat").unwrap() + 8;
    let points = (0..header_end.min(n))
        .chain((header_end..n).step_by(97))
        .chain([n - 1]);
    let mut tested = 0;
    for len in points {
        assert!(
            read_mp4_info(&mp4[..len]).is_err(),
            "prefix {len}/{n} accepted"
        );
        tested += 1;
    }
    println!("{tested} truncation points rejected (file {n} bytes)");
}

#[test]
fn random_garbage_never_panics() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for i in 0..20_000 {
        let len = rng.below(if i % 10 == 0 { 4096 } else { 128 });
        let mut buf: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
        // Sometimes make it look like an MP4 so parsing goes deeper.
        if i % 3 == 0 && buf.len() >= 16 {
            buf[0..4].copy_from_slice(&8u32.to_be_bytes());
            buf[4..8].copy_from_slice(b"ftyp");
            let rest = (buf.len() - 8) as u32;
            buf[8..12].copy_from_slice(&rest.to_be_bytes());
            buf[12..16].copy_from_slice(b"moov");
        }
        check_no_panic(&buf);
    }
}

#[test]
fn mutated_valid_files_never_panic() {
    let mp4 = encode_scene(64, 48, 120, 10);
    let header_end = mp4.windows(4).position(|w| w == b"mdat").unwrap();
    let mut rng = Rng(42);
    let mut accepted = 0;
    for _ in 0..20_000 {
        let mut m = mp4.clone();
        for _ in 0..1 + rng.below(4) {
            // Mostly hit the box headers/tables, where parsing decisions are made.
            let at = rng.below(header_end);
            match rng.below(3) {
                0 => m[at] = rng.next() as u8,
                1 => m[at] ^= 1 << rng.below(8),
                _ => m[at] = [0x00, 0xFF, 0x01, 0x80][rng.below(4)],
            }
        }
        if check_no_panic(&m) {
            accepted += 1;
        }
    }
    println!("{accepted}/20000 mutated files still parsed");
}

#[test]
fn adversarial_boxes() {
    fn bx(kind: &[u8; 4], payload: &[u8]) -> Vec<u8> {
        let mut v = ((payload.len() + 8) as u32).to_be_bytes().to_vec();
        v.extend_from_slice(kind);
        v.extend_from_slice(payload);
        v
    }
    let ftyp = bx(b"ftyp", b"isom\0\0\x02\0isom");
    let cases: Vec<Vec<u8>> = vec![
        vec![],
        ftyp.clone(),
        [ftyp.clone(), bx(b"moov", &[])].concat(),
        [ftyp.clone(), bx(b"moov", &bx(b"trak", &[]))].concat(),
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
            bx(b"moov", &bx(b"trak", &bx(b"mdia", &bx(b"hdlr", &[0; 12])))),
        ]
        .concat(),
    ];
    for c in &cases {
        assert!(read_mp4_info(c).is_err());
        assert!(read_h264_access_units(c).is_err());
    }
    // A real file whose stsz claims u32::MAX samples of a fixed size: must error
    // quickly (sample lies beyond the file), not loop or allocate 16 GiB.
    let mut mp4 = encode_scene(64, 48, 120, 5);
    let p = mp4.windows(4).position(|w| w == b"stsz").unwrap();
    mp4[p + 8..p + 12].copy_from_slice(&1000u32.to_be_bytes()); // uniform size
    mp4[p + 12..p + 16].copy_from_slice(&u32::MAX.to_be_bytes()); // count
    let t = std::time::Instant::now();
    assert!(read_mp4_info(&mp4).is_err());
    assert!(t.elapsed().as_secs() < 2);
}
