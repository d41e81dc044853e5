//! Adaptive keyframes: choosing which frames to keep from the error they
//! leave (docs/MOCAP.md, "Adaptive keyframes"). The error is the joint-position
//! error the report measures — every joint of every frame against the input,
//! by forward kinematics, in centimetres — for the scheme that will
//! interpolate. A budget of keys always keeps the first and the last frame,
//! so nothing is copied.
//!
//! The search, for either budget:
//! 1. *Insertion*: from the two end frames, insert a key at the frame whose
//!    worst joint is furthest off, until the budget is met (K keys, or every
//!    joint within the bound). For K keys, K evenly spread keys replace the
//!    greedy ones if they leave less error, so the result is never worse
//!    than evenly spread keys.
//! 2. *Moves* (K keys): move each key to where it lowers the summed squared
//!    error most among nearby frames between its neighbours (offsets ±1, ±2,
//!    then ±4, ±8, … while the far end keeps winning), never raising the
//!    worst joint; passes repeat, over the keys near one that moved, until a
//!    pass gains less than 3%.
//! 3. *Removal* (error bound): drop, in frame order, every key whose removal
//!    keeps all joints within the bound, pass after pass until none can go.
//!    (Moves before removal were tried: they took up to four times as long
//!    and saved at most 3% of the keys.)
//!
//! A change only re-evaluates the segments within the scheme's reach of the
//! key (see [`Scheme::reach`]); per-frame errors are cached, and candidate
//! changes are evaluated in parallel.

mod evaluate;
mod exact;
mod key_price;
mod least_squares;
mod progress;
mod shared;
mod study;

use rayon::prelude::*;

pub use evaluate::{FAST_MARGIN_CM, FastCheck, FrameError, Problem};
pub use exact::{RootBound, is_exact};
pub use least_squares::WORK_LIMIT;
pub use progress::stage_bar;
pub use shared::forget_shared_searches;
pub use study::{
    BoundKeys, Error, KeyCountResult, StudyResult, StudyWatch, keyframe_study,
    keyframe_study_with_progress, n_for_key_count,
};

use crate::interpolation::{KeyframeError, Keyframes, Scheme};
use crate::motion::Motion;
use crate::skeleton::Skeleton;

/// How many keys to keep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// Exactly this many keys (first and last frame included).
    Keys(usize),
    /// The fewest keys that keep every joint of every frame within this many
    /// centimetres of the input.
    MaxErrorCm(f64),
}

/// What is known of a selection's keys.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Proof {
    /// No keys do better (see docs/exact-keys.md): the fewest within the bound, or
    /// for K keys the least summed squared error among the placements whose
    /// worst joint is no worse than the local search's.
    Optimal,
    /// Found by local search: no proof that nothing does better.
    #[default]
    Heuristic,
}

impl Proof {
    /// The word reports use: "optimal" or "heuristic".
    pub fn word(self) -> &'static str {
        match self {
            Proof::Optimal => "optimal",
            Proof::Heuristic => "heuristic",
        }
    }
}

/// The chosen keys and the error they leave (over all frames).
#[derive(Clone, Debug)]
pub struct Selection {
    pub keys: Keyframes,
    /// Whether the keys are proven optimal.
    pub proof: Proof,
    /// RMS joint-position error over every joint of every frame, cm.
    pub rms_cm: f64,
    /// The largest joint-position error of any joint in any frame, cm.
    pub max_cm: f64,
}

impl Selection {
    /// What is proven of the keys, in a sentence's words, e.g. "optimal: no
    /// fewer keys keep every joint within 2 cm".
    pub fn claim(&self, budget: Budget) -> String {
        match (self.proof, budget) {
            (Proof::Optimal, Budget::MaxErrorCm(bound)) => {
                format!("optimal: no fewer keys keep every joint within {bound} cm")
            }
            (Proof::Optimal, Budget::Keys(count)) => format!(
                "optimal: no {count} keys leave less summed squared error without a worse joint than the local search's"
            ),
            (Proof::Heuristic, _) => "heuristic: local search, not proven optimal".to_string(),
        }
    }
}

