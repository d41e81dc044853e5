//! Exact key selection for the schemes whose segment depends only on its two
//! end keys (a reach of 0 in the registry, [`Scheme::reach`]: linear Euler
//! and SLERP today). Then a frame's error is a function of the two keys
//! around it alone, and whole schedules are paths through segments
//! (MOCAP.md, "Exact selection"):
//!
//! - *fewest keys within E cm*: a shortest path from frame 0 to the last
//!   frame over the segments whose every frame and joint is within E (among
//!   the shortest, the one with the least summed squared error);
//! - *K keys*: the least summed squared error by dynamic programming over
//!   (frame, keys used), among the placements whose worst joint is no worse
//!   than the local search's ([`super::Problem::select`]), so that the
//!   result never leaves a worse joint than before.
//!
//! A segment is ruled out as soon as one frame is over the limit (the
//! middle frame first), and before any forward kinematics when the root
//! point alone is over it: the root translation is linear between the keys,
//! so the root point's error at the middle frame and its mean square over
//! the segment are exact in O(1) from prefix sums ([`RootBound`]).
//!
//! The bound search ([`fewest_keys`]) finds the shortest path without
//! evaluating every feasible segment: breadth-first sweeps count the fewest
//! keys from frame 0 and to the last frame (a frame stops at its first
//! feasible segment), and the least-squared-error recurrence then runs over
//! the frames on some shortest path only. Its segments are judged by the
//! fast kernel ([`Problem::fast_check`]) where that is clear by far more
//! than its rounding, and by the reference evaluation otherwise; every best
//! total and tie is summed by the reference, so the keys are the ones the
//! recurrence over every segment gives. The segments into one frame are
//! judged in the order of their first key's total, and each stops as soon
//! as its frames surely sum to more than the least total so far could be
//! (it can neither win nor tie). Any segment of the motion, at any
//! length, is so either judged or ruled out by the root bound: the bound
//! case needs no cap on a segment's length.
//!
//! The K-key searches are in `key_price` and `least_squares`; they share
//! this module's segment evaluation ([`segments_within`], [`frames_within`]),
//! its screen by the fast kernel before the reference sums a segment
//! ([`screen`]), and its root bound.

use rayon::prelude::*;

use super::evaluate::{FAST_MARGIN_CM, FastCheck, Scratch};
use super::{FrameError, Problem};
use crate::interpolation::Scheme;

/// Whether exact selection applies to `scheme`: its segments depend on their
/// two end keys alone.
pub fn is_exact(scheme: Scheme) -> bool {
    scheme.reach() == 0
}

/// Rounding allowance when the root bound rules a segment out, cm (or cm²,
/// relative): a segment is ruled out only when clearly over.
const ROOT_MARGIN: f64 = 1e-9;

/// O(1) lower bounds on a segment's joint-position error from the root
/// point alone (which is one of the joints measured), for a root translation
/// interpolated linearly between keys.
pub struct RootBound {
    /// The root point per frame, cm, relative to its mean (smaller sums).
    points: Vec<[f64; 3]>,
    /// Prefix sums over frames `0..f` of the point, of `f ·` point, and of
    /// its squared length.
    sum: Vec<[f64; 3]>,
    weighted: Vec<[f64; 3]>,
    squared: Vec<f64>,
    /// Largest squared length of any point (for the rounding allowance).
    scale: f64,
}

impl RootBound {
    /// The bound for `problem`, or `None` when its root translation is not
    /// linear between keys.
    pub fn new(problem: &Problem<'_>) -> Option<RootBound> {
        if !problem.linear_root() {
            return None;
        }
        let frames = problem.frame_count();
        let raw: Vec<[f64; 3]> = (0..frames)
            .map(|frame| problem.root_point_cm(frame).to_array())
            .collect();
        let mut mean = [0.0; 3];
        for point in &raw {
            for axis in 0..3 {
                mean[axis] += point[axis] / frames as f64;
            }
        }
        let points: Vec<[f64; 3]> = raw
            .iter()
            .map(|p| [p[0] - mean[0], p[1] - mean[1], p[2] - mean[2]])
            .collect();
        let (mut sum, mut weighted, mut squared) = (vec![[0.0; 3]], vec![[0.0; 3]], vec![0.0]);
        let mut scale = 0.0f64;
        for (frame, point) in points.iter().enumerate() {
            let (s, w) = (sum[frame], weighted[frame]);
            sum.push([s[0] + point[0], s[1] + point[1], s[2] + point[2]]);
            let f = frame as f64;
            weighted.push([
                w[0] + f * point[0],
                w[1] + f * point[1],
                w[2] + f * point[2],
            ]);
            let length = dot(point, point);
            squared.push(squared[frame] + length);
            scale = scale.max(length);
        }
        Some(RootBound {
            points,
            sum,
            weighted,
            squared,
            scale,
        })
    }

