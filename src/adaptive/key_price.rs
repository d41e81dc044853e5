//! The K-key search by a price on each key (MOCAP.md, "Exact selection"),
//! tried before the recurrence over (frame, keys used) in
//! [`super::least_squares`].
//!
//! For a price `λ` cm² on each segment, the placement of least summed
//! squared error plus `λ` per segment, over any number of keys, is a
//! recurrence over frames alone: one total per frame instead of one per
//! (frame, keys used). Where that placement has exactly K keys, no K keys
//! do better: any other K-key placement's error plus `λ (K − 1)` is at least
//! its own (Everett's theorem), so it is the K-key optimum. The price is
//! searched until the placement has K keys. Where no price gives K keys
//! (the least error against the key count is not convex there, or ties
//! hide it), the search says so and the caller falls back.
//!
//! Like the recurrence, it holds a segment only where every joint stays
//! within the worst (the local search's) and its summed squared error
//! within the local search's total `U` (no segment of a placement at most
//! `U` sums to more), so the result is the K-key optimum among those whose
//! worst joint is no worse than the local search's.
//!
//! Each pass, at each frame: first every segment already summed in full;
//! then the fast kernel's upper bound on the segment that ends the best
//! path into the frame before, extended by one frame (most often the best
//! here too); then all the others at once, in parallel, the threads sharing
//! the least bound found so far. A segment not yet evaluated is
//! first held against the last middle frame evaluated from its first key
//! (with linear Euler, [`Search::ruled_out_by_middle`]), then screened by
//! the fast kernel ([`super::exact::screen`]), which rules most segments
//! out without the reference; the reference sums only what the screen
//! leaves open, until its running sum (bisection order), or that sum and
//! the floor on the frames not yet summed, puts it over the best total so
//! far. What each segment's evaluation reached is kept from pass to pass
//! and resumed where a later price asks for more, so the passes after the
//! first mostly read sums they already have. A segment left lowers no
//! total, and the bound shared only falls, so the totals are those of the
//! recurrence over every segment whatever the threads' order.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::Problem;
use super::exact::{Limits, Partial, RootBound, Screen, Stop, resume_within, screen};

/// Passes (prices tried) at most before the search gives up.
const MAX_PASSES: usize = 40;

/// The most segments the search keeps (24 bytes each, about 100 MB): a
/// longer motion whose root bound rules out too few of its segments (a root
/// that barely moves) is left to the recurrence over (frame, keys used),
/// which keeps none. The martial arts (3,261 frames) keeps about a million.
const MOST_SEGMENTS: usize = 4_000_000;

/// Relative allowance on a total compared while a segment is being summed:
/// its evaluation stops only when it is surely over.
const ROUNDING: f64 = 1e-12;

/// The prices tried are this close (relative) at most: closer, and no
/// price between gives K keys.
const PRICE_RESOLUTION: f64 = 1e-12;

/// `count` keys with the least summed squared error among those with no
/// joint over `worst` cm, given that such a placement exists with a summed
/// squared error of `squared` cm²; `None` where no price on a key gives
/// exactly `count` keys.
pub fn least_squared_error(
    problem: &Problem<'_>,
    count: usize,
    worst: f64,
    squared: f64,
) -> Option<Vec<usize>> {
    let segments = count.checked_sub(1).filter(|&s| s > 0)?;
    if squared <= 0.0 || problem.frame_count() < 3 {
        return None;
    }
    let limits = Limits {
        worst,
        squared: squared * (1.0 + 1e-9) + 1e-9,
    };
    let mut search = Search::new(problem, limits, MOST_SEGMENTS)?;
    let mut prices = PriceSearch::new(segments, squared);
    for _ in 0..MAX_PASSES {
        let price = prices.next()?;
        let pass = search.pass(price);
        if !pass.total[problem.frame_count() - 1].is_finite() {
            return None;
        }
        let used = pass.segments_to_end();
        if used == segments {
            return Some(pass.keys());
        }
        prices.record(price, used);
    }
    None
}

/// The search for a price that gives the target number of segments: more
/// segments at a lower price.
struct PriceSearch {
    target: usize,
    /// A price that gave more segments than the target, and how many.
    low: Option<(f64, usize)>,
    /// A price that gave fewer.
    high: Option<(f64, usize)>,
    first: f64,
}

