//! How much a segment's frame error can change from one frame to the next,
//! for the exact searches' bound on the frames of a segment not yet
//! evaluated (see `super::super::exact`, `unvisited_floor`).
//!
//! A frame's error is the distance, stacked over every point, between the
//! interpolated pose's points and the input's. Between two frames of one
//! segment it changes by at most the distance the interpolated points move
//! plus the distance the input's points move (triangle inequality):
//!
//! - the input's travel from frame to frame is measured once, and summed
//!   (prefix sums give any span in O(1));
//! - the interpolated points move at a rate bounded by the keys alone: for
//!   linear Euler and SLERP each joint turns at a constant rate between the
//!   keys (the sum of its angles' changes, or its arc's angle), and a turn by
//!   `δ` moves a point by at most `δ` times its lever ([`Kinematics::levers`]);
//!   the root translation moves every point by its own change.

use glam::DVec3;

use super::Problem;
use crate::interpolation::euler::LinearCurve;
use crate::interpolation::quaternion::SlerpCurve;
use crate::interpolation::{ChannelCurve, RotationCurve, RotationRule, SchemeInfo};
use crate::kinematics::Kinematics;
use crate::rotation::SlerpArc;

/// Relative allowance on the rates and travels: they are upper bounds, made
/// a little larger than computed so that rounding never makes them smaller
/// than the truth.
const ALLOWANCE: f64 = 1e-9;

/// How each joint turns between two keys.
#[derive(Clone, Copy, Debug)]
enum Turning {
    /// Each Euler angle linearly (linear Euler).
    EulerAngles,
    /// Along its arc at a constant rate (SLERP).
    Arc,
}

/// What the bound needs, made once per problem.
#[derive(Debug)]
pub(super) struct Drift {
    turning: Turning,
    /// Per point, the moving joints (by slot) that turn it and its lever
    /// from each, cm.
    levers: Vec<Vec<(usize, f64)>>,
    /// The input's travel summed over frames `0..f`, cm.
    travel: Vec<f64>,
}

impl Drift {
    /// The drift data for a scheme that interpolates the translations
    /// linearly and the rotations by linear Euler or SLERP, where the
    /// kinematics allow it.
    pub(super) fn new(
        kinematics: &Kinematics,
        info: &SchemeInfo,
        slot_of: &[Option<usize>],
        input_positions: &[DVec3],
        centimetres: f64,
    ) -> Option<Drift> {
        if info.translation.curve != LinearCurve::NAME {
            return None;
        }
        let turning = match info.rotations {
            RotationRule::EulerChannels(rule) if rule.curve == LinearCurve::NAME => {
                Turning::EulerAngles
            }
            RotationRule::Quaternions(rule) if rule.curve == SlerpCurve::NAME => Turning::Arc,
            _ => return None,
        };
        let levers = kinematics
            .levers()?
            .into_iter()
            .map(|point| {
                point
                    .into_iter()
                    .filter_map(|(joint, lever)| Some((slot_of[joint]?, lever * centimetres)))
                    .collect()
            })
            .collect();
        let points = kinematics.point_count();
        let frames = input_positions.len() / points.max(1);
        let mut travel = Vec::with_capacity(frames);
        travel.push(0.0);
        for frame in 1..frames {
            let (before, here) = (
                &input_positions[(frame - 1) * points..frame * points],
                &input_positions[frame * points..(frame + 1) * points],
            );
            let squared: f64 = before
                .iter()
                .zip(here)
                .map(|(a, b)| (*b - *a).length_squared())
                .sum();
            let step = squared.sqrt() * centimetres;
            travel.push(travel[frame - 1] + step);
        }
        Some(Drift {
            turning,
            levers,
            travel,
        })
    }
}

