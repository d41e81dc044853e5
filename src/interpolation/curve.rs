//! What every scheme's curves have in common: a curve through keys is
//! evaluated on a segment at a parameter t ∈ [0, 1]; scalar curves run
//! through a channel's key values, rotation curves through a bone's key
//! quaternions. A scheme (see [`super::scheme`]) picks one rule for rotations
//! and one for the root translation; a rule evaluates its curve type at any
//! list of points, which serves the whole-motion loop and the key selector
//! ([`crate::adaptive`]) alike.

use glam::DQuat;

use super::SegmentPoint;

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
    /// How many keys beyond its own two a segment depends on, each side.
    const REACH: usize;

    /// The curve through `keys`, one value per keyframe (at least two), at
    /// the key times `spacing` gives.
    fn through(keys: &[f64], spacing: &KeySpacing) -> Self;
}

/// A curve through the unit-quaternion keys of one bone's rotation.
pub trait RotationCurve: Curve<Value = DQuat> + Sized {
    /// What the curve is, in a few words ("slerp", "squad").
    const NAME: &'static str;
    /// How many keys beyond its own two a segment depends on, each side.
    const REACH: usize;

    /// The curve through `keys`, one rotation per keyframe (at least two),
    /// at the key times `spacing` gives.
    fn through(keys: &[DQuat], spacing: &KeySpacing) -> Self;
}

/// The times of the keys, for curves whose control points must take uneven
/// intervals into account (docs/MOCAP.md, "Keyframes that are not uniform in
/// time"). With `h_n = k_{n+1} − k_n`:
///
/// - at an interior key n the tangent is stretched by
///   `σ⁺_n = 2h_n/(h_{n−1} + h_n)` towards the next key and by
///   `σ⁻_n = 2h_{n−1}/(h_{n−1} + h_n)` towards the previous one, so that the
///   velocity in time is the same on both sides (C¹ in time) and equals the
///   central difference `(p_{n+1} − p_{n−1})/(h_{n−1} + h_n)`: a channel
///   linear in time, or a rotation at constant angular velocity, is
///   reproduced exactly on interior segments;
/// - at the end keys the reflected neighbour is scaled by the ratio of the
///   two end intervals (`h_0/h_1`, `h_{m−1}/h_{m−2}`), at most 1: a long end
///   interval next to a short one would otherwise extrapolate far past the
///   keys (and a rotation round the circle).
///
/// On uniform keys every factor is exactly 1 (and every ratio − 1 exactly 0),
/// so the curves are bit for bit the uniform formulas.
#[derive(Clone, Debug)]
pub struct KeySpacing {
    times: Vec<f64>,
}

impl KeySpacing {
    /// The spacing of keys at these frames (increasing).
    pub fn at_frames(frames: &[usize]) -> KeySpacing {
        KeySpacing {
            times: frames.iter().map(|&frame| frame as f64).collect(),
        }
    }

    /// Keys one time unit apart (the uniform formulas).
    pub fn uniform(count: usize) -> KeySpacing {
        KeySpacing {
            times: (0..count).map(|n| n as f64).collect(),
        }
    }

    fn interval(&self, n: usize) -> f64 {
        self.times[n + 1] - self.times[n]
    }

    /// `(σ⁻_n, σ⁺_n)` at interior key `n`: the tangent's stretch towards the
    /// previous and towards the next key.
    pub fn tangent_stretch(&self, n: usize) -> (f64, f64) {
        let (before, after) = (self.interval(n - 1), self.interval(n));
        let both = before + after;
        (2.0 * before / both, 2.0 * after / both)
    }

    /// `h_n/(h_{n−1} + h_n) − 1/2` at interior key `n`: how far key n sits
    /// off the middle of its neighbours in time (0 on uniform keys).
    pub fn off_centre(&self, n: usize) -> f64 {
        let (before, after) = (self.interval(n - 1), self.interval(n));
        after / (before + after) - 0.5
    }

