//! A motion: one pose per frame, every bone's rotation as an `(rx, ry, rz)`
//! triple in degrees (missing dofs are 0; the skeleton's
//! [`crate::skeleton::Bone::rotation_order`] says how they compose) and the
//! translation of each joint the skeleton lists in
//! [`crate::Skeleton::translated`] (the root first: ASF/AMC has only it).
//!
//! Storage is one flat `Vec<f64>`, frame after frame, each frame laid out as
//! [`Motion::channels_per_frame`] channels: the translations x, y, z (root
//! first), then for each bone in skeleton index order (root first) its rx,
//! ry, rz. A BVH frame's values are these channels in another order, so
//! Euler schemes, which treat every channel on its own, work on them
//! directly; everything else reads poses.

use std::sync::Arc;

use glam::{DMat3, DQuat, DVec3};

use crate::rotation::{Axis, AxisOrder};

/// Channels before the first bone's rotation in an ASF/AMC motion: the root
/// translation.
pub const TRANSLATION_CHANNELS: usize = 3;

/// How a motion's channels make poses: how many translations lead each
/// frame and, per bone, the order its angles compose in and the axes it may
/// turn about. ASF/AMC motions use the default (one translation; every bone
/// `XYZ`, M = Rz·Ry·Rx, about any axis); a BVH motion's comes from its
/// skeleton ([`MotionLayout::of`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MotionLayout {
    /// Translated joints beyond the root (ASF/AMC: 0).
    extra_translations: usize,
    /// Per bone; empty for the ASF/AMC default.
    joints: Vec<JointRotation>,
}

/// One joint's rotation channels: their order and which axes exist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointRotation {
    pub order: AxisOrder,
    /// Whether the joint has an angle about x, y, z (others stay 0).
    pub turns: [bool; 3],
}

impl MotionLayout {
    /// The layout of motions on `skeleton`.
    pub fn of(skeleton: &crate::Skeleton) -> MotionLayout {
        if !skeleton.is_bvh() {
            return MotionLayout::default();
        }
        MotionLayout {
            extra_translations: skeleton.translated.len() - 1,
            joints: skeleton
                .bones()
                .iter()
                .map(|bone| JointRotation {
                    order: bone.rotation_order,
                    turns: [Axis::X, Axis::Y, Axis::Z].map(|axis| bone.turns_about(axis)),
                })
                .collect(),
        }
    }

    /// How many joints' translations a frame carries (the root's first).
    pub fn translation_count(&self) -> usize {
        1 + self.extra_translations
    }

    /// A bone's rotation order and axes.
    pub fn joint(&self, bone: usize) -> JointRotation {
        self.joints.get(bone).copied().unwrap_or(JointRotation {
            order: AxisOrder::XYZ,
            turns: [true; 3],
        })
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    bone_count: usize,
    layout: Arc<MotionLayout>,
    frame_count: usize,
    channels: Vec<f64>,
}

/// One frame of a motion, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct Pose<'a> {
    channels: &'a [f64],
    layout: &'a MotionLayout,
}

impl<'a> Pose<'a> {
    /// Root translation in the skeleton's length units.
    pub fn root_translation(&self) -> DVec3 {
        DVec3::from_slice(&self.channels[..3])
    }

    /// The translation in slot `slot` of [`crate::Skeleton::translated`].
    pub fn translation(&self, slot: usize) -> DVec3 {
        DVec3::from_slice(&self.channels[3 * slot..3 * slot + 3])
    }

    /// The `(rx, ry, rz)` triple of a bone, degrees.
    pub fn rotation(&self, bone: usize) -> DVec3 {
        let start = 3 * self.layout.translation_count() + 3 * bone;
        DVec3::from_slice(&self.channels[start..start + 3])
    }

    /// A bone's rotation M as a matrix (its angles in its order).
    pub fn rotation_matrix(&self, bone: usize) -> DMat3 {
        self.layout.joint(bone).order.matrix(self.rotation(bone))
    }

    /// A bone's rotation M as a unit quaternion.
    pub fn rotation_quat(&self, bone: usize) -> DQuat {
        self.layout.joint(bone).order.quat(self.rotation(bone))
    }

    /// All channels of this frame (see the module docs for the layout).
    pub fn channels(&self) -> &'a [f64] {
        self.channels
    }
}

