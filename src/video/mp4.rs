//! RGB frames → browser-playable H.264 MP4.
//! (Written as a self-contained module; [`super`] feeds it rendered frames.)
//!
//! [`Mp4Encoder`] takes RGB8 frames (row-major, no padding, `width * height * 3`
//! bytes each), converts them to YUV 4:2:0 (BT.601, limited range, using
//! `openh264`'s RGB→YUV converter), encodes them to H.264 Constrained Baseline
//! with OpenH264 (built from bundled source by the `openh264` crate) and muxes
//! them with `muxide` into a single progressive, fast-start MP4 (`ftyp`,
//! `moov`, `mdat`; `avc1` sample entry with `avcC`, 90 kHz media timescale).
//! Frame *i* is presented at `i / fps` seconds (exact whenever `fps` divides
//! 90000, e.g. 24/25/30/60/120; otherwise rounded to the nearest 1/90000 s
//! tick). IDR keyframes are inserted every second by default (configurable
//! through [`EncoderOptions`]) so browsers can seek.
//!
//! Nothing in here panics on bad input: wrong sizes, odd dimensions and zero
//! frames come back as [`VideoError`]. Reading MP4s back is the tests' job
//! (`tests/mp4_common`, through the `mp4parse` demuxer).
//!
//! Rate control: OpenH264 clamps its internal frame rate to 60 fps, so above
//! 60 fps the configured bitrate is scaled by `60 / fps` to make the *real*
//! bitrate match [`EncoderOptions::bitrate_bps`]. OpenH264's log is kept to
//! errors, so the warning it gives for frame skipping being off (on purpose:
//! every pushed frame becomes exactly one MP4 sample) never reaches stderr.
//!
//! Known limitation: MP4 sample durations are derived from timestamp deltas
//! by `muxide`, so a file with exactly **one** frame gets a duration of
//! one tick (1/90000 s) rather than `1/fps`. Two or more frames are timed exactly.

use muxide::api::{Muxer, MuxerBuilder, VideoCodec};
use openh264::OpenH264API;
use openh264::Timestamp;
use openh264::encoder::{
    BitRate, Complexity, Encoder, EncoderConfig, FrameRate, FrameType, IntraFramePeriod, Level,
    Profile, QpRange, RateControlMode, SpsPpsStrategy, UsageType, VuiConfig,
};
use openh264::formats::{RgbSliceU8, YUVBuffer};

/// Lowers OpenH264's log to errors before it first speaks. The encoder
/// initialises at the first frame and then warns, on stderr, about settings
/// chosen on purpose ("bEnableFrameSkip = 0": frame skipping is off so that
/// every pushed frame becomes one MP4 sample). Errors still print, and a
/// failed call still returns its error code.
fn keep_encoder_log_to_errors(encoder: &mut Encoder) {
    let mut level = openh264_sys2::WELS_LOG_ERROR as std::ffi::c_int;
    // SAFETY: the trace level is one of the options OpenH264 accepts before
    // initialisation; it reads one int through the pointer during the call.
    unsafe {
        encoder.raw_api().set_option(
            openh264_sys2::ENCODER_OPTION_TRACE_LEVEL,
            std::ptr::addr_of_mut!(level).cast(),
        );
    }
}

/// Largest width (or height, for portrait video) OpenH264 accepts.
pub const MAX_LONG_SIDE: u32 = 3840;
/// Largest height (or width, for portrait video) OpenH264 accepts.
pub const MAX_SHORT_SIDE: u32 = 2160;
/// Smallest width/height OpenH264 encodes (smaller frames fail in `EncodeFrame`).
pub const MIN_SIDE: u32 = 16;
/// Highest frame rate accepted by [`Mp4Encoder::new`].
pub const MAX_FPS: u32 = 1000;

/// OpenH264 clamps its rate-control frame rate to this value (`MAX_FRAME_RATE`
/// in `wels_const.h`); bit budgets per frame are computed from the clamped rate.
const OPENH264_MAX_RC_FPS: u32 = 60;