    /// `min(h_0/h_1, 1)`: the first interval against the second.
    pub fn first_ratio(&self) -> f64 {
        (self.interval(0) / self.interval(1)).min(1.0)
    }

    /// `min(h_{m−1}/h_{m−2}, 1)`: the last interval against the one before it.
    pub fn last_ratio(&self) -> f64 {
        let m = self.times.len() - 1;
        (self.interval(m - 1) / self.interval(m - 2)).min(1.0)
    }
}

/// Evaluates a curve through `keys` at `points` (segment, t), into `out`.
type Evaluate<T> = fn(&[T], &KeySpacing, &[SegmentPoint], &mut Vec<T>);

fn evaluate_curve<C: Curve>(curve: C, points: &[SegmentPoint], out: &mut Vec<C::Value>) {
    out.clear();
    out.extend(
        points
            .iter()
            .map(|point| curve.evaluate(point.segment, point.t)),
    );
}

fn evaluate_channel<C: ChannelCurve>(
    keys: &[f64],
    spacing: &KeySpacing,
    points: &[SegmentPoint],
    out: &mut Vec<f64>,
) {
    evaluate_curve(C::through(keys, spacing), points, out)
}

fn evaluate_rotation<C: RotationCurve>(
    keys: &[DQuat],
    spacing: &KeySpacing,
    points: &[SegmentPoint],
    out: &mut Vec<DQuat>,
) {
    evaluate_curve(C::through(keys, spacing), points, out)
}

/// A scalar curve type, as a scheme's rule for channels.
#[derive(Clone, Copy, Debug)]
pub struct ChannelRule {
    /// The curve's name ([`ChannelCurve::NAME`]).
    pub curve: &'static str,
    /// [`ChannelCurve::REACH`].
    pub reach: usize,
    evaluate: Evaluate<f64>,
}

impl ChannelRule {
    /// The rule "every channel on a curve of type `C`".
    pub const fn of<C: ChannelCurve>() -> ChannelRule {
        ChannelRule {
            curve: C::NAME,
            reach: C::REACH,
            evaluate: evaluate_channel::<C>,
        }
    }

    /// The values at `points` of the curve through one channel's `keys`.
    pub fn evaluate(
        &self,
        keys: &[f64],
        spacing: &KeySpacing,
        points: &[SegmentPoint],
        out: &mut Vec<f64>,
    ) {
        (self.evaluate)(keys, spacing, points, out)
    }
}

/// A rotation curve type, as a scheme's rule for bone rotations.
#[derive(Clone, Copy, Debug)]
pub struct QuaternionRule {
    /// The curve's name ([`RotationCurve::NAME`]).
    pub curve: &'static str,
    /// [`RotationCurve::REACH`].
    pub reach: usize,
    evaluate: Evaluate<DQuat>,
}

impl QuaternionRule {
    /// The rule "every bone's rotation on a curve of type `C`".
    pub const fn of<C: RotationCurve>() -> QuaternionRule {
        QuaternionRule {
            curve: C::NAME,
            reach: C::REACH,
            evaluate: evaluate_rotation::<C>,
        }
    }

    /// The rotations at `points` of the curve through one bone's `keys`.
    pub fn evaluate(
        &self,
        keys: &[DQuat],
        spacing: &KeySpacing,
        points: &[SegmentPoint],
        out: &mut Vec<DQuat>,
    ) {
        (self.evaluate)(keys, spacing, points, out)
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

impl RotationRule {
    /// The name of the curve rotations follow.
    pub fn curve(&self) -> &'static str {
        match self {
            RotationRule::EulerChannels(rule) => rule.curve,
            RotationRule::Quaternions(rule) => rule.curve,
        }
    }

    /// The curve's reach (see [`ChannelCurve::REACH`]).
    pub fn reach(&self) -> usize {
        match self {
            RotationRule::EulerChannels(rule) => rule.reach,
            RotationRule::Quaternions(rule) => rule.reach,
        }
    }
}
