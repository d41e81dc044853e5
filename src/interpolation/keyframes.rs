//! Which frames are keyframes, and where every other frame falls between them.

use std::fmt;

/// An invalid keyframe schedule.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KeyframeError {
    #[error("the motion has no frames")]
    NoFrames,
    #[error("no keyframes given")]
    Empty,
    #[error("keyframe {frame} is beyond the motion's last frame {last}")]
    OutOfRange { frame: usize, last: usize },
    #[error("keyframes must be strictly increasing: {previous} is followed by {frame}")]
    NotIncreasing { previous: usize, frame: usize },
}

/// The keyframes of a motion of `frame_count` frames (0-based frame numbers).
///
/// Frames strictly between two keyframes are interpolated; frames before the
/// first or after the last keyframe are copied from the input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Keyframes {
    frames: Vec<usize>,
    frame_count: usize,
}

/// Where a non-key frame falls: between keyframes `keys[segment]` and
/// `keys[segment + 1]`, at fraction `t` in (0, 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentPoint {
    pub frame: usize,
    pub segment: usize,
    pub t: f64,
}

impl Keyframes {
    /// The assignment's schedule: keep every (N+1)-th frame, starting at frame
    /// 0, up to the last one ≤ L−1; `dropped` is N, the frames dropped
    /// between keyframes. N = 0 keeps every frame.
    pub fn uniform(frame_count: usize, dropped: usize) -> Result<Keyframes, KeyframeError> {
        if frame_count == 0 {
            return Err(KeyframeError::NoFrames);
        }
        let step = dropped.saturating_add(1);
        Ok(Keyframes {
            frames: (0..frame_count).step_by(step).collect(),
            frame_count,
        })
    }

    /// An explicit, strictly increasing list of keyframes (non-uniform timing).
    pub fn explicit(frame_count: usize, frames: Vec<usize>) -> Result<Keyframes, KeyframeError> {
        if frame_count == 0 {
            return Err(KeyframeError::NoFrames);
        }
        if frames.is_empty() {
            return Err(KeyframeError::Empty);
        }
        for pair in frames.windows(2) {
            if pair[1] <= pair[0] {
                return Err(KeyframeError::NotIncreasing {
                    previous: pair[0],
                    frame: pair[1],
                });
            }
        }
        let last = *frames.last().expect("not empty");
        if last >= frame_count {
            return Err(KeyframeError::OutOfRange {
                frame: last,
                last: frame_count - 1,
            });
        }
        Ok(Keyframes {
            frames,
            frame_count,
        })
    }

    /// The keyframe numbers, increasing.
    pub fn frames(&self) -> &[usize] {
        &self.frames
    }

    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Never true: a schedule has at least one keyframe.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    pub fn frame_count(&self) -> usize {
        self.frame_count
    }

    pub fn is_key(&self, frame: usize) -> bool {
        self.frames.binary_search(&frame).is_ok()
    }

    /// Number of frames the schemes compute (neither keys nor copied).
    pub fn interpolated_count(&self) -> usize {
        let first = self.frames[0];
        let last = *self.frames.last().expect("not empty");
        (last - first + 1) - self.frames.len()
    }

    /// Every interpolated frame, in order, with its segment and fraction.
    pub fn interpolated_frames(&self) -> impl Iterator<Item = SegmentPoint> + '_ {
        self.frames
            .windows(2)
            .enumerate()
            .flat_map(|(segment, pair)| {
                let (start, end) = (pair[0], pair[1]);
                let span = (end - start) as f64;
                (start + 1..end).map(move |frame| SegmentPoint {
                    frame,
                    segment,
                    t: (frame - start) as f64 / span,
                })
            })
    }
}

impl fmt::Display for Keyframes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} keyframes of {} frames ({} interpolated)",
            self.frames.len(),
            self.frame_count,
            self.interpolated_count()
        )
    }
}
