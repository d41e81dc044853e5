//! The fast kernel at frames a power-of-two stride apart, for the exact
//! K-key search's screen (`exact::screen`): the middle frame first, then
//! rings of frames out from it, `middle ± (offset + k · step)`. Every
//! turn's sine and cosine is taken once, at the middle frame, with its step
//! of one frame; the steps of 2, 4, 8, … frames are its powers by squaring.
//! A ring walks out from the middle both ways, each side's turns the
//! middle's times the power of the offset, then times the power of the
//! step frame by frame (one complex product a turn and a frame, no
//! `sin_cos`), where seeding each stride afresh would cost two `sin_cos` a
//! turn and a stride.
//!
//! Rounding: a power by `k` squarings is within about `2^k` roundings of
//! the turn it stands for, and a side walks at most 32 steps
//! ([`super::RESEED`]) before its turns are taken from the middle again,
//! so a turn is off by far less than 1e-12 on any motion of under a
//! million frames; the points, by less than 1e-9 cm, within the kernel's
//! margin ([`super::FAST_MARGIN_CM`]).

use super::{FrameError, Problem, RESEED, Rotor, Scratch};

/// Every turn at the segment's middle frame, its steps of `2^k` frames
/// (turn-major), and the turns of a ring's two sides as they walk.
#[derive(Default)]
pub(in crate::adaptive) struct Turns {
    middle: usize,
    at_middle: Vec<(f64, f64)>,
    /// `(sin, cos)` of each turn's step of `2^k` frames, `levels` a turn.
    powers: Vec<(f64, f64)>,
    levels: usize,
    sides: [Vec<(f64, f64)>; 2],
}

/// `(sin, cos)` of the sum of two angles, or of their difference where
/// `sign` is −1.
fn turned((sin, cos): (f64, f64), (s, c): (f64, f64), sign: f64) -> (f64, f64) {
    let s = sign * s;
    (sin * c + cos * s, cos * c - sin * s)
}

impl Turns {
    /// `(sin, cos)` of each turn's power of `2^level` frames.
    fn power(&self, turn: usize, level: usize) -> (f64, f64) {
        self.powers[turn * self.levels + level]
    }

    /// Sets `side` (0 forward, 1 back) to every turn at `offset` frames
    /// from the middle (any offset below `2^levels`), and `rotors` to them.
    fn seed_side(&mut self, side: usize, offset: usize, rotors: &mut [Rotor]) {
        let sign = [1.0, -1.0][side];
        let mut turns = std::mem::take(&mut self.sides[side]);
        turns.clear();
        for (turn, (&at_middle, rotor)) in self.at_middle.iter().zip(rotors).enumerate() {
            let (mut value, mut rest) = (at_middle, offset);
            while rest > 0 {
                let level = rest.trailing_zeros() as usize;
                value = turned(value, self.power(turn, level), sign);
                rest &= rest - 1;
            }
            turns.push(value);
            (rotor.sin, rotor.cos) = value;
        }
        self.sides[side] = turns;
    }

    /// Steps `side` on by `2^level` frames, and sets `rotors` to it.
    fn step_side(&mut self, side: usize, level: usize, rotors: &mut [Rotor]) {
        let sign = [1.0, -1.0][side];
        let (levels, powers) = (self.levels, &self.powers);
        let turns = &mut self.sides[side];
        for (turn, (value, rotor)) in turns.iter_mut().zip(rotors).enumerate() {
            *value = turned(*value, powers[turn * levels + level], sign);
            (rotor.sin, rotor.cos) = *value;
        }
    }
}

