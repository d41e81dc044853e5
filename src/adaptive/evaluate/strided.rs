//! The fast kernel at frames a power-of-two stride apart, for the exact
//! K-key search's screen (`exact::screen`): the middle frame first, then
//! the frames a stride from it, strides halving. Every turn's sine and
//! cosine is taken once, at the middle frame, with its step of one frame;
//! the steps of 2, 4, 8, … frames are its powers by squaring, and any other
//! frame's turn is the middle's stepped by the powers in its distance (one
//! complex product a bit). So a segment costs two `sin_cos` a turn however
//! many strides it is screened at, where seeding each stride would cost two
//! more a stride.
//!
//! Rounding: a power by `k` squarings is within about `2^k` roundings of
//! the turn it stands for, and a frame at most 32 strides
//! ([`super::RESEED`]) from where its turn was last taken from the middle,
//! so a turn is off by far less than 1e-12 on any motion of under a
//! million frames; the points, by less than 1e-9 cm, within the kernel's
//! margin ([`super::FAST_MARGIN_CM`]).

use super::{FrameError, Problem, RESEED, Rotor, Scratch};

/// Every turn at the segment's middle frame, and its steps of `2^k`
/// frames, turn-major.
#[derive(Default)]
pub(in crate::adaptive) struct Turns {
    middle: usize,
    at_middle: Vec<Rotor>,
    /// `(sin, cos)` of each turn's step of `2^k` frames, `levels` a turn.
    powers: Vec<(f64, f64)>,
    levels: usize,
}

impl Turns {
    /// `(sin, cos)` of turn `turn` at `offset` frames from the middle.
    fn at(&self, turn: usize, offset: isize) -> (f64, f64) {
        let Rotor { sin, cos, .. } = self.at_middle[turn];
        let (mut sin, mut cos) = (sin, cos);
        let sign = offset.signum() as f64;
        let mut rest = offset.unsigned_abs();
        let mut level = 0;
        while rest > 0 {
            if rest & 1 == 1 {
                let (s, c) = self.powers[turn * self.levels + level];
                let s = sign * s;
                (sin, cos) = (sin * c + cos * s, cos * c - sin * s);
            }
            rest >>= 1;
            level += 1;
        }
        (sin, cos)
    }
}

impl Problem<'_> {
    /// Prepares the fast kernel for segment (`start`, `end`) with every
    /// turn at its middle frame and its power-of-two steps; `false` where
    /// the scheme or skeleton has no fast kernel.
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
        let levels = (end - start).ilog2() as usize + 1;
        let turns = &mut scratch.strided;
        turns.middle = middle;
        turns.levels = levels;
        turns.at_middle.clear();
        turns.at_middle.extend_from_slice(&scratch.fast_rotors);
        turns.powers.clear();
        true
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

    /// The fast kernel's error at frames `first`, `first + stride`, … below
    /// `end` of the segment [`Problem::strided_begin`] prepared, in order,
    /// until `visit` says stop. `stride` is a power of two.
    pub(in crate::adaptive) fn strided_errors(
        &self,
        (start, end): (usize, usize),
        (first, stride): (usize, usize),
        scratch: &mut Scratch,
        mut visit: impl FnMut(usize, FrameError, &Scratch) -> bool,
    ) {
        let Some(fast) = self.fast.as_ref() else {
            return;
        };
        debug_assert!(stride.is_power_of_two());
        let frames = (first..end).step_by(stride).len();
        if frames > 1 || first != scratch.strided.middle {
            Problem::strided_powers(scratch);
        }
        let turns = &scratch.strided;
        if frames > 1 {
            let level = stride.trailing_zeros() as usize;
            for (turn, rotor) in scratch.fast_rotors.iter_mut().enumerate() {
                (rotor.step_sin, rotor.step_cos) = turns.powers[turn * turns.levels + level];
            }
        }
        for (steps, frame) in (first..end).step_by(stride).enumerate() {
            if steps.is_multiple_of(RESEED) {
                let turns = &scratch.strided;
                let offset = frame as isize - turns.middle as isize;
                for (turn, rotor) in scratch.fast_rotors.iter_mut().enumerate() {
                    (rotor.sin, rotor.cos) = turns.at(turn, offset);
                }
            } else {
                scratch.fast_rotors.iter_mut().for_each(Rotor::step);
            }
            let error = self.fast_error(fast, start, end, frame, scratch);
            if !visit(frame, error, scratch) {
                return;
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
        let points = scratch.fast_ends.len();
        let input = &self.input_positions[frame * points..(frame + 1) * points];
        distances.clear();
        distances.extend(
            (scratch.fast_ends.iter().zip(input))
                .map(|(end, expected)| (*end - *expected).length() * self.centimetres),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{EXACT, dance};
    use super::super::{FAST_MARGIN_CM, Problem};

    /// Segments of the dance, both exact schemes: the strided errors (the
    /// middle frame, then strides of 16 down to 1, from the middle and from
    /// the first frame) are the reference's to far within the kernel's
    /// margin.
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
                assert!(problem.strided_begin(start, end, &mut scratch));
                let middle = (start + end) / 2;
                let firsts = [middle, start + 1, middle - (middle - start - 1) / 4 * 4];
                for (first, stride) in firsts
                    .into_iter()
                    .flat_map(|first| [64, 16, 4, 2, 1].map(|stride| (first, stride)))
                {
                    problem.strided_errors(
                        (start, end),
                        (first, stride),
                        &mut scratch,
                        |frame, error, _| {
                            let expected = reference[frame - start - 1];
                            let slack = 1e-3 * FAST_MARGIN_CM;
                            let case =
                                format!("{scheme} ({start}, {end}) frame {frame}, stride {stride}");
                            assert!((error.max - expected.max).abs() < slack, "{case}");
                            let squared = (error.squared - expected.squared).abs();
                            assert!(squared < slack * (1.0 + expected.squared), "{case}");
                            checked += 1;
                            true
                        },
                    );
                }
            }
            assert!(checked > 1500, "{checked}");
        }
    }
}
