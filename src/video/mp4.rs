//! RGB frames → browser-playable H.264 MP4, plus a small MP4 reader to check the result.
//! (Written as a self-contained module; [`super`] feeds it rendered frames.)
//!
//! This module owns two things:
//!
//! * **Writing**: [`Mp4Encoder`] takes RGB8 frames (row-major, no padding,
//!   `width * height * 3` bytes each), converts them to YUV 4:2:0 (BT.601,
//!   limited range, using `openh264`'s RGB→YUV converter), encodes them to
//!   H.264 Constrained Baseline with OpenH264 (built from bundled source by the
//!   `openh264` crate) and muxes them with `muxide` into a single
//!   progressive, fast-start MP4 (`ftyp`, `moov`, `mdat`; `avc1` sample
//!   entry with `avcC`, 90 kHz media timescale). Frame *i* is presented at
//!   `i / fps` seconds (exact whenever `fps` divides 90000, e.g. 24/25/30/60/120;
//!   otherwise rounded to the nearest 1/90000 s tick). IDR keyframes are inserted every second by default (configurable through
//!   [`EncoderOptions`]) so browsers can seek.
//! * **Reading (for tests and sanity checks)**: [`read_mp4_info`] walks the
//!   ISO-BMFF box tree (`ftyp`/`moov`/`trak`/`mdia`/`mdhd`/`hdlr`/`minf`/
//!   `stbl`/`stsd`/`stsz`/`stsc`/`stco`/`stss`) of the first video track and
//!   reports frame count, size, codec fourcc and timing. [`read_h264_access_units`]
//!   additionally returns the track's samples as Annex B access units, which lets
//!   tests decode the file again.
//!
//! Nothing in here panics on bad input: wrong sizes, odd dimensions, zero
//! frames, truncated or garbage MP4 bytes all come back as [`VideoError`].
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

/// Everything that can go wrong while encoding or reading an MP4.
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
    /// The bytes given to the reader are not a well-formed MP4 (or not one
    /// this reader understands).
    #[error("malformed MP4: {0}")]
    Malformed(String),
}

fn malformed(msg: impl Into<String>) -> VideoError {
    VideoError::Malformed(msg.into())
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

// ---------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------

/// What a small ISO-BMFF box walker reads back from an MP4 (first video track).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mp4Info {
    /// Number of samples (frames), from `stsz`.
    pub video_frames: u32,
    /// Width from the visual sample entry.
    pub width: u32,
    /// Height from the visual sample entry.
    pub height: u32,
    /// Sample entry fourcc, e.g. `"avc1"`.
    pub codec: String,
    /// Media timescale (ticks per second), from `mdhd`.
    pub timescale: u32,
    /// Media duration in `timescale` units, from `mdhd`.
    pub duration: u64,
    /// 1-based sample numbers of sync samples (keyframes) from `stss`;
    /// `None` if the track has no `stss` (then every sample is a sync sample).
    pub sync_samples: Option<Vec<u32>>,
    /// `AVCProfileIndication` from `avcC` (66 = Baseline, 77 = Main, 100 = High),
    /// if the sample entry has an `avcC`.
    pub avc_profile: Option<u8>,
    /// `AVCLevelIndication` from `avcC` (e.g. 32 = level 3.2).
    pub avc_level: Option<u8>,
}

impl Mp4Info {
    /// Duration in seconds (`duration / timescale`).
    #[must_use]
    pub fn duration_secs(&self) -> f64 {
        self.duration as f64 / f64::from(self.timescale)
    }
}

/// Walks `ftyp`/`moov`/`trak`/`mdia`/`mdhd`/`minf`/`stbl`/`stsd`/`stsz` (and
/// `hdlr`, `stsc`, `stco`/`co64`, `stss`, `avcC`) of the first video track.
///
/// Besides parsing the headers it checks that the whole top-level box
/// structure is intact and that every sample's bytes lie inside `bytes`, so a
/// truncated file is reported as an error. Never panics.
pub fn read_mp4_info(bytes: &[u8]) -> Result<Mp4Info, VideoError> {
    let track = parse_video_track(bytes)?;
    // Validate the sample table against the file without keeping the ranges.
    for_each_sample(&track, bytes.len() as u64, |_, _| Ok(()))?;
    Ok(track.info)
}