impl Problem<'_> {
    /// Prepares the fast kernel for segment (`start`, `end`) with every
    /// turn at its middle frame (its power-of-two steps follow when a ring
    /// first asks for them); `false` where the scheme or skeleton has no
    /// fast kernel.
    pub(in crate::adaptive) fn strided_begin(
        &self,
        start: usize,
        end: usize,
        scratch: &mut Scratch,
    ) -> bool {
        let Some(fast) = self.fast.as_ref() else {
            return false;
        };
        self.fast_prepare(fast, start, end, scratch);
        let middle = (start + end) / 2;
        self.fast_seed(fast, start, end, middle, scratch);
        let turns = &mut scratch.strided;
        turns.middle = middle;
        turns.levels = (end - start).ilog2() as usize + 1;
        turns.at_middle.clear();
        let at_middle = scratch
            .fast_rotors
            .iter()
            .map(|rotor| (rotor.sin, rotor.cos));
        turns.at_middle.extend(at_middle);
        turns.powers.clear();
        true
    }

    /// The fast kernel's error at the middle frame of the segment
    /// [`Problem::strided_begin`] prepared.
    pub(in crate::adaptive) fn strided_middle(
        &self,
        (start, end): (usize, usize),
        scratch: &mut Scratch,
    ) -> Option<FrameError> {
        let fast = self.fast.as_ref()?;
        let turns = &scratch.strided;
        for (rotor, &(sin, cos)) in scratch.fast_rotors.iter_mut().zip(&turns.at_middle) {
            (rotor.sin, rotor.cos) = (sin, cos);
        }
        Some(self.fast_error(fast, start, end, turns.middle, scratch))
    }

    /// The power-of-two steps of every turn, made when first asked for (a
    /// segment ruled out at its middle frame needs none).
    fn strided_powers(scratch: &mut Scratch) {
        let turns = &mut scratch.strided;
        if !turns.powers.is_empty() {
            return;
        }
        for &step in &scratch.fast_steps {
            let mut power = step.sin_cos();
            for _ in 0..turns.levels {
                turns.powers.push(power);
                let (s, c) = power;
                power = (2.0 * s * c, c * c - s * s);
            }
        }
    }

    /// The fast kernel's error at the frames `middle ± (offset + k · step)`
    /// inside the segment [`Problem::strided_begin`] prepared, out from the
    /// middle (forward, then back, then the next `k`), until `visit` says
    /// stop. `offset` and `step` are powers of two.
    pub(in crate::adaptive) fn strided_ring(
        &self,
        (start, end): (usize, usize),
        (offset, step): (usize, usize),
        scratch: &mut Scratch,
        mut visit: impl FnMut(usize, FrameError, &Scratch) -> bool,
    ) {
        let Some(fast) = self.fast.as_ref() else {
            return;
        };
        debug_assert!(offset.is_power_of_two() && step.is_power_of_two());
        Problem::strided_powers(scratch);
        let middle = scratch.strided.middle;
        let level = step.trailing_zeros() as usize;
        for k in 0.. {
            let distance = offset + k * step;
            let frames = [middle + distance, middle.wrapping_sub(distance)];
            let inside = frames.map(|frame| frame > start && frame < end);
            if !inside[0] && !inside[1] {
                return;
            }
            for side in (0..2).filter(|&side| inside[side]) {
                let (turns, rotors) = (&mut scratch.strided, &mut scratch.fast_rotors);
                if k.is_multiple_of(RESEED) {
                    turns.seed_side(side, distance, rotors);
                } else {
                    turns.step_side(side, level, rotors);
                }
                let frame = frames[side];
                let error = self.fast_error(fast, start, end, frame, scratch);
                if !visit(frame, error, scratch) {
                    return;
                }
            }
        }
    }

    /// Each point's distance from the input at `frame`, cm, in the pose the
    /// last fast kernel evaluation into `scratch` solved (which must be that
    /// frame's).
    pub(in crate::adaptive) fn fast_distances(
        &self,
        frame: usize,
        scratch: &Scratch,
        distances: &mut Vec<f64>,
    ) {
        self.point_distances(frame, scratch.fast_ends.iter().copied(), distances);
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{EXACT, dance};
    use super::super::{FAST_MARGIN_CM, Problem};

    /// Segments of the dance, both exact schemes: the strided errors (the
    /// middle frame, then rings of offsets and steps 1 to 64) are the
    /// reference's to far within the kernel's margin, and each ring visits
    /// the frames it should.
    #[test]
    fn strided_errors_agree_with_the_reference_far_within_the_margin() {
        let (skeleton, motion) = dance();
        for scheme in EXACT {
            let problem = Problem::new(&skeleton, &motion, scheme);
            let mut scratch = problem.scratch();
            let mut checked = 0;
            for (start, end) in [(0, 40), (100, 107), (500, 700), (1000, 1085), (300, 302)] {
                let frames: Vec<usize> = (start + 1..end).collect();
                let reference = problem.pair_errors(start, end, &frames);
                let agrees = |frame: usize, error: super::super::FrameError, case: &str| {
                    let expected = reference[frame - start - 1];
                    let slack = 1e-3 * FAST_MARGIN_CM;
                    assert!((error.max - expected.max).abs() < slack, "{case}");
                    let squared = (error.squared - expected.squared).abs();
                    assert!(squared < slack * (1.0 + expected.squared), "{case}");
                };
                assert!(problem.strided_begin(start, end, &mut scratch));
                let middle = (start + end) / 2;
                let error = problem.strided_middle((start, end), &mut scratch).unwrap();
                agrees(middle, error, &format!("{scheme} ({start}, {end}) middle"));
                let rings = [(1, 1), (1, 2), (2, 4), (4, 4), (16, 32), (64, 64), (8, 16)];
                for (offset, step) in rings {
                    let mut visited = Vec::new();
                    problem.strided_ring(
                        (start, end),
                        (offset, step),
                        &mut scratch,
                        |frame, error, _| {
                            let case = format!(
                                "{scheme} ({start}, {end}) frame {frame}, ring {offset} + k {step}"
                            );
                            agrees(frame, error, &case);
                            visited.push(frame);
                            checked += 1;
                            true
                        },
                    );
                    visited.sort();
                    let expected: Vec<usize> = (start + 1..end)
                        .filter(|&frame| {
                            frame.abs_diff(middle) >= offset
                                && (frame.abs_diff(middle) - offset) % step == 0
                        })
                        .collect();
                    assert_eq!(
                        visited, expected,
                        "{scheme} ({start}, {end}) ring {offset} + k {step}"
                    );
                }
            }
            assert!(checked > 600, "{checked}");
        }
    }
}