/// A budget that cannot be met or makes no sense.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SelectionError {
    #[error("a motion needs at least 2 frames for adaptive keys, this one has {0}")]
    TooShort(usize),
    #[error("--keys must be at least 2 (the first and the last frame), found {0}")]
    TooFewKeys(usize),
    #[error("--keys {keys} is more than the motion's {frames} frames")]
    TooManyKeys { keys: usize, frames: usize },
    #[error("the error bound must be a positive number of centimetres, found {0}")]
    BadBound(f64),
    #[error(transparent)]
    Keyframes(#[from] KeyframeError),
    /// A study's caller no longer wanted its result ([`StudyWatch::stop`]).
    #[error("stopped: another stage failed")]
    Stopped,
}

/// Passes of moves at most.
const MAX_PASSES: usize = 6;
/// Moves stop when a pass lowers the summed squared error by less than this
/// fraction.
const SETTLED: f64 = 0.03;

/// Chooses keys for `scheme` on `motion` within `budget`.
pub fn select_keys(
    skeleton: &Skeleton,
    motion: &Motion,
    scheme: Scheme,
    budget: Budget,
) -> Result<Selection, SelectionError> {
    Problem::new(skeleton, motion, scheme).select(budget)
}

/// [`select_keys`], counting the exact search's first keys on `progress`
/// (its length is set to the frames searched; see [`stage_bar`]).
pub fn select_keys_with_progress(
    skeleton: &Skeleton,
    motion: &Motion,
    scheme: Scheme,
    budget: Budget,
    progress: &indicatif::ProgressBar,
) -> Result<Selection, SelectionError> {
    let mut problem = Problem::new(skeleton, motion, scheme);
    problem.progress = Some(progress.clone());
    problem.select(budget)
}

/// A budget that the motion's frame count allows.
fn check_budget(frames: usize, budget: Budget) -> Result<(), SelectionError> {
    if frames < 2 {
        return Err(SelectionError::TooShort(frames));
    }
    match budget {
        Budget::Keys(count) if count < 2 => return Err(SelectionError::TooFewKeys(count)),
        Budget::Keys(count) if count > frames => {
            return Err(SelectionError::TooManyKeys {
                keys: count,
                frames,
            });
        }
        Budget::MaxErrorCm(bound) if !(bound.is_finite() && bound > 0.0) => {
            return Err(SelectionError::BadBound(bound));
        }
        _ => {}
    }
    Ok(())
}

