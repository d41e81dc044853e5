//! Reads the encoder's MP4s back with Mozilla's `mp4parse` (the demuxer
//! Firefox uses), so the tests check the files the way a browser reads them:
//! the first video track's size, codec, timing and keyframes, and its samples
//! as H.264 Annex B access units that a decoder can take. Anything malformed,
//! truncated or inconsistent is an `Err` naming what is wrong, never a panic.

use std::io::Cursor;

use mp4parse::unstable::{CheckedInteger, create_sample_table};
use mp4parse::{CodecType, SampleEntry, Track, TrackType, VideoCodecSpecific};

/// What the tests check of an MP4's first video track.
#[derive(Debug)]
pub struct Mp4Video {
    /// Width and height from the visual sample entry.
    pub width: u32,
    pub height: u32,
    /// The sample entry's codec (`avc1`/`avc3` are [`CodecType::H264`]).
    pub codec: CodecType,
    /// `AVCProfileIndication` (66 = Baseline) and `AVCLevelIndication`
    /// (32 = level 3.2) from `avcC`.
    pub avc_profile: u8,
    pub avc_level: u8,
    /// Media timescale (ticks per second) and duration in ticks, from `mdhd`.
    pub timescale: u64,
    pub duration: u64,
    /// Each sample's presentation interval in ticks, `[start, end)`, from
    /// `stts` (and `ctts`), in decode order.
    pub sample_times: Vec<(i64, i64)>,
    /// 1-based numbers of the sync samples (keyframes), from `stss`; every
    /// sample where the track has no `stss`.
    pub sync_samples: Vec<u32>,
    /// Every sample as an Annex B access unit; the SPS and PPS from `avcC`
    /// lead the first one, so the list can go straight into a decoder.
    pub access_units: Vec<Vec<u8>>,
}

impl Mp4Video {
    /// Number of samples (frames).
    pub fn frames(&self) -> usize {
        self.access_units.len()
    }

    /// The `mdhd` duration in seconds.
    pub fn duration_secs(&self) -> f64 {
        self.duration as f64 / self.timescale as f64
    }
}

/// Demuxes the first video track of `mp4`. Checks, beyond what `mp4parse`
/// checks, that the sample tables agree with each other and that every
/// sample's bytes lie inside `mp4`, so a truncated file is an error.
pub fn read_video(mp4: &[u8]) -> Result<Mp4Video, String> {
    let context =
        mp4parse::read_mp4(&mut Cursor::new(mp4)).map_err(|error| format!("mp4parse: {error}"))?;
    let track = context
        .tracks
        .iter()
        .find(|track| track.track_type == TrackType::Video)
        .ok_or("no video track")?;
    let entry = match track
        .stsd
        .as_ref()
        .and_then(|stsd| stsd.descriptions.first())
    {
        Some(SampleEntry::Video(entry)) => entry,
        _ => return Err("the video track has no visual sample entry".into()),
    };
    let VideoCodecSpecific::AVCConfig(avcc) = &entry.codec_specific else {
        return Err("the sample entry has no avcC box".into());
    };
    let avcc = AvcConfig::parse(avcc)?;
    let timescale = track.timescale.ok_or("no mdhd timescale")?.0;
    let duration = track.duration.ok_or("no mdhd duration")?.0;
    let (samples, sync_samples) = sample_ranges(track, mp4.len())?;
    let access_units = samples
        .iter()
        .enumerate()
        .map(|(index, sample)| avcc.annex_b(&mp4[sample.bytes.clone()], index == 0))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Mp4Video {
        width: u32::from(entry.width),
        height: u32::from(entry.height),
        codec: entry.codec_type,
        avc_profile: avcc.profile,
        avc_level: avcc.level,
        timescale,
        duration,
        sample_times: samples.iter().map(|sample| sample.time).collect(),
        sync_samples,
        access_units,
    })
}

/// One sample: its bytes in the file and its presentation interval.
struct SampleRange {
    bytes: std::ops::Range<usize>,
    time: (i64, i64),
}

