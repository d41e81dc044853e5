//! Key selections shared within a process. The same motion, scheme and
//! budget always give the same keys, and a report asks for the same ones
//! more than once: an `[[analysis]]` with adaptive keys, a video's adaptive
//! keys and a keyframe study at the same count, a graph's adaptive curve,
//! and each smooth scheme's seed (its exact counterpart's keys). So each
//! selection, exact or by local search, runs once; a caller that asks
//! while another is still at the same selection runs it too rather than
//! wait (waiting inside rayon's pool could block a worker that the other
//! needs), and both get the same keys.
//!
//! A selection is known by a fingerprint of what it reads (every input
//! joint position and every channel value, bit for bit, with the frame and
//! point counts and the length unit), the scheme, the budget and the work
//! limit.

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::{Mutex, OnceLock};

use super::{Budget, Proof};
use crate::interpolation::Scheme;

/// Which search: the input's fingerprint, the scheme, the budget (its
/// kind and bits) and the work limit (which decides whether K keys are
/// searched exactly).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) struct SearchKey {
    input: u64,
    scheme: Scheme,
    budget: (bool, u64),
    work_limit: usize,
}

impl SearchKey {
    pub(super) fn new(input: u64, scheme: Scheme, budget: Budget, work_limit: usize) -> SearchKey {
        let budget = match budget {
            Budget::Keys(count) => (false, count as u64),
            Budget::MaxErrorCm(bound) => (true, bound.to_bits()),
        };
        SearchKey {
            input,
            scheme,
            budget,
            work_limit,
        }
    }
}

/// A fingerprint of `values` (bit for bit) and `counts`.
pub(super) fn fingerprint(values: impl IntoIterator<Item = f64>, counts: &[usize]) -> u64 {
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    counts.hash(&mut hasher);
    for value in values {
        value.to_bits().hash(&mut hasher);
    }
    hasher.finish()
}

/// Each selection done: its keys and what is proven of them.
type Searches = HashMap<SearchKey, (Vec<usize>, Proof)>;

fn locked() -> std::sync::MutexGuard<'static, Searches> {
    static SEARCHES: OnceLock<Mutex<Searches>> = OnceLock::new();
    SEARCHES
        .get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The keys and proof of the search `key`: from an earlier caller, or from
/// `search` now (the lock is not held while it runs; a search that fails
/// is not kept).
pub(super) fn shared<E>(
    key: SearchKey,
    search: impl FnOnce() -> Result<(Vec<usize>, Proof), E>,
) -> Result<(Vec<usize>, Proof), E> {
    if let Some(found) = locked().get(&key) {
        return Ok(found.clone());
    }
    let found = search()?;
    Ok(locked().entry(key).or_insert(found).clone())
}

/// Forgets every shared search: the next one of each runs again (to
/// measure a search, or to free what the shared ones hold).
pub fn forget_shared_searches() {
    locked().clear();
}