impl Problem<'_> {
    /// Chooses keys within `budget`, as [`select_keys`] does: exactly where
    /// [`is_exact`] holds; for other schemes, the local search from both
    /// today's start and the exact keys of their linear counterpart, the
    /// better of the two. Each selection runs once per process for the same
    /// input, scheme, budget and work limit ([`shared`]); a later one takes
    /// its keys.
    pub fn select(&self, budget: Budget) -> Result<Selection, SelectionError> {
        check_budget(self.frame_count(), budget)?;
        if is_exact(self.scheme) {
            return self.exact(budget);
        }
        let key = self.search_key(budget);
        let mut made_now = None;
        let (keys, proof) = shared::shared::<SelectionError>(key, || {
            let chosen = self.select_by_local_searches(budget)?;
            let found = (chosen.keys.frames().to_vec(), chosen.proof);
            made_now = Some(chosen);
            Ok(found)
        })?;
        match made_now {
            Some(chosen) => Ok(chosen),
            None => Schedule::new(self, keys).selection(proof),
        }
    }

    /// What a selection of this problem for `budget` is shared by.
    fn search_key(&self, budget: Budget) -> shared::SearchKey {
        let input = self.input_fingerprint();
        shared::SearchKey::new(input, self.scheme, budget, self.work_limit)
    }

    /// [`Problem::select`] for a scheme that is not exact: the local
    /// searches, from the end frames and from the seeds.
    fn select_by_local_searches(&self, budget: Budget) -> Result<Selection, SelectionError> {
        let Some(linear) = self.exact_counterpart() else {
            return self.local_search(budget, None).selection(Proof::Heuristic);
        };
        let mut linear_problem = Problem::new(self.skeleton, self.motion, linear);
        linear_problem.progress = self.progress.clone();
        linear_problem.work_limit = self.work_limit;
        let seeds = seed_budgets(budget)
            .into_iter()
            .map(|seed| Ok(linear_problem.select(seed)?.keys.frames().to_vec()))
            .collect::<Result<Vec<_>, SelectionError>>()?;
        self.select_from_seeds(budget, seeds)
    }

    /// The exact scheme whose keys a smooth scheme's search starts from
    /// (its linear counterpart), if there is one.
    pub fn exact_counterpart(&self) -> Option<Scheme> {
        self.scheme.linear_counterpart().filter(|&s| is_exact(s))
    }

    /// [`Problem::select`] for a scheme that is not exact, given the exact
    /// keys of its [`Problem::exact_counterpart`] for each of
    /// [`seed_budgets`]: the best of the local search from the two end
    /// frames and from each seed.
    fn select_from_seeds(
        &self,
        budget: Budget,
        seeds: Vec<Vec<usize>>,
    ) -> Result<Selection, SelectionError> {
        check_budget(self.frame_count(), budget)?;
        let local = self.local_search(budget, None);
        let seeded: Vec<Schedule<'_>> = seeds
            .into_par_iter()
            .map(|seed| self.local_search(budget, Some(seed)))
            .collect();
        let chosen = seeded.into_iter().fold(local, |chosen, candidate| {
            match candidate.better_than(&chosen, budget) {
                true => candidate,
                false => chosen,
            }
        });
        chosen.selection(Proof::Heuristic)
    }

    /// The local search alone, from the two end frames (no exact selection,
    /// no seed): what the exact selection is held against.
    pub fn select_by_local_search(&self, budget: Budget) -> Result<Selection, SelectionError> {
        check_budget(self.frame_count(), budget)?;
        self.local_search(budget, None).selection(Proof::Heuristic)
    }

    /// Today's local search (MOCAP.md, "Adaptive keyframes"), from the two
    /// end frames or from `seed`.
    fn local_search(&self, budget: Budget, seed: Option<Vec<usize>>) -> Schedule<'_> {
        let frames = self.frame_count();
        let seeded = seed.is_some();
        let mut schedule = Schedule::new(self, seed.unwrap_or_else(|| vec![0, frames - 1]));
        match budget {
            Budget::Keys(count) => {
                schedule.insert_until(|schedule| schedule.keys.len() >= count);
                // Moves only ever lower the error: starting from the better of
                // the greedy keys and evenly spread ones, the result is never
                // worse than evenly spread keys.
                let even = Schedule::new(self, evenly_spread(frames, count).frames().to_vec());
                if !seeded && even.score().0 < schedule.score().0 {
                    schedule = even;
                }
                schedule.settle();
            }
            Budget::MaxErrorCm(bound) => {
                schedule.insert_until(|schedule| schedule.worst().1 <= bound);
                while schedule.remove_pass(bound) {}
            }
        }
        schedule
    }

    /// The exact selection (see [`exact`], [`key_price`] and
    /// [`least_squares`]), searched
    /// once per process for the same input, scheme and budget ([`shared`]).
    fn exact(&self, budget: Budget) -> Result<Selection, SelectionError> {
        let key = self.search_key(budget);
        let (keys, proof) = shared::shared::<SelectionError>(key, || Ok(self.exact_keys(budget)))?;
        Schedule::new(self, keys).selection(proof)
    }

    /// The exact search itself; for K keys the local search's worst joint
    /// and summed squared error bound it, the search by a price on each key
    /// ([`key_price`]) is tried first and the recurrence over (frame, keys
    /// used) ([`least_squares`]) where no price gives K keys (past the work
    /// limit, the local search's keys stand).
    fn exact_keys(&self, budget: Budget) -> (Vec<usize>, Proof) {
        match budget {
            Budget::MaxErrorCm(bound) => (exact::fewest_keys(self, bound), Proof::Optimal),
            Budget::Keys(count) => {
                let local = self.local_search(budget, None);
                if !least_squares::within_work_limit(self.frame_count(), count, self.work_limit) {
                    return (local.keys, Proof::Heuristic);
                }
                let (squared, worst) = local.score();
                let worst = worst.max(0.0);
                let keys = key_price::least_squared_error(self, count, worst, squared)
                    .or_else(|| least_squares::least_squared_error(self, count, worst, squared));
                match keys {
                    Some(keys) => (keys, Proof::Optimal),
                    // Unreachable in exact arithmetic (the local search's keys
                    // are one such placement); keep them rather than fail.
                    None => (local.keys, Proof::Heuristic),
                }
            }
        }
    }

    /// The error `keys` leave, as [`schedule_error`] reports it.
    pub fn error_of(&self, keys: &Keyframes) -> Result<Selection, SelectionError> {
        Schedule::new(self, keys.frames().to_vec()).selection(Proof::Heuristic)
    }
}

