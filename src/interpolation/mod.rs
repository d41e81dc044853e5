//! Keyframe interpolation: the keyframe schedule ([`keyframes`]), the scheme
//! registry ([`scheme`]), the curve traits ([`curve`]) and the curves
//! themselves ([`euler`], [`quaternion`]). [`interpolate`] rebuilds every
//! non-key frame of a motion from its keyframes with the scheme's curves;
//! keys and frames outside the keyed range are copied.

pub mod curve;
pub mod euler;
pub mod keyframes;
pub mod quaternion;
pub mod scheme;

use glam::{DQuat, DVec3};
use rayon::prelude::*;

pub use curve::{
    ChannelCurve, ChannelRule, Curve, KeySpacing, QuaternionRule, RotationCurve, RotationRule,
};
pub use keyframes::{KeyframeError, Keyframes, SegmentPoint};
pub use scheme::{Scheme, SchemeInfo, UnknownScheme};

use crate::motion::Motion;

/// Rebuilds every interpolated frame of `motion` from the keyframes with
/// `scheme`. Keyframes, and frames before the first or after the last
/// keyframe, are copied from the input unchanged.
///
/// Translations (the root's, and on BVH every joint with position channels)
/// follow the scheme's translation rule; Euler schemes put every angle
/// channel on their curve; quaternion schemes interpolate each joint's
/// rotation and turn it back into the angles (in the joint's own order)
/// nearest the previous frame's, so the output's angles are as continuous
/// as the input's. A BVH joint lacking a rotation channel keeps that angle
/// 0 (its file cannot hold it).
///
/// # Panics
/// If `keys` was made for a different frame count than `motion` has.
pub fn interpolate(motion: &Motion, keys: &Keyframes, scheme: Scheme) -> Motion {
    assert_eq!(
        keys.frame_count(),
        motion.frame_count(),
        "the keyframe schedule must be made for this motion"
    );
    let mut result = motion.clone();
    if keys.len() < 2 {
        return result;
    }
    let info = scheme.info();
    let spacing = KeySpacing::at_frames(keys.frames());
    let points: Vec<SegmentPoint> = keys.interpolated_frames().collect();
    let channels = ChannelFill {
        motion,
        keys,
        spacing: &spacing,
        points: &points,
    };
    let translation_channels = motion.translation_channels();
    channels.fill(&info.translation, &mut result, 0..translation_channels);
    match info.rotations {
        RotationRule::EulerChannels(rule) => {
            let rotation_channels = translation_channels..motion.channels_per_frame();
            channels.fill(&rule, &mut result, rotation_channels);
        }
        RotationRule::Quaternions(rule) => channels.fill_rotations(&rule, &mut result),
    }
    result
}

/// What filling a motion's interpolated frames reads from.
struct ChannelFill<'a> {
    motion: &'a Motion,
    keys: &'a Keyframes,
    spacing: &'a KeySpacing,
    /// Every interpolated frame, in order.
    points: &'a [SegmentPoint],
}

impl ChannelFill<'_> {
    /// Puts each of `channels` on the rule's curve through its key values and
    /// writes the curve's values into every interpolated frame of `result`.
    fn fill(&self, rule: &ChannelRule, result: &mut Motion, channels: std::ops::Range<usize>) {
        let mut key_values = vec![0.0; self.keys.len()];
        let mut values = Vec::with_capacity(self.points.len());
        for channel in channels {
            for (value, &frame) in key_values.iter_mut().zip(self.keys.frames()) {
                *value = self.motion.channel(frame, channel);
            }
            rule.evaluate(&key_values, self.spacing, self.points, &mut values);
            for (point, &value) in self.points.iter().zip(&values) {
                result.set_channel(point.frame, channel, value);
            }
        }
    }

    /// Puts each bone's rotation on the rule's curve through its key
    /// quaternions and writes the curve's rotations, as Euler triples, into
    /// every interpolated frame of `result`.
    fn fill_rotations(&self, rule: &QuaternionRule, result: &mut Motion) {
        let motion = self.motion;
        // Bones are independent: compute them in parallel, then write in order.
        let per_bone: Vec<Vec<DVec3>> = (0..motion.bone_count())
            .into_par_iter()
            .map(|bone| {
                let key_rotations: Vec<DQuat> = self
                    .keys
                    .frames()
                    .iter()
                    .map(|&frame| motion.pose(frame).rotation_quat(bone))
                    .collect();
                let mut rotations = Vec::with_capacity(self.points.len());
                rule.evaluate(&key_rotations, self.spacing, self.points, &mut rotations);
                bone_eulers(motion, self.keys, bone, &rotations)
            })
            .collect();
        for (bone, eulers) in per_bone.into_iter().enumerate() {
            for (point, euler) in self.points.iter().zip(eulers) {
                result.set_rotation(point.frame, bone, euler);
            }
        }
    }
}

/// A bone's interpolated rotations as Euler triples, in the order of
/// [`Keyframes::interpolated_frames`]; each is the triple nearest the
/// previous frame's (the segment's first key for its first frame).
fn bone_eulers(motion: &Motion, keys: &Keyframes, bone: usize, rotations: &[DQuat]) -> Vec<DVec3> {
    let joint = motion.layout().joint(bone);
    let every_axis = joint.turns == [true; 3];
    let mut eulers = Vec::with_capacity(rotations.len());
    let mut previous = DVec3::ZERO;
    for (point, &rotation) in keys.interpolated_frames().zip(rotations) {
        let segment_start = keys.frames()[point.segment];
        if point.frame == segment_start + 1 {
            previous = motion.pose(segment_start).rotation(bone);
        }
        let mut euler = joint
            .order
            .nearest_equivalent(joint.order.angles_of_quat(rotation), previous);
        if !every_axis {
            for axis in 0..3 {
                if !joint.turns[axis] {
                    euler[axis] = 0.0;
                }
            }
        }
        eulers.push(euler);
        previous = euler;
    }
    eulers
}
