//! The exact K-key search (MOCAP.md, "Exact selection"): for a scheme where
//! [`super::is_exact`] holds, the K keys of least summed squared error among
//! the placements whose worst joint is within a limit (the local search's,
//! so that the result never leaves a worse joint than before), given one
//! such placement's total `U` (the local search's). It runs where the
//! search by a price on each key ([`super::key_price`]) finds no price that
//! gives K keys.
//!
//! It is the recurrence over (frame, keys used) on every segment of the
//! motion at any length, but few long segments are evaluated in full:
//!
//! 1. *Short segments* (up to the even spacing of K keys) are evaluated
//!    once, in parallel over their first key.
//! 2. *The recurrence*, frame by frame: the short segments into a frame
//!    first; then the long segments that end the best paths into the frame
//!    before, extended by one frame (most often the best ones here too, so
//!    that the others meet totals that are nearly final); then the other
//!    longer ones nearest first, in rounds of doubling length. Each long
//!    segment is held against what it would have to beat: the most, over
//!    the levels of its first key, that it may add and still lower (or tie)
//!    a total at its end without going over `U`. A level whose best total is
//!    already over `U` is dropped. (The order decides only which segments
//!    are evaluated in full, never the totals.)
//!
//! A longer segment is ruled out at once where the root point's summed
//! squared error (exact in O(1), see [`RootBound`]) is over what it must
//! beat, or its middle frame over the worst joint; otherwise it is
//! evaluated by the reference, middle frame first, and dropped as soon as
//! its running sum is over (each frame only adds). A segment so dropped
//! lowers no total, so the totals are those of the recurrence over every
//! segment: the result is optimal with no cap on the gaps between keys. Of
//! equal totals the earliest start wins, as in a recurrence that tries
//! starts in increasing order.
//!
//! (A bound on each suffix from a penalised recurrence over frames alone,
//! to drop the levels that cannot end within `U`, was measured: it halved
//! the levels kept but its own pass cost more than it saved.)

use rayon::prelude::*;

use super::Problem;
use super::exact::{Limits, RootBound, Segment, screened_frames_within, segments_within};

/// Relative allowance on a total the recurrence compares: a segment or a
/// state is dropped only when it is over by more than rounding.
const ROUNDING: f64 = 1e-9;

/// The most work, `frames² / keys`, that a K-key search (by a price on
/// each key, then this recurrence) is run for: its time grows about as that
/// does (measured on two cores with the price search and the floor on the
/// frames not yet summed: 1,086 frames and 26 keys, 45,000, in 1.4–2.0 s;
/// 3,261 frames and 80 keys, 133,000, in 4.9–6.0 s; with the fast
/// kernel's screen, 3.1 s for linear Euler and 4.3 s for SLERP). A larger
/// one keeps the local search's keys, labelled heuristic.
pub const WORK_LIMIT: usize = 50_000;

/// Whether the K-key search runs for `count` keys on `frames` frames
/// within `limit` (see [`WORK_LIMIT`]).
pub fn within_work_limit(frames: usize, count: usize, limit: usize) -> bool {
    frames.saturating_mul(frames) / count.max(1) <= limit
}

/// `count` keys with the least summed squared error among those with no
/// joint over `worst` cm, given that such a placement exists with a summed
/// squared error of `squared` cm²; `None` if there is none.
pub fn least_squared_error(
    problem: &Problem<'_>,
    count: usize,
    worst: f64,
    squared: f64,
) -> Option<Vec<usize>> {
    let frames = problem.frame_count();
    let ceiling = squared * (1.0 + ROUNDING) + ROUNDING;
    let limits = Limits {
        worst,
        squared: ceiling,
    };
    let short = (frames - 1).div_ceil(count - 1).max(1);
    let search = Search {
        problem,
        root: RootBound::new(problem),
        limits,
        short,
        into: segments_within(problem, limits, Some(short)),
    };
    search.recurrence(count).keys()
}

/// What the recurrence reads: the problem, its root bound, the limits of a
/// useful segment, and the short segments by end frame.
struct Search<'p> {
    problem: &'p Problem<'p>,
    root: Option<RootBound>,
    limits: Limits,
    short: usize,
    into: Vec<Vec<Segment>>,
}