/// How much looser than a smooth scheme's bound the bounds are at which its
/// exact counterpart's keys seed its search. A smooth scheme is more
/// accurate than its linear counterpart on the same keys, so the linear
/// optimum for a looser bound, with keys inserted until the smooth scheme
/// keeps the bound and then removed where they can go, often needs fewer
/// keys (docs/exact-keys.md, "The smooth schemes").
pub const SEED_LOOSENINGS: [f64; 2] = [1.0, 1.6];

/// The budgets of the exact counterpart whose keys seed a smooth scheme's
/// search for `budget`.
pub fn seed_budgets(budget: Budget) -> Vec<Budget> {
    match budget {
        Budget::Keys(_) => vec![budget],
        Budget::MaxErrorCm(bound) => SEED_LOOSENINGS
            .iter()
            .map(|loosening| Budget::MaxErrorCm(bound * loosening))
            .collect(),
    }
}

/// `count` keys spread as evenly as whole frames allow over `frame_count`
/// frames, the first and the last frame included (`count` ≥ 2 and at most
/// `frame_count`).
pub fn evenly_spread(frame_count: usize, count: usize) -> Keyframes {
    let last = frame_count - 1;
    let steps = count - 1;
    let frames = (0..count).map(|n| (n * last + steps / 2) / steps).collect();
    Keyframes::explicit(frame_count, frames).expect("a step of at least one frame")
}

/// The joint-position error `keys` leave for `scheme` on `motion`, over all
/// frames (frames outside the keys are copied, so exact), as a
/// [`Selection`] would report it.
pub fn schedule_error(
    skeleton: &Skeleton,
    motion: &Motion,
    scheme: Scheme,
    keys: &Keyframes,
) -> Result<Selection, SelectionError> {
    Problem::new(skeleton, motion, scheme).error_of(keys)
}

/// A schedule under search: its keys and every frame's error.
struct Schedule<'p> {
    problem: &'p Problem<'p>,
    keys: Vec<usize>,
    /// Per frame; keys have no error.
    errors: Vec<FrameError>,
}

/// The errors a changed schedule gives over a range of frames.
struct Change {
    keys: Vec<usize>,
    /// First frame of `errors`.
    first_frame: usize,
    errors: Vec<FrameError>,
}