/// Returns every sample of the first video track as an H.264 Annex B access
/// unit (start-code prefixed NAL units), in decode order. The SPS/PPS from
/// `avcC` are prepended to the first access unit, so the result can be fed
/// straight into a decoder. Intended for verification and tests.
pub fn read_h264_access_units(bytes: &[u8]) -> Result<Vec<Vec<u8>>, VideoError> {
    let track = parse_video_track(bytes)?;
    let avcc = track
        .avcc
        .ok_or_else(|| malformed("sample entry has no avcC box"))?;
    let avcc = parse_avcc(avcc)?;
    let mut out: Vec<Vec<u8>> = Vec::new();
    for_each_sample(&track, bytes.len() as u64, |offset, size| {
        // Ranges were bounds-checked by for_each_sample.
        let sample = &bytes[offset as usize..offset as usize + size as usize];
        let mut au = Vec::with_capacity(sample.len() + 16);
        if out.is_empty() {
            for ps in avcc.sps.iter().chain(avcc.pps.iter()) {
                au.extend_from_slice(&[0, 0, 0, 1]);
                au.extend_from_slice(ps);
            }
        }
        let mut rest = sample;
        while !rest.is_empty() {
            if rest.len() < avcc.length_size {
                return Err(malformed("truncated NAL length prefix in sample"));
            }
            let mut len = 0usize;
            for &b in &rest[..avcc.length_size] {
                len = (len << 8) | usize::from(b);
            }
            rest = &rest[avcc.length_size..];
            if len > rest.len() {
                return Err(malformed("NAL unit overruns its sample"));
            }
            au.extend_from_slice(&[0, 0, 0, 1]);
            au.extend_from_slice(&rest[..len]);
            rest = &rest[len..];
        }
        out.push(au);
        Ok(())
    })?;
    Ok(out)
}

/// One box: its fourcc and payload (bytes after the header).
#[derive(Clone, Copy)]
struct Mp4Box<'a> {
    kind: [u8; 4],
    payload: &'a [u8],
}

/// Iterates the boxes laid out back to back in `data`; yields an error (and
/// then stops) at the first malformed or truncated box.
struct BoxIter<'a> {
    data: &'a [u8],
    pos: usize,
}

fn boxes(data: &[u8]) -> BoxIter<'_> {
    BoxIter { data, pos: 0 }
}

impl<'a> Iterator for BoxIter<'a> {
    type Item = Result<Mp4Box<'a>, VideoError>;

    fn next(&mut self) -> Option<Self::Item> {
        let rest = self.data.get(self.pos..)?;
        if rest.is_empty() {
            return None;
        }
        let result = parse_box_header(rest);
        match &result {
            Ok((_, total)) => self.pos += *total,
            Err(_) => self.pos = self.data.len(),
        }
        Some(result.map(|(b, _)| b))
    }
}

/// Parses the box at the start of `rest`; returns it and its total size.
fn parse_box_header(rest: &[u8]) -> Result<(Mp4Box<'_>, usize), VideoError> {
    if rest.len() < 8 {
        return Err(malformed(format!(
            "truncated box header ({} bytes left)",
            rest.len()
        )));
    }
    let size32 = be_u32(rest, 0)?;
    let kind = fourcc(rest, 4)?;
    let (header, size): (usize, u64) = match size32 {
        0 => (8, rest.len() as u64), // box extends to end of enclosing data
        1 => (
            16,
            be_u64(rest, 8).map_err(|_| malformed("truncated 64-bit box size"))?,
        ),
        n => (8, u64::from(n)),
    };
    if size < header as u64 {
        return Err(malformed(format!(
            "box '{}' has size {size}, smaller than its header",
            fourcc_str(kind)
        )));
    }
    if size > rest.len() as u64 {
        return Err(malformed(format!(
            "box '{}' claims {size} bytes but only {} remain (truncated?)",
            fourcc_str(kind),
            rest.len()
        )));
    }
    let size = size as usize;
    Ok((
        Mp4Box {
            kind,
            payload: &rest[header..size],
        },
        size,
    ))
}

/// First child box of type `kind`; errors if the children are malformed.
fn child<'a>(data: &'a [u8], kind: &[u8; 4]) -> Result<Option<&'a [u8]>, VideoError> {
    for b in boxes(data) {
        let b = b?;
        if &b.kind == kind {
            return Ok(Some(b.payload));
        }
    }
    Ok(None)
}

