use crate::util::mp4::{encode_scene, read_video, render_frame, top_level_boxes};
use mocap_interp::video::mp4::{EncoderOptions, Mp4Encoder, VideoError};
use mp4parse::CodecType;
use openh264::decoder::Decoder;
use openh264::formats::{RgbSliceU8, YUVBuffer, YUVSource};

#[test]
fn encodes_240_frames_640x480_at_120fps() {
    let mp4 = encode_scene(640, 480, 120, 240);
    let video = read_video(&mp4).expect("valid mp4");
    println!(
        "240 frames -> {} bytes, {}x{} {:?}, {} ticks at {}/s, keyframes {:?}",
        mp4.len(),
        video.width,
        video.height,
        video.codec,
        video.duration,
        video.timescale,
        video.sync_samples
    );
    assert_eq!(video.frames(), 240);
    assert_eq!((video.width, video.height), (640, 480));
    assert_eq!(video.codec, CodecType::H264);
    assert_eq!(video.timescale, 90_000);
    assert_eq!(video.duration, 180_000); // 240 * 750 ticks
    assert_eq!(video.duration_secs(), 2.0);
    // 120 fps: frame i is shown from i/120 s to (i+1)/120 s.
    for (i, &time) in video.sample_times.iter().enumerate() {
        assert_eq!(time, (i as i64 * 750, (i as i64 + 1) * 750), "frame {i}");
    }
    assert_eq!(video.avc_profile, 66, "Baseline");
    assert_eq!(video.avc_level, 32, "level 3.2 covers 640x480@120");
    // One IDR per second by default.
    assert_eq!(video.sync_samples, [1, 121]);
    // ftyp first, and moov before mdat (fast start: playback starts before
    // the whole file has arrived).
    assert_eq!(
        top_level_boxes(&mp4).unwrap(),
        [*b"ftyp", *b"moov", *b"mdat"],
        "moov must precede mdat for progressive playback"
    );
}

fn psnr(a: &[u8], b: &[u8]) -> f64 {
    let mse = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum::<f64>()
        / a.len() as f64;
    if mse == 0.0 {
        99.0
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    }
}

/// Decodes the MP4's samples again and compares luma with the source frames;
/// returns (average, minimum) PSNR in dB.
fn round_trip_psnr(hard: bool) -> (f64, f64, usize) {
    let (w, h, n) = (640u32, 480u32, 240u32);
    let mut enc = Mp4Encoder::new(w, h, 120).unwrap();
    let mut rgb = Vec::new();
    for t in 0..n {
        if hard {
            crate::util::mp4::render_hard_frame(w, h, t, &mut rgb)
        } else {
            render_frame(w, h, t, &mut rgb)
        }
        enc.push_rgb(&rgb).unwrap();
    }
    let mp4 = enc.finish().unwrap();
    let aus = read_video(&mp4).expect("samples").access_units;
    assert_eq!(aus.len(), n as usize);
    let mut dec = Decoder::new().unwrap();
    let mut rgb = Vec::new();
    let (mut sum, mut min, mut count) = (0.0, f64::MAX, 0u32);
    for (i, au) in aus.iter().enumerate() {
        let Some(yuv) = dec.decode(au).expect("decodes") else {
            continue;
        };
        assert_eq!(yuv.dimensions(), (w as usize, h as usize));
        if hard {
            crate::util::mp4::render_hard_frame(w, h, i as u32, &mut rgb)
        } else {
            render_frame(w, h, i as u32, &mut rgb)
        }
        let src = YUVBuffer::from_rgb8_source(RgbSliceU8::new(&rgb, (w as usize, h as usize)));
        let stride = yuv.strides().0;
        let mut got = Vec::with_capacity((w * h) as usize);
        for row in 0..h as usize {
            got.extend_from_slice(&yuv.y()[row * stride..row * stride + w as usize]);
        }
        let p = psnr(&got, src.y());
        sum += p;
        min = min.min(p);
        count += 1;
    }
    let avg = sum / count as f64;
    println!(
        "{} scene: {} bytes for {n} frames, decoded {count}, luma PSNR avg {avg:.2} dB, min {min:.2} dB",
        if hard { "hard" } else { "simple" },
        mp4.len()
    );
    assert_eq!(count, n, "every sample decodes to a picture");
    (avg, min, mp4.len())
}