    /// The root point's error at `frame` between keys `start` and `end`, cm.
    fn error_at(&self, start: usize, end: usize, frame: usize) -> f64 {
        let t = (frame - start) as f64 / (end - start) as f64;
        let (a, b, p) = (self.points[start], self.points[end], self.points[frame]);
        let e = [
            a[0] + t * (b[0] - a[0]) - p[0],
            a[1] + t * (b[1] - a[1]) - p[1],
            a[2] + t * (b[2] - a[2]) - p[2],
        ];
        dot(&e, &e).sqrt()
    }

    /// The root point's largest error over the frames strictly inside
    /// (`start`, `end`), cm.
    pub fn worst(&self, start: usize, end: usize) -> f64 {
        (start + 1..end)
            .map(|frame| self.error_at(start, end, frame))
            .fold(0.0, f64::max)
    }

    /// A lower bound on the root point's summed squared error over the
    /// frames strictly inside (`start`, `end`), cm² (exact but for a rounding
    /// allowance taken off).
    pub fn squared_sum(&self, start: usize, end: usize) -> f64 {
        let m = (end - start - 1) as f64;
        if m <= 0.0 {
            return 0.0;
        }
        let h = (end - start) as f64;
        let (a, b) = (self.points[start], self.points[end]);
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let range = |prefix: &[[f64; 3]]| {
            let (high, low) = (prefix[end], prefix[start + 1]);
            [high[0] - low[0], high[1] - low[1], high[2] - low[2]]
        };
        let (sum, weighted) = (range(&self.sum), range(&self.weighted));
        let squared = self.squared[end] - self.squared[start + 1];
        // Σ t² with t = u/h, u = 1..m; Σ t·(p_f − a) = (Σ f p_f − start Σ p_f − a Σ u)/h.
        let t_squared = m * (m + 1.0) * (2.0 * m + 1.0) / (6.0 * h * h);
        let u_sum = m * (m + 1.0) / 2.0;
        let s = start as f64;
        let mut cross = 0.0;
        for axis in 0..3 {
            let tp = (weighted[axis] - s * sum[axis] - a[axis] * u_sum) / h;
            cross += d[axis] * tp;
        }
        let p_squared = squared - 2.0 * dot(&a, &sum) + m * dot(&a, &a);
        let total = dot(&d, &d) * t_squared - 2.0 * cross + p_squared;
        // Rounding: the prefix sums of f · point run to about end² · √scale,
        // and their products with a point's coordinates to end² · scale.
        let allowance = 1e-12 * (1.0 + self.scale) * (1.0 + end as f64).powi(2);
        (total - allowance).max(0.0)
    }

    /// Whether the root point alone puts some frame of the segment over
    /// `bound` cm: [`RootBound::rules_out_max`], or its worst frame.
    pub fn rules_out(&self, start: usize, end: usize, bound: f64) -> bool {
        self.rules_out_max(start, end, bound) || self.worst(start, end) > bound + ROOT_MARGIN
    }

    /// Whether the root point alone puts some frame of the segment over
    /// `bound` cm: at the middle frame, or on average over the segment.
    pub fn rules_out_max(&self, start: usize, end: usize, bound: f64) -> bool {
        if end - start < 2 {
            return false;
        }
        let middle = (start + end) / 2;
        if self.error_at(start, end, middle) > bound + ROOT_MARGIN {
            return true;
        }
        let frames = (end - start - 1) as f64;
        self.squared_sum(start, end) > frames * bound * bound * (1.0 + ROOT_MARGIN)
    }
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A segment from `start` to `end`: its frames' summed squared error and
/// worst joint.
#[derive(Clone, Copy, Debug)]
pub(super) struct Segment {
    pub start: usize,
    pub squared: f64,
}

/// The limits a segment must keep to be of use: every joint within `worst`
/// cm, and a summed squared error of at most `squared` cm².
#[derive(Clone, Copy, Debug)]
pub(super) struct Limits {
    pub worst: f64,
    pub squared: f64,
}

/// The error of segment (`start`, `end`), or `None` as soon as one of its
/// frames breaks `limits` (the middle frame is tried first).
fn segment_within(
    problem: &Problem<'_>,
    root: Option<&RootBound>,
    start: usize,
    end: usize,
    limits: Limits,
    scratch: &mut Scratch,
) -> Option<FrameError> {
    if end - start >= 2 && root.is_some_and(|root| root.rules_out(start, end, limits.worst)) {
        return None;
    }
    frames_within(problem, start, end, limits, scratch)
}

/// [`segment_within`] past the root bound: every frame by forward
/// kinematics, in bisection order (middle, quarters, eighths, …),
/// interpolated in batches of 1, 2, 4 and then 8 frames, stopping at the first frame
/// that puts the running totals over `limits` (they only grow, so where it
/// stops changes nothing but the time). The order is made as it is used,
/// so a segment dropped early costs only the frames it visited.
pub(super) fn frames_within(
    problem: &Problem<'_>,
    start: usize,
    end: usize,
    limits: Limits,
    scratch: &mut Scratch,
) -> Option<FrameError> {
    let mut done = Partial::default();
    match resume_within(problem, (start, end), &mut done, limits, scratch) {
        Stop::Complete => Some(done.error),
        Stop::OverWorst | Stop::OverSquared => None,
    }
}

/// [`frames_within`], screened first by the fast kernel ([`screen`]): the
/// reference sums only the segments the screen cannot rule out.
pub(super) fn screened_frames_within(
    problem: &Problem<'_>,
    start: usize,
    end: usize,
    limits: Limits,
    scratch: &mut Scratch,
) -> Option<FrameError> {
    match screen(problem, (start, end), limits, scratch) {
        Some(Screen::OverWorst | Screen::OverSquared { .. }) => None,
        Some(Screen::Open { .. }) | None => frames_within(problem, start, end, limits, scratch),
    }
}

/// A segment's evaluation so far: the first `visited` frames of its
/// bisection order and their totals, and a lower bound on its whole summed
/// squared error (at least `error.squared`).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Partial {
    pub visited: usize,
    pub error: FrameError,
    pub floor: f64,
}

