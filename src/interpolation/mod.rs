//! Keyframe interpolation: the keyframe schedule and the four schemes of
//! MOCAP.md. [`interpolate`] rebuilds every non-key frame of a motion from
//! its keyframes; keys and frames outside the keyed range are copied.

pub mod euler;
pub mod keyframes;
pub mod quaternion;

use std::fmt;
use std::str::FromStr;

use glam::{DQuat, DVec3};
use rayon::prelude::*;

pub use keyframes::{KeyframeError, Keyframes, SegmentPoint};

use crate::motion::{Motion, TRANSLATION_CHANNELS};
use crate::rotation::{euler_to_quat, nearest_equivalent_euler, quat_to_euler};
use euler::{BezierCurve, LinearCurve};
use quaternion::{BezierSlerpCurve, SlerpCurve};

/// One of the four interpolation schemes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Scheme {
    /// Every channel (root translation and each Euler angle) lerped.
    LinearEuler,
    /// Every channel on a cubic Bezier (control points at 1/3).
    BezierEuler,
    /// Rotations slerped as quaternions; root translation linear.
    Slerp,
    /// Rotations on Shoemake's spherical Bezier; root translation Bezier.
    BezierSlerp,
}

impl Scheme {
    pub const ALL: [Scheme; 4] = [
        Scheme::LinearEuler,
        Scheme::BezierEuler,
        Scheme::Slerp,
        Scheme::BezierSlerp,
    ];

    /// The scheme's name in files, specs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::LinearEuler => "linear-euler",
            Scheme::BezierEuler => "bezier-euler",
            Scheme::Slerp => "slerp",
            Scheme::BezierSlerp => "bezier-slerp",
        }
    }

    /// A human title, e.g. "Bezier SLERP".
    pub fn title(self) -> &'static str {
        match self {
            Scheme::LinearEuler => "linear Euler",
            Scheme::BezierEuler => "Bezier Euler",
            Scheme::Slerp => "SLERP",
            Scheme::BezierSlerp => "Bezier SLERP",
        }
    }

    /// The course driver's two flags: `l|b` (linear or Bezier), `e|q`
    /// (Euler or quaternion).
    pub fn from_course_flags(kind: &str, representation: &str) -> Option<Scheme> {
        match (kind, representation) {
            ("l", "e") => Some(Scheme::LinearEuler),
            ("b", "e") => Some(Scheme::BezierEuler),
            ("l", "q") => Some(Scheme::Slerp),
            ("b", "q") => Some(Scheme::BezierSlerp),
            _ => None,
        }
    }

    /// The course driver's flags for this scheme, e.g. `("b", "q")`.
    pub fn course_flags(self) -> (&'static str, &'static str) {
        match self {
            Scheme::LinearEuler => ("l", "e"),
            Scheme::BezierEuler => ("b", "e"),
            Scheme::Slerp => ("l", "q"),
            Scheme::BezierSlerp => ("b", "q"),
        }
    }

    /// Whether rotations are interpolated as quaternions.
    pub fn uses_quaternions(self) -> bool {
        matches!(self, Scheme::Slerp | Scheme::BezierSlerp)
    }

    /// Whether the curves are cubic Beziers (as opposed to linear).
    pub fn is_bezier(self) -> bool {
        matches!(self, Scheme::BezierEuler | Scheme::BezierSlerp)
    }
}

impl serde::Serialize for Scheme {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A scheme name that is not one of the four.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown scheme '{0}' (expected linear-euler, bezier-euler, slerp or bezier-slerp)")]
pub struct UnknownScheme(pub String);

impl FromStr for Scheme {
    type Err = UnknownScheme;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        Scheme::ALL
            .into_iter()
            .find(|scheme| scheme.name() == text)
            .ok_or_else(|| UnknownScheme(text.to_string()))
    }
}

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
    let translation_channels = 0..TRANSLATION_CHANNELS;
    match scheme {
        Scheme::LinearEuler => interpolate_channels(
            motion,
            keys,
            &mut result,
            0..motion.channels_per_frame(),
            ChannelCurve::Linear,
        ),
        Scheme::BezierEuler => interpolate_channels(
            motion,
            keys,
            &mut result,
            0..motion.channels_per_frame(),
            ChannelCurve::Bezier,
        ),
        Scheme::Slerp => {
            interpolate_channels(
                motion,
                keys,
                &mut result,
                translation_channels,
                ChannelCurve::Linear,
            );
            interpolate_rotations(motion, keys, &mut result, RotationCurve::Slerp);
        }
        Scheme::BezierSlerp => {
            interpolate_channels(
                motion,
                keys,
                &mut result,
                translation_channels,
                ChannelCurve::Bezier,
            );
            interpolate_rotations(motion, keys, &mut result, RotationCurve::BezierSlerp);
        }
    }
    result
}

#[derive(Clone, Copy)]
enum ChannelCurve {
    Linear,
    Bezier,
}

#[derive(Clone, Copy)]
enum RotationCurve {
    Slerp,
    BezierSlerp,
}

fn interpolate_channels(
    motion: &Motion,
    keys: &Keyframes,
    result: &mut Motion,
    channels: std::ops::Range<usize>,
    curve: ChannelCurve,
) {
    let mut key_values = vec![0.0; keys.len()];
    for channel in channels {
        for (value, &frame) in key_values.iter_mut().zip(keys.frames()) {
            *value = motion.channel(frame, channel);
        }
        match curve {
            ChannelCurve::Linear => {
                let curve = LinearCurve::new(&key_values);
                for point in keys.interpolated_frames() {
                    result.set_channel(
                        point.frame,
                        channel,
                        curve.evaluate(point.segment, point.t),
                    );
                }
            }
            ChannelCurve::Bezier => {
                let curve = BezierCurve::new(&key_values);
                for point in keys.interpolated_frames() {
                    result.set_channel(
                        point.frame,
                        channel,
                        curve.evaluate(point.segment, point.t),
                    );
                }
            }
        }
    }
}

fn interpolate_rotations(
    motion: &Motion,
    keys: &Keyframes,
    result: &mut Motion,
    curve: RotationCurve,
) {
    // Bones are independent: compute them in parallel, then write in order.
    let per_bone: Vec<Vec<DVec3>> = (0..motion.bone_count())
        .into_par_iter()
        .map(|bone| {
            let key_rotations: Vec<DQuat> = keys
                .frames()
                .iter()
                .map(|&frame| euler_to_quat(motion.pose(frame).rotation(bone)))
                .collect();
            match curve {
                RotationCurve::Slerp => {
                    let curve = SlerpCurve::new(&key_rotations);
                    bone_eulers(motion, keys, bone, |segment, t| curve.evaluate(segment, t))
                }
                RotationCurve::BezierSlerp => {
                    let curve = BezierSlerpCurve::new(&key_rotations);
                    bone_eulers(motion, keys, bone, |segment, t| curve.evaluate(segment, t))
                }
            }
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