/// Everything that can go wrong while encoding an MP4.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VideoError {
    /// Width/height are odd, below [`MIN_SIDE`], or larger than the encoder supports.
    #[error("invalid video size {width}x{height}: {reason}")]
    InvalidDimensions {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// Frame rate is zero or above [`MAX_FPS`].
    #[error("invalid frame rate {0} fps: must be between 1 and {MAX_FPS}")]
    InvalidFrameRate(u32),
    /// An [`EncoderOptions`] field is out of range.
    #[error("invalid encoder option: {0}")]
    InvalidOption(&'static str),
    /// A pushed frame did not have `width * height * 3` bytes.
    #[error("RGB frame has {actual} bytes, expected {expected} (width * height * 3)")]
    WrongFrameSize {
        /// `width * height * 3`.
        expected: usize,
        /// Length of the slice that was passed.
        actual: usize,
    },
    /// [`Mp4Encoder::finish`] was called before any frame was pushed.
    #[error("no frames were pushed; an MP4 needs at least one frame")]
    NoFrames,
    /// More frames than the MP4 sample tables (u32) can hold.
    #[error("too many frames for one MP4 track")]
    TooManyFrames,
    /// OpenH264 reported an error.
    #[error("H.264 encoder error: {0}")]
    Encoder(String),
    /// muxide reported an error.
    #[error("MP4 muxer error: {0}")]
    Muxer(String),
}

/// Tuning knobs for [`Mp4Encoder::with_options`].
///
/// [`EncoderOptions::default_for`] gives the values [`Mp4Encoder::new`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EncoderOptions {
    /// Target average bitrate of the H.264 stream, in bits per second of
    /// *real* (presentation) time. Must be at least 10 000.
    pub bitrate_bps: u32,
    /// Distance between IDR keyframes, in frames. Must be at least 1.
    pub keyframe_interval: u32,
}

impl EncoderOptions {
    /// Default bitrate for 640×480: 1.2 Mbit/s. A 3261-frame (27.2 s) clip at
    /// 120 fps then stays near 4 MB, leaving headroom below a 5 MB budget.
    pub const DEFAULT_BITRATE_640X480: u32 = 1_200_000;

    /// Defaults for a given size and frame rate: bitrate scaled by pixel count
    /// from [`Self::DEFAULT_BITRATE_640X480`] (independent of fps, so doubling
    /// fps does not double the file), and one keyframe per second.
    #[must_use]
    pub fn default_for(width: u32, height: u32, frames_per_second: u32) -> Self {
        let pixels = u64::from(width) * u64::from(height);
        let scaled = u64::from(Self::DEFAULT_BITRATE_640X480) * pixels / (640 * 480);
        let bitrate_bps = scaled.clamp(100_000, 50_000_000) as u32;
        Self {
            bitrate_bps,
            keyframe_interval: frames_per_second.max(1),
        }
    }
}

/// Encodes frames (RGB8, row-major, no padding, `width * height * 3` bytes
/// each) to H.264 and muxes them into an in-memory MP4.
///
/// ```no_run
/// # fn main() -> Result<(), mocap_interp::video::mp4::VideoError> {
/// let mut enc = mocap_interp::video::mp4::Mp4Encoder::new(640, 480, 120)?;
/// let frame = vec![255u8; 640 * 480 * 3];
/// for _ in 0..240 {
///     enc.push_rgb(&frame)?;
/// }
/// let mp4: Vec<u8> = enc.finish()?;
/// # let _ = mp4; Ok(()) }
/// ```
pub struct Mp4Encoder {
    width: u32,
    height: u32,
    fps: u32,
    encoder: Encoder,
    yuv: YUVBuffer,
    muxer: Muxer<Vec<u8>>,
    /// Frames accepted so far (also the index of the next frame).
    frames_pushed: u64,
    /// Samples actually handed to the muxer (OpenH264 may skip a frame).
    samples_written: u64,
    /// Reused Annex B buffer for one encoded frame.
    annexb: Vec<u8>,
}

impl std::fmt::Debug for Mp4Encoder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mp4Encoder")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("fps", &self.fps)
            .field("frames_pushed", &self.frames_pushed)
            .field("samples_written", &self.samples_written)
            .finish_non_exhaustive()
    }
}

impl Mp4Encoder {
    /// Creates an encoder with [`EncoderOptions::default_for`] settings.
    ///
    /// `width` and `height` must be even, at least [`MIN_SIDE`] and within
    /// [`MAX_LONG_SIDE`]×[`MAX_SHORT_SIDE`] (either orientation);
    /// `frames_per_second` must be in `1..=MAX_FPS`.
    pub fn new(width: u32, height: u32, frames_per_second: u32) -> Result<Self, VideoError> {
        Self::with_options(
            width,
            height,
            frames_per_second,
            EncoderOptions::default_for(width, height, frames_per_second),
        )
    }