impl Problem<'_> {
    /// The most the input's points move, stacked, from frame `from` to
    /// frame `to` (either order), cm; `None` without drift data.
    pub(in crate::adaptive) fn input_travel(&self, from: usize, to: usize) -> Option<f64> {
        let drift = self.drift.as_ref()?;
        let (low, high) = (from.min(to), from.max(to));
        let span = drift.travel[high] - drift.travel[low];
        Some(span * (1.0 + ALLOWANCE) + ALLOWANCE)
    }

    /// The most the interpolated points of segment (`start`, `end`) move,
    /// stacked, from one frame to the next, cm; `None` without drift data.
    pub(in crate::adaptive) fn interpolated_drift(&self, start: usize, end: usize) -> Option<f64> {
        let drift = self.drift.as_ref()?;
        let rates: Vec<f64> = (0..self.moving.len())
            .map(|slot| self.turn_rate(drift.turning, slot, start, end))
            .collect();
        let translation =
            (self.root_translation(end) - self.root_translation(start)).length() * self.centimetres;
        let squared: f64 = drift
            .levers
            .iter()
            .map(|levers| {
                let moved: f64 = levers
                    .iter()
                    .map(|&(slot, lever)| rates[slot] * lever)
                    .sum();
                (translation + moved).powi(2)
            })
            .sum();
        let per_frame = squared.sqrt() / (end - start) as f64;
        Some(per_frame * (1.0 + ALLOWANCE) + ALLOWANCE)
    }

    /// The most each point can be apart, cm, between the middle frames of
    /// segments (`start`, `reference`) and (`start`, `end`), one key shared:
    /// the interpolated points' shift (each joint's turn between the two
    /// middle poses, the sum of its angles' changes, times its levers, and
    /// the root translation's shift) plus the input's. Linear Euler only
    /// (`None` otherwise): the same bound for SLERP needs two arcs a joint,
    /// and measured it cost more than the frames it saved.
    pub(in crate::adaptive) fn middles_apart(
        &self,
        start: usize,
        reference: usize,
        end: usize,
    ) -> Option<Vec<f64>> {
        let drift = self.drift.as_ref()?;
        if !matches!(drift.turning, Turning::EulerAngles) {
            return None;
        }
        let middle = |end: usize| {
            let middle = (start + end) / 2;
            (middle, (middle - start) as f64 / (end - start) as f64)
        };
        let (there, t_there) = middle(reference);
        let (here, t_here) = middle(end);
        let turns: Vec<f64> = self
            .moving
            .iter()
            .map(|&bone| {
                let first = self.motion.rotation_channel(bone);
                (first..first + 3)
                    .map(|channel| {
                        let at = |end: usize, t: f64| {
                            let from = self.motion.channel(start, channel);
                            from + (self.motion.channel(end, channel) - from) * t
                        };
                        (at(end, t_here) - at(reference, t_there))
                            .abs()
                            .to_radians()
                    })
                    .sum::<f64>()
            })
            .collect();
        let from = self.root_translation(start);
        let at = |end: usize, t: f64| from + (self.root_translation(end) - from) * t;
        let translation = (at(end, t_here) - at(reference, t_there)).length() * self.centimetres;
        let points = self.kinematics.point_count();
        let input = |frame: usize| &self.input_positions[frame * points..(frame + 1) * points];
        let apart = drift
            .levers
            .iter()
            .zip(input(there).iter().zip(input(here)))
            .map(|(levers, (a, b))| {
                let shifted: f64 = levers
                    .iter()
                    .map(|&(slot, lever)| turns[slot] * lever)
                    .sum();
                let moved = (*b - *a).length() * self.centimetres;
                (translation + shifted + moved) * (1.0 + ALLOWANCE) + ALLOWANCE
            })
            .collect();
        Some(apart)
    }

    /// The root translation at `frame` (zero where the motion has none), in
    /// skeleton units.
    fn root_translation(&self, frame: usize) -> DVec3 {
        match self.motion.translation_count() {
            0 => DVec3::ZERO,
            _ => self.motion.pose(frame).translation(0),
        }
    }

    /// How far moving joint `slot` turns from key `start` to key `end`,
    /// radians.
    fn turn_rate(&self, turning: Turning, slot: usize, start: usize, end: usize) -> f64 {
        match turning {
            Turning::EulerAngles => {
                let first = self.motion.rotation_channel(self.moving[slot]);
                (first..first + 3)
                    .map(|channel| {
                        let change =
                            self.motion.channel(end, channel) - self.motion.channel(start, channel);
                        change.abs().to_radians()
                    })
                    .sum()
            }
            Turning::Arc => {
                let moving = self.moving.len();
                let key = |frame: usize| self.input_rotations[frame * moving + slot];
                SlerpArc::new(key(start), key(end)).turn_rate()
            }
        }
    }
}