impl PriceSearch {
    /// Starts near the marginal value of a key, `2.5 U / segments` (the
    /// prices that gave K keys on the shipped clips were 1.5–3.3 times
    /// `U / segments`).
    fn new(target: usize, squared: f64) -> PriceSearch {
        PriceSearch {
            target,
            low: None,
            high: None,
            first: 2.5 * squared / target as f64,
        }
    }

    fn record(&mut self, price: f64, used: usize) {
        if used > self.target {
            self.low = Some((price, used));
        } else {
            self.high = Some((price, used));
        }
    }

    /// The next price: interpolated in log–log between the two sides, or
    /// stepped out from the one side known; `None` once the sides meet.
    fn next(&self) -> Option<f64> {
        let target = self.target as f64;
        // Segments fall about as price^(−1/5) (error as spacing⁴, summed).
        let step = |price: f64, used: usize| {
            let factor = (used as f64 / target).powi(5).clamp(1.0 / 64.0, 64.0);
            price * factor
        };
        match (self.low, self.high) {
            (None, None) => Some(self.first),
            (Some((price, used)), None) | (None, Some((price, used))) => Some(step(price, used)),
            (Some((low, more)), Some((high, fewer))) => {
                if high - low <= PRICE_RESOLUTION * high {
                    return None;
                }
                let (x0, x1) = (low.ln(), high.ln());
                let (y0, y1) = ((more as f64).ln(), (fewer as f64).ln());
                let x = x0 + (target.ln() - y0) * (x1 - x0) / (y1 - y0);
                // Kept off the ends, so that the bracket always shrinks.
                let margin = 0.05 * (x1 - x0);
                let x = x.clamp(x0 + margin, x1 - margin);
                Some(x.exp().clamp(low, high))
            }
        }
    }
}

/// A segment into a frame, from `start`, and how far its sum has gone.
#[derive(Clone, Copy, Debug)]
struct Entry {
    start: u32,
    /// Frames visited, or [`OUT`]: over the limits for good.
    visited: u32,
    squared: f64,
    /// A lower bound on its whole sum (at least `squared`).
    floor: f64,
}

const OUT: u32 = u32::MAX;

/// What the passes read and keep: the problem, its root bound and limits,
/// and by end frame the segments not ruled out, nearest first.
struct Search<'p> {
    problem: &'p Problem<'p>,
    root: Option<RootBound>,
    limits: Limits,
    into: Vec<Vec<Entry>>,
    /// By first key, the last segment from it evaluated from its middle
    /// frame, with each point's distance there.
    middles: Vec<Option<Middle>>,
    /// Scratch buffers, one for each thread of the pool.
    scratches: Vec<Mutex<super::evaluate::Scratch>>,
}

/// A segment's end and each point's distance at its middle frame, cm: a
/// segment from the same first key whose middle pose is near enough has a
/// joint over the worst too (see [`Search::ruled_out_by_middle`]).
#[derive(Clone, Debug)]
struct Middle {
    end: usize,
    distances: Vec<f64>,
}

/// Rounding allowance when a segment is ruled out by another's middle
/// frame, cm.
const MIDDLE_MARGIN_CM: f64 = 1e-6;

/// One pass's best totals (error plus price) into each frame, with the
/// segments they use and the start of their last segment.
struct Pass {
    total: Vec<f64>,
    used: Vec<u32>,
    previous: Vec<u32>,
}

impl Pass {
    fn segments_to_end(&self) -> usize {
        self.used[self.used.len() - 1] as usize
    }

    /// The keys of the best path to the last frame.
    fn keys(&self) -> Vec<usize> {
        let mut keys = vec![self.total.len() - 1];
        while let Some(&frame) = keys.last().filter(|&&frame| frame > 0) {
            keys.push(self.previous[frame] as usize);
        }
        keys.reverse();
        keys
    }
}

/// The best offer into a frame so far: least total, then fewest segments,
/// then earliest start.
#[derive(Clone, Copy, Debug)]
struct Best {
    total: f64,
    used: u32,
    start: u32,
}

impl Best {
    const NONE: Best = Best {
        total: f64::INFINITY,
        used: u32::MAX,
        start: u32::MAX,
    };

    fn offer(&mut self, offer: Best) {
        let key = |best: &Best| (best.total, best.used, best.start);
        if key(&offer).partial_cmp(&key(self)) == Some(std::cmp::Ordering::Less) {
            *self = offer;
        }
    }
}