/// Where [`resume_within`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Stop {
    /// Every frame visited, within the limits.
    Complete,
    /// A joint over the worst: the segment is of no use at any limit.
    OverWorst,
    /// The summed squared error over the limit asked (or surely going to
    /// be, by its floor).
    OverSquared,
}

/// The most frames interpolated in one batch. Batches double from one
/// frame up to this, and the floor is checked after each, so a segment
/// stops within this many frames of where its floor first puts it over
/// (measured on the martial arts at 80 keys, one after the other: 7.4–7.9 →
/// 6.6–6.8 s for linear Euler, 6.1–7.0 → 5.3–5.9 s for SLERP, against
/// doubling without end; the dance and the bound search unchanged).
const LARGEST_BATCH: usize = 8;

/// Rounding allowance on a frame's error distance in the floor, cm: far
/// more than the reference's own rounding (about 1e-12 cm).
const FLOOR_MARGIN_CM: f64 = 1e-6;

/// [`frames_within`] from where `done` left off: the frames after its
/// first `done.visited` in bisection order are added to it until one puts
/// it over `limits` or none is left. Resumed or not, a segment's totals are
/// the same sums, frame by frame in the same order. After each batch the
/// frames not yet visited are bounded from below ([`unvisited_floor`]), and
/// the evaluation stops as soon as the sum and that bound are over the limit.
pub(super) fn resume_within(
    problem: &Problem<'_>,
    (start, end): (usize, usize),
    done: &mut Partial,
    limits: Limits,
    scratch: &mut Scratch,
) -> Stop {
    let mut intervals = std::mem::take(&mut scratch.bisection);
    let mut batch = std::mem::take(&mut scratch.batch);
    let mut norms = std::mem::take(&mut scratch.norms);
    let mut middle = std::mem::take(&mut scratch.middle);
    middle.clear();
    let from_middle = done.visited == 0;
    intervals.clear();
    intervals.push_back((start, end));
    next_in_bisection_order(&mut intervals, &mut batch, done.visited);
    norms.clear();
    norms.resize(end - start + 1, 0.0);
    let mut drift = None;
    let mut size = done.visited.clamp(1, LARGEST_BATCH);
    let stop = loop {
        next_in_bisection_order(&mut intervals, &mut batch, size);
        if batch.is_empty() {
            break Stop::Complete;
        }
        problem.interpolate_pair(start, end, &batch, scratch);
        let over = (0..batch.len()).find_map(|index| {
            let error = problem.interpolated_error(index, scratch);
            norms[batch[index] - start] = error.squared.sqrt();
            if from_middle && done.visited == 0 {
                problem.last_distances(batch[index], scratch, &mut middle);
            }
            let total = &mut done.error;
            total.squared += error.squared;
            total.max = total.max.max(error.max);
            done.visited += 1;
            if total.max > limits.worst {
                Some(Stop::OverWorst)
            } else {
                (total.squared > limits.squared).then_some(Stop::OverSquared)
            }
        });
        if let Some(stop) = over {
            break stop;
        }
        if limits.squared.is_finite() {
            let drift = *drift.get_or_insert_with(|| problem.interpolated_drift(start, end));
            if let Some(drift) = drift {
                let floor =
                    unvisited_floor(problem, start, intervals.iter().copied(), &norms, drift);
                done.floor = done.floor.max(done.error.squared + floor);
                if done.floor > limits.squared {
                    break Stop::OverSquared;
                }
            }
        }
        size = (size * 2).min(LARGEST_BATCH);
    };
    done.floor = done.floor.max(done.error.squared);
    scratch.bisection = intervals;
    scratch.batch = batch;
    scratch.norms = norms;
    scratch.middle = middle;
    stop
}

/// What the fast kernel tells of a segment before the reference sums it
/// ([`screen`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Screen {
    /// Some joint surely over the worst.
    OverWorst,
    /// The reference's summed squared error is surely over the limit: it is
    /// at least `floor`.
    OverSquared { floor: f64 },
    /// Not ruled out: only the reference can tell. Every frame was
    /// visited, and the reference's summed squared error is at most
    /// `upper`.
    Open { upper: f64 },
}