/// The track's samples, checked against `file_len`, and its sync samples.
fn sample_ranges(track: &Track, file_len: usize) -> Result<(Vec<SampleRange>, Vec<u32>), String> {
    let stsz = track.stsz.as_ref().ok_or("no stsz box")?;
    // With one size for all samples, the sample count comes from stsc alone
    // and nothing bounds it by the file; Mp4Encoder never writes that form.
    if stsz.sample_size != 0 {
        return Err("stsz gives one size for all samples; Mp4Encoder writes one per sample".into());
    }
    let table = create_sample_table(track, CheckedInteger(0))
        .ok_or("the sample tables (stsc, stco, stsz, stts, stss) do not agree")?;
    if table.len() != stsz.sample_sizes.len() {
        return Err(format!(
            "stsc and stco place {} samples, stsz sizes {}",
            table.len(),
            stsz.sample_sizes.len()
        ));
    }
    let mut samples = Vec::with_capacity(table.len());
    let mut sync_samples = Vec::new();
    for (index, sample) in table.iter().enumerate() {
        let number = index + 1;
        let start = usize::try_from(sample.start_offset.0).ok();
        let end = usize::try_from(sample.end_offset.0).ok();
        let bytes = match (start, end) {
            (Some(start), Some(end)) if start < end && end <= file_len => start..end,
            _ => {
                return Err(format!(
                    "sample {number} (bytes {}..{}) lies outside the {file_len}-byte file",
                    sample.start_offset.0, sample.end_offset.0
                ));
            }
        };
        if sample.sync {
            sync_samples.push(number as u32);
        }
        samples.push(SampleRange {
            bytes,
            time: (sample.start_composition.0, sample.end_composition.0),
        });
    }
    Ok((samples, sync_samples))
}

/// The parts of an `avcC` box (AVCDecoderConfigurationRecord, ISO 14496-15
/// § 5.3.3) that turning samples into Annex B needs.
struct AvcConfig {
    profile: u8,
    level: u8,
    /// Bytes of each NAL unit's length prefix in a sample (1, 2 or 4).
    length_size: usize,
    parameter_sets: Vec<Vec<u8>>,
}

impl AvcConfig {
    fn parse(record: &[u8]) -> Result<AvcConfig, String> {
        let short = || "the avcC box is truncated".to_string();
        let byte = |at: usize| record.get(at).copied().ok_or_else(short);
        let mut parameter_sets = Vec::new();
        let mut at = 5;
        // The SPS count (low five bits) and the SPSs, then the PPS count and the PPSs.
        for count_mask in [0x1f, 0xff] {
            let count = usize::from(byte(at)? & count_mask);
            at += 1;
            for _ in 0..count {
                let len = usize::from(u16::from_be_bytes([byte(at)?, byte(at + 1)?]));
                let set = record.get(at + 2..at + 2 + len).ok_or_else(short)?;
                parameter_sets.push(set.to_vec());
                at += 2 + len;
            }
        }
        Ok(AvcConfig {
            profile: byte(1)?,
            level: byte(3)?,
            length_size: usize::from(byte(4)? & 0x03) + 1,
            parameter_sets,
        })
    }

    /// A sample's length-prefixed NAL units as one Annex B access unit, led
    /// by the parameter sets if `first`.
    fn annex_b(&self, sample: &[u8], first: bool) -> Result<Vec<u8>, String> {
        const START_CODE: [u8; 4] = [0, 0, 0, 1];
        let mut unit = Vec::with_capacity(sample.len() + 64);
        if first {
            for set in &self.parameter_sets {
                unit.extend_from_slice(&START_CODE);
                unit.extend_from_slice(set);
            }
        }
        let mut rest = sample;
        while !rest.is_empty() {
            let (prefix, after) = rest
                .split_at_checked(self.length_size)
                .ok_or("a NAL unit's length prefix is cut off")?;
            let len = prefix
                .iter()
                .fold(0usize, |len, &byte| len << 8 | usize::from(byte));
            let (nal, after) = after
                .split_at_checked(len)
                .ok_or("a NAL unit overruns its sample")?;
            unit.extend_from_slice(&START_CODE);
            unit.extend_from_slice(nal);
            rest = after;
        }
        Ok(unit)
    }
}

/// The fourccs of the top-level boxes in file order (`ftyp`, `moov`, `mdat`
/// for a fast-start file), walking the box headers only.
pub fn top_level_boxes(mp4: &[u8]) -> Result<Vec<[u8; 4]>, String> {
    let mut kinds = Vec::new();
    let mut rest = mp4;
    while !rest.is_empty() {
        let header: [u8; 8] = rest
            .get(..8)
            .and_then(|header| header.try_into().ok())
            .ok_or("a box header is cut off")?;
        let kind = [header[4], header[5], header[6], header[7]];
        let (header_len, size) =
            match u32::from_be_bytes([header[0], header[1], header[2], header[3]]) {
                0 => (8, rest.len() as u64),
                1 => (
                    16,
                    rest.get(8..16)
                        .and_then(|large| large.try_into().ok())
                        .map(u64::from_be_bytes)
                        .ok_or("a 64-bit box size is cut off")?,
                ),
                size => (8, u64::from(size)),
            };
        if size < header_len || size > rest.len() as u64 {
            return Err(format!(
                "box {:?} has size {size} with {} bytes left",
                String::from_utf8_lossy(&kind),
                rest.len()
            ));
        }
        kinds.push(kind);
        rest = &rest[size as usize..];
    }
    Ok(kinds)
}
