//! Exact selection's reference evaluation of one segment, with its keys
//! prepared once: for linear channels the two key values of every channel,
//! for SLERP every moving bone's arc. A segment is interpolated in batches
//! (`exact::frames_within`), so the general path would build every
//! channel's curve again for each batch; this one builds them once per
//! segment and computes each frame with the same functions in the same
//! order, so its values are the general path's bit for bit (see the test
//! below).

use glam::DMat3;

use super::{AxisTurn, Problem, Scratch};
use crate::interpolation::euler::{LinearCurve, lerp};
use crate::interpolation::quaternion::SlerpCurve;
use crate::interpolation::{ChannelCurve, RotationCurve, RotationRule, SchemeInfo};
use crate::rotation::{AxisOrder, SlerpArc};

/// The rotation curve of a scheme that has the prepared path (its
/// translations are linear).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum PairRule {
    /// Linear Euler channels.
    LinearChannels,
    /// SLERP between the bones' rotations.
    Slerp,
}

impl PairRule {
    /// The prepared path for `info`, if it has one.
    pub(super) fn of(info: &SchemeInfo) -> Option<PairRule> {
        if info.translation.curve != LinearCurve::NAME {
            return None;
        }
        match info.rotations {
            RotationRule::EulerChannels(rule) if rule.curve == LinearCurve::NAME => {
                Some(PairRule::LinearChannels)
            }
            RotationRule::Quaternions(rule) if rule.curve == SlerpCurve::NAME => {
                Some(PairRule::Slerp)
            }
            _ => None,
        }
    }
}

/// A segment's keys, prepared (in [`Scratch`]).
#[derive(Default)]
pub(super) struct PairKeys {
    /// The segment they are for.
    segment: Option<(usize, usize)>,
    /// Per channel (translations, then each moving bone's three rotation
    /// channels for linear Euler) its values at the two keys.
    channels: Vec<(f64, f64)>,
    /// Per moving bone its arc (SLERP).
    arcs: Vec<SlerpArc>,
}

impl Problem<'_> {
    /// [`Problem::interpolate_pair`] by the prepared path.
    pub(super) fn interpolate_prepared_pair(
        &self,
        rule: PairRule,
        start: usize,
        end: usize,
        frames: &[usize],
        scratch: &mut Scratch,
    ) {
        if scratch.pair.segment != Some((start, end)) {
            self.prepare_pair(rule, start, end, &mut scratch.pair);
        }
        scratch.set_points(frames, 0, (start, end));
        self.prepared_translations(scratch);
        match rule {
            PairRule::LinearChannels => self.prepared_euler_rotations(scratch),
            PairRule::Slerp => self.prepared_slerp_rotations(scratch),
        }
    }

    fn prepare_pair(&self, rule: PairRule, start: usize, end: usize, keys: &mut PairKeys) {
        let channel = |channel: usize| {
            let value = |frame: usize| self.motion.channel(frame, channel);
            (value(start), value(end))
        };
        keys.segment = Some((start, end));
        keys.channels.clear();
        keys.channels
            .extend((0..self.motion.translation_channels()).map(channel));
        keys.arcs.clear();
        match rule {
            PairRule::LinearChannels => {
                for &bone in &self.moving {
                    let first = self.motion.rotation_channel(bone);
                    keys.channels.extend((first..first + 3).map(channel));
                }
            }
            PairRule::Slerp => {
                let moving_count = self.moving.len();
                let key =
                    |frame: usize, slot: usize| self.input_rotations[frame * moving_count + slot];
                keys.arcs.extend(
                    (0..moving_count).map(|slot| SlerpArc::new(key(start, slot), key(end, slot))),
                );
            }
        }
    }

    /// Every translated joint's translation at each point, point-major.
    fn prepared_translations(&self, scratch: &mut Scratch) {
        let slots = self.motion.translation_count();
        scratch.reset_translations(slots);
        let points = &scratch.points;
        let channels = self.motion.translation_channels();
        for (channel, &(from, to)) in scratch.pair.channels[..channels].iter().enumerate() {
            for (index, point) in points.iter().enumerate() {
                scratch.translations[index * slots + channel / 3][channel % 3] =
                    lerp(from, to, point.t);
            }
        }
    }

    /// Each moving bone's rotation matrix at each point, point-major, from
    /// its linear Euler angles (as `Problem::euler_rotations` makes it).
    fn prepared_euler_rotations(&self, scratch: &mut Scratch) {
        let (moving_count, count) = (self.moving.len(), scratch.points.len());
        scratch.reset_rotations(count * moving_count);
        let rotations = &scratch.pair.channels[self.motion.translation_channels()..];
        for (slot, &bone) in self.moving.iter().enumerate() {
            let keys = &rotations[3 * slot..3 * slot + 3];
            let AxisOrder([first, second, third]) = self.motion.layout().joint(bone).order;
            let mut turns = [first, second, third].map(AxisTurn::new);
            for (index, point) in scratch.points.iter().enumerate() {
                let angle = |axis: crate::rotation::Axis| {
                    let (from, to) = keys[axis.index()];
                    lerp(from, to, point.t)
                };
                let matrix = turns[2].matrix(angle(third))
                    * turns[1].matrix(angle(second))
                    * turns[0].matrix(angle(first));
                scratch.rotations[index * moving_count + slot] = matrix;
            }
        }
    }

    /// Each moving bone's rotation matrix at each point, point-major, on
    /// its arc.
    fn prepared_slerp_rotations(&self, scratch: &mut Scratch) {
        let (moving_count, count) = (self.moving.len(), scratch.points.len());
        scratch.reset_rotations(count * moving_count);
        for (slot, arc) in scratch.pair.arcs.iter().enumerate() {
            for (index, point) in scratch.points.iter().enumerate() {
                scratch.rotations[index * moving_count + slot] = DMat3::from_quat(arc.at(point.t));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{EXACT, dance};
    use super::*;

    /// Segments of the dance, both exact schemes, in batches as the exact
    /// search makes them: the prepared path's errors are the general
    /// path's, bit for bit.
    #[test]
    fn adaptive_prepared_pairs_equal_the_general_path_bit_for_bit() {
        let (skeleton, motion) = dance();
        for scheme in EXACT {
            let problem = Problem::new(&skeleton, &motion, scheme);
            let rule = PairRule::of(scheme.info()).expect("a prepared path");
            let (mut prepared, mut general) = (problem.scratch(), problem.scratch());
            for (start, end) in [(0, 40), (100, 107), (500, 700), (1000, 1085), (100, 107)] {
                let middle = (start + end) / 2;
                for batch in [vec![middle], (start + 1..end).collect::<Vec<_>>()] {
                    problem.interpolate_prepared_pair(rule, start, end, &batch, &mut prepared);
                    problem.interpolate_window(&[start, end], 0, &batch, &mut general);
                    for index in 0..batch.len() {
                        let a = problem.interpolated_error(index, &prepared);
                        let b = problem.interpolated_error(index, &general);
                        assert_eq!(a.squared.to_bits(), b.squared.to_bits(), "{scheme}");
                        assert_eq!(a.max.to_bits(), b.max.to_bits(), "{scheme}");
                    }
                }
            }
        }
    }
}