/// The coarsest stride of [`screen`]: the largest power of two within this
/// fraction of the segment (an eighth to a quarter of it).
const SCREEN_GRID: usize = 4;

/// Screens segment (`start`, `end`) against `limits` by the fast kernel,
/// before the reference sums it: the middle frame, then every frame a
/// multiple of a stride from it (an eighth to a quarter of the segment),
/// strides halving to 1. Each frame's reference error is bounded from below
/// by the fast one less its margin ([`FAST_MARGIN_CM`] per point), and
/// after each stride the frames not yet visited by the floor
/// ([`unvisited_floor`]). Each point's distance at the middle frame, less
/// the margin, goes to `scratch.middle`. `None` where there is no fast
/// kernel.
pub(super) fn screen(
    problem: &Problem<'_>,
    (start, end): (usize, usize),
    limits: Limits,
    scratch: &mut Scratch,
) -> Option<Screen> {
    let span = end - start;
    if span < 2 || !problem.strided_begin(start, end, scratch) {
        return (span < 2).then_some(Screen::Open { upper: 0.0 });
    }
    let mut tally = ScreenTally::new(problem, (start, end), limits, scratch);
    let middle = tally.middle;
    if let Some(error) = problem.strided_middle((start, end), scratch) {
        tally.visit(problem, middle, error, scratch);
    }
    let coarsest = 1 << (span / SCREEN_GRID).max(1).ilog2();
    let drift = problem.interpolated_drift(start, end);
    let mut stride = coarsest;
    while tally.verdict.is_none() {
        // The frames a multiple of this stride from the middle not visited
        // at the coarser one.
        let ring = match stride == coarsest {
            true => (stride, stride),
            false => (stride, 2 * stride),
        };
        problem.strided_ring((start, end), ring, scratch, |frame, error, scratch| {
            tally.visit(problem, frame, error, scratch)
        });
        if tally.verdict.is_some() || stride == 1 {
            break;
        }
        if let Some(drift) = drift {
            let visited = std::iter::once(start)
                .chain((grid_first(start, middle, stride)..end).step_by(stride))
                .chain(std::iter::once(end));
            let intervals = visited.clone().zip(visited.skip(1));
            let floor =
                tally.floor() + unvisited_floor(problem, start, intervals, &tally.norms, drift);
            if surely_over(floor, limits.squared) {
                tally.verdict = Some(Screen::OverSquared { floor });
            }
        }
        stride /= 2;
    }
    scratch.norms = tally.norms;
    scratch.middle = tally.middle_distances;
    let upper = tally.upper * (1.0 + 1e-12);
    Some(tally.verdict.unwrap_or(Screen::Open { upper }))
}

/// What [`screen`] has found so far: the lower bounds on the reference's
/// error distances of the frames visited, their sum of squares, and the
/// verdict once there is one.
struct ScreenTally {
    start: usize,
    middle: usize,
    limits: Limits,
    /// The fast kernel's allowance on a frame's error distance, cm.
    slack: f64,
    norms: Vec<f64>,
    sum: f64,
    /// The sum of squares of upper bounds on the same distances.
    upper: f64,
    middle_distances: Vec<f64>,
    verdict: Option<Screen>,
}

impl ScreenTally {
    fn new(
        problem: &Problem<'_>,
        (start, end): (usize, usize),
        limits: Limits,
        scratch: &mut Scratch,
    ) -> ScreenTally {
        let mut norms = std::mem::take(&mut scratch.norms);
        norms.clear();
        norms.resize(end - start + 1, 0.0);
        ScreenTally {
            start,
            middle: (start + end) / 2,
            limits,
            slack: (problem.joints_per_frame() as f64).sqrt() * FAST_MARGIN_CM,
            norms,
            sum: 0.0,
            upper: 0.0,
            middle_distances: std::mem::take(&mut scratch.middle),
            verdict: None,
        }
    }

    /// Adds the fast kernel's `error` at `frame`; whether to go on.
    fn visit(
        &mut self,
        problem: &Problem<'_>,
        frame: usize,
        error: FrameError,
        scratch: &Scratch,
    ) -> bool {
        if frame == self.middle {
            problem.fast_distances(frame, scratch, &mut self.middle_distances);
            for distance in &mut self.middle_distances {
                *distance = (*distance - FAST_MARGIN_CM).max(0.0);
            }
        }
        let distance = error.squared.sqrt();
        let norm = (distance - self.slack).max(0.0);
        self.norms[frame - self.start] = norm;
        self.sum += norm * norm;
        self.upper += (distance + self.slack).powi(2);
        if error.max > self.limits.worst + FAST_MARGIN_CM {
            self.verdict = Some(Screen::OverWorst);
        } else if surely_over(self.sum, self.limits.squared) {
            let floor = self.floor();
            self.verdict = Some(Screen::OverSquared { floor });
        }
        self.verdict.is_none()
    }