impl<'p> Search<'p> {
    /// Every segment into each frame that the root bound does not rule out;
    /// `None` where there are more than `most` (counted before any is kept).
    fn new(problem: &'p Problem<'p>, limits: Limits, most: usize) -> Option<Search<'p>> {
        let root = RootBound::new(problem);
        let frames = problem.frame_count();
        let kept = |start: usize, end: usize| {
            !root.as_ref().is_some_and(|root| {
                root.rules_out_max(start, end, limits.worst)
                    || root.squared_sum(start, end) > limits.squared
            })
        };
        let count: usize = (0..frames)
            .into_par_iter()
            .map(|end| (0..end).filter(|&start| kept(start, end)).count())
            .sum();
        if count > most {
            return None;
        }
        let into = (0..frames)
            .into_par_iter()
            .map(|end| {
                (0..end)
                    .rev()
                    .filter(|&start| kept(start, end))
                    .map(|start| Entry {
                        start: start as u32,
                        visited: 0,
                        squared: 0.0,
                        floor: 0.0,
                    })
                    .collect()
            })
            .collect();
        Some(Search {
            problem,
            root,
            limits,
            into,
            middles: vec![None; frames],
            scratches: (0..rayon::current_num_threads().max(1))
                .map(|_| Mutex::new(problem.scratch()))
                .collect(),
        })
    }

    /// The recurrence over frames at `price` per segment.
    fn pass(&mut self, price: f64) -> Pass {
        let frames = self.problem.frame_count();
        let mut pass = Pass {
            total: vec![f64::INFINITY; frames],
            used: vec![0; frames],
            previous: vec![0; frames],
        };
        pass.total[0] = 0.0;
        let mut middles = Vec::new();
        for end in 1..frames {
            let mut entries = std::mem::take(&mut self.into[end]);
            let best = self.best_into(end, &mut entries, &pass, price, &mut middles);
            self.into[end] = entries;
            for (start, middle) in middles.drain(..) {
                self.middles[start] = Some(middle);
            }
            pass.total[end] = best.total;
            pass.used[end] = best.used;
            pass.previous[end] = best.start;
        }
        pass
    }

    /// The best offer into `end` over `entries` (updated with what their
    /// sums reach); the middle frames evaluated go to `middles`.
    fn best_into(
        &self,
        end: usize,
        entries: &mut [Entry],
        pass: &Pass,
        price: f64,
        middles: &mut Vec<(usize, Middle)>,
    ) -> Best {
        let mut best = Best::NONE;
        for entry in entries.iter() {
            if self.complete(entry, end) && pass.total[entry.start as usize].is_finite() {
                best.offer(offer(entry, pass, price));
            }
        }
        let predicted = pass.previous[end - 1];
        let bound = match entries.binary_search_by(|entry| predicted.cmp(&entry.start)) {
            Ok(index) => self.predicted_bound(end, &mut entries[index], (pass, price)),
            Err(_) => None,
        };
        let round = Round {
            bound: AtomicU64::new(bound.map_or(best.total, |b| b.min(best.total)).to_bits()),
            screened: bound.is_some().then_some(predicted),
        };
        self.sum_within(end, entries, (pass, price), &round, &mut best, middles);
        best
    }

    /// An upper bound on the total into `end` by `entry`, the segment that
    /// extends the best path into the frame before, from the fast kernel
    /// alone (so that the others are held to it from the start, and the
    /// reference sums it beside them without screening it again): `None`
    /// where it is summed already, ruled out (`entry` updated), or there is
    /// no fast kernel.
    fn predicted_bound(
        &self,
        end: usize,
        entry: &mut Entry,
        (pass, price): (&Pass, f64),
    ) -> Option<f64> {
        let from = pass.total[entry.start as usize];
        if entry.visited != 0 || !from.is_finite() {
            return None;
        }
        let room = self.limits.squared;
        match self.with_scratch(|scratch| self.screen(*entry, end, room, scratch)) {
            Ok(upper) => upper.map(|upper| from + upper + price),
            Err(screened) => {
                *entry = screened;
                None
            }
        }
    }

    fn complete(&self, entry: &Entry, end: usize) -> bool {
        entry.visited as usize == end - entry.start as usize - 1
    }

    /// Sums the `entries` that might still beat `bound` (at least the least
    /// total into `end`) in parallel, as far as needed to tell, and offers
    /// those summed in full to `best`. The threads share the bound: a
    /// segment summed in full lowers it to its total, and one the screen
    /// leaves open to the upper bound on its total, so each segment is held
    /// against the least bound known when it starts (it only falls, and a
    /// segment is left only when over it, so the order changes no total).
    fn sum_within(
        &self,
        end: usize,
        entries: &mut [Entry],
        (pass, price): (&Pass, f64),
        round: &Round,
        best: &mut Best,
        middles: &mut Vec<(usize, Middle)>,
    ) {
        let found: Vec<(usize, Middle)> = entries
            .par_iter_mut()
            .filter_map(|entry| self.sum_one(end, entry, (pass, price), round))
            .collect();
        middles.extend(found);
        for entry in entries.iter() {
            if self.complete(entry, end) && pass.total[entry.start as usize].is_finite() {
                best.offer(offer(entry, pass, price));
            }
        }
    }

    /// Sums `entry` if it might still beat the round's bound, and lowers
    /// the bound where it is summed in full. A segment not yet evaluated is first held against
    /// the last middle frame evaluated from its first key. Returns the
    /// middle frame's distances where its evaluation began there.
    fn sum_one(
        &self,
        end: usize,
        entry: &mut Entry,
        (pass, price): (&Pass, f64),
        round: &Round,
    ) -> Option<(usize, Middle)> {
        let bound = &round.bound;
        if entry.visited == OUT || self.complete(entry, end) {
            return None;
        }
        let start = entry.start as usize;
        let current = f64::from_bits(bound.load(Ordering::Relaxed));
        let root = self.root.as_ref();
        let known = entry
            .floor
            .max(root.map_or(0.0, |root| root.squared_sum(start, end)));
        let from = pass.total[start];
        if !from.is_finite() || from + known + price > current {
            return None;
        }
        if entry.visited == 0 && self.ruled_out_by_middle(start, end) {
            entry.visited = OUT;
            return None;
        }
        let slack = ROUNDING * (current.abs() + from.abs() + price);
        let room = (current - from - price + slack).min(self.limits.squared);
        self.with_scratch(|scratch| {
            if entry.visited == 0 && round.screened != Some(entry.start) {
                match self.screen(*entry, end, room, scratch) {
                    Err(screened) => *entry = screened,
                    Ok(upper) => {
                        if let Some(upper) = upper {
                            // Its total is at most this: the others may be held to it now.
                            let total = from + upper + price;
                            bound.fetch_min(total.to_bits(), Ordering::Relaxed);
                        }
                        *entry = self.resume(*entry, end, room, scratch);
                    }
                }
            } else {
                *entry = self.resume(*entry, end, room, scratch);
            }
            if self.complete(entry, end) {
                let total = offer(entry, pass, price).total;
                bound.fetch_min(total.to_bits(), Ordering::Relaxed);
            }
            let distances = (!scratch.middle.is_empty()).then(|| scratch.middle.clone());
            distances.map(|distances| (start, Middle { end, distances }))
        })
    }

    /// Runs `work` with this thread's scratch buffers.
    fn with_scratch<T>(&self, work: impl FnOnce(&mut super::evaluate::Scratch) -> T) -> T {
        let index = rayon::current_thread_index().unwrap_or(0) % self.scratches.len();
        let mut scratch = self.scratches[index]
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        work(&mut scratch)
    }

    /// Whether segment (`start`, `end`) surely has a joint over the worst at
    /// its middle frame: some point of the last middle frame evaluated from
    /// `start` is further over the worst than the two middle poses can be
    /// apart there ([`Problem::middles_apart`]).
    fn ruled_out_by_middle(&self, start: usize, end: usize) -> bool {
        let Some(middle) = &self.middles[start] else {
            return false;
        };
        if middle.end == end || end - start < 2 {
            return false;
        }
        let Some(apart) = self.problem.middles_apart(start, middle.end, end) else {
            return false;
        };
        let worst = self.limits.worst + MIDDLE_MARGIN_CM;
        (middle.distances.iter().zip(&apart)).any(|(distance, apart)| distance - apart > worst)
    }

    /// The fast kernel's screen of `entry` (not yet evaluated) against
    /// `room`: `Err` with the entry updated where it rules the segment out,
    /// else an upper bound on its summed squared error where there is one.
    fn screen(
        &self,
        entry: Entry,
        end: usize,
        room: f64,
        scratch: &mut super::evaluate::Scratch,
    ) -> Result<Option<f64>, Entry> {
        let limits = Limits {
            worst: self.limits.worst,
            squared: room,
        };
        match screen(self.problem, (entry.start as usize, end), limits, scratch) {
            Some(Screen::OverWorst) => Err(Entry {
                visited: OUT,
                ..entry
            }),
            Some(Screen::OverSquared { floor }) => {
                let floor = floor.max(entry.floor);
                let visited = if floor > self.limits.squared { OUT } else { 0 };
                Err(Entry {
                    visited,
                    floor,
                    ..entry
                })
            }
            Some(Screen::Open { upper }) => Ok(Some(upper)),
            None => Ok(None),
        }
    }

    /// `entry`'s sum resumed until it is complete or over `room`.
    fn resume(
        &self,
        entry: Entry,
        end: usize,
        room: f64,
        scratch: &mut super::evaluate::Scratch,
    ) -> Entry {
        let start = entry.start as usize;
        let limits = Limits {
            worst: self.limits.worst,
            squared: room,
        };
        let mut done = Partial {
            visited: entry.visited as usize,
            error: super::FrameError {
                squared: entry.squared,
                max: 0.0,
            },
            floor: entry.floor,
        };
        let stop = resume_within(self.problem, (start, end), &mut done, limits, scratch);
        let out = stop == Stop::OverWorst || done.floor > self.limits.squared;
        Entry {
            start: entry.start,
            visited: if out { OUT } else { done.visited as u32 },
            squared: done.error.squared,
            floor: done.floor,
        }
    }
}

