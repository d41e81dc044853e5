//! What every scheme's curves have in common: a curve through keys is
//! evaluated on a segment at a parameter t ∈ [0, 1]; scalar curves run
//! through a channel's key values, rotation curves through a bone's key
//! quaternions. A scheme (see [`super::scheme`]) picks one rule for rotations
//! and one for the root translation, and the interpolation loop is generic
//! over the curve types.

use glam::DQuat;

use crate::motion::Motion;

use super::Keyframes;

/// A piecewise curve through keys: segment `n` runs from key `n` (t = 0) to
/// key `n + 1` (t = 1).
pub trait Curve {
    type Value;

    /// The curve's value on `segment` at `t`.
    fn evaluate(&self, segment: usize, t: f64) -> Self::Value;
}

/// A curve through the scalar keys of one channel (an Euler angle or a root
/// translation coordinate).
pub trait ChannelCurve: Curve<Value = f64> + Sized {
    /// What the curve is, in a few words ("linear", "cubic Bezier").
    const NAME: &'static str;

    /// The curve through `keys`, one value per keyframe (at least two).
    fn through(keys: &[f64]) -> Self;
}

/// A curve through the unit-quaternion keys of one bone's rotation.
pub trait RotationCurve: Curve<Value = DQuat> + Sized {
    /// What the curve is, in a few words ("slerp", "squad").
    const NAME: &'static str;

    /// The curve through `keys`, one rotation per keyframe (at least two).
    fn through(keys: &[DQuat]) -> Self;
}

/// Fills the given channels of every interpolated frame of `result`.
type ChannelFill = fn(&Motion, &Keyframes, &mut Motion, std::ops::Range<usize>);
/// Fills every bone's rotation in every interpolated frame of `result`.
type RotationFill = fn(&Motion, &Keyframes, &mut Motion);

/// A scalar curve type, as a scheme's rule for channels.
#[derive(Clone, Copy, Debug)]
pub struct ChannelRule {
    /// The curve's name ([`ChannelCurve::NAME`]).
    pub curve: &'static str,
    fill: ChannelFill,
}

impl ChannelRule {
    /// The rule "every channel on a curve of type `C`".
    pub const fn of<C: ChannelCurve>() -> ChannelRule {
        ChannelRule {
            curve: C::NAME,
            fill: super::fill_channels::<C>,
        }
    }

    /// Interpolates `channels` of every non-key frame into `result`.
    pub(crate) fn fill(
        &self,
        motion: &Motion,
        keys: &Keyframes,
        result: &mut Motion,
        channels: std::ops::Range<usize>,
    ) {
        (self.fill)(motion, keys, result, channels)
    }
}

/// A rotation curve type, as a scheme's rule for bone rotations.
#[derive(Clone, Copy, Debug)]
pub struct QuaternionRule {
    /// The curve's name ([`RotationCurve::NAME`]).
    pub curve: &'static str,
    fill: RotationFill,
}

impl QuaternionRule {
    /// The rule "every bone's rotation on a curve of type `C`".
    pub const fn of<C: RotationCurve>() -> QuaternionRule {
        QuaternionRule {
            curve: C::NAME,
            fill: super::fill_rotations::<C>,
        }
    }

    /// Interpolates every bone's rotation of every non-key frame into `result`.
    pub(crate) fn fill(&self, motion: &Motion, keys: &Keyframes, result: &mut Motion) {
        (self.fill)(motion, keys, result)
    }
}

/// How a scheme interpolates rotations.
#[derive(Clone, Copy, Debug)]
pub enum RotationRule {
    /// Each Euler angle channel on its own scalar curve.
    EulerChannels(ChannelRule),
    /// Each bone's rotation as a unit quaternion on a rotation curve; results
    /// are turned back into the Euler triple nearest the previous frame's.
    Quaternions(QuaternionRule),
}