    /// A lower bound on the reference's sum over the frames visited, less
    /// the rounding of either sum.
    fn floor(&self) -> f64 {
        self.sum * (1.0 - 1e-12)
    }
}

/// The first frame after `start` a multiple of `stride` from `middle`.
fn grid_first(start: usize, middle: usize, stride: usize) -> usize {
    middle - (middle - start - 1) / stride * stride
}

/// Whether a lower bound on a sum of squares is over `limit` by more than
/// the rounding of the reference's own sum.
fn surely_over(bound: f64, limit: f64) -> bool {
    bound * (1.0 - 1e-12) > limit
}

/// A lower bound on the summed squared error of the frames inside the
/// `intervals` still to visit (their ends visited, or keys). A frame's
/// error distance differs from that of an end of its interval by at most
/// the interpolated points' drift (`drift` per frame) plus the input's
/// travel between the two (see `evaluate/drift.rs`); the distances at the
/// ends are in `norms` (0 where not known: at the keys, or visited in an
/// earlier call).
fn unvisited_floor(
    problem: &Problem<'_>,
    start: usize,
    intervals: impl IntoIterator<Item = (usize, usize)>,
    norms: &[f64],
    drift: f64,
) -> f64 {
    let mut floor = 0.0;
    for (low, high) in intervals {
        let from_low = (norms[low - start] - FLOOR_MARGIN_CM).max(0.0);
        let from_high = (norms[high - start] - FLOOR_MARGIN_CM).max(0.0);
        if from_low == 0.0 && from_high == 0.0 {
            continue;
        }
        for frame in low + 1..high {
            let apart = |other: usize| {
                let frames = frame.abs_diff(other) as f64;
                drift * frames + problem.input_travel(frame, other).unwrap_or(f64::INFINITY)
            };
            let near = (from_low - apart(low)).max(from_high - apart(high));
            if near > 0.0 {
                floor += near * near;
            }
        }
    }
    floor * (1.0 - 1e-9)
}

/// The next `size` frames (fewer at the end) in bisection order into
/// `batch`: the middles of the `intervals` still to visit, whose halves
/// are then visited in turn.
fn next_in_bisection_order(
    intervals: &mut std::collections::VecDeque<(usize, usize)>,
    batch: &mut Vec<usize>,
    size: usize,
) {
    batch.clear();
    while batch.len() < size {
        let Some((low, high)) = intervals.pop_front() else {
            return;
        };
        if high - low < 2 {
            continue;
        }
        let middle = (low + high) / 2;
        batch.push(middle);
        intervals.push_back((low, middle));
        intervals.push_back((middle, high));
    }
}

/// For every end frame, the segments ending there that keep `limits` and
/// are at most `cap` frames long (`None`: any length), with their errors.
pub(super) fn segments_within(
    problem: &Problem<'_>,
    limits: Limits,
    cap: Option<usize>,
) -> Vec<Vec<Segment>> {
    let frames = problem.frame_count();
    let root = RootBound::new(problem);
    if let Some(progress) = &problem.progress {
        progress.set_length(frames as u64 - 1);
        progress.set_position(0);
        progress.set_message(format!("first keys, {}", problem.scheme));
    }
    let by_start: Vec<Vec<(usize, Segment)>> = (0..frames - 1)
        .into_par_iter()
        .map_init(
            || problem.scratch(),
            |scratch, start| {
                if let Some(progress) = &problem.progress {
                    progress.inc(1);
                }
                let last = cap.map_or(frames - 1, |cap| (start + cap).min(frames - 1));
                (start + 1..=last)
                    .filter_map(|end| {
                        let error =
                            segment_within(problem, root.as_ref(), start, end, limits, scratch)?;
                        Some((
                            end,
                            Segment {
                                start,
                                squared: error.squared,
                            },
                        ))
                    })
                    .collect()
            },
        )
        .collect();
    let mut by_end = vec![Vec::new(); frames];
    for (end, segment) in by_start.into_iter().flatten() {
        by_end[end].push(segment);
    }
    by_end
}

/// The fewest keys that keep every joint of every frame within `bound` cm
/// (among as few, the least summed squared error), for a scheme where
/// [`is_exact`] holds.
///
/// The same path as a shortest path over every feasible segment, found
/// with fewer evaluations: first the fewest keys from frame 0 to each
/// frame and from each frame to the last, by breadth-first sweeps that stop
/// at a frame's first feasible segment; then the least summed squared error
/// over the frames on some shortest path only (see `Search::least_squared_path`).
pub fn fewest_keys(problem: &Problem<'_>, bound: f64) -> Vec<usize> {
    let limits = Limits {
        worst: bound,
        squared: f64::INFINITY,
    };
    let root = RootBound::new(problem);
    let search = Search {
        problem,
        limits,
        candidates: Candidates::new(problem, root.as_ref(), bound),
    };
    let frames = problem.frame_count();
    if let Some(progress) = &problem.progress {
        progress.set_length(3 * (frames as u64 - 1));
        progress.set_position(0);
        progress.set_message(format!("fewest keys, {}", problem.scheme));
    }
    let from_first = search.key_counts(Direction::FromFirst);
    let to_last = search.key_counts(Direction::ToLast);
    let fewest = from_first[frames - 1];
    let on_path: Vec<bool> = (0..frames)
        .map(|frame| from_first[frame] + to_last[frame] == fewest + 1)
        .collect();
    search.least_squared_path(&from_first, &on_path)
}