/// Index of bone `bone`'s rx channel in an ASF/AMC frame (one translation).
pub fn channel_of_rotation(bone: usize) -> usize {
    TRANSLATION_CHANNELS + 3 * bone
}

impl Motion {
    /// An ASF/AMC motion (the root translation only) of `frame_count` frames
    /// with every channel 0.
    pub fn zeros(bone_count: usize, frame_count: usize) -> Motion {
        Motion::zeros_with(bone_count, MotionLayout::default(), frame_count)
    }

    /// A motion of `layout`, every channel 0.
    pub fn zeros_with(bone_count: usize, layout: MotionLayout, frame_count: usize) -> Motion {
        let per_frame = 3 * layout.translation_count() + 3 * bone_count;
        Motion {
            bone_count,
            layout: Arc::new(layout),
            frame_count,
            channels: vec![0.0; per_frame * frame_count],
        }
    }

    /// An ASF/AMC motion from channels laid out as the module docs describe.
    ///
    /// # Panics
    /// If `channels.len()` is not `frame_count × (3 + 3 × bone_count)`.
    pub fn from_channels(bone_count: usize, frame_count: usize, channels: Vec<f64>) -> Motion {
        Motion::from_channels_with(bone_count, MotionLayout::default(), frame_count, channels)
    }

    /// A motion of `layout` from channels.
    ///
    /// # Panics
    /// If `channels.len()` is not `frame_count × 3 × (translations + bone_count)`.
    pub fn from_channels_with(
        bone_count: usize,
        layout: MotionLayout,
        frame_count: usize,
        channels: Vec<f64>,
    ) -> Motion {
        assert_eq!(
            channels.len(),
            frame_count * 3 * (layout.translation_count() + bone_count),
            "channel count must match the frame layout"
        );
        Motion {
            bone_count,
            layout: Arc::new(layout),
            frame_count,
            channels,
        }
    }

    /// How the channels make poses.
    pub fn layout(&self) -> &MotionLayout {
        &self.layout
    }

    pub fn bone_count(&self) -> usize {
        self.bone_count
    }

    /// How many joints' translations each frame carries (ASF/AMC: 1, the root).
    pub fn translation_count(&self) -> usize {
        self.layout.translation_count()
    }

    /// Channels before the first rotation: 3 per translated joint.
    pub fn translation_channels(&self) -> usize {
        3 * self.translation_count()
    }

    /// Index of bone `bone`'s rx channel in a frame.
    pub fn rotation_channel(&self, bone: usize) -> usize {
        self.translation_channels() + 3 * bone
    }

    pub fn frame_count(&self) -> usize {
        self.frame_count
    }

    /// Number of channels in each frame: 3 × (translated joints + bones).
    pub fn channels_per_frame(&self) -> usize {
        3 * (self.translation_count() + self.bone_count)
    }

    /// Duration in seconds at a given frame rate (CMU: 120 fps).
    pub fn duration_seconds(&self, frames_per_second: f64) -> f64 {
        self.frame_count as f64 / frames_per_second
    }

    pub fn pose(&self, frame: usize) -> Pose<'_> {
        let per_frame = self.channels_per_frame();
        Pose {
            channels: &self.channels[frame * per_frame..(frame + 1) * per_frame],
            layout: &self.layout,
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

    /// Sets the translation in slot `slot` of [`crate::Skeleton::translated`].
    pub fn set_translation(&mut self, frame: usize, slot: usize, translation: DVec3) {
        self.frame_channels_mut(frame)[3 * slot..3 * slot + 3]
            .copy_from_slice(&translation.to_array());
    }

    pub fn set_rotation(&mut self, frame: usize, bone: usize, euler_degrees: DVec3) {
        let start = self.rotation_channel(bone);
        self.frame_channels_mut(frame)[start..start + 3].copy_from_slice(&euler_degrees.to_array());
    }

    /// Copies frame `frame` of `source` (same layout) into this motion.
    pub fn copy_frame_from(&mut self, source: &Motion, frame: usize) {
        self.frame_channels_mut(frame)
            .copy_from_slice(source.pose(frame).channels());
    }

    /// Iterates over all poses in frame order.
    pub fn poses(&self) -> impl ExactSizeIterator<Item = Pose<'_>> {
        let layout = &*self.layout;
        self.channels
            .chunks_exact(self.channels_per_frame())
            .map(move |channels| Pose { channels, layout })
    }
}