impl<'p> Schedule<'p> {
    fn new(problem: &'p Problem<'p>, keys: Vec<usize>) -> Schedule<'p> {
        let mut schedule = Schedule {
            problem,
            keys,
            errors: vec![FrameError::default(); problem.frame_count()],
        };
        if schedule.keys.len() >= 2 {
            let all = schedule.evaluate(&schedule.keys.clone(), 0..schedule.keys.len() - 1);
            schedule.apply(all);
        }
        schedule
    }

    /// The errors of segments `segments` under `keys`, as a change.
    fn evaluate(&self, keys: &[usize], segments: std::ops::Range<usize>) -> Change {
        let first_frame = keys[segments.start];
        let pieces: Vec<Vec<FrameError>> = segments
            .clone()
            .into_par_iter()
            .map(|segment| {
                let mut piece = vec![FrameError::default()];
                piece.extend(self.problem.segment_errors(keys, segment));
                piece
            })
            .collect();
        let mut errors: Vec<FrameError> = pieces.into_iter().flatten().collect();
        errors.push(FrameError::default()); // the last key of the range
        Change {
            keys: keys.to_vec(),
            first_frame,
            errors,
        }
    }

    /// The schedule with `keys` instead, re-evaluating the segments within
    /// reach of the keys `changed_from..changed_to` (indices in `keys`).
    fn propose(&self, keys: Vec<usize>, changed: std::ops::Range<usize>) -> Change {
        let reach = self.problem.scheme.reach();
        let first_segment = changed.start.saturating_sub(reach + 1);
        let last_segment = (changed.end + reach).min(keys.len() - 1);
        self.evaluate(&keys, first_segment..last_segment)
    }

    fn apply(&mut self, change: Change) {
        let end = change.first_frame + change.errors.len();
        self.errors[change.first_frame..end].copy_from_slice(&change.errors);
        self.keys = change.keys;
    }

    /// Summed squared error and worst joint if `change` were applied.
    fn score_with(&self, change: &Change) -> (f64, f64) {
        let range = change.first_frame..change.first_frame + change.errors.len();
        let outside = self.errors[..range.start]
            .iter()
            .chain(&self.errors[range.end..]);
        let (mut squared, mut worst) = (0.0, 0.0f64);
        for error in outside.chain(&change.errors) {
            squared += error.squared;
            worst = worst.max(error.max);
        }
        (squared, worst)
    }

    fn score(&self) -> (f64, f64) {
        self.errors
            .iter()
            .fold((0.0, 0.0f64), |(squared, worst), error| {
                (squared + error.squared, worst.max(error.max))
            })
    }

    /// The frame with the worst joint, and that joint's error.
    fn worst(&self) -> (usize, f64) {
        self.errors
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |best, (frame, error)| {
                if error.max > best.1 {
                    (frame, error.max)
                } else {
                    best
                }
            })
    }

    /// Inserts keys at the worst frame until `done` says the budget is met.
    fn insert_until(&mut self, done: impl Fn(&Schedule<'_>) -> bool) {
        while !done(self) {
            let Some(frame) = self.next_key() else {
                break; // every frame is a key
            };
            let at = self.keys.partition_point(|&key| key < frame);
            let mut keys = self.keys.clone();
            keys.insert(at, frame);
            let change = self.propose(keys, at..at + 1);
            self.apply(change);
        }
    }

    /// Where the next key goes: the frame with the worst joint, or where
    /// every frame is exact, the middle of the widest gap between keys.
    fn next_key(&self) -> Option<usize> {
        let (frame, error) = self.worst();
        if error > 0.0 {
            return Some(frame);
        }
        let widest = self.keys.windows(2).max_by_key(|pair| pair[1] - pair[0])?;
        (widest[1] - widest[0] >= 2).then(|| (widest[0] + widest[1]) / 2)
    }

    /// Passes of moves until a pass gains less than [`SETTLED`] of the
    /// summed squared error; after the first pass only keys within reach of
    /// a key that moved are tried again.
    fn settle(&mut self) {
        let mut dirty = vec![true; self.keys.len()];
        for _ in 0..MAX_PASSES {
            let before = self.score().0;
            let moved = self.move_pass(&dirty);
            if moved.is_empty() || before - self.score().0 < SETTLED * before {
                break;
            }
            let reach = self.problem.scheme.reach() + 1;
            dirty = vec![false; self.keys.len()];
            for index in moved {
                let around = index.saturating_sub(reach)..(index + reach + 1).min(dirty.len());
                dirty[around].fill(true);
            }
        }
    }

    /// One pass of moves over the interior keys marked in `dirty`; the
    /// indices of the keys that moved.
    fn move_pass(&mut self, dirty: &[bool]) -> Vec<usize> {
        let mut moved = Vec::new();
        for index in (1..self.keys.len() - 1).filter(|&index| dirty[index]) {
            if let Some(change) = self.best_move(index) {
                self.apply(change);
                moved.push(index);
            }
        }
        moved
    }

    /// The best move of key `index` that lowers the summed squared error
    /// without raising the worst joint, if any: offsets ±1 and ±2 first, then
    /// on along the ladder (±4, ±8, …) for as long as its far end is the best.
    /// Candidates are ranked by the two segments beside the key (the outer
    /// segments within the scheme's reach change far less); the winner is
    /// then evaluated on every segment it changes, and taken only if that
    /// exact score still qualifies.
    fn best_move(&self, index: usize) -> Option<Change> {
        let (previous, key, next) = (self.keys[index - 1], self.keys[index], self.keys[index + 1]);
        let (squared, worst) = self.score();
        let allowed =
            |&(new_squared, new_worst): &(f64, f64)| new_squared < squared && new_worst <= worst;
        let target = |offset: isize| {
            let frame = key.checked_add_signed(offset)?;
            (frame > previous && frame < next).then_some(frame)
        };
        let mut best: Option<(Change, (f64, f64))> = None;
        let mut rungs: Vec<isize> = vec![-2, -1, 1, 2];
        loop {
            let tried: Vec<(Change, (f64, f64), isize)> = rungs
                .par_iter()
                .filter_map(|&offset| {
                    let mut keys = self.keys.clone();
                    keys[index] = target(offset)?;
                    let beside = self.evaluate(&keys, index - 1..index + 1);
                    let score = self.score_with(&beside);
                    Some((beside, score, offset))
                })
                .collect();
            let improved = tried
                .into_iter()
                .filter(|(_, score, _)| allowed(score))
                .filter(|(_, score, _)| best.as_ref().is_none_or(|b| score.0 < b.1.0))
                .min_by(|x, y| x.1.0.total_cmp(&y.1.0));
            let Some((beside, score, offset)) = improved else {
                break;
            };
            best = Some((beside, score));
            // Only the ladder's far end leads further: double it twice more.
            if offset.unsigned_abs() < rungs.iter().map(|rung| rung.unsigned_abs()).max()? {
                break;
            }
            rungs = vec![offset * 2, offset * 4];
        }
        let (beside, _) = best?;
        if self.problem.scheme.reach() == 0 {
            return Some(beside); // the two segments beside are all it changes
        }
        let change = self.propose(beside.keys, index..index + 1);
        allowed(&self.score_with(&change)).then_some(change)
    }

    /// Drops, in frame order, every key whose removal keeps every joint
    /// within `bound`; whether any key was dropped.
    fn remove_pass(&mut self, bound: f64) -> bool {
        let mut removed = false;
        let mut index = 1;
        while index + 1 < self.keys.len() {
            let mut keys = self.keys.clone();
            let frame = keys.remove(index);
            // Most removals leave the dropped key's own frame over the
            // bound (97% of those tried on the martial arts within 2 cm),
            // and that one frame is enough to say so.
            let alone = self.problem.frame_errors(&keys, index - 1, &[frame]);
            if alone.first().is_some_and(|error| error.max > bound) {
                index += 1;
                continue;
            }
            let change = self.propose(keys, index..index);
            let (_, worst) = self.score_with(&change);
            if worst <= bound {
                self.apply(change);
                removed = true;
            } else {
                index += 1;
            }
        }
        removed
    }

    /// Whether these keys do better than `other`'s for `budget`: for K keys
    /// no more summed squared error and no worse joint; within a bound
    /// fewer keys, or as many with less summed squared error.
    fn better_than(&self, other: &Schedule<'_>, budget: Budget) -> bool {
        let ((squared, worst), (other_squared, other_worst)) = (self.score(), other.score());
        match budget {
            Budget::Keys(_) => squared <= other_squared && worst <= other_worst,
            Budget::MaxErrorCm(_) => {
                let (keys, other_keys) = (self.keys.len(), other.keys.len());
                keys < other_keys || (keys == other_keys && squared < other_squared)
            }
        }
    }

    fn selection(self, proof: Proof) -> Result<Selection, SelectionError> {
        let (squared, worst) = self.score();
        let joints = self.problem.frame_count() * self.problem.joints_per_frame();
        Ok(Selection {
            keys: Keyframes::explicit(self.problem.frame_count(), self.keys)?,
            proof,
            rms_cm: (squared / joints as f64).sqrt(),
            max_cm: worst.max(0.0),
        })
    }
}