/// What the bound search reads: the problem, its limits, and the segments
/// the root bound leaves.
struct Search<'p> {
    problem: &'p Problem<'p>,
    limits: Limits,
    candidates: Candidates,
}

/// The segments two or more frames long that the root bound does not rule
/// out, by start (their ends, increasing) and by end (their starts,
/// increasing). A segment one frame long has no inside frame: always
/// feasible, with no error.
struct Candidates {
    ends: Vec<Vec<u32>>,
    starts: Vec<Vec<u32>>,
}

impl Candidates {
    fn new(problem: &Problem<'_>, root: Option<&RootBound>, bound: f64) -> Candidates {
        let frames = problem.frame_count();
        let ends: Vec<Vec<u32>> = (0..frames)
            .into_par_iter()
            .map(|start| {
                (start + 2..frames)
                    .filter(|&end| !root.is_some_and(|root| root.rules_out(start, end, bound)))
                    .map(|end| end as u32)
                    .collect()
            })
            .collect();
        let mut starts = vec![Vec::new(); frames];
        for (start, list) in ends.iter().enumerate() {
            for &end in list {
                starts[end as usize].push(start as u32);
            }
        }
        Candidates { ends, starts }
    }

    /// The frames a segment from `frame` may reach (`FromFirst`: its ends)
    /// or come from (`ToLast`: its starts), nearest first.
    fn neighbours(&self, frame: usize, direction: Direction) -> Vec<usize> {
        let (near, list) = match direction {
            Direction::FromFirst => (frame + 1, &self.ends[frame]),
            Direction::ToLast => (frame.wrapping_sub(1), &self.starts[frame]),
        };
        let mut all: Vec<usize> = list.iter().map(|&other| other as usize).collect();
        if direction == Direction::ToLast {
            all.reverse();
        }
        if near < self.ends.len() {
            all.insert(0, near);
        }
        all
    }
}

/// Which way [`Search::key_counts`] counts.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Direction {
    /// Keys from frame 0 to each frame.
    FromFirst,
    /// Keys from each frame to the last.
    ToLast,
}

impl Search<'_> {
    /// The fewest keys of a feasible path from frame 0 to each frame
    /// (`FromFirst`) or from each frame to the last (`ToLast`), both ends
    /// counted: breadth first, a level of keys at a time. A frame not yet
    /// reached is reached from the level before by the first feasible
    /// segment found (the shortest tried first); no other is evaluated.
    fn key_counts(&self, direction: Direction) -> Vec<usize> {
        let frames = self.problem.frame_count();
        let origin = match direction {
            Direction::FromFirst => 0,
            Direction::ToLast => frames - 1,
        };
        let mut counts = vec![0usize; frames];
        counts[origin] = 1;
        let mut level = vec![origin];
        while !level.is_empty() {
            let keys = counts[level[0]] + 1;
            // Each frame not yet reached, with the level's frames that may reach it.
            let mut sources = std::collections::BTreeMap::<usize, Vec<usize>>::new();
            for &frame in &level {
                for other in self.candidates.neighbours(frame, direction) {
                    if counts[other] == 0 {
                        sources.entry(other).or_default().push(frame);
                    }
                }
            }
            let sources: Vec<(usize, Vec<usize>)> = sources.into_iter().collect();
            level = sources
                .par_iter()
                .map_init(
                    || self.problem.scratch(),
                    |scratch, (target, from)| {
                        let mut from = from.clone();
                        from.sort_by_key(|&source| source.abs_diff(*target));
                        let mut feasible = |&source: &usize| {
                            let (start, end) = (source.min(*target), source.max(*target));
                            self.feasible(start, end, scratch)
                        };
                        from.iter().any(&mut feasible).then_some(*target)
                    },
                )
                .flatten()
                .collect();
            for &frame in &level {
                counts[frame] = keys;
            }
            if let Some(progress) = &self.problem.progress {
                progress.inc(level.len() as u64);
            }
        }
        counts
    }

    /// Among the paths of the fewest keys, the one of least summed squared
    /// error (of equal ones, at each frame the one from the earliest key):
    /// the shortest path's recurrence, over the frames on some shortest path
    /// only (`on_path`, with `counts` the keys from frame 0). The best path
    /// to such a frame comes from frames one key nearer frame 0, and each of
    /// those with a feasible segment to it is on a shortest path too; so
    /// these frames' best paths are the ones over every segment, and the
    /// last frame's is the answer.
    fn least_squared_path(&self, counts: &[usize], on_path: &[bool]) -> Vec<usize> {
        let frames = self.problem.frame_count();
        let fewest = counts[frames - 1];
        let mut levels = vec![Vec::new(); fewest + 1];
        for frame in (0..frames).filter(|&frame| on_path[frame]) {
            levels[counts[frame]].push(frame);
        }
        let mut best = vec![f64::INFINITY; frames];
        let mut previous = vec![0usize; frames];
        best[0] = 0.0;
        for (keys, level) in levels.iter().enumerate().skip(2) {
            let segments =
                self.segments_into(level, |start| on_path[start] && counts[start] == keys - 1);
            let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
            for &(end, start) in &segments {
                match groups.last_mut() {
                    Some((last, group)) if *last == end => group.push(start),
                    _ => groups.push((end, vec![start])),
                }
            }
            let winners: Vec<Option<(usize, f64)>> = groups
                .par_iter()
                .map_init(
                    || self.problem.scratch(),
                    |scratch, (end, starts)| {
                        let candidates = self.outcomes_into(*end, starts, &best, scratch);
                        self.winner(*end, &candidates, &best, scratch)
                    },
                )
                .collect();
            for (&(end, _), winner) in groups.iter().zip(winners) {
                if let Some((start, total)) = winner {
                    best[end] = total;
                    previous[end] = start;
                }
            }
            if let Some(progress) = &self.problem.progress {
                progress.inc(level.len() as u64);
            }
        }
        path_to(&previous, frames - 1)
    }
}