impl Search<'_> {
    /// The segments among `pairs` (`start`, `end`) that keep every joint
    /// within the worst and add at most `room(start, end)`, with their
    /// summed squared errors (evaluated in parallel).
    fn within_room(
        &self,
        pairs: impl Iterator<Item = (usize, usize)>,
        room: impl Fn(usize, usize) -> f64 + Sync,
    ) -> Vec<(usize, usize, f64)> {
        let worst = self.limits.worst;
        let candidates: Vec<(usize, usize, f64)> = pairs
            .filter_map(|(start, end)| {
                let root = self.root.as_ref();
                let root_over =
                    |room: f64| root.is_some_and(|root| root.squared_sum(start, end) > room);
                if root.is_some_and(|root| root.rules_out_max(start, end, worst))
                    || root_over(self.limits.squared)
                {
                    return None;
                }
                let room = room(start, end).min(self.limits.squared);
                (room >= 0.0 && !root_over(room)).then_some((start, end, room))
            })
            .collect();
        candidates
            .par_iter()
            .map_init(
                || self.problem.scratch(),
                |scratch, &(start, end, room)| {
                    let limits = Limits {
                        worst,
                        squared: room,
                    };
                    let error = screened_frames_within(self.problem, start, end, limits, scratch)?;
                    Some((start, end, error.squared))
                },
            )
            .flatten()
            .collect()
    }

    /// The lengths past the short ones, up to `longest`, in rounds of
    /// doubling length (nearest first).
    fn rounds(&self, longest: usize) -> Vec<std::ops::RangeInclusive<usize>> {
        let mut rounds = Vec::new();
        let mut nearest = self.short + 1;
        while nearest <= longest {
            let farthest = (2 * nearest - 1).min(longest);
            rounds.push(nearest..=farthest);
            nearest = farthest + 1;
        }
        rounds
    }

    /// The recurrence over (frame, keys used).
    fn recurrence(&self, count: usize) -> Table {
        let frames = self.problem.frame_count();
        let mut table = Table::new(frames, count);
        let ceiling = self.limits.squared;
        table.keep(0, ceiling);
        for end in 1..frames {
            for segment in &self.into[end] {
                table.relax(segment.start, end, segment.squared);
            }
            let predicted = table.predicted_starts(end, self.short);
            let room = |start, end| table.headroom(start, end, ceiling);
            let pairs = predicted.iter().map(|&start| (start, end));
            for (start, _, squared) in self.within_room(pairs, room) {
                table.relax(start, end, squared);
            }
            for lengths in self.rounds(end) {
                let pairs = lengths
                    .map(|length| (end - length, end))
                    .filter(|(start, _)| predicted.binary_search(start).is_err());
                let room = |start, end| table.headroom(start, end, ceiling);
                for (start, _, squared) in self.within_room(pairs, room) {
                    table.relax(start, end, squared);
                }
            }
            table.keep(end, ceiling);
        }
        table
    }
}

/// The best totals and their links, by frame and then by keys used
/// (`frame * levels + keys − 1`), and per frame the levels kept.
struct Table {
    levels: usize,
    best: Vec<f64>,
    previous: Vec<u32>,
    kept: Vec<std::ops::Range<usize>>,
}

impl Table {
    fn new(frames: usize, levels: usize) -> Table {
        let mut best = vec![f64::INFINITY; frames * levels];
        best[0] = 0.0;
        Table {
            levels,
            best,
            previous: vec![0; frames * levels],
            kept: vec![0..0; frames],
        }
    }

    /// Keeps the levels of `frame` (its totals final) within `ceiling`:
    /// from the first to the last such level.
    fn keep(&mut self, frame: usize, ceiling: f64) {
        let row = &self.best[frame * self.levels..(frame + 1) * self.levels];
        let within = |level: &usize| row[*level] <= ceiling;
        let first = (0..self.levels).find(within);
        let last = (0..self.levels).rev().find(within);
        self.kept[frame] = match (first, last) {
            (Some(first), Some(last)) => first..last + 1,
            _ => 0..0,
        };
    }

    /// The kept levels of `start` that a segment may extend (all but the
    /// last level, which has every key already).
    fn extendable(&self, start: usize) -> std::ops::Range<usize> {
        let kept = &self.kept[start];
        kept.start..kept.end.min(self.levels - 1)
    }

    /// Takes segment (`start`, `end`) of summed squared error `squared` at
    /// every level it lowers from a kept level of `start` (of equal totals,
    /// the earlier start).
    fn relax(&mut self, start: usize, end: usize, squared: f64) {
        let levels = self.levels;
        let kept = self.extendable(start);
        let (before, after) = self.best.split_at_mut(end * levels);
        let from = &before[start * levels..(start + 1) * levels];
        let to = &mut after[..levels];
        let links = &mut self.previous[end * levels..(end + 1) * levels];
        for level in kept {
            let total = from[level] + squared;
            let earlier = total == to[level + 1] && (start as u32) < links[level + 1];
            if total < to[level + 1] || earlier {
                to[level + 1] = total;
                links[level + 1] = start as u32;
            }
        }
    }

    /// The starts of the segments that end the best paths into the frame
    /// before `end`, where they are longer than `short` from `end`: the
    /// likely best long segments into `end` (increasing, each once).
    fn predicted_starts(&self, end: usize, short: usize) -> Vec<usize> {
        let levels = self.levels;
        let before = end - 1;
        let links = &self.previous[before * levels..(before + 1) * levels];
        let mut starts: Vec<usize> = self.kept[before]
            .clone()
            .filter(|&level| level > 0)
            .map(|level| links[level] as usize)
            .filter(|&start| end - start > short && !self.kept[start].is_empty())
            .collect();
        starts.sort_unstable();
        starts.dedup();
        starts
    }

    /// The most a segment from `start` into `end` may add and still lower
    /// (or tie) a total at `end` without going over `ceiling`; negative
    /// when it can't.
    fn headroom(&self, start: usize, end: usize, ceiling: f64) -> f64 {
        let levels = self.levels;
        let kept = self.extendable(start);
        let from = &self.best[start * levels..(start + 1) * levels];
        let to = &self.best[end * levels..(end + 1) * levels];
        let mut most = f64::NEG_INFINITY;
        for level in kept {
            most = most.max(to[level + 1].min(ceiling) - from[level]);
        }
        most + ROUNDING * ceiling
    }

    /// The keys of the best path to the last frame with every level used.
    fn keys(&self) -> Option<Vec<usize>> {
        let levels = self.levels;
        let last = self.best.len() / levels - 1;
        if !self.best[last * levels + levels - 1].is_finite() {
            return None;
        }
        let mut keys = vec![last];
        for level in (1..levels).rev() {
            let here = *keys.last()?;
            keys.push(self.previous[here * levels + level] as usize);
        }
        keys.reverse();
        Some(keys)
    }
}
