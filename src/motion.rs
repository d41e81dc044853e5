//! A motion: one pose per frame, every bone's rotation as an `(rx, ry, rz)`
//! triple in degrees (missing dofs are 0) and the root translation.
//!
//! Storage is one flat `Vec<f64>`, frame after frame, each frame laid out as
//! [`Motion::channels_per_frame`] channels: root translation x, y, z, then for
//! each bone in skeleton index order (root first) its rx, ry, rz. Euler
//! schemes work on these channels directly; everything else reads poses.

use glam::DVec3;

/// Channels before the first bone's rotation: the root translation.
pub const TRANSLATION_CHANNELS: usize = 3;

#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    bone_count: usize,
    frame_count: usize,
    channels: Vec<f64>,
}

/// One frame of a motion, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct Pose<'a> {
    channels: &'a [f64],
}

impl<'a> Pose<'a> {
    /// Root translation in ASF/AMC length units.
    pub fn root_translation(&self) -> DVec3 {
        DVec3::from_slice(&self.channels[..3])
    }

    /// The `(rx, ry, rz)` triple of a bone, degrees.
    pub fn rotation(&self, bone: usize) -> DVec3 {
        let start = channel_of_rotation(bone);
        DVec3::from_slice(&self.channels[start..start + 3])
    }

    /// All channels of this frame (see the module docs for the layout).
    pub fn channels(&self) -> &'a [f64] {
        self.channels
    }
}

/// Index of bone `bone`'s rx channel in a frame.
pub fn channel_of_rotation(bone: usize) -> usize {
    TRANSLATION_CHANNELS + 3 * bone
}

impl Motion {
    /// A motion of `frame_count` frames with every channel 0.
    pub fn zeros(bone_count: usize, frame_count: usize) -> Motion {
        let per_frame = TRANSLATION_CHANNELS + 3 * bone_count;
        Motion {
            bone_count,
            frame_count,
            channels: vec![0.0; per_frame * frame_count],
        }
    }

    /// A motion from channels laid out as the module docs describe.
    ///
    /// # Panics
    /// If `channels.len()` is not `frame_count × (3 + 3 × bone_count)`.
    pub fn from_channels(bone_count: usize, frame_count: usize, channels: Vec<f64>) -> Motion {
        assert_eq!(
            channels.len(),
            frame_count * (TRANSLATION_CHANNELS + 3 * bone_count),
            "channel count must match the frame layout"
        );
        Motion {
            bone_count,
            frame_count,
            channels,
        }
    }

    pub fn bone_count(&self) -> usize {
        self.bone_count
    }

    pub fn frame_count(&self) -> usize {
        self.frame_count
    }

    /// Number of channels in each frame: 3 + 3 × bones.
    pub fn channels_per_frame(&self) -> usize {
        TRANSLATION_CHANNELS + 3 * self.bone_count
    }

    /// Duration in seconds at a given frame rate (CMU: 120 fps).
    pub fn duration_seconds(&self, frames_per_second: f64) -> f64 {
        self.frame_count as f64 / frames_per_second
    }

    pub fn pose(&self, frame: usize) -> Pose<'_> {
        let per_frame = self.channels_per_frame();
        Pose {
            channels: &self.channels[frame * per_frame..(frame + 1) * per_frame],
        }
    }

    /// All channels of one frame, mutable.
    pub fn frame_channels_mut(&mut self, frame: usize) -> &mut [f64] {
        let per_frame = self.channels_per_frame();
        &mut self.channels[frame * per_frame..(frame + 1) * per_frame]
    }

    /// One channel's value at one frame.
    pub fn channel(&self, frame: usize, channel: usize) -> f64 {
        self.channels[frame * self.channels_per_frame() + channel]
    }

    pub fn set_channel(&mut self, frame: usize, channel: usize, value: f64) {
        let per_frame = self.channels_per_frame();
        self.channels[frame * per_frame + channel] = value;
    }

    pub fn set_root_translation(&mut self, frame: usize, translation: DVec3) {
        self.frame_channels_mut(frame)[..3].copy_from_slice(&translation.to_array());
    }

    pub fn set_rotation(&mut self, frame: usize, bone: usize, euler_degrees: DVec3) {
        let start = channel_of_rotation(bone);
        self.frame_channels_mut(frame)[start..start + 3].copy_from_slice(&euler_degrees.to_array());
    }

    /// Copies frame `frame` of `source` (same layout) into this motion.
    pub fn copy_frame_from(&mut self, source: &Motion, frame: usize) {
        self.frame_channels_mut(frame)
            .copy_from_slice(source.pose(frame).channels());
    }

    /// Iterates over all poses in frame order.
    pub fn poses(&self) -> impl ExactSizeIterator<Item = Pose<'_>> {
        self.channels
            .chunks_exact(self.channels_per_frame())
            .map(|channels| Pose { channels })
    }
}