#[test]
fn round_trip_decode_quality() {
    let (avg, min, _) = round_trip_psnr(false);
    assert!(
        avg > 40.0 && min > 35.0,
        "quality too low: avg {avg:.2} min {min:.2}"
    );
}

/// Pathological content (scrolling white-noise texture, very expensive IDRs):
/// rate control must hold the 1.2 Mbit/s target; quality degrades gracefully.
#[test]
fn round_trip_decode_quality_hard_scene() {
    let (avg, min, bytes) = round_trip_psnr(true);
    let budget = 1_200_000 / 8 * 2; // 2 s at the default bitrate
    assert!(bytes < budget * 13 / 10, "{bytes} bytes vs budget {budget}");
    assert!(
        avg > 26.0 && min > 24.0,
        "quality too low: avg {avg:.2} min {min:.2}"
    );
}

#[test]
fn timing_at_other_frame_rates() {
    for (fps, frames) in [(30u32, 45u32), (25, 50), (60, 30), (7, 14)] {
        let mp4 = encode_scene(320, 240, fps, frames);
        let video = read_video(&mp4).unwrap();
        assert_eq!(video.frames(), frames as usize);
        let secs = video.duration_secs();
        let want = frames as f64 / fps as f64;
        assert!(
            (secs - want).abs() < 2.0 / video.timescale as f64,
            "{fps} fps: {secs} vs {want}"
        );
        // Each frame starts within a tick of i / fps and lasts 1 / fps.
        let tick = 1.0 / video.timescale as f64;
        for (i, &(start, end)) in video.sample_times.iter().enumerate() {
            let (start, end) = (start as f64 * tick, end as f64 * tick);
            assert!(
                (start - i as f64 / fps as f64).abs() <= tick,
                "{fps} fps, frame {i}"
            );
            assert!(
                (end - start - 1.0 / fps as f64).abs() <= tick,
                "{fps} fps, frame {i}"
            );
        }
        assert_eq!(video.sync_samples[0], 1);
    }
}

#[test]
fn custom_keyframe_interval() {
    let opts = EncoderOptions {
        keyframe_interval: 50,
        ..EncoderOptions::default_for(320, 240, 120)
    };
    let mut enc = Mp4Encoder::with_options(320, 240, 120, opts).unwrap();
    let mut buf = Vec::new();
    for t in 0..200 {
        render_frame(320, 240, t, &mut buf);
        enc.push_rgb(&buf).unwrap();
    }
    let video = read_video(&enc.finish().unwrap()).unwrap();
    assert_eq!(video.sync_samples, [1, 51, 101, 151]);
}

#[test]
fn single_frame_and_small_sizes() {
    for (w, h) in [
        (16u32, 16u32),
        (18, 16),
        (16, 18),
        (34, 22),
        (1366, 768),
        (1920, 1080),
    ] {
        let mut enc = Mp4Encoder::new(w, h, 120).unwrap();
        let mut buf = Vec::new();
        for t in 0..3 {
            render_frame(w, h, t, &mut buf);
            enc.push_rgb(&buf)
                .unwrap_or_else(|e| panic!("{w}x{h}: {e}"));
        }
        let video = read_video(&enc.finish().unwrap()).unwrap();
        assert_eq!((video.width, video.height, video.frames()), (w, h, 3));
        assert_eq!(video.duration, 3 * 750);
    }
    // One frame: valid file, but muxide gives the lone sample a 1-tick duration.
    let mut enc = Mp4Encoder::new(64, 48, 120).unwrap();
    enc.push_rgb(&vec![255; 64 * 48 * 3]).unwrap();
    let video = read_video(&enc.finish().unwrap()).unwrap();
    assert_eq!(video.frames(), 1);
    assert_eq!(video.duration, 1);
}