impl Search<'_> {
    /// The candidate segments (end, start) into the frames `ends` from the
    /// starts `from` allows, by end and then start.
    fn segments_into(&self, ends: &[usize], from: impl Fn(usize) -> bool) -> Vec<(usize, usize)> {
        let mut segments = Vec::new();
        for &end in ends {
            let mut starts = self.candidates.neighbours(end, Direction::ToLast);
            starts.retain(|&start| from(start));
            starts.sort_unstable();
            segments.extend(starts.into_iter().map(|start| (end, start)));
        }
        segments
    }

    /// Whether segment (`start`, `end`) keeps every joint within the bound:
    /// by the fast kernel where it tells clearly, else by the reference.
    fn feasible(&self, start: usize, end: usize, scratch: &mut Scratch) -> bool {
        let outcome = self.outcome_under(start, end, f64::INFINITY, scratch);
        !matches!(outcome, Outcome::Out)
    }

    /// What is known of each segment into `end` from `starts` (increasing),
    /// in the order of `starts`: the fast kernel's estimate where it tells
    /// clearly, else the reference's. They are judged in the order of their
    /// first key's total, each against the least total so far could be
    /// (the upper end of its range): one surely over that is
    /// [`Outcome::Out`], as it can neither win nor tie.
    fn outcomes_into(
        &self,
        end: usize,
        starts: &[usize],
        best: &[f64],
        scratch: &mut Scratch,
    ) -> Vec<(usize, Outcome)> {
        let mut order: Vec<usize> = (0..starts.len()).collect();
        order.sort_by(|&a, &b| best[starts[a]].total_cmp(&best[starts[b]]).then(a.cmp(&b)));
        let mut outcomes = vec![Outcome::Out; starts.len()];
        let mut least = f64::INFINITY;
        for index in order {
            let start = starts[index];
            // What it may add and still tie the least, with room for rounding.
            let limit = least - best[start] + 1e-12 * (1.0 + least.abs());
            let outcome = self.outcome_under(start, end, limit, scratch);
            if let Some((_, high)) = outcome.total_range(best[start]) {
                least = least.min(high);
            }
            outcomes[index] = outcome;
        }
        starts.iter().copied().zip(outcomes).collect()
    }

    /// What is known of segment (`start`, `end`)'s error, or
    /// [`Outcome::Out`] once its frames surely sum to more than `limit`.
    fn outcome_under(
        &self,
        start: usize,
        end: usize,
        limit: f64,
        scratch: &mut Scratch,
    ) -> Outcome {
        if end - start < 2 {
            return Outcome::Exact(0.0);
        }
        let bound = self.limits.worst;
        match self
            .problem
            .fast_check_under(start, end, bound, limit, scratch)
        {
            Some(FastCheck::Over | FastCheck::OverLimit) => Outcome::Out,
            Some(FastCheck::Within { squared, margin }) => Outcome::Estimate { squared, margin },
            Some(FastCheck::Near) | None => {
                let limits = Limits {
                    worst: bound,
                    squared: limit,
                };
                match frames_within(self.problem, start, end, limits, scratch) {
                    Some(error) => Outcome::Exact(error.squared),
                    None => Outcome::Out,
                }
            }
        }
    }

    /// The start of the least total into `end` (`best` at the start plus
    /// the segment's summed squared error) among `candidates` (increasing
    /// starts), the earliest of equal ones: what the recurrence over every
    /// segment picks, with the reference's sums. A candidate whose estimate
    /// is surely above another's total is passed over; the others are
    /// evaluated by the reference. `None` if none is feasible.
    fn winner(
        &self,
        end: usize,
        candidates: &[(usize, Outcome)],
        best: &[f64],
        scratch: &mut Scratch,
    ) -> Option<(usize, f64)> {
        let ranges: Vec<Option<(f64, f64)>> = candidates
            .iter()
            .map(|&(start, outcome)| outcome.total_range(best[start]))
            .collect();
        let ceiling = ranges
            .iter()
            .flatten()
            .map(|range| range.1)
            .fold(f64::INFINITY, f64::min);
        // Passing over relies on the margins; should they ever fail, every
        // candidate is evaluated.
        for ceiling in [ceiling, f64::INFINITY] {
            let mut winner: Option<(usize, f64)> = None;
            for (&(start, outcome), range) in candidates.iter().zip(&ranges) {
                if !range.is_some_and(|(low, _)| low <= ceiling) {
                    continue;
                }
                let squared = match outcome {
                    Outcome::Exact(squared) => Some(squared),
                    _ => frames_within(self.problem, start, end, self.limits, scratch)
                        .map(|error| error.squared),
                };
                let Some(total) = squared.map(|squared| best[start] + squared) else {
                    continue;
                };
                if winner.is_none_or(|(_, least)| total < least) {
                    winner = Some((start, total));
                }
            }
            if winner.is_some() {
                return winner;
            }
        }
        None
    }
}

