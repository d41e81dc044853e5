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

pub use curve::{ChannelCurve, Curve, KeySpacing, RotationCurve, RotationRule};
pub use keyframes::{KeyframeError, Keyframes, SegmentPoint};
pub use scheme::{Scheme, SchemeInfo, UnknownScheme};

use crate::motion::{Motion, TRANSLATION_CHANNELS};
use crate::rotation::{euler_to_quat, nearest_equivalent_euler, quat_to_euler};

/// Rebuilds every interpolated frame of `motion` from the keyframes with
/// `scheme`. Keyframes, and frames before the first or after the last
/// keyframe, are copied from the input unchanged.
///
/// Quaternion results are turned back into the Euler triple nearest the
/// previous frame's, so the output's angles are as continuous as the input's.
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
    info.translation
        .fill(motion, keys, &mut result, 0..TRANSLATION_CHANNELS);
    match info.rotations {
        RotationRule::EulerChannels(rule) => {
            let rotation_channels = TRANSLATION_CHANNELS..motion.channels_per_frame();
            rule.fill(motion, keys, &mut result, rotation_channels);
        }
        RotationRule::Quaternions(rule) => rule.fill(motion, keys, &mut result),
    }
    result
}

/// Puts each of `channels` on a curve of type `C` through its key values and
/// writes the curve's values into every interpolated frame of `result`.
pub(crate) fn fill_channels<C: ChannelCurve>(
    motion: &Motion,
    keys: &Keyframes,
    result: &mut Motion,
    channels: std::ops::Range<usize>,
) {
    let spacing = KeySpacing::at_frames(keys.frames());
    let mut key_values = vec![0.0; keys.len()];
    for channel in channels {
        for (value, &frame) in key_values.iter_mut().zip(keys.frames()) {
            *value = motion.channel(frame, channel);
        }
        let curve = C::through(&key_values, &spacing);
        for point in keys.interpolated_frames() {
            result.set_channel(point.frame, channel, curve.evaluate(point.segment, point.t));
        }
    }
}

/// Puts each bone's rotation on a curve of type `C` through its key
/// quaternions and writes the curve's rotations, as Euler triples, into every
/// interpolated frame of `result`.
pub(crate) fn fill_rotations<C: RotationCurve>(
    motion: &Motion,
    keys: &Keyframes,
    result: &mut Motion,
) {
    let spacing = KeySpacing::at_frames(keys.frames());
    // Bones are independent: compute them in parallel, then write in order.
    let per_bone: Vec<Vec<DVec3>> = (0..motion.bone_count())
        .into_par_iter()
        .map(|bone| {
            let key_rotations: Vec<DQuat> = keys
                .frames()
                .iter()
                .map(|&frame| euler_to_quat(motion.pose(frame).rotation(bone)))
                .collect();
            let curve = C::through(&key_rotations, &spacing);
            bone_eulers(motion, keys, bone, |segment, t| curve.evaluate(segment, t))
        })
        .collect();
    for (bone, eulers) in per_bone.into_iter().enumerate() {
        for (point, euler) in keys.interpolated_frames().zip(eulers) {
            result.set_rotation(point.frame, bone, euler);
        }
    }
}

/// A bone's interpolated rotations as Euler triples, in the order of
/// [`Keyframes::interpolated_frames`]; each is the triple nearest the
/// previous frame's (the segment's first key for its first frame).
fn bone_eulers(
    motion: &Motion,
    keys: &Keyframes,
    bone: usize,
    rotation_at: impl Fn(usize, f64) -> DQuat,
) -> Vec<DVec3> {
    let mut eulers = Vec::with_capacity(keys.interpolated_count());
    let mut previous = DVec3::ZERO;
    for point in keys.interpolated_frames() {
        let segment_start = keys.frames()[point.segment];
        if point.frame == segment_start + 1 {
            previous = motion.pose(segment_start).rotation(bone);
        }
        let euler =
            nearest_equivalent_euler(quat_to_euler(rotation_at(point.segment, point.t)), previous);
        eulers.push(euler);
        previous = euler;
    }
    eulers
}