#[test]
fn invalid_construction_is_an_error() {
    for (w, h) in [
        (641, 480),
        (640, 481),
        (1, 1),
        (2, 2),
        (14, 480),
        (640, 14),
        (0, 480),
        (640, 0),
        (0, 0),
        (3842, 2160),
        (3840, 2162),
        (u32::MAX - 1, 2),
        (u32::MAX, u32::MAX),
    ] {
        match Mp4Encoder::new(w, h, 120) {
            Err(VideoError::InvalidDimensions { .. }) => {}
            other => panic!("{w}x{h}: expected InvalidDimensions, got {other:?}"),
        }
    }
    // Portrait within limits is fine.
    assert!(Mp4Encoder::new(2160, 3840, 30).is_ok());
    for fps in [0, 1001, u32::MAX] {
        assert!(matches!(
            Mp4Encoder::new(640, 480, fps),
            Err(VideoError::InvalidFrameRate(_))
        ));
    }
    // A zero bitrate, and a zero keyframe interval.
    for (bitrate_bps, keyframe_interval) in [(0, 120), (1_000_000, 0)] {
        let bad = EncoderOptions {
            bitrate_bps,
            keyframe_interval,
        };
        assert!(matches!(
            Mp4Encoder::with_options(640, 480, 120, bad),
            Err(VideoError::InvalidOption(_))
        ));
    }
}

#[test]
fn wrong_buffer_length_is_an_error_and_recoverable() {
    let mut enc = Mp4Encoder::new(64, 48, 120).unwrap();
    let good = 64 * 48 * 3;
    for len in [0, 1, good - 1, good + 1, good * 2, 64 * 48 * 4] {
        match enc.push_rgb(&vec![0u8; len]) {
            Err(VideoError::WrongFrameSize { expected, actual }) => {
                assert_eq!((expected, actual), (good, len));
            }
            other => panic!("len {len}: {other:?}"),
        }
    }
    assert_eq!(enc.frames_pushed(), 0);
    // Rejected frames leave the encoder usable.
    enc.push_rgb(&vec![128u8; good]).unwrap();
    enc.push_rgb(&vec![200u8; good]).unwrap();
    let video = read_video(&enc.finish().unwrap()).unwrap();
    assert_eq!(video.frames(), 2);
}

#[test]
fn zero_frames_is_an_error() {
    let enc = Mp4Encoder::new(640, 480, 120).unwrap();
    assert!(matches!(enc.finish(), Err(VideoError::NoFrames)));
    // Also after only rejected pushes.
    let mut enc = Mp4Encoder::new(640, 480, 120).unwrap();
    assert!(enc.push_rgb(&[1, 2, 3]).is_err());
    assert!(matches!(enc.finish(), Err(VideoError::NoFrames)));
}

/// The production case: 3261 frames of 640x480 at 120 fps must fit in 5 MB.
/// Prints size and throughput (run with --nocapture to see them).
#[test]
fn size_budget_3261_frames() {
    let (w, h, n) = (640u32, 480u32, 3261u32);
    let mut enc = Mp4Encoder::new(w, h, 120).unwrap();
    let mut buf = Vec::new();
    let mut encode_time = std::time::Duration::ZERO;
    for t in 0..n {
        render_frame(w, h, t, &mut buf);
        let t0 = std::time::Instant::now();
        enc.push_rgb(&buf).unwrap();
        encode_time += t0.elapsed();
    }
    let t0 = std::time::Instant::now();
    let mp4 = enc.finish().unwrap();
    encode_time += t0.elapsed();
    let video = read_video(&mp4).unwrap();
    println!(
        "3261 frames: {} bytes ({:.2} MB), {:.3} s, {} keyframes, encode {:.1} frames/s",
        mp4.len(),
        mp4.len() as f64 / 1e6,
        video.duration_secs(),
        video.sync_samples.len(),
        n as f64 / encode_time.as_secs_f64()
    );
    assert_eq!(video.frames(), n as usize);
    assert_eq!(video.duration, n as u64 * 750);
    assert!(mp4.len() <= 5_000_000, "{} bytes > 5 MB", mp4.len());
    // Seekable: no gap between sync samples longer than 2 s (240 frames).
    let mut prev = 1;
    assert_eq!(video.sync_samples[0], prev);
    for &s in video.sync_samples.iter().skip(1).chain([n + 1].iter()) {
        assert!(s - prev <= 240, "keyframe gap {prev}->{s}");
        prev = s;
    }
}