fn required<'a>(data: &'a [u8], kind: &[u8; 4], parent: &str) -> Result<&'a [u8], VideoError> {
    child(data, kind)?
        .ok_or_else(|| malformed(format!("missing '{}' box in '{parent}'", fourcc_str(*kind))))
}

/// Raw pieces of the video track needed by the public readers.
struct VideoTrack<'a> {
    info: Mp4Info,
    stsz: &'a [u8],
    stsc: &'a [u8],
    /// `stco` (false) or `co64` (true) payload.
    chunk_offsets: (&'a [u8], bool),
    avcc: Option<&'a [u8]>,
}

fn parse_video_track(bytes: &[u8]) -> Result<VideoTrack<'_>, VideoError> {
    // Top level: every box must be well-formed up to EOF; need ftyp and moov.
    let mut ftyp = None;
    let mut moov = None;
    for b in boxes(bytes) {
        let b = b?;
        match &b.kind {
            b"ftyp" if ftyp.is_none() => ftyp = Some(b.payload),
            b"moov" if moov.is_none() => moov = Some(b.payload),
            _ => {}
        }
    }
    let ftyp = ftyp.ok_or_else(|| malformed("no 'ftyp' box"))?;
    if ftyp.len() < 8 {
        return Err(malformed("'ftyp' box too short"));
    }
    let moov = moov.ok_or_else(|| malformed("no 'moov' box"))?;

    for b in boxes(moov) {
        let b = b?;
        if &b.kind != b"trak" {
            continue;
        }
        let mdia = required(b.payload, b"mdia", "trak")?;
        let hdlr = required(mdia, b"hdlr", "mdia")?;
        let handler = fourcc(hdlr, 8).map_err(|_| malformed("'hdlr' box too short"))?;
        if &handler == b"vide" {
            return parse_trak_media(mdia);
        }
    }
    Err(malformed("no video track ('trak' with 'vide' handler)"))
}

fn parse_trak_media(mdia: &[u8]) -> Result<VideoTrack<'_>, VideoError> {
    let mdhd = required(mdia, b"mdhd", "mdia")?;
    let (timescale, duration) = match mdhd.first() {
        Some(0) => (be_u32(mdhd, 12)?, u64::from(be_u32(mdhd, 16)?)),
        Some(1) => (be_u32(mdhd, 20)?, be_u64(mdhd, 24)?),
        Some(v) => return Err(malformed(format!("unsupported 'mdhd' version {v}"))),
        None => return Err(malformed("empty 'mdhd' box")),
    };
    if timescale == 0 {
        return Err(malformed("'mdhd' timescale is zero"));
    }

    let minf = required(mdia, b"minf", "mdia")?;
    let stbl = required(minf, b"stbl", "minf")?;

    // stsd: version/flags, entry_count, then sample entry boxes.
    let stsd = required(stbl, b"stsd", "stbl")?;
    if be_u32(stsd, 4)? == 0 {
        return Err(malformed("'stsd' has no sample entries"));
    }
    let entry = boxes(stsd.get(8..).unwrap_or_default())
        .next()
        .ok_or_else(|| malformed("'stsd' sample entry missing"))??;
    // VisualSampleEntry: 6 reserved, 2 data_reference_index, 16 pre-defined/
    // reserved, then width and height (u16), ... 78 bytes before child boxes.
    const VISUAL_ENTRY_LEN: usize = 78;
    if entry.payload.len() < VISUAL_ENTRY_LEN {
        return Err(malformed("visual sample entry too short"));
    }
    let width = u32::from(be_u16(entry.payload, 24)?);
    let height = u32::from(be_u16(entry.payload, 26)?);
    let codec = fourcc_str(entry.kind);
    let avcc = child(&entry.payload[VISUAL_ENTRY_LEN..], b"avcC")?;
    let (avc_profile, avc_level) = match avcc {
        Some(c) if c.len() >= 4 => (Some(c[1]), Some(c[3])),
        Some(_) => return Err(malformed("'avcC' box too short")),
        None => (None, None),
    };

    let stsz = required(stbl, b"stsz", "stbl")?;
    let sample_size = be_u32(stsz, 4)?;
    let video_frames = be_u32(stsz, 8)?;
    if sample_size == 0 {
        let table_len = u64::from(video_frames) * 4;
        if (stsz.len() as u64) < 12 + table_len {
            return Err(malformed("'stsz' table shorter than its sample count"));
        }
    }

    let stsc = required(stbl, b"stsc", "stbl")?;
    let chunk_offsets = match child(stbl, b"stco")? {
        Some(p) => (p, false),
        None => (
            child(stbl, b"co64")?.ok_or_else(|| malformed("missing 'stco'/'co64' in 'stbl'"))?,
            true,
        ),
    };

    let sync_samples = match child(stbl, b"stss")? {
        None => None,
        Some(stss) => {
            let count = be_u32(stss, 4)?;
            let table = stss
                .get(8..)
                .filter(|t| t.len() as u64 >= u64::from(count) * 4)
                .ok_or_else(|| malformed("'stss' table shorter than its entry count"))?;
            Some(
                table
                    .chunks_exact(4)
                    .take(count as usize)
                    .map(|c| u32::from_be_bytes([c[0], c[1], c[2], c[3]]))
                    .collect(),
            )
        }
    };

    Ok(VideoTrack {
        info: Mp4Info {
            video_frames,
            width,
            height,
            codec,
            timescale,
            duration,
            sync_samples,
            avc_profile,
            avc_level,
        },
        stsz,
        stsc,
        chunk_offsets,
        avcc,
    })
}

