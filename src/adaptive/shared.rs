//! Exact searches shared within a process. The same motion, scheme and
//! budget always give the same keys, and a report asks for the same ones
//! more than once: an `[[analysis]]` with adaptive keys and a keyframe
//! study at the same count, a graph's adaptive curve, and each smooth
//! scheme's seed (its exact counterpart's keys). So each exact search runs
//! once, and a second caller for the same one waits for the first.
//!
//! A search is known by a fingerprint of what it reads (every input joint
//! position and every channel value, bit for bit, with the frame and point
//! counts and the length unit), the scheme and the budget.

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::{Arc, Mutex, OnceLock};

use super::{Budget, Proof};
use crate::interpolation::Scheme;

/// Which search: the input's fingerprint, the scheme and the budget (its
/// kind and bits).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) struct SearchKey {
    input: u64,
    scheme: Scheme,
    budget: (bool, u64),
}

impl SearchKey {
    pub(super) fn new(input: u64, scheme: Scheme, budget: Budget) -> SearchKey {
        let budget = match budget {
            Budget::Keys(count) => (false, count as u64),
            Budget::MaxErrorCm(bound) => (true, bound.to_bits()),
        };
        SearchKey {
            input,
            scheme,
            budget,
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

type Found = Arc<OnceLock<(Vec<usize>, Proof)>>;

fn searches() -> &'static Mutex<HashMap<SearchKey, Found>> {
    static SEARCHES: OnceLock<Mutex<HashMap<SearchKey, Found>>> = OnceLock::new();
    SEARCHES.get_or_init(Mutex::default)
}

/// The keys and proof of the search `key`: from an earlier caller, or from
/// `search` now (a caller asking for the same one meanwhile waits).
pub(super) fn shared(
    key: SearchKey,
    search: impl FnOnce() -> (Vec<usize>, Proof),
) -> (Vec<usize>, Proof) {
    let found = {
        let mut searches = searches()
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        Arc::clone(searches.entry(key).or_default())
    };
    found.get_or_init(search).clone()
}

/// Forgets every shared search: the next one of each runs again (to
/// measure a search, or to free what the shared ones hold).
pub fn forget_shared_searches() {
    searches()
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
        .clear();
}