/// What is known of a segment's summed squared error.
#[derive(Clone, Copy, Debug)]
enum Outcome {
    /// Some frame breaks the limits.
    Out,
    /// The reference's sum.
    Exact(f64),
    /// Within the limits; the fast kernel's sum, within `margin` of the
    /// reference's.
    Estimate { squared: f64, margin: f64 },
}

impl Outcome {
    /// The range the total `before + squared` lies in, as the reference
    /// adds it; `None` when out.
    fn total_range(self, before: f64) -> Option<(f64, f64)> {
        match self {
            Outcome::Out => None,
            Outcome::Exact(squared) => Some((before + squared, before + squared)),
            Outcome::Estimate { squared, margin } => {
                let total = before + squared;
                let margin = margin + 1e-12 * total.abs();
                Some((total - margin, total + margin))
            }
        }
    }
}

/// The keys on the path ending at `last`, from `previous` links.
fn path_to(previous: &[usize], last: usize) -> Vec<usize> {
    let mut keys = vec![last];
    while *keys.last().expect("not empty") != 0 {
        let here = *keys.last().expect("not empty");
        keys.push(previous[here]);
    }
    keys.reverse();
    keys
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::evaluate::tests::{EXACT, dance};

    /// The screen's verdicts, on segments of the dance of 2 to 120 frames
    /// against limits from loose to tight, hold for the reference's sums:
    /// a segment said over the worst has a joint over it, one said over
    /// the limit sums to at least its floor and over the limit, one left
    /// open to at most its upper bound. And it
    /// rules out some of each kind, so that it does work.
    #[test]
    fn the_screens_verdicts_hold_for_the_reference() {
        let (skeleton, motion) = dance();
        for scheme in EXACT {
            let problem = Problem::new(&skeleton, &motion, scheme);
            let mut scratch = problem.scratch();
            let (mut over_worst, mut over_squared, mut open) = (0, 0, 0);
            for start in (0..960).step_by(37) {
                for span in [2, 3, 7, 16, 33, 64, 120] {
                    let end = start + span;
                    let frames: Vec<usize> = (start + 1..end).collect();
                    let reference = problem.pair_errors(start, end, &frames);
                    let squared: f64 = reference.iter().map(|error| error.squared).sum();
                    let max = reference.iter().map(|error| error.max).fold(0.0, f64::max);
                    for (worst, limit) in [(50.0, 1e5), (20.0, 3e3), (8.0, 300.0), (4.0, 30.0)] {
                        let limits = Limits {
                            worst,
                            squared: limit,
                        };
                        let case =
                            format!("{scheme} ({start}, {end}) within {worst} cm, {limit} cm²");
                        match screen(&problem, (start, end), limits, &mut scratch) {
                            Some(Screen::OverWorst) => {
                                assert!(max > worst, "{case}: max {max}");
                                over_worst += 1;
                            }
                            Some(Screen::OverSquared { floor }) => {
                                assert!(
                                    floor <= squared && squared > limit,
                                    "{case}: {floor}, {squared}"
                                );
                                over_squared += 1;
                            }
                            Some(Screen::Open { upper }) => {
                                assert!(squared <= upper, "{case}: {squared}, at most {upper}");
                                open += 1;
                            }
                            None => panic!("{case}: no fast kernel"),
                        }
                    }
                }
            }
            assert!(
                over_worst > 50 && over_squared > 50 && open > 50,
                "{scheme}: {over_worst} {over_squared} {open}"
            );
        }
    }
}