/// Calls `f(offset, size)` for every sample of the track in decode order,
/// after checking that the sample lies within a file of `file_len` bytes.
fn for_each_sample(
    track: &VideoTrack<'_>,
    file_len: u64,
    mut f: impl FnMut(u64, u32) -> Result<(), VideoError>,
) -> Result<(), VideoError> {
    let sample_count = track.info.video_frames;
    let uniform_size = be_u32(track.stsz, 4)?;
    let sample_size = |i: u32| -> Result<u32, VideoError> {
        if uniform_size != 0 {
            Ok(uniform_size)
        } else {
            be_u32(track.stsz, 12 + 4 * i as usize)
        }
    };

    let (co, is_64) = track.chunk_offsets;
    let chunk_count = be_u32(co, 4)?;
    let entry_len = if is_64 { 8 } else { 4 };
    if (co.len().saturating_sub(8) as u64) < u64::from(chunk_count) * entry_len {
        return Err(malformed("chunk offset table shorter than its entry count"));
    }
    let chunk_offset = |c: u32| -> Result<u64, VideoError> {
        let at = 8 + c as usize * entry_len as usize;
        if is_64 {
            be_u64(co, at)
        } else {
            be_u32(co, at).map(u64::from)
        }
    };

    let stsc_count = be_u32(track.stsc, 4)?;
    if (track.stsc.len().saturating_sub(8) as u64) < u64::from(stsc_count) * 12 {
        return Err(malformed("'stsc' table shorter than its entry count"));
    }
    let stsc_entry = |i: u32| -> Result<(u32, u32), VideoError> {
        let at = 8 + i as usize * 12;
        Ok((be_u32(track.stsc, at)?, be_u32(track.stsc, at + 4)?))
    };
    if sample_count > 0 && stsc_count == 0 {
        return Err(malformed("'stsc' is empty but the track has samples"));
    }

    let mut sample = 0u32;
    let mut entry = 0u32;
    let mut chunk = 0u32; // 0-based
    while sample < sample_count {
        if chunk >= chunk_count {
            return Err(malformed(
                "sample table refers to more chunks than 'stco' lists",
            ));
        }
        // Advance to the stsc entry covering this chunk (first_chunk is 1-based).
        while entry + 1 < stsc_count && stsc_entry(entry + 1)?.0 <= chunk + 1 {
            entry += 1;
        }
        let (first_chunk, per_chunk) = stsc_entry(entry)?;
        if first_chunk == 0 || first_chunk > chunk + 1 || per_chunk == 0 {
            return Err(malformed("invalid 'stsc' entry"));
        }
        let mut offset = chunk_offset(chunk)?;
        for _ in 0..per_chunk {
            if sample >= sample_count {
                break;
            }
            let size = sample_size(sample)?;
            if size == 0 {
                return Err(malformed(format!("sample {} has size zero", sample + 1)));
            }
            let end = offset
                .checked_add(u64::from(size))
                .filter(|&end| end <= file_len)
                .ok_or_else(|| {
                    malformed(format!(
                        "sample {} (offset {offset}, {size} bytes) lies beyond the end of the file",
                        sample + 1
                    ))
                })?;
            f(offset, size)?;
            offset = end;
            sample += 1;
        }
        chunk += 1;
    }
    Ok(())
}