    /// Creates an encoder with explicit [`EncoderOptions`].
    pub fn with_options(
        width: u32,
        height: u32,
        frames_per_second: u32,
        options: EncoderOptions,
    ) -> Result<Self, VideoError> {
        validate_dimensions(width, height)?;
        if frames_per_second == 0 || frames_per_second > MAX_FPS {
            return Err(VideoError::InvalidFrameRate(frames_per_second));
        }
        if options.bitrate_bps < 10_000 {
            return Err(VideoError::InvalidOption(
                "bitrate_bps must be at least 10000",
            ));
        }
        if options.keyframe_interval == 0 {
            return Err(VideoError::InvalidOption(
                "keyframe_interval must be at least 1",
            ));
        }

        // OpenH264 budgets bits per frame as bitrate / min(fps, 60). Above 60
        // fps, scale the configured bitrate down so the *real* bitrate matches
        // the request (otherwise 120 fps output would be twice as large).
        let rc_fps = frames_per_second.min(OPENH264_MAX_RC_FPS);
        let encoder_bitrate = (u64::from(options.bitrate_bps) * u64::from(rc_fps)
            / u64::from(frames_per_second))
        .max(1) as u32;

        let config = EncoderConfig::new()
            .profile(Profile::Baseline)
            .level(pick_level(
                width,
                height,
                frames_per_second,
                options.bitrate_bps,
            ))
            .usage_type(UsageType::CameraVideoRealTime)
            .rate_control_mode(RateControlMode::Bitrate)
            .bitrate(BitRate::from_bps(encoder_bitrate))
            .max_frame_rate(FrameRate::from_hz(frames_per_second as f32))
            // Never drop frames: every pushed frame must become one MP4 sample.
            .skip_frames(false)
            .intra_frame_period(IntraFramePeriod::from_num_frames(options.keyframe_interval))
            .sps_pps_strategy(SpsPpsStrategy::ConstantId)
            .complexity(Complexity::Medium)
            // Floor the QP so flat synthetic scenes don't waste bits on
            // invisible detail; cap it so quality never collapses.
            .qp(QpRange::new(12, 42))
            // Scene-change detection inserts extra IDRs on noisy content and
            // then overshoots the bitrate; periodic IDRs already give seek points.
            .scene_change_detect(false)
            .adaptive_quantization(true)
            .background_detection(true)
            .vui(VuiConfig::bt601())
            .num_threads(0);
        let mut encoder = Encoder::with_api_config(OpenH264API::from_source(), config)
            .map_err(|e| VideoError::Encoder(e.to_string()))?;
        keep_encoder_log_to_errors(&mut encoder);

        let muxer = MuxerBuilder::new(Vec::new())
            .video(
                VideoCodec::H264,
                width,
                height,
                f64::from(frames_per_second),
            )
            .with_fast_start(true)
            .build()
            .map_err(|e| VideoError::Muxer(e.to_string()))?;

        Ok(Self {
            width,
            height,
            fps: frames_per_second,
            encoder,
            // Dimensions were validated as even, so this cannot panic.
            yuv: YUVBuffer::new(width as usize, height as usize),
            muxer,
            frames_pushed: 0,
            samples_written: 0,
            annexb: Vec::new(),
        })
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Frame rate given at construction.
    #[must_use]
    pub fn frames_per_second(&self) -> u32 {
        self.fps
    }

    /// Number of frames accepted so far.
    #[must_use]
    pub fn frames_pushed(&self) -> u64 {
        self.frames_pushed
    }

    /// Bytes one frame must have: `width * height * 3`.
    #[must_use]
    pub fn frame_len(&self) -> usize {
        self.width as usize * self.height as usize * 3
    }

    /// Encodes one RGB8 frame (`width * height * 3` bytes, row-major, no
    /// padding). It is shown at `frames_pushed() / fps` seconds.
    pub fn push_rgb(&mut self, rgb: &[u8]) -> Result<(), VideoError> {
        let expected = self.frame_len();
        if rgb.len() != expected {
            return Err(VideoError::WrongFrameSize {
                expected,
                actual: rgb.len(),
            });
        }
        if self.frames_pushed >= u64::from(u32::MAX) {
            return Err(VideoError::TooManyFrames);
        }
        let index = self.frames_pushed;

        // Length and even dimensions were checked, so neither call can panic.
        self.yuv.read_rgb8(RgbSliceU8::new(
            rgb,
            (self.width as usize, self.height as usize),
        ));
        let millis = index * 1000 / u64::from(self.fps);
        let bitstream = self
            .encoder
            .encode_at(&self.yuv, Timestamp::from_millis(millis))
            .map_err(|e| VideoError::Encoder(e.to_string()))?;
        let frame_type = bitstream.frame_type();
        self.annexb.clear();
        bitstream.write_vec(&mut self.annexb);
        self.frames_pushed += 1;

        if self.annexb.is_empty() || frame_type == FrameType::Skip {
            // Frame skipping is disabled, so this should not happen; if it does,
            // the previous frame simply stays on screen longer (timing of later
            // frames is unaffected because PTS comes from the frame index).
            return Ok(());
        }
        if frame_type == FrameType::Invalid {
            return Err(VideoError::Encoder(format!(
                "OpenH264 returned an invalid frame for frame {index}"
            )));
        }
        let is_keyframe = frame_type == FrameType::IDR;
        let pts = index as f64 / f64::from(self.fps);
        self.muxer
            .write_video(pts, &self.annexb, is_keyframe)
            .map_err(|e| VideoError::Muxer(e.to_string()))?;
        self.samples_written += 1;
        Ok(())
    }

    /// Finalises the MP4 and returns the complete file bytes.
    ///
    /// Errors with [`VideoError::NoFrames`] if nothing was pushed.
    pub fn finish(mut self) -> Result<Vec<u8>, VideoError> {
        if self.frames_pushed == 0 || self.samples_written == 0 {
            return Err(VideoError::NoFrames);
        }
        self.muxer
            .finish_in_place()
            .map_err(|e| VideoError::Muxer(e.to_string()))?;
        Ok(self.muxer.into_writer())
    }
}

fn validate_dimensions(width: u32, height: u32) -> Result<(), VideoError> {
    let err = |reason| {
        Err(VideoError::InvalidDimensions {
            width,
            height,
            reason,
        })
    };
    if width == 0 || height == 0 {
        return err("width and height must be non-zero");
    }
    if width < MIN_SIDE || height < MIN_SIDE {
        return err("width and height must be at least 16 (OpenH264 limit)");
    }
    if (width | height) & 1 != 0 {
        return err("width and height must be even (YUV 4:2:0)");
    }
    if width.max(height) > MAX_LONG_SIDE || width.min(height) > MAX_SHORT_SIDE {
        return err("larger than 3840x2160 (or 2160x3840), the OpenH264 limit");
    }
    Ok(())
}

/// Smallest H.264 level (Table A-1) whose frame size, macroblock rate and
/// bitrate limits cover the stream. OpenH264 would otherwise derive the level
/// from its clamped 60 fps rate and under-signal it for 120 fps video.
fn pick_level(width: u32, height: u32, fps: u32, bitrate_bps: u32) -> Level {
    // (level, MaxMBPS, MaxFS, MaxBR in kbit/s for Baseline/Main)
    const TABLE: [(Level, u64, u64, u64); 16] = [
        (Level::Level_1_0, 1_485, 99, 64),
        (Level::Level_1_1, 3_000, 396, 192),
        (Level::Level_1_2, 6_000, 396, 384),
        (Level::Level_1_3, 11_880, 396, 768),
        (Level::Level_2_0, 11_880, 396, 2_000),
        (Level::Level_2_1, 19_800, 792, 4_000),
        (Level::Level_2_2, 20_250, 1_620, 4_000),
        (Level::Level_3_0, 40_500, 1_620, 10_000),
        (Level::Level_3_1, 108_000, 3_600, 14_000),
        (Level::Level_3_2, 216_000, 5_120, 20_000),
        (Level::Level_4_0, 245_760, 8_192, 20_000),
        (Level::Level_4_1, 245_760, 8_192, 50_000),
        (Level::Level_4_2, 522_240, 8_704, 50_000),
        (Level::Level_5_0, 589_824, 22_080, 135_000),
        (Level::Level_5_1, 983_040, 36_864, 240_000),
        (Level::Level_5_2, 2_073_600, 36_864, 240_000),
    ];
    let w_mb = u64::from(width.div_ceil(16));
    let h_mb = u64::from(height.div_ceil(16));
    let frame_mbs = w_mb * h_mb;
    let mbps = frame_mbs * u64::from(fps);
    for (level, max_mbps, max_fs, max_br_kbps) in TABLE {
        if frame_mbs <= max_fs
            && w_mb * w_mb <= 8 * max_fs
            && h_mb * h_mb <= 8 * max_fs
            && mbps <= max_mbps
            && u64::from(bitrate_bps) <= max_br_kbps * 1000
        {
            return level;
        }
    }
    // Beyond level 5.2 (e.g. 4K at 120 fps): signal the highest level;
    // software decoders in browsers do not enforce it.
    Level::Level_5_2
}

#[cfg(test)]
mod unit_tests {
    use super::*;

    #[test]
    fn level_for_640x480_at_120fps_is_3_2() {
        assert!(matches!(
            pick_level(640, 480, 120, 1_200_000),
            Level::Level_3_2
        ));
        assert!(matches!(
            pick_level(640, 480, 30, 1_200_000),
            Level::Level_3_0
        ));
        assert!(matches!(
            pick_level(3840, 2160, 120, 20_000_000),
            Level::Level_5_2
        ));
    }
}