/// What the segments into one frame share while they are summed.
struct Round {
    /// The least bound on the total into the frame so far: the bits of a
    /// total, which is never negative, so they order as the totals do.
    bound: AtomicU64,
    /// The first key of the segment the fast kernel has screened open
    /// already (the predicted one): the reference sums it next.
    screened: Option<u32>,
}

/// The offer of a summed segment into its end frame.
fn offer(entry: &Entry, pass: &Pass, price: f64) -> Best {
    let start = entry.start as usize;
    Best {
        total: pass.total[start] + entry.squared + price,
        used: pass.used[start] + 1,
        start: entry.start,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::evaluate::tests::{EXACT, dance_window};
    use crate::adaptive::{Budget, least_squares};

    /// Windows of the dance, both exact schemes, several key counts: where
    /// a price gives K keys they are the keys of the recurrence over
    /// (frame, keys used), and a price gives K keys in most cases.
    #[test]
    fn priced_keys_are_the_keys_of_the_recurrence_over_frames_and_keys() {
        let (mut cases, mut priced) = (0, 0);
        for (first, frames) in [(0, 120), (420, 180), (790, 200)] {
            let (skeleton, motion) = dance_window(first, frames);
            for scheme in EXACT {
                let problem = Problem::new(&skeleton, &motion, scheme);
                for count in [6, 12, 25] {
                    let (squared, worst) = problem.local_search(Budget::Keys(count), None).score();
                    let recurrence =
                        least_squares::least_squared_error(&problem, count, worst, squared);
                    let by_price = least_squared_error(&problem, count, worst, squared);
                    cases += 1;
                    if let Some(keys) = by_price {
                        priced += 1;
                        let case = format!("{scheme}, frames {first}+{frames}, K={count}");
                        assert_eq!(Some(keys), recurrence, "{case}");
                    }
                }
            }
        }
        assert!(
            priced + 2 >= cases,
            "a price gave K keys in {priced} of {cases} cases"
        );
    }

    /// A search that would keep more segments than allowed keeps none and
    /// says so (the caller falls back to the recurrence).
    #[test]
    fn a_search_over_its_most_segments_is_not_made() {
        let (skeleton, motion) = dance_window(0, 200);
        let problem = Problem::new(&skeleton, &motion, EXACT[0]);
        let (squared, worst) = problem.local_search(Budget::Keys(8), None).score();
        let limits = Limits { worst, squared };
        let search = Search::new(&problem, limits, MOST_SEGMENTS).expect("within the most");
        let kept: usize = search.into.iter().map(Vec::len).sum();
        assert!(kept > 100, "{kept}");
        assert!(Search::new(&problem, limits, kept).is_some());
        assert!(Search::new(&problem, limits, kept - 1).is_none());
    }
}