struct AvcConfig<'a> {
    length_size: usize,
    sps: Vec<&'a [u8]>,
    pps: Vec<&'a [u8]>,
}

fn parse_avcc(c: &[u8]) -> Result<AvcConfig<'_>, VideoError> {
    let short = || malformed("'avcC' box truncated");
    let length_size = usize::from(c.get(4).ok_or_else(short)? & 0x03) + 1;
    let mut pos = 5;
    let read_sets = |count: usize, pos: &mut usize| -> Result<Vec<&[u8]>, VideoError> {
        let mut sets = Vec::new();
        for _ in 0..count {
            let len = usize::from(be_u16(c, *pos).map_err(|_| short())?);
            let set = c.get(*pos + 2..*pos + 2 + len).ok_or_else(short)?;
            sets.push(set);
            *pos += 2 + len;
        }
        Ok(sets)
    };
    let num_sps = usize::from(c.get(pos).ok_or_else(short)? & 0x1f);
    pos += 1;
    let sps = read_sets(num_sps, &mut pos)?;
    let num_pps = usize::from(*c.get(pos).ok_or_else(short)?);
    pos += 1;
    let pps = read_sets(num_pps, &mut pos)?;
    Ok(AvcConfig {
        length_size,
        sps,
        pps,
    })
}

fn be_u16(d: &[u8], at: usize) -> Result<u16, VideoError> {
    d.get(at..at.wrapping_add(2))
        .map(|b| u16::from_be_bytes([b[0], b[1]]))
        .ok_or_else(|| malformed("unexpected end of box data"))
}

fn be_u32(d: &[u8], at: usize) -> Result<u32, VideoError> {
    d.get(at..at.wrapping_add(4))
        .map(|b| u32::from_be_bytes([b[0], b[1], b[2], b[3]]))
        .ok_or_else(|| malformed("unexpected end of box data"))
}

fn be_u64(d: &[u8], at: usize) -> Result<u64, VideoError> {
    d.get(at..at.wrapping_add(8))
        .map(|b| u64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]))
        .ok_or_else(|| malformed("unexpected end of box data"))
}

fn fourcc(d: &[u8], at: usize) -> Result<[u8; 4], VideoError> {
    d.get(at..at.wrapping_add(4))
        .map(|b| [b[0], b[1], b[2], b[3]])
        .ok_or_else(|| malformed("unexpected end of box data"))
}

/// Printable form of a fourcc (non-printable bytes become `?`).
fn fourcc_str(k: [u8; 4]) -> String {
    k.iter()
        .map(|&b| {
            if b.is_ascii_graphic() || b == b' ' {
                b as char
            } else {
                '?'
            }
        })
        .collect()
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

    #[test]
    fn box_header_edge_cases() {
        // size smaller than header
        assert!(parse_box_header(&[0, 0, 0, 4, b'f', b'r', b'e', b'e']).is_err());
        // size 1 without largesize
        assert!(parse_box_header(&[0, 0, 0, 1, b'f', b'r', b'e', b'e']).is_err());
        // size 1 with largesize 16 -> empty payload
        let b = [0, 0, 0, 1, b'f', b'r', b'e', b'e', 0, 0, 0, 0, 0, 0, 0, 16];
        let (bx, n) = parse_box_header(&b).unwrap();
        assert_eq!((bx.payload.len(), n), (0, 16));
        // size 0 = to end
        let b = [0, 0, 0, 0, b'f', b'r', b'e', b'e', 1, 2, 3];
        let (bx, n) = parse_box_header(&b).unwrap();
        assert_eq!((bx.payload, n), (&[1u8, 2, 3][..], 11));
        // huge 64-bit size
        let b = [
            0, 0, 0, 1, b'f', b'r', b'e', b'e', 255, 255, 255, 255, 255, 255, 255, 255,
        ];
        assert!(parse_box_header(&b).is_err());
    }

    #[test]
    fn readers_at_end_of_slice_do_not_overflow() {
        assert!(be_u32(&[1, 2, 3], usize::MAX - 1).is_err());
        assert!(be_u64(&[], usize::MAX).is_err());
        assert!(be_u16(&[1], 0).is_err());
    }
}
